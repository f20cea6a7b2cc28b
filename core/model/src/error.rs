//! Errors of the model: structured, so that a caller can react to them and a person can read
//! them.

use core::fmt;

use crate::types::Pose;

/// A field of [`crate::Model`], for error messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)] // each variant is named after the field it stands for
pub enum ParamField {
    Base,
    Attachment,
    CrankLength,
    CrankMass,
    CrankInertia,
    CrankCom,
    CouplerLength,
    CouplerMass,
    CouplerInertia,
    CouplerCom,
    PlateMass,
    PlateInertia,
    RotorInertia,
    ViscousFriction,
    CoulombFriction,
    CoulombSmoothing,
    TorqueLimit,
    Gravity,
    Home,
    CharacteristicLength,
}

impl ParamField {
    /// The field's path in a parameter file, without the chain index.
    pub fn path(self) -> &'static str {
        match self {
            ParamField::Base => "base",
            ParamField::Attachment => "attachment",
            ParamField::CrankLength => "crank.length",
            ParamField::CrankMass => "crank.mass",
            ParamField::CrankInertia => "crank.inertia",
            ParamField::CrankCom => "crank.com",
            ParamField::CouplerLength => "coupler.length",
            ParamField::CouplerMass => "coupler.mass",
            ParamField::CouplerInertia => "coupler.inertia",
            ParamField::CouplerCom => "coupler.com",
            ParamField::PlateMass => "plate.mass",
            ParamField::PlateInertia => "plate.inertia",
            ParamField::RotorInertia => "drive.rotor_inertia",
            ParamField::ViscousFriction => "drive.viscous_friction",
            ParamField::CoulombFriction => "drive.coulomb_friction",
            ParamField::CoulombSmoothing => "drive.coulomb_smoothing",
            ParamField::TorqueLimit => "drive.torque_limit",
            ParamField::Gravity => "gravity",
            ParamField::Home => "home",
            ParamField::CharacteristicLength => "characteristic_length",
        }
    }
}

/// Everything the model can refuse. Chain indices are 0-based in the fields and printed
/// 1-based (chain 1..4), as in the paper.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// A parameter is not physical.
    InvalidParameter {
        /// Which field.
        field: ParamField,
        /// The chain it belongs to, for per-chain fields.
        chain: Option<usize>,
        /// The value found.
        value: f64,
        /// What it should have been.
        requirement: &'static str,
    },
    /// The home pose of the parameter set is out of reach of a chain.
    HomeUnreachable {
        /// The chain that cannot reach it.
        chain: usize,
    },
    /// A chain cannot reach the pose: its tip is farther than L1 + L2 or nearer than
    /// |L1 - L2| from its base joint.
    Unreachable {
        /// The chain.
        chain: usize,
        /// The requested pose.
        pose: Pose,
        /// Distance from the base joint to the tip [m].
        distance: f64,
    },
    /// A chain is at (or numerically at) a serial singularity: crank and coupler aligned, so
    /// Jm is not defined.
    SerialSingularity {
        /// The chain.
        chain: usize,
        /// |sin| of the crank-coupler angle, below [`crate::tolerances::SERIAL_SINGULARITY`].
        transmission: f64,
    },
    /// Jm^T Jm or M(X) cannot be factorised: the mechanism is at a parallel singularity.
    ParallelSingularity,
    /// An input is NaN or infinite.
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// Forward kinematics did not converge.
    ForwardKinematicsDiverged {
        /// Iterations spent.
        iterations: usize,
        /// Size of the last Gauss-Newton step [m].
        last_step: f64,
    },
    /// Forward kinematics converged but the four measured angles do not describe one pose:
    /// the coupler-length residual is above the limit (an encoder is off).
    InconsistentMeasurement {
        /// RMS coupler-length error at the best pose [m].
        residual: f64,
        /// The limit [m].
        limit: f64,
    },
    /// Forward kinematics converged to an assembly in which a chain is not in its working
    /// mode (the measured angle is reached through the other elbow).
    WrongWorkingMode {
        /// The chain.
        chain: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::InvalidParameter {
                field,
                chain: Some(c),
                value,
                requirement,
            } => write!(
                f,
                "chains[{c}].{}: expected {requirement} but was {value}",
                field.path()
            ),
            Error::InvalidParameter {
                field,
                chain: None,
                value,
                requirement,
            } => write!(f, "{}: expected {requirement} but was {value}", field.path()),
            Error::HomeUnreachable { chain } => {
                write!(f, "home: the home pose is out of reach of chain {}", chain + 1)
            }
            Error::Unreachable {
                chain,
                pose,
                distance,
            } => write!(
                f,
                "pose (x {:.6} m, y {:.6} m, theta {:.6} rad) is out of reach of chain {}: \
                 tip at {:.6} m from its base joint",
                pose.x,
                pose.y,
                pose.z,
                chain + 1,
                distance
            ),
            Error::SerialSingularity {
                chain,
                transmission,
            } => write!(
                f,
                "chain {} is at a serial singularity (crank-coupler transmission {transmission:.3e})",
                chain + 1
            ),
            Error::ParallelSingularity => {
                write!(f, "the mechanism is at a parallel singularity (Jm^T Jm or M(X) is singular)")
            }
            Error::NonFinite { what } => write!(f, "{what} is not finite (NaN or infinite)"),
            Error::ForwardKinematicsDiverged {
                iterations,
                last_step,
            } => write!(
                f,
                "forward kinematics did not converge in {iterations} iterations (last step {last_step:.3e} m)"
            ),
            Error::InconsistentMeasurement { residual, limit } => write!(
                f,
                "the four joint angles are inconsistent: coupler-length residual {residual:.3e} m above {limit:.3e} m"
            ),
            Error::WrongWorkingMode { chain } => write!(
                f,
                "forward kinematics found an assembly with chain {} out of its working mode",
                chain + 1
            ),
        }
    }
}

impl core::error::Error for Error {}
