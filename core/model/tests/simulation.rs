//! The RK4 plant: fourth-order accurate, energy-conserving without torque or friction, and
//! the reuse of the first stage changes nothing.

use dualv_model::dynamics::kinetic_energy;
use dualv_model::simulation::{integrate, rk4_step, PlantState};
use dualv_model::{Data, Joints, Model, Pose};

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
