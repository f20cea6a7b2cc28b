//! Bad inputs to the kinematics get clear errors, never a panic or a silent NaN.
mod common;

use dualv_model::{
    forward_kinematics, inverse_kinematics, Data, Error, FkOptions, Joints, Model, Pose,
};

#[test]
fn unreachable_pose_names_the_chain() {
    let model = Model::dual_v();
    let err = inverse_kinematics(&model, &Pose::new(0.45, 0.0, 0.0)).unwrap_err();
    match err {
        Error::Unreachable {
            chain, distance, ..
        } => {
            // Chain 1 (index 0) has its base at x = -0.42: 0.87 m away, beyond L1 + L2.
            assert_eq!(chain, 0);
            assert!(distance > 0.56);
        }
        other => panic!("expected Unreachable, got {other:?}"),
    }
    assert!(err.to_string().contains("chain 1"));
}

#[test]
fn non_finite_inputs_are_refused() {
    let model = Model::dual_v();
    let mut data = Data::new();
    let nan = Pose::new(f64::NAN, 0.0, 0.0);
    assert!(matches!(
        data.update(&model, &nan, &Pose::zeros()),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        data.update(&model, &Pose::zeros(), &nan),
        Err(Error::NonFinite { .. })
    ));
    assert!(inverse_kinematics(&model, &nan).is_err());
    let q = Joints::new(0.6, f64::INFINITY, -2.4, -0.6);
    assert!(matches!(
        forward_kinematics(&model, &q, &Pose::zeros(), &FkOptions::default()),
        Err(Error::NonFinite { .. })
    ));
}

#[test]
fn inconsistent_encoders_are_reported_with_the_residual() {
    let model = Model::dual_v();
    let mut q = inverse_kinematics(&model, &Pose::new(0.01, 0.02, 0.05)).unwrap();
    q[2] += 0.01; // one encoder off by 10 mrad: ~3 mm at the elbow
    let err = forward_kinematics(&model, &q, &Pose::zeros(), &FkOptions::default()).unwrap_err();
    match err {
        Error::InconsistentMeasurement { residual, limit } => {
            assert!(residual > 1e-4 && residual > limit, "residual {residual}");
        }
        other => panic!("expected InconsistentMeasurement, got {other:?}"),
    }
    // With a looser limit the same reading is accepted and the residual reported.
    let loose = FkOptions {
        residual_limit: 1e-2,
        ..FkOptions::default()
    };
    let fk = forward_kinematics(&model, &q, &Pose::zeros(), &loose).unwrap();
    assert!(fk.residual > 1e-4);
}

#[test]
fn forward_kinematics_converges_quadratically_from_a_warm_start() {
    let model = Model::dual_v();
    let x = Pose::new(0.03, -0.02, 0.1);
    let q = inverse_kinematics(&model, &x).unwrap();
    let fk = forward_kinematics(
        &model,
        &q,
        &(x + Pose::new(1e-4, -1e-4, 1e-4)),
        &FkOptions::default(),
    )
    .unwrap();
    assert!(fk.iterations <= 4, "{} iterations", fk.iterations);
    let cold = forward_kinematics(&model, &q, &Pose::zeros(), &FkOptions::default()).unwrap();
    assert!((cold.pose - x).amax() < 1e-12);
}

#[test]
fn iteration_cap_is_reported() {
    let model = Model::dual_v();
    let q = inverse_kinematics(&model, &Pose::new(0.05, 0.05, 0.2)).unwrap();
    let capped = FkOptions {
        max_iterations: 1,
        ..FkOptions::default()
    };
    assert!(matches!(
        forward_kinematics(&model, &q, &Pose::zeros(), &capped),
        Err(Error::ForwardKinematicsDiverged { iterations: 1, .. })
    ));
}

/// Angles that describe a real assembly, but with chain 1 through its other elbow: FK finds
/// the pose (zero residual) and must refuse it as out of the working mode.
#[test]
fn assembly_in_the_other_working_mode_is_refused() {
    let model = Model::dual_v();
    let x = Pose::new(0.02, 0.01, 0.0);
    let mut flipped = model.clone();
    flipped.chains[0].elbow = match model.chains[0].elbow {
        dualv_model::Elbow::Positive => dualv_model::Elbow::Negative,
        dualv_model::Elbow::Negative => dualv_model::Elbow::Positive,
    };
    let q = inverse_kinematics(&flipped, &x).unwrap();
    // The flipped robot's FK accepts it, the real one's refuses it, naming chain 1.
    let ok = forward_kinematics(&flipped, &q, &x, &FkOptions::default()).unwrap();
    assert!((ok.pose - x).amax() < 1e-12);
    let err = forward_kinematics(&model, &q, &x, &FkOptions::default()).unwrap_err();
    assert_eq!(err, Error::WrongWorkingMode { chain: 0 });
    assert!(err.to_string().contains("chain 1"));
}

/// update_motion is update without the angles: every other field agrees bit for bit.
#[test]
fn update_motion_matches_update_but_for_the_angles() {
    let model = Model::dual_v();
    let (x, xdot) = (Pose::new(0.03, -0.01, 0.1), Pose::new(0.2, 0.4, -1.0));
    let mut full = Data::new();
    full.update(&model, &x, &xdot).unwrap();
    let mut motion = Data::new();
    motion
        .update(&model, &Pose::zeros(), &Pose::zeros())
        .unwrap();
    let stale_q = motion.q;
    motion.update_motion(&model, &x, &xdot).unwrap();
    assert_eq!(motion.q, stale_q);
    assert_eq!(
        (motion.jm, motion.qdot, motion.jmdot_xdot),
        (full.jm, full.qdot, full.jmdot_xdot)
    );
    for (a, b) in motion.chains.iter().zip(full.chains.iter()) {
        assert_eq!(
            (a.coupler_dir, a.jphi, a.phiddot_bias),
            (b.coupler_dir, b.jphi, b.phiddot_bias)
        );
    }
}

/// RMS over the chains of |P_i(X) - B_i(q_i)| - L2_i, the coupler-length errors at pose `x`
/// for the crank angles `q`, from the model's points (independently of the solver).
fn coupler_length_rms(model: &Model, q: &Joints, x: &Pose) -> f64 {
    let sum: f64 = model
        .chains
        .iter()
        .zip(q.iter())
        .map(|(chain, &qi)| {
            let (tip, elbow) = common::tip_and_elbow(chain, x, qi);
            let error = (tip[0] - elbow[0]).hypot(tip[1] - elbow[1]) - chain.coupler.length;
            error * error
        })
        .sum();
    (sum / 4.0).sqrt()
}

/// Issue 15 (the residual's `/ NUM_CHAINS` as `*` or `%`, and the linearised residual's
/// `g - J step` as `+`, survived): the reported residual is the RMS coupler-length error at
/// the returned pose, recomputed here, on inconsistent encoders (a least-squares residual
/// of ~1e-4 m) and on consistent ones (zero, to rounding).
#[test]
fn issue_15_the_residual_is_the_rms_coupler_length_error_at_the_pose() {
    let model = Model::dual_v();
    let loose = FkOptions {
        residual_limit: 1e-2,
        ..FkOptions::default()
    };
    for x in [Pose::new(0.01, 0.02, 0.05), Pose::new(-0.03, 0.01, -0.12)] {
        let mut q = inverse_kinematics(&model, &x).unwrap();
        let consistent = forward_kinematics(&model, &q, &Pose::zeros(), &loose).unwrap();
        let at_pose = coupler_length_rms(&model, &q, &consistent.pose);
        assert!(
            consistent.residual < 1e-15 && at_pose < 1e-15,
            "consistent: {} reported, {at_pose} at the pose",
            consistent.residual
        );
        q[1] -= 0.004;
        let fk = forward_kinematics(&model, &q, &Pose::zeros(), &loose).unwrap();
        let expected = coupler_length_rms(&model, &q, &fk.pose);
        assert!(expected > 1e-5, "{expected}");
        assert!(
            ((fk.residual - expected) / expected).abs() < 1e-6,
            "{} reported, {expected} recomputed",
            fk.residual
        );
    }
}

/// Issue 15 (`residual > limit` -> `>=` survived): the limit is the largest residual
/// accepted. A reading whose residual is exactly the limit passes; a limit one ulp lower
/// refuses it.
#[test]
fn issue_15_a_residual_equal_to_the_limit_is_accepted() {
    let model = Model::dual_v();
    let mut q = inverse_kinematics(&model, &Pose::new(0.02, -0.01, 0.08)).unwrap();
    q[3] += 0.002;
    let loose = FkOptions {
        residual_limit: 1e-2,
        ..FkOptions::default()
    };
    let residual = forward_kinematics(&model, &q, &Pose::zeros(), &loose)
        .unwrap()
        .residual;
    let at_limit = FkOptions {
        residual_limit: residual,
        ..loose
    };
    let fk = forward_kinematics(&model, &q, &Pose::zeros(), &at_limit).unwrap();
    assert_eq!(fk.residual, residual);
    let below = FkOptions {
        residual_limit: f64::from_bits(residual.to_bits() - 1),
        ..loose
    };
    assert!(matches!(
        forward_kinematics(&model, &q, &Pose::zeros(), &below),
        Err(Error::InconsistentMeasurement { .. })
    ));
}

/// Issue 15 (`transmission.abs() < SERIAL_SINGULARITY` -> `==` survived: no test reached a
/// serial singularity in FK or in `Data::update`): encoders that put chain 1 fully
/// stretched (crank and coupler in line) describe a real assembly, which FK solves and must
/// refuse, naming the chain.
#[test]
fn issue_15_a_stretched_chain_is_refused_as_a_serial_singularity() {
    let model = Model::dual_v();
    let chain = &model.chains[0];
    let reach = chain.crank.length + chain.coupler.length;
    // Move the plate from home along base -> tip of chain 1 until the tip is at full reach.
    let home = model.home_pose();
    let tip = [home[0] + chain.attachment[0], home[1] + chain.attachment[1]];
    let d = [tip[0] - chain.base[0], tip[1] - chain.base[1]];
    let distance = d[0].hypot(d[1]);
    let e = [d[0] / distance, d[1] / distance];
    let x = Pose::new(
        home[0] + (reach - distance) * e[0],
        home[1] + (reach - distance) * e[1],
        0.0,
    );
    // The angles from position IK, which solves the stretched chain (only the workspace
    // update, which needs Jm, refuses it: below).
    let q = inverse_kinematics(&model, &x).unwrap();
    let err = forward_kinematics(&model, &q, &x, &FkOptions::default()).unwrap_err();
    match err {
        Error::SerialSingularity {
            chain,
            transmission,
        } => {
            assert_eq!(chain, 0);
            assert!(transmission < 1e-6, "{transmission}");
        }
        other => panic!("expected SerialSingularity, got {other:?}"),
    }
    // Issue 15 (the workspace update's guard `< SERIAL_SINGULARITY` -> `==` survived): the
    // update refuses the same pose, pulled in by 1e-14 m so that the chain is reachable
    // with a transmission that is small but not zero, as serially singular.
    let inside = Pose::new(x[0] - 1e-14 * e[0], x[1] - 1e-14 * e[1], 0.0);
    match Data::new().update(&model, &inside, &Pose::zeros()) {
        Err(Error::SerialSingularity {
            chain,
            transmission,
        }) => {
            assert_eq!(chain, 0);
            assert!(transmission > 0.0 && transmission < 1e-6, "{transmission}");
        }
        other => panic!("expected SerialSingularity, got {other:?}"),
    }
}

/// Issue 15: a non-finite input's message names which input it was, each by its own
/// symbol, so that a sensor NaN and a bad torque read differently.
#[test]
fn issue_15_a_non_finite_input_is_named_by_its_symbol() {
    use dualv_model::Input;
    let symbols = [
        "pose X",
        "rate Xdot",
        "angles q",
        "guess",
        "torque tau",
        "Xddot",
        "step",
    ];
    for (input, symbol) in Input::ALL.iter().zip(symbols) {
        let message = Error::NonFinite { what: *input }.to_string();
        assert!(message.contains(symbol), "{input:?}: {message}");
        assert!(
            message.ends_with("is not finite (NaN or infinite)"),
            "{message}"
        );
    }
}
