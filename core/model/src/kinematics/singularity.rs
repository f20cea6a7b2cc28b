//! Distance to singularities.
//!
//! - Serial (a chain's crank and coupler aligned): the transmission |sin(phi_i - q_i)|, 1 at
//!   a right angle, 0 at the singularity.
//! - Parallel (the plate gains a free motion): the smallest singular value of the
//!   homogenised Jm diag(1, 1, 1/l), l = [`crate::Model::characteristic_length`], so that the
//!   rotation column is in the same unit (rad/m) as the translation columns. Since
//!   Jm = (its rows carry 1/(L1 s_i)) this also blows up near serial singularities, so the
//!   condition number is reported beside it.

use nalgebra::Matrix3;

use crate::data::Data;
use crate::params::Model;
use crate::types::NUM_CHAINS;

/// Singularity measures at the pose of a [`Data`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SingularityMargins {
    /// |sin(phi_i - q_i)| per chain, in [0, 1].
    pub transmission: [f64; NUM_CHAINS],
    /// Smallest singular value of Jm diag(1, 1, 1/l) [rad/m].
    pub min_singular_value: f64,
    /// Largest singular value of the same matrix [rad/m].
    pub max_singular_value: f64,
}

impl SingularityMargins {
    /// The smallest transmission of the four chains.
    pub fn worst_transmission(&self) -> f64 {
        self.transmission
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }

    /// Condition number of the homogenised Jm.
    pub fn condition_number(&self) -> f64 {
        self.max_singular_value / self.min_singular_value
    }
}

/// Singularity measures at the pose of `data` (after [`Data::update`]).
pub fn singularity_margins(model: &Model, data: &Data) -> SingularityMargins {
    let mut transmission = [0.0; NUM_CHAINS];
    for (t, c) in transmission.iter_mut().zip(data.chains.iter()) {
        *t = c.transmission.abs();
    }
    let scale = Matrix3::from_diagonal(&nalgebra::Vector3::new(
        1.0,
        1.0,
        1.0 / model.characteristic_length,
    ));
    let jh = data.jm * scale;
    let (min, max) = extreme_eigenvalues(&(jh.transpose() * jh));
    SingularityMargins {
        transmission,
        min_singular_value: libm::sqrt(min),
        max_singular_value: libm::sqrt(max),
    }
}

/// Smallest and largest eigenvalue of a symmetric 3 x 3 matrix, in closed form (Smith, 1961:
/// the eigenvalues of q I + p B with det(B)/2 = cos(3 phi)). A feasibility check evaluates
/// this at every sample of a program, where an iterative decomposition cost four times
/// more. Absolute accuracy is ~eps |A|, ample for margins compared with thresholds of order 1.
pub fn extreme_eigenvalues(a: &Matrix3<f64>) -> (f64, f64) {
    let off = a[(0, 1)] * a[(0, 1)] + a[(0, 2)] * a[(0, 2)] + a[(1, 2)] * a[(1, 2)];
    let (d0, d1, d2) = (a[(0, 0)], a[(1, 1)], a[(2, 2)]);
    if off == 0.0 {
        return (d0.min(d1).min(d2), d0.max(d1).max(d2));
    }
    let q = (d0 + d1 + d2) / 3.0;
    let p2 = (d0 - q) * (d0 - q) + (d1 - q) * (d1 - q) + (d2 - q) * (d2 - q) + 2.0 * off;
    let p = libm::sqrt(p2 / 6.0);
    let b = (a - Matrix3::identity() * q) / p;
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = libm::acos(r) / 3.0;
    let largest = q + 2.0 * p * libm::cos(phi);
    let smallest = q + 2.0 * p * libm::cos(phi + 2.0 * core::f64::consts::FRAC_PI_3);
    (smallest.max(0.0).min(largest), largest)
}
