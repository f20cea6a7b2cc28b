//! The controller's model-level tests: its XML (here and at the repository root) and its
//! defaults.

use std::path::Path;

use dualv_fmi2::conformance::{check_generated_file, compare, start_value_problems};
use dualv_fmi2::logging::Logger;
use dualv_fmi2::{xml, Causality, Environment, Experiment, Log, Model as FmiModel, VarType};
use dualv_formats::ProgramSpecFiles;

use crate::controller::ControllerFmu;
use crate::enumerations::timing;
use crate::parameters::{Parameter, Parameters};
use crate::variables::{home_q, vr, INFO};

fn env() -> Environment {
    Environment {
        instance_name: "test".into(),
        resource_dir: Some(Path::new(env!("CARGO_MANIFEST_DIR")).join("resources")),
    }
}

#[test]
fn committed_xml_here_and_at_the_root_match_the_variable_table() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let generated = xml::model_description(&INFO);
    for path in [
        dir.join("modelDescription.xml"),
        dir.join("../../modelDescription.xml"),
    ] {
        if let Some(p) = check_generated_file(&path, &generated) {
            panic!("{p}");
        }
        let committed = std::fs::read_to_string(&path).unwrap();
        let problems = compare(&INFO, &committed);
        assert!(problems.is_empty(), "{}: {problems:#?}", path.display());
    }
    if let Some(p) = check_generated_file(
        &dir.join("documentation/index.html"),
        &xml::documentation(&INFO),
    ) {
        panic!("{p}");
    }
    assert!(start_value_problems::<ControllerFmu>(&env()).is_empty());
    for (i, r) in vr::TAU.iter().enumerate() {
        assert_eq!(INFO.variable(*r).unwrap().name, format!("tau[{}]", i + 1));
    }
    for (i, r) in vr::X_EST.iter().enumerate() {
        assert_eq!(INFO.variable(*r).unwrap().name, format!("X_est[{}]", i + 1));
    }
}

#[test]
fn start_values_are_the_libraries_defaults() {
    let model = dualv_model::Model::dual_v();
    let config = dualv_control::ControllerConfig::for_model(&model).unwrap();
    // The gains too are the library's, to the bit (issue 13: defaults derived, not copied).
    let p = Parameters::defaults();
    assert_eq!((p.kp, p.kd), (config.kp[0], config.kd[0]));
    // The table derives the other start values from the library: a new instance holds the
    // library's defaults to the bit (and the committed XML, checked above, the same).
    let mut c = ControllerFmu::new(&env()).unwrap();
    for (p, library) in [
        (Parameter::velocity_cutoff, config.velocity_cutoff),
        (Parameter::torque_limit, config.torque_limit),
        (Parameter::period, config.period),
        (Parameter::max_joint_error, config.max_joint_error),
    ] {
        let fmu = c.get_real(p.vr()).unwrap();
        assert_eq!(
            fmu.to_bits(),
            library.to_bits(),
            "{p:?}: {fmu} against {library}"
        );
    }
    assert_eq!(
        c.get_boolean(Parameter::projection.vr()).unwrap(),
        config.projection
    );
    assert_eq!(config.feedforward, dualv_control::Feedforward::Paper);
    assert_eq!(
        c.get_integer(Parameter::feedforward.vr()).unwrap(),
        crate::enumerations::feedforward::PAPER
    );
    assert_eq!(config.velocity_cutoff, 400.0);
    assert_eq!(config.max_joint_error, 0.1);
    assert_eq!(config.torque_limit, 127.0);
    let q = dualv_model::inverse_kinematics(&model, &model.home_pose()).unwrap();
    for (i, a) in q.iter().enumerate() {
        // The inputs start at home: the model's inverse kinematics, to the bit.
        let start = c.get_real(vr::Q[i]).unwrap();
        assert_eq!(
            a.to_bits(),
            start.to_bits(),
            "q[{}]: {a} against {start}",
            i + 1
        );
    }
    // The shipped reference program is the library's.
    let shipped = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("resources/reference.toml"),
    )
    .unwrap();
    let spec = dualv_trajectory::ProgramSpec::from_toml_str(&shipped).unwrap();
    assert_eq!(spec, dualv_trajectory::ProgramSpec::reference());
}

#[test]
fn variable_table_is_in_value_reference_order() {
    assert_eq!(INFO.table_problems(), Vec::<String>::new());
}

/// The outputs that depend only on time are computed without the tick when a master reads
/// them before it sets q (from the sample the tick then reuses): they must be the very
/// values the evaluated tick reports.
#[test]
fn time_only_outputs_read_before_q_is_set_are_those_of_the_tick() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = ControllerFmu::new(&env()).unwrap();
    c.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .unwrap();
    let time_only: Vec<u32> = vr::Q_D
        .iter()
        .chain(&vr::X_D)
        .chain(&vr::XDOT_D)
        .chain(&vr::XDDOT_D)
        .chain(&[vr::LAMBDA])
        .copied()
        .collect();
    let read = |c: &mut ControllerFmu| -> (Vec<u64>, i32) {
        let values = time_only
            .iter()
            .map(|&r| c.get_real(r).unwrap().to_bits())
            .collect();
        (values, c.get_integer(vr::SEGMENT).unwrap())
    };
    let h = 1e-4;
    // The first rest and 0.3 s into the first move.
    for n in 0..13_000u32 {
        let t = f64::from(n) * h;
        let ticks = c.ticks_computed();
        let before = read(&mut c);
        // Read before q, they cost no tick (it would be undone when q is set).
        assert_eq!(c.ticks_computed(), ticks, "t = {t} s");
        // The measured angles: the desired ones, as a perfect plant would report them.
        for (i, r) in vr::Q.iter().enumerate() {
            c.set_real(*r, f64::from_bits(before.0[i])).unwrap();
        }
        let tau = c.get_real(vr::TAU[0]).unwrap();
        assert!(tau.is_finite());
        assert_eq!(read(&mut c), before, "t = {t} s");
        c.do_step(t, h, &mut Log::new(&logger)).unwrap();
    }
    // The move has started: the check compared moving values too.
    let speed = read(&mut c).0[vr::Q_D.len() + vr::X_D.len()..][..2]
        .iter()
        .map(|b| f64::from_bits(*b).abs())
        .sum::<f64>();
    assert!(speed > 1e-3, "Xdot_d = {speed} m/s");
}

fn initialized(set: impl FnOnce(&mut ControllerFmu)) -> Result<ControllerFmu, String> {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = ControllerFmu::new(&env()).unwrap();
    set(&mut c);
    c.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
        .map(|()| c)
        .map_err(|e| e.message().to_owned())
}

/// Issue 12 item 2: at initialization the outputs depend on the parameters, and only the
/// direct-feedthrough ones on q: no algebraic loop with the plant, whose q depends on its
/// parameters alone.
#[test]
fn issue_12_initial_unknowns_declare_their_true_dependencies() {
    for v in INFO
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Output)
    {
        let deps = v.initial_depends_on.value_references(&INFO).unwrap();
        let on_q = vr::Q.iter().all(|q| deps.contains(q));
        assert_eq!(on_q, v.depends_on == vr::Q, "{}", v.name);
        assert!(
            deps.contains(&Parameter::program.vr()) && deps.contains(&Parameter::kp.vr()),
            "{}",
            v.name
        );
    }
    let xml = xml::model_description(&INFO);
    let initial = &xml[xml.find("<InitialUnknowns>").unwrap()..];
    assert!(!initial.contains("<Unknown index=\"5\"/>"), "{initial}");
}

/// Issue 12 item 3: every declared range is the run-time check's: a value just outside it
/// is refused (at fmi2SetInteger for the codes, at fmi2ExitInitializationMode with the
/// parameter's name for the Reals), the bound itself is accepted where it is inclusive.
#[test]
fn issue_12_declared_ranges_agree_with_the_run_time_checks() {
    let mut checked = 0;
    for v in INFO
        .variables
        .iter()
        .filter(|v| v.min.is_some() || v.max.is_some())
    {
        for (bound, outward) in [(v.min, -1.0), (v.max, 1.0)] {
            let Some(b) = bound else { continue };
            checked += 1;
            if v.ty != VarType::Real {
                let mut c = ControllerFmu::new(&env()).unwrap();
                assert!(
                    c.set_integer(v.vr, (b + outward) as i32).is_err(),
                    "{}",
                    v.name
                );
                assert!(c.set_integer(v.vr, b as i32).is_ok(), "{}", v.name);
                continue;
            }
            let outside = b + outward * 1e-3 * b.abs().max(1e-6);
            let e = initialized(|c| c.set_real(v.vr, outside).unwrap())
                .err()
                .unwrap_or_else(|| panic!("{} = {outside} accepted", v.name));
            assert!(e.contains(v.name), "{}: {e}", v.name);
        }
    }
    // The 13 bounds of today at least: the loop ran over the ranged parameters.
    assert!(checked >= 13, "{checked}");
}

/// Issue 12 item 14: a period of 1e-20 s is refused with the documented minimum, and a
/// step that holds more ticks than the bound returns an error before it runs any.
#[test]
fn issue_12_tick_counts_are_bounded() {
    let e = initialized(|c| c.set_real(Parameter::period.vr(), 1e-20).unwrap())
        .err()
        .unwrap();
    assert!(e.contains("period: expected at least 1e-6 s"), "{e}");
    let mut c = initialized(|c| c.set_real(Parameter::period.vr(), 1e-6).unwrap()).unwrap();
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let e = c.do_step(0.0, 100.0, &mut Log::new(&logger)).unwrap_err();
    assert!(
        e.message().contains("at most 10000000 ticks"),
        "{}",
        e.message()
    );
    // Nothing ran: a step of the right size still works from t = 0.
    c.do_step(0.0, 1e-3, &mut Log::new(&logger)).unwrap();
}

/// Issue 12 item 14: a program longer than the documented maximum is refused before its
/// feasibility check would sample it.
#[test]
fn issue_12_program_duration_is_bounded() {
    let program =
        "name = \"long\"\nstart = [0.0, 0.0, 0.0]\n[[segment]]\nkind = \"rest\"\nduration = 1e9\n";
    let e = initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap())
        .err()
        .unwrap();
    assert!(e.contains("at most 3600 s"), "{e}");
}

/// Issue 12 item 4: a one-line TOML program is read as text, and a relative
/// program_file is found in the working directory before the resources folder.
#[test]
fn issue_12_program_text_and_program_file_are_explicit() {
    let one_line = "name = \"still\"  start = [0.0, 0.0, 0.0]";
    let e = initialized(|c| c.set_string(Parameter::program.vr(), one_line).unwrap())
        .err()
        .unwrap();
    assert!(e.starts_with("program (text): read as TOML"), "{e}");
    let one_line = "segment = [{ kind = \"rest\", duration = 0.5 }]";
    initialized(|c| c.set_string(Parameter::program.vr(), one_line).unwrap()).unwrap();
    // The shipped program by its name in the resources folder (the tests' working
    // directory, the crate's, has no reference.toml).
    initialized(|c| {
        c.set_string(Parameter::program_file.vr(), "reference.toml")
            .unwrap()
    })
    .unwrap();
    let both = initialized(|c| {
        c.set_string(Parameter::program.vr(), one_line).unwrap();
        c.set_string(Parameter::program_file.vr(), "reference.toml")
            .unwrap();
    });
    assert!(both.err().unwrap().contains("both set"));
    // A file in the working directory wins over the resources folder.
    let cwd = std::env::current_dir().unwrap();
    let local = cwd.join("reference.toml");
    assert!(!local.exists());
    std::fs::write(
        &local,
        "name = \"local\"\n[[segment]]\nkind = \"rest\"\nduration = 0.25\n",
    )
    .unwrap();
    let c = initialized(|c| {
        c.set_string(Parameter::program_file.vr(), "reference.toml")
            .unwrap()
    });
    let _ = std::fs::remove_file(&local);
    let mut c = c.unwrap();
    assert_eq!(
        c.get_string(Parameter::program_file.vr()).unwrap(),
        "reference.toml"
    );
    assert_eq!(c.program_name().unwrap(), "local");
}

/// Issue 13 item 2: fmi2SetBoolean honours its value reference (fault is an output).
#[test]
fn issue_13_set_boolean_honours_its_value_reference() {
    let mut c = ControllerFmu::new(&env()).unwrap();
    assert!(c.set_boolean(vr::FAULT, true).is_err());
    assert!(c.get_boolean(Parameter::projection.vr()).unwrap());
    c.set_boolean(Parameter::projection.vr(), false).unwrap();
    assert!(!c.get_boolean(Parameter::projection.vr()).unwrap());
}

/// X_d [m] at 2.2 s (inside the first shape) with a perfect plant, the inputs set by `set`.
fn desired_pose_in_the_first_shape(set: impl FnOnce(&mut ControllerFmu)) -> Vec<u64> {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(set).unwrap();
    for n in 0..22_000u32 {
        for (i, r) in vr::Q.iter().enumerate() {
            let q_d = c.get_real(vr::Q_D[i]).unwrap();
            c.set_real(*r, q_d).unwrap();
        }
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
    vr::X_D
        .iter()
        .map(|r| c.get_real(*r).unwrap().to_bits())
        .collect()
}

/// Issue 12 item 8: the classical timing is selectable through the Integer timing_code
/// (libcosim cannot set the Timing enumeration), with the very result of timing = classical.
#[test]
fn issue_12_timing_code_selects_the_timing_as_an_integer() {
    let classical = desired_pose_in_the_first_shape(|c| {
        c.set_integer(Parameter::timing.vr(), timing::CLASSICAL)
            .unwrap()
    });
    let by_code = desired_pose_in_the_first_shape(|c| {
        c.set_integer(Parameter::timing_code.vr(), timing::CLASSICAL)
            .unwrap()
    });
    let proposed = desired_pose_in_the_first_shape(|_| ());
    assert_eq!(by_code, classical);
    assert_ne!(proposed, classical);
}

/// Issue 13 item 2: the parameter rows and the output type cover the variable table
/// exactly, so a variable added to the XML without its plumbing (or the reverse) fails here.
#[test]
fn issue_13_parameter_rows_and_outputs_match_the_variable_table() {
    use crate::outputs::{input_index, Output};
    for v in INFO.variables {
        let handled = match v.causality {
            Causality::Parameter => Parameter::decode(v.vr).is_some_and(|p| p.variable() == *v),
            Causality::Input => input_index(v.vr).is_some(),
            Causality::Output if v.ty == VarType::Real => Output::decode(v.vr).is_some(),
            Causality::Output => [vr::SEGMENT, vr::FAULT].contains(&v.vr),
        };
        assert!(handled, "{} ({}) has no plumbing", v.name, v.vr);
    }
    // The defaults are the table's start values.
    let p = Parameters::defaults();
    let library =
        dualv_control::ControllerConfig::for_model(&dualv_model::Model::dual_v()).unwrap();
    assert_eq!(
        (p.kp, p.period, p.timing),
        (library.kp[0], library.period, timing::TRAPEZOID)
    );
    assert_eq!(Parameter::ALL.len(), Parameter::VARIABLES.len());
}

/// The preformatted blocks (examples) of the documentation, dedented.
fn documentation_examples() -> Vec<String> {
    INFO.documentation
        .split("\n\n")
        .map(|b| b.trim_matches('\n'))
        .filter(|b| !b.is_empty() && b.lines().all(|l| l.starts_with("    ")))
        .map(|b| b.lines().map(|l| &l[4..]).collect::<Vec<_>>().join("\n"))
        .collect()
}

/// Issue 12 item 5: every program example of documentation/index.html, one per shape type,
/// initializes the FMU from home (it parses and is feasible), and the parameter_file
/// example is an excerpt of the shipped Dual-V file.
#[test]
fn issue_12_documentation_examples_are_real_programs() {
    let examples = documentation_examples();
    let programs: Vec<&String> = examples
        .iter()
        .filter(|e| e.contains("[[segment]]"))
        .collect();
    for shape in ["circle", "ellipse", "tear", "deltoid", "general"] {
        let program = programs
            .iter()
            .find(|p| p.contains(&format!("type = \"{shape}\"")))
            .unwrap_or_else(|| panic!("no example of {shape}"));
        if let Err(e) = initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap()) {
            panic!("{shape}: {e}");
        }
    }
    let shipped = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../core/model/params/dual_v.toml"),
    )
    .unwrap();
    let shipped: Vec<&str> = shipped
        .lines()
        .map(|l| l.split('#').next().unwrap_or("").trim())
        .collect();
    let parameters: Vec<&String> = examples
        .iter()
        .filter(|e| !e.contains("[[segment]]"))
        .collect();
    assert!(parameters.iter().any(|e| e.contains("[[chains]]")));
    for line in parameters.iter().flat_map(|e| e.lines()) {
        assert!(shipped.contains(&line.trim()), "not in dual_v.toml: {line}");
    }
}

/// The measured angles of step `n` of a wobbling robot near home [rad].
fn wobbling_q(n: u32) -> [f64; 4] {
    let w = 1e-4 * (f64::from(n) * 0.01).sin();
    let home = home_q();
    [home[0] + w, home[1], home[2] - w, home[3]]
}

/// Runs `steps` steps of 100 us in the call order `order` (true: set q, then read tau;
/// false: read tau, then set q, as a Jacobi master does), setting the same q again after
/// the read when `twice` (a master that sets every input before it steps).
/// Returns the ticks computed and the tau read at each step.
fn ticks_for_order(steps: u32, set_first: bool, twice: bool) -> (u64, Vec<u64>) {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(|_| ()).unwrap();
    let before = c.ticks_computed();
    let mut taus = Vec::new();
    for n in 0..steps {
        let q = wobbling_q(n);
        let set = |c: &mut ControllerFmu| {
            for (r, v) in vr::Q.iter().zip(q) {
                c.set_real(*r, v).unwrap();
            }
        };
        if set_first {
            set(&mut c);
        }
        taus.push(c.get_real(vr::TAU[0]).unwrap().to_bits());
        if !set_first || twice {
            set(&mut c);
        }
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
    (c.ticks_computed() - before, taus)
}

/// Issue 12 item 6, measured: a master that sets q before it reads tau (the documented
/// order) computes one tick per step, also when it sets the same q again after the read;
/// one that reads
/// tau first (libcosim's Jacobi order) computes two, since the tick evaluated with the old
/// q is undone when the new q arrives.
#[test]
fn issue_12_tick_count_per_call_order() {
    let steps = 2_000;
    let (set_first, taus) = ticks_for_order(steps, true, false);
    let (set_twice, taus_twice) = ticks_for_order(steps, true, true);
    let (read_first, _) = ticks_for_order(steps, false, false);
    println!("ticks for {steps} steps: set q then read tau {set_first}, q set twice {set_twice}, read tau then set q {read_first}");
    assert_eq!(set_first, u64::from(steps));
    assert_eq!(set_twice, u64::from(steps));
    assert_eq!(taus_twice, taus);
    assert_eq!(read_first, 2 * u64::from(steps) - 1);
}

/// Issue 13 (the undo without a copy): a master that reads tau before it sets q gets, at
/// each step, the tick evaluated with the previous q on the committed history, which the
/// new q then replaces. Compared with a copy of a set-first controller (which never undoes)
/// asked the same question: every torque read, and the committed ticks, are the same bits.
#[test]
fn issue_13_a_read_first_master_reads_what_a_copy_of_a_set_first_one_computes() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut read_first = initialized(|_| ()).unwrap();
    let mut set_first = initialized(|_| ()).unwrap();
    let tau = |c: &mut ControllerFmu| c.get_real(vr::TAU[0]).unwrap().to_bits();
    for n in 0..300 {
        let q = wobbling_q(n);
        // The set-first controller holds the previous q: a copy of it evaluates the tick
        // the read-first master asks for.
        let expected = tau(&mut set_first.clone());
        assert_eq!(tau(&mut read_first), expected, "step {n}");
        for c in [&mut read_first, &mut set_first] {
            c.set_reals(&vr::Q, &q).unwrap();
        }
        assert_eq!(tau(&mut read_first), tau(&mut set_first), "step {n}, new q");
        for c in [&mut read_first, &mut set_first] {
            c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
                .unwrap();
        }
    }
}

/// Issue 13: an FMU state saved after tau was read leaves out the tick that read
/// evaluated (it is recomputed from the saved q): the same bytes as a state saved just
/// before the read, and a copy restored from it reads the same torque.
#[test]
fn issue_13_a_state_saved_after_an_evaluated_tick_leaves_the_tick_out() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(|_| ()).unwrap();
    let saved = |c: &ControllerFmu| {
        let mut w = dualv_fmi2::StateWriter::new();
        c.write_state(&mut w);
        w.into_bytes()
    };
    for n in 0..100 {
        c.set_reals(&vr::Q, &wobbling_q(n)).unwrap();
        c.get_real(vr::TAU[0]).unwrap();
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
    c.set_reals(&vr::Q, &wobbling_q(100)).unwrap();
    let before_read = saved(&c);
    let tau = c.get_real(vr::TAU[0]).unwrap();
    let after_read = saved(&c);
    assert_eq!(after_read, before_read);
    let mut copy = c.clone();
    copy.read_state(&mut dualv_fmi2::StateReader::new(&after_read))
        .unwrap();
    assert_eq!(copy.get_real(vr::TAU[0]).unwrap().to_bits(), tau.to_bits());
}

/// As [`ticks_for_order`] without `twice`, through the batched calls a master makes: q in
/// one set_reals, tau and tau_internal in one get_reals. Returns the ticks and each step's
/// tau[1].
fn ticks_batched(steps: u32, set_first: bool) -> (u64, Vec<u64>) {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(|_| ()).unwrap();
    let before = c.ticks_computed();
    let outputs = [
        vr::TAU[0],
        vr::TAU[1],
        vr::TAU[2],
        vr::TAU[3],
        vr::TAU_INTERNAL,
    ];
    let mut taus = Vec::new();
    for n in 0..steps {
        let q = wobbling_q(n);
        if set_first {
            c.set_reals(&vr::Q, &q).unwrap();
        }
        let mut values = [0.0; 5];
        c.get_reals(&outputs, &mut values).unwrap();
        taus.push(values[0].to_bits());
        if !set_first {
            c.set_reals(&vr::Q, &q).unwrap();
        }
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
    (c.ticks_computed() - before, taus)
}

/// Issue 13: the batched Set of q and Get of the torques (one decision per batch) compute
/// the same ticks and torques as value-by-value calls, in both call orders: in the
/// read-first one the tick evaluated with the old q must be undone once the new q arrives.
#[test]
fn issue_13_batched_calls_tick_as_value_by_value_calls() {
    let steps = 500;
    for set_first in [true, false] {
        let (ticks, taus) = ticks_batched(steps, set_first);
        assert_eq!(
            (ticks, taus),
            ticks_for_order(steps, set_first, false),
            "set q first: {set_first}"
        );
        // One tick per step, plus one undone per step but the first when tau is read first.
        let expected = if set_first { steps } else { 2 * steps - 1 };
        assert_eq!(ticks, u64::from(expected), "set q first: {set_first}");
    }
}

/// Reads `vrs` one value reference at a time (the path without batch plans), as bits.
fn read_one_by_one(c: &mut ControllerFmu, vrs: &[u32]) -> Vec<u64> {
    vrs.iter()
        .map(|r| c.get_real(*r).unwrap().to_bits())
        .collect()
}

/// Reads `vrs` as a planned batch (what the glue does with a batch it has seen), as bits.
fn read_planned(c: &mut ControllerFmu, vrs: &[u32]) -> Vec<u64> {
    let mut values = vec![0.0; vrs.len()];
    let plan = ControllerFmu::plan_reals(vrs);
    c.get_planned_reals(&plan, vrs, &mut values).unwrap();
    values.iter().map(|v| v.to_bits()).collect()
}

/// Issue 13: batches read and written through their plans (the reference sample's
/// outputs, time-only outputs with q_d, the tick's outputs, the measured angles) give the
/// same values and ticks as value-by-value calls, in both call orders, the time-only
/// outputs read before q is set as a Gauss-Seidel master does.
#[test]
fn issue_13_planned_batches_read_what_value_by_value_calls_read() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let sample = [
        vr::X_D[1],
        vr::XDOT_D[0],
        vr::XDOT_D[2],
        vr::XDDOT_D[0],
        vr::LAMBDA,
    ];
    let with_joints = [vr::Q_D[1], vr::X_D[2]];
    let tick = [
        vr::TAU[0],
        vr::TAU[3],
        vr::TAU_INTERNAL,
        vr::X_EST[1],
        vr::X_D[0],
    ];
    // A move at once, so that pose, rates and accelerations all differ from step 1 on.
    let program = "segment = [{ kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    let build = || initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap());
    for set_first in [true, false] {
        let mut planned = build().unwrap();
        let mut single = build().unwrap();
        let q_plan = ControllerFmu::plan_reals(&vr::Q);
        for n in 0..300 {
            let q = wobbling_q(n);
            for vrs in [&sample[..], &with_joints] {
                let expected = read_one_by_one(&mut single, vrs);
                assert_eq!(read_planned(&mut planned, vrs), expected, "step {n}");
            }
            let set = |planned: &mut ControllerFmu, single: &mut ControllerFmu| {
                planned.set_planned_reals(&q_plan, &vr::Q, &q).unwrap();
                for (r, v) in vr::Q.iter().zip(q) {
                    single.set_real(*r, v).unwrap();
                }
            };
            if set_first {
                set(&mut planned, &mut single);
            }
            let expected = read_one_by_one(&mut single, &tick);
            assert_eq!(read_planned(&mut planned, &tick), expected, "step {n}");
            if !set_first {
                set(&mut planned, &mut single);
            }
            for c in [&mut planned, &mut single] {
                c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
                    .unwrap();
            }
        }
        assert_eq!(planned.ticks_computed(), single.ticks_computed());
    }
}

/// Issue 13: a planned batch of outputs from every block of the tick (each read through its
/// code) gives the bits of value-by-value reads, while the robot moves (so that no two
/// blocks hold the same numbers).
#[test]
fn issue_13_a_planned_batch_from_every_block_reads_what_single_reads_read() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let batch = [
        vr::TAU[0],
        vr::TAU[1],
        vr::TAU[2],
        vr::TAU[3],
        vr::Q_D[0],
        vr::Q_D[3],
        vr::X_D[1],
        vr::XDOT_D[2],
        vr::XDDOT_D[0],
        vr::X_EST[0],
        vr::X_EST[2],
        vr::TAU_INTERNAL,
        vr::LAMBDA,
    ];
    let program = "segment = [{ kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    let build = || initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap());
    let (mut planned, mut single) = (build().unwrap(), build().unwrap());
    for n in 0..200 {
        let q = wobbling_q(n);
        for c in [&mut planned, &mut single] {
            for (r, v) in vr::Q.iter().zip(q) {
                c.set_real(*r, v).unwrap();
            }
        }
        let expected = read_one_by_one(&mut single, &batch);
        assert_eq!(read_planned(&mut planned, &batch), expected, "step {n}");
        for c in [&mut planned, &mut single] {
            c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
                .unwrap();
        }
    }
}

/// The refusal of a step that holds too many ticks says how many it holds: 100 s at
/// 1 us is 1e8 ticks from the first one.
#[test]
fn issue_15_too_many_ticks_names_the_count_the_step_holds() {
    let mut c = initialized(|c| c.set_real(Parameter::period.vr(), 1e-6).unwrap()).unwrap();
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let e = c.do_step(0.0, 100.0, &mut Log::new(&logger)).unwrap_err();
    let message = e.message();
    let held: u64 = message
        .rsplit("it holds ")
        .next()
        .and_then(|n| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("no count in {message}"));
    assert!(held.abs_diff(100_000_000) <= 1, "{message}");
}

/// A blend time of zero is refused for the trapezoid by the controller, naming the
/// parameter (the declared range's open end); the classical timing has no blend.
#[test]
fn issue_15_a_zero_blend_time_is_refused_with_the_parameters_name() {
    let e = initialized(|c| c.set_real(Parameter::blend_time.vr(), 0.0).unwrap())
        .expect_err("blend_time = 0 accepted");
    assert!(
        e.contains("blend_time: expected a finite time > 0 s but was 0.0 s"),
        "{e}"
    );
    let classical = initialized(|c| {
        c.set_real(Parameter::blend_time.vr(), 0.0).unwrap();
        c.set_integer(Parameter::timing.vr(), timing::CLASSICAL)
            .unwrap();
    });
    assert!(classical.is_ok(), "{:?}", classical.err());
}

/// The feasibility check at initialization uses the configured torque_limit, not the
/// model's: the reference experiment needs more than 1 N m, so it is refused with 1 N m.
#[test]
fn issue_15_feasibility_is_checked_against_the_configured_torque_limit() {
    let e = initialized(|c| c.set_real(Parameter::torque_limit.vr(), 1.0).unwrap())
        .expect_err("the reference experiment accepted with a 1 N m torque limit");
    assert!(e.contains("infeasible"), "{e}");
    assert!(initialized(|_| {}).is_ok());
}

/// A relative parameter_file is read from the resources folder (where a packed FMU
/// carries it), not from the working directory.
#[test]
fn issue_15_a_relative_parameter_file_is_read_from_the_resources_folder() {
    use dualv_formats::ModelFiles;
    let dir = std::env::temp_dir().join(format!("dualv-controller-res-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let resources = Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    std::fs::copy(resources.join("reference.toml"), dir.join("reference.toml")).unwrap();
    std::fs::write(
        dir.join("robot.toml"),
        dualv_model::Model::dual_v().to_toml_string(),
    )
    .unwrap();
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let start = |resource_dir: Option<std::path::PathBuf>| {
        let env = Environment {
            instance_name: "test".into(),
            resource_dir,
        };
        let mut c = ControllerFmu::new(&env).unwrap();
        c.set_string(Parameter::parameter_file.vr(), "robot.toml")
            .unwrap();
        c.exit_initialization(&Experiment::default(), &mut Log::new(&logger))
            .map(|()| c)
            .map_err(|e| e.message().to_owned())
    };
    let running = start(Some(dir.clone())).unwrap();
    let missing = start(None).unwrap_err();
    assert!(missing.contains("robot.toml"), "{missing}");
    // A state read back rebuilds the controller from its parameters: with the file gone,
    // the refusal says why the rebuild failed.
    let mut w = dualv_fmi2::StateWriter::new();
    running.write_state(&mut w);
    let bytes = w.into_bytes();
    std::fs::remove_dir_all(&dir).unwrap();
    let mut copy = running.clone();
    match copy.read_state(&mut dualv_fmi2::StateReader::new(&bytes)) {
        Err(dualv_fmi2::CodecError::Rejected { reason, .. }) => {
            assert!(reason.contains("robot.toml"), "{reason}")
        }
        other => panic!("expected a refused rebuild, got {other:?}"),
    }
}

/// With a communication step of half the control period, the point between two ticks
/// holds the last tick's outputs, read one by one or as planned batches: no tick is
/// evaluated there, whatever q is set to. A move from t = 0 makes X_d differ per tick.
#[test]
fn issue_15_between_ticks_the_outputs_are_held_and_no_tick_is_evaluated() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let program = "segment = [{ kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    let mut c = initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap()).unwrap();
    let period = 1e-4;
    let sample = [vr::X_D[0], vr::XDOT_D[1], vr::LAMBDA];
    let tick = [vr::TAU[0], vr::TAU[2], vr::X_D[1]];
    let mut held: Option<Vec<Vec<u64>>> = None;
    for n in 0..200u32 {
        let t = f64::from(n) * period / 2.0;
        let ticks = c.ticks_computed();
        // The time-only outputs first, as a Gauss-Seidel master reads them, then q.
        let mut outputs = vec![
            read_planned(&mut c, &sample),
            read_one_by_one(&mut c, &sample),
        ];
        for (r, value) in vr::Q.iter().zip(wobbling_q(n)) {
            c.set_real(*r, value).unwrap();
        }
        outputs.push(read_planned(&mut c, &tick));
        outputs.push(read_one_by_one(&mut c, &tick));
        if n % 2 == 1 {
            assert_eq!(c.ticks_computed(), ticks, "t = {t} s: a tick between ticks");
            assert_eq!(Some(&outputs), held.as_ref(), "t = {t} s");
        } else {
            assert_eq!(c.ticks_computed(), ticks + 1, "t = {t} s: the tick due");
            assert_ne!(Some(&outputs), held.as_ref(), "t = {t} s: a new tick");
        }
        held = Some(outputs);
        c.do_step(t, period / 2.0, &mut Log::new(&logger)).unwrap();
    }
}

/// A batch that mixes a parameter, a measured angle and outputs reads each as it is, by
/// the general path and by its plan, before q is set (the tick pending) and after.
#[test]
fn issue_15_mixed_batches_read_each_value_as_it_is() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    // A move at once, so that X_d is not zero from the first tick on.
    let program = "segment = [{ kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    let mut c = initialized(|c| {
        c.set_real(Parameter::kp.vr(), 1500.0).unwrap();
        c.set_string(Parameter::program.vr(), program).unwrap();
    })
    .unwrap();
    let mixed = [Parameter::kp.vr(), vr::X_D[0], vr::Q[2], vr::TAU[1]];
    for n in 0..50u32 {
        let q = wobbling_q(n);
        for set_q in [false, true] {
            if set_q {
                for (r, value) in vr::Q.iter().zip(q) {
                    c.set_real(*r, value).unwrap();
                }
            }
            let planned = read_planned(&mut c, &mixed);
            let mut values = [0.0; 4];
            c.get_reals(&mixed, &mut values).unwrap();
            let general: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
            let x_d = c.get_real(vr::X_D[0]).unwrap();
            let tau = c.get_real(vr::TAU[1]).unwrap();
            let q_2 = c.get_real(vr::Q[2]).unwrap();
            let expected: Vec<u64> = [1500.0, x_d, q_2, tau]
                .iter()
                .map(|v| v.to_bits())
                .collect();
            assert_eq!(planned, expected, "step {n}, q set: {set_q}");
            assert_eq!(general, expected, "step {n}, q set: {set_q}");
            if set_q {
                assert_eq!(q_2.to_bits(), q[2].to_bits());
            }
        }
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
}

/// The program duration bound is inclusive: a rest of exactly 3600 s is accepted.
#[test]
fn issue_15_a_program_of_exactly_the_maximum_duration_is_accepted() {
    let program =
        "name = \"hour\"\nstart = [0.0, 0.0, 0.0]\n[[segment]]\nkind = \"rest\"\nduration = 3600.0\n";
    let c = initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap());
    assert!(c.is_ok(), "{:?}", c.err());
}

/// A parameter written through a planned batch (not the measured angles' plan) is set:
/// the plan of such a batch is the general path's.
#[test]
fn issue_15_a_parameter_set_as_a_planned_batch_is_set() {
    let mut c = ControllerFmu::new(&env()).unwrap();
    let batch = [Parameter::kp.vr(), Parameter::kd.vr()];
    let plan = ControllerFmu::plan_reals(&batch);
    c.set_planned_reals(&plan, &batch, &[1234.0, 56.0]).unwrap();
    assert_eq!(c.get_real(Parameter::kp.vr()).unwrap(), 1234.0);
    assert_eq!(c.get_real(Parameter::kd.vr()).unwrap(), 56.0);
}

/// The segment output counts from 1, and follows the program: a 1 ms rest, then a move.
#[test]
fn issue_15_the_segment_output_counts_the_segments_from_one() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let program = "segment = [{ kind = \"rest\", duration = 0.001 }, \
                   { kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    let mut c = initialized(|c| c.set_string(Parameter::program.vr(), program).unwrap()).unwrap();
    let mut seen = Vec::new();
    for n in 0..20u32 {
        seen.push(c.get_integer(vr::SEGMENT).unwrap());
        c.do_step(f64::from(n) * 1e-4, 1e-4, &mut Log::new(&logger))
            .unwrap();
    }
    assert_eq!(seen[..10], [1; 10]);
    assert_eq!(seen[11..], [2; 9]);
}

/// A communication step of ten control periods runs ten ticks, the inputs held.
#[test]
fn issue_15_a_step_of_several_periods_runs_each_tick_in_it() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(|_| {}).unwrap();
    for n in 0..5u32 {
        let before = c.ticks_computed();
        c.get_real(vr::TAU[0]).unwrap();
        c.do_step(f64::from(n) * 1e-3, 1e-3, &mut Log::new(&logger))
            .unwrap();
        assert_eq!(c.ticks_computed() - before, 10, "step {n}");
    }
}

/// The bound on the ticks of one step counts from the next tick, not from zero: after
/// three ticks, a step of 2e7 ticks is still refused before it runs any of them.
#[test]
fn issue_15_the_tick_bound_counts_from_the_next_tick() {
    let logger = Logger::new(None, core::ptr::null_mut(), "test", false);
    let mut c = initialized(|c| c.set_real(Parameter::period.vr(), 1e-6).unwrap()).unwrap();
    for n in 0..3u32 {
        c.do_step(f64::from(n) * 1e-6, 1e-6, &mut Log::new(&logger))
            .unwrap();
    }
    // The tick of this point, evaluated by the read as a master's read of tau does.
    c.get_real(vr::TAU[0]).unwrap();
    let ticks = c.ticks_computed();
    let e = c.do_step(3e-6, 20.0, &mut Log::new(&logger)).unwrap_err();
    assert!(
        e.message().contains("at most 10000000 ticks"),
        "{}",
        e.message()
    );
    assert_eq!(c.ticks_computed(), ticks);
}

/// Issue 13/15: each usual batch gets the plan whose fast path serves it (the slower
/// paths give the same values, so only the plan's kind shows which one a batch takes):
/// the measured angles, the reference sample's outputs, time-only outputs with q_d,
/// outputs that need the tick; anything else has none.
#[test]
fn issue_15_each_usual_batch_gets_its_plan() {
    use crate::controller::plan;
    let kind = |vrs: &[u32]| ControllerFmu::plan_reals(vrs).kind;
    assert_eq!(kind(&vr::Q), plan::INPUTS);
    assert_eq!(kind(&[vr::X_D[0], vr::X_D[1], vr::LAMBDA]), plan::SAMPLE);
    assert_eq!(kind(&[vr::X_D[0], vr::Q_D[2]]), plan::TIME_ONLY);
    assert_eq!(kind(&[vr::X_D[0], vr::TAU[1]]), plan::TICK);
    assert_eq!(kind(&[vr::TAU[0], vr::X_D[0]]), plan::TICK);
    assert_eq!(kind(&[vr::TAU_INTERNAL]), plan::TICK);
    assert_eq!(kind(&[vr::X_D[0], vr::Q[0]]), 0);
    assert_eq!(kind(&[Parameter::kp.vr()]), 0);
}
