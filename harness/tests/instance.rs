//! The instance API on the fixture FMU: the FMI state machine is enforced before the FMU
//! sees a wrong call, the harness rule "no Get after a Set before the next step" holds,
//! and the variadic logger delivers formatted messages.
mod common;

use std::sync::Arc;

use dualv_harness::{Binary, Error, Fmu, Instance, InstanceState, StepOutcome};

fn instance(dir: &std::path::Path) -> Instance {
    let fmu = Fmu::open(&common::lag_folder(dir)).unwrap();
    let binary = Arc::new(Binary::load(&fmu.binary_path()).unwrap());
    assert_eq!(binary.version, "2.0");
    assert_eq!(binary.types_platform, "default");
    Instance::instantiate(
        binary,
        "lag",
        &fmu.model_description.guid,
        &fmu.resource_uri(),
        true,
        false,
    )
    .unwrap()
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
    lag.setup_experiment(None, 0.0, None).unwrap();
    lag.enter_initialization_mode().unwrap();
    lag.exit_initialization_mode().unwrap();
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

#[test]
fn fmu_errors_carry_the_fmus_log_and_move_the_instance_to_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut lag = instance(dir.path());
    lag.setup_experiment(None, 0.0, None).unwrap();
    lag.enter_initialization_mode().unwrap();
    lag.exit_initialization_mode().unwrap();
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
    lag.setup_experiment(None, 0.0, None).unwrap();
    lag.enter_initialization_mode().unwrap();
    lag.exit_initialization_mode().unwrap();
    lag.take_log();
    lag.do_step(0.0, 0.25).unwrap();
    let log = lag.take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    assert_eq!(log[0].category, "logAll");
    assert_eq!(log[0].message, "step 1 done at t=0.25");
}
