//! Forward kinematics q -> X from the four measured crank angles.
//!
//! The robot is redundantly actuated, so four angles over-determine three pose coordinates.
//! With the elbows B_i(q_i) known, each chain says |P_i(X) - B_i| = L2_i; the solver
//! minimises the sum of squares of g_i(X) = |P_i(X) - B_i| - L2_i (metres) by Gauss-Newton,
//! warm-started from a guess (the previous pose in a control loop). Its Jacobian is
//! dg_i/dX = n_i^T [I2 | E r_i], n_i the unit coupler direction. On consistent data the
//! residual converges to zero quadratically; the RMS residual left over measures how
//! inconsistent the encoders are.

use nalgebra::{Matrix4x3, Vector4};

use super::{check_transmission, perp, unit, wrap_angle};
use crate::error::{Error, Input};
use crate::params::Model;
use crate::spd::{gram, Ldlt3};
use crate::tolerances::{FK_MAX_ITERATIONS, FK_RESIDUAL_LIMIT, FK_STEP_TOLERANCE};
use crate::types::{InverseJacobian, Joints, Planar, Pose, NUM_CHAINS};

/// Options of [`forward_kinematics`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkOptions {
    /// Iteration cap. Default [`FK_MAX_ITERATIONS`].
    pub max_iterations: usize,
    /// Step size that counts as converged [m]. Default [`FK_STEP_TOLERANCE`].
    pub step_tolerance: f64,
    /// RMS coupler-length residual above which the measurement is refused [m].
    /// Default [`FK_RESIDUAL_LIMIT`].
    pub residual_limit: f64,
}

impl Default for FkOptions {
    fn default() -> Self {
        FkOptions {
            max_iterations: FK_MAX_ITERATIONS,
            step_tolerance: FK_STEP_TOLERANCE,
            residual_limit: FK_RESIDUAL_LIMIT,
        }
    }
}

/// A forward-kinematics result.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkSolution {
    /// The pose [m, m, rad].
    pub pose: Pose,
    /// RMS of the coupler-length errors at the pose [m]; ~1e-16 on consistent data.
    pub residual: f64,
    /// Gauss-Newton iterations used.
    pub iterations: usize,
    /// Jm of the measured configuration (measured cranks, solved plate), 4 x 3: what a
    /// controller projects its torques with, at no extra trigonometry.
    pub jm: InverseJacobian,
}

/// Solves q [rad] -> X, starting from `guess` [m, m, rad].
///
/// Errors: non-finite input, no convergence, a residual above `options.residual_limit`, or a
/// solution in which some chain is not in its working mode (a far-off guess can converge to
/// another assembly).
pub fn forward_kinematics(
    model: &Model,
    q: &Joints,
    guess: &Pose,
    options: &FkOptions,
) -> Result<FkSolution, Error> {
    if !q.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            what: Input::JointAngles,
        });
    }
    if !guess.iter().all(|v| v.is_finite()) {
        return Err(Error::NonFinite {
            what: Input::ForwardKinematicsGuess,
        });
    }
    let mut elbows = [Planar::zeros(); NUM_CHAINS];
    let mut cranks = [Planar::zeros(); NUM_CHAINS];
    for i in 0..NUM_CHAINS {
        let c = &model.chains[i];
        cranks[i] = unit(q[i]);
        elbows[i] = Planar::new(c.base[0], c.base[1]) + cranks[i] * c.crank.length;
    }
    let ell = model.characteristic_length;
    let mut x = *guess;
    let mut last_step = f64::INFINITY;
    let mut iterations = 0;
    // The residual and constraint Jacobian at the returned pose, once converged.
    let mut converged = None;
    while iterations < options.max_iterations {
        iterations += 1;
        let (g, jac) = residual_and_jacobian(model, &elbows, &x);
        // Gauss-Newton on the normal equations (3 x 3, SPD away from parallel singularities).
        let rhs = jac.transpose() * g;
        let step = Ldlt3::new(&gram(&jac))
            .ok_or(Error::ParallelSingularity)?
            .solve(&rhs);
        x -= step;
        last_step = step_length(&step, ell);
        if !last_step.is_finite() {
            break;
        }
        if last_step <= options.step_tolerance {
            // The step is below 1e-12 m: the linearised residual g - J step is exact to
            // O(step^2) and the Jacobian to O(step), so this evaluation serves for both
            // without another one at the new pose.
            converged = Some((g - jac * step, jac));
            break;
        }
    }
    let Some((g, constraint_jacobian)) = converged else {
        return Err(Error::ForwardKinematicsDiverged {
            iterations,
            last_step,
        });
    };
    let residual = libm::sqrt(g.norm_squared() / NUM_CHAINS as f64);
    if residual > options.residual_limit {
        return Err(Error::InconsistentMeasurement {
            residual,
            limit: options.residual_limit,
        });
    }
    // The elbows fix the cranks; the working mode is the side of the coupler: in mode s_i the
    // turn from crank to coupler has the sign of -s_i (sin(phi_i - q_i) < 0 for s_i = +1).
    // Row i of the constraint Jacobian starts with the unit coupler direction u(phi_i).
    let mut transmissions = [0.0; NUM_CHAINS];
    for i in 0..NUM_CHAINS {
        let row = constraint_jacobian.row(i);
        let transmission = check_transmission(i, cranks[i].perp(&Planar::new(row[0], row[1])))?;
        if transmission * model.chains[i].elbow.sign() > 0.0 {
            return Err(Error::WrongWorkingMode { chain: i });
        }
        transmissions[i] = transmission;
    }
    // Row i of the constraint Jacobian is u(phi_i)^T [I2 | E r_i]; Jm divides it by
    // L1 sin(phi_i - q_i) = L1 u(q_i) x u(phi_i).
    let mut jm = InverseJacobian::zeros();
    for (i, (chain, transmission)) in model.chains.iter().zip(transmissions).enumerate() {
        let row = constraint_jacobian.row(i);
        jm.set_row(i, &(row * (1.0 / (chain.crank.length * transmission))));
    }
    x.z = wrap_angle(x.z);
    Ok(FkSolution {
        pose: x,
        residual,
        iterations,
        jm,
    })
}

fn residual_and_jacobian(
    model: &Model,
    elbows: &[Planar; NUM_CHAINS],
    x: &Pose,
) -> (Vector4<f64>, Matrix4x3<f64>) {
    let (s, c) = libm::sincos(x.z);
    let mut g = Vector4::zeros();
    let mut jac = Matrix4x3::zeros();
    for i in 0..NUM_CHAINS {
        let chain = &model.chains[i];
        let p = chain.attachment;
        let r = Planar::new(c * p[0] - s * p[1], s * p[0] + c * p[1]);
        let coupler = Planar::new(x.x, x.y) + r - elbows[i];
        let len = coupler.norm();
        g[i] = len - chain.coupler.length;
        let n = if len > 0.0 {
            coupler * (1.0 / len)
        } else {
            Planar::zeros()
        };
        jac[(i, 0)] = n.x;
        jac[(i, 1)] = n.y;
        jac[(i, 2)] = n.dot(&perp(&r));
    }
    (g, jac)
}

/// |(dx, dy, ell dtheta)| [m]. A square root of the sum of squares is exact to rounding where
/// no square can overflow or underflow, which covers every step a converging solve takes;
/// outside that range (a diverging or absurdly fine solve) `hypot` keeps the scaling.
fn step_length(step: &Pose, ell: f64) -> f64 {
    let (a, b, c) = (step.x, step.y, step.z * ell);
    let sum = a * a + b * b + c * c;
    if sum > 1e-280 && sum < 1e280 {
        libm::sqrt(sum)
    } else {
        libm::hypot(libm::hypot(a, b), c)
    }
}

#[cfg(test)]
mod tests {
    use super::{residual_and_jacobian, step_length};
    use crate::params::Model;
    use crate::types::{Planar, Pose, NUM_CHAINS};

    /// Issue 15 (`len > 0.0` -> `>=` survived): a coupler of zero length, a plate tip on
    /// its elbow, has no direction. Its row of the constraint Jacobian is zero and its
    /// residual is -L2, not NaN, so a Gauss-Newton iterate that lands there can go on; the
    /// other chains' rows are their unit coupler directions.
    #[test]
    fn issue_15_a_tip_on_its_elbow_gives_a_zero_row_not_nan() {
        let model = Model::dual_v();
        // At theta = 0 the tip offsets are the attachments, exactly.
        let x = Pose::new(0.0, 0.0, 0.0);
        let tip = |i: usize| {
            let p = model.chains[i].attachment;
            Planar::new(p[0], p[1])
        };
        let mut elbows = [Planar::zeros(); NUM_CHAINS];
        for (i, elbow) in elbows.iter_mut().enumerate() {
            // Chain 0's elbow on its tip; the others one coupler length to the right of it.
            *elbow = tip(i) + Planar::new(if i == 0 { 0.0 } else { 0.5 }, 0.0);
        }
        let (g, jac) = residual_and_jacobian(&model, &elbows, &x);
        assert_eq!(g[0], -model.chains[0].coupler.length);
        assert_eq!([jac[(0, 0)], jac[(0, 1)], jac[(0, 2)]], [0.0; 3]);
        for i in 1..NUM_CHAINS {
            assert_eq!(g[i], 0.5 - model.chains[i].coupler.length, "chain {i}");
            assert_eq!([jac[(i, 0)], jac[(i, 1)]], [-1.0, 0.0], "chain {i}");
            let p = model.chains[i].attachment;
            // n . E r with n = (-1, 0), r = p and E r = (-p_y, p_x).
            assert_eq!(jac[(i, 2)], p[1], "chain {i}");
        }
    }

    /// Issue 15 (`step_length`'s sum and range guard survived: FK converges the same with a
    /// slightly wrong length): |(dx, dy, ell dtheta)| on Pythagorean quadruples, in the
    /// plain range and where a square would underflow or overflow.
    #[test]
    fn issue_15_step_length_is_the_scaled_euclidean_norm_at_any_scale() {
        let ell = 0.25;
        for scale in [1e-3, 1e-200, 1e200] {
            let step = Pose::new(6.0 * scale, 3.0 * scale, 2.0 * scale / ell);
            let length = step_length(&step, ell);
            assert!(
                ((length - 7.0 * scale) / (7.0 * scale)).abs() < 1e-15,
                "{length} for {step:?}"
            );
        }
    }
}
