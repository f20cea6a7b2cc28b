//! The controller driving the simulated robot, with no FMI in between: the reference
//! against which the FMU runs are compared.
//!
//! Each tick k at t_k = k h: the plant's exact joint angles are measured, the tracker
//! computes the torque, and the plant integrates over [t_k, t_k + h] with that torque held
//! (zero-order hold, no computation delay), by RK4 at `plant_step` or finer.

use dualv_control::{Controller, ControllerConfig, Fault, Tracker};
use dualv_model::simulation::{integrate, PlantState};
use dualv_model::{Data, Error as ModelError, InverseJacobian, Joints, Model, Pose};
use dualv_trajectory::Program;
use nalgebra::Matrix3;

/// What is recorded at each tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// t_k [s].
    pub time: f64,
    /// Segment of the program.
    pub segment: usize,
    /// Path parameter.
    pub lambda: f64,
    /// X_d [m, m, rad].
    pub desired: Pose,
    /// The plant's true pose [m, m, rad].
    pub actual: Pose,
    /// The controller's estimate (FK of the measured angles).
    pub estimate: Pose,
    /// Torque sent [N m].
    pub torque: Joints,
    /// Null-space torque before projection, as the controller computed it [N m].
    pub internal_before: f64,
    /// Null-space torque sent, measured with the plant's true Jm [N m].
    pub internal_sent: f64,
}

/// Why a closed-loop run stopped early.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RunError {
    /// The controller faulted at `time` [s].
    Controller {
        /// Tick time [s].
        time: f64,
        /// The fault.
        fault: Fault,
    },
    /// The simulated robot left the workspace or hit a singularity at `time` [s].
    Plant {
        /// Tick time [s].
        time: f64,
        /// The model's error.
        error: ModelError,
    },
}

impl core::fmt::Display for RunError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RunError::Controller { time, fault } => {
                write!(f, "controller fault at t = {time:.4} s: {fault}")
            }
            RunError::Plant { time, error } => {
                write!(f, "plant failure at t = {time:.4} s: {error}")
            }
        }
    }
}

impl std::error::Error for RunError {}

/// Options of a closed-loop run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The robot being simulated (may differ from the controller's model).
    pub plant: Model,
    /// Largest RK4 step of the plant [s]. Default 1e-4 (one step per tick).
    pub plant_step: f64,
    /// Extra time simulated after the program's end [s]. Default 0.
    pub settle: f64,
}

impl RunOptions {
    /// The plant is `plant`, integrated once per tick.
    pub fn new(plant: Model) -> Self {
        RunOptions {
            plant,
            plant_step: 1e-4,
            settle: 0.0,
        }
    }
}

/// Runs `program` under a controller built from `model` and `config`, starting the plant at
/// rest at the program's first pose, and records every tick.
pub fn simulate(
    program: Program,
    model: Model,
    config: ControllerConfig,
    options: &RunOptions,
) -> Result<Vec<Record>, Box<dyn std::error::Error>> {
    let h = config.period;
    let controller = Controller::new(model, config)?;
    let mut tracker = Tracker::new(program, controller);
    let plant = &options.plant;
    let mut state = PlantState::at_rest(tracker.program().start_pose());
    let mut data = Data::new();
    data.update(plant, &state.pose, &state.rate)?;
    tracker.start(&data.q)?;
    let ticks = ((tracker.program().duration() + options.settle) / h).round() as u64 + 1;
    let mut records = Vec::with_capacity(ticks as usize);
    for k in 0..ticks {
        let time = k as f64 * h;
        let q = data.q;
        let out = *tracker
            .tick(&q)
            .map_err(|fault| RunError::Controller { time, fault })?;
        let sample = *tracker.sample();
        records.push(Record {
            time,
            segment: sample.segment,
            lambda: sample.lambda,
            desired: sample.pose,
            actual: state.pose,
            estimate: out.pose_estimate,
            torque: out.torque,
            internal_before: out.internal_before,
            internal_sent: null_space_norm(&data.jm, &out.torque),
        });
        integrate(
            plant,
            &mut data,
            &mut state,
            &out.torque,
            h,
            options.plant_step,
        )
        .map_err(|error| RunError::Plant { time, error })?;
    }
    Ok(records)
}

/// |n . tau| with n the unit vector spanning the null space of Jm^T (internal forces).
///
/// n comes from the generalised cross product of Jm's three columns (n_i = (-1)^i times the
/// 3 x 3 minor without row i), independently of the controller's projector (an LDL^T solve), so
/// that the check does not share its arithmetic with the code it checks.
pub fn null_space_norm(jm: &InverseJacobian, tau: &Joints) -> f64 {
    let mut n = Joints::zeros();
    for i in 0..4 {
        // Rows of Jm without row i.
        let row = |r: usize| if r < i { r } else { r + 1 };
        let minor = Matrix3::from_fn(|r, c| jm[(row(r), c)]);
        n[i] = if i % 2 == 0 { 1.0 } else { -1.0 } * minor.determinant();
    }
    (n.dot(tau) / n.norm()).abs()
}
