//! Faults: what stops the controller. A faulted controller sends zero torque until it is
//! reset, and keeps the reason for the caller.

use core::fmt;

use dualv_model::Error as ModelError;

/// Why the controller stopped (or refused to start).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// A measured joint angle is NaN or infinite.
    NonFiniteMeasurement {
        /// The joint (0-based; printed 1-based).
        joint: usize,
    },
    /// Forward kinematics of the measured angles failed (inconsistent encoders, no
    /// convergence, wrong working mode).
    ForwardKinematics(ModelError),
    /// The desired pose cannot be mapped to the joints (out of reach or singular).
    Reference(ModelError),
    /// A joint tracking error exceeds the limit.
    TrackingError {
        /// The joint (0-based).
        joint: usize,
        /// |q_d - q| [rad].
        error: f64,
        /// The limit [rad].
        limit: f64,
    },
    /// At start, the robot is too far from the program's first pose.
    StartTooFar {
        /// The joint farthest away (0-based).
        joint: usize,
        /// Its distance [rad].
        distance: f64,
        /// The tolerance [rad].
        tolerance: f64,
    },
    /// The torque could not be projected (parallel singularity at the measured pose).
    Projection,
    /// `tick` was called before `start`.
    NotStarted,
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Fault::NonFiniteMeasurement { joint } => {
                write!(f, "measured angle of joint {} is not finite", joint + 1)
            }
            Fault::ForwardKinematics(e) => write!(f, "forward kinematics of the measurement: {e}"),
            Fault::Reference(e) => write!(f, "desired pose: {e}"),
            Fault::TrackingError {
                joint,
                error,
                limit,
            } => write!(
                f,
                "tracking error of joint {} is {error:.4} rad, above the limit {limit:.4} rad",
                joint + 1
            ),
            Fault::StartTooFar {
                joint,
                distance,
                tolerance,
            } => write!(
                f,
                "refusing to start: joint {} is {distance:.4} rad from the program's first pose \
                 (tolerance {tolerance:.4} rad); move the robot there first",
                joint + 1
            ),
            Fault::Projection => write!(f, "torque projection failed: parallel singularity"),
            Fault::NotStarted => write!(f, "tick called before start"),
        }
    }
}

impl core::error::Error for Fault {}
