//! The RK4 plant: fourth-order accurate, energy-conserving without torque or friction, and
//! the reuse of the first stage changes nothing.

use dualv_model::dynamics::kinetic_energy;
use dualv_model::simulation::{integrate, rk4_step, substeps, PlantState};
use dualv_model::{Data, Error, Input, Joints, Model, Pose};

fn start() -> PlantState {
    PlantState {
        pose: Pose::new(0.01, -0.02, 0.05),
        rate: Pose::new(0.3, 0.2, -1.0),
    }
}

fn run(h: f64, duration: f64) -> PlantState {
    let model = Model::dual_v();
    let mut data = Data::new();
    let mut state = start();
    integrate(
        &model,
        &mut data,
        &mut state,
        &Joints::new(1.0, -2.0, 0.5, 0.0),
        duration,
        h,
    )
    .unwrap();
    state
}

#[test]
fn rk4_is_fourth_order() {
    // Errors against a fine reference: halving the step divides them by ~16.
    let reference = run(1e-5, 0.05);
    let e1 = (run(4e-4, 0.05).pose - reference.pose).norm();
    let e2 = (run(2e-4, 0.05).pose - reference.pose).norm();
    let order = (e1 / e2).log2();
    assert!(
        (3.6..4.4).contains(&order),
        "observed order {order} ({e1:.3e}, {e2:.3e})"
    );
}

#[test]
fn free_motion_conserves_energy() {
    let model = Model::dual_v();
    let mut data = Data::new();
    let mut state = start();
    data.update(&model, &state.pose, &state.rate).unwrap();
    let e0 = kinetic_energy(&model, &data);
    integrate(&model, &mut data, &mut state, &Joints::zeros(), 0.2, 1e-4).unwrap();
    let e1 = kinetic_energy(&model, &data);
    assert!(((e1 - e0) / e0).abs() < 1e-9, "{e0} J -> {e1} J");
}

#[test]
fn reusing_the_first_stage_is_bit_exact() {
    let model = Model::dual_v();
    let tau = Joints::new(3.0, -1.0, 2.0, 0.5);
    let (mut warm, mut cold_state) = (Data::new(), start());
    let mut warm_state = start();
    for _ in 0..50 {
        warm_state = rk4_step(&model, &mut warm, &warm_state, &tau, 1e-4).unwrap();
        // A fresh workspace every step takes the other path.
        cold_state = rk4_step(&model, &mut Data::new(), &cold_state, &tau, 1e-4).unwrap();
        assert_eq!(warm_state, cold_state);
    }
    assert!(warm.holds(&warm_state.pose, &warm_state.rate));
}

/// Issue 15: the step count is the smallest n with duration / n <= max_step (at least one),
/// up to the published slack of 1 ppm: a master's time grid (t_(n+1) - t_n, off by an ulp)
/// takes no extra step, a duration 1.5 steps long takes two, and `integrate` reports how
/// many it took.
#[test]
fn issue_15_substeps_is_the_smallest_sufficient_count() {
    let h = 1e-4;
    let cases = [
        (1e-2, 100),                // an exact multiple
        (1e-2 * (1.0 + 1e-9), 100), // a rounding error over it: no extra step
        (1e-2 * (1.0 - 1e-9), 100), // under it
        (1e-2 * (1.0 + 1e-4), 101), // a real excess takes one more
        (1.5e-4, 2),
        (1e-5, 1),
        (0.0, 1),
        (-3e-4, 1), // a negative duration still takes one step (integrate refuses it)
    ];
    for (duration, expected) in cases {
        assert_eq!(
            substeps(duration, h),
            expected,
            "{duration} s in steps of {h} s"
        );
    }
    // On the grid t_n = n h the intervals differ from h by an ulp of t: one step each.
    let grid: Vec<f64> = (0..=145_000).map(|n| n as f64 * h).collect();
    assert!(grid.windows(2).all(|t| substeps(t[1] - t[0], h) == 1));

    let model = Model::dual_v();
    for (duration, expected) in [(2.5e-4, 3), (4e-4, 4), (0.0, 1)] {
        let mut state = start();
        let steps = integrate(
            &model,
            &mut Data::new(),
            &mut state,
            &Joints::zeros(),
            duration,
            h,
        );
        assert_eq!(steps, Ok(expected), "{duration} s");
    }
}

/// Issue 15: `integrate` refuses a duration that is negative or not finite and a step that
/// is not positive or not finite, naming the input and leaving the state alone; a zero
/// duration is a valid no-op.
#[test]
fn issue_15_integrate_refuses_bad_durations_and_steps() {
    let model = Model::dual_v();
    let tau = Joints::new(1.0, -2.0, 0.5, 0.0);
    let bad = [
        (-1e-3, 1e-4),
        (f64::NAN, 1e-4),
        (f64::INFINITY, 1e-4),
        (1e-3, 0.0),
        (1e-3, -1e-4),
        (1e-3, f64::NAN),
        (1e-3, f64::INFINITY),
    ];
    for (duration, max_step) in bad {
        let mut state = start();
        let result = integrate(
            &model,
            &mut Data::new(),
            &mut state,
            &tau,
            duration,
            max_step,
        );
        assert_eq!(
            result,
            Err(Error::NonFinite {
                what: Input::IntegrationStep
            }),
            "duration {duration}, max_step {max_step}"
        );
        assert_eq!(state, start(), "duration {duration}, max_step {max_step}");
    }
    let mut state = start();
    assert_eq!(
        integrate(&model, &mut Data::new(), &mut state, &tau, 0.0, 1e-4),
        Ok(1)
    );
    assert_eq!(state, start());
}

/// Issue 15 (`Data::holds`' two `&&` -> `||` survived): the first RK4 stage is reused only
/// when both the pose and the rate are the workspace's; a step from the workspace's pose at
/// another rate, from another pose at its rate, or from a new workspace's zero state, is
/// the same as with a fresh workspace.
#[test]
fn issue_15_the_first_stage_is_reused_only_for_the_same_pose_and_rate() {
    let model = Model::dual_v();
    let tau = Joints::new(3.0, -1.0, 2.0, 0.5);
    let here = start();
    let mut warm = Data::new();
    warm.update(&model, &here.pose, &here.rate).unwrap();
    let other_rate = PlantState {
        pose: here.pose,
        rate: Pose::new(-0.1, 0.4, 0.7),
    };
    let other_pose = PlantState {
        pose: Pose::new(0.0, 0.01, -0.03),
        rate: here.rate,
    };
    for state in [other_rate, other_pose] {
        let mut reused = warm.clone();
        let got = rk4_step(&model, &mut reused, &state, &tau, 1e-3).unwrap();
        let want = rk4_step(&model, &mut Data::new(), &state, &tau, 1e-3).unwrap();
        assert_eq!(got, want, "from {state:?}");
    }
    assert!(!Data::new().holds(&Pose::zeros(), &Pose::zeros()));
}
