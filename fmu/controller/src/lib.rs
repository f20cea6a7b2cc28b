//! DualVController FMU: trajectory generator and controller behind the FMI 2.0 CS C ABI.
//!
//! The variable table is in [`variables`] (its parameters, one row each, in
//! [`parameters`]), the model in [`controller`]; the 34 FMI
//! functions come from [`dualv_fmi2::export_fmi2!`].
#![deny(missing_docs)]

pub mod clock;
pub mod controller;
pub mod enumerations;
pub mod limits;
pub mod outputs;
pub mod parameters;
pub mod program_file;
pub mod variables;

pub use controller::ControllerFmu;

dualv_fmi2::export_fmi2!(controller::ControllerFmu);

#[cfg(test)]
mod tests;
