//! Verification reports that reproduce the paper's experiment.
#![deny(missing_docs)]
