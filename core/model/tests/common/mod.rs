//! The mechanism's points computed here from the model's parameters, independently of the
//! kinematics under test.

use dualv_model::{Chain, Pose};

/// The plate tip P_i(X) and the elbow B_i(q_i) of `chain` [m], for pose `x` and crank angle
/// `q` [rad].
pub fn tip_and_elbow(chain: &Chain, x: &Pose, q: f64) -> ([f64; 2], [f64; 2]) {
    let (s, c) = x[2].sin_cos();
    let [ax, ay] = chain.attachment;
    let tip = [x[0] + c * ax - s * ay, x[1] + s * ax + c * ay];
    let elbow = [
        chain.base[0] + chain.crank.length * q.cos(),
        chain.base[1] + chain.crank.length * q.sin(),
    ];
    (tip, elbow)
}
