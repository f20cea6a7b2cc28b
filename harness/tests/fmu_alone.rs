//! Running one FMU alone: the test-fixture lag against its closed-form solution, the
//! Discard/terminated path, and every import failure as a clear error.
mod common;

use dualv_harness::{simulate, Error, SimulationOptions, StopReason, System};

/// The test lag with these settings applied (name, value).
fn lag_with(dir: &std::path::Path, settings: &[(&str, &str)]) -> System {
    let mut system = System::open(&common::lag_folder(dir), None).unwrap();
    let settings: Vec<(String, String)> = settings
        .iter()
        .map(|&(name, value)| (name.into(), value.into()))
        .collect();
    system.apply_settings(&settings).unwrap();
    system
}

fn options(stop: f64, step: f64) -> SimulationOptions {
    SimulationOptions {
        stop_time: Some(stop),
        step_size: Some(step),
        ..SimulationOptions::default()
    }
}

#[test]
fn lag_step_response_matches_the_closed_form_on_the_grid() {
    let dir = tempfile::tempdir().unwrap();
    let system = lag_with(dir.path(), &[("u", "1"), ("a", "-2"), ("b", "2")]);
    let h = 0.01;
    let result = simulate(&system, &options(1.0, h)).unwrap();
    assert!(result.completed(), "{:?}", result.stop);
    assert_eq!(result.steps, 100);
    assert_eq!(result.rows(), 101);
    assert_eq!(result.names(), ["y", "steps", "positive"]);
    let time = result.time();
    let y = result.column("y").unwrap();
    let steps = result.column("steps").unwrap();
    let positive = result.column("positive").unwrap();
    for (n, ((t, y), s)) in time.iter().zip(&y).zip(&steps).enumerate() {
        // The grid is t_0 + n h, not an accumulated sum.
        assert_eq!(t.to_bits(), (n as f64 * h).to_bits());
        // x' = -2 x + 2 u, u = 1, x(0) = 0: exact zero-order-hold solution.
        let exact = 1.0 - (-2.0 * t).exp();
        assert!((y - exact).abs() < 1e-12, "t={t}: {y} vs {exact}");
        assert_eq!(*s, n as f64);
    }
    assert_eq!(positive[0], 0.0);
    assert!(positive[1..].iter().all(|&p| p == 1.0));
}

#[test]
fn archive_and_folder_give_identical_results() {
    let dir = tempfile::tempdir().unwrap();
    let (lag_fmu, _) = common::fixture_archives(dir.path());
    let folder = System::open(&dir.path().join("src/LinearLag"), None).unwrap();
    let archive = System::open(&lag_fmu, None).unwrap();
    let mut a = folder;
    let mut b = archive;
    for s in [&mut a, &mut b] {
        s.apply_settings(&[("u".into(), "0.5".into()), ("x0".into(), "2".into())])
            .unwrap();
    }
    let ra = simulate(&a, &options(0.3, 0.001)).unwrap();
    let rb = simulate(&b, &options(0.3, 0.001)).unwrap();
    assert_eq!(ra.column("y").unwrap(), rb.column("y").unwrap());
    // x0 = 2 decays towards u = 0.5.
    let y = ra.column("y").unwrap();
    assert_eq!(y[0], 2.0);
    assert!(y.windows(2).all(|w| w[1] < w[0]));
}

/// The lag with discard_at = 0.5 s: it warns, discards and terminates there.
fn lag_discarding_at_half(dir: &std::path::Path) -> System {
    lag_with(dir, &[("discard_at", "0.5")])
}

#[test]
fn discard_with_terminated_ends_the_run_at_the_last_good_point() {
    let dir = tempfile::tempdir().unwrap();
    let result = simulate(&lag_discarding_at_half(dir.path()), &options(1.0, 0.1)).unwrap();
    match &result.stop {
        StopReason::Terminated { component, time } => {
            assert_eq!(component, "LinearLag");
            assert!((time - 0.5).abs() < 1e-12);
        }
        other => panic!("unexpected stop {other:?}"),
    }
    assert_eq!(result.steps, 5);
    let last = *result.time().last().unwrap();
    assert!((last - 0.5).abs() < 1e-12, "{last}");
}

/// Issue 15 (`short_step`'s `time > t` -> `>=` survived): a lone FMU that terminates at the
/// communication point itself (last successful time = t) has that point once, not twice.
#[test]
fn issue_15_a_lone_fmu_terminated_on_the_grid_records_its_last_point_once() {
    let dir = tempfile::tempdir().unwrap();
    let result = simulate(&lag_discarding_at_half(dir.path()), &options(1.0, 0.1)).unwrap();
    assert_eq!(result.rows(), 6, "{:?}", result.time());
    assert!(
        result.time().windows(2).all(|w| w[1] > w[0]),
        "{:?}",
        result.time()
    );
}

/// A lone lag that ends the simulation inside a step (discard_at = 0.55 s on a 0.1 s grid)
/// has its last point read and recorded where it stopped, as fmpy does (issue 12, item 11):
/// y(0.55) of the step response x' = -x + u, u = 1, is 1 - exp(-0.55).
#[test]
fn issue_15_a_lone_fmu_terminated_inside_a_step_records_where_it_stopped() {
    let dir = tempfile::tempdir().unwrap();
    let system = lag_with(dir.path(), &[("discard_at", "0.55"), ("u", "1")]);
    let result = simulate(&system, &options(1.0, 0.1)).unwrap();
    match &result.stop {
        StopReason::Terminated { time, .. } => assert!((time - 0.55).abs() < 1e-12, "{time}"),
        other => panic!("unexpected stop {other:?}"),
    }
    let time = result.time();
    assert_eq!(time.len(), 7, "{time:?}");
    assert!((time[6] - 0.55).abs() < 1e-12, "{time:?}");
    let y = *result.column("y").unwrap().last().unwrap();
    let exact = 1.0 - (-0.55f64).exp();
    assert!((y - exact).abs() < 1e-12, "{y} vs {exact}");
}

/// Issue 15 (`finish`'s `messages_left_off +=` survived): a lag that warns at each of its 150
/// steps has all 150 counted, the first 100 kept in the result, and 50 left off.
#[test]
fn issue_15_messages_past_what_an_instance_keeps_are_counted_as_left_off() {
    let dir = tempfile::tempdir().unwrap();
    let system = lag_with(dir.path(), &[("warn_from", "0")]);
    let result = simulate(&system, &options(1.5, 0.01)).unwrap();
    assert_eq!(result.warnings, 150);
    assert_eq!(result.messages.len(), 100);
    assert_eq!(result.messages_left_off, 50);
    assert!(
        result.messages[0].contains("past warn_from"),
        "{}",
        result.messages[0]
    );
}

/// The result counts the FMU's warnings and errors: the lag warns once when it reaches
/// discard_at and terminates, with no error.
#[test]
fn issue_15_the_result_counts_the_warnings_and_errors_logged() {
    let dir = tempfile::tempdir().unwrap();
    let result = simulate(&lag_discarding_at_half(dir.path()), &options(1.0, 0.1)).unwrap();
    assert_eq!(
        (result.warnings, result.errors),
        (1, 0),
        "{:?}",
        result.messages
    );
    let clean = System::open(&common::lag_folder(dir.path()), None).unwrap();
    let result = simulate(&clean, &options(1.0, 0.1)).unwrap();
    assert_eq!(
        (result.warnings, result.errors),
        (0, 0),
        "{:?}",
        result.messages
    );
}

/// A run that ended before its stop time is not completed; the real-time factor is the
/// time simulated (from the start to the last point recorded) over the wall-clock time.
#[test]
fn issue_15_a_terminated_run_is_not_completed_and_its_speed_counts_what_ran() {
    let dir = tempfile::tempdir().unwrap();
    let o = SimulationOptions {
        start_time: Some(0.2),
        ..options(1.0, 0.1)
    };
    let mut result = simulate(&lag_discarding_at_half(dir.path()), &o).unwrap();
    assert!(!result.completed(), "{:?}", result.stop);
    // From 0.2 s to 0.5 s (the run stopped there) in a wall time of 0.25 s.
    result.wall_time = std::time::Duration::from_millis(250);
    let factor = result.real_time_factor();
    assert!((factor - 1.2).abs() < 1e-12, "{factor}");
}

#[test]
fn csv_has_a_time_column_and_one_column_per_variable() {
    let dir = tempfile::tempdir().unwrap();
    let mut system = System::open(&common::lag_folder(dir.path()), None).unwrap();
    system.apply_settings(&[("u".into(), "1".into())]).unwrap();
    let mut o = options(0.02, 0.01);
    o.outputs = Some(vec![
        "y".into(),
        "steps".into(),
        "positive".into(),
        "a".into(),
    ]);
    let result = simulate(&system, &o).unwrap();
    let csv = dir.path().join("out.csv");
    result.write_csv(&csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "\"time\",\"y\",\"steps\",\"positive\",\"a\"");
    // Booleans as fmpy writes them (issue 12, item 13).
    assert_eq!(lines[1], "0,0,0,False,-1");
    let fields: Vec<&str> = lines[2].split(',').collect();
    assert_eq!(fields[0], "0.01");
    let y: f64 = fields[1].parse().unwrap();
    assert_eq!(y, 1.0 - (-0.01f64).exp());
    assert_eq!(&fields[2..], ["1", "True", "-1"]);
    assert_eq!(lines.len(), 4);
}

/// The missing-binary error lists the platforms the FMU does ship, sorted, and only
/// folders (a stray file under binaries/ is no platform).
#[test]
fn issue_15_missing_binary_names_the_platforms_shipped() {
    let dir = tempfile::tempdir().unwrap();
    let folder = common::fmu_folder(
        dir.path(),
        "OtherPlatforms",
        &common::lag_xml(),
        None,
        "LinearLag",
    );
    let binaries = folder.join("binaries");
    for platform in ["win64", "darwin64"] {
        std::fs::create_dir_all(binaries.join(platform)).unwrap();
    }
    std::fs::write(binaries.join("README.txt"), "not a platform").unwrap();
    let mut expected = vec!["darwin64".to_string(), "win64".to_string()];
    if binaries.join("linux64").is_dir() {
        expected.push("linux64".into());
    }
    expected.sort();
    let system = System::open(&folder, None).unwrap();
    match simulate(&system, &options(1.0, 0.1)).unwrap_err() {
        Error::MissingBinary { available, .. } => assert_eq!(available, expected),
        other => panic!("expected a missing binary, got {other}"),
    }
}

#[test]
fn missing_binary_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let folder = common::fmu_folder(
        dir.path(),
        "NoBinary",
        &common::lag_xml(),
        None,
        "LinearLag",
    );
    let system = System::open(&folder, None).unwrap();
    let err = simulate(&system, &options(1.0, 0.1)).unwrap_err();
    assert!(matches!(err, Error::MissingBinary { .. }), "{err}");
    assert!(
        err.to_string().contains("binaries/linux64/LinearLag.so"),
        "{err}"
    );
}

#[test]
fn missing_function_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let folder = common::fmu_folder(
        dir.path(),
        "NoDoStep",
        &common::lag_xml(),
        Some("linear_no_dostep"),
        "LinearLag",
    );
    let system = System::open(&folder, None).unwrap();
    match simulate(&system, &options(1.0, 0.1)) {
        Err(Error::MissingFunction { function, .. }) => assert_eq!(function, "fmi2DoStep"),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn corrupt_binary_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let folder = common::lag_folder(dir.path());
    std::fs::write(
        folder.join("binaries/linux64/LinearLag.so"),
        b"not a library",
    )
    .unwrap();
    let system = System::open(&folder, None).unwrap();
    let err = simulate(&system, &options(1.0, 0.1)).unwrap_err();
    assert!(matches!(err, Error::LoadLibrary { .. }), "{err}");
}

#[test]
fn wrong_guid_fails_instantiation_with_the_fmus_own_message() {
    let dir = tempfile::tempdir().unwrap();
    let xml = common::lag_xml().replace(common::LAG_GUID, "{00000000-0000-0000-0000-000000000000}");
    let folder = common::fmu_folder(
        dir.path(),
        "WrongGuid",
        &xml,
        Some("linear_lag"),
        "LinearLag",
    );
    let system = System::open(&folder, None).unwrap();
    match simulate(&system, &options(1.0, 0.1)) {
        Err(Error::InstantiateFailed { log, .. }) => {
            // The message went through the variadic logger shim with its %s arguments.
            let joined = log.join("\n");
            assert!(
                joined.contains(&format!("expected {} but was {{00000000", common::LAG_GUID)),
                "{joined}"
            );
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn fmu_archive_without_model_description_or_not_a_zip_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let not_zip = dir.path().join("broken.fmu");
    std::fs::write(&not_zip, b"PK but not really").unwrap();
    let err = System::open(&not_zip, None).unwrap_err();
    assert!(matches!(err, Error::Archive { .. }), "{err}");
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("binaries")).unwrap();
    let err = System::open(&empty, None).unwrap_err();
    assert!(err.to_string().contains("no modelDescription.xml"), "{err}");
}

#[test]
fn settings_are_checked_against_the_model_description() {
    let dir = tempfile::tempdir().unwrap();
    let mut system = System::open(&common::lag_folder(dir.path()), None).unwrap();
    let err = system
        .apply_settings(&[("nope".into(), "1".into())])
        .unwrap_err();
    assert!(matches!(err, Error::UnknownVariable { .. }), "{err}");
    let err = system
        .apply_settings(&[("y".into(), "1".into())])
        .unwrap_err();
    assert!(err.to_string().contains("settable"), "{err}");
    let err = system
        .apply_settings(&[("a".into(), "fast".into())])
        .unwrap_err();
    assert!(err.to_string().contains("expected a real number"), "{err}");
    let mut o = options(1.0, 0.1);
    // A String can be recorded (issue 12, item 13).
    o.outputs = Some(vec!["label".into()]);
    let labels = simulate(&system, &o).unwrap().text_column("label").unwrap();
    assert_eq!(labels.len(), 11);
    assert!(labels.iter().all(|l| l == "lag"), "{labels:?}");
    o.outputs = Some(vec!["z".into()]);
    assert!(matches!(
        simulate(&system, &o),
        Err(Error::UnknownVariable { .. })
    ));
    let o = options(1.0, -0.1);
    assert!(matches!(
        simulate(&system, &o),
        Err(Error::InvalidExperiment { .. })
    ));
}

/// Issue 12, item 13: a String variable is recorded and written as it is; Booleans are
/// written `True`/`False`, as fmpy's `write_csv` writes a NumPy bool.
#[test]
fn issue_12_strings_are_recorded_and_booleans_written_as_fmpy_does() {
    let dir = tempfile::tempdir().unwrap();
    let mut system = System::open(&common::lag_folder(dir.path()), None).unwrap();
    system.apply_settings(&[("u".into(), "1".into())]).unwrap();
    let mut o = options(0.01, 0.01);
    o.outputs = Some(vec!["label".into(), "positive".into()]);
    let result = simulate(&system, &o).unwrap();
    assert_eq!(result.column("label"), None);
    assert_eq!(result.text_column("label").unwrap(), ["lag", "lag"]);
    let csv = dir.path().join("out.csv");
    result.write_csv(&csv).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(
        text,
        "\"time\",\"label\",\"positive\"\n0,lag,False\n0.01,lag,True\n"
    );
}

/// Issue 12, item 9: a `<Derivatives>` dependency on a parameter (BouncingBall's) is a
/// warning of the model description; the FMU opens and runs.
#[test]
fn issue_12_derivatives_structure_never_stops_a_run() {
    let dir = tempfile::tempdir().unwrap();
    let xml =
        std::fs::read_to_string(common::fixtures().join("structure/derivative_on_parameter.xml"))
            .unwrap();
    let folder = common::fmu_folder(dir.path(), "Lag", &xml, Some("linear_lag"), "LinearLag");
    let system = System::open(&folder, None).unwrap();
    let warnings = system.structure_warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("LinearLag: ModelStructure/Derivatives"),
        "{warnings:?}"
    );
    let result = simulate(&system, &options(0.1, 0.01)).unwrap();
    assert!(result.completed(), "{:?}", result.stop);
    assert_eq!(result.rows(), 11);
}

/// Issue 15 (`step_outcome`'s `status ok && terminated != 0` -> `||` survived: the test
/// lag always terminated when it discarded): a step longer than the lag's max_step is
/// discarded without terminating; a fixed-step master cannot retry it shorter, so the run
/// ends at the point the step started from, as Discarded, not Terminated.
#[test]
fn issue_15_a_discard_without_terminating_ends_the_run_as_discarded() {
    let dir = tempfile::tempdir().unwrap();
    let system = lag_with(dir.path(), &[("max_step", "0.05")]);
    let result = simulate(&system, &options(1.0, 0.1)).unwrap();
    match &result.stop {
        StopReason::Discarded {
            component,
            time,
            last_successful_time,
        } => {
            assert_eq!(component, "LinearLag");
            assert_eq!(*time, 0.0);
            assert_eq!(*last_successful_time, Some(0.0));
        }
        other => panic!("unexpected stop {other:?}"),
    }
    assert_eq!(result.rows(), 1);
    assert!(!result.completed());
}
