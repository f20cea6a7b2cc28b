//! DualVPlant's variable table: the inputs' and outputs' value references and rows,
//! followed by the parameters' (from [`crate::parameters`]), units. modelDescription.xml
//! and documentation/index.html are written from it.

use dualv_fmi2::{
    units, Causality, DefaultExperiment, Initial, InitialDependencies, ModelInfo, Start, Unit,
    VarType, Variability, Variable,
};

use crate::parameters::Parameter;

/// Value references of the inputs and outputs (the parameters' are in
/// [`crate::parameters`]).
pub mod vr {
    /// Joint torques tau[1..4], inputs [N m].
    pub const TAU: [u32; 4] = [1, 2, 3, 4];
    /// Joint angles q[1..4] [rad].
    pub const Q: [u32; 4] = [11, 12, 13, 14];
    /// Joint rates qdot[1..4] [rad/s].
    pub const QDOT: [u32; 4] = [21, 22, 23, 24];
    /// Plate pose X[1..3] = x, y [m], theta [rad].
    pub const X: [u32; 3] = [31, 32, 33];
    /// Plate rate Xdot[1..3] [m/s, m/s, rad/s].
    pub const XDOT: [u32; 3] = [41, 42, 43];
}

/// Largest number of RK4 sub-steps in one doStep: a longer step returns fmi2Error before
/// any sub-step runs.
pub const MAX_SUBSTEPS_PER_STEP: usize = 10_000_000;

const fn real(
    name: &'static str,
    vr: u32,
    causality: Causality,
    unit: Option<&'static str>,
    description: &'static str,
    start: Option<f64>,
) -> Variable {
    let (variability, initial, start) = match (causality, start) {
        (Causality::Input, Some(s)) => (Variability::Continuous, Initial::None, Start::Real(s)),
        _ => (Variability::Continuous, Initial::Calculated, Start::None),
    };
    Variable {
        name,
        vr,
        ty: VarType::Real,
        causality,
        variability,
        initial,
        start,
        unit,
        display_unit: None,
        description,
        depends_on: &[],
        // The plate starts at rest at X0: at initialization every output comes from the
        // parameters alone, not from the torques.
        initial_depends_on: InitialDependencies::Parameters(&[]),
        min: None,
        max: None,
    }
}

use Causality::{Input, Output};

/// The inputs and outputs, in value-reference order (the parameters follow them).
#[rustfmt::skip]
const SIGNALS: &[Variable] = &[
    real("tau[1]", vr::TAU[0], Input, Some("N.m"), "Torque of motor 1", Some(0.0)),
    real("tau[2]", vr::TAU[1], Input, Some("N.m"), "Torque of motor 2", Some(0.0)),
    real("tau[3]", vr::TAU[2], Input, Some("N.m"), "Torque of motor 3", Some(0.0)),
    real("tau[4]", vr::TAU[3], Input, Some("N.m"), "Torque of motor 4", Some(0.0)),
    real("q[1]", vr::Q[0], Output, Some("rad"), "Angle of crank 1 from +x, counter-clockwise, in (-pi, pi]", None),
    real("q[2]", vr::Q[1], Output, Some("rad"), "Angle of crank 2", None),
    real("q[3]", vr::Q[2], Output, Some("rad"), "Angle of crank 3", None),
    real("q[4]", vr::Q[3], Output, Some("rad"), "Angle of crank 4", None),
    real("qdot[1]", vr::QDOT[0], Output, Some("rad/s"), "Rate of crank 1", None),
    real("qdot[2]", vr::QDOT[1], Output, Some("rad/s"), "Rate of crank 2", None),
    real("qdot[3]", vr::QDOT[2], Output, Some("rad/s"), "Rate of crank 3", None),
    real("qdot[4]", vr::QDOT[3], Output, Some("rad/s"), "Rate of crank 4", None),
    real("X[1]", vr::X[0], Output, Some("m"), "Plate centre x", None),
    real("X[2]", vr::X[1], Output, Some("m"), "Plate centre y", None),
    real("X[3]", vr::X[2], Output, Some("rad"), "Plate angle theta (0 with the plate axis along +y)", None),
    real("Xdot[1]", vr::XDOT[0], Output, Some("m/s"), "Plate velocity along x", None),
    real("Xdot[2]", vr::XDOT[1], Output, Some("m/s"), "Plate velocity along y", None),
    real("Xdot[3]", vr::XDOT[2], Output, Some("rad/s"), "Plate angular velocity", None),
];

/// The variable table: the signals, then the parameters of [`Parameter`].
const VARIABLES: [Variable; SIGNALS.len() + Parameter::VARIABLES.len()] =
    dualv_fmi2::parameter::concat(SIGNALS, Parameter::VARIABLES);

const UNITS: &[Unit] = &[
    units::NEWTON_METRE,
    units::RADIAN,
    units::RADIAN_PER_SECOND,
    units::METRE,
    units::METRE_PER_SECOND,
    units::NEWTON_METRE_SECOND_PER_RADIAN,
    units::KILOGRAM_METRE_SQUARED,
    units::SECOND,
];

/// DualVPlant's description.
pub static INFO: ModelInfo = ModelInfo {
    model_name: "DualVPlant",
    model_identifier: "DualVPlant",
    description: "Dual-V planar 4-RRR manipulator: exact rigid-body dynamics driven by four joint torques",
    documentation: concat!("DualVPlant simulates the Dual-V, a planar parallel manipulator with four actuated RRR chains and three degrees of freedom (plate position x, y and angle theta). Its dynamics are the exact rigid-body model of dualv-model: cranks (with rotor inertia), couplers as rigid bodies with their own rotational inertia, the plate, viscous and smoothed Coulomb joint friction. The state is the plate pose X and rate Xdot; the joint angles are q = IK(X) in each chain's working mode, so the closure constraints hold exactly and cannot drift.

Each doStep holds the four input torques constant over the step and integrates Xddot = M(X)^-1 (Jm^T (tau - tau_f) - h(X, Xdot) - g(X)) with the classical fixed-step fourth-order Runge-Kutta method, in ceil(h / max_step) equal sub-steps (a communication step up to 1 ppm longer than max_step, as the rounding of t_(n+1) - t_n on the time grid makes them, takes one); the integrator is dualv-model's (dualv_model::simulation::rk4_step), the one the project's Rust closed-loop tests simulate the robot with, so DualVPlant and those tests run the same plant bit for bit. Fixed-step RK4 is used because the dynamics are smooth and non-stiff at the default parameters (no contacts; Coulomb friction smoothed), because its error at 100 us is far below the model's own accuracy, and because a fixed step makes every run, and every FMU-state roll-back, reproducible bit for bit.

The outputs are valid right after initialization: the plate starts at rest at X0 with q = IK(X0). A step that would take a chain out of reach (leaving the workspace) or closer than singularity_margin to a serial singularity, or that meets a parallel singularity, is discarded: doStep returns fmi2Discard, the outputs stay those at the start of the step, fmi2GetBooleanStatus(fmi2Terminated) is true and fmi2GetRealStatus(fmi2LastSuccessfulTime) gives the last good time. Non-finite torques are refused by fmi2SetReal with fmi2Error.", "\n\n", dualv_fmi2::parameter_file_format!()),
    log_events: "Model events: the plant ready at X0 with its joint angles and the number of RK4 sub-steps per 100 us",
    units: UNITS,
    enumerations: &[],
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 1e-4 },
    variables: &VARIABLES,
};
