//! Internal-force projection (eq. 19-20) and a saturation that keeps the projected torque
//! free of internal forces.
//!
//! R = Jm^{T*} Jm^T = Jm (Jm^T Jm)^-1 Jm^T is the orthogonal projector of R^4 onto the range
//! of Jm, the complement of the null space of Jm^T (torques that push the chains against
//! each other without moving the plate). Since Jm^T R = Jm^T, projecting keeps the wrench on
//! the plate.

use dualv_model::spd::{gram, Ldlt3};
use dualv_model::{InverseJacobian, Joints};

/// The projection of a torque vector, with what it removed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected {
    /// R tau [N m].
    pub torque: Joints,
    /// |(I - R) tau| [N m]: the size of the internal (null-space) component.
    pub internal: f64,
}

/// R for one Jm: Jm^T Jm factorised once, so that a tick can project its torque and then
/// measure what is left in the one it sends without factorising twice.
#[derive(Clone, Copy, Debug)]
pub struct Projector<'a> {
    jm: &'a InverseJacobian,
    gram: Ldlt3,
}

impl<'a> Projector<'a> {
    /// Factorises Jm^T Jm; `None` at a parallel singularity.
    pub fn new(jm: &'a InverseJacobian) -> Option<Self> {
        Some(Projector {
            jm,
            gram: Ldlt3::new(&gram(jm))?,
        })
    }

    /// Projects `tau` [N m] onto the range of Jm.
    pub fn project(&self, tau: &Joints) -> Projected {
        let torque = self.jm * self.gram.solve(&(self.jm.transpose() * tau));
        Projected {
            torque,
            internal: (tau - torque).norm(),
        }
    }
}

/// Projects `tau` [N m] onto the range of `jm`. `None` at a parallel singularity.
pub fn project(jm: &InverseJacobian, tau: &Joints) -> Option<Projected> {
    Projector::new(jm).map(|p| p.project(tau))
}

/// Scales `tau` uniformly so that no joint exceeds `limit` [N m]; returns the scale used
/// (1 when nothing saturates).
///
/// Clipping joints one by one would move the vector out of the range of Jm and re-create
/// internal forces; a common scale keeps it in that subspace and keeps the direction of the
/// wrench on the plate, trading magnitude only.
pub fn saturate_uniformly(tau: &mut Joints, limit: f64) -> f64 {
    let peak = tau.amax();
    if peak > limit {
        let scale = limit / peak;
        *tau *= scale;
        scale
    } else {
        1.0
    }
}
