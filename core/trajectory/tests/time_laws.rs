//! Time laws: the boundary conditions of eq. (15), eq. (16) as printed, continuity at the
//! blend ends, and analytic derivatives against finite differences.

use core::f64::consts::PI;

use dualv_trajectory::strategies::{config, duration_and_blend};
use dualv_trajectory::{LambdaState, TimeLaw};
use proptest::prelude::*;

const SPAN: f64 = 2.0 * PI;

fn laws(t: f64, tau: f64) -> [TimeLaw; 2] {
    [
        TimeLaw::trapezoid(t, tau, SPAN).unwrap(),
        TimeLaw::trapezoid_c3(t, tau, SPAN).unwrap(),
    ]
}

/// Eq. (16) exactly as printed in the paper (t from the segment start, lambda_0 = 0,
/// lambda_f = 2 pi), written independently of the crate.
fn eq16(t: f64, big_t: f64, tau: f64) -> f64 {
    let k = SPAN / (2.0 * tau.powi(3) * (big_t - tau));
    if t <= tau {
        k * (-t.powi(4) + 2.0 * tau * t.powi(3))
    } else if t <= big_t - tau {
        SPAN / (big_t - tau) * (t - tau / 2.0)
    } else {
        k * ((t - big_t).powi(4) + 2.0 * tau * (t - big_t).powi(3)) + SPAN
    }
}

fn fd_check(law: &TimeLaw, t: f64) -> Result<(), TestCaseError> {
    let h = 1e-6;
    let (a, b) = (law.eval(t - h), law.eval(t + h));
    let s = law.eval(t);
    let scale = law.span() / law.duration();
    prop_assert!(((b.lambda - a.lambda) / (2.0 * h) - s.rate).abs() < 1e-6 * scale);
    prop_assert!(
        ((b.rate - a.rate) / (2.0 * h) - s.accel).abs()
            < 1e-5 * scale / law.blend().max(law.duration() / 10.0)
    );
    prop_assert!(
        ((b.accel - a.accel) / (2.0 * h) - s.jerk).abs()
            < 1e-4 * scale / law.blend().powi(2).max(1e-4),
        "jerk {} vs {}",
        s.jerk,
        (b.accel - a.accel) / (2.0 * h)
    );
    Ok(())
}

proptest! {
    #![proptest_config(config(256))]

    /// Eq. (15): lambda = 0, lambda-dot = lambda-ddot = 0 at t = 0; lambda = 2 pi and the
    /// same zeros at t = T, exactly (bit for bit). The C3 law also has zero jerk at both
    /// ends.
    #[test]
    fn boundary_conditions_of_eq15_hold_exactly((t, tau) in duration_and_blend()) {
        for law in laws(t, tau) {
            let start = law.eval(0.0);
            let end = law.eval(t);
            prop_assert_eq!(start.lambda, 0.0);
            prop_assert_eq!(start.rate, 0.0);
            prop_assert_eq!(start.accel, 0.0);
            prop_assert_eq!(end.lambda, SPAN);
            prop_assert_eq!(end.rate, 0.0);
            prop_assert_eq!(end.accel, 0.0);
        }
        let c3 = &laws(t, tau)[1];
        prop_assert_eq!(c3.eval(0.0).jerk, 0.0);
        prop_assert_eq!(c3.eval(t).jerk, 0.0);
    }

    /// The trapezoid is eq. (16) as printed.
    #[test]
    fn trapezoid_is_eq16((t, tau) in duration_and_blend(), u in 0.0..=1.0f64) {
        let law = &laws(t, tau)[0];
        let at = u * t;
        prop_assert!((law.eval(at).lambda - eq16(at, t, tau)).abs() < 1e-12);
    }

    /// Analytic lambda-dot, lambda-ddot and jerk match central differences, away from the
    /// blend ends (where the jerk of eq. 16 jumps).
    #[test]
    fn derivatives_match_finite_differences((t, tau) in duration_and_blend(), u in 0.0..=1.0f64) {
        for law in laws(t, tau) {
            let at = u * t;
            let [b1, b2] = law.breakpoints().unwrap();
            let away = [0.0, b1, b2, t].iter().all(|b| (at - b).abs() > 1e-4);
            prop_assume!(away);
            fd_check(&law, at)?;
        }
    }

    /// Continuity at the blend ends: both laws are C2 there (lambda, rate, accel meet);
    /// the C3 law's jerk meets too, while eq. (16)'s jumps by 12 K tau.
    #[test]
    fn blend_ends_are_c2_and_c3_for_the_c3_law((t, tau) in duration_and_blend()) {
        let h = 1e-9;
        for (i, law) in laws(t, tau).iter().enumerate() {
            for b in law.breakpoints().unwrap() {
                let (l, r): (LambdaState, LambdaState) = (law.eval(b - h), law.eval(b + h));
                let scale = SPAN / t;
                prop_assert!((r.lambda - l.lambda).abs() < 1e-6 * SPAN);
                prop_assert!((r.rate - l.rate).abs() < 1e-6 * scale);
                prop_assert!((r.accel - l.accel).abs() < 1e-4 * scale / tau);
                let jerk_change = (r.jerk - l.jerk).abs();
                let k = SPAN / (t - tau) / (2.0 * tau.powi(3));
                if i == 1 {
                    prop_assert!(jerk_change < 1e-3 * scale / (tau * tau));
                } else if t - 2.0 * tau > 1e-6 {
                    prop_assert!((jerk_change - 12.0 * k * tau).abs() < 1e-3 * 12.0 * k * tau);
                }
            }
        }
    }

    /// lambda never goes backwards: lambda-dot >= 0, and lambda stays in [0, 2 pi].
    #[test]
    fn lambda_is_monotone((t, tau) in duration_and_blend(), u in 0.0..=1.0f64) {
        for law in laws(t, tau) {
            let s = law.eval(u * t);
            prop_assert!(s.rate >= 0.0);
            prop_assert!((0.0..=SPAN).contains(&s.lambda));
        }
    }
}

/// The classical law keeps its constant rate up to both ends: the jumps are there.
#[test]
fn affine_law_starts_and_ends_at_full_speed() {
    let law = TimeLaw::affine(0.5, SPAN).unwrap();
    assert_eq!(law.eval(0.0).rate, SPAN / 0.5);
    assert_eq!(law.eval(0.5).rate, SPAN / 0.5);
    assert_eq!(law.eval(0.5).lambda, SPAN);
}
