//! The preallocated workspace (pinocchio's `Data`): everything that depends on the pose and
//! its rate, computed once per pose by [`Data::update`] and then read by the Jacobian,
//! dynamics and paper-model functions without any allocation.

use nalgebra::RowVector3;

use crate::types::{InverseJacobian, Joints, Planar, Pose, NUM_CHAINS};

/// Pose-dependent quantities of one chain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainState {
    /// Crank angle q_i from +x, counter-clockwise, wrapped to (-pi, pi] [rad].
    pub q: f64,
    /// Unit vector along the crank, u(q_i).
    pub crank_dir: Planar,
    /// Unit vector along the coupler from elbow to plate tip, u(phi_i).
    pub coupler_dir: Planar,
    /// Attachment point relative to the plate centre in the base frame, R(theta) p_i [m].
    pub tip_offset: Planar,
    /// sin(phi_i - q_i): 0 at a serial singularity (crank and coupler aligned).
    pub transmission: f64,
    /// Row i of Jm: qdot_i = jq . Xdot [rad/m, rad/m, rad/rad].
    pub jq: RowVector3<f64>,
    /// Coupler-angle Jacobian: phidot_i = jphi . Xdot.
    pub jphi: RowVector3<f64>,
    /// Crank rate qdot_i [rad/s].
    pub qdot: f64,
    /// Coupler rate phidot_i [rad/s].
    pub phidot: f64,
    /// Velocity-product part of the crank acceleration, (Jmdot Xdot)_i [rad/s^2].
    pub qddot_bias: f64,
    /// Velocity-product part of the coupler angular acceleration [rad/s^2].
    pub phiddot_bias: f64,
}

impl ChainState {
    const ZERO: ChainState = ChainState {
        q: 0.0,
        crank_dir: Planar::new(1.0, 0.0),
        coupler_dir: Planar::new(1.0, 0.0),
        tip_offset: Planar::new(0.0, 0.0),
        transmission: 0.0,
        jq: RowVector3::new(0.0, 0.0, 0.0),
        jphi: RowVector3::new(0.0, 0.0, 0.0),
        qdot: 0.0,
        phidot: 0.0,
        qddot_bias: 0.0,
        phiddot_bias: 0.0,
    };
}

/// Workspace for one pose and rate. Create it once ([`Data::new`]), then call
/// [`Data::update`] each tick; it holds no heap memory.
#[derive(Clone, Debug, PartialEq)]
pub struct Data {
    /// Pose X of the last update [m, m, rad].
    pub pose: Pose,
    /// Rate Xdot of the last update [m/s, m/s, rad/s].
    pub rate: Pose,
    /// Per-chain quantities.
    pub chains: [ChainState; NUM_CHAINS],
    /// Jm at the pose (4 x 3).
    pub jm: InverseJacobian,
    /// Joint angles q = IK(X) [rad].
    pub q: Joints,
    /// Joint rates qdot = Jm Xdot [rad/s].
    pub qdot: Joints,
    /// Jmdot Xdot [rad/s^2], so that qddot = Jm Xddot + Jmdot Xdot.
    pub jmdot_xdot: Joints,
    /// True after a successful update, false when new or after a failed one.
    pub(crate) valid: bool,
}

impl Default for Data {
    fn default() -> Self {
        Self::new()
    }
}

impl Data {
    /// A zeroed workspace; it becomes meaningful after the first [`Data::update`].
    pub fn new() -> Self {
        Data {
            pose: Pose::zeros(),
            rate: Pose::zeros(),
            chains: [ChainState::ZERO; NUM_CHAINS],
            jm: InverseJacobian::zeros(),
            q: Joints::zeros(),
            qdot: Joints::zeros(),
            jmdot_xdot: Joints::zeros(),
            valid: false,
        }
    }

    /// True if the last update succeeded and was at pose `x` and rate `xdot` exactly.
    pub fn holds(&self, x: &Pose, xdot: &Pose) -> bool {
        self.valid && self.pose == *x && self.rate == *xdot
    }

    /// Joint accelerations for a plate acceleration Xddot [rad/s^2]:
    /// qddot = Jm Xddot + Jmdot Xdot.
    pub fn joint_acceleration(&self, xddot: &Pose) -> Joints {
        self.jm * xddot + self.jmdot_xdot
    }
}
