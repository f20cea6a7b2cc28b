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
    let eig = (jh.transpose() * jh).symmetric_eigenvalues();
    let min = eig.iter().copied().fold(f64::INFINITY, f64::min).max(0.0);
    let max = eig.iter().copied().fold(0.0, f64::max);
    SingularityMargins {
        transmission,
        min_singular_value: libm::sqrt(min),
        max_singular_value: libm::sqrt(max),
    }
}
