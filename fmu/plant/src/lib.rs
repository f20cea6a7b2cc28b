//! DualVPlant FMU: the Dual-V exact rigid-body dynamics behind the FMI 2.0 CS C ABI.
#![deny(missing_docs)]
