//! Closed shapes in the general form of the paper's eq. (4), as functions of the path
//! parameter lambda in [0, 2 pi] instead of time:
//!
//! X_j(lambda) = offset_j + sum_i a_i cos^alpha_i(n1_i lambda) + b_i sin^beta_i(n2_i lambda)
//!
//! for each axis j = x, y, theta, with exact first, second and third derivatives with
//! respect to lambda. The time law ([`crate::time_law`]) then gives lambda(t) and the chain
//! rule (eq. 13-14) the task-space motion.
//!
//! Each power u = c g(n lambda)^p (g = cos or sin) is differentiated in closed form with
//! h = g(n lambda) and k = g'(n lambda) (so h' = n k and k' = -n h):
//! - u'   = c p n h^(p-1) k
//! - u''  = c p n^2 ((p-1) h^(p-2) k^2 - h^p)
//! - u''' = c p n^3 ((p-1)(p-2) h^(p-3) k^3 - (3p-2) h^(p-1) k)
//!
//! A power that is undefined somewhere on [0, 2 pi] (a non-integer power of a function that
//! turns negative, a negative power of one that reaches zero, or a non-integer power below 3
//! of one that reaches zero, whose derivatives up to the jerk blow up there) is refused when
//! the shape is built, with the reason ([`TermDefect`]).

use core::f64::consts::{FRAC_PI_2, PI};
use core::fmt;

use dualv_model::Pose;
use serde::{Deserialize, Serialize};

use crate::tolerances::SHAPE_CLOSURE;

/// The range of lambda over one closed shape: [0, 2 pi].
pub const LAMBDA_SPAN: f64 = 2.0 * PI;

/// One term of eq. (4): `a cos^alpha(n1 lambda) + b sin^beta(n2 lambda)`.
///
/// In a program file every field is optional: `a` and `b` default to 0 (that half is
/// absent), `alpha`, `beta`, `n1`, `n2` to 1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Term {
    /// Weight of the cosine half [m for x and y, rad for theta].
    pub a: f64,
    /// Power of the cosine.
    pub alpha: f64,
    /// Frequency of the cosine (cycles per 2 pi of lambda).
    pub n1: f64,
    /// Weight of the sine half [m or rad].
    pub b: f64,
    /// Power of the sine.
    pub beta: f64,
    /// Frequency of the sine.
    pub n2: f64,
}

impl Default for Term {
    fn default() -> Self {
        Term {
            a: 0.0,
            alpha: 1.0,
            n1: 1.0,
            b: 0.0,
            beta: 1.0,
            n2: 1.0,
        }
    }
}

impl Term {
    /// `a cos(n1 lambda)`.
    pub fn cos(a: f64, n1: f64) -> Self {
        Term {
            a,
            n1,
            ..Term::default()
        }
    }

    /// `b sin(n2 lambda)`.
    pub fn sin(b: f64, n2: f64) -> Self {
        Term {
            b,
            n2,
            ..Term::default()
        }
    }
}

/// One axis of a shape as written in a file: an offset plus terms of eq. (4).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AxisSpec {
    /// Constant part (the centre's coordinate) [m or rad]. Default 0.
    pub offset: f64,
    /// The terms; default none.
    pub terms: Vec<Term>,
}

impl AxisSpec {
    /// An axis from its offset and terms.
    pub fn new(offset: f64, terms: Vec<Term>) -> Self {
        AxisSpec { offset, terms }
    }
}

/// Which trigonometric function a power is of.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trig {
    /// cos, the `a, alpha, n1` half of a term.
    Cos,
    /// sin, the `b, beta, n2` half of a term.
    Sin,
}

/// A task-space axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Axis {
    /// x [m].
    X,
    /// y [m].
    Y,
    /// theta [rad].
    Theta,
}

impl Axis {
    /// The axis name as in a program file.
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Theta => "theta",
        }
    }

    const ALL: [Axis; 3] = [Axis::X, Axis::Y, Axis::Theta];
}

/// Why a power `c g(n lambda)^p` cannot be used.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TermDefect {
    /// The weight, power or frequency is NaN or infinite.
    NonFinite {
        /// `a`, `alpha`, `n1`, `b`, `beta` or `n2`.
        field: &'static str,
        /// The value found.
        value: f64,
    },
    /// The frequency is zero: the power is a constant; put it in the axis offset.
    ZeroFrequency,
    /// A non-integer power of a function that takes negative values on [0, 2 pi].
    NegativeBase {
        /// The power.
        power: f64,
    },
    /// The function reaches zero on [0, 2 pi] and the power makes the value (order 0) or a
    /// derivative with respect to lambda of that order unbounded there.
    Unbounded {
        /// The power.
        power: f64,
        /// 0 for the value, 1 to 3 for the derivatives.
        order: u8,
    },
}

/// Why a shape cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeError {
    /// A term is undefined somewhere on [0, 2 pi].
    Term {
        /// The axis.
        axis: Axis,
        /// Index of the term in that axis (0-based).
        term: usize,
        /// The cosine or sine half of the term.
        half: Trig,
        /// What is wrong.
        defect: TermDefect,
    },
    /// An axis offset is NaN or infinite.
    NonFiniteOffset {
        /// The axis.
        axis: Axis,
        /// The value found.
        value: f64,
    },
    /// A parameter of a built-in shape is out of its range.
    InvalidParameter {
        /// The parameter, e.g. `radius`.
        parameter: &'static str,
        /// The value found.
        value: f64,
        /// What it should be.
        requirement: &'static str,
    },
    /// X(2 pi) differs from X(0): the curve is not closed.
    NotClosed {
        /// X(2 pi) - X(0) [m, m, rad].
        gap: Pose,
    },
}

impl fmt::Display for ShapeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShapeError::Term {
                axis,
                term,
                half,
                defect,
            } => {
                let (what, p, n) = match half {
                    Trig::Cos => ("a cos^alpha(n1 lambda)", "alpha", "cos(n1 lambda)"),
                    Trig::Sin => ("b sin^beta(n2 lambda)", "beta", "sin(n2 lambda)"),
                };
                write!(f, "{}.terms[{term}] ({what}): ", axis.name())?;
                match defect {
                    TermDefect::NonFinite { field, value } => {
                        write!(f, "{field} must be finite but was {value}")
                    }
                    TermDefect::ZeroFrequency => write!(
                        f,
                        "the frequency is 0, so the term is a constant: put it in the offset"
                    ),
                    TermDefect::NegativeBase { power } if power.fract() == 0.0 => write!(
                        f,
                        "{p} = {power}: {n} turns negative on [0, 2 pi], and integer powers \
                         of a negative base are computed only up to 64 in magnitude"
                    ),
                    TermDefect::NegativeBase { power } => write!(
                        f,
                        "{p} = {power} is not an integer and {n} turns negative on [0, 2 pi]"
                    ),
                    TermDefect::Unbounded { power, order: 0 } => write!(
                        f,
                        "{p} = {power} is negative and {n} reaches 0 on [0, 2 pi]: the term is infinite there"
                    ),
                    TermDefect::Unbounded { power, order } => write!(
                        f,
                        "{p} = {power}: {n} reaches 0 on [0, 2 pi] and derivative {order} with \
                         respect to lambda is unbounded there (non-integer powers must be above 3)"
                    ),
                }
            }
            ShapeError::NonFiniteOffset { axis, value } => {
                write!(f, "{}.offset must be finite but was {value}", axis.name())
            }
            ShapeError::InvalidParameter {
                parameter,
                value,
                requirement,
            } => write!(f, "{parameter}: expected {requirement} but was {value}"),
            ShapeError::NotClosed { gap } => write!(
                f,
                "the curve is not closed: X(2 pi) - X(0) = (x {:.3e} m, y {:.3e} m, theta {:.3e} rad)",
                gap.x, gap.y, gap.z
            ),
        }
    }
}

impl std::error::Error for ShapeError {}

/// One power `coeff g(freq lambda)^power`, validated.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Power {
    coeff: f64,
    func: Trig,
    power: f64,
    freq: f64,
    /// The power as an integer when it is one (exact and faster than `pow`).
    integer: Option<i32>,
}

/// Integer power by squaring; exact for the small powers of shapes.
fn powi(x: f64, n: i32) -> f64 {
    let mut base = if n < 0 { 1.0 / x } else { x };
    let mut e = n.unsigned_abs();
    let mut acc = 1.0;
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    acc
}

impl Power {
    fn new(coeff: f64, func: Trig, power: f64, freq: f64) -> Result<Self, TermDefect> {
        let (cf, pf, nf) = match func {
            Trig::Cos => ("a", "alpha", "n1"),
            Trig::Sin => ("b", "beta", "n2"),
        };
        for (field, value) in [(cf, coeff), (pf, power), (nf, freq)] {
            if !value.is_finite() {
                return Err(TermDefect::NonFinite { field, value });
            }
        }
        if freq == 0.0 {
            return Err(TermDefect::ZeroFrequency);
        }
        // The argument n lambda sweeps [0, 2 pi n] (or [2 pi n, 0]); m is its length.
        let m = 2.0 * PI * freq.abs();
        let (negative, zero) = match func {
            // cos is even: it reaches 0 at pi/2 and turns negative after it.
            Trig::Cos => (m > FRAC_PI_2, m >= FRAC_PI_2),
            // sin(0) = 0; for n > 0 it turns negative after pi, for n < 0 at once.
            Trig::Sin => (freq < 0.0 || m > PI, true),
        };
        let is_integer = power.fract() == 0.0 && power.abs() <= 64.0;
        if !is_integer && negative {
            return Err(TermDefect::NegativeBase { power });
        }
        if zero && power < 0.0 {
            return Err(TermDefect::Unbounded { power, order: 0 });
        }
        if zero && !is_integer && power < 3.0 {
            // h^(p-1), h^(p-2), h^(p-3) appear in derivatives 1, 2, 3.
            let order = (power.floor() as u8) + 1;
            return Err(TermDefect::Unbounded { power, order });
        }
        Ok(Power {
            coeff,
            func,
            power,
            freq,
            integer: is_integer.then_some(power as i32),
        })
    }

    fn pw(&self, h: f64, e: f64) -> f64 {
        match self.integer {
            Some(p) => powi(h, p - (self.power - e) as i32),
            // Validation guarantees h >= 0 mathematically; clamp the round-off below 0.
            None => libm::pow(h.max(0.0), e),
        }
    }

    /// Value and first three derivatives with respect to lambda.
    #[inline]
    fn eval(&self, lambda: f64) -> [f64; 4] {
        let n = self.freq;
        let (s, c) = libm::sincos(n * lambda);
        let (h, k) = match self.func {
            Trig::Cos => (c, -s),
            Trig::Sin => (s, c),
        };
        let a = self.coeff;
        let p = self.power;
        if self.integer == Some(1) {
            return [a * h, a * n * k, -a * n * n * h, -a * n * n * n * k];
        }
        if p == 0.0 {
            return [a, 0.0, 0.0, 0.0];
        }
        // A term whose coefficient is zero is skipped, so that h^(negative) at h = 0 never
        // multiplies a zero.
        let term = |coef: f64, e: f64| {
            if coef == 0.0 {
                0.0
            } else {
                coef * self.pw(h, e)
            }
        };
        let hp = self.pw(h, p);
        let hp1 = self.pw(h, p - 1.0);
        let k2 = k * k;
        let u0 = a * hp;
        let u1 = a * p * n * hp1 * k;
        let u2 = a * p * n * n * (term(p - 1.0, p - 2.0) * k2 - hp);
        let u3 = a
            * p
            * n
            * n
            * n
            * (term((p - 1.0) * (p - 2.0), p - 3.0) * k2 * k - (3.0 * p - 2.0) * hp1 * k);
        [u0, u1, u2, u3]
    }
}

/// A validated axis.
#[derive(Clone, Debug, PartialEq)]
struct AxisFn {
    offset: f64,
    powers: Vec<Power>,
}

impl AxisFn {
    fn new(axis: Axis, spec: &AxisSpec) -> Result<Self, ShapeError> {
        if !spec.offset.is_finite() {
            return Err(ShapeError::NonFiniteOffset {
                axis,
                value: spec.offset,
            });
        }
        let mut powers = Vec::with_capacity(2 * spec.terms.len());
        for (i, t) in spec.terms.iter().enumerate() {
            for (half, coeff, power, freq) in [
                (Trig::Cos, t.a, t.alpha, t.n1),
                (Trig::Sin, t.b, t.beta, t.n2),
            ] {
                if coeff == 0.0 {
                    continue;
                }
                let p =
                    Power::new(coeff, half, power, freq).map_err(|defect| ShapeError::Term {
                        axis,
                        term: i,
                        half,
                        defect,
                    })?;
                powers.push(p);
            }
        }
        Ok(AxisFn {
            offset: spec.offset,
            powers,
        })
    }

    #[inline]
    fn eval(&self, lambda: f64) -> [f64; 4] {
        let mut out = [self.offset, 0.0, 0.0, 0.0];
        for p in &self.powers {
            let u = p.eval(lambda);
            for (o, v) in out.iter_mut().zip(u) {
                *o += v;
            }
        }
        out
    }
}

/// A point of a shape and its derivatives with respect to lambda.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapePoint {
    /// X(lambda) [m, m, rad].
    pub pose: Pose,
    /// dX/dlambda [m, m, rad per rad of lambda].
    pub d1: Pose,
    /// d^2X/dlambda^2.
    pub d2: Pose,
    /// d^3X/dlambda^3.
    pub d3: Pose,
}

/// A closed shape X(lambda), lambda in [0, 2 pi], in the form of eq. (4), validated.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    axes: [AxisFn; 3],
    specs: [AxisSpec; 3],
}

impl Shape {
    /// Builds a shape from its three axes (x [m], y [m], theta [rad]).
    ///
    /// Refuses a term that is undefined somewhere on [0, 2 pi] (see [`TermDefect`]) and a
    /// curve with |X(2 pi) - X(0)| above [`SHAPE_CLOSURE`].
    pub fn new(x: AxisSpec, y: AxisSpec, theta: AxisSpec) -> Result<Self, ShapeError> {
        let specs = [x, y, theta];
        let axes = [
            AxisFn::new(Axis::ALL[0], &specs[0])?,
            AxisFn::new(Axis::ALL[1], &specs[1])?,
            AxisFn::new(Axis::ALL[2], &specs[2])?,
        ];
        let shape = Shape { axes, specs };
        let gap = shape.eval(LAMBDA_SPAN).pose - shape.eval(0.0).pose;
        if gap.amax() > SHAPE_CLOSURE {
            return Err(ShapeError::NotClosed { gap });
        }
        Ok(shape)
    }

    /// Circle of radius `radius` [m] about `centre` [m], starting at angle 0 and going
    /// counter-clockwise: x = c_x + r cos(lambda), y = c_y + r sin(lambda).
    pub fn circle(centre: [f64; 2], radius: f64) -> Result<Self, ShapeError> {
        positive("radius", radius)?;
        Self::ellipse(centre, [radius, radius])
    }

    /// Ellipse with semi-axes `semi_axes` = (along x, along y) [m]:
    /// x = c_x + a cos(lambda), y = c_y + b sin(lambda).
    pub fn ellipse(centre: [f64; 2], semi_axes: [f64; 2]) -> Result<Self, ShapeError> {
        positive("semi_axes[0]", semi_axes[0])?;
        positive("semi_axes[1]", semi_axes[1])?;
        Self::new(
            AxisSpec::new(centre[0], vec![Term::cos(semi_axes[0], 1.0)]),
            AxisSpec::new(centre[1], vec![Term::sin(semi_axes[1], 1.0)]),
            AxisSpec::default(),
        )
    }

    /// Tear drop: x = c_x + w cos(lambda), y = c_y + h (cos(lambda/2) - cos(3 lambda/2)),
    /// with `width` w and `height` h [m] (GEOMETRY.md: w = 0.04, h = 0.02). It starts on its
    /// cusp (c_x + w, c_y) with zero dX/dlambda.
    pub fn tear(centre: [f64; 2], width: f64, height: f64) -> Result<Self, ShapeError> {
        positive("width", width)?;
        positive("height", height)?;
        Self::new(
            AxisSpec::new(centre[0], vec![Term::cos(width, 1.0)]),
            AxisSpec::new(
                centre[1],
                vec![Term::cos(height, 0.5), Term::cos(-height, 1.5)],
            ),
            AxisSpec::default(),
        )
    }

    /// Deltoid (three-cusped hypocycloid) traced by a circle of radius r =
    /// `rolling_radius` [m] rolling inside one of radius 3r:
    /// x = c_x + 2r cos(lambda) + r cos(2 lambda), y = c_y + 2r sin(lambda) - r sin(2 lambda).
    /// It starts on the cusp (c_x + 3r, c_y).
    pub fn deltoid(centre: [f64; 2], rolling_radius: f64) -> Result<Self, ShapeError> {
        positive("rolling_radius", rolling_radius)?;
        let r = rolling_radius;
        Self::new(
            AxisSpec::new(centre[0], vec![Term::cos(2.0 * r, 1.0), Term::cos(r, 2.0)]),
            AxisSpec::new(centre[1], vec![Term::sin(2.0 * r, 1.0), Term::sin(-r, 2.0)]),
            AxisSpec::default(),
        )
    }

    /// X(lambda) and its first three derivatives with respect to lambda. Any lambda is
    /// accepted (the formulas are periodic or not, as written); programs use [0, 2 pi].
    #[inline]
    pub fn eval(&self, lambda: f64) -> ShapePoint {
        let [x, y, z] = [
            self.axes[0].eval(lambda),
            self.axes[1].eval(lambda),
            self.axes[2].eval(lambda),
        ];
        ShapePoint {
            pose: Pose::new(x[0], y[0], z[0]),
            d1: Pose::new(x[1], y[1], z[1]),
            d2: Pose::new(x[2], y[2], z[2]),
            d3: Pose::new(x[3], y[3], z[3]),
        }
    }

    /// The start (and end) point X(0) [m, m, rad].
    pub fn start(&self) -> Pose {
        self.eval(0.0).pose
    }

    /// The axes as given (x, y, theta), e.g. to write the shape back to a file.
    pub fn axes(&self) -> &[AxisSpec; 3] {
        &self.specs
    }
}

fn positive(parameter: &'static str, value: f64) -> Result<(), ShapeError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ShapeError::InvalidParameter {
            parameter,
            value,
            requirement: "finite and > 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_power_by_squaring_matches_repeated_product() {
        assert_eq!(powi(-1.5, 3), -1.5 * -1.5 * -1.5);
        assert_eq!(powi(2.0, -2), 0.25);
        assert_eq!(powi(0.3, 0), 1.0);
    }

    #[test]
    fn non_integer_power_of_a_cosine_that_turns_negative_is_refused() {
        let e = Shape::new(
            AxisSpec::new(
                0.0,
                vec![Term {
                    a: 0.01,
                    alpha: 1.5,
                    ..Term::default()
                }],
            ),
            AxisSpec::default(),
            AxisSpec::default(),
        )
        .unwrap_err();
        assert_eq!(
            e,
            ShapeError::Term {
                axis: Axis::X,
                term: 0,
                half: Trig::Cos,
                defect: TermDefect::NegativeBase { power: 1.5 }
            }
        );
        assert!(e
            .to_string()
            .starts_with("x.terms[0] (a cos^alpha(n1 lambda)): alpha = 1.5"));
    }

    #[test]
    fn power_below_three_of_a_sine_that_reaches_zero_is_refused_with_the_order() {
        // sin(lambda / 2) >= 0 on [0, 2 pi] but is 0 at both ends.
        let half_sine = |beta| {
            Shape::new(
                AxisSpec::default(),
                AxisSpec::new(
                    0.0,
                    vec![Term {
                        b: 0.01,
                        beta,
                        n2: 0.5,
                        ..Term::default()
                    }],
                ),
                AxisSpec::default(),
            )
        };
        for (beta, order) in [(0.5, 1), (1.5, 2), (2.5, 3)] {
            match half_sine(beta) {
                Err(ShapeError::Term {
                    axis: Axis::Y,
                    half: Trig::Sin,
                    defect: TermDefect::Unbounded { order: o, .. },
                    ..
                }) => assert_eq!(o, order, "beta = {beta}"),
                other => panic!("beta = {beta}: {other:?}"),
            }
        }
        assert!(half_sine(3.5).is_ok());
    }

    #[test]
    fn open_curve_is_refused() {
        let e = Shape::new(
            AxisSpec::new(0.0, vec![Term::cos(0.01, 0.2)]),
            AxisSpec::default(),
            AxisSpec::default(),
        )
        .unwrap_err();
        assert!(matches!(e, ShapeError::NotClosed { .. }), "{e:?}");
    }

    #[test]
    fn reference_shapes_start_where_geometry_md_says() {
        let tear = Shape::tear([-0.04, 0.0], 0.04, 0.02).unwrap();
        assert!((tear.start() - Pose::new(0.0, 0.0, 0.0)).amax() < 1e-15);
        let deltoid = Shape::deltoid([0.04, 0.0], 0.015).unwrap();
        assert!((deltoid.start() - Pose::new(0.085, 0.0, 0.0)).amax() < 1e-15);
        // Both start on a cusp.
        assert!(tear.eval(0.0).d1.amax() < 1e-15);
        assert!(deltoid.eval(0.0).d1.amax() < 1e-15);
    }
}
