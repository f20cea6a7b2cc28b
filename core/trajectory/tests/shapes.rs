//! Shapes: closure, analytic derivatives against finite differences, and the validation of
//! eq. (4) terms against direct evaluation.

use core::f64::consts::PI;

use dualv_trajectory::strategies::{config, shape_spec};
use dualv_trajectory::{AxisSpec, Shape, ShapeError, Term, TermDefect};
use proptest::prelude::*;

fn fd_ok(shape: &Shape, l: f64) -> Result<(), TestCaseError> {
    let h = 1e-5;
    let (a, b, p) = (shape.eval(l - h), shape.eval(l + h), shape.eval(l));
    let scale = p.d1.amax().max(p.d2.amax()).max(p.d3.amax()).max(1e-3);
    let tol = 1e-7 * scale;
    prop_assert!(((b.pose - a.pose) / (2.0 * h) - p.d1).amax() < tol);
    prop_assert!(((b.d1 - a.d1) / (2.0 * h) - p.d2).amax() < tol);
    prop_assert!(((b.d2 - a.d2) / (2.0 * h) - p.d3).amax() < tol);
    Ok(())
}

/// A general eq. (4) term with integer or half-integer powers and frequencies.
fn general_term() -> impl Strategy<Value = Term> {
    (
        -0.02..0.02f64,
        0u8..8,
        1u8..7,
        -0.02..0.02f64,
        0u8..8,
        1u8..7,
    )
        .prop_map(|(a, alpha2, n1_2, b, beta2, n2_2)| Term {
            a,
            alpha: alpha2 as f64 / 2.0,
            n1: n1_2 as f64 / 2.0,
            b,
            beta: beta2 as f64 / 2.0,
            n2: n2_2 as f64 / 2.0,
        })
}

proptest! {
    #![proptest_config(config(256))]

    /// Every built-in shape with random centre and size is closed: X(2 pi) = X(0).
    #[test]
    fn builtin_shapes_are_closed(spec in shape_spec()) {
        let shape = spec.build().unwrap();
        let gap = shape.eval(2.0 * PI).pose - shape.eval(0.0).pose;
        prop_assert!(gap.amax() < 1e-15, "gap {gap:?}");
    }

    /// dX/dlambda, d2X/dlambda2 and d3X/dlambda3 match central differences.
    #[test]
    fn builtin_derivatives_match_finite_differences(spec in shape_spec(), l in 0.0..(2.0 * PI)) {
        fd_ok(&spec.build().unwrap(), l)?;
    }

    /// For general terms, the validation agrees with direct evaluation: an accepted shape
    /// is finite with its three derivatives everywhere on [0, 2 pi] and matches finite
    /// differences; a refused one has a reason that direct evaluation confirms.
    #[test]
    fn general_terms_are_refused_exactly_when_undefined(
        x in prop::collection::vec(general_term(), 1..3),
        y in prop::collection::vec(general_term(), 1..3),
    ) {
        match Shape::new(AxisSpec::new(0.0, x.clone()), AxisSpec::new(0.0, y.clone()), AxisSpec::default()) {
            Ok(shape) => {
                for k in 0..=400 {
                    let l = 2.0 * PI * k as f64 / 400.0;
                    let p = shape.eval(l);
                    for v in [p.pose, p.d1, p.d2, p.d3] {
                        prop_assert!(v.iter().all(|c| c.is_finite()), "not finite at {l}: {p:?}");
                    }
                    if k % 20 == 10 {
                        fd_ok(&shape, l)?;
                    }
                }
            }
            Err(ShapeError::Term { axis, term, half, defect }) => {
                let t = if axis == dualv_trajectory::Axis::X { x[term] } else { y[term] };
                let (power, freq, is_cos) = match half {
                    dualv_trajectory::Trig::Cos => (t.alpha, t.n1, true),
                    dualv_trajectory::Trig::Sin => (t.beta, t.n2, false),
                };
                // The base function over a fine grid of [0, 2 pi].
                let base: Vec<f64> = (0..=4000)
                    .map(|k| {
                        let arg = freq * 2.0 * PI * k as f64 / 4000.0;
                        if is_cos { arg.cos() } else { arg.sin() }
                    })
                    .collect();
                match defect {
                    TermDefect::NegativeBase { .. } => {
                        prop_assert!(power.fract() != 0.0);
                        prop_assert!(base.iter().any(|&h| h < -1e-3));
                    }
                    TermDefect::Unbounded { order, .. } => {
                        prop_assert!(power.fract() != 0.0 && power < 3.0);
                        prop_assert_eq!(order as f64, power.floor() + 1.0);
                        prop_assert!(base.iter().any(|&h| h.abs() < 1e-12));
                    }
                    other => prop_assert!(false, "unexpected defect {other:?}"),
                }
            }
            // Half-integer frequencies can leave the curve open.
            Err(ShapeError::NotClosed { gap }) => prop_assert!(gap.amax() > 1e-9),
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}

/// The circle's first derivative at lambda = 0 is (0, r): with lambda-dot = 2 pi / T it
/// gives the classical v_d(0) of eq. (10).
#[test]
fn circle_derivatives_at_start() {
    let r = 0.04;
    let p = Shape::circle([0.0, 0.04], r).unwrap().eval(0.0);
    assert_eq!(p.d1.x, 0.0);
    assert_eq!(p.d1.y, r);
    assert_eq!(p.d2.x, -r);
}

/// Bad built-in parameters name the parameter.
#[test]
fn builtin_parameters_are_checked() {
    let e = Shape::circle([0.0, 0.0], -0.01).unwrap_err();
    assert_eq!(
        e.to_string(),
        "radius: expected finite and > 0 but was -0.01"
    );
    assert!(Shape::deltoid([0.0, f64::NAN], 0.01).is_err());
}
