//! Issue 15 (mutation testing of program.rs): the chain rule of a shape segment (eq. 13-14
//! and the jerk) against central differences of the program's own samples on a plate that
//! rotates (theta(t) != 0), what a built program reports about itself (segments, times,
//! breakpoints, joins, name, timing), and which segment owns a join.

use core::f64::consts::PI;

use dualv_model::Pose;
use dualv_trajectory::strategies::{c2_timing, config, timing};
use dualv_trajectory::{
    AxisSpec, Motion, Program, ProgramSpec, SegmentSpec, ShapeSpec, Term, Timing,
};
use proptest::prelude::*;

/// A rotating ellipse-like shape: x, y an ellipse about (cx, cy), theta a tilt plus a swing
/// of `n` cycles per lap.
fn rotating_shape(cx: f64, cy: f64, swing: f64, n: u8) -> ShapeSpec {
    ShapeSpec::General {
        x: AxisSpec::new(cx, vec![Term::cos(0.03, 1.0)]),
        y: AxisSpec::new(cy, vec![Term::sin(0.02, 1.0)]),
        theta: AxisSpec::new(0.05, vec![Term::sin(swing, f64::from(n))]),
    }
}

fn rest(duration: f64) -> SegmentSpec {
    SegmentSpec::Rest {
        duration,
        label: None,
    }
}

/// A circle of `radius` [m] about the origin, run in `duration` [s].
fn circle_at_origin(radius: f64, duration: f64) -> SegmentSpec {
    SegmentSpec::Shape {
        duration,
        shape: ShapeSpec::Circle {
            centre: [0.0, 0.0],
            radius,
        },
        label: None,
    }
}

/// rest 0.3 s, move 0.7 s to the shape, the shape, rest 0.2 s, move home 0.5 s.
fn spec_of(shape: ShapeSpec, duration: f64) -> ProgramSpec {
    ProgramSpec {
        name: Some("issue 15".to_string()),
        start: [0.0, 0.0, 0.0],
        segments: vec![
            rest(0.3),
            SegmentSpec::Move {
                duration: 0.7,
                to: None,
                label: None,
            },
            SegmentSpec::Shape {
                duration,
                shape,
                label: Some("swing".to_string()),
            },
            rest(0.2),
            SegmentSpec::Move {
                duration: 0.5,
                to: Some([0.0, 0.0, 0.0]),
                label: None,
            },
        ],
    }
}

proptest! {
    #![proptest_config(config(128))]

    /// Inside the shape (away from the blend ends, where the jerk jumps), the velocity,
    /// acceleration and jerk of the samples are the time derivatives of the pose, velocity
    /// and acceleration, on every axis including theta; lambda runs with the time law.
    #[test]
    fn issue_15_shape_samples_are_derivatives_of_each_other(
        cx in -0.03..0.03f64, cy in -0.03..0.03f64, swing in 0.05..0.2f64, n in 1..=3u8,
        duration in 0.4..1.5f64, u in 0.02..0.98f64, timing in timing(0.4),
    ) {
        let program = Program::build(&spec_of(rotating_shape(cx, cy, swing, n), duration), timing).unwrap();
        let shape = &program.segments()[2];
        let t = shape.start_time + u * duration;
        if let Some(b) = shape.breakpoints() {
            prop_assume!(b.iter().all(|b| (t - b).abs() > 1e-4));
        }
        let h = 1e-6;
        let (a, b, s) = (program.sample(t - h), program.sample(t + h), program.sample(t));
        prop_assert_eq!(s.segment, 2);
        let fd = |x: Pose, y: Pose| (y - x) / (2.0 * h);
        let scale = |p: Pose| 1.0 + p.amax();
        prop_assert!((fd(a.pose, b.pose) - s.velocity).amax() < 1e-6 * scale(s.velocity),
            "velocity {:?} vs {:?}", s.velocity, fd(a.pose, b.pose));
        prop_assert!((fd(a.velocity, b.velocity) - s.acceleration).amax() < 1e-5 * scale(s.acceleration),
            "acceleration {:?} vs {:?}", s.acceleration, fd(a.velocity, b.velocity));
        prop_assert!((fd(a.acceleration, b.acceleration) - s.jerk).amax() < 1e-4 * scale(s.jerk),
            "jerk {:?} vs {:?}", s.jerk, fd(a.acceleration, b.acceleration));
        let Motion::Shape { law, .. } = &shape.motion else { unreachable!() };
        prop_assert_eq!(s.lambda, law.eval(t - shape.start_time).lambda);
        prop_assert_eq!(program.lambda(t), s.lambda);
    }

    /// With a C2 timing, every join of a built program is recorded, at the later segment's
    /// start, and reports no velocity or acceleration jump.
    #[test]
    fn issue_15_c2_joins_report_no_jump(
        swing in 0.05..0.2f64, n in 1..=3u8, duration in 0.4..1.5f64, timing in c2_timing(0.4),
    ) {
        let program = Program::build(&spec_of(rotating_shape(0.01, -0.01, swing, n), duration), timing).unwrap();
        prop_assert_eq!(program.joins().len(), 4);
        for (i, j) in program.joins().iter().enumerate() {
            prop_assert_eq!(j.segment, i + 1);
            prop_assert_eq!(j.time, program.segments()[i + 1].start_time);
            prop_assert!(!j.has_jump() && !j.velocity_jumps() && !j.acceleration_jumps(), "{}", j);
            prop_assert!(j.position_gap.amax() <= 1e-9);
        }
    }
}

/// What a built program says about itself, for the program above with known durations.
#[test]
fn issue_15_a_program_reports_its_segments_and_times() {
    let spec = spec_of(rotating_shape(0.01, 0.0, 0.1, 2), 0.8);
    let timing = Timing::TrapezoidC3 { blend: 0.15 };
    let program = Program::build(&spec, timing).unwrap();
    assert_eq!(program.name(), "issue 15");
    assert_eq!(program.spec(), &spec);
    assert_eq!(program.timing(), timing);
    let starts = [0.0, 0.3, 1.0, 1.8, 2.0];
    let durations = [0.3, 0.7, 0.8, 0.2, 0.5];
    assert!((program.duration() - 2.5).abs() < 1e-15);
    let kinds: Vec<_> = program.segments().iter().map(|s| s.kind()).collect();
    assert_eq!(kinds, ["rest", "move", "shape", "rest", "move"]);
    for (i, s) in program.segments().iter().enumerate() {
        assert!((s.start_time - starts[i]).abs() < 1e-15, "{i}");
        assert_eq!(s.duration, durations[i]);
        assert!(
            (s.end_time() - starts[i] - durations[i]).abs() < 1e-15,
            "{i}"
        );
    }
    let labels: Vec<_> = program
        .segments()
        .iter()
        .map(|s| s.label.as_str())
        .collect();
    assert_eq!(labels, ["rest", "move", "swing", "rest", "move"]);
    // Breakpoints in program time: the shape's start plus tau and T - tau.
    let shape = &program.segments()[2];
    let [b1, b2] = shape.breakpoints().unwrap();
    assert!(
        (b1 - 1.15).abs() < 1e-12 && (b2 - 1.65).abs() < 1e-12,
        "{b1} {b2}"
    );
    assert_eq!(program.segments()[1].breakpoints(), None);
    assert_eq!(program.segments()[0].breakpoints(), None);
    // A join belongs to the later segment; the end to the last.
    for (i, s) in program.segments().iter().enumerate() {
        let t = s.start_time;
        assert_eq!(program.segment_index(t), i, "t = {t}");
        assert_eq!(program.sample(t).segment, i);
        assert_eq!(program.sample(t).time, t);
    }
    assert_eq!(program.segment_index(program.duration()), 4);
    assert_eq!(program.segment_index(-1.0), 0);
    assert_eq!(program.segment_index(f64::NAN), 0);
    // The end is home, the start the spec's start; the shape starts at its X(0).
    assert_eq!(program.start_pose(), Pose::zeros());
    assert!(program.end_pose().amax() < 1e-15);
    let x0 = program.sample(program.segments()[2].start_time).pose;
    assert!((x0 - Pose::new(0.04, 0.0, 0.05)).amax() < 1e-15, "{x0:?}");
    // The path parameter: 0 on a rest, the quintic's progress on a move, lambda on the
    // shape (pi at mid-shape, by the point symmetry of the trapezoid).
    assert_eq!(program.lambda(0.1), 0.0);
    assert!((program.lambda(0.3 + 0.35) - 0.5).abs() < 1e-12);
    assert!((program.lambda(1.4) - PI).abs() < 1e-12);
    assert!((program.lambda(1.8 - 1e-9) - 2.0 * PI).abs() < 1e-6);
    assert_eq!(program.segments()[2].state(0.0).1, 0.0);
}

/// The classical timing's joins jump and say so; each flag looks at its own quantity.
#[test]
fn issue_15_classical_joins_report_their_jumps() {
    // A circle entered from rest: at its start dX/dlambda = (0, r), d2X/dlambda2 = (-r, 0),
    // so with lambda-dot = 2 pi / T the velocity jumps by (0, r w) and the acceleration by
    // (-r w^2, 0).
    let (r, big_t) = (0.03, 0.6);
    let w = 2.0 * PI / big_t;
    let spec = ProgramSpec {
        name: None,
        start: [0.03, 0.0, 0.0],
        segments: vec![rest(0.2), circle_at_origin(r, big_t)],
    };
    let program = Program::build(&spec, Timing::Classical).unwrap();
    assert_eq!(program.name(), "program");
    assert_eq!(program.start_pose(), Pose::new(0.03, 0.0, 0.0));
    assert!((program.end_pose() - Pose::new(0.03, 0.0, 0.0)).amax() < 1e-15);
    assert!((program.duration() - 0.8).abs() < 1e-15);
    let join = program.joins()[0];
    assert_eq!(join.segment, 1);
    assert!((join.velocity_jump - Pose::new(0.0, r * w, 0.0)).amax() < 1e-15);
    assert!((join.acceleration_jump - Pose::new(-r * w * w, 0.0, 0.0)).amax() < 1e-14);
    assert!(join.velocity_jumps() && join.acceleration_jumps() && join.has_jump());
    assert_eq!(program.jumps().count(), 1);
    assert_eq!(program.segments()[1].label, "circle");

    // A tear starts on its cusp: only the acceleration jumps.
    let spec = ProgramSpec {
        segments: vec![
            rest(0.2),
            SegmentSpec::Shape {
                duration: big_t,
                shape: ShapeSpec::Tear {
                    centre: [0.0, 0.0],
                    width: 0.03,
                    height: 0.02,
                },
                label: None,
            },
        ],
        ..spec
    };
    let join = Program::build(&spec, Timing::Classical).unwrap().joins()[0];
    assert!(!join.velocity_jumps(), "{join}");
    assert!(join.acceleration_jumps() && join.has_jump(), "{join}");
}

/// Leaving a classical circle for a rest jumps back: after minus before is (0, -r w) in
/// velocity and (r w^2, 0) in acceleration (the circle ends as it started, at lambda-dot
/// = 2 pi / T), the opposite of entering it from rest.
#[test]
fn issue_15_a_join_from_a_moving_shape_to_rest_jumps_by_minus_its_motion() {
    let (r, big_t) = (0.03, 0.6);
    let w = 2.0 * PI / big_t;
    let spec = ProgramSpec {
        name: None,
        start: [0.03, 0.0, 0.0],
        segments: vec![circle_at_origin(r, big_t), rest(0.2)],
    };
    let join = Program::build(&spec, Timing::Classical).unwrap().joins()[0];
    assert!(
        (join.velocity_jump - Pose::new(0.0, -r * w, 0.0)).amax() < 1e-15,
        "{join}"
    );
    assert!(
        (join.acceleration_jump - Pose::new(r * w * w, 0.0, 0.0)).amax() < 1e-14,
        "{join}"
    );
}

/// A position gap of exactly JOIN_POSITION between segments is accepted (the tolerance
/// is "at most"); one a step of rounding above it is refused, naming the segment after.
#[test]
fn issue_15_a_gap_of_exactly_the_join_tolerance_is_accepted() {
    let spec = |radius: f64| ProgramSpec {
        name: None,
        start: [0.0, 0.0, 0.0],
        segments: vec![
            rest(0.1),
            SegmentSpec::Shape {
                duration: 1.0,
                shape: ShapeSpec::Circle {
                    centre: [0.0, 0.0],
                    radius,
                },
                label: None,
            },
        ],
    };
    let tolerance = dualv_trajectory::tolerances::JOIN_POSITION;
    let at = Program::build(&spec(tolerance), Timing::Trapezoid { blend: 0.1 });
    assert!(at.is_ok(), "{:?}", at.err());
    let above = tolerance * (1.0 + f64::EPSILON);
    match Program::build(&spec(above), Timing::Trapezoid { blend: 0.1 }) {
        Err(dualv_trajectory::ProgramError::Gap { segment, .. }) => assert_eq!(segment, 1),
        other => panic!("expected a gap before segment 1, got {other:?}"),
    }
}

/// A move to a non-finite target is refused as such, naming the move.
#[test]
fn issue_15_a_move_to_a_non_finite_target_is_refused_as_such() {
    for bad in [f64::NAN, f64::INFINITY] {
        let spec = ProgramSpec {
            name: None,
            start: [0.0, 0.0, 0.0],
            segments: vec![
                rest(0.1),
                SegmentSpec::Move {
                    duration: 0.5,
                    to: Some([0.01, bad, 0.0]),
                    label: None,
                },
            ],
        };
        match Program::build(&spec, Timing::Classical) {
            Err(dualv_trajectory::ProgramError::NonFiniteTarget { segment, .. }) => {
                assert_eq!(segment, 1)
            }
            other => panic!("expected a non-finite target in segment 1, got {other:?}"),
        }
    }
}
