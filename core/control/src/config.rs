//! Controller options, validated once when the controller is built (never in the tick).

use core::fmt;

use dualv_model::{FkOptions, Joints, Model};

use crate::gains::{
    gains_from_bandwidth, DEFAULT_BANDWIDTH_HZ, DEFAULT_DAMPING, DEFAULT_VELOCITY_CUTOFF,
};

/// Which model computes the feedforward torque (eq. 18).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feedforward {
    /// PD only.
    None,
    /// The paper's model tau_1 + tau_2 + tau_3 (eq. 3).
    Paper,
    /// The paper's model without tau_3 (two-mass couplers).
    PaperNoTau3,
    /// The exact rigid-body model, minimum-norm distribution.
    Exact,
}

/// Controller options. Build with [`ControllerConfig::for_model`] and adjust fields.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerConfig {
    /// Control period h [s]. Default 1e-4 (10 kHz, paper Section V).
    pub period: f64,
    /// Proportional gains per joint [N m/rad]. Default from
    /// [`crate::gains::DEFAULT_BANDWIDTH_HZ`] and the model.
    pub kp: Joints,
    /// Derivative gains per joint [N m s/rad]. Default critical damping.
    pub kd: Joints,
    /// Cutoff of the velocity filter [Hz], below Nyquist 1/(2h). Default 400.
    pub velocity_cutoff: f64,
    /// Feedforward model. Default [`Feedforward::Paper`].
    pub feedforward: Feedforward,
    /// Project the torque onto the range of Jm^T (eq. 19-20). Default true.
    pub projection: bool,
    /// Torque limit per motor [N m]. Default the model's (127).
    pub torque_limit: f64,
    /// Joint tracking error that faults the controller [rad]. Default 0.1 (about 28 mm at
    /// the elbow: far beyond any healthy tracking, well before a collision).
    pub max_joint_error: f64,
    /// Largest joint distance between the measured start and the program's first pose that
    /// [`crate::Controller::start`] accepts [rad]. Default 0.01.
    pub start_tolerance: f64,
    /// Forward kinematics of the measured angles.
    pub fk: FkOptions,
}

/// Why a configuration was refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ConfigError {
    /// A value is out of its range.
    OutOfRange {
        /// The option's name.
        field: &'static str,
        /// The joint, for per-joint gains.
        joint: Option<usize>,
        /// The value found.
        value: f64,
        /// What it should have been.
        requirement: &'static str,
    },
    /// The filter cutoff is at or above the Nyquist frequency of the control rate.
    CutoffAboveNyquist {
        /// The cutoff [Hz].
        cutoff: f64,
        /// 1/(2h) [Hz].
        nyquist: f64,
    },
    /// The controller's model is not valid.
    Model(dualv_model::Error),
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ConfigError::OutOfRange {
                field,
                joint: Some(j),
                value,
                requirement,
            } => write!(f, "{field}[{}]: expected {requirement} but was {value}", j + 1),
            ConfigError::OutOfRange {
                field,
                joint: None,
                value,
                requirement,
            } => write!(f, "{field}: expected {requirement} but was {value}"),
            ConfigError::CutoffAboveNyquist { cutoff, nyquist } => write!(
                f,
                "velocity_cutoff: expected below the Nyquist frequency {nyquist} Hz but was {cutoff} Hz"
            ),
            ConfigError::Model(e) => write!(f, "controller model: {e}"),
        }
    }
}

impl core::error::Error for ConfigError {}

impl ControllerConfig {
    /// Defaults for `model`: 10 kHz, gains for a 20 Hz critically damped slowest mode at
    /// home, a 400 Hz velocity filter, the paper's feedforward, projection on.
    pub fn for_model(model: &Model) -> Result<Self, ConfigError> {
        model.validate().map_err(ConfigError::Model)?;
        let g = gains_from_bandwidth(
            model,
            &model.home_pose(),
            DEFAULT_BANDWIDTH_HZ,
            DEFAULT_DAMPING,
        )
        .map_err(ConfigError::Model)?;
        Ok(ControllerConfig {
            period: 1e-4,
            kp: Joints::repeat(g.kp),
            kd: Joints::repeat(g.kd),
            velocity_cutoff: DEFAULT_VELOCITY_CUTOFF,
            feedforward: Feedforward::Paper,
            projection: true,
            torque_limit: model.drive.torque_limit,
            max_joint_error: 0.1,
            start_tolerance: 0.01,
            fk: FkOptions::default(),
        })
    }

    /// Checks every option.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("period", None, self.period)?;
        for j in 0..4 {
            non_negative("kp", Some(j), self.kp[j])?;
            non_negative("kd", Some(j), self.kd[j])?;
        }
        positive("velocity_cutoff", None, self.velocity_cutoff)?;
        let nyquist = 0.5 / self.period;
        if self.velocity_cutoff >= nyquist {
            return Err(ConfigError::CutoffAboveNyquist {
                cutoff: self.velocity_cutoff,
                nyquist,
            });
        }
        positive("torque_limit", None, self.torque_limit)?;
        positive("max_joint_error", None, self.max_joint_error)?;
        positive("start_tolerance", None, self.start_tolerance)?;
        positive("fk.step_tolerance", None, self.fk.step_tolerance)?;
        positive("fk.residual_limit", None, self.fk.residual_limit)?;
        if self.fk.max_iterations == 0 {
            return Err(ConfigError::OutOfRange {
                field: "fk.max_iterations",
                joint: None,
                value: 0.0,
                requirement: "at least 1",
            });
        }
        Ok(())
    }
}

fn positive(field: &'static str, joint: Option<usize>, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field,
            joint,
            value,
            requirement: "finite and > 0",
        })
    }
}

fn non_negative(field: &'static str, joint: Option<usize>, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange {
            field,
            joint,
            value,
            requirement: "finite and >= 0",
        })
    }
}
