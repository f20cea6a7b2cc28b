//! The instance API on the fixture FMU: the FMI state machine is enforced before the FMU
//! sees a wrong call, the harness rule "a Get after a Set before the next step only for
//! outputs that depend on an input set" holds, and the variadic logger delivers formatted
//! messages.
mod common;

use std::sync::Arc;

use dualv_harness::model_description::BaseType;
use dualv_harness::{Binary, Error, Fmu, Instance, InstanceState, StepOutcome};

fn instance(dir: &std::path::Path) -> Instance {
    instance_of(&common::lag_folder(dir), "lag", false)
}

/// An instance of the FMU in `folder`; with `structure`, the harness knows its declared
/// feedthrough.
fn instance_of(folder: &std::path::Path, name: &str, structure: bool) -> Instance {
    let fmu = Fmu::open(folder).unwrap();
    let binary = Arc::new(Binary::load(&fmu.binary_path()).unwrap());
    assert_eq!(binary.version, "2.0");
    assert_eq!(binary.types_platform, "default");
    let mut instance = Instance::instantiate(
        binary,
        name,
        &fmu.model_description.guid,
        &fmu.resource_uri(),
        true,
        false,
    )
    .unwrap();
    if structure {
        instance.use_model_structure(&fmu.model_description);
    }
    instance
}

/// Through fmi2SetupExperiment (start 0, no stop time) and initialization into stepComplete.
fn to_step_mode(instance: &mut Instance) {
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
}

#[test]
fn calls_out_of_sequence_are_refused_by_the_harness() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    assert_eq!(lag.state(), InstanceState::Instantiated);
    assert!(matches!(
        lag.do_step(0.0, 0.1),
        Err(Error::CallSequence { .. })
    ));
    let mut y = [0.0];
    assert!(matches!(
        lag.get_real(&[1], &mut y),
        Err(Error::CallSequence { .. })
    ));
    assert!(matches!(
        lag.exit_initialization_mode(),
        Err(Error::CallSequence { .. })
    ));
    lag.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    lag.enter_initialization_mode().unwrap();
    assert!(matches!(
        lag.setup_experiment(None, 0.0, None),
        Err(Error::CallSequence { .. })
    ));
    lag.exit_initialization_mode().unwrap();
    assert_eq!(lag.state(), InstanceState::StepComplete);
    // Mismatched lengths never reach the FMU.
    assert!(matches!(
        lag.set_real(&[0, 2], &[1.0]),
        Err(Error::CallSequence { .. })
    ));
}

#[test]
fn no_get_after_a_set_until_the_next_step() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    to_step_mode(&mut lag);
    let mut y = [f64::NAN];
    lag.get_real(&[1], &mut y).unwrap();
    assert_eq!(y[0], 0.0);
    lag.set_real(&[0], &[1.0]).unwrap();
    match lag.get_real(&[1], &mut y) {
        Err(Error::CallSequence {
            function, reason, ..
        }) => {
            assert_eq!(function, "fmi2GetReal");
            assert!(reason.contains("since its last step"), "{reason}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(lag.do_step(0.0, 0.5).unwrap(), StepOutcome::Completed);
    lag.get_real(&[1], &mut y).unwrap();
    assert!((y[0] - (1.0 - (-0.5f64).exp())).abs() < 1e-15);
    let mut steps = [0];
    lag.get_integer(&[0], &mut steps).unwrap();
    assert_eq!(steps[0], 1);
    assert_eq!(lag.get_string(&[0]).unwrap(), ["lag"]);
}

/// Issue 6: outputs declared as direct feedthrough of an input may be read after that
/// input is set (the FMU must recompute them); any other read after a Set is refused.
#[test]
fn get_after_set_only_for_outputs_that_depend_on_an_input_set() {
    let dir = tempfile::tempdir().unwrap();
    // The gain: y = d u (d = 2), declared dependent on u; `steps` depends on nothing,
    // `positive` (y > 0) on u.
    let mut gain = instance_of(&common::gain_folder(dir.path()), "gain", true);
    to_step_mode(&mut gain);
    gain.set_real(&[0], &[1.5]).unwrap();
    let mut y = [f64::NAN];
    gain.get_real(&[1], &mut y).unwrap();
    assert_eq!(y[0], 3.0, "the FMU recomputed y from the new u");
    let mut positive = [false];
    gain.get_boolean(&[0], &mut positive).unwrap();
    assert!(positive[0]);
    let mut steps = [-1];
    match gain.get_integer(&[0], &mut steps) {
        Err(Error::CallSequence {
            function, reason, ..
        }) => {
            assert_eq!(function, "fmi2GetInteger");
            assert!(reason.contains("steps"), "{reason}");
            assert!(
                reason.contains("declared dependencies include none"),
                "{reason}"
            );
        }
        other => panic!("unexpected {other:?}"),
    }
    // A parameter is no output: after a Set it is not read before the next step.
    let mut d = [0.0];
    assert!(matches!(
        gain.get_real(&[5], &mut d),
        Err(Error::CallSequence { .. })
    ));
    // After the step every output may be read again.
    gain.do_step(0.0, 0.1).unwrap();
    gain.get_integer(&[0], &mut steps).unwrap();
    assert_eq!(steps[0], 1);

    // The lag declares y independent of u: refused even with its model structure known.
    let mut lag = instance_of(&common::lag_folder(dir.path()), "lag", true);
    to_step_mode(&mut lag);
    lag.set_real(&[0], &[1.0]).unwrap();
    assert!(matches!(
        lag.get_real(&[1], &mut y),
        Err(Error::CallSequence { .. })
    ));
}

#[test]
fn fmu_errors_carry_the_fmus_log_and_move_the_instance_to_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    to_step_mode(&mut lag);
    // A parameter set after initialization: the fixture refuses with fmi2Error.
    match lag.set_real(&[2], &[5.0]) {
        Err(Error::FmiCall {
            function,
            status,
            log,
            ..
        }) => {
            assert_eq!(function, "fmi2SetReal");
            assert_eq!(status, dualv_harness::Status::Error);
            assert!(
                log.iter().any(|l| l.contains("fixed after initialization")),
                "{log:?}"
            );
        }
        other => panic!("unexpected {other:?}"),
    }
    assert_eq!(lag.state(), InstanceState::Error);
    // Issue 15 (`error_count` -> 0 survived: no test FMU logged an error in a counted run).
    assert_eq!((lag.error_count(), lag.warning_count()), (1, 0));
    assert!(matches!(
        lag.do_step(0.0, 0.1),
        Err(Error::CallSequence { .. })
    ));
    lag.reset().unwrap();
    assert_eq!(lag.state(), InstanceState::Instantiated);
}

#[test]
fn debug_logging_messages_are_formatted_by_the_shim() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    to_step_mode(&mut lag);
    lag.take_log();
    lag.do_step(0.0, 0.25).unwrap();
    let log = lag.take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].category, "logAll");
    assert_eq!(log[0].message, "step 1 done at t=0.25");
}

/// The guard remembers batches it allowed (a master repeats them every step) but only
/// for the same value references after the same inputs: a refused read stays refused,
/// step after step, and a batch that adds an independent output is refused.
#[test]
fn remembered_reads_do_not_widen_the_guard() {
    let dir = tempfile::tempdir().unwrap();
    let mut gain = instance_of(&common::gain_folder(dir.path()), "gain", true);
    to_step_mode(&mut gain);
    let mut y = [f64::NAN];
    let mut d = [f64::NAN];
    for n in 0..3 {
        let t = f64::from(n) * 0.1;
        gain.set_real(&[0], &[1.0 + t]).unwrap();
        gain.get_real(&[1], &mut y).unwrap();
        assert_eq!(y[0], 2.0 * (1.0 + t));
        let mut both = [f64::NAN; 2];
        assert!(matches!(
            gain.get_real(&[1, 5], &mut both),
            Err(Error::CallSequence { .. })
        ));
        assert!(matches!(
            gain.get_real(&[5], &mut d),
            Err(Error::CallSequence { .. })
        ));
        gain.do_step(t, 0.1).unwrap();
    }
}

/// Issue 15 (`set_debug_logging` -> Ok(()) survived: every test instantiated with logging
/// on): logging switched on later brings the fixture's per-step messages, and switched off
/// again stops them.
#[test]
fn issue_15_debug_logging_is_switched_by_set_debug_logging() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::lag_folder(dir.path())).unwrap();
    let binary = Arc::new(Binary::load(&fmu.binary_path()).unwrap());
    let guid = &fmu.model_description.guid;
    let mut lag =
        Instance::instantiate(binary, "lag", guid, &fmu.resource_uri(), false, false).unwrap();
    to_step_mode(&mut lag);
    lag.take_log();
    lag.do_step(0.0, 0.25).unwrap();
    assert!(lag.take_log().is_empty());
    lag.set_debug_logging(true).unwrap();
    lag.do_step(0.25, 0.25).unwrap();
    let log = lag.take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].message, "step 2 done at t=0.5");
    lag.set_debug_logging(false).unwrap();
    lag.do_step(0.5, 0.25).unwrap();
    assert!(lag.take_log().is_empty());
}

/// Issue 15 (`before_set`'s `&&` -> `||` survived): the Get-after-Set rule is about the
/// step mode ("before the next step"); in initialization mode an output is read after its
/// inputs are set whatever it depends on, as the master's initialization does.
#[test]
fn issue_15_initialization_mode_reads_after_sets_freely() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance_of(&common::lag_folder(dir.path()), "lag", true);
    lag.setup_experiment(None, 0.0, None).unwrap();
    lag.enter_initialization_mode().unwrap();
    lag.set_real(&[0], &[1.0]).unwrap();
    let mut y = [f64::NAN];
    lag.get_real(&[1], &mut y).unwrap();
    assert_eq!(y[0], 0.0);
    lag.exit_initialization_mode().unwrap();
    lag.get_real(&[1], &mut y).unwrap();
    // In step mode the same read after a Set of u is refused (the lag's y does not depend
    // on u).
    lag.set_real(&[0], &[1.0]).unwrap();
    assert!(matches!(
        lag.get_real(&[1], &mut y),
        Err(Error::CallSequence { .. })
    ));
}

/// The outcome of a Get or Set as text: the value(s), or the error's variant and message.
fn outcome<T: std::fmt::Debug>(r: dualv_harness::Result<T>) -> String {
    match r {
        Ok(v) => format!("ok {v:?}"),
        Err(e) => format!("{:?}: {e}", std::mem::discriminant(&e)),
    }
}

/// Issue 15 (the usual-case conditions of `get_real_prepared` and `set_real_prepared`, and
/// `prepared_space`, survived: the prepared paths were only run the usual way): prepared
/// references take the same checks and give the same answers and errors as the plain
/// calls, case by case: a length mismatch, references prepared for another type, a read
/// before initialization, a set after termination, a Get after a Set that the rule
/// refuses, and one that it allows.
#[test]
fn issue_15_prepared_reads_and_writes_answer_as_the_plain_ones() {
    let dir = tempfile::tempdir().unwrap();
    let folder = common::gain_folder(dir.path());
    // (state reached, then: set u?, the read's references, values and type, and whether
    // the read succeeds)
    type Case = (&'static str, bool, &'static [u32], usize, BaseType, bool);
    let cases: [Case; 7] = [
        ("step", false, &[1], 2, BaseType::Real, false),
        ("step", false, &[1], 1, BaseType::Integer, false),
        ("instantiated", false, &[1], 1, BaseType::Real, false),
        // The Set is refused; the read after it is allowed (a terminated FMU is read).
        ("terminated", true, &[1], 1, BaseType::Real, true),
        // d, a parameter, after u was set: refused by the rule; y depends on u: allowed.
        ("step", true, &[5], 1, BaseType::Real, false),
        ("step", true, &[1], 1, BaseType::Real, true),
        ("initialization", true, &[5], 1, BaseType::Real, true),
    ];
    for (state, set_u, refs, n, base_type, read_ok) in cases {
        let run = |prepared: bool| {
            let mut gain = instance_of(&folder, "gain", true);
            if state != "instantiated" {
                gain.setup_experiment(None, 0.0, None).unwrap();
                gain.enter_initialization_mode().unwrap();
                if state != "initialization" {
                    gain.exit_initialization_mode().unwrap();
                }
                if state == "terminated" {
                    gain.terminate().unwrap();
                }
            }
            let mut log = Vec::new();
            if set_u {
                let u = gain.prepare(BaseType::Real, &[0]);
                log.push(if prepared {
                    outcome(gain.set_real_prepared(&u, &[3.0]))
                } else {
                    outcome(gain.set_real(&[0], &[3.0]))
                });
            }
            let mut values = vec![f64::NAN; n];
            let read = gain.prepare(base_type, refs);
            log.push(if prepared {
                outcome(gain.get_real_prepared(&read, &mut values))
            } else if base_type == BaseType::Real {
                outcome(gain.get_real(refs, &mut values))
            } else {
                outcome(gain.get_integer(refs, &mut vec![0; n]))
            });
            log.push(format!("{values:?}"));
            log
        };
        let (plain, prepared) = (run(false), run(true));
        let case = format!("{state}, set u: {set_u}, read {refs:?} x{n} as {base_type:?}");
        if base_type == BaseType::Real {
            assert_eq!(prepared, plain, "{case}");
        } else {
            assert!(
                prepared[0].contains("prepared as Integer, not Real"),
                "{case}: {prepared:?}"
            );
        }
        let read = &prepared[prepared.len() - 2];
        assert_eq!(read.starts_with("ok"), read_ok, "{case}: {prepared:?}");
    }
}

/// Issue 15 (`set_string` -> Ok(()) survived: no test set a String): the lag's label,
/// set in initialization mode, is what a Get reads back.
#[test]
fn issue_15_a_string_parameter_set_is_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    lag.setup_experiment(None, 0.0, None).unwrap();
    lag.enter_initialization_mode().unwrap();
    assert_eq!(lag.get_string(&[0]).unwrap(), ["lag"]);
    lag.set_string(&[0], &["first lag"]).unwrap();
    assert_eq!(lag.get_string(&[0]).unwrap(), ["first lag"]);
}

/// Issue 15 (`set_real_prepared`'s usual-case conditions on the type and the length
/// survived): a prepared Set with references prepared for another type, or with as many
/// values as references but one, is refused as the plain Set refuses it, and sets nothing.
#[test]
fn issue_15_prepared_sets_check_the_type_and_the_length() {
    let dir = tempfile::tempdir().unwrap();
    let mut gain = instance_of(&common::gain_folder(dir.path()), "gain", true);
    to_step_mode(&mut gain);
    let as_integer = gain.prepare(BaseType::Integer, &[0]);
    let refused = outcome(gain.set_real_prepared(&as_integer, &[3.0]));
    assert!(
        refused.contains("prepared as Integer, not Real"),
        "{refused}"
    );
    let u = gain.prepare(BaseType::Real, &[0]);
    let prepared = outcome(gain.set_real_prepared(&u, &[3.0, 4.0]));
    let plain = outcome(gain.set_real(&[0], &[3.0, 4.0]));
    assert_eq!(prepared, plain);
    assert!(plain.contains("1 value references but 2 values"), "{plain}");
    // Nothing was set: y is still d * u with u = 0, and may be read (no Set was noted).
    let mut y = [f64::NAN];
    gain.get_real(&[1], &mut y).unwrap();
    assert_eq!(y[0], 0.0);
}

/// Issue 15 (`Drop for Instance` -> () and `terminate` -> Ok(()) survived: nothing watched
/// the FMU's side): the fixture counts its live instances; each instance the harness drops
/// is freed, whatever its state, and terminate moves the instance to terminated, where a
/// step is refused.
#[test]
fn issue_15_instances_are_terminated_and_freed() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&common::lag_folder(dir.path())).unwrap();
    let binary = Arc::new(Binary::load(&fmu.binary_path()).unwrap());
    // SAFETY: the fixture binary the harness loaded above (the same handle); its counter
    // takes no argument and only reads a static.
    let library = unsafe { libloading::Library::new(fmu.binary_path()) }.unwrap();
    // SAFETY: `fixture_live_instances` is `int (void)` in linear_block.c.
    let live: libloading::Symbol<unsafe extern "C" fn() -> std::ffi::c_int> =
        unsafe { library.get(b"fixture_live_instances") }.unwrap();
    // SAFETY: as above.
    let count = || unsafe { live() };
    let guid = &fmu.model_description.guid;
    let uri = fmu.resource_uri();
    let new = |name| Instance::instantiate(binary.clone(), name, guid, &uri, false, false).unwrap();
    let (fresh, mut stepping, mut terminated) = (new("fresh"), new("stepping"), new("done"));
    assert_eq!(count(), 3);
    for instance in [&mut stepping, &mut terminated] {
        to_step_mode(instance);
        instance.do_step(0.0, 0.1).unwrap();
    }
    terminated.terminate().unwrap();
    assert_eq!(terminated.state(), InstanceState::Terminated);
    assert!(matches!(
        terminated.do_step(0.1, 0.1),
        Err(Error::CallSequence { .. })
    ));
    drop(fresh);
    assert_eq!(count(), 2);
    drop(stepping);
    drop(terminated);
    assert_eq!(count(), 0);
}

/// Issue 15: an FMI call's error message carries what the FMU logged, one line each, after
/// the call and its status; errors that come from the file system give the I/O error as
/// their source (also under a model description that could not be read).
#[test]
fn issue_15_error_messages_carry_the_fmus_log_and_io_errors_their_cause() {
    use std::error::Error as _;
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    to_step_mode(&mut lag);
    let message = lag.set_real(&[2], &[5.0]).unwrap_err().to_string();
    let (head, log) = message
        .split_once("; the FMU logged:\n  ")
        .unwrap_or_else(|| panic!("no log in {message:?}"));
    assert!(
        head.ends_with("fmi2SetReal returned fmi2Error"),
        "{message}"
    );
    assert!(log.contains("fixed after initialization"), "{message}");

    let missing = dir.path().join("missing.ssd");
    let e = dualv_harness::System::open(&missing, None).unwrap_err();
    let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>());
    assert_eq!(
        io.map(|e| e.kind()),
        Some(std::io::ErrorKind::NotFound),
        "{e}"
    );

    // A model description read through the harness's re-export and turned into its error.
    let e: Error = dualv_harness::ModelDescription::from_file(&missing)
        .unwrap_err()
        .into();
    assert!(matches!(e, Error::Description(_)), "{e:?}");
    let io = e.source().and_then(|s| s.downcast_ref::<std::io::Error>());
    assert_eq!(
        io.map(|e| e.kind()),
        Some(std::io::ErrorKind::NotFound),
        "{e}"
    );
    assert!(Error::Usage {
        message: "m".into()
    }
    .source()
    .is_none());
}
