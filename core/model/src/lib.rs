//! Model of the Dual-V, a planar 3-dof parallel manipulator with four actuated RRR chains
//! (one actuator more than its degrees of freedom).
//!
//! - [`params`]: the parameter set ([`Model`]) (files: `dualv-formats`); [`validation`]: its
//!   checks, every value physical and the home pose reachable.
//! - [`kinematics`]: inverse kinematics, Jm and Jmdot Xdot, forward kinematics from four
//!   measured angles, singularity margins.
//! - [`dynamics`]: the exact rigid-body model and the paper's model, eq. (1)-(3).
//! - [`simulation`]: fixed-step RK4 integration of the exact dynamics (the simulated robot).
//! - [`spd`]: the 3 x 3 symmetric positive definite solves of the real-time paths.
//! - [`Data`]: the preallocated workspace that a real-time caller updates each tick.
//!
//! The crate is `no_std` without the `std` feature (which only gives serde its std support); nothing in
//! it allocates.
//!
//! ```
//! use dualv_model::{Data, Model, Pose, dynamics};
//! let model = Model::dual_v();
//! let mut data = Data::new();
//! data.update(&model, &Pose::new(0.0, 0.02, 0.0), &Pose::new(0.1, 0.0, 0.0)).unwrap();
//! let tau = dynamics::inverse_dynamics(&model, &data, &Pose::new(1.0, 0.0, 0.0)).unwrap();
//! assert!(tau.iter().all(|t| t.abs() < model.drive.torque_limit));
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(missing_docs)]

pub mod data;
pub mod dynamics;
pub mod error;
pub mod kinematics;
pub mod params;
pub mod simulation;
pub mod spd;
pub mod tolerances;
pub mod types;
pub mod validation;

pub use data::{ChainState, Data};
pub use error::{Error, Input, ParamField, Requirement};
pub use kinematics::{
    forward_kinematics, inverse_kinematics, singularity_margins, wrap_angle, FkOptions, FkSolution,
    SingularityMargins,
};
pub use params::{Chain, Coupler, Crank, Drive, Elbow, Model, Plate};
pub use types::{InverseJacobian, Joints, Planar, Pose, TaskMatrix, NUM_CHAINS};
