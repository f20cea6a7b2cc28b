//! Exact rigid-body dynamics of the 4-RRR mechanism in task-space coordinates X.
//!
//! X is a minimal set of coordinates (each chain's working mode fixes its joints), so
//! Lagrange's equations in X hold with the actuator power tau . qdot = (Jm^T tau) . Xdot as
//! the generalised force. Every body is planar, so Newton-Euler needs no gyroscopic term and
//! the body's contribution is J_b^T M_b (J_b Xddot + Jdot_b Xdot):
//! - crank i (about its motor axis, with the rotor): J = row i of Jm;
//! - coupler i: centre of mass C_i = B_i + c2 u(phi_i) with
//!   J_C = L1 E u(q_i) jq_i + c2 E u(phi_i) jphi_i, and rotation J = jphi_i;
//! - plate: identity.
//!
//! M(X) = sum J_b^T M_b J_b and h(X, Xdot) = sum J_b^T M_b (Jdot_b Xdot).

use nalgebra::Matrix2x3;

use super::{check_acceleration, check_torque, distribute_wrench};
use crate::data::Data;
use crate::error::Error;
use crate::kinematics::perp;
use crate::params::Model;
use crate::spd::Ldlt3;
use crate::types::{Joints, Planar, Pose, TaskMatrix, NUM_CHAINS};

/// M(X), h(X, Xdot) and g(X) at the pose and rate of a [`Data`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskDynamics {
    /// Task-space mass matrix M(X) [kg, kg, kg m^2 on the diagonal], symmetric positive
    /// definite.
    pub mass: TaskMatrix,
    /// Velocity-product wrench h(X, Xdot) [N, N, N m].
    pub coriolis: Pose,
    /// Wrench that holds the mechanism against gravity, g(X) [N, N, N m].
    pub gravity: Pose,
}

impl TaskDynamics {
    /// Evaluates M, h and g; `data` must have been updated at the pose and rate.
    ///
    /// The fast form: crank and coupler of a chain form a double pendulum in the angles
    /// (q_i, phi_i), whose 2 x 2 inertia is
    /// [[I1 + I_rotor + m2 L1^2, m2 L1 c2 cos(phi - q)], [.., I2 + m2 c2^2]], so the chain adds
    /// J^T A J with J = [jq_i; jphi_i], and its velocity products are the projections of the
    /// coupler's centre-of-mass bias acceleration on the two pendulum directions. This is the
    /// same model as [`TaskDynamics::compute_body_by_body`] (tests compare the two), in a
    /// third of the arithmetic.
    pub fn compute(model: &Model, data: &Data) -> Self {
        let gvec = Planar::new(model.gravity[0], model.gravity[1]);
        let has_gravity = gvec.x != 0.0 || gvec.y != 0.0;
        // M is symmetric: accumulate its lower triangle only, mirrored at the end.
        let mut lower = [0.0; 6]; // (0,0), (1,0), (2,0), (1,1), (2,1), (2,2)
        let mut coriolis = Pose::zeros();
        let mut gravity = Pose::zeros();
        for (cs, chain) in data.chains.iter().zip(model.chains.iter()) {
            let (l1, c2, m2) = (chain.crank.length, chain.coupler.com, chain.coupler.mass);
            let s = cs.transmission; // sin(phi - q) = E u(q) . u(phi) = -E u(phi) . u(q)
            let c = cs.crank_dir.dot(&cs.coupler_dir); // cos(phi - q) = E u(q) . E u(phi)
            let crank_inertia = chain.crank.inertia + model.drive.rotor_inertia;
            let a11 = crank_inertia + m2 * l1 * l1;
            let a12 = m2 * l1 * c2 * c;
            let a22 = chain.coupler.inertia + m2 * c2 * c2;
            let (jq, jphi) = (cs.jq.transpose(), cs.jphi.transpose());
            // J^T A J = jq u^T + jphi w^T with u = A row 1 . J, w = A row 2 . J.
            let u = jq * a11 + jphi * a12;
            let w = jq * a12 + jphi * a22;
            let entry = |k: usize, l: usize| jq[k] * u[l] + jphi[k] * w[l];
            lower[0] += entry(0, 0);
            lower[1] += entry(1, 0);
            lower[2] += entry(2, 0);
            lower[3] += entry(1, 1);
            lower[4] += entry(2, 1);
            lower[5] += entry(2, 2);

            // Coupler centre-of-mass acceleration with Xddot = 0, projected on E u(q) and
            // E u(phi) (the directions along which qddot and phiddot move it).
            let (wq, wphi) = (cs.qdot * cs.qdot, cs.phidot * cs.phidot);
            let along_crank = l1 * cs.qddot_bias + c2 * (c * cs.phiddot_bias - s * wphi);
            let along_coupler = l1 * (c * cs.qddot_bias + s * wq) + c2 * cs.phiddot_bias;
            coriolis += jq * (crank_inertia * cs.qddot_bias + m2 * l1 * along_crank)
                + jphi * (chain.coupler.inertia * cs.phiddot_bias + m2 * c2 * along_coupler);

            if has_gravity {
                let (e1, e2) = (perp(&cs.crank_dir), perp(&cs.coupler_dir));
                let static_moment = chain.crank.mass * chain.crank.com + m2 * l1;
                gravity -= jq * (static_moment * e1.dot(&gvec)) + jphi * (m2 * c2 * e2.dot(&gvec));
            }
        }
        let [m00, m10, m20, m11, m21, m22] = lower;
        TaskDynamics {
            mass: TaskMatrix::new(m00, m10, m20, m10, m11, m21, m20, m21, m22),
            coriolis,
            gravity,
        }
        .with_plate(model, &gvec)
    }

    /// The reference form: every body's J_b^T M_b (J_b Xddot + Jdot_b Xdot) summed one by one
    /// (crank, coupler translation, coupler rotation, plate). Slower than
    /// [`TaskDynamics::compute`]; kept to check it.
    pub fn compute_body_by_body(model: &Model, data: &Data) -> Self {
        let gvec = Planar::new(model.gravity[0], model.gravity[1]);
        let mut mass = TaskMatrix::zeros();
        let mut coriolis = Pose::zeros();
        let mut gravity = Pose::zeros();
        for i in 0..NUM_CHAINS {
            let cs = &data.chains[i];
            let chain = &model.chains[i];
            let (l1, c2) = (chain.crank.length, chain.coupler.com);
            let crank_inertia = chain.crank.inertia + model.drive.rotor_inertia;
            let e1 = perp(&cs.crank_dir);
            let e2 = perp(&cs.coupler_dir);

            // Crank: pure rotation about the motor axis.
            mass += cs.jq.transpose() * cs.jq * crank_inertia;
            coriolis += cs.jq.transpose() * (crank_inertia * cs.qddot_bias);
            gravity -= cs.jq.transpose() * (chain.crank.mass * chain.crank.com * e1.dot(&gvec));

            // Coupler translation of its centre of mass.
            let jc: Matrix2x3<f64> = e1 * cs.jq * l1 + e2 * cs.jphi * c2;
            let acc_bias = e1 * (l1 * cs.qddot_bias) - cs.crank_dir * (l1 * cs.qdot * cs.qdot)
                + e2 * (c2 * cs.phiddot_bias)
                - cs.coupler_dir * (c2 * cs.phidot * cs.phidot);
            let m2 = chain.coupler.mass;
            mass += jc.transpose() * jc * m2;
            coriolis += jc.transpose() * acc_bias * m2;
            gravity -= jc.transpose() * gvec * m2;

            // Coupler rotation.
            let i2 = chain.coupler.inertia;
            mass += cs.jphi.transpose() * cs.jphi * i2;
            coriolis += cs.jphi.transpose() * (i2 * cs.phiddot_bias);
        }
        TaskDynamics {
            mass,
            coriolis,
            gravity,
        }
        .with_plate(model, &gvec)
    }

    /// Adds the plate, whose centre of mass is X: its mass and inertia on the diagonal, its
    /// weight in g. Both forms share it.
    fn with_plate(mut self, model: &Model, gvec: &Planar) -> Self {
        let mp = model.plate.mass;
        self.mass[(0, 0)] += mp;
        self.mass[(1, 1)] += mp;
        self.mass[(2, 2)] += model.plate.inertia;
        self.gravity.x -= mp * gvec.x;
        self.gravity.y -= mp * gvec.y;
        self
    }

    /// The wrench the actuators must exert on the plate for `xddot`, excluding friction:
    /// M Xddot + h + g [N, N, N m].
    pub fn wrench(&self, xddot: &Pose) -> Pose {
        self.mass * xddot + self.coriolis + self.gravity
    }
}

/// Joint friction torque tau_f(qdot) [N m], viscous plus smoothed Coulomb; the motors must
/// supply it on top of the rigid-body torque.
pub fn friction_torque(model: &Model, qdot: &Joints) -> Joints {
    let d = &model.drive;
    if d.viscous_friction == 0.0 && d.coulomb_friction == 0.0 {
        // Frictionless (the default model): skip four tanh.
        return Joints::zeros();
    }
    qdot.map(|w| d.viscous_friction * w + d.coulomb_friction * libm::tanh(w / d.coulomb_smoothing))
}

/// Exact inverse dynamics, minimum-norm: tau = Jm (Jm^T Jm)^-1 (M Xddot + h + g) + R tau_f
/// [N m], with R the projector onto the range of Jm. `data` holds X and Xdot; `xddot` is
/// [m/s^2, m/s^2, rad/s^2].
pub fn inverse_dynamics(model: &Model, data: &Data, xddot: &Pose) -> Result<Joints, Error> {
    check_acceleration(xddot)?;
    let dynamics = TaskDynamics::compute(model, data);
    let friction = data.plate_wrench(&friction_torque(model, &data.qdot));
    distribute_wrench(&data.jm, &(dynamics.wrench(xddot) + friction))
}

/// Exact forward dynamics: Xddot = M^-1 (Jm^T (tau - tau_f) - h - g) [m/s^2, m/s^2, rad/s^2]
/// for joint torques `tau` [N m] at the pose and rate of `data`.
pub fn forward_dynamics(model: &Model, data: &Data, tau: &Joints) -> Result<Pose, Error> {
    check_torque(tau)?;
    let dynamics = TaskDynamics::compute(model, data);
    let net = data.plate_wrench(&(tau - friction_torque(model, &data.qdot)))
        - dynamics.coriolis
        - dynamics.gravity;
    Ok(Ldlt3::new(&dynamics.mass)
        .ok_or(Error::ParallelSingularity)?
        .solve(&net))
}

/// Kinetic energy [J] at the pose and rate of `data`, summed body by body (independently
/// of M, so that 1/2 Xdot^T M Xdot can be checked against it).
pub fn kinetic_energy(model: &Model, data: &Data) -> f64 {
    let mut t = 0.0;
    for i in 0..NUM_CHAINS {
        let cs = &data.chains[i];
        let chain = &model.chains[i];
        let crank_inertia = chain.crank.inertia + model.drive.rotor_inertia;
        let com_rate = perp(&cs.crank_dir) * (chain.crank.length * cs.qdot)
            + perp(&cs.coupler_dir) * (chain.coupler.com * cs.phidot);
        t += crank_inertia * cs.qdot * cs.qdot
            + chain.coupler.mass * com_rate.norm_squared()
            + chain.coupler.inertia * cs.phidot * cs.phidot;
    }
    let r = data.rate;
    t += model.plate.mass * (r.x * r.x + r.y * r.y) + model.plate.inertia * r.z * r.z;
    0.5 * t
}

/// Gravitational potential energy [J] at the pose of `data`, zero with all centres of mass
/// at the origin.
pub fn potential_energy(model: &Model, data: &Data) -> f64 {
    let gvec = Planar::new(model.gravity[0], model.gravity[1]);
    let mut v = -model.plate.mass * gvec.dot(&Planar::new(data.pose.x, data.pose.y));
    for i in 0..NUM_CHAINS {
        let cs = &data.chains[i];
        let chain = &model.chains[i];
        let base = Planar::new(chain.base[0], chain.base[1]);
        let crank_com = base + cs.crank_dir * chain.crank.com;
        let coupler_com =
            base + cs.crank_dir * chain.crank.length + cs.coupler_dir * chain.coupler.com;
        v -= chain.crank.mass * gvec.dot(&crank_com) + chain.coupler.mass * gvec.dot(&coupler_com);
    }
    v
}
