//! Joint-space PD with computed feedforward, internal-force projection and velocity estimation (paper Section IV).
#![deny(missing_docs)]
