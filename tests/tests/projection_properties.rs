//! The internal-force projector of eq. (19-20) (issue 4): R = Jm^{T*} Jm^T is symmetric,
//! idempotent and of rank 3, R tau has no null-space component, and Jm^T R tau = Jm^T tau.

use dualv_control::projection::{project, saturate_uniformly};
use dualv_model::{Data, InverseJacobian, Joints, Model, Pose};
use dualv_tests::strategies::{config, workspace_pose};
use nalgebra::Matrix4;
use proptest::prelude::*;

fn jm_at(x: &Pose) -> InverseJacobian {
    let mut data = Data::new();
    data.update(&Model::dual_v(), x, &Pose::zeros()).unwrap();
    data.jm
}

/// R assembled column by column from `project`, the function the controller uses.
fn projector(jm: &InverseJacobian) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| {
        project(jm, &Joints::from_fn(|i, _| f64::from(u8::from(i == c))))
            .unwrap()
            .torque[r]
    })
}

fn torque() -> impl Strategy<Value = Joints> {
    (
        -127.0..127.0f64,
        -127.0..127.0f64,
        -127.0..127.0f64,
        -127.0..127.0f64,
    )
        .prop_map(|(a, b, c, d)| Joints::new(a, b, c, d))
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn projector_is_symmetric_idempotent_rank_three(x in workspace_pose()) {
        let r = projector(&jm_at(&x));
        prop_assert!((r - r.transpose()).amax() < 1e-12);
        prop_assert!((r * r - r).amax() < 1e-12);
        let mut eig: Vec<f64> = r.symmetric_eigenvalues().iter().copied().collect();
        eig.sort_by(f64::total_cmp);
        // Eigenvalues of an orthogonal projector of rank 3: 0, 1, 1, 1.
        prop_assert!(eig[0].abs() < 1e-12 && eig[1..].iter().all(|l| (l - 1.0).abs() < 1e-12), "{eig:?}");
        prop_assert!((r.trace() - 3.0).abs() < 1e-12);
    }

    #[test]
    fn projected_torque_keeps_the_wrench_and_drops_internal_force(x in workspace_pose(), tau in torque()) {
        let jm = jm_at(&x);
        let p = project(&jm, &tau).unwrap();
        let wrench = jm.transpose() * tau;
        prop_assert!((jm.transpose() * p.torque - wrench).amax() < 1e-10 * (1.0 + wrench.amax()));
        // The removed part lies in the null space of Jm^T, and is orthogonal to what is kept.
        let removed = tau - p.torque;
        prop_assert!((jm.transpose() * removed).amax() < 1e-10 * (1.0 + tau.amax()));
        prop_assert!(removed.dot(&p.torque).abs() < 1e-9 * (1.0 + tau.norm_squared()));
        prop_assert!((removed.norm() - p.internal).abs() < 1e-12 * (1.0 + tau.norm()));
        // Projecting again removes nothing more.
        prop_assert!(project(&jm, &p.torque).unwrap().internal < 1e-10 * (1.0 + tau.norm()));
    }

    #[test]
    fn uniform_saturation_stays_in_the_range(x in workspace_pose(), tau in torque(), limit in 1.0..127.0f64) {
        let jm = jm_at(&x);
        let mut t = project(&jm, &(tau * 3.0)).unwrap().torque;
        let before = t;
        let scale = saturate_uniformly(&mut t, limit);
        prop_assert!(t.amax() <= limit * (1.0 + 1e-12));
        prop_assert!((t - before * scale).amax() < 1e-12 * (1.0 + before.amax()));
        prop_assert!(project(&jm, &t).unwrap().internal < 1e-10 * (1.0 + t.norm()));
    }
}
