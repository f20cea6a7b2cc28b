//! Issue 15 (mutation testing of shape.rs): the validation of eq. (4) terms on the edges of
//! its rules, where the base function only just reaches zero or only just turns negative
//! on [0, 2 pi], and the built-in shapes' parameter checks at zero.
//!
//! A term whose base reaches zero only at lambda = 2 pi (cos(lambda / 4)) leaves the curve
//! open by its weight, so these terms get a weight below the closure tolerance (1e-9 m):
//! the rules decide by the base function's range on [0, 2 pi], whatever the weight.

use dualv_trajectory::{Axis, AxisSpec, Shape, ShapeError, Term, TermDefect, Trig};

const TINY: f64 = 5e-10;

fn on_x(term: Term) -> Result<Shape, ShapeError> {
    Shape::new(
        AxisSpec::new(0.0, vec![term]),
        AxisSpec::default(),
        AxisSpec::default(),
    )
}

fn defect(r: Result<Shape, ShapeError>) -> Option<(Trig, TermDefect)> {
    match r {
        Ok(_) => None,
        Err(ShapeError::Term {
            axis: Axis::X,
            term: 0,
            half,
            defect,
        }) => Some((half, defect)),
        Err(e) => panic!("unexpected error {e:?}"),
    }
}

/// cos(lambda / 4) sweeps [0, pi/2] over [0, 2 pi]: it reaches 0 at the end and never turns
/// negative. So a non-integer power of at least 3 is accepted (defined, with bounded
/// derivatives up to the jerk), a negative power refused as infinite there, and a
/// non-integer power below 3 refused for its unbounded derivative.
#[test]
fn issue_15_a_cosine_that_only_reaches_zero_is_not_negative() {
    let quarter_cos = |alpha| Term {
        a: TINY,
        alpha,
        n1: 0.25,
        ..Term::default()
    };
    let shape = on_x(quarter_cos(3.5)).expect("cos^3.5(lambda / 4) is defined on [0, 2 pi]");
    for k in 0..=64 {
        let l = 2.0 * core::f64::consts::PI * k as f64 / 64.0;
        let p = shape.eval(l);
        let want = TINY * (l / 4.0).cos().max(0.0).powf(3.5);
        assert!(
            (p.pose.x - want).abs() < 1e-24,
            "lambda {l}: {} vs {want}",
            p.pose.x
        );
    }
    assert_eq!(
        defect(on_x(quarter_cos(-1.0))),
        Some((
            Trig::Cos,
            TermDefect::Unbounded {
                power: -1.0,
                order: 0
            }
        ))
    );
    assert_eq!(
        defect(on_x(quarter_cos(2.5))),
        Some((
            Trig::Cos,
            TermDefect::Unbounded {
                power: 2.5,
                order: 3
            }
        ))
    );
    // Just past a quarter turn, the cosine turns negative before lambda = 2 pi.
    let past = Term {
        n1: 0.2501,
        ..quarter_cos(3.5)
    };
    assert_eq!(
        defect(on_x(past)),
        Some((Trig::Cos, TermDefect::NegativeBase { power: 3.5 }))
    );
}

/// A sine of negative frequency turns negative at once: a non-integer power is refused
/// however slow the sine; an integer power of it is fine.
#[test]
fn issue_15_a_sine_of_negative_frequency_turns_negative_at_once() {
    let slow_sine = |beta, n2| Term {
        b: TINY,
        beta,
        n2,
        ..Term::default()
    };
    for n2 in [-0.25, -0.5, -0.01] {
        assert_eq!(
            defect(on_x(slow_sine(3.5, n2))),
            Some((Trig::Sin, TermDefect::NegativeBase { power: 3.5 })),
            "n2 = {n2}"
        );
    }
    assert!(on_x(slow_sine(3.5, 0.25)).is_ok());
    assert!(on_x(slow_sine(3.0, -0.5)).is_ok());
}

/// Integer powers are exact up to 64, also of a base that turns negative; a power 0 of a
/// sine, which is zero at lambda = 0, is the constant weight (not refused as 0^0).
#[test]
fn issue_15_integer_powers_up_to_64_and_the_zeroth_power() {
    let shape = on_x(Term {
        a: 0.01,
        alpha: 64.0,
        ..Term::default()
    })
    .expect("cos^64 is an integer power");
    let l: f64 = 0.3;
    let want = 0.01 * l.cos().powi(64);
    assert!((shape.eval(l).pose.x - want).abs() < 1e-18);
    assert!((shape.eval(l).d1.x - 0.01 * 64.0 * l.cos().powi(63) * -l.sin()).abs() < 1e-16);

    // Above 64 it is refused, and the message says why: it is an integer.
    let too_high = on_x(Term {
        a: 0.01,
        alpha: 65.0,
        ..Term::default()
    })
    .expect_err("cos^65 of a base that turns negative is beyond the exact powers");
    let message = too_high.to_string();
    assert!(
        message.contains("alpha = 65")
            && message.contains("up to 64")
            && !message.contains("not an integer"),
        "{message}"
    );

    let constant = on_x(Term {
        b: 0.02,
        beta: 0.0,
        ..Term::default()
    })
    .expect("sin^0 = 1");
    for l in [0.0, 1.0, 3.0] {
        let p = constant.eval(l);
        assert_eq!(p.pose.x, 0.02);
        assert_eq!((p.d1.x, p.d2.x, p.d3.x), (0.0, 0.0, 0.0));
    }
}

/// Built-in shapes refuse a size of zero (a point is not a shape), naming the parameter.
#[test]
fn issue_15_builtin_shapes_refuse_a_zero_size() {
    let param = |r: Result<Shape, ShapeError>| match r {
        Err(ShapeError::InvalidParameter {
            parameter, value, ..
        }) => (parameter, value),
        other => panic!("{other:?}"),
    };
    assert_eq!(param(Shape::circle([0.0, 0.0], 0.0)), ("radius", 0.0));
    assert_eq!(
        param(Shape::ellipse([0.0, 0.0], [0.01, 0.0])),
        ("semi_axes[1]", 0.0)
    );
    assert_eq!(
        param(Shape::ellipse([0.0, 0.0], [0.0, 0.01])),
        ("semi_axes[0]", 0.0)
    );
    assert_eq!(param(Shape::tear([0.0, 0.0], 0.0, 0.01)), ("width", 0.0));
    assert_eq!(param(Shape::tear([0.0, 0.0], 0.01, 0.0)), ("height", 0.0));
    assert_eq!(
        param(Shape::deltoid([0.0, 0.0], 0.0)),
        ("rolling_radius", 0.0)
    );
    assert_eq!(
        param(Shape::tear([0.0, 0.0], 0.01, f64::INFINITY)).0,
        "height"
    );
    assert!(Shape::circle([0.0, 0.0], f64::MIN_POSITIVE).is_ok());
}

/// A shape gives back the axes it was built from (to write it to a file again).
#[test]
fn issue_15_a_shape_gives_back_its_axes() {
    let x = AxisSpec::new(0.01, vec![Term::cos(0.02, 1.0), Term::cos(0.005, 3.0)]);
    let y = AxisSpec::new(-0.02, vec![Term::sin(0.01, 2.0)]);
    let theta = AxisSpec::new(0.1, vec![Term::sin(0.05, 1.0)]);
    let shape = Shape::new(x.clone(), y.clone(), theta.clone()).unwrap();
    assert_eq!(shape.axes(), &[x, y, theta]);
    assert_eq!(Axis::X.name(), "x");
    assert_eq!(Axis::Y.name(), "y");
    assert_eq!(Axis::Theta.name(), "theta");
}
