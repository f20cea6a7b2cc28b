//! Bad input never panics: invalid options are refused when the controller is built, and
//! bad measurements put it in a fault state with zero torque and a readable reason.

use dualv_control::{ConfigError, Controller, ControllerConfig, Fault, Reference, Status, Tracker};
use dualv_model::{inverse_kinematics, Joints, Model, Pose};
use dualv_trajectory::{Program, Timing};

fn default_config() -> ControllerConfig {
    ControllerConfig::for_model(&Model::dual_v()).unwrap()
}

fn started_at(pose: Pose) -> (Controller, Joints) {
    let model = Model::dual_v();
    let mut c = Controller::new(model.clone(), default_config()).unwrap();
    let q = inverse_kinematics(&model, &pose).unwrap();
    c.start(&q, &Reference::at_rest(pose)).unwrap();
    (c, q)
}

/// A way to spoil a valid value, and the message that must say what is wrong.
type Spoiler = (fn(&mut ControllerConfig), &'static str);

#[test]
fn invalid_options_are_refused_with_the_field_name() {
    let model = Model::dual_v();
    let cases: [Spoiler; 5] = [
        (
            |c| c.kp[2] = -1.0,
            "kp[3]: expected finite and >= 0 but was -1",
        ),
        (
            |c| c.kd = Joints::repeat(f64::NAN),
            "kd[1]: expected finite and >= 0 but was NaN",
        ),
        (
            |c| c.period = 0.0,
            "period: expected finite and > 0 but was 0",
        ),
        (
            |c| c.velocity_cutoff = 6000.0,
            "velocity_cutoff: expected below the Nyquist frequency 5000 Hz but was 6000 Hz",
        ),
        (
            |c| c.torque_limit = -5.0,
            "torque_limit: expected finite and > 0 but was -5",
        ),
    ];
    for (spoil, message) in cases {
        let mut config = default_config();
        spoil(&mut config);
        let err = Controller::new(model.clone(), config).unwrap_err();
        assert_eq!(err.to_string(), message);
    }
    let mut bad_model = Model::dual_v();
    bad_model.plate.mass = -1.0;
    assert!(matches!(
        Controller::new(bad_model, default_config()),
        Err(ConfigError::Model(_))
    ));
}

#[test]
fn tick_before_start_is_refused() {
    let model = Model::dual_v();
    let mut c = Controller::new(model.clone(), default_config()).unwrap();
    let q = inverse_kinematics(&model, &model.home_pose()).unwrap();
    assert_eq!(
        c.tick(&q, &Reference::at_rest(model.home_pose()))
            .unwrap_err(),
        Fault::NotStarted
    );
}

#[test]
fn starting_far_from_the_first_pose_is_refused() {
    let model = Model::dual_v();
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let controller = Controller::new(model.clone(), default_config()).unwrap();
    let mut tracker = Tracker::new(program, controller);
    let q = inverse_kinematics(&model, &Pose::new(0.05, 0.0, 0.0)).unwrap();
    let err = tracker.start(&q).unwrap_err();
    assert!(matches!(err, Fault::StartTooFar { .. }), "{err:?}");
    assert!(err.to_string().contains("refusing to start"), "{err}");
    assert_eq!(tracker.status(), Status::Idle);
}

#[test]
fn nan_measurement_faults_with_zero_torque() {
    let (mut c, q) = started_at(Pose::new(0.01, 0.0, 0.0));
    let reference = Reference::at_rest(Pose::new(0.011, 0.0, 0.0));
    let out = c.tick(&q, &reference).unwrap();
    assert!(out.torque.norm() > 0.0, "a 1 mm offset must produce torque");
    let mut bad = q;
    bad[3] = f64::NAN;
    assert_eq!(
        c.tick(&bad, &reference).unwrap_err(),
        Fault::NonFiniteMeasurement { joint: 3 }
    );
    assert_eq!(c.output().torque, Joints::zeros());
    // The fault latches: a good measurement does not silently resume.
    assert!(matches!(
        c.tick(&q, &reference),
        Err(Fault::NonFiniteMeasurement { joint: 3 })
    ));
    assert_eq!(
        c.fault().unwrap().to_string(),
        "measured angle of joint 4 is not finite"
    );
    c.reset();
    assert_eq!(c.status(), Status::Idle);
}

#[test]
fn tracking_error_beyond_the_limit_faults() {
    let (mut c, q) = started_at(Pose::zeros());
    // The reference jumps 5 cm away: joint errors of ~0.15 rad > 0.1 rad.
    let err = c
        .tick(&q, &Reference::at_rest(Pose::new(0.05, 0.0, 0.0)))
        .unwrap_err();
    assert!(
        matches!(err, Fault::TrackingError { limit, .. } if limit == 0.1),
        "{err:?}"
    );
    assert_eq!(c.output().torque, Joints::zeros());
}

#[test]
fn inconsistent_encoders_fault_through_forward_kinematics() {
    let (mut c, mut q) = started_at(Pose::zeros());
    q[1] += 0.02; // within the tracking limit, but not a pose the mechanism can take
    let err = c.tick(&q, &Reference::at_rest(Pose::zeros())).unwrap_err();
    assert!(matches!(err, Fault::ForwardKinematics(_)), "{err:?}");
    assert!(err.to_string().contains("inconsistent"), "{err}");
}

#[test]
fn unreachable_reference_faults() {
    let (mut c, q) = started_at(Pose::zeros());
    let err = c
        .tick(&q, &Reference::at_rest(Pose::new(0.6, 0.0, 0.0)))
        .unwrap_err();
    assert!(matches!(err, Fault::Reference(_)), "{err:?}");
}

#[test]
fn saturation_scales_all_joints_alike() {
    let model = Model::dual_v();
    let mut config = default_config();
    config.torque_limit = 1.0;
    let mut c = Controller::new(model.clone(), config).unwrap();
    let q = inverse_kinematics(&model, &Pose::zeros()).unwrap();
    c.start(&q, &Reference::at_rest(Pose::zeros())).unwrap();
    let out = *c
        .tick(&q, &Reference::at_rest(Pose::new(0.005, 0.003, 0.0)))
        .unwrap();
    assert!(out.saturation_scale < 1.0);
    assert!((out.torque.amax() - 1.0).abs() < 1e-12);
    // Same direction as the unsaturated projected torque, and still free of internal force.
    let unsaturated = out.torque / out.saturation_scale;
    assert!(unsaturated.amax() > 1.0);
    assert!(out.internal_sent < 1e-12);
}

/// cargo-mutants (issue 15): `Controller::model` returning `Model::default()` survived,
/// since every test builds the controller on the default Dual-V. The controller FMU takes
/// the desired joint angles from this model, so a mechanism loaded from a parameter file
/// must be the one it returns.
#[test]
fn issue_15_the_controller_keeps_the_model_it_was_built_with() {
    let mut model = Model::dual_v();
    model.plate.mass *= 1.5;
    model.chains[1].crank.length += 0.01;
    let config = ControllerConfig::for_model(&model).unwrap();
    let c = Controller::new(model.clone(), config).unwrap();
    assert_eq!(c.model(), &model);
    assert_ne!(c.model(), &Model::dual_v());
    assert_eq!(c.config(), &config);
}
