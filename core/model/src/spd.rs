//! Symmetric positive definite 3 x 3 systems: the mass matrix M(X) and Gram matrices Jm^T Jm
//! that every real-time path solves with.
//!
//! Written out for the fixed size instead of nalgebra's generic Cholesky: an LDL^T factor
//! needs no square root, its three pivots are inverted once, and a solve is 12 multiply-adds,
//! without the generic loops (the plant's RK4 step alone factorises four mass matrices).
//! Both factorisations have the same pivots (d_j = L_jj^2), so
//! [`Ldlt3::new`] refuses exactly the matrices that a Cholesky refuses: a pivot that is not
//! strictly positive (or NaN) means the matrix is not positive definite.

use crate::types::{InverseJacobian, Pose, TaskMatrix};

/// LDL^T factor of a symmetric positive definite 3 x 3 matrix, ready to solve with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ldlt3 {
    /// Strictly lower part of the unit lower-triangular L: l10, l20, l21.
    l10: f64,
    l20: f64,
    l21: f64,
    /// 1 / d_j for the three pivots.
    inv_d: [f64; 3],
}

impl Ldlt3 {
    /// Factorises `a`, reading only its lower triangle (as nalgebra's Cholesky does). `None`
    /// if `a` is not numerically positive definite (a pivot <= 0 or NaN).
    pub fn new(a: &TaskMatrix) -> Option<Self> {
        let inv_d0 = pivot_inverse(a[(0, 0)])?;
        // Row 1: a10 = l10 d0, a11 = l10^2 d0 + d1.
        let a10 = a[(1, 0)];
        let l10 = a10 * inv_d0;
        let inv_d1 = pivot_inverse(a[(1, 1)] - l10 * a10)?;
        // Row 2: a20 = l20 d0, a21 = l20 l10 d0 + l21 d1, a22 = l20^2 d0 + l21^2 d1 + d2.
        let a20 = a[(2, 0)];
        let l20 = a20 * inv_d0;
        let t21 = a[(2, 1)] - l20 * a10; // l21 d1
        let l21 = t21 * inv_d1;
        let inv_d2 = pivot_inverse(a[(2, 2)] - l20 * a20 - l21 * t21)?;
        Some(Ldlt3 {
            l10,
            l20,
            l21,
            inv_d: [inv_d0, inv_d1, inv_d2],
        })
    }

    /// Solves A x = b.
    pub fn solve(&self, b: &Pose) -> Pose {
        // L y = b, then D z = y, then L^T x = z.
        let y0 = b.x;
        let y1 = b.y - self.l10 * y0;
        let y2 = b.z - self.l20 * y0 - self.l21 * y1;
        let x2 = y2 * self.inv_d[2];
        let x1 = y1 * self.inv_d[1] - self.l21 * x2;
        let x0 = y0 * self.inv_d[0] - self.l10 * x1 - self.l20 * x2;
        Pose::new(x0, x1, x2)
    }
}

/// 1 / d for a strictly positive pivot d; `None` for d <= 0 or NaN (not positive definite).
fn pivot_inverse(d: f64) -> Option<f64> {
    if d > 0.0 {
        Some(1.0 / d)
    } else {
        None
    }
}

/// J^T J of a 4 x 3 matrix (Jm, or the constraint Jacobian of forward kinematics), computed
/// once per entry of its lower triangle and mirrored.
pub fn gram(j: &InverseJacobian) -> TaskMatrix {
    let col = |k: usize| j.column(k).into_owned();
    let (c0, c1, c2) = (col(0), col(1), col(2));
    let (g00, g10, g20) = (c0.dot(&c0), c1.dot(&c0), c2.dot(&c0));
    let (g11, g21, g22) = (c1.dot(&c1), c2.dot(&c1), c2.dot(&c2));
    TaskMatrix::new(g00, g10, g20, g10, g11, g21, g20, g21, g22)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix4x3;

    #[test]
    fn solves_like_the_generic_cholesky() {
        let j = Matrix4x3::new(
            1.3, -0.2, 0.4, 0.1, 2.0, -0.7, -0.9, 0.3, 1.1, 0.5, 0.6, -0.8,
        );
        let a = gram(&j);
        assert!((a - j.transpose() * j).amax() < 1e-15 * a.amax());
        assert_eq!(a, a.transpose());
        let b = Pose::new(0.3, -1.7, 2.2);
        let x = Ldlt3::new(&a).unwrap().solve(&b);
        let reference = a.cholesky().unwrap().solve(&b);
        assert!((x - reference).amax() < 1e-13 * reference.amax());
        assert!((a * x - b).amax() < 1e-13 * b.amax());
    }

    #[test]
    fn refuses_what_is_not_positive_definite() {
        // Each leading minor in turn fails: negative, singular, indefinite, NaN.
        let bad = [
            TaskMatrix::new(-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            TaskMatrix::new(1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0),
            TaskMatrix::new(2.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 0.5),
            TaskMatrix::new(1.0, 0.0, f64::NAN, 0.0, 1.0, 0.0, f64::NAN, 0.0, 1.0),
        ];
        for a in &bad {
            assert!(Ldlt3::new(a).is_none(), "{a}");
            assert!(a.cholesky().is_none(), "{a}");
        }
    }
}
