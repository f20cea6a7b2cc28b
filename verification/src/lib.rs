//! Verification of the Dual-V toolchain against the paper's experiment (Section V).
//!
//! - [`closed_loop`]: the controller driving the simulated robot, tick by tick.
//! - [`metrics`]: tracking errors, torque peaks at the shape starts, internal torques.
//! - [`fmi`]: the same closed loop through the FMI C ABI: the two FMUs run by the
//!   `dualv-harness` master from the shipped SSP system.
#![deny(missing_docs)]

pub mod closed_loop;
pub mod fmi;
pub mod metrics;

pub use closed_loop::{simulate, Record, RunError, RunOptions};
pub use metrics::{summarize, Summary};
