//! Issue 15 (mutation testing of time_law.rs): the time laws against closed-form values of
//! the trapezoidal profile worked out by hand, their point symmetry about (T/2, span/2),
//! the one-sided jerk at the blend ends, the exact end of the affine law, validation at
//! the edges of the accepted ranges, and the timing names used in files.

use core::f64::consts::PI;

use dualv_trajectory::strategies::{config, duration_and_blend};
use dualv_trajectory::{TimeLaw, TimeLawKind, Timing, TimingError};
use proptest::prelude::*;

/// |a - b| within `rel` of the larger magnitude (or of 1e-300, so that 0 == 0 passes).
fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

/// The quartic trapezoid of eq. (16) at its characteristic instants, from
/// V = span / (T - tau) and K = V / (2 tau^3), worked out by hand:
/// - first blend, s = t / tau: lambda = K tau^4 (2 s^3 - s^4), rate = K tau^3 (6 s^2 - 4 s^3),
///   accel = 12 K tau^2 s (1 - s), jerk = 12 K tau (1 - 2 s); at s = 1/2: lambda = 3/16 K
///   tau^4, rate = V / 2, accel = 3 K tau^2 (its peak), jerk = 0;
/// - at t = tau: lambda = V tau / 2, rate = V, accel = 0, and the jerk after the instant
///   is the cruise's, 0 (it was -12 K tau just before);
/// - at t = T - tau: lambda = span - V tau / 2, and the jerk after the instant is that of
///   the last blend's start, -12 K tau;
/// - at t = T: rest, jerk 0 after the end.
#[test]
fn issue_15_trapezoid_matches_its_closed_form_at_the_blend_instants() {
    for (big_t, tau, span) in [
        (0.5, 0.1, 2.0 * PI),
        (1.3, 0.4, 2.0 * PI),
        (0.8, 0.4, 2.0 * PI), // tau = T/2: no cruise
        (2.0, 0.25, 3.0),
        (1.0, 0.3, -2.0), // a negative span runs backwards
    ] {
        let law = TimeLaw::trapezoid(big_t, tau, span).unwrap();
        let v = span / (big_t - tau);
        let k = v / (2.0 * tau * tau * tau);
        let what = format!("T = {big_t}, tau = {tau}, span = {span}");

        let mid = law.eval(tau / 2.0);
        assert!(
            close(mid.lambda, 3.0 / 16.0 * k * tau.powi(4), 1e-12),
            "{what}: {mid:?}"
        );
        assert!(close(mid.rate, v / 2.0, 1e-12), "{what}: {mid:?}");
        assert!(
            close(mid.accel, 3.0 * k * tau * tau, 1e-12),
            "{what}: {mid:?}"
        );
        assert!(mid.jerk.abs() < 1e-9 * (k * tau).abs(), "{what}: {mid:?}");

        let quarter = law.eval(tau / 4.0);
        assert!(
            close(quarter.jerk, 6.0 * k * tau, 1e-12),
            "{what}: {quarter:?}"
        );
        assert!(close(law.eval(0.0).jerk, 12.0 * k * tau, 1e-12), "{what}");

        let end_of_first = law.eval(tau);
        assert!(close(end_of_first.lambda, v * tau / 2.0, 1e-12), "{what}");
        assert!(close(end_of_first.rate, v, 1e-12), "{what}");
        assert!(
            end_of_first.accel.abs() < 1e-12 * (k * tau * tau).abs(),
            "{what}"
        );
        if big_t > 2.0 * tau {
            assert_eq!(end_of_first.jerk, 0.0, "{what}: jerk after t = tau");
        }

        let start_of_last = law.eval(big_t - tau);
        assert!(
            close(start_of_last.lambda, span - v * tau / 2.0, 1e-12),
            "{what}"
        );
        assert!(close(start_of_last.rate, v, 1e-12), "{what}");
        // Also for tau = T/2, where T - tau = tau ends the first blend: the jerk is the
        // value after the instant, the last blend's.
        assert!(
            close(start_of_last.jerk, -12.0 * k * tau, 1e-9),
            "{what}: jerk after t = T - tau: {start_of_last:?}"
        );
        let last_mid = law.eval(big_t - tau / 2.0);
        assert!(close(last_mid.accel, -3.0 * k * tau * tau, 1e-12), "{what}");
        assert!(close(last_mid.rate, v / 2.0, 1e-12), "{what}");

        let end = law.eval(big_t);
        assert_eq!(end.jerk, 0.0, "{what}: jerk after the end");
        assert_eq!(end.lambda, span, "{what}");
    }
}

/// The C3 trapezoid's blend is the quintic smoothstep of the rate, v = V (10 s^3 - 15 s^4 +
/// 6 s^5), s = t / tau. By hand: at s = 1/2, lambda = V tau (5/2 s^4 - 3 s^5 + s^6) =
/// 5/64 V tau, rate = V / 2, accel = 30 V s^2 (1 - s)^2 / tau = 15/8 V / tau, jerk =
/// 60 V s (1 - s)(1 - 2 s) / tau^2 = 0; at s = 1/4: jerk = 60 V (1/4)(3/4)(1/2) / tau^2 =
/// 45/8 V / tau^2; at s = 1: lambda = V tau / 2, the cruise's.
#[test]
fn issue_15_c3_trapezoid_matches_its_closed_form() {
    for (big_t, tau, span) in [(0.5, 0.1, 2.0 * PI), (1.2, 0.6, 2.0 * PI), (2.0, 0.7, -1.5)] {
        let law = TimeLaw::trapezoid_c3(big_t, tau, span).unwrap();
        let v = span / (big_t - tau);
        let what = format!("T = {big_t}, tau = {tau}, span = {span}");
        let mid = law.eval(tau / 2.0);
        assert!(
            close(mid.lambda, 5.0 / 64.0 * v * tau, 1e-12),
            "{what}: {mid:?}"
        );
        assert!(close(mid.rate, v / 2.0, 1e-12), "{what}: {mid:?}");
        assert!(
            close(mid.accel, 15.0 / 8.0 * v / tau, 1e-12),
            "{what}: {mid:?}"
        );
        assert!(
            mid.jerk.abs() < 1e-9 * (v / (tau * tau)).abs(),
            "{what}: {mid:?}"
        );
        let quarter = law.eval(tau / 4.0);
        assert!(
            close(quarter.jerk, 45.0 / 8.0 * v / (tau * tau), 1e-12),
            "{what}: {quarter:?}"
        );
        assert!(close(law.eval(tau).lambda, v * tau / 2.0, 1e-12), "{what}");
        // The last blend mirrors the first: at T - tau/4 the jerk is the same, the
        // acceleration at T - tau/2 the opposite.
        let last_quarter = law.eval(big_t - tau / 4.0);
        assert!(
            close(last_quarter.jerk, 45.0 / 8.0 * v / (tau * tau), 1e-9),
            "{what}: {last_quarter:?}"
        );
        let last_mid = law.eval(big_t - tau / 2.0);
        assert!(close(last_mid.accel, -15.0 / 8.0 * v / tau, 1e-9), "{what}");
        assert!(
            close(last_mid.lambda, span - 5.0 / 64.0 * v * tau, 1e-12),
            "{what}"
        );
        if big_t > 2.0 * tau {
            let cruise = law.eval(big_t / 2.0);
            assert!(
                close(cruise.lambda, span / 2.0, 1e-12),
                "{what}: {cruise:?}"
            );
            assert_eq!((cruise.accel, cruise.jerk), (0.0, 0.0), "{what}");
        }
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// Both trapezoids are point-symmetric about (T/2, span/2): lambda(T - t) = span -
    /// lambda(t), the rate and the jerk are even about T/2, the acceleration odd. Checked
    /// away from the blend ends, where the quartic law's jerk jumps.
    #[test]
    fn issue_15_trapezoids_are_point_symmetric((big_t, tau) in duration_and_blend(), u in 0.0..=0.5f64) {
        let span = 2.0 * PI;
        let t = u * big_t;
        prop_assume!((t - tau).abs() > 1e-6 && t > 1e-6);
        for law in [
            TimeLaw::trapezoid(big_t, tau, span).unwrap(),
            TimeLaw::trapezoid_c3(big_t, tau, span).unwrap(),
        ] {
            let (a, b) = (law.eval(t), law.eval(big_t - t));
            let rate_scale = span / big_t;
            prop_assert!((a.lambda + b.lambda - span).abs() < 1e-12 * span, "{a:?} {b:?}");
            prop_assert!((a.rate - b.rate).abs() < 1e-10 * rate_scale, "{a:?} {b:?}");
            prop_assert!((a.accel + b.accel).abs() < 1e-9 * rate_scale / tau, "{a:?} {b:?}");
            prop_assert!((a.jerk - b.jerk).abs() < 1e-8 * rate_scale / (tau * tau), "{a:?} {b:?}");
        }
    }

    /// The affine law: lambda = span t / T with a constant rate, zero acceleration and
    /// jerk, and at t = T exactly the span (not span / T * T, which round-off can miss).
    #[test]
    fn issue_15_affine_law_is_linear_and_ends_exactly_on_the_span(
        big_t in 0.05..5.0f64,
        span in -10.0..10.0f64,
        u in 0.0..1.0f64,
    ) {
        let law = TimeLaw::affine(big_t, span).unwrap();
        let s = law.eval(u * big_t);
        prop_assert!((s.lambda - span * u).abs() <= 1e-15 * span.abs().max(1.0));
        prop_assert_eq!(s.rate, span / big_t);
        prop_assert_eq!((s.accel, s.jerk), (0.0, 0.0));
        prop_assert_eq!(law.eval(big_t).lambda, span);
        prop_assert_eq!(law.eval(big_t + 1.0).lambda, span);
        prop_assert_eq!(law.eval(-1.0).lambda, 0.0);
    }
}

/// Some durations where span / T * T is not the span in floating point: the affine law must
/// still end exactly on it (the next segment starts there).
#[test]
fn issue_15_affine_law_ends_on_the_span_where_round_off_would_miss_it() {
    let span = 2.0 * PI;
    let missed: Vec<f64> = (1..2000)
        .map(|k| k as f64 * 1e-3)
        .filter(|&t| span / t * t != span)
        .collect();
    assert!(missed.len() > 10, "too few durations that round off");
    for t in missed {
        assert_eq!(
            TimeLaw::affine(t, span).unwrap().eval(t).lambda,
            span,
            "T = {t}"
        );
    }
}

/// What a law reports about itself: kind, duration, blend (0 for the affine law), span
/// and its breakpoints tau and T - tau.
#[test]
fn issue_15_a_law_reports_its_parameters() {
    let affine = TimeLaw::affine(0.7, 3.5).unwrap();
    assert_eq!(affine.kind(), TimeLawKind::Affine);
    assert_eq!(
        (affine.duration(), affine.blend(), affine.span()),
        (0.7, 0.0, 3.5)
    );
    assert_eq!(affine.breakpoints(), None);
    let trapezoid = TimeLaw::trapezoid(0.7, 0.2, 3.5).unwrap();
    assert_eq!(trapezoid.kind(), TimeLawKind::Trapezoid);
    assert_eq!(
        (trapezoid.duration(), trapezoid.blend(), trapezoid.span()),
        (0.7, 0.2, 3.5)
    );
    assert_eq!(trapezoid.breakpoints(), Some([0.2, 0.7 - 0.2]));
    let c3 = TimeLaw::trapezoid_c3(0.7, 0.2, 3.5).unwrap();
    assert_eq!(c3.kind(), TimeLawKind::TrapezoidC3);
    assert_eq!(c3.breakpoints(), Some([0.2, 0.7 - 0.2]));
}

/// Validation at the edges: T must be finite and > 0 (0 is refused), the span finite,
/// 0 < tau <= T/2 (T/2 accepted, the next float above refused), each error with the
/// value found.
#[test]
fn issue_15_validation_accepts_exactly_the_documented_ranges() {
    for t in [0.0, -0.0, f64::INFINITY, f64::NAN] {
        match TimeLaw::affine(t, 1.0) {
            Err(TimingError::Duration { value }) => assert!(value.is_nan() || value == t),
            other => panic!("T = {t}: {other:?}"),
        }
        assert!(matches!(
            TimeLaw::trapezoid(t, 0.1, 1.0),
            Err(TimingError::Duration { .. })
        ));
    }
    assert!(TimeLaw::affine(f64::MIN_POSITIVE, 1.0).is_ok());
    for span in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for law in [
            TimeLaw::affine(1.0, span),
            TimeLaw::trapezoid(1.0, 0.1, span),
            TimeLaw::trapezoid_c3(1.0, 0.1, span),
        ] {
            match law {
                Err(TimingError::Span { value }) => {
                    assert!(value.is_nan() == span.is_nan() && (span.is_nan() || value == span))
                }
                other => panic!("span {span}: {other:?}"),
            }
        }
    }
    assert!(TimeLaw::affine(1.0, 0.0).is_ok());
    let above_half = f64::from_bits(0.25f64.to_bits() + 1);
    for make in [TimeLaw::trapezoid, TimeLaw::trapezoid_c3] {
        assert!(make(0.5, 0.25, 1.0).is_ok());
        assert_eq!(
            make(0.5, above_half, 1.0),
            Err(TimingError::Blend {
                blend: above_half,
                duration: 0.5
            })
        );
        assert!(make(0.5, f64::MIN_POSITIVE, 1.0).is_ok());
    }
}

/// The timing names of program files and parameters, both ways, and `Timing::law` building
/// the law of the timing's kind with its blend.
#[test]
fn issue_15_timing_names_and_laws() {
    let timings = [
        (Timing::Classical, "classical", TimeLawKind::Affine),
        (
            Timing::Trapezoid { blend: 0.15 },
            "trapezoid",
            TimeLawKind::Trapezoid,
        ),
        (
            Timing::TrapezoidC3 { blend: 0.15 },
            "trapezoid_c3",
            TimeLawKind::TrapezoidC3,
        ),
    ];
    for (timing, name, kind) in timings {
        assert_eq!(timing.name(), name);
        assert_eq!(Timing::from_name(name, 0.15), Some(timing));
        let law = timing.law(0.9, 2.5).unwrap();
        assert_eq!(law.kind(), kind);
        assert_eq!((law.duration(), law.span()), (0.9, 2.5));
        if kind != TimeLawKind::Affine {
            assert_eq!(law.blend(), 0.15);
        }
    }
    assert_eq!(Timing::from_name("trapezoidal", 0.1), None);
    assert_eq!(Timing::from_name("", 0.1), None);
    assert!(matches!(
        Timing::Trapezoid { blend: 0.5 }.law(0.9, 2.5),
        Err(TimingError::Blend { .. })
    ));
}
