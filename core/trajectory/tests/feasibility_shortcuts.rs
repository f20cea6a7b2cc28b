//! The shortcuts of `feasibility::assess` (one evaluation for a segment whose state is
//! constant, no joint angles, sqrt for the plate speed) change nothing in the report: it is
//! compared with a plain implementation kept here, which evaluates every instant with the
//! full kinematic update, as `assess` did before them.

use dualv_formats::ProgramFiles;
use dualv_model::{dynamics, singularity_margins, Data, Model, NUM_CHAINS};
use dualv_trajectory::feasibility::{self, Limit, Limits, Report, SegmentSummary, Violation};
use dualv_trajectory::{Motion, Program, Timing};

/// Relative tolerance of the comparison.
const RELATIVE: f64 = 1e-12;

/// The check as it was: every instant (start, each step, end) of every segment through
/// `Data::update`, `singularity_margins`, `joint_acceleration` and `inverse_dynamics`.
fn plain_assess(program: &Program, model: &Model, limits: &Limits) -> Report {
    let mut report = Report {
        limits: *limits,
        summaries: Vec::new(),
        violations: Vec::new(),
    };
    let mut data = Data::new();
    for (i, seg) in program.segments().iter().enumerate() {
        let mut summary = SegmentSummary {
            segment: i,
            label: seg.label.clone(),
            kind: seg.kind(),
            start: seg.start_time,
            duration: seg.duration,
            peak_speed: 0.0,
            peak_acceleration: 0.0,
            peak_joint_speed: 0.0,
            peak_joint_acceleration: 0.0,
            peak_torque: 0.0,
            peak_torque_time: seg.start_time,
            worst_transmission: f64::INFINITY,
            worst_singular_value: f64::INFINITY,
            samples: 0,
        };
        let mut seen = [false; 6];
        let steps = (seg.duration / limits.step).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let local = (k as f64 * limits.step).min(seg.duration);
            let (state, _) = seg.state(local);
            let time = seg.start_time + local;
            summary.samples += 1;
            summary.peak_speed = summary
                .peak_speed
                .max(state.velocity.x.hypot(state.velocity.y));
            summary.peak_acceleration = summary
                .peak_acceleration
                .max(state.acceleration.x.hypot(state.acceleration.y));
            let mut flag = |kind: usize, limit: Limit, report: &mut Report| {
                if !seen[kind] {
                    seen[kind] = true;
                    report.violations.push(Violation {
                        segment: i,
                        label: seg.label.clone(),
                        time,
                        pose: state.pose,
                        limit,
                    });
                }
            };
            if let Err(e) = data.update(model, &state.pose, &state.velocity) {
                flag(0, Limit::Model(e), &mut report);
                continue;
            }
            for (kind, limit) in plain_limits(
                model,
                limits,
                &data,
                &state.acceleration,
                &mut summary,
                time,
            ) {
                flag(kind, limit, &mut report);
            }
        }
        report.summaries.push(summary);
    }
    report
}

/// The limits broken at one updated instant, in the order the check meets them, with the
/// kind of each (1 transmission, 2 singular value, 3 joint speed, 4 model, 5 torque); the
/// instant's peaks folded into `summary`.
fn plain_limits(
    model: &Model,
    limits: &Limits,
    data: &Data,
    xddot: &dualv_model::Pose,
    summary: &mut SegmentSummary,
    time: f64,
) -> Vec<(usize, Limit)> {
    let mut broken = Vec::new();
    let margins = singularity_margins(model, data);
    for c in 0..NUM_CHAINS {
        let t = margins.transmission[c];
        summary.worst_transmission = summary.worst_transmission.min(t);
        if !at_least(t, limits.min_transmission) {
            let min = limits.min_transmission;
            broken.push((
                1,
                Limit::Transmission {
                    chain: c,
                    value: t,
                    min,
                },
            ));
        }
    }
    let sv = margins.min_singular_value;
    summary.worst_singular_value = summary.worst_singular_value.min(sv);
    if !at_least(sv, limits.min_singular_value) {
        let min = limits.min_singular_value;
        broken.push((2, Limit::SingularValue { value: sv, min }));
    }
    let qddot = data.joint_acceleration(xddot);
    for j in 0..NUM_CHAINS {
        let w = data.qdot[j];
        summary.peak_joint_speed = summary.peak_joint_speed.max(w.abs());
        summary.peak_joint_acceleration = summary.peak_joint_acceleration.max(qddot[j].abs());
        if !at_most(w.abs(), limits.joint_speed) {
            let max = limits.joint_speed;
            broken.push((
                3,
                Limit::JointSpeed {
                    joint: j,
                    value: w,
                    max,
                },
            ));
        }
    }
    match dynamics::inverse_dynamics(model, data, xddot) {
        Err(e) => broken.push((4, Limit::Model(e))),
        Ok(tau) => {
            for j in 0..NUM_CHAINS {
                if tau[j].abs() > summary.peak_torque {
                    summary.peak_torque = tau[j].abs();
                    summary.peak_torque_time = time;
                }
                if !at_most(tau[j].abs(), limits.torque) {
                    let (value, max) = (tau[j], limits.torque);
                    broken.push((
                        5,
                        Limit::Torque {
                            joint: j,
                            value,
                            max,
                        },
                    ));
                }
            }
        }
    }
    broken
}

/// `value <= max`, false for NaN.
fn at_most(value: f64, max: f64) -> bool {
    value <= max
}

/// `value >= min`, false for NaN.
fn at_least(value: f64, min: f64) -> bool {
    value >= min
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= RELATIVE * a.abs().max(b.abs())
}

fn assert_close(what: &str, a: f64, b: f64) {
    assert!(close(a, b), "{what}: {a:e} (assess) vs {b:e} (plain)");
}

fn same_limit(a: &Limit, b: &Limit) -> bool {
    match (*a, *b) {
        (Limit::Model(x), Limit::Model(y)) => x == y,
        (
            Limit::Transmission { chain, value, min },
            Limit::Transmission {
                chain: c,
                value: v,
                min: m,
            },
        ) => chain == c && close(value, v) && min == m,
        (Limit::SingularValue { value, min }, Limit::SingularValue { value: v, min: m }) => {
            close(value, v) && min == m
        }
        (
            Limit::JointSpeed { joint, value, max },
            Limit::JointSpeed {
                joint: j,
                value: v,
                max: m,
            },
        ) => joint == j && close(value, v) && max == m,
        (
            Limit::Torque { joint, value, max },
            Limit::Torque {
                joint: j,
                value: v,
                max: m,
            },
        ) => joint == j && close(value, v) && max == m,
        (x, y) => x == y,
    }
}

/// Asserts that `assess` and the plain check agree, and returns the plain report.
fn assert_same_report(name: &str, program: &Program, model: &Model, limits: &Limits) -> Report {
    let fast = feasibility::assess(program, model, limits);
    let plain = plain_assess(program, model, limits);
    assert_eq!(fast.limits, plain.limits, "{name}");
    assert_eq!(
        fast.violations.len(),
        plain.violations.len(),
        "{name}: violations\n{fast}\nvs\n{plain}"
    );
    for (f, p) in fast.violations.iter().zip(&plain.violations) {
        let at = format!("{name}: {f} vs {p}");
        assert_eq!((f.segment, &f.label), (p.segment, &p.label), "{at}");
        assert_close(&format!("{at}: time"), f.time, p.time);
        for c in 0..3 {
            assert_close(&format!("{at}: pose"), f.pose[c], p.pose[c]);
        }
        assert!(same_limit(&f.limit, &p.limit), "{at}");
    }
    assert_eq!(fast.summaries.len(), plain.summaries.len(), "{name}");
    for (f, p) in fast.summaries.iter().zip(&plain.summaries) {
        let at = format!("{name}: segment {} \"{}\"", p.segment, p.label);
        assert_eq!(
            (f.segment, &f.label, f.kind, f.samples),
            (p.segment, &p.label, p.kind, p.samples),
            "{at}"
        );
        for (field, a, b) in [
            ("start", f.start, p.start),
            ("duration", f.duration, p.duration),
            ("peak_speed", f.peak_speed, p.peak_speed),
            (
                "peak_acceleration",
                f.peak_acceleration,
                p.peak_acceleration,
            ),
            ("peak_joint_speed", f.peak_joint_speed, p.peak_joint_speed),
            (
                "peak_joint_acceleration",
                f.peak_joint_acceleration,
                p.peak_joint_acceleration,
            ),
            ("peak_torque", f.peak_torque, p.peak_torque),
            ("peak_torque_time", f.peak_torque_time, p.peak_torque_time),
            (
                "worst_transmission",
                f.worst_transmission,
                p.worst_transmission,
            ),
            (
                "worst_singular_value",
                f.worst_singular_value,
                p.worst_singular_value,
            ),
        ] {
            assert_close(&format!("{at}: {field}"), a, b);
        }
    }
    plain
}

/// Pushes the plate to the right end of the workspace, where chains 1 and 4 are nearly
/// stretched out (transmission ~0.18 at x = 0.137 m), holds it there, makes a move that
/// ends where it starts, comes back, then leaves the workspace (x = 0.2 m is out of reach)
/// and rests there. Durations are not multiples of the step, so that the last instant of a
/// segment is not on the step grid.
const EDGE_PROGRAM: &str = r#"
name = "edge"
start = [0.0, 0.0, 0.0]

[[segment]]
kind = "rest"
duration = 0.1
label = "home"

[[segment]]
kind = "move"
duration = 0.15003
to = [0.137, 0.0, 0.0]
label = "fast out"

[[segment]]
kind = "rest"
duration = 0.12345
label = "hold at the edge"

[[segment]]
kind = "move"
duration = 0.2
to = [0.137, 0.0, 0.0]
label = "move to where it is"

[[segment]]
kind = "move"
duration = 0.3
to = [0.0, 0.01, 0.0]
label = "back"

[[segment]]
kind = "shape"
duration = 0.25
shape = { type = "circle", centre = [-0.02, 0.01], radius = 0.02 }

[[segment]]
kind = "move"
duration = 0.2
to = [0.2, 0.0, 0.0]
label = "out of reach"

[[segment]]
kind = "rest"
duration = 0.05
label = "rest out of reach"
"#;

/// The premise of the one-evaluation shortcut, from the definition of the segments: a
/// rest, and a move whose ends are equal, have the same state at every instant.
#[test]
fn rests_and_moves_to_where_they_start_have_a_constant_state() {
    let program = Program::from_toml_str(EDGE_PROGRAM, Timing::PROPOSED).unwrap();
    let mut constant = 0;
    for seg in program.segments() {
        let is_constant = match &seg.motion {
            Motion::Rest { .. } => true,
            Motion::Move(ptp) => ptp.from == ptp.to,
            Motion::Shape { .. } => false,
        };
        if !is_constant {
            continue;
        }
        constant += 1;
        let (first, _) = seg.state(0.0);
        for k in 0..=1000 {
            let (s, _) = seg.state(seg.duration * k as f64 / 1000.0);
            assert_eq!(
                (s.pose, s.velocity, s.acceleration),
                (first.pose, first.velocity, first.acceleration),
                "{}",
                seg.label
            );
        }
        assert_eq!(first.velocity.amax(), 0.0, "{}", seg.label);
        assert_eq!(first.acceleration.amax(), 0.0, "{}", seg.label);
    }
    // Three rests and the move to where it is.
    assert_eq!(constant, 4);
}

/// The reference experiment in all three timings, with the default limits (feasible) and
/// with limits tight enough that rests, moves and shapes break them.
#[test]
fn assess_matches_the_plain_check_on_the_reference_program() {
    let model = Model::dual_v();
    for timing in [
        Timing::Classical,
        Timing::PROPOSED,
        Timing::TrapezoidC3 { blend: 0.1 },
    ] {
        let program = Program::reference(timing).unwrap();
        let limits = Limits::for_model(&model);
        let plain = assert_same_report(&format!("{timing}"), &program, &model, &limits);
        assert!(plain.is_feasible(), "{plain}");

        let tight = Limits {
            torque: 4.5,
            joint_speed: 2.4,
            min_transmission: 0.9,
            min_singular_value: 4.8,
            ..limits
        };
        let plain = assert_same_report(&format!("{timing}, tight"), &program, &model, &tight);
        let kinds: Vec<&str> = plain
            .violations
            .iter()
            .map(|v| program.segments()[v.segment].kind())
            .collect();
        for kind in ["rest", "move", "shape"] {
            assert!(kinds.contains(&kind), "{timing}: no violation in a {kind}");
        }
    }
}

/// A program with violations in a rest and in a move (transmission, singular value, speed,
/// torque, out of reach), without and with gravity (which makes the torque at rest
/// non-zero).
#[test]
fn assess_matches_the_plain_check_on_a_program_with_violations() {
    let level = Model::dual_v();
    let mut vertical = Model::dual_v();
    vertical.gravity = [0.0, -9.81];
    for timing in [Timing::Classical, Timing::PROPOSED] {
        let program = Program::from_toml_str(EDGE_PROGRAM, timing).unwrap();
        for (name, model, torque) in [("level", &level, 127.0), ("vertical", &vertical, 4.0)] {
            let limits = Limits {
                torque,
                ..Limits::for_model(model)
            };
            let name = format!("{timing}, {name}");
            let plain = assert_same_report(&name, &program, model, &limits);
            let in_segment = |label: &str, limit: fn(&Limit) -> bool| {
                plain
                    .violations
                    .iter()
                    .any(|v| v.label == label && limit(&v.limit))
            };
            let hold = "hold at the edge";
            assert!(
                in_segment(hold, |l| matches!(l, Limit::Transmission { .. })),
                "{name}: {plain}"
            );
            assert!(
                in_segment("fast out", |l| matches!(l, Limit::Transmission { .. })),
                "{name}: {plain}"
            );
            assert!(
                in_segment("rest out of reach", |l| matches!(l, Limit::Model(_))),
                "{name}: {plain}"
            );
            assert!(
                in_segment("out of reach", |l| matches!(l, Limit::Model(_))),
                "{name}: {plain}"
            );
            if model.gravity[1] != 0.0 {
                // Holding the plate against gravity at the edge takes torque.
                assert!(
                    in_segment(hold, |l| matches!(l, Limit::Torque { .. })),
                    "{name}: {plain}"
                );
            }
        }
    }
}
