//! Programs: C2 continuity in task and joint space across every join and inside every
//! segment for the proposed timings, the classical timing's jumps, and sampling.

mod common;

use core::f64::consts::PI;

use dualv_formats::ProgramSpecFiles;
use dualv_model::{Model, Pose};
use dualv_trajectory::strategies::{c2_timing, config, shape_spec};
use dualv_trajectory::{Motion, Program, ProgramSpec, SegmentSpec, ShapeSpec, Timing};
use proptest::prelude::*;

/// rest, then for each shape: move to it, run it, rest; then move home and rest.
fn program_of(shapes: &[(ShapeSpec, f64)]) -> ProgramSpec {
    let mut segments = vec![SegmentSpec::Rest {
        duration: 0.2,
        label: None,
    }];
    for (shape, duration) in shapes {
        segments.push(SegmentSpec::Move {
            duration: 0.6,
            to: None,
            label: None,
        });
        segments.push(SegmentSpec::Shape {
            duration: *duration,
            shape: shape.clone(),
            label: None,
        });
        segments.push(SegmentSpec::Rest {
            duration: 0.2,
            label: None,
        });
    }
    segments.push(SegmentSpec::Move {
        duration: 0.6,
        to: Some([0.0, 0.0, 0.0]),
        label: None,
    });
    segments.push(SegmentSpec::Rest {
        duration: 0.2,
        label: None,
    });
    ProgramSpec {
        name: None,
        start: [0.0, 0.0, 0.0],
        segments,
    }
}

/// Random programs of two random shapes, durations in [0.3, 1.5] s, and a C2 timing.
fn c2_program() -> impl Strategy<Value = Program> {
    (shape_spec(), 0.3..1.5f64, shape_spec(), 0.3..1.5f64).prop_flat_map(|(a, ta, b, tb)| {
        let spec = program_of(&[(a, ta), (b, tb)]);
        c2_timing(ta.min(tb)).prop_map(move |timing| Program::build(&spec, timing).unwrap())
    })
}

proptest! {
    #![proptest_config(config(64))]

    /// The proposed timings are C2 in task and joint space at every join, at every blend
    /// end and on a 5 ms grid inside the segments; the program reports no jump.
    #[test]
    fn proposed_timings_are_c2_everywhere(program in c2_program()) {
        let model = Model::dual_v();
        prop_assert_eq!(program.jumps().count(), 0, "{}", program);
        common::assert_c2(&program, &model, 5e-3);
    }

    /// Every shape segment is closed: it ends where it started.
    #[test]
    fn shape_segments_end_where_they_start(program in c2_program()) {
        for s in program.segments() {
            if let Motion::Shape { .. } = s.motion {
                let a = program.sample(s.start_time).pose;
                let (end, _) = s.state(s.duration);
                prop_assert!((end.pose - a).amax() < 1e-12);
            }
        }
    }

    /// Sampling agrees with the segment owning the instant, and lambda runs 0..2 pi on a
    /// shape.
    #[test]
    fn sample_picks_the_segment_that_owns_t(program in c2_program(), u in 0.0..=1.0f64) {
        let t = u * program.duration();
        let s = program.sample(t);
        let seg = &program.segments()[s.segment];
        prop_assert!(seg.start_time <= t && t <= seg.end_time() + 1e-12);
        prop_assert_eq!(program.segment_index(t), s.segment);
        if let Motion::Shape { .. } = seg.motion {
            prop_assert!((0.0..=2.0 * PI).contains(&s.lambda));
        }
    }
}

/// The reference program with the proposed timing (eq. 16, tau = 0.1 s) and with the C3
/// law is C2 everywhere, checked on a 1 ms grid.
#[test]
fn reference_program_is_c2_with_the_proposed_timings() {
    let model = Model::dual_v();
    for timing in [Timing::PROPOSED, Timing::TrapezoidC3 { blend: 0.1 }] {
        let program = Program::reference(timing).unwrap();
        assert_eq!(program.jumps().count(), 0, "{program}");
        common::assert_c2(&program, &model, 1e-3);
    }
}

/// The classical timing reproduces the paper's jumps: the circle starts from rest after a
/// move with v_d(0) = r 2 pi / T and a_d(0) = r (2 pi / T)^2 (eq. 10-11), the join reports
/// exactly that, and the numerical continuity check detects it (so it can fail).
#[test]
fn classical_timing_reproduces_the_papers_jumps() {
    let program = Program::reference(Timing::Classical).unwrap();
    let (r, big_t) = (0.04, 0.5);
    let w = 2.0 * PI / big_t;
    let circle = program
        .segments()
        .iter()
        .position(|s| s.label == "circle")
        .unwrap();
    let t0 = program.segments()[circle].start_time;
    let s = program.sample(t0);
    assert_eq!(s.velocity, Pose::new(0.0, r * w, 0.0));
    assert_eq!(s.acceleration, Pose::new(-r * w * w, 0.0, 0.0));
    let join = program
        .joins()
        .iter()
        .find(|j| j.segment == circle)
        .unwrap();
    assert!(join.velocity_jumps() && join.acceleration_jumps());
    assert_eq!(join.velocity_jump, Pose::new(0.0, r * w, 0.0));
    assert_eq!(join.acceleration_jump, Pose::new(-r * w * w, 0.0, 0.0));

    let task = common::task(&program);
    let err = common::continuous_at(&task, &|_| false, t0).unwrap_err();
    assert!(err.component >= 3, "{err:?}"); // a velocity or acceleration component

    // The tear starts on its cusp: velocity continuous, only the acceleration jumps, and
    // the check finds it in an acceleration component.
    let tear = program
        .segments()
        .iter()
        .position(|s| s.label == "tear")
        .unwrap();
    let err =
        common::continuous_at(&task, &|_| false, program.segments()[tear].start_time).unwrap_err();
    assert!((6..9).contains(&err.component), "{err:?}");

    // Every join into and out of a shape jumps: 8 for the four shapes. The tear and the
    // deltoid start and end on a cusp, so only their acceleration jumps (GEOMETRY.md).
    let jumps: Vec<_> = program.jumps().collect();
    assert_eq!(jumps.len(), 8, "{program}");
    for j in &jumps {
        let before = &program.segments()[j.segment - 1].label;
        let after = &program.segments()[j.segment].label;
        let shape = [before, after]
            .into_iter()
            .find(|l| ["circle", "ellipse", "tear", "deltoid"].contains(&l.as_str()))
            .unwrap();
        let cusp = shape == "tear" || shape == "deltoid";
        assert_eq!(j.velocity_jumps(), !cusp, "{j}");
        assert!(j.acceleration_jumps(), "{j}");
    }
}

/// The joint-space check detects the classical jumps as well (it can fail).
#[test]
fn joint_space_check_detects_the_classical_jump() {
    let model = Model::dual_v();
    let program = Program::reference(Timing::Classical).unwrap();
    let joints = common::joints(&program, &model);
    let t0 = program.joins().iter().find(|j| j.has_jump()).unwrap().time;
    assert!(common::continuous_at(&joints, &|i| i < 4, t0).is_err());
}

/// Timing is a program-level choice: retiming keeps the geometry, the timeline and the
/// joins' positions, and changes only the jumps.
#[test]
fn retiming_keeps_the_geometry() {
    let classical = Program::reference(Timing::Classical).unwrap();
    let proposed = classical.retimed(Timing::PROPOSED).unwrap();
    assert_eq!(classical.duration(), proposed.duration());
    assert_eq!(classical.duration(), 10.5);
    for (a, b) in classical.segments().iter().zip(proposed.segments()) {
        assert_eq!(a.start_time, b.start_time);
        assert!((a.state(a.duration).0.pose - b.state(b.duration).0.pose).amax() < 1e-12);
    }
    assert!(classical.jumps().count() > 0);
    assert_eq!(proposed.jumps().count(), 0);
}

/// Times outside [0, duration] and NaN are clamped, not a panic.
#[test]
fn sampling_outside_the_program_holds_the_ends() {
    let p = Program::reference(Timing::PROPOSED).unwrap();
    assert_eq!(p.sample(-1.0).pose, p.start_pose());
    assert_eq!(p.sample(f64::NAN).time, 0.0);
    assert_eq!(p.sample(1e9).pose, p.end_pose());
    assert_eq!(p.sample(f64::INFINITY).segment, p.segments().len() - 1);
    assert!(p.sample(f64::NEG_INFINITY).velocity.amax() == 0.0);
}

/// The reference program file parses, round-trips through TOML and JSON, and matches
/// GEOMETRY.md's timeline.
#[test]
fn reference_program_round_trips() {
    let spec = ProgramSpec::reference();
    assert_eq!(spec.segments.len(), 15);
    let toml_text = spec.to_toml_string().unwrap();
    assert_eq!(ProgramSpec::from_toml_str(&toml_text).unwrap(), spec);
    let json = serde_json::to_string(&spec).unwrap();
    assert_eq!(ProgramSpec::from_json_str(&json).unwrap(), spec);
    let p = Program::build(&spec, Timing::PROPOSED).unwrap();
    let labels: Vec<_> = p
        .segments()
        .iter()
        .filter(|s| s.kind() == "shape")
        .map(|s| (s.label.as_str(), s.start_time))
        .collect();
    assert_eq!(
        labels,
        [
            ("circle", 2.0),
            ("ellipse", 4.0),
            ("tear", 6.0),
            ("deltoid", 8.0)
        ]
    );
}

/// A program that gives no start pose starts at the Dual-V's home, (0, 0, 0).
#[test]
fn issue_15_a_program_without_a_start_starts_at_home() {
    let spec: dualv_trajectory::ProgramSpec =
        serde_json::from_str(r#"{"segment": [{"kind": "rest", "duration": 0.5}]}"#).unwrap();
    assert_eq!(spec.start, [0.0; 3]);
}
