//! `Tracker::prepare_next`, which the drive runtime calls after sending a torque (issue 10):
//! it prepares the upcoming tick, not another, and the run is the same bits with it as
//! without it, on the reference program and on a non-default geometry with the measured
//! angles off the reference (so that the PD and the filters act).

use dualv_control::{Controller, ControllerConfig, Reference, Tracker};
use dualv_model::{inverse_kinematics, Joints, Model};
use dualv_trajectory::{Program, Timing};

fn tracker(model: &Model) -> Tracker {
    let config = ControllerConfig::for_model(model).unwrap();
    let program = Program::reference(Timing::PROPOSED).unwrap();
    Tracker::new(program, Controller::new(model.clone(), config).unwrap())
}

/// A Dual-V with its geometry moved off its symmetry (terms that cancel on the default
/// layout do not here).
fn asymmetric() -> Model {
    let mut model = Model::dual_v();
    model.chains[0].base[0] += 0.013;
    model.chains[2].attachment[1] += 0.004;
    model.validate().unwrap();
    model
}

fn run_both(model: &Model, ticks: usize) {
    let (mut plain, mut prepared) = (tracker(model), tracker(model));
    let q0 = inverse_kinematics(model, &plain.program().start_pose()).unwrap();
    plain.start(&q0).unwrap();
    prepared.start(&q0).unwrap();
    for k in 0..ticks {
        prepared.prepare_next();
        let upcoming = Reference::from(prepared.upcoming());
        assert!(
            prepared.controller().is_prepared_for(&upcoming),
            "tick {k}: prepare_next did not prepare the upcoming tick"
        );
        // The robot near its reference, off it by up to 0.2 mm and 2 mrad, changing every
        // tick (the four angles of one pose: a redundant measurement must be consistent).
        let mut pose = plain.upcoming().pose;
        let s = (k as f64 * 0.01).sin();
        pose.x += 2e-4 * s;
        pose.y -= 1e-4 * s;
        pose.z += 2e-3 * (k as f64 * 0.013).cos();
        let q: Joints = inverse_kinematics(model, &pose).unwrap();
        let a = *plain.tick(&q).unwrap();
        let b = *prepared.tick(&q).unwrap();
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "tick {k}");
        assert!(
            !prepared.controller().is_prepared_for(&upcoming),
            "tick {k}: a preparation serves one tick"
        );
    }
    assert_eq!(plain.snapshot(), prepared.snapshot());
}

#[test]
fn issue_10_prepare_next_gives_the_same_bits_on_the_dual_v() {
    let model = Model::dual_v();
    let ticks = (tracker(&model).program().duration() / 1e-4) as usize;
    run_both(&model, ticks);
}

#[test]
fn issue_10_prepare_next_gives_the_same_bits_on_an_asymmetric_geometry() {
    run_both(&asymmetric(), 20_000);
}
