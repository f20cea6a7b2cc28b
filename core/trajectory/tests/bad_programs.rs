//! Bad program files give errors that name the place; nothing panics.

use dualv_formats::{LoadError, ProgramFiles, ProgramLoadError};
use dualv_model::Model;
use dualv_trajectory::feasibility::{self, Limit, Limits};
use dualv_trajectory::{Program, ProgramError, ShapeError, Timing, TimingError};
use proptest::prelude::*;

const HEADER: &str = "start = [0.0, 0.0, 0.0]\n";

fn load(body: &str, timing: Timing) -> Result<Program, ProgramLoadError> {
    Program::from_toml_str(&format!("{HEADER}{body}"), timing)
}

/// A program that parses but does not build: the build's error.
fn build(body: &str, timing: Timing) -> Result<Program, ProgramError> {
    load(body, timing).map_err(|e| match e {
        LoadError::Invalid(e) => e,
        other => panic!("expected a program error but was: {other}"),
    })
}

#[test]
fn unknown_shape_type_names_the_line_and_the_known_types() {
    let e = load(
        "[[segment]]\nkind = \"shape\"\nduration = 0.5\nshape = { type = \"star\", centre = [0.0, 0.0] }\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, LoadError::Syntax { format: "toml", .. }));
    assert!(
        msg.contains("star") && msg.contains("circle") && msg.contains("line 2"),
        "{msg}"
    );
}

#[test]
fn unknown_key_is_refused() {
    let e = load(
        "[[segment]]\nkind = \"rest\"\nduration = 0.5\nspeed = 2.0\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
}

#[test]
fn negative_duration_names_the_segment() {
    let e = build(
        "[[segment]]\nkind = \"rest\"\nduration = 1.0\n[[segment]]\nkind = \"move\"\nduration = -1.0\nto = [0.01, 0.0, 0.0]\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::Duration {
                segment: 1,
                value: -1.0,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "segment[1] \"move\": duration: expected finite and > 0 s but was -1 s"
    );
}

#[test]
fn blend_above_half_the_shape_duration_names_the_segment() {
    let body = "[[segment]]\nkind = \"move\"\nduration = 1.0\n\
                [[segment]]\nkind = \"shape\"\nduration = 0.5\nshape = { type = \"circle\", centre = [0.0, 0.04], radius = 0.04 }\n";
    let e = build(body, Timing::Trapezoid { blend: 0.3 }).unwrap_err();
    match &e {
        ProgramError::Timing {
            segment: 1,
            label,
            source: TimingError::Blend { blend, duration },
        } => {
            assert_eq!(label, "circle");
            assert_eq!((*blend, *duration), (0.3, 0.5));
        }
        other => panic!("{other:?}"),
    }
    assert!(
        e.to_string()
            .contains("segment[1] \"circle\": blend time tau"),
        "{e}"
    );
    // The same file is fine with the classical timing and with tau = T/2.
    assert!(build(body, Timing::Classical).is_ok());
    assert!(build(body, Timing::TrapezoidC3 { blend: 0.25 }).is_ok());
}

#[test]
fn gap_between_segments_names_the_segment_time_and_poses() {
    // The move ends at (0.01, 0) but the circle starts at (0.04, 0.04).
    let e = build(
        "[[segment]]\nkind = \"move\"\nduration = 1.0\nto = [0.01, 0.0, 0.0]\n\
         [[segment]]\nkind = \"shape\"\nduration = 0.5\nshape = { type = \"circle\", centre = [0.0, 0.04], radius = 0.04 }\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    match &e {
        ProgramError::Gap {
            segment: 1,
            time,
            distance,
            ..
        } => {
            assert_eq!(*time, 1.0);
            assert!((distance - 0.04).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    assert!(
        e.to_string()
            .starts_with("segment[1] \"circle\" at t = 1 s starts at (x 0.040000 m"),
        "{e}"
    );
}

#[test]
fn undefined_term_names_the_segment_axis_and_term() {
    let e = build(
        "[[segment]]\nkind = \"shape\"\nduration = 0.5\n\
         shape = { type = \"general\", x = { terms = [{ a = 0.01 }, { a = 0.01, alpha = 1.5 }] } }\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            ProgramError::Shape {
                segment: 0,
                source: ShapeError::Term { term: 1, .. },
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        e.to_string()
            .starts_with("segment[0] \"general\": shape: x.terms[1]"),
        "{e}"
    );
}

#[test]
fn move_without_target_before_a_rest_is_refused() {
    let e = build(
        "[[segment]]\nkind = \"move\"\nduration = 1.0\n[[segment]]\nkind = \"rest\"\nduration = 1.0\n",
        Timing::PROPOSED,
    )
    .unwrap_err();
    assert!(
        matches!(e, ProgramError::NoMoveTarget { segment: 0, .. }),
        "{e:?}"
    );
}

#[test]
fn empty_program_and_missing_file_are_errors() {
    assert!(matches!(
        build("segment = []\n", Timing::PROPOSED),
        Err(ProgramError::Empty)
    ));
    let e = Program::load("/nonexistent/program.toml", Timing::PROPOSED).unwrap_err();
    assert!(e.to_string().contains("/nonexistent/program.toml"), "{e}");
}

#[test]
fn json_errors_give_the_position() {
    let e = Program::from_json_str(
        r#"{"segment": [{"kind": "rest", "duration": "long"}]}"#,
        Timing::Classical,
    )
    .unwrap_err();
    assert!(matches!(e, LoadError::Syntax { format: "json", .. }));
    assert!(e.to_string().contains("column"), "{e}");
}

/// A pose out of reach is found by the feasibility check, which names the segment, the
/// time, the pose and the chain.
#[test]
fn pose_out_of_reach_is_named_by_the_feasibility_check() {
    let model = Model::dual_v();
    let program = build(
        "[[segment]]\nkind = \"rest\"\nduration = 0.5\n\
         [[segment]]\nkind = \"move\"\nduration = 1.0\nto = [0.5, 0.0, 0.0]\nlabel = \"too far\"\n",
        Timing::PROPOSED,
    )
    .unwrap();
    let v = feasibility::check(&program, &model, &Limits::for_model(&model)).unwrap_err();
    assert_eq!(v.segment, 1);
    assert!(v.time > 0.5 && v.time < 1.5);
    let msg = v.to_string();
    assert!(msg.starts_with("segment[1] \"too far\" at t = "), "{msg}");
    // Before the pose is out of reach, the transmission margin already fails.
    assert!(
        matches!(v.limit, Limit::Transmission { .. } | Limit::Model(_)),
        "{msg}"
    );
    let report = feasibility::assess(&program, &model, &Limits::for_model(&model));
    assert!(report.violations.iter().any(|v| matches!(
        v.limit,
        Limit::Model(dualv_model::Error::Unreachable { .. })
    )));
}

fn arbitrary_number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-10.0..10.0f64).prop_map(|v| format!("{v:?}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("0.0".to_string()),
        Just("1e308".to_string()),
    ]
}

/// The error a generated program must give, from the order in which `Program::build`
/// validates (start, then each segment's duration, then the shape), or `None` when every
/// value that matters is finite and the durations positive (a shape, timing or gap error may still
/// follow from values that are finite but unsuitable).
fn expected_error(n: &[f64]) -> Option<&'static str> {
    let bad_duration = |d: f64| !(d.is_finite() && d > 0.0);
    if !(n[0].is_finite() && n[1].is_finite()) {
        Some("start")
    } else if bad_duration(n[2]) {
        Some("duration of segment 0")
    } else if bad_duration(n[3]) {
        Some("duration of segment 1")
    } else if !(n[4].is_finite() && n[5].is_finite())
        || (n[5] != 0.0 && !(n[6].is_finite() && n[7].is_finite()))
    {
        // A zero weight makes the cosine half absent: its power and frequency do not matter.
        Some("shape of segment 1")
    } else {
        None
    }
}

/// Where an error says the problem is, in the words of [`expected_error`].
fn place(e: &LoadError<ProgramError>) -> String {
    let LoadError::Invalid(e) = e else {
        return format!("{e:?}");
    };
    match e {
        ProgramError::NonFiniteStart { .. } => "start".into(),
        ProgramError::Duration { segment, .. } => format!("duration of segment {segment}"),
        ProgramError::Shape { segment, .. } => format!("shape of segment {segment}"),
        ProgramError::Timing { segment, .. } => format!("timing of segment {segment}"),
        ProgramError::Gap { segment, .. } => format!("gap before segment {segment}"),
        other => format!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(dualv_trajectory::strategies::config(256))]

    /// Any numbers in any field give a program or an error, never a panic; a non-finite or
    /// non-positive value gives the error of its field, naming its segment, and a program
    /// that loads samples to finite poses.
    #[test]
    fn arbitrary_numbers_give_the_error_of_the_first_bad_field(
        n in prop::collection::vec(arbitrary_number(), 8),
        blend in arbitrary_number(),
    ) {
        let text = format!(
            "start = [{}, {}, 0.0]\n[[segment]]\nkind = \"move\"\nduration = {}\n\
             [[segment]]\nkind = \"shape\"\nduration = {}\n\
             shape = {{ type = \"general\", x = {{ offset = {}, terms = [{{ a = {}, alpha = {}, n1 = {} }}] }} }}\n",
            n[0], n[1], n[2], n[3], n[4], n[5], n[6], n[7]
        );
        let values: Vec<f64> = n.iter().map(|v| v.parse().expect("TOML and Rust read the same floats")).collect();
        let blend: f64 = blend.parse().unwrap_or(f64::NAN);
        for timing in [Timing::Classical, Timing::Trapezoid { blend }, Timing::TrapezoidC3 { blend }] {
            match (Program::from_toml_str(&text, timing), expected_error(&values)) {
                (Ok(p), None) => {
                    let s = p.sample(p.duration() / 3.0);
                    prop_assert!(s.pose.iter().all(|v| v.is_finite()));
                }
                (Ok(_), Some(field)) => prop_assert!(false, "accepted a bad {field}: {text}"),
                (Err(e), Some(field)) => prop_assert_eq!(place(&e), field, "{}", e),
                (Err(e), None) => {
                    // Finite values can still make an unusable shape or timing, or leave a
                    // gap: the error must name segment 1, the only one that can have them.
                    let where_ = place(&e);
                    prop_assert!(where_.ends_with("segment 1"), "{where_}: {e}");
                    prop_assert!(e.to_string().contains("segment[1]"), "{e}");
                }
            }
        }
    }

    /// Arbitrary text never panics the loaders, and what they refuse is a syntax error
    /// that gives a line (or a program without segments).
    #[test]
    fn arbitrary_text_gives_a_located_syntax_error(text in "\\PC{0,200}") {
        for (result, format) in [
            (Program::from_toml_str(&text, Timing::PROPOSED), "toml"),
            (Program::from_json_str(&text, Timing::PROPOSED), "json"),
        ] {
            match result {
                Ok(p) => prop_assert!(p.duration() > 0.0),
                Err(LoadError::Invalid(ProgramError::Empty)) => {}
                Err(LoadError::Syntax { format: f, message, .. }) => {
                    prop_assert_eq!(f, format);
                    prop_assert!(message.contains("line"), "{format}: {message}");
                }
                Err(other) => prop_assert!(false, "{format}: unexpected {other:?} for {text:?}"),
            }
        }
    }
}

/// Issue 15: an error that wraps a shape's or a timing's error gives it as its source (what
/// a caller's error chain prints under it); the others have none.
#[test]
fn issue_15_a_wrapped_error_is_the_source() {
    use std::error::Error as _;
    let timing = TimingError::Blend {
        blend: 0.4,
        duration: 0.5,
    };
    let wrapped = ProgramError::Timing {
        segment: 1,
        label: "circle".into(),
        source: timing,
    };
    let source = wrapped.source().expect("the timing error");
    assert_eq!(source.to_string(), timing.to_string());
    let shape = build(
        "[[segment]]\nkind = \"shape\"\nduration = 0.5\nshape = { type = \"circle\", centre = [0.0, 0.0], radius = -1.0 }\n",
        Timing::PROPOSED,
    );
    match shape {
        Err(e @ ProgramError::Shape { .. }) => {
            let ProgramError::Shape { source, .. } = &e else {
                unreachable!()
            };
            assert_eq!(e.source().map(|s| s.to_string()), Some(source.to_string()));
        }
        other => panic!("expected a shape error but was {other:?}"),
    }
    assert!(ProgramError::Empty.source().is_none());
}
