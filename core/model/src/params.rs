//! The robot's parameter set: geometry and mass properties of a planar 4-RRR manipulator.
//!
//! A [`Model`] is immutable once validated; everything that changes with the pose lives in
//! [`crate::Data`]. The default is the Dual-V of `docs/GEOMETRY.md`, whose base
//! layout is an assumption: any other 4-RRR layout loads from a TOML or JSON file (read by
//! the `dualv-formats` crate: this crate reads no file). Its checks are in
//! [`crate::validation`].

use serde::{Deserialize, Serialize};

use crate::types::{Pose, NUM_CHAINS};

/// Which of the two inverse-kinematics solutions (working modes) a chain uses.
///
/// `q_i = atan2(d_y, d_x) + s_i acos((L1^2 + rho^2 - L2^2) / (2 L1 rho))` with `s_i` = +1 or -1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Elbow {
    /// `s_i = +1`.
    Positive,
    /// `s_i = -1`.
    Negative,
}

impl Elbow {
    /// The sign `s_i` as a number.
    pub fn sign(self) -> f64 {
        match self {
            Elbow::Positive => 1.0,
            Elbow::Negative => -1.0,
        }
    }
}

/// The crank (proximal link): it rotates about the motor axis at the base joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Crank {
    /// Length L1 from the base joint to the elbow [m]. Default 0.28.
    pub length: f64,
    /// Mass [kg]; enters the dynamics only through gravity, since the crank rotates about a
    /// fixed axis and its inertia is given about that axis. Default 1.169.
    pub mass: f64,
    /// Rotational inertia about the motor axis [kg m^2]. Default 0.012967.
    pub inertia: f64,
    /// Distance from the motor axis to the centre of mass, along the crank [m]. Default 0.14.
    pub com: f64,
}

/// The coupler (distal link): from the elbow to its attachment point on the plate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coupler {
    /// Length L2 from the elbow to the plate attachment [m]. Default 0.28.
    pub length: f64,
    /// Mass [kg]. Default 0.606.
    pub mass: f64,
    /// Rotational inertia about its centre of mass [kg m^2]. Default 0.006417.
    pub inertia: f64,
    /// Distance from the elbow to the centre of mass, along the coupler [m]. Default 0.14.
    pub com: f64,
}

/// One actuated RRR chain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chain {
    /// Base joint A_i in the base frame [m].
    pub base: [f64; 2],
    /// Attachment point p_i of the coupler on the plate, in the plate frame [m].
    pub attachment: [f64; 2],
    /// Working mode of the chain.
    pub elbow: Elbow,
    /// The proximal link.
    pub crank: Crank,
    /// The distal link.
    pub coupler: Coupler,
}

/// The traveling plate. Its centre of mass is the point X = (x, y).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plate {
    /// Mass [kg]. Default 0.899.
    pub mass: f64,
    /// Rotational inertia about its centre [kg m^2]. Default 0.008168.
    pub inertia: f64,
}

/// Direct-drive properties, the same for the four motors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Drive {
    /// Rotor inertia added to each crank [kg m^2]. Default 0.
    pub rotor_inertia: f64,
    /// Viscous friction coefficient [N m s/rad]. Default 0.
    pub viscous_friction: f64,
    /// Coulomb friction torque [N m]. Default 0.
    pub coulomb_friction: f64,
    /// Joint speed below which Coulomb friction is smoothed as `tanh(qdot / v)` [rad/s], so
    /// that the dynamics stay Lipschitz for fixed-step integrators. Default 1e-3.
    pub coulomb_smoothing: f64,
    /// Peak torque of each motor [N m]. Default 127 (ETEL direct drives, paper Section V).
    pub torque_limit: f64,
}

/// The parameter set of a planar 4-RRR manipulator: geometry, mass properties, drives.
///
/// Build it with [`Model::dual_v`] or read it from a TOML or JSON parameter file with the
/// `dualv-formats` crate; always [`Model::validate`] before use (the readers do it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// The four chains, in joint order q_1..q_4.
    pub chains: [Chain; NUM_CHAINS],
    /// The end-effector.
    pub plate: Plate,
    /// The motors.
    pub drive: Drive,
    /// Gravity in the motion plane, base frame [m/s^2]. Default (0, 0): the Dual-V moves in a
    /// horizontal plane.
    pub gravity: [f64; 2],
    /// Home pose X = (x [m], y [m], theta [rad]). Default (0, 0, 0).
    pub home: [f64; 3],
    /// Length that makes the rotation column of Jm comparable with the translation columns
    /// when measuring the distance to a parallel singularity [m]. Default 0.11 (half the
    /// plate).
    pub characteristic_length: f64,
}

impl Default for Model {
    fn default() -> Self {
        Self::dual_v()
    }
}

impl Model {
    /// The Dual-V of `docs/GEOMETRY.md`: the paper's Table I on the assumed "two V"
    /// base layout.
    pub fn dual_v() -> Self {
        let crank = Crank {
            length: 0.28,
            mass: 1.169,
            inertia: 0.012967,
            com: 0.14,
        };
        let coupler = Coupler {
            length: 0.28,
            mass: 0.606,
            inertia: 0.006417,
            com: 0.14,
        };
        let chain = |base: [f64; 2], attachment: [f64; 2], elbow| Chain {
            base,
            attachment,
            elbow,
            crank,
            coupler,
        };
        Model {
            chains: [
                chain([-0.42, 0.14], [0.0, 0.11], Elbow::Positive),
                chain([0.42, 0.14], [0.0, 0.11], Elbow::Negative),
                chain([0.42, -0.14], [0.0, -0.11], Elbow::Positive),
                chain([-0.42, -0.14], [0.0, -0.11], Elbow::Negative),
            ],
            plate: Plate {
                mass: 0.899,
                inertia: 0.008168,
            },
            drive: Drive {
                rotor_inertia: 0.0,
                viscous_friction: 0.0,
                coulomb_friction: 0.0,
                coulomb_smoothing: 1e-3,
                torque_limit: 127.0,
            },
            gravity: [0.0, 0.0],
            home: [0.0, 0.0, 0.0],
            characteristic_length: 0.11,
        }
    }

    /// The home pose as a vector.
    pub fn home_pose(&self) -> Pose {
        Pose::new(self.home[0], self.home[1], self.home[2])
    }
}
