//! Inverse kinematics X -> q, the inverse Jacobian Jm and the velocity product Jmdot Xdot.
//!
//! Chain i: tip P_i = [x, y] + R(theta) p_i, elbow B_i = A_i + L1 u(q_i), coupler
//! P_i - B_i = L2 u(phi_i). Differentiating the coupler closure and projecting on u(phi_i)
//! and on u(q_i) eliminates the passive rate and gives, with s_i = sin(phi_i - q_i):
//! - qdot_i   =  u(phi_i) . Pdot_i / (L1 s_i)
//! - phidot_i = -u(q_i)   . Pdot_i / (L2 s_i)
//! - qddot_i   = ( u(phi_i) . Pddot_i + L1 qdot_i^2 cos(phi_i - q_i) + L2 phidot_i^2) / (L1 s_i)
//! - phiddot_i = -( u(q_i) . Pddot_i + L1 qdot_i^2 + L2 phidot_i^2 cos(phi_i - q_i)) / (L2 s_i)
//!
//! where Pdot_i = v + thetadot E r_i and Pddot_i = a + thetaddot E r_i - thetadot^2 r_i.
//! The velocity products (`*_bias`) are these accelerations with Xddot = 0.

use nalgebra::RowVector3;

use super::{check_transmission, perp, unit, wrap_angle};
use crate::data::{ChainState, Data};
use crate::error::{Error, Input};
use crate::params::Model;
use crate::types::{Joints, Planar, Pose, NUM_CHAINS};

/// Position-level solution of one chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainPosition {
    /// Crank angle, wrapped to (-pi, pi] [rad].
    pub q: f64,
    /// Coupler angle [rad].
    pub phi: f64,
    /// Tip offset R(theta) p_i in the base frame [m].
    pub tip_offset: Planar,
}

/// Inverse kinematics of chain `chain` (0-based) at pose `x` [m, m, rad].
pub fn chain_position(model: &Model, chain: usize, x: &Pose) -> Result<ChainPosition, Error> {
    let c = &model.chains[chain];
    let (l1, l2) = (c.crank.length, c.coupler.length);
    let (s, co) = libm::sincos(x.z);
    let p = c.attachment;
    let tip_offset = Planar::new(co * p[0] - s * p[1], s * p[0] + co * p[1]);
    let tip = Planar::new(x.x, x.y) + tip_offset;
    let d = tip - Planar::new(c.base[0], c.base[1]);
    let rho = d.norm();
    let cos_arg = (l1 * l1 + rho * rho - l2 * l2) / (2.0 * l1 * rho);
    // NaN fails this test too, so a non-finite pose is refused here.
    if !(-1.0..=1.0).contains(&cos_arg) {
        return Err(Error::Unreachable {
            chain,
            pose: *x,
            distance: rho,
        });
    }
    let q = wrap_angle(libm::atan2(d.y, d.x) + c.elbow.sign() * libm::acos(cos_arg));
    let elbow = Planar::new(c.base[0], c.base[1]) + unit(q) * l1;
    let coupler = tip - elbow;
    let phi = libm::atan2(coupler.y, coupler.x);
    Ok(ChainPosition { q, phi, tip_offset })
}

/// Inverse kinematics q = IK(X) for the four chains [rad].
pub fn inverse_kinematics(model: &Model, x: &Pose) -> Result<Joints, Error> {
    let mut q = Joints::zeros();
    for i in 0..NUM_CHAINS {
        q[i] = chain_position(model, i, x)?.q;
    }
    Ok(q)
}

impl Data {
    /// Evaluates the kinematics at pose `x` [m, m, rad] and rate `xdot` [m/s, m/s, rad/s]:
    /// q, Jm, qdot, Jmdot Xdot and the per-chain coupler quantities that the dynamics use.
    ///
    /// Fails if a chain cannot reach the pose or is within
    /// [`crate::tolerances::SERIAL_SINGULARITY`] of a serial singularity; do not read the
    /// workspace after an error.
    ///
    /// This is the real-time path: besides one sin/cos of theta it spends one atan2 per chain
    /// (for q itself); the crank and coupler directions come from the triangle by square
    /// roots, and sin/cos(phi - q) from their cross and dot products.
    pub fn update(&mut self, model: &Model, x: &Pose, xdot: &Pose) -> Result<(), Error> {
        self.update_impl::<true>(model, x, xdot)
    }

    /// As [`Data::update`], but without the joint angles: `q` and `chains[i].q` keep their
    /// previous values, everything else (directions, Jm, rates, Jmdot Xdot) is at `x`,
    /// `xdot`. For integrator stages, which need the dynamics but not the angles; it saves
    /// the four atan2 of the update.
    pub fn update_motion(&mut self, model: &Model, x: &Pose, xdot: &Pose) -> Result<(), Error> {
        self.update_impl::<false>(model, x, xdot)
    }

    fn update_impl<const ANGLES: bool>(
        &mut self,
        model: &Model,
        x: &Pose,
        xdot: &Pose,
    ) -> Result<(), Error> {
        // Invalid until this update has finished.
        self.valid = false;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { what: Input::Pose });
        }
        if !xdot.iter().all(|v| v.is_finite()) {
            return Err(Error::NonFinite { what: Input::Rate });
        }
        let v = Planar::new(xdot.x, xdot.y);
        let w = xdot.z;
        // One range reduction for both (bit-identical to separate sin and cos).
        let (sin_t, cos_t) = libm::sincos(x.z);
        for i in 0..NUM_CHAINS {
            let c = &model.chains[i];
            let (l1, l2) = (c.crank.length, c.coupler.length);
            // Every quotient below is by rho, L1, L2 or s: invert each once.
            let (inv_l1, inv_l2) = (1.0 / l1, 1.0 / l2);
            let p = c.attachment;
            let r = Planar::new(cos_t * p[0] - sin_t * p[1], sin_t * p[0] + cos_t * p[1]);
            let base = Planar::new(c.base[0], c.base[1]);
            let tip = Planar::new(x.x, x.y) + r;
            let d = tip - base;
            let rho = d.norm();
            let inv_rho = 1.0 / rho;
            let cos_a = (l1 * l1 + rho * rho - l2 * l2) * (0.5 * inv_l1) * inv_rho;
            if !(-1.0..=1.0).contains(&cos_a) {
                return Err(Error::Unreachable {
                    chain: i,
                    pose: *x,
                    distance: rho,
                });
            }
            // u(q) is d/rho turned by s_i * acos(cos_a).
            let sin_a = c.elbow.sign() * libm::sqrt(1.0 - cos_a * cos_a);
            let dn = d * inv_rho;
            let uq = Planar::new(cos_a * dn.x - sin_a * dn.y, sin_a * dn.x + cos_a * dn.y);
            let uphi = (d - uq * l1) * inv_l2;
            let s = check_transmission(i, uq.perp(&uphi))?; // sin(phi - q)
            let inv_s = 1.0 / s;
            let (inv_l1s, inv_l2s) = (inv_l1 * inv_s, inv_l2 * inv_s);
            let cos_rel = uq.dot(&uphi);
            let q = if ANGLES {
                libm::atan2(uq.y, uq.x)
            } else {
                self.chains[i].q
            };
            let er = perp(&r);
            // d(Pdot_i)/d(Xdot) = [I2 | E r]; project it on u(phi) and u(q).
            let jq = RowVector3::new(uphi.x, uphi.y, uphi.dot(&er)) * inv_l1s;
            let jphi = RowVector3::new(uq.x, uq.y, uq.dot(&er)) * -inv_l2s;
            let tip_rate = v + er * w;
            let qdot = uphi.dot(&tip_rate) * inv_l1s;
            let phidot = -uq.dot(&tip_rate) * inv_l2s;
            // Tip acceleration with Xddot = 0 is the centripetal -thetadot^2 r.
            let tip_acc = -r * (w * w);
            let qddot_bias =
                (uphi.dot(&tip_acc) + l1 * qdot * qdot * cos_rel + l2 * phidot * phidot) * inv_l1s;
            let phiddot_bias =
                -(uq.dot(&tip_acc) + l1 * qdot * qdot + l2 * phidot * phidot * cos_rel) * inv_l2s;
            self.chains[i] = ChainState {
                q,
                crank_dir: uq,
                coupler_dir: uphi,
                tip_offset: r,
                transmission: s,
                jq,
                jphi,
                qdot,
                phidot,
                qddot_bias,
                phiddot_bias,
            };
            self.jm.set_row(i, &jq);
            self.q[i] = q;
            self.qdot[i] = qdot;
            self.jmdot_xdot[i] = qddot_bias;
        }
        self.pose = *x;
        self.rate = *xdot;
        self.valid = true;
        Ok(())
    }
}
