//! The plant's model-level tests: its XML, its physics, its refusals.

use std::path::Path;

use dualv_fmi2::conformance::{check_generated_file, compare, start_value_problems};
use dualv_fmi2::logging::Logger;
use dualv_fmi2::{xml, Environment, Experiment, Log, Model as FmiModel, ModelFailure};
use dualv_model::simulation::{integrate, rk4_step, substeps, PlantState};
use dualv_model::{dynamics, inverse_kinematics, Data, Joints, Pose};

use crate::parameters::Parameter;
use crate::plant::Plant;
use crate::variables::{vr, INFO};

/// The initial pose's parameters, X0[1..3].
const X0: [Parameter; 3] = [Parameter::x0_x, Parameter::x0_y, Parameter::x0_theta];

fn env() -> Environment {
    Environment {
        instance_name: "test".into(),
        resource_dir: None,
    }
}

fn quiet() -> Logger {
    Logger::new(None, core::ptr::null_mut(), "test", false)
}

fn initialized(x0: [f64; 3]) -> Plant {
    let mut p = Plant::new(&env()).unwrap();
    for (i, v) in x0.iter().enumerate() {
        p.set_real(X0[i].vr(), *v).unwrap();
    }
    let logger = quiet();
    p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap();
    p
}

fn step(p: &mut Plant, t: f64, h: f64) -> Result<(), ModelFailure> {
    let logger = quiet();
    p.do_step(t, h, &mut Log::new(&logger))
}

fn set_tau(p: &mut Plant, tau: [f64; 4]) {
    for (i, t) in tau.iter().enumerate() {
        p.set_real(vr::TAU[i], *t).unwrap();
    }
}

fn energy(p: &Plant) -> f64 {
    dynamics::kinetic_energy(p.mechanism(), p.data())
}

#[test]
fn committed_xml_and_documentation_match_the_variable_table() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let generated = xml::model_description(&INFO);
    if let Some(p) = check_generated_file(&dir.join("modelDescription.xml"), &generated) {
        panic!("{p}");
    }
    if let Some(p) = check_generated_file(
        &dir.join("documentation/index.html"),
        &xml::documentation(&INFO),
    ) {
        panic!("{p}");
    }
    let committed = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
    let problems = compare(&INFO, &committed);
    assert!(problems.is_empty(), "{problems:#?}");
    assert!(start_value_problems::<Plant>(&env()).is_empty());
    // The value-reference constants name the variables they claim to.
    for (i, r) in vr::Q.iter().enumerate() {
        assert_eq!(INFO.variable(*r).unwrap().name, format!("q[{}]", i + 1));
    }
    for (i, r) in vr::TAU.iter().enumerate() {
        assert_eq!(INFO.variable(*r).unwrap().name, format!("tau[{}]", i + 1));
    }
    for (i, r) in vr::XDOT.iter().enumerate() {
        assert_eq!(INFO.variable(*r).unwrap().name, format!("Xdot[{}]", i + 1));
    }
}

#[test]
fn outputs_after_initialization_are_the_inverse_kinematics_of_x0() {
    let x0 = [0.02, -0.01, 0.05];
    let mut p = initialized(x0);
    let q = inverse_kinematics(&dualv_model::Model::dual_v(), &Pose::from(x0)).unwrap();
    for i in 0..4 {
        // Data::update and inverse_kinematics take different routes to the same angle.
        assert!((p.get_real(vr::Q[i]).unwrap() - q[i]).abs() < 1e-14);
        assert_eq!(p.get_real(vr::QDOT[i]).unwrap(), 0.0);
    }
    for (r, x) in vr::X.iter().zip(x0) {
        assert_eq!(p.get_real(*r).unwrap(), x);
    }
}

#[test]
fn energy_is_conserved_without_torque_and_friction() {
    let mut p = initialized([0.0, 0.0, 0.0]);
    // A push, then free motion.
    set_tau(&mut p, [3.0, -1.0, 2.0, 0.5]);
    let h = 1e-4;
    let mut t = 0.0;
    for _ in 0..200 {
        step(&mut p, t, h).unwrap();
        t += h;
    }
    set_tau(&mut p, [0.0; 4]);
    let e0 = energy(&p);
    assert!(e0 > 1e-4, "the push must move the plate: {e0}");
    for _ in 0..3000 {
        step(&mut p, t, h).unwrap();
        t += h;
    }
    let drift = (energy(&p) - e0).abs() / e0;
    assert!(drift < 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn work_of_the_torques_equals_the_kinetic_energy_gained() {
    let mut p = initialized([0.01, 0.02, 0.0]);
    set_tau(&mut p, [1.5, -0.5, 0.8, -1.2]);
    let tau = dualv_model::Joints::new(1.5, -0.5, 0.8, -1.2);
    let h = 1e-4;
    let mut work = 0.0;
    let mut power_prev = tau.dot(&p.data().qdot);
    for n in 0..2000 {
        step(&mut p, n as f64 * h, h).unwrap();
        let power = tau.dot(&p.data().qdot);
        work += 0.5 * (power + power_prev) * h;
        power_prev = power;
    }
    let gained = energy(&p);
    let rel = (work - gained).abs() / gained;
    assert!(
        gained > 1e-3 && rel < 1e-5,
        "work {work} vs energy {gained} ({rel:e})"
    );
}

#[test]
fn viscous_friction_dissipates() {
    let mut p = Plant::new(&env()).unwrap();
    p.set_real(Parameter::viscous_friction.vr(), 0.5).unwrap();
    let logger = quiet();
    p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap();
    set_tau(&mut p, [2.0, 2.0, -2.0, -2.0]);
    for n in 0..200 {
        step(&mut p, n as f64 * 1e-4, 1e-4).unwrap();
    }
    set_tau(&mut p, [0.0; 4]);
    let mut last = energy(&p);
    for n in 200..1200 {
        step(&mut p, n as f64 * 1e-4, 1e-4).unwrap();
        let e = energy(&p);
        assert!(e <= last + 1e-15, "energy rose from {last} to {e}");
        last = e;
    }
}

#[test]
fn one_big_step_agrees_with_many_small_ones() {
    // ceil(h / max_step) sub-steps: a 10 ms step with max_step 100 us is 100 RK4 steps, the
    // same as 100 calls of 100 us up to rounding.
    let mut a = initialized([0.0; 3]);
    let mut b = initialized([0.0; 3]);
    set_tau(&mut a, [2.0, 0.0, -1.0, 0.5]);
    set_tau(&mut b, [2.0, 0.0, -1.0, 0.5]);
    step(&mut a, 0.0, 1e-2).unwrap();
    for n in 0..100 {
        step(&mut b, n as f64 * 1e-4, 1e-4).unwrap();
    }
    for i in 0..3 {
        let (xa, xb) = (a.get_real(vr::X[i]).unwrap(), b.get_real(vr::X[i]).unwrap());
        assert!((xa - xb).abs() < 1e-12, "{xa} vs {xb}");
    }
    assert_eq!(substeps(1e-4, 1e-4), 1);
    assert_eq!(substeps(1e-2, 1e-4), 100);
    assert_eq!(substeps(1.5e-4, 1e-4), 2);
    assert_eq!(substeps(1e-5, 1e-4), 1);
}

/// Issue 6 (co-simulation speed): a master's step h_n = t_(n+1) - t_n on the grid
/// t_n = n h is h only up to an ulp of t; on the reference experiment a fifth of the steps
/// came out above max_step by more than the old slack and were split in two sub-steps.
#[test]
fn regression_issue_6_grid_steps_take_one_substep() {
    let h = 1e-4;
    for n in (0..10_000_000u64).step_by(997) {
        let (t0, t1) = (n as f64 * h, (n + 1) as f64 * h);
        assert_eq!(substeps(t1 - t0, h), 1, "t = {t0} s, step {:e}", t1 - t0);
    }
}

/// The FMU is the simulated robot of the Rust closed-loop tests: its steps reproduce
/// `dualv_model::simulation::integrate` bit for bit (3 sub-steps of 100 us per 300 us step,
/// torques changing every step).
#[test]
fn steps_are_the_shared_integrator_bit_for_bit() {
    let x0 = [0.01, -0.02, 0.05];
    let mut plant = initialized(x0);
    let model = plant.mechanism().clone();
    let mut state = PlantState::at_rest(Pose::from(x0));
    let mut data = Data::new();
    let h = 3e-4;
    for n in 0..200 {
        let s = (n as f64 * 0.05).sin();
        let tau = [2.0 * s, -1.0, 0.5 * s, 1.5];
        set_tau(&mut plant, tau);
        step(&mut plant, n as f64 * h, h).unwrap();
        let steps = integrate(&model, &mut data, &mut state, &Joints::from(tau), h, 1e-4).unwrap();
        assert_eq!(steps, 3);
        for i in 0..3 {
            assert_eq!(
                plant.get_real(vr::X[i]).unwrap().to_bits(),
                state.pose[i].to_bits()
            );
            assert_eq!(
                plant.get_real(vr::XDOT[i]).unwrap().to_bits(),
                state.rate[i].to_bits()
            );
        }
        for j in 0..4 {
            assert_eq!(
                plant.get_real(vr::Q[j]).unwrap().to_bits(),
                data.q[j].to_bits()
            );
        }
    }
    assert!(
        state.rate.norm() > 1e-3,
        "the plate moved: {:?}",
        state.rate
    );
}

/// Issue 6 (co-simulation speed): the step's first RK4 stage reuses the kinematics of the
/// end of the previous step. A swap of the two workspaces left a stale one in place, so the
/// reuse happened only at rest and every moving step paid one more kinematics update.
#[test]
fn regression_issue_6_first_stage_is_reused_while_the_plate_moves() {
    let mut plant = initialized([0.0, 0.0, 0.0]);
    let h = 1e-4;
    for n in 0..100 {
        set_tau(&mut plant, [3.0, -2.0, 1.0, 0.5]);
        step(&mut plant, n as f64 * h, h).unwrap();
        let pose = Pose::from([0, 1, 2].map(|i| plant.get_real(vr::X[i]).unwrap()));
        let rate = Pose::from([0, 1, 2].map(|i| plant.get_real(vr::XDOT[i]).unwrap()));
        assert!(
            plant.integrator_workspace().holds(&pose, &rate),
            "step {n}: the workspace does not hold the state the next step starts from"
        );
    }
    let rate = Pose::from([0, 1, 2].map(|i| plant.get_real(vr::XDOT[i]).unwrap()));
    assert!(rate.norm() > 1e-3, "the plate moved: {rate:?}");
}

#[test]
fn leaving_the_workspace_is_discarded_and_leaves_the_state_unchanged() {
    let mut p = initialized([0.0; 3]);
    // Drive the plate hard along +x until a chain runs out of reach or into a singularity.
    set_tau(&mut p, [-60.0, -60.0, 60.0, 60.0]);
    let h = 1e-3;
    let mut t = 0.0;
    let failure = loop {
        let before = p.get_real(vr::X[0]).unwrap();
        match step(&mut p, t, h) {
            Ok(()) => t += h,
            Err(f) => {
                assert_eq!(p.get_real(vr::X[0]).unwrap(), before);
                break f;
            }
        }
        assert!(t < 2.0, "never left the workspace");
    };
    match failure {
        ModelFailure::Discard { message, terminate } => {
            assert!(terminate);
            assert!(
                message.contains("singularity") || message.contains("out of reach"),
                "{message}"
            );
        }
        other => panic!("expected a discard, got {other:?}"),
    }
}

#[test]
fn refuses_non_finite_torques_and_bad_parameters() {
    let mut p = initialized([0.0; 3]);
    let e = p.set_real(vr::TAU[1], f64::NAN).unwrap_err();
    assert_eq!(
        e.message(),
        "tau[2]: expected a finite torque but was NaN N m"
    );
    let e = p.set_real(vr::TAU[0], f64::INFINITY).unwrap_err();
    assert!(e.message().contains("inf"));

    let logger = quiet();
    let mut q = Plant::new(&env()).unwrap();
    q.set_real(Parameter::x0_x.vr(), 0.5).unwrap();
    let e = q
        .exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap_err();
    assert!(
        e.message().starts_with("X0 is not a usable initial pose"),
        "{}",
        e.message()
    );

    let mut q = Plant::new(&env()).unwrap();
    q.set_real(Parameter::max_step.vr(), 0.0).unwrap();
    let e = q
        .exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap_err();
    assert!(
        e.message()
            .starts_with("max_step: expected a finite step of at least"),
        "{}",
        e.message()
    );

    let mut q = Plant::new(&env()).unwrap();
    q.set_real(Parameter::viscous_friction.vr(), -1.0).unwrap();
    let e = q
        .exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap_err();
    assert!(e.message().contains("viscous_friction"), "{}", e.message());

    let mut q = Plant::new(&env()).unwrap();
    q.set_string(Parameter::parameter_file.vr(), "/nonexistent/dualv.toml")
        .unwrap();
    let e = q
        .exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap_err();
    assert!(
        e.message().contains("/nonexistent/dualv.toml"),
        "{}",
        e.message()
    );
}

#[test]
fn variable_table_is_in_value_reference_order() {
    assert_eq!(
        crate::variables::INFO.table_problems(),
        Vec::<String>::new()
    );
}

/// Issue 12 item 2: at initialization the plant's outputs depend on its parameters only,
/// not on the torques: no algebraic loop with the controller, whose tau depends on q.
#[test]
fn issue_12_initial_unknowns_depend_on_the_parameters_only() {
    use dualv_fmi2::Causality;
    for v in INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        let deps = v.initial_depends_on.value_references(&INFO).unwrap();
        assert!(deps.iter().all(|d| !vr::TAU.contains(d)), "{}", v.name);
        assert!(
            deps.contains(&Parameter::x0_x.vr()) && deps.contains(&Parameter::parameter_file.vr()),
            "{}",
            v.name
        );
    }
}

/// Issue 12 item 14: a max_step of 1e-20 s is refused with the documented minimum, also
/// when it comes back through a serialized FMU state; a step that needs more sub-steps than
/// the bound returns an error before it integrates.
#[test]
fn issue_12_sub_step_counts_are_bounded() {
    let logger = quiet();
    let mut p = Plant::new(&env()).unwrap();
    p.set_real(Parameter::max_step.vr(), 1e-20).unwrap();
    let e = p
        .exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap_err();
    assert!(e.message().contains("at least 1e-7 s"), "{}", e.message());

    // A built plant's state, with max_step changed in the serialized bytes.
    let good = initialized([0.0, 0.0, 0.0]);
    let mut w = dualv_fmi2::StateWriter::new();
    good.write_state(&mut w);
    let bytes = w.into_bytes();
    let at = bytes
        .windows(8)
        .position(|b| b == 1e-4f64.to_le_bytes())
        .expect("max_step in the state");
    let mut bad = bytes.clone();
    bad[at..at + 8].copy_from_slice(&1e-20f64.to_le_bytes());
    let mut restored = good.clone();
    assert!(restored
        .read_state(&mut dualv_fmi2::StateReader::new(&bad))
        .is_err());
    let mut restored = good.clone();
    restored
        .read_state(&mut dualv_fmi2::StateReader::new(&bytes))
        .unwrap();

    let mut p = initialized([0.0, 0.0, 0.0]);
    let e = step(&mut p, 0.0, 1e4).unwrap_err();
    assert!(
        e.message().contains("at most 10000000 RK4 sub-steps"),
        "{}",
        e.message()
    );
    step(&mut p, 0.0, 1e-4).unwrap();
}

/// Issue 13 item 2: the plant's parameter rows cover its variable table exactly, and the
/// defaults are the table's start values.
#[test]
fn issue_13_parameter_rows_match_the_variable_table() {
    for v in INFO.variables {
        if v.causality == dualv_fmi2::Causality::Parameter {
            let p = Parameter::decode(v.vr);
            assert!(
                p.is_some_and(|p| p.variable() == *v),
                "{} ({})",
                v.name,
                v.vr
            );
        }
    }
    assert_eq!(Parameter::ALL.len(), Parameter::VARIABLES.len());
    let p = crate::parameters::Parameters::defaults();
    assert_eq!(
        (p.max_step, p.singularity_margin, p.coulomb_smoothing),
        (1e-4, 0.02, 1e-3)
    );
}

/// Issue 13 (FMI overhead): the integrator works in the outputs' own workspace (no copy of
/// it per step), so a discarded step must put the kinematics at its start back: the angles
/// and rates read after it are those before it, and the next step's first stage reuses them.
#[test]
fn regression_issue_13_a_discarded_step_puts_the_kinematics_back() {
    let mut p = initialized([0.0; 3]);
    set_tau(&mut p, [-60.0, -60.0, 60.0, 60.0]);
    let h = 1e-3;
    let mut t = 0.0;
    let outputs = |p: &mut Plant| -> Vec<f64> {
        vr::Q
            .iter()
            .chain(&vr::QDOT)
            .map(|r| p.get_real(*r).unwrap())
            .collect()
    };
    loop {
        let before = outputs(&mut p);
        if step(&mut p, t, h).is_err() {
            assert_eq!(outputs(&mut p), before);
            let pose = Pose::from([0, 1, 2].map(|i| p.get_real(vr::X[i]).unwrap()));
            let rate = Pose::from([0, 1, 2].map(|i| p.get_real(vr::XDOT[i]).unwrap()));
            assert!(p.integrator_workspace().holds(&pose, &rate));
            break;
        }
        t += h;
        assert!(t < 2.0, "never left the workspace");
    }
}

/// Issue 13: the glue remembers a Real batch it found valid, with the states it may be set
/// in; the same batch set in a state where it may not be (a fixed parameter after
/// initialization) is still refused, with the usual message, and a batch that differs in
/// one reference is checked again.
#[test]
fn issue_13_remembered_batches_are_still_refused_where_they_must_be() {
    use dualv_fmi2::instance::Instance;
    use dualv_fmi2::CallError;
    let mut inst = Instance::<Plant>::new(env(), quiet()).unwrap();
    let fixed = [vr::TAU[0], Parameter::viscous_friction.vr()];
    let friction = Plant::new(&env()).unwrap().get_real(fixed[1]).unwrap();
    for _ in 0..2 {
        inst.set_real(&fixed, &[0.0, friction]).unwrap();
    }
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let refused = inst.set_real(&fixed, &[0.0, friction]).unwrap_err();
    assert!(
        matches!(refused, CallError::NotSettable { .. }),
        "{refused}"
    );
    inst.set_real(&vr::TAU, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    inst.set_real(&vr::TAU, &[1.0, 2.0, 3.0, 4.0]).unwrap();
    let unknown = [vr::TAU[0], vr::TAU[1], vr::TAU[2], 9999];
    let refused = inst.set_real(&unknown, &[1.0; 4]).unwrap_err();
    assert!(
        matches!(refused, CallError::UnknownValueReference { vr: 9999, .. }),
        "{refused}"
    );
    let mut q = [0.0; 4];
    inst.get_real(&vr::Q, &mut q).unwrap();
    inst.get_real(&vr::Q, &mut q).unwrap();
    let wrong = [vr::Q[0], vr::Q[1], vr::Q[2], 9999];
    assert!(inst.get_real(&wrong, &mut q).is_err());
}

/// A relative parameter_file is read from the FMU's resources folder (where a packed FMU
/// carries its robot), an absolute one as it is: the q of the same X0 then comes from the
/// file's geometry (base A_1 moved by 2 mm), not from the built-in Dual-V's.
#[test]
fn issue_15_a_relative_parameter_file_is_read_from_the_resources_folder() {
    use dualv_formats::ModelFiles;
    let dir = std::env::temp_dir().join(format!("dualv-plant-res-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut moved = dualv_model::Model::dual_v();
    moved.chains[0].base[0] += 0.002;
    std::fs::write(dir.join("moved.toml"), moved.to_toml_string()).unwrap();
    let logger = quiet();
    let q1_with = |resource_dir: Option<std::path::PathBuf>, file: &str| {
        let env = Environment {
            instance_name: "test".into(),
            resource_dir,
        };
        let mut p = Plant::new(&env).unwrap();
        p.set_string(Parameter::parameter_file.vr(), file).unwrap();
        p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
            .map(|()| (p.get_real(vr::Q[0]).unwrap(), p.mechanism().chains[0].base))
            .map_err(|e| e.message().to_string())
    };
    let from_resources = q1_with(Some(dir.clone()), "moved.toml").unwrap();
    let absolute = dir.join("moved.toml");
    let as_given = q1_with(None, absolute.to_str().unwrap()).unwrap();
    let built_in = initialized([0.0; 3]).get_real(vr::Q[0]).unwrap();
    assert_eq!(from_resources, as_given);
    assert_eq!(from_resources.1, moved.chains[0].base);
    let q1 = from_resources.0;
    assert!((q1 - built_in).abs() > 1e-4, "{q1} vs {built_in}");
    // Without a resources folder, the relative name is not found, and the error names it.
    let missing = q1_with(None, "moved.toml").unwrap_err();
    assert!(missing.contains("moved.toml"), "{missing}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// singularity_margin bounds |sin(phi - q)| of every chain from below, inclusive: at X0, a
/// margin at the smallest transmission is accepted, one just above it is refused with the
/// chain that has it named.
#[test]
fn issue_15_the_singularity_margin_is_checked_at_x0_chain_by_chain() {
    let x0 = Pose::new(0.03, -0.02, 0.05);
    let mut data = Data::new();
    data.update(&dualv_model::Model::dual_v(), &x0, &Pose::zeros())
        .unwrap();
    let transmissions = data.chains.iter().map(|c| c.transmission.abs());
    let (weakest, t_min) = transmissions
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let logger = quiet();
    let init = |margin: f64| {
        let mut p = Plant::new(&env()).unwrap();
        for (i, v) in x0.iter().enumerate() {
            p.set_real(X0[i].vr(), *v).unwrap();
        }
        p.set_real(Parameter::singularity_margin.vr(), margin)
            .unwrap();
        p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
            .map_err(|e| e.message().to_string())
    };
    assert_eq!(init(t_min), Ok(()));
    let refused = init(t_min * (1.0 + 1e-12)).unwrap_err();
    let chain = format!("chain {} is near a serial singularity", weakest + 1);
    assert!(refused.contains(&chain), "{refused}");
}

/// The plant driven out of its workspace with `margin`, in steps of 1 ms of ten RK4
/// sub-steps from t = 0.25 s: the failure of the step that fails, the time that step
/// started, and the state before it (the plant keeps it).
fn drive_out(margin: f64) -> (ModelFailure, f64, PlantState, Plant) {
    let logger = quiet();
    let mut p = Plant::new(&env()).unwrap();
    p.set_real(Parameter::max_step.vr(), 1e-4).unwrap();
    p.set_real(Parameter::singularity_margin.vr(), margin)
        .unwrap();
    p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap();
    set_tau(&mut p, [-60.0, -60.0, 60.0, 60.0]);
    let (h, mut t) = (1e-3, 0.25);
    loop {
        let read = |p: &mut Plant, refs: [u32; 3]| refs.map(|r| p.get_real(r).unwrap());
        let state = PlantState {
            pose: Pose::from(read(&mut p, vr::X)),
            rate: Pose::from(read(&mut p, vr::XDOT)),
        };
        if let Err(failure) = step(&mut p, t, h) {
            return (failure, t, state, p);
        }
        t += h;
        assert!(t < 2.25, "never left the workspace");
    }
}

/// A step that fails says when: a sub-step that fails at its start time t + k dt, and a
/// step whose end comes within the singularity margin at its end t + h; the first is found
/// here by taking the same RK4 sub-steps from the state before the step.
#[test]
fn issue_15_a_failed_step_names_the_time_of_the_failure() {
    let (failure, t, state, p) = drive_out(0.0);
    let mut data = Data::new();
    let mut s = state;
    let tau = Joints::from([-60.0, -60.0, 60.0, 60.0]);
    let k = (0..10)
        .find(
            |_| match rk4_step(p.mechanism(), &mut data, &s, &tau, 1e-4) {
                Ok(next) => {
                    s = next;
                    false
                }
                Err(_) => true,
            },
        )
        .expect("a sub-step fails");
    assert!(
        k > 0,
        "the first sub-step failed: the test cannot tell t from t + k dt"
    );
    let ModelFailure::Discard { message, .. } = failure else {
        panic!("expected a discard, got {failure:?}");
    };
    let expected = format!("at t = {:?} s:", t + k as f64 * 1e-4);
    assert!(
        message.starts_with(&expected),
        "{message} (expected {expected})"
    );

    let (failure, t, _, _) = drive_out(0.6);
    let ModelFailure::Discard { message, .. } = failure else {
        panic!("expected a discard, got {failure:?}");
    };
    let expected = format!("at t = {:?} s: chain", t + 1e-3);
    assert!(
        message.starts_with(&expected),
        "{message} (expected {expected})"
    );
}

/// A torque so large that the accelerations overflow is an error (the run cannot go on),
/// not a discard that a master could retry with a smaller step.
#[test]
fn issue_15_a_diverging_integration_is_an_error_not_a_discard() {
    let mut p = initialized([0.0; 3]);
    set_tau(&mut p, [f64::MAX, -f64::MAX, f64::MAX, -f64::MAX]);
    match step(&mut p, 0.0, 1e-4) {
        Err(ModelFailure::Error(message)) => {
            assert!(message.contains("the integration diverged"), "{message}")
        }
        other => panic!("expected an error, got {other:?}"),
    }
}

/// The plant has no Integer or Boolean variable: the glue's default answers refuse each
/// reference by name (the glue checks references first, so only a glue bug reaches them).
/// Its one String reads back as it was set.
#[test]
fn issue_15_the_plant_answers_no_integer_or_boolean_and_its_one_string() {
    let mut p = initialized([0.0; 3]);
    let message = |e: ModelFailure| e.message().to_string();
    let expected = |kind: &str| format!("no {kind} with value reference 7");
    assert_eq!(p.get_integer(7).map_err(message), Err(expected("Integer")));
    assert_eq!(
        p.set_integer(7, 1).map_err(message),
        Err(expected("Integer"))
    );
    assert_eq!(p.get_boolean(7).map_err(message), Err(expected("Boolean")));
    assert_eq!(
        p.set_boolean(7, true).map_err(message),
        Err(expected("Boolean"))
    );
    // Its one String, parameter_file, reads back as it was set.
    let mut q = Plant::new(&env()).unwrap();
    let file = Parameter::parameter_file.vr();
    q.set_string(file, "robots/left.toml").unwrap();
    assert_eq!(
        q.get_string(file).map_err(message),
        Ok("robots/left.toml".into())
    );
    assert_eq!(q.get_string(7).map_err(message), Err(expected("String")));
}

/// A step may hold up to MAX_SUBSTEPS_PER_STEP sub-steps, that many included: one more is
/// refused before integrating, with the count; exactly that many is integrated (here it
/// diverges at once under an overflowing torque, so the test stays short).
#[test]
fn issue_15_a_step_of_exactly_the_most_sub_steps_is_integrated() {
    use crate::variables::MAX_SUBSTEPS_PER_STEP as MOST;
    let max_step = 1e-7;
    let step_of = |n: f64| n * max_step / (1.0 - dualv_model::tolerances::SUBSTEP_SLACK);
    let (most, one_more) = (step_of(MOST as f64 - 0.5), step_of(MOST as f64 + 0.5));
    assert_eq!(substeps(most, max_step), MOST);
    assert_eq!(substeps(one_more, max_step), MOST + 1);
    let logger = quiet();
    let failure = |h: f64| {
        let mut p = Plant::new(&env()).unwrap();
        p.set_real(Parameter::max_step.vr(), max_step).unwrap();
        p.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
            .unwrap();
        set_tau(&mut p, [f64::MAX, -f64::MAX, f64::MAX, -f64::MAX]);
        step(&mut p, 0.0, h).unwrap_err().message().to_string()
    };
    assert!(failure(most).contains("the integration diverged"));
    let refused = failure(one_more);
    assert!(
        refused.contains(&format!("expected at most {MOST} RK4 sub-steps")),
        "{refused}"
    );
}

/// Issue 13: planned batches (each reference read through its plan code, the torques
/// written through theirs) give the bits of value-by-value calls, for every output block,
/// while the plate moves (so that no two blocks hold the same numbers).
#[test]
fn issue_13_planned_batches_read_and_write_what_single_calls_do() {
    let outputs = [&vr::Q[..], &vr::QDOT, &vr::X, &vr::XDOT].concat();
    let (out_plan, tau_plan) = (Plant::plan_reals(&outputs), Plant::plan_reals(&vr::TAU));
    let x0 = [0.01, -0.02, 0.05];
    let (mut planned, mut single) = (initialized(x0), initialized(x0));
    for n in 0..100 {
        let s = (n as f64 * 0.05).sin();
        let tau = [2.0 * s, -1.0, 0.5 * s, 1.5];
        planned
            .set_planned_reals(&tau_plan, &vr::TAU, &tau)
            .unwrap();
        set_tau(&mut single, tau);
        for p in [&mut planned, &mut single] {
            step(p, n as f64 * 1e-4, 1e-4).unwrap();
        }
        let mut values = vec![0.0; outputs.len()];
        planned
            .get_planned_reals(&out_plan, &outputs, &mut values)
            .unwrap();
        for (r, v) in outputs.iter().zip(&values) {
            assert_eq!(
                v.to_bits(),
                single.get_real(*r).unwrap().to_bits(),
                "vr {r}, step {n}"
            );
        }
    }
}

/// Issue 15: the usual batches get the plans whose fast paths serve them (the general
/// paths give the same values, so only the kind shows which one a batch takes): outputs
/// of every block, the torques; a batch with anything else has none.
#[test]
fn issue_15_each_usual_batch_gets_its_plan() {
    use crate::plant::plan;
    let kind = |vrs: &[u32]| Plant::plan_reals(vrs).kind;
    assert_eq!(kind(&[&vr::Q[..], &vr::X[..2]].concat()), plan::OUTPUTS);
    assert_eq!(kind(&[vr::QDOT[1], vr::XDOT[2]]), plan::OUTPUTS);
    assert_eq!(kind(&vr::TAU), plan::TORQUES);
    assert_eq!(kind(&[vr::TAU[0], vr::Q[0]]), 0);
    assert_eq!(kind(&[X0[0].vr()]), 0);
}
