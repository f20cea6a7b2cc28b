//! Issue 15: the gravity wrench g(X) is the gradient of the potential energy V(X), for
//! gravity along either axis as well as oblique, on perturbed models.
//!
//! g holds the mechanism still against gravity, so in static equilibrium the actuator power
//! (Jm^T tau) . Xdot = g . Xdot equals dV/dt = grad V . Xdot for every Xdot: g = grad V.
//! V is summed body by body from the centres of mass (`potential_energy`), independently of
//! the Jacobians that g is built from. A robot mounted with its x axis vertical has gravity
//! (+-9.81, 0): the fast form's "is there gravity" shortcut must see a vertical x as well
//! as a vertical y (a mutation run found `gvec.x != 0.0` turned into `==` unnoticed, since
//! every test's gravity had a y component).

use dualv_model::dynamics::{potential_energy, TaskDynamics};
use dualv_model::{Data, Model, Pose};
use dualv_tests::strategies::{config, model_pose};
use proptest::prelude::*;

/// Gravity vectors [m/s^2]: along each axis both ways, and one oblique.
const GRAVITIES: [[f64; 2]; 5] = [
    [9.81, 0.0],
    [-9.81, 0.0],
    [0.0, 9.81],
    [0.0, -9.81],
    [5.0, -8.4],
];

fn updated(model: &Model, x: &Pose) -> Data {
    let mut data = Data::new();
    data.update(model, x, &Pose::zeros())
        .expect("generated poses are reachable");
    data
}

/// grad V at `x` by central differences Richardson-extrapolated to O(h^4) [N, N, N m].
fn potential_gradient(model: &Model, x: &Pose) -> Pose {
    let v = |p: &Pose| potential_energy(model, &updated(model, p));
    let mut gradient = Pose::zeros();
    for k in 0..3 {
        let central = |h: f64| {
            let mut step = Pose::zeros();
            step[k] = h;
            (v(&(x + step)) - v(&(x - step))) / (2.0 * h)
        };
        let h = 1e-4;
        gradient[k] = (4.0 * central(h / 2.0) - central(h)) / 3.0;
    }
    gradient
}

proptest! {
    #![proptest_config(config(64))]

    /// Both forms of g equal grad V for gravity along +-x, +-y and oblique. V is of order
    /// 10 J, so the rounding of the difference quotient is ~eps 10 / h ~ 1e-11 N and the
    /// truncation O(h^4) smaller still; g is of order 10-50 N, so 1e-7 relative catches any
    /// missing body or sign and leaves the differences room.
    #[test]
    fn issue_15_gravity_wrench_is_the_potential_gradient((model, x) in model_pose()) {
        for gravity in GRAVITIES {
            let mut model = model.clone();
            model.gravity = gravity;
            let data = updated(&model, &x);
            let expected = potential_gradient(&model, &x);
            let scale = 1.0 + expected.amax();
            let fast = TaskDynamics::compute(&model, &data).gravity;
            let reference = TaskDynamics::compute_body_by_body(&model, &data).gravity;
            prop_assert!((fast - expected).amax() < 1e-7 * scale,
                "gravity {gravity:?}: fast g = {fast:?}, grad V = {expected:?}");
            prop_assert!((reference - expected).amax() < 1e-7 * scale,
                "gravity {gravity:?}: body-by-body g = {reference:?}, grad V = {expected:?}");
        }
    }
}

/// Without gravity there is no gravity wrench, and V is the same everywhere.
#[test]
fn issue_15_no_gravity_no_wrench() {
    let model = Model::dual_v();
    for x in [Pose::new(0.03, -0.05, 0.2), Pose::new(-0.06, 0.02, -0.1)] {
        let data = updated(&model, &x);
        assert_eq!(TaskDynamics::compute(&model, &data).gravity, Pose::zeros());
        assert_eq!(potential_energy(&model, &data), 0.0);
    }
}
