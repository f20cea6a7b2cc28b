//! Vector and matrix types with their meaning. All units are SI: m, rad, s, kg, N m.

use nalgebra::{Matrix3, Matrix4x3, Vector2, Vector3, Vector4};

/// Number of actuated chains (and of joints).
pub const NUM_CHAINS: usize = 4;

/// Plate pose X = (x [m], y [m], theta [rad]); theta = 0 with the plate axis along +y.
/// The same type carries Xdot (m/s, rad/s) and Xddot (m/s^2, rad/s^2).
pub type Pose = Vector3<f64>;
/// Joint vector q_1..q_4 [rad] (also qdot [rad/s], qddot [rad/s^2], tau [N m]).
pub type Joints = Vector4<f64>;
/// A point or vector in the base plane [m].
pub type Planar = Vector2<f64>;
/// The paper's inverse Jacobian Jm (qdot = Jm Xdot), 4 x 3.
pub type InverseJacobian = Matrix4x3<f64>;
/// A 3 x 3 task-space matrix such as the mass matrix M(X).
pub type TaskMatrix = Matrix3<f64>;
