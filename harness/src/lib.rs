//! A co-simulation master for FMI 2.0 Co-Simulation FMUs and SSP systems of them.
//!
//! - [`Fmu::open`] imports a `.fmu` or an extracted folder and checks its
//!   [`ModelDescription`]; [`Binary::load`] resolves the 34 FMI functions;
//!   [`Instance`] drives one instance through the FMI state machine.
#![deny(missing_docs)]

pub mod archive;
pub mod binary;
mod error;
mod exchange;
pub mod input;
pub mod instance;
pub mod master;
pub mod model_description;
pub mod options;
pub mod order;
pub mod plan;
mod proven;
pub mod result;
pub mod ssp;
mod status;
pub mod system;
mod text;
use dualv_fmi2_description::xml;

pub use archive::Fmu;
pub use binary::{Binary, Status};
pub use error::{Error, Result};
pub use instance::{Instance, InstanceState, StepOutcome};
pub use master::simulate;
pub use model_description::ModelDescription;
pub use options::{Algorithm, Grid, SimulationOptions};
pub use result::{SimulationResult, StopReason};
pub use system::{System, VariableRef};
