//! What one tick computes, property by property: the torque from its feedback and
//! feedforward parts, the feedforward model the options select, the Cartesian error, the
//! inclusive start and tracking limits, and the warm start of the forward kinematics. Each
//! test was added for a mutant cargo-mutants found alive (issue 15).

use dualv_control::{Controller, ControllerConfig, Fault, Feedforward, Reference};
use dualv_model::dynamics::{paper_torques, PaperFidelity};
use dualv_model::kinematics::wrap_angle;
use dualv_model::{inverse_kinematics, Data, Joints, Model, Pose};

/// A reference moving from rest: X_d(t) = home + A (1 - cos(w t)), with its derivatives.
fn moving_from_rest(model: &Model, t: f64) -> Reference {
    let w = 2.0 * std::f64::consts::PI * 2.0;
    let amplitude = Pose::new(0.02, -0.015, 0.05);
    Reference {
        pose: model.home_pose() + amplitude * (1.0 - (w * t).cos()),
        velocity: amplitude * (w * (w * t).sin()),
        acceleration: amplitude * (w * w * (w * t).cos()),
    }
}

/// A controller started at rest on the first pose of [`moving_from_rest`], measured exactly.
fn started_on_the_motion(model: &Model, config: ControllerConfig) -> Controller {
    let first = moving_from_rest(model, 0.0);
    started(
        model,
        config,
        &inverse_kinematics(model, &first.pose).unwrap(),
        &first,
    )
}

fn started(model: &Model, config: ControllerConfig, q: &Joints, first: &Reference) -> Controller {
    let mut c = Controller::new(model.clone(), config).unwrap();
    c.start(q, first).unwrap();
    c
}

/// q_d at `pose`, at rest, computed as the controller computes it (through [`Data`]).
fn desired_joints(model: &Model, pose: &Pose) -> Joints {
    let mut d = Data::new();
    d.update(model, pose, &Pose::zeros()).unwrap();
    d.q
}

/// The largest |wrap(q_d - q)| over the joints, as the controller measures distances.
fn largest_distance(q_d: &Joints, q: &Joints) -> f64 {
    (0..4)
        .map(|j| wrap_angle(q_d[j] - q[j]).abs())
        .fold(0.0, f64::max)
}

/// Equal to rounding: the same sums in another order.
fn assert_close(actual: &Joints, expected: &Joints, what: &str) {
    assert!(
        (actual - expected).norm() < 1e-12,
        "{what}: {actual:?} vs {expected:?}"
    );
}

/// Without projection or saturation the torque is feedback + feedforward, both non-zero.
#[test]
fn issue_15_torque_is_feedback_plus_feedforward() {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.projection = false;
    config.torque_limit = 1e9;
    let mut c = started_on_the_motion(&model, config);
    let reference = moving_from_rest(&model, 0.05);
    // Measured 1 mm and 5 mrad off the reference: the PD part works too.
    let measured = reference.pose + Pose::new(1e-3, 0.0, 5e-3);
    let out = c
        .tick(&inverse_kinematics(&model, &measured).unwrap(), &reference)
        .unwrap();
    assert!(
        out.feedback.norm() > 1.0 && out.feedforward.norm() > 0.1,
        "{out:?}"
    );
    assert_eq!(out.saturation_scale, 1.0);
    assert_close(&out.torque, &(out.feedback + out.feedforward), "torque");
}

/// `Paper` feeds tau_1 + tau_2 + tau_3 forward and `PaperNoTau3` leaves tau_3 out.
#[test]
fn issue_15_paper_feedforward_follows_the_fidelity_option() {
    let model = Model::dual_v();
    let reference = moving_from_rest(&model, 0.07);
    let mut desired = Data::new();
    desired
        .update(&model, &reference.pose, &reference.velocity)
        .unwrap();
    let torques = paper_torques(&model, &desired, &reference.acceleration).unwrap();
    let with = torques.total(PaperFidelity::WithTau3);
    let without = torques.total(PaperFidelity::WithoutTau3);
    assert!((with - without).norm() > 1e-3, "tau_3 must matter here");
    for (option, expected) in [
        (Feedforward::Paper, with),
        (Feedforward::PaperNoTau3, without),
    ] {
        let mut config = ControllerConfig::for_model(&model).unwrap();
        config.feedforward = option;
        let q = inverse_kinematics(&model, &reference.pose).unwrap();
        let mut c = started(&model, config, &q, &reference);
        let out = c.tick(&q, &reference).unwrap();
        assert_close(&out.feedforward, &expected, &format!("{option:?}"));
    }
}

/// The Cartesian error is X_d minus the pose measured through the forward kinematics.
#[test]
fn issue_15_cartesian_error_is_reference_minus_measured_pose() {
    let model = Model::dual_v();
    let reference = Reference::at_rest(model.home_pose() + Pose::new(0.01, 0.02, 0.1));
    let offset = Pose::new(2e-3, -1e-3, 4e-3);
    let q = inverse_kinematics(&model, &(reference.pose + offset)).unwrap();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.start_tolerance = 0.1;
    let mut c = started(&model, config, &q, &reference);
    let out = c.tick(&q, &reference).unwrap();
    assert!(
        (out.cartesian_error + offset).norm() < 1e-12,
        "{:?} vs {:?}",
        out.cartesian_error,
        -offset
    );
}

/// start_tolerance and max_joint_error are the largest accepted distances: a robot exactly
/// at the limit starts and runs.
#[test]
fn issue_15_start_and_tracking_limits_accept_a_distance_equal_to_them() {
    let model = Model::dual_v();
    let reference = Reference::at_rest(model.home_pose());
    let q_d = desired_joints(&model, &reference.pose);
    let q = inverse_kinematics(&model, &(reference.pose + Pose::new(1e-3, 2e-3, 5e-3))).unwrap();
    let limit = largest_distance(&q_d, &q);
    assert!(limit > 1e-4, "the measured pose must be off: {limit}");
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.start_tolerance = limit;
    config.max_joint_error = limit;
    let mut c = Controller::new(model.clone(), config).unwrap();
    c.start(&q, &reference)
        .expect("a start exactly at start_tolerance is accepted");
    c.tick(&q, &reference)
        .expect("a joint error exactly at max_joint_error is accepted");
}

/// A start refused as too far names the first of the joints farthest from the reference.
#[test]
fn issue_15_start_too_far_names_the_first_of_equally_far_joints() {
    let model = Model::dual_v();
    let reference = Reference::at_rest(model.home_pose());
    let q_d = desired_joints(&model, &reference.pose);
    // Joints 1 and 4 both 0.25 rad off, exactly (the sums stay in the binade of q_d).
    let mut q = q_d;
    q[0] += 0.25;
    q[3] -= 0.25;
    for j in [0, 3] {
        assert_eq!(wrap_angle(q_d[j] - q[j]).abs(), 0.25, "joint {}", j + 1);
    }
    let mut c =
        Controller::new(model.clone(), ControllerConfig::for_model(&model).unwrap()).unwrap();
    match c.start(&q, &reference) {
        Err(Fault::StartTooFar {
            joint, distance, ..
        }) => assert_eq!((joint, distance), (0, 0.25)),
        other => panic!("expected StartTooFar, got {other:?}"),
    }
}

/// The forward kinematics starts from the pose extrapolated from the last two ticks, about
/// Xddot h^2 off, so that a smooth motion converges in two Gauss-Newton iterations a tick
/// (from the last pose alone, Xdot h off, it takes three).
#[test]
fn issue_15_warm_start_lets_a_smooth_motion_converge_in_two_iterations() {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.fk.max_iterations = 2;
    let period = config.period;
    let mut c = started_on_the_motion(&model, config);
    let mut fastest: f64 = 0.0;
    for n in 0..2000 {
        let reference = moving_from_rest(&model, n as f64 * period);
        fastest = fastest.max(reference.velocity.norm());
        let q = inverse_kinematics(&model, &reference.pose).unwrap();
        if let Err(f) = c.tick(&q, &reference) {
            panic!("tick {n}: {f}");
        }
    }
    assert!(
        fastest > 0.2,
        "the motion must be fast enough to tell: {fastest}"
    );
}
