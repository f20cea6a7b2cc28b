//! Default PD gains, derived from the model instead of guessed.
//!
//! With a scalar joint-space PD, Jm^T tau = Jm^T (kp e + kd edot) and e ~ Jm dX, so the
//! linearised task-space error obeys M dXddot + kd (Jm^T Jm) dXdot + kp (Jm^T Jm) dX = 0.
//! Its modes are the generalised eigenvalues mu_i of (M, Jm^T Jm) (an inertia per unit
//! joint stiffness, kg m^2): omega_i = sqrt(kp / mu_i), zeta_i = kd / (2 sqrt(kp mu_i)).
//! Choosing kp = omega_n^2 mu_max and kd = 2 zeta omega_n mu_max puts the slowest mode at
//! omega_n with damping zeta and every other mode faster and better damped.

use dualv_model::dynamics::TaskDynamics;
use dualv_model::{Data, Error, Model, Pose};

/// Default closed-loop bandwidth of the slowest mode [Hz].
///
/// 20 Hz: the reference shapes last 0.5 s (their content sits at 2-6 Hz), so 20 Hz tracks
/// them with the feedforward doing most of the work, while staying a decade below the
/// velocity filter's 400 Hz cutoff (DEFAULT_VELOCITY_CUTOFF) and far below the 5 kHz
/// Nyquist rate of the 10 kHz loop. On the Dual-V it gives kp ~ 1.8 kN m/rad: a 1 mrad
/// joint error (0.3 mm at the elbow) asks ~1.8 N m, 1.4 % of the 127 N m drives.
pub const DEFAULT_BANDWIDTH_HZ: f64 = 20.0;

/// Default damping ratio of the slowest mode: critical, no overshoot.
pub const DEFAULT_DAMPING: f64 = 1.0;

/// Default cutoff of the velocity filter [Hz]: 20 x the bandwidth, so that the filter's
/// phase lag at the bandwidth is ~4 degrees, and 1/12.5 of Nyquist at 10 kHz.
pub const DEFAULT_VELOCITY_CUTOFF: f64 = 400.0;

/// Scalar PD gains (the four drives are identical).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScalarGains {
    /// Proportional gain [N m/rad].
    pub kp: f64,
    /// Derivative gain [N m s/rad].
    pub kd: f64,
}

/// Gains that place the slowest closed-loop mode at `bandwidth_hz` [Hz] with damping
/// `damping`, for the mass properties of `model` at `pose` [m, m, rad].
pub fn gains_from_bandwidth(
    model: &Model,
    pose: &Pose,
    bandwidth_hz: f64,
    damping: f64,
) -> Result<ScalarGains, Error> {
    let mut data = Data::new();
    data.update(model, pose, &Pose::zeros())?;
    let mass = TaskDynamics::compute(model, &data).mass;
    let stiffness = data.jm.transpose() * data.jm;
    // mu = eig(L^-1 M L^-T) with Jm^T Jm = L L^T.
    let l = stiffness
        .cholesky()
        .ok_or(Error::ParallelSingularity)?
        .unpack();
    let l_inv = l.try_inverse().ok_or(Error::ParallelSingularity)?;
    let reduced = l_inv * mass * l_inv.transpose();
    let mu_max = reduced
        .symmetric_eigenvalues()
        .iter()
        .copied()
        .fold(0.0, f64::max);
    let omega = 2.0 * core::f64::consts::PI * bandwidth_hz;
    Ok(ScalarGains {
        kp: omega * omega * mu_max,
        kd: 2.0 * damping * omega * mu_max,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// The closed-loop modes of the linearisation have the requested slowest frequency and
    /// damping: checked on the eigenvalues of the 6 x 6 state matrix.
    #[test]
    fn slowest_mode_has_the_requested_bandwidth_and_damping() {
        let model = Model::dual_v();
        let home = model.home_pose();
        let g = gains_from_bandwidth(&model, &home, 20.0, 0.7).unwrap();
        let mut data = Data::new();
        data.update(&model, &home, &Pose::zeros()).unwrap();
        let m = TaskDynamics::compute(&model, &data).mass;
        let k = data.jm.transpose() * data.jm;
        let m_inv = m.try_inverse().unwrap();
        let mut a = nalgebra::Matrix6::<f64>::zeros();
        a.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&Matrix3::identity());
        a.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-m_inv * k * g.kp));
        a.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(-m_inv * k * g.kd));
        let eig = a.complex_eigenvalues();
        let modulus = |l: &nalgebra::Complex<f64>| libm::hypot(l.re, l.im);
        let slowest = eig.iter().map(modulus).fold(f64::INFINITY, f64::min);
        assert!((slowest - 2.0 * core::f64::consts::PI * 20.0).abs() < 1e-6 * slowest);
        for l in eig.iter() {
            let zeta = -l.re / modulus(l);
            assert!(zeta >= 0.7 - 1e-9, "mode {l} has damping {zeta}");
        }
    }
}
