//! DualVController FMU: trajectory generator and controller behind the FMI 2.0 CS C ABI.
#![deny(missing_docs)]
