//! DualVController's variable table: the inputs' and outputs' value references and rows,
//! followed by the parameters' (from [`crate::parameters`]), units, enumerations.
//! modelDescription.xml (also the repository root's) and documentation/index.html are
//! written from it.

use dualv_fmi2::{
    units, Causality, DefaultExperiment, Initial, InitialDependencies, ModelInfo, Start, Unit,
    VarType, Variability, Variable,
};

use dualv_model::{inverse_kinematics, Model};

use crate::enumerations::ENUMERATIONS;
use crate::parameters::Parameter;

/// Value references of the inputs and outputs (the parameters' are in
/// [`crate::parameters`]).
pub mod vr {
    /// Measured joint angles q[1..4], inputs [rad].
    pub const Q: [u32; 4] = [1, 2, 3, 4];
    /// Motor torques tau[1..4] [N m].
    pub const TAU: [u32; 4] = [11, 12, 13, 14];
    /// Desired joint angles q_d[1..4] [rad].
    pub const Q_D: [u32; 4] = [21, 22, 23, 24];
    /// Desired pose X_d[1..3].
    pub const X_D: [u32; 3] = [31, 32, 33];
    /// Desired rate Xdot_d[1..3].
    pub const XDOT_D: [u32; 3] = [41, 42, 43];
    /// Desired acceleration Xddot_d[1..3].
    pub const XDDOT_D: [u32; 3] = [51, 52, 53];
    /// Pose estimated from q by forward kinematics, X_est[1..3].
    pub const X_EST: [u32; 3] = [61, 62, 63];
    /// Norm of the null-space torque before projection [N m].
    pub const TAU_INTERNAL: u32 = 70;
    /// Path parameter lambda.
    pub const LAMBDA: u32 = 71;
    /// Segment index (Integer, 1-based).
    pub const SEGMENT: u32 = 72;
    /// Fault latched (Boolean).
    pub const FAULT: u32 = 73;
}

/// q = IK(home) of the built-in Dual-V [rad]: the inputs' start values, so that the FMU
/// also runs alone; derived from the model, not copied (NaN, refused at initialization, if
/// the model could not reach its home pose).
pub fn home_q() -> [f64; 4] {
    let model = Model::dual_v();
    inverse_kinematics(&model, &model.home_pose())
        .map_or([f64::NAN; 4], |q| [q[0], q[1], q[2], q[3]])
}

const fn var(
    name: &'static str,
    vr: u32,
    ty: VarType,
    causality: Causality,
    unit: Option<&'static str>,
    description: &'static str,
    start: Start,
) -> Variable {
    let (variability, initial) = match (causality, ty) {
        (Causality::Input, _) => (Variability::Continuous, Initial::None),
        (_, VarType::Real) => (Variability::Continuous, Initial::Calculated),
        _ => (Variability::Discrete, Initial::Calculated),
    };
    Variable {
        name,
        vr,
        ty,
        causality,
        variability,
        initial,
        start,
        unit,
        display_unit: None,
        description,
        depends_on: &[],
        // Every output at initialization comes from the parameters (the program, the
        // mechanism, the gains): the start pose does not depend on q. `fed` adds q.
        initial_depends_on: InitialDependencies::Parameters(&[]),
        min: None,
        max: None,
    }
}

use Causality::{Input, Output};
use VarType::Real;

const fn out(
    name: &'static str,
    vr: u32,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    var(name, vr, Real, Output, Some(unit), description, Start::None)
}

/// An output computed from the measured angles at the same instant (direct feedthrough),
/// in initialization mode too.
const fn fed(mut v: Variable) -> Variable {
    v.depends_on = &vr::Q;
    v.initial_depends_on = InitialDependencies::Parameters(&vr::Q);
    v
}

/// The inputs and outputs, in value-reference order (the parameters follow them).
#[rustfmt::skip]
const SIGNALS: &[Variable] = &[
    var("q[1]", vr::Q[0], Real, Input, Some("rad"), "Measured angle of crank 1 (start: the home pose's, so that an input no master has set is the robot at home)", Start::Derived(|| home_q()[0])),
    var("q[2]", vr::Q[1], Real, Input, Some("rad"), "Measured angle of crank 2", Start::Derived(|| home_q()[1])),
    var("q[3]", vr::Q[2], Real, Input, Some("rad"), "Measured angle of crank 3", Start::Derived(|| home_q()[2])),
    var("q[4]", vr::Q[3], Real, Input, Some("rad"), "Measured angle of crank 4", Start::Derived(|| home_q()[3])),
    fed(out("tau[1]", vr::TAU[0], "N.m", "Torque command of motor 1")),
    fed(out("tau[2]", vr::TAU[1], "N.m", "Torque command of motor 2")),
    fed(out("tau[3]", vr::TAU[2], "N.m", "Torque command of motor 3")),
    fed(out("tau[4]", vr::TAU[3], "N.m", "Torque command of motor 4")),
    out("q_d[1]", vr::Q_D[0], "rad", "Desired angle of crank 1, IK(X_d)"),
    out("q_d[2]", vr::Q_D[1], "rad", "Desired angle of crank 2"),
    out("q_d[3]", vr::Q_D[2], "rad", "Desired angle of crank 3"),
    out("q_d[4]", vr::Q_D[3], "rad", "Desired angle of crank 4"),
    out("X_d[1]", vr::X_D[0], "m", "Desired plate x"),
    out("X_d[2]", vr::X_D[1], "m", "Desired plate y"),
    out("X_d[3]", vr::X_D[2], "rad", "Desired plate angle theta"),
    out("Xdot_d[1]", vr::XDOT_D[0], "m/s", "Desired plate velocity along x"),
    out("Xdot_d[2]", vr::XDOT_D[1], "m/s", "Desired plate velocity along y"),
    out("Xdot_d[3]", vr::XDOT_D[2], "rad/s", "Desired plate angular velocity"),
    out("Xddot_d[1]", vr::XDDOT_D[0], "m/s2", "Desired plate acceleration along x"),
    out("Xddot_d[2]", vr::XDDOT_D[1], "m/s2", "Desired plate acceleration along y"),
    out("Xddot_d[3]", vr::XDDOT_D[2], "rad/s2", "Desired plate angular acceleration"),
    fed(out("X_est[1]", vr::X_EST[0], "m", "Plate x from forward kinematics of the measured angles")),
    fed(out("X_est[2]", vr::X_EST[1], "m", "Plate y from forward kinematics of the measured angles")),
    fed(out("X_est[3]", vr::X_EST[2], "rad", "Plate angle from forward kinematics of the measured angles")),
    fed(out("tau_internal", vr::TAU_INTERNAL, "N.m", "Norm of the null-space (internal-force) component of the torque before projection")),
    var("lambda", vr::LAMBDA, Real, Output, None, "Path parameter: lambda in [0, 2 pi] rad on a shape, the move's progress in [0, 1] on a move, 0 at rest", Start::None),
    var("segment", vr::SEGMENT, VarType::Integer, Output, None, "Program segment of the last tick, 1-based", Start::None),
    fed(var("fault", vr::FAULT, VarType::Boolean, Output, None, "True once the controller has faulted (tracking error, non-finite measurement, ...): it then sends zero torque; the reason is logged", Start::None)),
];

/// The variable table: the signals, then the parameters of [`Parameter`].
const VARIABLES: [Variable; SIGNALS.len() + Parameter::VARIABLES.len()] =
    dualv_fmi2::parameter::concat(SIGNALS, Parameter::VARIABLES);

const UNITS: &[Unit] = &[
    units::NEWTON_METRE,
    units::RADIAN,
    units::RADIAN_PER_SECOND,
    units::RADIAN_PER_SECOND_SQUARED,
    units::METRE,
    units::METRE_PER_SECOND,
    units::METRE_PER_SECOND_SQUARED,
    units::NEWTON_METRE_PER_RADIAN,
    units::NEWTON_METRE_SECOND_PER_RADIAN,
    units::HERTZ,
    units::SECOND,
];

/// DualVController's description.
pub static INFO: ModelInfo = ModelInfo {
    model_name: "DualVController",
    model_identifier: "DualVController",
    description: "Dual-V trajectory generator and controller: closed-shape programs re-timed to C2, joint-space PD with computed feedforward and internal-force projection",
    documentation: concat!("DualVController runs the method of Bennehar et al. (SSD 2014) on the Dual-V, a planar 3-dof parallel manipulator with four actuated chains. Its trajectory generator plays a program of closed shapes (sums of weighted powers of cos and sin, eq. 4) re-timed through lambda(t) (classical affine law, the paper's trapezoid of eq. 16, or a C3 trapezoid), linked by rest-to-rest quintic moves. Its controller is a joint-space PD (eq. 17) with computed feedforward (eq. 18; the paper's model, the paper's model without tau_3, the exact rigid-body model, or none), whose torque is projected onto the range of Jm^T (eq. 19-20) to remove internal forces and scaled down uniformly at the torque limit. Velocities are estimated from the measured angles with a low-pass filter.

The controller is sampled: it ticks at every multiple of period (default 100 us, 10 kHz) from the start time. The tick due at a communication point t uses the measured angles q set at t, so tau, X_est, tau_internal and fault depend directly on q (no computation delay, as the verification of the control crate assumes): a master sets q, reads tau, then steps. doStep(t, h) commits that tick and runs the ticks inside (t, t + h) with q held. A communication point counts as at a tick when it is within 1e-3 period of it (100 ns at the default period): a master that adds h up (t_(n+1) = t_n + h, whose points drift a few ulp per step from t0 + n h) reaches the same ticks, and gets the same results, as one that computes t0 + n h, whether h equals period, is a multiple of it or a fraction of it. Points between ticks read the last tick's outputs.

At fmi2ExitInitializationMode the program is loaded (program empty: the reference experiment in resources/reference.toml), checked for feasibility against the model (reach, singularity margins, joint speeds, torques) and the controller is started from the measured angles, which must be within 0.01 rad of the program's first pose. A parameter_file or program that cannot be loaded, a program that is infeasible or does not start at the measured pose makes fmi2ExitInitializationMode return fmi2Error with the reason in the log. A fault during the run (tracking error above max_joint_error, non-finite measured angle, failed forward kinematics) latches: fault becomes true, the torque is zero, doStep returns fmi2Warning once and the reason is logged; fmi2Reset clears it.

FMU states can be saved, restored, serialized and deserialized. The serialized form holds the parameters and a fixed-size snapshot of the controller (filter histories, the last pose of forward kinematics and its step, the status with the fault, the last outputs, the next tick index), so its size does not depend on the length of the run (about 1 kB with the default parameters; the program and parameter_file texts are stored as given); deserialization rebuilds the model, the program and the controller from the parameters and puts the snapshot back, so the following ticks are exact to the bit. A snapshot that is corrupt or holds invalid values (checksum, non-finite values, unknown codes) is refused with fmi2Error and the reason in the log.

## Call order, and inputs no master has set

Set q, then read tau, then step: one controller tick is computed per tick. A master that reads tau before it sets q (libcosim, whose only algorithm is Jacobi) gets the tick evaluated with the q it set at the previous point; when the new q arrives that evaluation is undone and the tick is computed again, so such a master costs two ticks per step (measured by a test: 3,999 ticks for 2,000 steps, against 2,000 when q is set first) and the torque it passes on is that of the previous measurement. Setting q again to the values it already has keeps the evaluated tick.

An input no master has set is at its start value: q starts at the home pose's joint angles, so the FMU runs alone, and a master that sets q only from the second step on still initializes. A value that a master does set is a measurement and is believed. Tool by tool: fmpy's simulate_fmu and a plain fmpy loop (set q, get tau, doStep, with t += h or t = t0 + n h) and this project's harness close the loop exactly. libcosim closes it, at the Jacobi cost above; it ignores Enumeration variables, so the timing is chosen there with the Integer timing_code (1 classical, 2 trapezoid, 3 trapezoid_c3). OMSimulator finds no algebraic loop at initialization: the InitialUnknowns declare that DualVPlant's outputs depend on its parameters only. fmpy's SSP runner (fmpy.ssp.simulate_ssp) initializes every FMU with its start values (so initialization succeeds) but then sets every connection to 0.0 before the first doStep: the controller measures q = 0 at the start time, faults at once (tracking error or forward kinematics; torque zero, fault true, the reason logged) and the loop does not close; the run itself goes on to its stop time.

## Choosing the program

Three ways, exclusive: program, the program's text (TOML, or JSON when it starts with '{'); program_file, a path to a file (TOML, or JSON when the name ends in .json), where a relative path is taken from the working directory of the process that loads the FMU and, if no such file is there, from the FMU's resources folder (where reference.toml ships); neither, for the reference experiment. Setting both is an error. An error says which reading was tried (text as TOML, text as JSON, or the files tried in order, with the working directory) and quotes at most 200 bytes of the parameter.

## Writing a program

A program is a start pose and a list of segments played in order. Top level: name (optional, for messages); start = [x, y, theta] [m, m, rad], default [0, 0, 0]: the robot must be there at initialization (its measured angles within 0.01 rad of IK(start)); then one [[segment]] table per segment. Every segment has kind, duration [s] (> 0) and an optional label (for reports). Kinds: rest holds the pose reached so far; move is a rest-to-rest quintic in task space to to = [x, y, theta], or, without to, to the start point (lambda = 0) of the next segment, which must then be a shape; shape runs a closed shape once, lambda from 0 to 2 pi, with the time law of timing (with a trapezoid law, duration >= 2 blend_time). A program lasts at most 3600 s. Unknown keys are refused.

Shapes (shape = { type = ..., ... }, lengths in m, the centre c = [cx, cy], theta stays 0 except in general): circle (centre, radius r): x = cx + r cos(l), y = cy + r sin(l). ellipse (centre, semi_axes = [ax, ay]): x = cx + ax cos(l), y = cy + ay sin(l). tear (centre, width w, height h): x = cx + w cos(l), y = cy + h cos(l/2) - h cos(3l/2). deltoid (centre, rolling_radius r): x = cx + 2r cos(l) + r cos(2l), y = cy + 2r sin(l) - r sin(2l). general: the paper's eq. 4 axis by axis, x, y and theta each { offset, terms = [{ a, alpha, n1, b, beta, n2 }, ...] } meaning offset + sum of a cos^alpha(n1 l) + b sin^beta(n2 l) [m for x and y, rad for theta]; in a term a and b default to 0, alpha, beta, n1 and n2 to 1; an axis left out is 0. A shape must end where it starts. One example per shape follows, each a whole program from home (the shipped resources/reference.toml runs the first four in a row):

    name = \"circle\"
    [[segment]]
    kind = \"move\"
    duration = 1.0
    [[segment]]
    kind = \"shape\"
    duration = 0.5
    shape = { type = \"circle\", centre = [0.0, 0.04], radius = 0.04 }
    [[segment]]
    kind = \"rest\"
    duration = 0.5

    name = \"ellipse\"
    [[segment]]
    kind = \"move\"
    duration = 1.0
    [[segment]]
    kind = \"shape\"
    duration = 0.5
    shape = { type = \"ellipse\", centre = [0.0, -0.04], semi_axes = [0.05, 0.025] }
    [[segment]]
    kind = \"rest\"
    duration = 0.5

    name = \"tear\"
    [[segment]]
    kind = \"move\"
    duration = 1.0
    [[segment]]
    kind = \"shape\"
    duration = 0.5
    shape = { type = \"tear\", centre = [-0.04, 0.0], width = 0.04, height = 0.02 }
    [[segment]]
    kind = \"rest\"
    duration = 0.5

    name = \"deltoid\"
    [[segment]]
    kind = \"move\"
    duration = 1.0
    [[segment]]
    kind = \"shape\"
    duration = 0.5
    shape = { type = \"deltoid\", centre = [0.04, 0.0], rolling_radius = 0.015 }
    [[segment]]
    kind = \"rest\"
    duration = 0.5

    name = \"general: a circle of 30 mm while the plate swings by 0.05 rad, then home\"
    start = [0.0, 0.0, 0.0]
    [[segment]]
    kind = \"rest\"
    duration = 0.2
    [[segment]]
    kind = \"move\"
    duration = 1.0
    [[segment]]
    kind = \"shape\"
    duration = 1.0
    label = \"swinging circle\"
    shape = { type = \"general\", x = { terms = [{ a = 0.03 }] }, y = { terms = [{ b = 0.03 }] }, theta = { terms = [{ b = 0.05 }] } }
    [[segment]]
    kind = \"move\"
    duration = 1.0
    to = [0.0, 0.0, 0.0]

The same program in JSON has the same keys, with \"segment\" a list: {\"name\": \"still\", \"segment\": [{\"kind\": \"rest\", \"duration\": 0.5}]}.

## Workspace of the default geometry

With the built-in Dual-V (parameter_file empty), the feasibility check accepts at rest every pose within 0.136 m of home (0, 0) with theta = 0, and within 0.125 m with theta = +-0.1 rad (reach of each chain and the serial and parallel singularity margins; scanned every 1 mm and 5 deg). The reference experiment stays within 0.08 m of home. A moving program must also keep the joint speeds and the torques (torque_limit, with the feedforward model's torques) within the limits, checked along the whole program every 1e-4 s at fmi2ExitInitializationMode; a program that fails is refused there with the time, the segment and the limit in the log.", "\n\n", dualv_fmi2::parameter_file_format!()),
    log_events: "Model events: program loaded (name, segments, duration), the built-in reference experiment used when no resources folder is given",
    units: UNITS,
    enumerations: ENUMERATIONS,
    default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 14.5, step_size: 1e-4 },
    variables: &VARIABLES,
};
