//! Time laws lambda(t) on [0, T] that take a shape from lambda = 0 to lambda = span
//! (2 pi for a closed shape), with lambda-dot, lambda-ddot and the third derivative.
//!
//! - [`TimeLawKind::Affine`]: the classical method, lambda = span t / T (eq. 9-12). The
//!   velocity and acceleration of the shape jump at both ends.
//! - [`TimeLawKind::Trapezoid`]: the paper's trapezoidal velocity profile with quartic
//!   blends of duration tau (eq. 16, t measured from the segment start, lambda_0 = 0,
//!   lambda_f = span). Checked: lambda-ddot = 12 K t (tau - t) in the first blend, zero at
//!   t = 0 and t = tau, so the law is C2 (the jerk jumps by 12 K tau at the four blend
//!   ends) and meets the boundary conditions of eq. (15) exactly.
//! - [`TimeLawKind::TrapezoidC3`]: an extension beyond the paper, the same trapezoid whose
//!   velocity blends are the quintic smoothstep v = V (10 s^3 - 15 s^4 + 6 s^5), s = t/tau,
//!   so that lambda-ddot and the jerk are zero at both ends of each blend: the law is C3,
//!   with lambda-dot = lambda-ddot = jerk = 0 at t = 0 and t = T.
//!
//! Both trapezoids have cruise rate V = span / (T - tau): each blend covers V tau / 2.

use core::fmt;

use serde::{Deserialize, Serialize};

/// lambda and its time derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LambdaState {
    /// lambda [rad].
    pub lambda: f64,
    /// d lambda / dt [rad/s].
    pub rate: f64,
    /// d^2 lambda / dt^2 [rad/s^2].
    pub accel: f64,
    /// d^3 lambda / dt^3 [rad/s^3]; where it jumps (the ends of the affine law, the blend
    /// ends of the quartic trapezoid) the value after the instant is given.
    pub jerk: f64,
}

/// The shape of a time law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeLawKind {
    /// Classical: lambda affine in t (eq. 9-11).
    Affine,
    /// The paper's trapezoid with quartic blends (eq. 16); C2.
    Trapezoid,
    /// Trapezoid with quintic-smoothstep velocity blends; C3.
    TrapezoidC3,
}

/// Why a time law cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimingError {
    /// The duration T is not finite and > 0.
    Duration {
        /// The value found [s].
        value: f64,
    },
    /// The blend time tau is not in (0, T/2].
    Blend {
        /// tau [s].
        blend: f64,
        /// T [s].
        duration: f64,
    },
    /// The lambda span is not finite.
    Span {
        /// The value found [rad].
        value: f64,
    },
}

impl fmt::Display for TimingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            TimingError::Duration { value } => {
                write!(f, "duration: expected finite and > 0 s but was {value} s")
            }
            TimingError::Blend { blend, duration } => write!(
                f,
                "blend time tau: expected 0 < tau <= T/2 = {} s but was {blend} s",
                duration / 2.0
            ),
            TimingError::Span { value } => {
                write!(f, "lambda span: expected finite but was {value}")
            }
        }
    }
}

impl std::error::Error for TimingError {}

/// A time law lambda(t) on [0, T], validated. Outside [0, T] the time is clamped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TimeLaw {
    kind: TimeLawKind,
    duration: f64,
    blend: f64,
    span: f64,
    /// Cruise rate span / (T - tau) (span / T for the affine law) [rad/s].
    cruise: f64,
}

impl TimeLaw {
    /// The classical law lambda = span t / T.
    pub fn affine(duration: f64, span: f64) -> Result<Self, TimingError> {
        check_duration_span(duration, span)?;
        Ok(TimeLaw {
            kind: TimeLawKind::Affine,
            duration,
            blend: 0.0,
            span,
            cruise: span / duration,
        })
    }

    /// The paper's trapezoid, eq. (16), with blend time `blend` = tau, 0 < tau <= T/2.
    pub fn trapezoid(duration: f64, blend: f64, span: f64) -> Result<Self, TimingError> {
        Self::blended(TimeLawKind::Trapezoid, duration, blend, span)
    }

    /// The C3 trapezoid (quintic-smoothstep velocity blends), 0 < tau <= T/2.
    pub fn trapezoid_c3(duration: f64, blend: f64, span: f64) -> Result<Self, TimingError> {
        Self::blended(TimeLawKind::TrapezoidC3, duration, blend, span)
    }

    fn blended(
        kind: TimeLawKind,
        duration: f64,
        blend: f64,
        span: f64,
    ) -> Result<Self, TimingError> {
        check_duration_span(duration, span)?;
        // Written so that NaN fails too.
        if !(blend > 0.0 && blend <= duration / 2.0) {
            return Err(TimingError::Blend { blend, duration });
        }
        Ok(TimeLaw {
            kind,
            duration,
            blend,
            span,
            cruise: span / (duration - blend),
        })
    }

    /// The kind of law.
    pub fn kind(&self) -> TimeLawKind {
        self.kind
    }

    /// T [s].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// tau [s]; 0 for the affine law.
    pub fn blend(&self) -> f64 {
        self.blend
    }

    /// lambda_f - lambda_0 [rad].
    pub fn span(&self) -> f64 {
        self.span
    }

    /// The instants inside (0, T) where the law changes piece: tau and T - tau for the
    /// trapezoids (equal when tau = T/2), none for the affine law.
    pub fn breakpoints(&self) -> Option<[f64; 2]> {
        match self.kind {
            TimeLawKind::Affine => None,
            _ => Some([self.blend, self.duration - self.blend]),
        }
    }

    /// lambda and its derivatives at time `t` [s] from the start of the law; `t` is
    /// clamped to [0, T].
    #[inline]
    pub fn eval(&self, t: f64) -> LambdaState {
        let t = t.clamp(0.0, self.duration);
        let big_t = self.duration;
        let v = self.cruise;
        match self.kind {
            TimeLawKind::Affine => LambdaState {
                lambda: if t >= big_t { self.span } else { v * t },
                rate: v,
                accel: 0.0,
                jerk: 0.0,
            },
            TimeLawKind::Trapezoid => {
                let tau = self.blend;
                // K = (lambda_f - lambda_0) / (2 tau^3 (T - tau)) of eq. (16).
                let k = v / (2.0 * tau * tau * tau);
                if t <= tau {
                    LambdaState {
                        lambda: k * (-t * t * t * t + 2.0 * tau * t * t * t),
                        rate: k * (-4.0 * t * t * t + 6.0 * tau * t * t),
                        accel: k * (-12.0 * t * t + 12.0 * tau * t),
                        // The value after the instant: at t = tau the cruise's 0, unless
                        // tau = T/2 leaves no cruise and the last blend starts there.
                        jerk: if t < tau || t >= big_t - tau {
                            k * (-24.0 * t + 12.0 * tau)
                        } else {
                            0.0
                        },
                    }
                } else if t < big_t - tau {
                    LambdaState {
                        lambda: v * (t - tau / 2.0),
                        rate: v,
                        accel: 0.0,
                        jerk: 0.0,
                    }
                } else {
                    let u = t - big_t;
                    LambdaState {
                        lambda: k * (u * u * u * u + 2.0 * tau * u * u * u) + self.span,
                        rate: k * (4.0 * u * u * u + 6.0 * tau * u * u),
                        accel: k * (12.0 * u * u + 12.0 * tau * u),
                        jerk: if u < 0.0 {
                            k * (24.0 * u + 12.0 * tau)
                        } else {
                            0.0
                        },
                    }
                }
            }
            TimeLawKind::TrapezoidC3 => {
                let tau = self.blend;
                if t <= tau {
                    smooth_blend(t, tau, v)
                } else if t < big_t - tau {
                    LambdaState {
                        lambda: v * (t - tau / 2.0),
                        rate: v,
                        accel: 0.0,
                        jerk: 0.0,
                    }
                } else {
                    // Point symmetry about (T/2, span/2): lambda(t) = span - b(T - t).
                    let b = smooth_blend(big_t - t, tau, v);
                    LambdaState {
                        lambda: self.span - b.lambda,
                        rate: b.rate,
                        accel: -b.accel,
                        jerk: b.jerk,
                    }
                }
            }
        }
    }
}

/// The acceleration blend of the C3 trapezoid at time t in [0, tau]:
/// lambda-dot = V (10 s^3 - 15 s^4 + 6 s^5), s = t / tau, so
/// lambda = V tau (5/2 s^4 - 3 s^5 + s^6).
#[inline]
fn smooth_blend(t: f64, tau: f64, v: f64) -> LambdaState {
    let s = t / tau;
    let s2 = s * s;
    let s3 = s2 * s;
    LambdaState {
        lambda: v * tau * s2 * s2 * (2.5 - 3.0 * s + s2),
        rate: v * s3 * (10.0 - 15.0 * s + 6.0 * s2),
        accel: v / tau * 30.0 * s2 * (1.0 - 2.0 * s + s2),
        jerk: v / (tau * tau) * 60.0 * s * (1.0 - 3.0 * s + 2.0 * s2),
    }
}

fn check_duration_span(duration: f64, span: f64) -> Result<(), TimingError> {
    if !(duration.is_finite() && duration > 0.0) {
        return Err(TimingError::Duration { value: duration });
    }
    if !span.is_finite() {
        return Err(TimingError::Span { value: span });
    }
    Ok(())
}

/// How the shapes of a program are timed: a program-level choice, applied when the
/// program is built, so that a controller can switch it with one parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "snake_case", deny_unknown_fields)]
pub enum Timing {
    /// lambda affine in t: the paper's classical method (eq. 9-11), with its jumps.
    Classical,
    /// The paper's trapezoidal velocity profile, eq. (16), blend time `blend` [s].
    Trapezoid {
        /// tau [s], 0 < tau <= T/2 for every shape. The reference uses 0.1.
        blend: f64,
    },
    /// The C3 trapezoid (jerk-continuous), blend time `blend` [s].
    TrapezoidC3 {
        /// tau [s], 0 < tau <= T/2 for every shape.
        blend: f64,
    },
}

impl Timing {
    /// The reference experiment's proposed timing: eq. (16) with tau = 0.1 s.
    pub const PROPOSED: Timing = Timing::Trapezoid { blend: 0.1 };

    /// The time law of a shape of duration `duration` [s] spanning `span` [rad].
    pub fn law(&self, duration: f64, span: f64) -> Result<TimeLaw, TimingError> {
        match *self {
            Timing::Classical => TimeLaw::affine(duration, span),
            Timing::Trapezoid { blend } => TimeLaw::trapezoid(duration, blend, span),
            Timing::TrapezoidC3 { blend } => TimeLaw::trapezoid_c3(duration, blend, span),
        }
    }

    /// The name used in files and parameters: `classical`, `trapezoid`, `trapezoid_c3`.
    pub fn name(&self) -> &'static str {
        match self {
            Timing::Classical => "classical",
            Timing::Trapezoid { .. } => "trapezoid",
            Timing::TrapezoidC3 { .. } => "trapezoid_c3",
        }
    }

    /// The timing of a given name with blend time `blend` [s] (ignored by `classical`);
    /// `None` for an unknown name.
    pub fn from_name(name: &str, blend: f64) -> Option<Timing> {
        match name {
            "classical" => Some(Timing::Classical),
            "trapezoid" => Some(Timing::Trapezoid { blend }),
            "trapezoid_c3" => Some(Timing::TrapezoidC3 { blend }),
            _ => None,
        }
    }
}

impl fmt::Display for Timing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Timing::Classical => write!(f, "classical"),
            Timing::Trapezoid { blend } | Timing::TrapezoidC3 { blend } => {
                write!(f, "{} (tau = {blend} s)", self.name())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn blend_outside_zero_to_half_duration_is_refused() {
        for blend in [0.0, -0.1, 0.26, f64::NAN] {
            assert!(matches!(
                TimeLaw::trapezoid(0.5, blend, 2.0 * PI),
                Err(TimingError::Blend { .. })
            ));
            assert!(TimeLaw::trapezoid_c3(0.5, blend, 2.0 * PI).is_err());
        }
        assert!(TimeLaw::trapezoid(0.5, 0.25, 2.0 * PI).is_ok());
        assert!(matches!(
            TimeLaw::affine(-1.0, 2.0 * PI),
            Err(TimingError::Duration { .. })
        ));
    }

    #[test]
    fn eq16_cruise_rate_is_span_over_t_minus_tau() {
        let law = TimeLaw::trapezoid(0.5, 0.1, 2.0 * PI).unwrap();
        let mid = law.eval(0.25);
        assert!((mid.rate - 2.0 * PI / 0.4).abs() < 1e-12);
        assert!((mid.lambda - PI).abs() < 1e-12);
    }
}
