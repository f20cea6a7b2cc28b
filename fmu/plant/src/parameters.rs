//! The plant's parameters, one row each: from a row follow the field of [`Parameters`], the
//! variant of [`Parameter`], the row of the variable table (XML and documentation, unit,
//! range, start value), get and set, the slot in the FMU state (see
//! [`dualv_fmi2::parameters!`]). Adding a parameter is a row here plus its use.

use dualv_model::{Drive, Model};

const NO_MAX: f64 = f64::INFINITY;

/// Smallest max_step [s]: a thousand RK4 sub-steps per 100 us communication step.
pub const MIN_MAX_STEP: f64 = 1e-7;

/// Default largest internal step [s]: the control period.
pub const DEFAULT_MAX_STEP: f64 = 1e-4;
/// Default singularity margin: |sin(phi_i - q_i)| >= 0.02, i.e. crank and coupler at least
/// 1.15 deg from aligned.
pub const DEFAULT_SINGULARITY_MARGIN: f64 = 0.02;

/// A drive property of the built-in Dual-V, so that the friction and rotor parameters start
/// at the model's values and not at copies of them.
fn built_in(value: fn(&Drive) -> f64) -> f64 {
    value(&Model::dual_v().drive)
}

dualv_fmi2::parameters! {
    /// The FMU's parameters, as set by the importer.
    pub struct Parameters;
    /// A parameter, decoded from its value reference.
    pub enum Parameter;

    /// Initial plate x [m].
    x0_x: f64 = 101 {
        xml_name: "X0[1]",
        unit: "m",
        start: 0.0,
        description: "Initial plate x (the plate starts at rest)",
    },
    /// Initial plate y [m].
    x0_y: f64 = 102 {
        xml_name: "X0[2]",
        unit: "m",
        start: 0.0,
        description: "Initial plate y",
    },
    /// Initial plate angle [rad].
    x0_theta: f64 = 103 {
        xml_name: "X0[3]",
        unit: "rad",
        start: 0.0,
        description: "Initial plate angle",
    },
    /// Viscous friction [N m s/rad].
    viscous_friction: f64 = 111 {
        unit: "N.m.s/rad",
        range: [0.0, NO_MAX],
        start_from: || built_in(|d| d.viscous_friction),
        description: "Viscous friction of each joint",
    },
    /// Coulomb friction [N m].
    coulomb_friction: f64 = 112 {
        unit: "N.m",
        range: [0.0, NO_MAX],
        start_from: || built_in(|d| d.coulomb_friction),
        description: "Coulomb friction torque of each joint",
    },
    /// Coulomb smoothing speed [rad/s].
    coulomb_smoothing: f64 = 113 {
        unit: "rad/s",
        range: [0.0, NO_MAX],
        start_from: || built_in(|d| d.coulomb_smoothing),
        description: "Joint speed below which Coulomb friction is smoothed as tanh(qdot / v)",
    },
    /// Rotor inertia [kg m^2].
    rotor_inertia: f64 = 114 {
        unit: "kg.m2",
        range: [0.0, NO_MAX],
        start_from: || built_in(|d| d.rotor_inertia),
        description: "Rotor inertia added to each crank",
    },
    /// Largest internal step [s].
    max_step: f64 = 120 {
        unit: "s",
        range: [MIN_MAX_STEP, NO_MAX],
        start: DEFAULT_MAX_STEP,
        description: "Largest internal RK4 step: each doStep is split into ceil(h / max_step) equal steps (a step up to 1 ppm longer, as rounding of the time grid makes them, is one). At least 1e-7 s, and a doStep may hold at most 1e7 sub-steps",
    },
    /// Smallest |sin(phi_i - q_i)|.
    singularity_margin: f64 = 121 {
        range: [0.0, 1.0],
        start: DEFAULT_SINGULARITY_MARGIN,
        description: "Smallest allowed |sin(phi_i - q_i)| of any chain, in [0, 1); below it doStep is discarded",
    },
    /// Mechanism parameter file, empty for the built-in Dual-V.
    parameter_file: String = 130 {
        start: "",
        description: "Mechanism parameter file (TOML or JSON, as read by dualv-model; the format is in documentation/index.html); empty for the built-in Dual-V. A relative path is taken from the resources folder. The friction and rotor parameters above override the file's.",
    },
}
