//! A co-simulation master for FMI 2.0 Co-Simulation FMUs and SSP systems of them.
#![deny(missing_docs)]
