//! The paper's dynamic model, eq. (1)-(3): tau = tau_1 + tau_2 + tau_3.
//!
//! Each coupler of mass m2, centre of mass at c2 from the elbow, is split into two point
//! masses that keep its mass and static moment: m2a = m2 (1 - c2/L2) at the elbow B_i and
//! m2b = m2 c2/L2 at the plate tip P_i. Writing C = (1 - k) B + k P (k = c2/L2) and using
//! |Pdot - Bdot| = L2 phidot gives the exact split of the coupler's kinetic energy
//!
//!   1/2 m2 |Cdot|^2 + 1/2 I2 phidot^2
//!     = 1/2 m2a |Bdot|^2 + 1/2 m2b |Pdot|^2 + 1/2 (I2 - m2 c2 (L2 - c2)) phidot^2,
//!
//! so that
//! - tau_1 = Jm^{T*} (M_I Xddot + h_I + g_I): plate plus the four tip masses, rigid with the
//!   plate (eq. 1). h_I = -thetadot^2 sum m2b [r_i; 0] vanishes when the tips' centroid is the
//!   plate centre, as on the Dual-V, which is why the paper has no such term.
//! - tau_2 = M_II qddot + g_II: cranks, rotors and elbow masses, in joint space (eq. 2), with
//!   M_II = diag(I1 + I_rotor + m2a L1^2).
//! - tau_3 = Jm^{T*} sum_i jphi_i^T dI_i phiddot_i with dI = I2 - m2 c2 (L2 - c2): the
//!   couplers' real rotational inertia minus that of the two-mass model. It is negative for
//!   the Dual-V (I2 = 0.006417 < m2 L2^2 / 4 = 0.011878 kg m^2).
//!
//! By construction Jm^T (tau_1 + tau_2 + tau_3) equals the exact M Xddot + h + g, and the
//! projection of the sum onto the range of Jm equals the exact minimum-norm torque; without
//! tau_3 the model is the two-mass approximation the paper starts from.

use super::check_acceleration;
use super::exact::friction_torque;
use crate::data::Data;
use crate::error::Error;
use crate::kinematics::perp;
use crate::params::Model;
use crate::spd::{gram, Ldlt3};
use crate::types::{Joints, Planar, Pose, NUM_CHAINS};

/// Which terms of the paper's model to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperFidelity {
    /// tau_1 + tau_2 + tau_3: matches the exact model on the plate.
    WithTau3,
    /// tau_1 + tau_2 only: the two-mass model of the couplers.
    WithoutTau3,
}

/// The paper's torque components [N m] at one pose, rate and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperTorques {
    /// Plate and tip masses, eq. (1).
    pub tau1: Joints,
    /// Cranks, rotors and elbow masses, eq. (2).
    pub tau2: Joints,
    /// Rotational-inertia correction of the couplers.
    pub tau3: Joints,
    /// Joint friction tau_f(qdot) (zero in the paper; included when the model has friction).
    pub friction: Joints,
}

impl PaperTorques {
    /// The feedforward torque of the chosen fidelity, friction included.
    pub fn total(&self, fidelity: PaperFidelity) -> Joints {
        let rigid = self.tau1 + self.tau2 + self.friction;
        match fidelity {
            PaperFidelity::WithTau3 => rigid + self.tau3,
            PaperFidelity::WithoutTau3 => rigid,
        }
    }
}

/// The paper's model at the pose and rate of `data` for plate acceleration `xddot`
/// [m/s^2, m/s^2, rad/s^2].
pub fn paper_torques(model: &Model, data: &Data, xddot: &Pose) -> Result<PaperTorques, Error> {
    check_acceleration(xddot)?;
    let gvec = Planar::new(model.gravity[0], model.gravity[1]);
    let w = data.rate.z;
    let mp = model.plate.mass;
    let acc = Planar::new(xddot.x, xddot.y);
    let alpha = xddot.z;
    // M_I Xddot + h_I + g_I summed body by body: the plate, then each tip mass.
    let mut wrench_i = Pose::new(
        mp * (acc.x - gvec.x),
        mp * (acc.y - gvec.y),
        model.plate.inertia * alpha,
    );
    let mut wrench_3 = Pose::zeros();
    let mut tau2 = Joints::zeros();
    let qddot = data.joint_acceleration(xddot);
    for i in 0..NUM_CHAINS {
        let cs = &data.chains[i];
        let chain = &model.chains[i];
        let (l1, l2, c2, m2) = (
            chain.crank.length,
            chain.coupler.length,
            chain.coupler.com,
            chain.coupler.mass,
        );
        let m2b = m2 * c2 / l2;
        let m2a = m2 - m2b;

        // Tip mass, rigid with the plate at offset r: its acceleration a + alpha E r -
        // thetadot^2 r less gravity, mapped by J_tip^T = [I2; (E r)^T]. (Forming
        // J_tip^T J_tip as a matrix and multiplying by Xddot afterwards cost four times more.)
        let r = cs.tip_offset;
        let er = perp(&r);
        let force = (acc + er * alpha - r * (w * w) - gvec) * m2b;
        wrench_i += Pose::new(force.x, force.y, er.dot(&force));

        // Crank, rotor and elbow mass, in joint space.
        let m_ii = chain.crank.inertia + model.drive.rotor_inertia + m2a * l1 * l1;
        let static_moment = chain.crank.mass * chain.crank.com + m2a * l1;
        tau2[i] = m_ii * qddot[i] - static_moment * perp(&cs.crank_dir).dot(&gvec);

        // Real minus two-mass rotational inertia of the coupler.
        let d_inertia = chain.coupler.inertia - m2 * c2 * (l2 - c2);
        let phiddot = (cs.jphi * xddot)[0] + cs.phiddot_bias;
        wrench_3 += cs.jphi.transpose() * (d_inertia * phiddot);
    }
    let jm = &data.jm;
    let chol = Ldlt3::new(&gram(jm)).ok_or(Error::ParallelSingularity)?;
    Ok(PaperTorques {
        tau1: jm * chol.solve(&wrench_i),
        tau2,
        tau3: jm * chol.solve(&wrench_3),
        friction: friction_torque(model, &data.qdot),
    })
}
