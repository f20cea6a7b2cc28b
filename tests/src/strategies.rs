//! Proptest strategies shared by all property tests, so that "a pose inside the workspace"
//! means the same thing everywhere.

use dualv_model::{singularity_margins, Data, Model, Pose};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// The seed of every property test: failures reproduce on any machine.
pub const SEED: u64 = 0x00D0_A1F0_2014;

/// A fixed-seed proptest configuration with `cases` cases and no persistence files.
pub fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(SEED),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Smallest crank-coupler transmission |sin| a generated pose may have.
pub const MIN_TRANSMISSION: f64 = 0.3;
/// Largest condition number of the homogenised Jm a generated pose may have.
pub const MAX_CONDITION: f64 = 4.0;

/// True if the pose is reachable with the margins above (the workspace check of the tests).
pub fn well_conditioned(model: &Model, x: &Pose) -> bool {
    let mut data = Data::new();
    if data.update(model, x, &Pose::zeros()).is_err() {
        return false;
    }
    let m = singularity_margins(model, &data);
    m.worst_transmission() >= MIN_TRANSMISSION && m.condition_number() <= MAX_CONDITION
}

/// A plate pose of the default Dual-V around the workspace centre, with good margins
/// [m, m, rad].
pub fn workspace_pose() -> impl Strategy<Value = Pose> {
    (-0.12..0.12f64, -0.12..0.12f64, -0.35..0.35f64)
        .prop_map(|(x, y, t)| Pose::new(x, y, t))
        .prop_filter("pose outside the well-conditioned workspace", |x| {
            well_conditioned(&Model::dual_v(), x)
        })
}

/// A plate rate up to 1.5 m/s and 8 rad/s [m/s, m/s, rad/s].
pub fn task_rate() -> impl Strategy<Value = Pose> {
    (-1.5..1.5f64, -1.5..1.5f64, -8.0..8.0f64).prop_map(|(x, y, t)| Pose::new(x, y, t))
}

/// A plate acceleration up to 30 m/s^2 and 150 rad/s^2 [m/s^2, m/s^2, rad/s^2].
pub fn task_acceleration() -> impl Strategy<Value = Pose> {
    (-30.0..30.0f64, -30.0..30.0f64, -150.0..150.0f64).prop_map(|(x, y, t)| Pose::new(x, y, t))
}

/// A jerk for smooth test motions [m/s^3, m/s^3, rad/s^3].
pub fn task_jerk() -> impl Strategy<Value = Pose> {
    (-300.0..300.0f64, -300.0..300.0f64, -1500.0..1500.0f64)
        .prop_map(|(x, y, t)| Pose::new(x, y, t))
}
