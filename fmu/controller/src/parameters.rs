//! The controller's parameters, one row each: from a row follow the field of
//! [`Parameters`], the variant of [`Parameter`], the row of the variable table (XML and
//! documentation, unit, range, start value), get and set, the slot in the FMU state and the
//! declared-range check (see [`dualv_fmi2::parameters!`]). Adding a parameter is a row here
//! plus its use (see README.md).

use dualv_control::ControllerConfig;
use dualv_model::Model;

use crate::enumerations::{feedforward, timing};
use crate::limits::MIN_PERIOD;

const NO_MAX: f64 = f64::INFINITY;

/// A default of the control library for the built-in Dual-V
/// ([`ControllerConfig::for_model`]), so that the table's start values are the library's
/// and not copies of them; NaN (refused at initialization) if the library refused the
/// Dual-V.
fn library_default(value: fn(&ControllerConfig) -> f64) -> f64 {
    ControllerConfig::for_model(&Model::dual_v()).map_or(f64::NAN, |c| value(&c))
}

dualv_fmi2::parameters! {
    /// The FMU's parameters, as set by the importer.
    pub struct Parameters;
    /// A parameter, decoded from its value reference (named as in the XML).
    pub enum Parameter;

    /// kp [N m/rad].
    kp: f64 = 101 {
        unit: "N.m/rad",
        range: [0.0, NO_MAX],
        start_from: || library_default(|c| c.kp[0]),
        description: "Proportional gain, the same for every joint (eq. 17)",
    },
    /// kd [N m s/rad].
    kd: f64 = 102 {
        unit: "N.m.s/rad",
        range: [0.0, NO_MAX],
        start_from: || library_default(|c| c.kd[0]),
        description: "Derivative gain, the same for every joint (eq. 17)",
    },
    /// Velocity filter cutoff [Hz].
    velocity_cutoff: f64 = 103 {
        unit: "Hz",
        range: [0.0, NO_MAX],
        start_from: || library_default(|c| c.velocity_cutoff),
        description: "Cutoff of the low-pass filter that estimates velocities from the measured angles: > 0 and below the Nyquist frequency 0.5 / period",
    },
    /// Timing item.
    timing: i32 = 104 {
        enumeration: "Timing",
        range: [timing::CLASSICAL as f64, timing::TRAPEZOID_C3 as f64],
        start: timing::TRAPEZOID,
        description: "Time law of the closed shapes (timing_code, when not 0, overrides it)",
    },
    /// Blend time [s].
    blend_time: f64 = 105 {
        unit: "s",
        range: [0.0, NO_MAX],
        start: 0.1,
        description: "Acceleration and deceleration time tau of the trapezoid laws (eq. 16)",
    },
    /// Feedforward item.
    feedforward: i32 = 106 {
        enumeration: "Feedforward",
        range: [feedforward::NONE as f64, feedforward::EXACT as f64],
        start: feedforward::PAPER,
        description: "Model of the feedforward torque (eq. 18)",
    },
    /// Projection on.
    projection: bool = 107 {
        start: true,
        description: "Project the torque onto the range of Jm^T to remove internal forces (eq. 19-20)",
    },
    /// Torque limit [N m].
    torque_limit: f64 = 108 {
        unit: "N.m",
        range: [0.0, NO_MAX],
        start_from: || library_default(|c| c.torque_limit),
        description: "Peak torque per motor (> 0); a larger command is scaled down uniformly",
    },
    /// Program text, empty for none.
    program: String = 109 {
        start: "",
        description: PROGRAM_DESCRIPTION,
    },
    /// Control period [s].
    period: f64 = 110 {
        unit: "s",
        range: [MIN_PERIOD, NO_MAX],
        start_from: || library_default(|c| c.period),
        description: PERIOD_DESCRIPTION,
    },
    /// Tracking-error fault limit [rad].
    max_joint_error: f64 = 111 {
        unit: "rad",
        range: [0.0, NO_MAX],
        start_from: || library_default(|c| c.max_joint_error),
        description: "Joint tracking error that faults the controller (> 0)",
    },
    /// Mechanism parameter file, empty for the built-in Dual-V.
    parameter_file: String = 112 {
        start: "",
        description: "Mechanism parameter file of the controller's model (TOML or JSON, as read by dualv-model, the same form as DualVPlant's parameter_file; see documentation/index.html); empty for the built-in Dual-V. A relative path is taken from the resources folder. The start values of kp, kd and q are the Dual-V's",
    },
    /// Program file, empty for none.
    program_file: String = 113 {
        start: "",
        description: PROGRAM_FILE_DESCRIPTION,
    },
    /// Timing item that overrides `timing`, 0 for none.
    timing_code: i32 = 114 {
        range: [0.0, timing::TRAPEZOID_C3 as f64],
        start: 0,
        description: "The time law as an Integer, for the tools that cannot set an Enumeration (libcosim ignores FMI 2.0 Enumeration variables): 0 (default) uses timing; 1 classical, 2 trapezoid, 3 trapezoid_c3 override it",
    },
}

const PROGRAM_DESCRIPTION: &str = "Trajectory program as text: TOML, or JSON when it starts with '{' (the format is in documentation/index.html). Empty, with program_file empty too: the reference experiment (resources/reference.toml). Set program or program_file, not both";

const PROGRAM_FILE_DESCRIPTION: &str = "Trajectory program as a file (TOML, or JSON when the name ends in .json). A relative path is taken from the working directory of the process that loads the FMU; if no such file exists there, from the FMU's resources folder (where the shipped programs are, e.g. reference.toml). Set program or program_file, not both";

const PERIOD_DESCRIPTION: &str = "Control period: one tick at t0 + k period (k = 0, 1, ...); a communication point within 1e-3 period of a tick is at that tick; doStep runs the ticks that fall in its interval. At least 1e-6 s, and a doStep may hold at most 1e7 ticks";
