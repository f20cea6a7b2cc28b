//! Builds the .fmu archives of the project's FMUs.
#![deny(missing_docs)]
