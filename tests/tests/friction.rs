//! Issue 15: the joint friction law against its formula written out here, and the plant's
//! energy balance with friction, dE/dt = (tau - tau_f(qdot)) . qdot.

use dualv_model::dynamics::{forward_dynamics, friction_torque, kinetic_energy, potential_energy};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Joints, Model, Pose};
use dualv_tests::strategies::{config, model_pose, task_rate};
use proptest::prelude::*;

/// The documented law, per joint: b w + c tanh(w / v) [N m] (params.rs, Drive).
fn friction_formula(model: &Model, qdot: &Joints) -> Joints {
    let (b, c, v) = (
        model.drive.viscous_friction,
        model.drive.coulomb_friction,
        model.drive.coulomb_smoothing,
    );
    qdot.map(|w| b * w + c * ((w / v).exp() - (-w / v).exp()) / ((w / v).exp() + (-w / v).exp()))
}

fn with_friction(mut model: Model, viscous: f64, coulomb: f64, smoothing: f64) -> Model {
    model.drive.viscous_friction = viscous;
    model.drive.coulomb_friction = coulomb;
    model.drive.coulomb_smoothing = smoothing;
    model.validate().expect("friction parameters are valid");
    model
}

fn energy(model: &Model, data: &Data) -> f64 {
    kinetic_energy(model, data) + potential_energy(model, data)
}

proptest! {
    #![proptest_config(config(512))]

    /// friction_torque is b w + c tanh(w / v), at speeds around and well above the
    /// smoothing speed v (where tanh(w / v) and, say, tanh(w v) differ by order 1).
    #[test]
    fn friction_torque_follows_its_formula(
        w in proptest::array::uniform4(-3.0..3.0f64),
        viscous in 0.0..2.0f64, coulomb in 0.0..5.0f64, smoothing in 0.01..1.0f64,
    ) {
        let model = with_friction(Model::dual_v(), viscous, coulomb, smoothing);
        let qdot = Joints::from_row_slice(&w);
        let expected = friction_formula(&model, &qdot);
        let got = friction_torque(&model, &qdot);
        // tanh written with exp is accurate to a few ulp for |w / v| < 300.
        prop_assert!((got - expected).amax() < 1e-12 * (1.0 + expected.amax()), "{got:?} vs {expected:?}");
    }
}

proptest! {
    #![proptest_config(config(128))]

    /// The plant's dynamics dissipate exactly the friction power: with Xddot from forward
    /// dynamics under torque tau, d/dt (T + V) = (tau - tau_f(qdot)) . qdot, tau_f from the
    /// formula above. dE/dt is a Richardson-extrapolated central difference along
    /// X + Xdot t + Xddot t^2/2 (the energy's first derivative depends on X, Xdot, Xddot
    /// only), accurate to ~1e-10 W; friction power here is 0.1-10 W.
    #[test]
    fn plant_dissipates_the_friction_power(
        (model, x) in model_pose(), xdot in task_rate(),
        tau in proptest::array::uniform4(-20.0..20.0f64),
        viscous in 0.0..1.0f64, coulomb in 0.5..3.0f64, smoothing in 0.02..0.5f64,
    ) {
        let model = with_friction(model, viscous, coulomb, smoothing);
        let tau = Joints::from_row_slice(&tau);
        let data = updated(&model, &x, &xdot);
        let xddot = forward_dynamics(&model, &data, &tau).unwrap();
        let e = |t: f64| energy(&model, &updated(&model, &(x + xdot * t + xddot * (t * t / 2.0)), &(xdot + xddot * t)));
        let central = |h: f64| (e(h) - e(-h)) / (2.0 * h);
        let de_dt = (4.0 * central(1e-4) - central(2e-4)) / 3.0;
        let expected = (tau - friction_formula(&model, &data.qdot)).dot(&data.qdot);
        prop_assert!((de_dt - expected).abs() < 1e-6 * (1.0 + expected.abs()),
            "dE/dt = {de_dt} W but (tau - tau_f) . qdot = {expected} W");
    }
}

/// Integrated over 50 ms of RK4 steps (the plant FMU's integrator), the energy lost
/// equals the work of torque minus friction, by Simpson's rule on the step points.
/// RK4 at 1e-4 s and Simpson's O(h^4) error keep the balance to ~1e-9 J of ~0.5 J.
#[test]
fn rk4_plant_energy_balance_with_friction() {
    let model = with_friction(Model::dual_v(), 0.3, 1.5, 0.05);
    let tau = Joints::new(4.0, -3.0, 2.0, -1.0);
    let h = 1e-4;
    let mut data = Data::new();
    let mut state = PlantState {
        pose: Pose::new(0.01, -0.02, 0.05),
        rate: Pose::new(0.3, 0.2, -1.0),
    };
    data.update(&model, &state.pose, &state.rate).unwrap();
    let power = |data: &Data| (tau - friction_formula(&model, &data.qdot)).dot(&data.qdot);
    let e0 = energy(&model, &data);
    let mut samples = vec![power(&data)];
    for _ in 0..500 {
        state = rk4_step(&model, &mut data, &state, &tau, h).unwrap();
        samples.push(power(&data));
    }
    let work: f64 = samples
        .windows(3)
        .step_by(2)
        .map(|p| h / 3.0 * (p[0] + 4.0 * p[1] + p[2]))
        .sum();
    let change = energy(&model, &data) - e0;
    assert!(
        (change - work).abs() < 1e-7 * (1.0 + work.abs()),
        "energy changed by {change} J but the net work is {work} J"
    );
}

fn updated(model: &Model, x: &Pose, xdot: &Pose) -> Data {
    let mut data = Data::new();
    data.update(model, x, xdot)
        .expect("generated poses are reachable");
    data
}

/// Issue 15: a drive with only viscous or only Coulomb friction still has that friction
/// (the frictionless shortcut must need both coefficients zero: a mutation run found
/// `&&` turned into `||` unnoticed, since every test had both on).
#[test]
fn issue_15_one_friction_law_alone_is_not_dropped() {
    let qdot = Joints::new(0.7, -1.3, 0.02, -0.004);
    for (viscous, coulomb) in [(0.4, 0.0), (0.0, 2.0), (0.0, 0.0)] {
        let model = with_friction(Model::dual_v(), viscous, coulomb, 0.01);
        let expected = friction_formula(&model, &qdot);
        let got = friction_torque(&model, &qdot);
        assert!(
            (got - expected).amax() < 1e-12 * (1.0 + expected.amax()),
            "viscous {viscous}, Coulomb {coulomb}: {got:?} vs {expected:?}"
        );
        assert_eq!(expected.amax() == 0.0, viscous == 0.0 && coulomb == 0.0);
    }
}
