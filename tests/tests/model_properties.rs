//! Invariants of the model (issue 2): kinematics against finite differences, forward against
//! inverse kinematics, the mass matrix, the power balance, forward against inverse dynamics,
//! and the paper's model against the exact one.

use dualv_model::dynamics::{
    forward_dynamics, inverse_dynamics, kinetic_energy, paper_torques, potential_energy,
    PaperFidelity, TaskDynamics,
};
use dualv_model::kinematics::chain_position;
use dualv_model::{
    forward_kinematics, inverse_kinematics, wrap_angle, Data, FkOptions, Joints, Model, Pose,
    NUM_CHAINS,
};
use dualv_tests::strategies::{config, task_acceleration, task_jerk, task_rate, workspace_pose};
use nalgebra::Matrix4;
use proptest::prelude::*;

fn updated(model: &Model, x: &Pose, xdot: &Pose) -> Data {
    let mut data = Data::new();
    data.update(model, x, xdot)
        .expect("generated poses are reachable");
    data
}

fn coupler_angles(model: &Model, x: &Pose) -> Joints {
    Joints::from_fn(|i, _| chain_position(model, i, x).unwrap().phi)
}

/// Central difference of an angle-valued map, unwrapped across +-pi.
fn angle_difference(plus: &Joints, minus: &Joints) -> Joints {
    Joints::from_fn(|i, _| wrap_angle(plus[i] - minus[i]))
}

/// A unit vector spanning the null space of Jm^T (the internal-force direction).
fn null_space_of_jm_transpose(data: &Data) -> Joints {
    let gram: Matrix4<f64> = data.jm * data.jm.transpose();
    let eig = gram.symmetric_eigen();
    let (k, _) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    eig.eigenvectors.column(k).into_owned()
}

proptest! {
    #![proptest_config(config(256))]

    /// Jm and the coupler Jacobian are the derivatives of the inverse kinematics.
    #[test]
    fn jm_matches_central_differences(x in workspace_pose()) {
        let model = Model::dual_v();
        let data = updated(&model, &x, &Pose::zeros());
        // The real-time update and the reference IK agree on q.
        let q = inverse_kinematics(&model, &x).unwrap();
        prop_assert!(angle_difference(&data.q, &q).amax() < 1e-12);
        let h = 1e-6;
        for j in 0..3 {
            let mut dx = Pose::zeros();
            dx[j] = h;
            let dq = angle_difference(
                &inverse_kinematics(&model, &(x + dx)).unwrap(),
                &inverse_kinematics(&model, &(x - dx)).unwrap(),
            ) / (2.0 * h);
            let dphi = angle_difference(&coupler_angles(&model, &(x + dx)), &coupler_angles(&model, &(x - dx))) / (2.0 * h);
            for i in 0..NUM_CHAINS {
                // O(h^2) truncation plus O(eps/h) rounding: ~1e-9 on entries of order 1-10.
                prop_assert!((data.jm[(i, j)] - dq[i]).abs() < 1e-6 * (1.0 + dq[i].abs()),
                    "Jm[{i}][{j}] = {} but FD gives {}", data.jm[(i, j)], dq[i]);
                prop_assert!((data.chains[i].jphi[j] - dphi[i]).abs() < 1e-6 * (1.0 + dphi[i].abs()));
            }
        }
    }

    /// Jmdot Xdot is the second time derivative of IK along a motion with Xddot = 0.
    #[test]
    fn jmdot_xdot_matches_second_differences(x in workspace_pose(), xdot in task_rate()) {
        let model = Model::dual_v();
        let data = updated(&model, &x, &xdot);
        let q = |t: f64| inverse_kinematics(&model, &(x + xdot * t)).unwrap();
        let phi = |t: f64| coupler_angles(&model, &(x + xdot * t));
        // Second central differences, Richardson-extrapolated to O(h^4).
        let second = |f: &dyn Fn(f64) -> Joints, h: f64| {
            let f0 = f(0.0);
            (angle_difference(&f(h), &f0) - angle_difference(&f0, &f(-h))) / (h * h)
        };
        let extrapolated = |f: &dyn Fn(f64) -> Joints| {
            let h = 2e-4;
            (second(f, h / 2.0) * 4.0 - second(f, h)) / 3.0
        };
        let qddot = extrapolated(&q);
        let phiddot = extrapolated(&phi);
        for i in 0..NUM_CHAINS {
            // Truncation O(h^4) and rounding O(eps / h^2) ~ 1e-8 rad/s^2 on values up to 1e3.
            prop_assert!((data.jmdot_xdot[i] - qddot[i]).abs() < 1e-5 * (1.0 + qddot[i].abs()),
                "(Jmdot Xdot)[{i}] = {} but FD gives {}", data.jmdot_xdot[i], qddot[i]);
            prop_assert!((data.chains[i].phiddot_bias - phiddot[i]).abs() < 1e-5 * (1.0 + phiddot[i].abs()));
            prop_assert!((data.qdot[i] - (data.jm * xdot)[i]).abs() < 1e-12 * (1.0 + data.qdot[i].abs()));
        }
    }

    /// FK(IK(X)) = X to 1e-12 m from a warm start, and IK(FK(q)) = q.
    #[test]
    fn forward_kinematics_inverts_inverse_kinematics(
        x in workspace_pose(),
        offset in (-0.01..0.01f64, -0.01..0.01f64, -0.05..0.05f64),
    ) {
        let model = Model::dual_v();
        let q = inverse_kinematics(&model, &x).unwrap();
        let guess = x + Pose::new(offset.0, offset.1, offset.2);
        let fk = forward_kinematics(&model, &q, &guess, &FkOptions::default()).unwrap();
        let err = fk.pose - x;
        prop_assert!(err.x.abs() < 1e-12 && err.y.abs() < 1e-12, "position error {err:?}");
        prop_assert!((err.z * model.characteristic_length).abs() < 1e-12);
        prop_assert!(fk.residual < 1e-12);
        let data = updated(&model, &x, &Pose::zeros());
        prop_assert!((fk.jm - data.jm).amax() < 1e-9 * data.jm.amax(), "FK's Jm differs from IK's");
        let back = inverse_kinematics(&model, &fk.pose).unwrap();
        prop_assert!(angle_difference(&back, &q).amax() < 1e-11);
    }

    /// M(X) is symmetric positive definite and 1/2 Xdot^T M Xdot is the kinetic energy
    /// summed body by body.
    #[test]
    fn mass_matrix_is_spd_and_gives_the_kinetic_energy(x in workspace_pose(), xdot in task_rate()) {
        let model = Model::dual_v();
        let data = updated(&model, &x, &xdot);
        let m = TaskDynamics::compute(&model, &data).mass;
        prop_assert!((m - m.transpose()).amax() < 1e-12 * m.amax());
        prop_assert!(m.symmetric_eigenvalues().iter().all(|&l| l > 0.0));
        let t = kinetic_energy(&model, &data);
        prop_assert!((0.5 * (xdot.transpose() * m * xdot)[0] - t).abs() < 1e-12 * (1.0 + t));
    }

    /// The fast double-pendulum form of M, h, g equals the body-by-body sum.
    #[test]
    fn fast_dynamics_equal_body_by_body_sum(
        x in workspace_pose(), xdot in task_rate(), vertical in any::<bool>(), rotor in 0.0..0.01f64,
    ) {
        let mut model = Model::dual_v();
        model.drive.rotor_inertia = rotor;
        if vertical {
            model.gravity = [3.0, -9.81];
        }
        let data = updated(&model, &x, &xdot);
        let fast = TaskDynamics::compute(&model, &data);
        let reference = TaskDynamics::compute_body_by_body(&model, &data);
        prop_assert!((fast.mass - reference.mass).amax() < 1e-12 * reference.mass.amax());
        let h_scale = 1.0 + reference.coriolis.amax();
        prop_assert!((fast.coriolis - reference.coriolis).amax() < 1e-11 * h_scale);
        prop_assert!((fast.gravity - reference.gravity).amax() < 1e-11 * (1.0 + reference.gravity.amax()));
    }

    /// Along a smooth motion the actuator power equals d/dt (T + V), friction off:
    /// this checks h(X, Xdot) (and g) against the energy, which does not use them.
    #[test]
    fn power_balance_holds(
        x in workspace_pose(),
        xdot in task_rate(),
        xddot in task_acceleration(),
        jerk in task_jerk(),
        vertical in any::<bool>(),
    ) {
        let mut model = Model::dual_v();
        if vertical {
            model.gravity = [0.0, -9.81];
        }
        let motion = |t: f64| (
            x + xdot * t + xddot * (t * t / 2.0) + jerk * (t * t * t / 6.0),
            xdot + xddot * t + jerk * (t * t / 2.0),
        );
        let energy = |t: f64| {
            let (p, v) = motion(t);
            let data = updated(&model, &p, &v);
            kinetic_energy(&model, &data) + potential_energy(&model, &data)
        };
        // Central difference Richardson-extrapolated to O(h^4).
        let central = |h: f64| (energy(h) - energy(-h)) / (2.0 * h);
        let h = 2e-4;
        let de_dt = (4.0 * central(h / 2.0) - central(h)) / 3.0;
        let data = updated(&model, &x, &xdot);
        let tau = inverse_dynamics(&model, &data, &xddot).unwrap();
        let power = tau.dot(&data.qdot);
        // Truncation O(h^4) and rounding O(eps E / h) ~ 1e-11 W: 1e-6 relative is ample
        // while an error in h of one part in a thousand would show.
        prop_assert!((power - de_dt).abs() < 1e-6 * (1.0 + power.abs()),
            "tau.qdot = {power} W but dE/dt = {de_dt} W");
    }

    /// Forward dynamics of the inverse dynamics returns the acceleration, with friction on.
    #[test]
    fn forward_dynamics_inverts_inverse_dynamics(
        x in workspace_pose(), xdot in task_rate(), xddot in task_acceleration(),
    ) {
        let mut model = Model::dual_v();
        model.drive.viscous_friction = 0.5;
        model.drive.coulomb_friction = 1.5;
        model.drive.rotor_inertia = 0.002;
        model.gravity = [0.0, -9.81];
        let data = updated(&model, &x, &xdot);
        let tau = inverse_dynamics(&model, &data, &xddot).unwrap();
        let back = forward_dynamics(&model, &data, &tau).unwrap();
        prop_assert!((back - xddot).amax() < 1e-9 * (1.0 + xddot.amax()), "{back:?} vs {xddot:?}");
    }

    /// The minimum-norm torque has no component along the null space of Jm^T, while any
    /// torque plus an internal-force component produces the same acceleration.
    #[test]
    fn min_norm_torque_has_no_internal_force(
        x in workspace_pose(), xdot in task_rate(), xddot in task_acceleration(), internal in -50.0..50.0f64,
    ) {
        let model = Model::dual_v();
        let data = updated(&model, &x, &xdot);
        let tau = inverse_dynamics(&model, &data, &xddot).unwrap();
        let n = null_space_of_jm_transpose(&data);
        prop_assert!((data.jm.transpose() * n).amax() < 1e-9);
        prop_assert!(n.dot(&tau).abs() < 1e-9 * (1.0 + tau.norm()));
        let with_internal = forward_dynamics(&model, &data, &(tau + n * internal)).unwrap();
        prop_assert!((with_internal - xddot).amax() < 1e-8 * (1.0 + xddot.amax()));
    }

    /// The paper's model with tau_3 equals the exact model on the plate (Jm^T tau) and in the
    /// range of Jm^T (its projection is the minimum-norm torque).
    ///
    /// Both are sums of a few terms of order 1-100 N m in double precision with
    /// cond(Jm^T Jm) < 16 over the generated poses, so rounding stays below 1e-12 relative;
    /// 1e-9 leaves room and still catches any missing physical term (tau_3 alone is
    /// 0.1-10 N m here).
    #[test]
    fn paper_model_with_tau3_equals_exact_model(
        x in workspace_pose(), xdot in task_rate(), xddot in task_acceleration(), vertical in any::<bool>(),
    ) {
        let mut model = Model::dual_v();
        if vertical {
            model.gravity = [0.0, -9.81];
        }
        let data = updated(&model, &x, &xdot);
        let exact = inverse_dynamics(&model, &data, &xddot).unwrap();
        let paper = paper_torques(&model, &data, &xddot).unwrap();
        let full = paper.total(PaperFidelity::WithTau3);
        let jtj = data.jm.transpose() * data.jm;
        let projector = data.jm * jtj.try_inverse().unwrap() * data.jm.transpose();
        let scale = 1.0 + exact.norm();
        prop_assert!((projector * full - exact).amax() < 1e-9 * scale,
            "R tau_paper = {:?}, exact = {exact:?}", projector * full);
        prop_assert!((data.plate_wrench(&full) - data.plate_wrench(&exact)).amax() < 1e-9 * scale);
        // And tau_3 is a real correction: without it the wrench on the plate is off by Jm^T tau_3.
        let partial = paper.total(PaperFidelity::WithoutTau3);
        let missing = data.plate_wrench(&(exact - partial));
        prop_assert!((missing - data.plate_wrench(&paper.tau3)).amax() < 1e-9 * scale);
    }
}

/// tau_3 is not negligible on the Dual-V: at a brisk motion it is a visible share of the
/// torque (the paper's reason to add it).
#[test]
fn tau3_matters_for_the_dual_v() {
    let model = Model::dual_v();
    let data = updated(
        &model,
        &Pose::new(0.02, 0.03, 0.0),
        &Pose::new(1.0, -0.5, 0.0),
    );
    let paper = paper_torques(&model, &data, &Pose::new(20.0, 10.0, 0.0)).unwrap();
    let total = paper.total(PaperFidelity::WithTau3);
    assert!(
        paper.tau3.norm() > 0.02 * total.norm(),
        "tau3 {:?} vs {:?}",
        paper.tau3,
        total
    );
}

proptest! {
    #![proptest_config(config(512))]

    /// The closed-form extreme eigenvalues equal nalgebra's iterative decomposition.
    #[test]
    fn closed_form_eigenvalues_match_the_decomposition(
        entries in proptest::array::uniform9(-10.0..10.0f64), diagonal_only in any::<bool>(),
    ) {
        let m = nalgebra::Matrix3::from_row_slice(&entries);
        // A positive semi-definite matrix, like Jh^T Jh.
        let mut a = m.transpose() * m;
        if diagonal_only {
            a = nalgebra::Matrix3::from_diagonal(&a.diagonal());
        }
        let (lo, hi) = dualv_model::kinematics::singularity::extreme_eigenvalues(&a);
        let eig = a.symmetric_eigenvalues();
        let ref_lo = eig.iter().copied().fold(f64::INFINITY, f64::min).max(0.0);
        let ref_hi = eig.iter().copied().fold(0.0, f64::max);
        prop_assert!((hi - ref_hi).abs() < 1e-12 * ref_hi.max(1.0), "{hi} vs {ref_hi}");
        prop_assert!((lo - ref_lo).abs() < 1e-10 * ref_hi.max(1.0), "{lo} vs {ref_lo}");
    }
}
