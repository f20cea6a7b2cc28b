//! The Dual-V controller (paper Section IV): joint-space PD with computed feedforward
//! (eq. 17-18), torques projected onto the range of Jm^T to remove internal forces
//! (eq. 19-20), velocities estimated from the measured positions by a low-pass filter.
//!
//! - [`config`]: options and their validation, done once when the controller is built.
//! - [`gains`]: default gains from the model's closed-loop bandwidth and damping.
//! - [`velocity_filter`]: the filtered differentiator.
//! - [`projection`]: the projector R and the saturation that keeps R tau in the range.
//! - [`controller`]: one tick, its outputs and its faults ([`fault`]).
//! - [`tracker`]: a trajectory program and the controller on the tick grid.
//! - [`snapshot`]: the runtime state of both as plain data and fixed-size bytes, to save
//!   and resume a run bit for bit.
//!
//! A tick does no heap allocation and no I/O.
#![deny(missing_docs)]

pub mod config;
pub mod controller;
pub mod fault;
pub mod gains;
pub mod projection;
pub mod snapshot;
pub mod tracker;
pub mod velocity_filter;

pub use config::{ConfigError, ControllerConfig, Feedforward};
pub use controller::{Controller, Reference, Status, TickOutput};
pub use fault::Fault;
pub use gains::{gains_from_bandwidth, ScalarGains};
pub use snapshot::{ControllerState, FilterHistory, SnapshotError, TrackerState};
pub use tracker::Tracker;
