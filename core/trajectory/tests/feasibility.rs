//! Feasibility of programs against the model.

use core::f64::consts::PI;

use dualv_model::{dynamics, Data, Model};
use dualv_trajectory::feasibility::{self, Limit, Limits};
use dualv_trajectory::{Program, Timing};

/// The reference experiment is feasible with both of the paper's timings and the C3 law.
#[test]
fn reference_program_is_feasible_in_both_timings() {
    let model = Model::dual_v();
    for timing in [
        Timing::Classical,
        Timing::PROPOSED,
        Timing::TrapezoidC3 { blend: 0.1 },
    ] {
        let p = Program::reference(timing).unwrap();
        let report = feasibility::check(&p, &model, &Limits::for_model(&model))
            .unwrap_or_else(|v| panic!("{timing}: {v}"));
        assert_eq!(report.summaries.len(), p.segments().len());
        // Printable.
        assert!(report.to_string().contains("feasible within the limits"));
    }
}

/// The summary's peaks agree with values obtained independently: the circle's speed under
/// the classical timing is r 2 pi / T, and the peak torque is the model's minimum-norm
/// torque at the reported time.
#[test]
fn summary_peaks_agree_with_independent_values() {
    let model = Model::dual_v();
    let p = Program::reference(Timing::Classical).unwrap();
    let report = feasibility::assess(&p, &model, &Limits::for_model(&model));
    let circle = report
        .summaries
        .iter()
        .find(|s| s.label == "circle")
        .unwrap();
    assert!((circle.peak_speed - 0.04 * 2.0 * PI / 0.5).abs() < 1e-12);
    assert!((circle.peak_acceleration - 0.04 * (2.0 * PI / 0.5f64).powi(2)).abs() < 1e-9);

    let s = p.sample(circle.peak_torque_time);
    let mut data = Data::new();
    data.update(&model, &s.pose, &s.velocity).unwrap();
    let tau = dynamics::inverse_dynamics(&model, &data, &s.acceleration).unwrap();
    assert!((tau.amax() - circle.peak_torque).abs() < 1e-9);
    // The proposed timing needs a higher cruise speed (2 pi / (T - tau)) to finish in T.
    let proposed = feasibility::assess(
        &p.retimed(Timing::PROPOSED).unwrap(),
        &model,
        &Limits::for_model(&model),
    );
    let c2 = proposed
        .summaries
        .iter()
        .find(|s| s.label == "circle")
        .unwrap();
    assert!((c2.peak_speed - 0.04 * 2.0 * PI / 0.4).abs() < 1e-9);
}

/// Tight limits are reported with the segment, time, pose and the limit itself.
#[test]
fn tight_limits_name_segment_time_pose_and_limit() {
    let model = Model::dual_v();
    let p = Program::reference(Timing::PROPOSED).unwrap();
    let limits = Limits {
        torque: 5.0,
        ..Limits::for_model(&model)
    };
    let v = feasibility::check(&p, &model, &limits).unwrap_err();
    match v.limit {
        Limit::Torque { value, max, .. } => {
            assert_eq!(max, 5.0);
            assert!(value.abs() > 5.0);
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(p.segments()[v.segment].kind(), "shape");
    assert!(p.segments()[v.segment].start_time <= v.time);
    assert!((v.pose - p.sample(v.time).pose).amax() < 1e-12);
    let msg = v.to_string();
    assert!(msg.contains("N m beyond 5 N m"), "{msg}");

    let limits = Limits {
        joint_speed: 1.0,
        ..Limits::for_model(&model)
    };
    let v = feasibility::check(&p, &model, &limits).unwrap_err();
    assert!(matches!(v.limit, Limit::JointSpeed { .. }), "{v}");
    let limits = Limits {
        min_transmission: 0.95,
        ..Limits::for_model(&model)
    };
    assert!(matches!(
        feasibility::check(&p, &model, &limits).unwrap_err().limit,
        Limit::Transmission { .. }
    ));
    let limits = Limits {
        min_singular_value: 5.0,
        ..Limits::for_model(&model)
    };
    assert!(matches!(
        feasibility::check(&p, &model, &limits).unwrap_err().limit,
        Limit::SingularValue { .. }
    ));
    let limits = Limits {
        step: 0.0,
        ..Limits::for_model(&model)
    };
    assert!(matches!(
        feasibility::check(&p, &model, &limits).unwrap_err().limit,
        Limit::InvalidLimits
    ));
}

proptest::proptest! {
    #![proptest_config(dualv_trajectory::strategies::config(32))]

    /// The shared strategy's shapes are inside the workspace: a program through any of
    /// them, with any timing, is feasible under the default limits.
    #[test]
    fn strategy_shapes_are_feasible(
        spec in dualv_trajectory::strategies::shape_spec(),
        timing in dualv_trajectory::strategies::timing(0.5),
    ) {
        let model = Model::dual_v();
        let program = dualv_trajectory::ProgramSpec {
            name: None,
            start: [0.0, 0.0, 0.0],
            segments: vec![
                dualv_trajectory::SegmentSpec::Move { duration: 1.0, to: None, label: None },
                dualv_trajectory::SegmentSpec::Shape { duration: 0.5, shape: spec, label: None },
                dualv_trajectory::SegmentSpec::Move { duration: 1.0, to: Some([0.0, 0.0, 0.0]), label: None },
            ],
        };
        let program = Program::build(&program, timing).unwrap();
        let limits = Limits { step: 1e-3, ..Limits::for_model(&model) };
        if let Err(v) = feasibility::check(&program, &model, &limits) {
            proptest::prop_assert!(false, "{v}");
        }
    }
}

/// cargo-mutants (issue 15): `Report::is_feasible` returning true survived, as no test asked
/// an infeasible report. With a torque limit below the reference program's peak it is not
/// feasible; with the model's limits it is.
#[test]
fn issue_15_is_feasible_says_whether_a_limit_is_broken() {
    let model = Model::dual_v();
    let p = Program::reference(Timing::PROPOSED).unwrap();
    let limits = Limits::for_model(&model);
    let report = feasibility::assess(&p, &model, &limits);
    assert!(report.is_feasible() && report.violations.is_empty());
    let tight = Limits {
        torque: 0.1,
        ..limits
    };
    let report = feasibility::assess(&p, &model, &tight);
    assert!(!report.violations.is_empty(), "0.1 N m must be too little");
    assert!(!report.is_feasible());
}
