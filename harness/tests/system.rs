//! Systems from SSP descriptions: ordering by direct feedthrough, Gauss-Seidel and Jacobi
//! against recurrences computed here, `.ssp` archives, and every malformed system as a
//! clear error.
mod common;

use std::path::{Path, PathBuf};

use dualv_harness::model_description::Error as DescriptionError;
use dualv_harness::order::gauss_seidel_order;
use dualv_harness::{simulate, Algorithm, Error, SimulationOptions, System};

/// A temp dir with both fixture FMUs, lag.ssv and the named SSD fixture.
fn setup(ssd: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    common::fixture_archives(dir.path());
    let src = common::fixtures().join("ssd");
    std::fs::copy(src.join("lag.ssv"), dir.path().join("lag.ssv")).unwrap();
    let path = dir.path().join(format!("{ssd}.ssd"));
    std::fs::copy(src.join(format!("{ssd}.ssd")), &path).unwrap();
    (dir, path)
}

/// The default run of the system at `path` (an SSD or an .ssp archive).
fn run(path: &Path) -> dualv_harness::SimulationResult {
    simulate(
        &System::open(path, None).unwrap(),
        &SimulationOptions::default(),
    )
    .unwrap()
}

/// `dir/pack/` holding the SSD at `path` as an .ssp's SystemStructure.ssd, to fill.
fn pack_of(dir: &Path, path: &Path) -> PathBuf {
    let pack = dir.join("pack");
    std::fs::create_dir_all(&pack).unwrap();
    std::fs::copy(path, pack.join("SystemStructure.ssd")).unwrap();
    pack
}

fn open(ssd: &str) -> Result<System, Error> {
    let (_dir, path) = setup(ssd);
    System::open(&path, None)
}

#[test]
fn feedback_system_is_read_with_parameters_from_the_ssd_and_the_ssv() {
    let (_dir, path) = setup("feedback");
    let system = System::open(&path, None).unwrap();
    assert_eq!(system.name, "Feedback");
    assert_eq!(system.components.len(), 2);
    assert_eq!(system.connections.len(), 2);
    assert_eq!(system.default_step_size, Some(0.01));
    assert_eq!(system.default_stop_time, Some(1.0));
    let lag = &system.components[1];
    assert_eq!(lag.name, "lag");
    assert_eq!(lag.start_values.len(), 2);
    assert!(
        lag.start_values[0].origin.ends_with("lag.ssv:5"),
        "{}",
        lag.start_values[0].origin
    );
    // The gain feeds u through to y, so it must follow the lag that drives it.
    assert_eq!(gauss_seidel_order(&system).unwrap(), vec![1, 0]);
    assert_eq!(
        system.qualified_name(system.lookup("lag.y").unwrap()),
        "lag.y"
    );
    assert!(system.lookup("y").is_none());
}

#[test]
fn gauss_seidel_feedback_follows_the_sampled_recurrence() {
    let (_dir, path) = setup("feedback");
    let system = System::open(&path, None).unwrap();
    let result = simulate(&system, &SimulationOptions::default()).unwrap();
    assert!(result.completed());
    assert_eq!(result.steps, 100);
    let h: f64 = 0.01;
    let x = result.column("lag.y").unwrap();
    let g = result.column("gain.y").unwrap();
    // The lag sees u_n = gain.y(t_n) = -x_n: x_{n+1} = e^{-h} x_n - (1 - e^{-h}) x_n.
    let mut expected = 1.0f64;
    for n in 0..=100 {
        assert_near(n, x[n], expected, 1e-13);
        // The gain, stepped after the lag, outputs -x at the same point.
        assert_eq!(g[n], -x[n]);
        expected = (-h).exp() * expected - (1.0 - (-h).exp()) * expected;
    }
    // And the sampled loop stays near the continuous x' = -2x.
    assert!((x[100] - (-2.0f64).exp()).abs() < 2e-3);
}

#[test]
fn jacobi_feedback_sees_every_output_one_step_late() {
    let (_dir, path) = setup("feedback");
    let system = System::open(&path, None).unwrap();
    let options = SimulationOptions {
        algorithm: Algorithm::Jacobi,
        ..SimulationOptions::default()
    };
    let result = simulate(&system, &options).unwrap();
    let x = result.column("lag.y").unwrap();
    let g = result.column("gain.y").unwrap();
    let e = (-0.01f64).exp();
    // u_0 = -x_0, u_n = gain.y(t_n) = -x_{n-1}.
    let mut xs = vec![1.0f64];
    let mut gs = vec![-1.0f64];
    for n in 0..100 {
        let u = gs[n];
        xs.push(e * xs[n] + (1.0 - e) * u);
        gs.push(-xs[n]);
    }
    for n in 0..=100 {
        assert!((x[n] - xs[n]).abs() < 1e-13, "n={n}");
        assert!((g[n] - gs[n]).abs() < 1e-13, "n={n}");
    }
}

#[test]
fn ssp_archive_runs_like_the_ssd_beside_its_fmus() {
    let (dir, path) = setup("feedback");
    // An .ssp holds SystemStructure.ssd at its root, here with the FMUs beside it.
    let pack = pack_of(dir.path(), &path);
    for f in ["LinearLag.fmu", "LinearGain.fmu", "lag.ssv"] {
        std::fs::copy(dir.path().join(f), pack.join(f)).unwrap();
    }
    let ssp = common::zip_folder(&pack, &dir.path().join("feedback.ssp"));
    assert_eq!(run(&path).column("lag.y"), run(&ssp).column("lag.y"));
}

/// Issue 15: an .ssp archive whose components are FMU folders, not .fmu archives, runs
/// like the SSD beside its FMUs: the FMUs are loaded from the archive's extraction, which
/// must live as long as the system (dropping it with the parsing deleted the folders).
#[test]
fn issue_15_an_ssp_archive_of_fmu_folders_runs_from_its_extraction() {
    let (dir, path) = setup("feedback");
    let pack = pack_of(dir.path(), &path);
    std::fs::copy(dir.path().join("lag.ssv"), pack.join("lag.ssv")).unwrap();
    common::fmu_folder(
        &pack,
        "LinearLag.fmu",
        &common::lag_xml(),
        Some("linear_lag"),
        "LinearLag",
    );
    let gain_xml = common::gain_xml();
    common::fmu_folder(
        &pack,
        "LinearGain.fmu",
        &gain_xml,
        Some("linear_gain"),
        "LinearGain",
    );
    let ssp = common::zip_folder(&pack, &dir.path().join("folders.ssp"));
    let b = run(&ssp);
    assert!(b.completed(), "{:?}", b.stop);
    assert_eq!(run(&path).column("lag.y"), b.column("lag.y"));
}

/// Issue 15: `pack-ssp` (write_archive) puts the SSD at the archive's root and the
/// resources under resources/: the archive runs like the SSD beside its files, and an SSD
/// that does not parse is refused without writing one.
#[test]
fn issue_15_a_written_ssp_archive_runs_like_its_ssd() {
    let (dir, path) = setup("feedback");
    let text = std::fs::read_to_string(&path).unwrap();
    let packed = text.replace("source=\"", "source=\"resources/");
    assert_ne!(packed, text);
    let ssd = dir.path().join("packed.ssd");
    std::fs::write(&ssd, packed).unwrap();
    // As the SSD reads them: beside it, under resources/.
    std::fs::create_dir_all(dir.path().join("resources")).unwrap();
    let resources: Vec<PathBuf> = ["LinearLag.fmu", "LinearGain.fmu", "lag.ssv"]
        .iter()
        .map(|f| {
            let placed = dir.path().join("resources").join(f);
            std::fs::copy(dir.path().join(f), &placed).unwrap();
            placed
        })
        .collect();
    let out = dir.path().join("written.ssp");
    dualv_harness::ssp::write_archive(&ssd, &resources, &out).unwrap();
    let b = run(&out);
    assert!(b.completed(), "{:?}", b.stop);
    assert_eq!(run(&path).column("lag.y"), b.column("lag.y"));

    let broken = dir.path().join("broken.ssd");
    std::fs::write(&broken, "<ssd:SystemStructureDescription").unwrap();
    let refused = dir.path().join("refused.ssp");
    assert!(dualv_harness::ssp::write_archive(&broken, &resources, &refused).is_err());
    assert!(!refused.exists());
}

#[test]
fn fmu_dir_overrides_where_component_sources_are_found() {
    let (dir, _) = setup("feedback");
    let elsewhere = tempfile::tempdir().unwrap();
    let ssd = elsewhere.path().join("feedback.ssd");
    std::fs::copy(dir.path().join("feedback.ssd"), &ssd).unwrap();
    std::fs::copy(dir.path().join("lag.ssv"), elsewhere.path().join("lag.ssv")).unwrap();
    assert!(System::open(&ssd, None).is_err());
    let system = System::open(&ssd, Some(dir.path())).unwrap();
    assert_eq!(system.components.len(), 2);
}

/// The fixture, the element its error names, and a phrase of the message.
const INVALID: &[(&str, &str, &str)] = &[
    (
        "unknown_variable",
        "Connection lag.y -> gain.v",
        "has no variable \"v\"",
    ),
    (
        "type_mismatch",
        "Connection lag.steps -> gain.u",
        "type mismatch: Integer output",
    ),
    (
        "connector_type_mismatch",
        "Connector \"y\"",
        "type mismatch: the connector is Integer",
    ),
    (
        "unknown_component",
        "Connection lag.y -> gian.u",
        "no component named \"gian\"",
    ),
    (
        "into_output",
        "Connection lag.y -> gain.y",
        "a connection ends at an input",
    ),
    (
        "parameter_type_mismatch",
        "Parameter \"d\"",
        "type mismatch",
    ),
    ("missing_fmu", "Component \"lag\"", "no FMU at"),
];

#[test]
fn every_invalid_system_is_refused_naming_the_element() {
    for (name, element, phrase) in INVALID {
        match open(name) {
            Ok(_) => panic!("{name}: accepted"),
            Err(Error::SystemDescription {
                element: e,
                message,
                ..
            }) => {
                assert!(e.contains(element), "{name}: {e:?} lacks {element:?}");
                assert!(
                    message.contains(phrase),
                    "{name}: {message:?} lacks {phrase:?}"
                );
            }
            Err(other) => panic!("{name}: unexpected {other}"),
        }
    }
}

#[test]
fn malformed_ssd_reports_the_line() {
    match open("malformed") {
        Err(Error::Description(DescriptionError::XmlSyntax { line, .. })) => {
            assert_eq!(line, 40)
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn algebraic_loop_is_reported_with_its_variables() {
    let system = open("algebraic_loop").unwrap();
    for algorithm in [Algorithm::GaussSeidel, Algorithm::Jacobi] {
        let options = SimulationOptions {
            algorithm,
            ..SimulationOptions::default()
        };
        match simulate(&system, &options) {
            Err(Error::AlgebraicLoop { cycle }) => {
                assert_eq!(cycle.len(), 4, "{cycle:?}");
                for v in ["lag.y", "gain.u", "gain.y", "lag.u"] {
                    assert!(cycle.iter().any(|c| c == v), "{cycle:?} lacks {v}");
                }
            }
            other => panic!("unexpected {other:?}"),
        }
    }
}

#[test]
fn command_line_settings_override_the_ssd() {
    let (_dir, path) = setup("feedback");
    let mut system = System::open(&path, None).unwrap();
    system
        .apply_settings(&[("lag.x0".into(), "2".into())])
        .unwrap();
    let result = simulate(&system, &SimulationOptions::default()).unwrap();
    assert_eq!(result.column("lag.y").unwrap()[0], 2.0);
    let _ = Path::new("");
}

/// Issue 15 (`short_step`'s `time > t && instances.len() == 1` with `||` survived): in a
/// system, an FMU that ends the simulation inside a step (the lag at 0.555 s, in the step
/// from 0.55 s of the 0.01 s grid) does not have its outputs read past t: the others stand
/// at t, and a row holds one instant. The run ends on the last communication point.
#[test]
fn issue_15_an_fmu_terminated_inside_a_step_of_a_system_ends_it_on_the_grid() {
    let (_dir, path) = setup("feedback");
    let mut system = System::open(&path, None).unwrap();
    system
        .apply_settings(&[("lag.discard_at".into(), "0.555".into())])
        .unwrap();
    let result = simulate(&system, &SimulationOptions::default()).unwrap();
    match &result.stop {
        dualv_harness::StopReason::Terminated { component, time } => {
            assert_eq!(component, "lag");
            assert!((time - 0.555).abs() < 1e-12, "{time}");
        }
        other => panic!("unexpected stop {other:?}"),
    }
    let time = result.time();
    assert_eq!(time.len(), 56, "{:?}", &time[50..]);
    assert!(
        (result.end_time() - 0.55).abs() < 1e-12,
        "{}",
        result.end_time()
    );
}

/// The feedback system with the lag's y in unit `lag_y` and the gain's u in unit `gain_u`,
/// both declared by `units` (the `<Unit>` elements), opened.
fn feedback_with_units(
    dir: &tempfile::TempDir,
    path: &Path,
    units: &str,
    lag_y: &str,
    gain_u: &str,
) -> Result<System, Error> {
    let with_unit = |xml: String, variable: &str, unit: &str| {
        let xml = xml.replacen("<UnitDefinitions>", &format!("<UnitDefinitions>{units}"), 1);
        let declared = format!("name=\"{variable}\" valueReference=");
        let at = xml.find(&declared).unwrap();
        let real = at + xml[at..].find("<Real").unwrap();
        format!("{}<Real unit=\"{unit}\"{}", &xml[..real], &xml[real + 5..])
    };
    let src = dir.path().join("units");
    let lag = with_unit(common::lag_xml(), "y", lag_y);
    let gain = with_unit(common::gain_xml(), "u", gain_u);
    let lag = common::fmu_folder(&src, "LinearLag", &lag, Some("linear_lag"), "LinearLag");
    let gain = common::fmu_folder(&src, "LinearGain", &gain, Some("linear_gain"), "LinearGain");
    common::zip_folder(&lag, &dir.path().join("LinearLag.fmu"));
    common::zip_folder(&gain, &dir.path().join("LinearGain.fmu"));
    System::open(path, None)
}

/// The connection into the gain (its u), of a system opened by `feedback_with_units`.
fn into_gain(system: &System) -> (f64, f64) {
    let c = system
        .connections
        .iter()
        .find(|c| c.to.component == 0)
        .unwrap();
    (c.factor, c.offset)
}

/// The feedback loop with the lag's y in millimetres and the gain's u in metres: the
/// connection converts (factor 0.001), which the master applies on its Set (issue 13: the
/// Reals that need no conversion are moved straight from the slots, these must not be).
#[test]
fn issue_13_a_converted_connection_is_scaled_at_every_point() {
    let (dir, path) = setup("feedback");
    let units = "\n    <Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>\n    \
                 <Unit name=\"mm\"><BaseUnit m=\"1\" factor=\"0.001\"/></Unit>";
    let system = feedback_with_units(&dir, &path, units, "mm", "m").unwrap();
    assert_eq!(into_gain(&system), (0.001, 0.0));

    let result = simulate(&system, &SimulationOptions::default()).unwrap();
    assert!(result.completed());
    let x = result.column("lag.y").unwrap();
    let g = result.column("gain.y").unwrap();
    // The gain (d = -1) sees u = 0.001 x; the lag sees u = gain.y (no units).
    let e = (-0.01f64).exp();
    let mut expected = 1.0f64;
    for n in 0..=100 {
        assert_near(n, x[n], expected, 1e-13);
        assert_near(n, g[n], -0.001 * x[n], 1e-16);
        expected = e * expected + (1.0 - e) * (-0.001 * expected);
    }
}

/// Issue 15 (`unit_conversion`'s `ff / tf` and `(fo - to) / tf` as `*` or `%` survived, as
/// the one tested target unit had factor 1): degrees Celsius into degrees Fahrenheit, both
/// declared on kelvin with a factor and an offset, is F = 1.8 C + 32.
#[test]
fn issue_15_a_conversion_between_two_offset_units_is_the_textbook_one() {
    let (dir, path) = setup("feedback");
    let units = "\n    <Unit name=\"degC\"><BaseUnit K=\"1\" offset=\"273.15\"/></Unit>\n    \
                 <Unit name=\"degF\"><BaseUnit K=\"1\" factor=\"0.5555555555555556\" \
                 offset=\"255.3722222222222\"/></Unit>";
    let system = feedback_with_units(&dir, &path, units, "degC", "degF").unwrap();
    let (factor, offset) = into_gain(&system);
    assert!((factor - 1.8).abs() < 1e-12, "factor {factor}");
    assert!((offset - 32.0).abs() < 1e-9, "offset {offset}");
}

/// Issue 15 (`unit_conversion`'s guard on the base units -> true survived): a length cannot
/// feed a mass, and the error names both units.
#[test]
fn issue_15_units_of_different_dimensions_are_refused() {
    let (dir, path) = setup("feedback");
    let units = "\n    <Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>\n    \
                 <Unit name=\"kg\"><BaseUnit kg=\"1\"/></Unit>";
    let message = match feedback_with_units(&dir, &path, units, "m", "kg") {
        Err(e) => e.to_string(),
        Ok(system) => panic!("m into s accepted: {:?}", into_gain(&system)),
    };
    assert!(
        message.contains("unit mismatch")
            && message.contains("\"m\"")
            && message.contains("\"kg\""),
        "{message}"
    );
}

/// `actual` within `tolerance` of `expected` at communication point `n`.
fn assert_near(n: usize, actual: f64, expected: f64, tolerance: f64) {
    assert!(
        (actual - expected).abs() < tolerance,
        "n={n}: {actual} vs {expected}"
    );
}
