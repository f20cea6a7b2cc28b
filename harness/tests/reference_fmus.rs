//! Every Reference FMU of the Modelica Association (FMI 2.0 CS builds, written by no one
//! here) run through the harness and compared with its own reference result
//! `<Model>_out.csv`, on the reference's grid (issue 12, "the harness as a master for any
//! FMU"). The folder is `../shared/peers/reference-fmus` from the repository root (CI
//! clones the repository beside a copy of `shared/`); the tests fail when it is absent.
//!
//! Tolerances: the reference results were made by the same binaries on the same grid
//! t_n = t_0 + n h. Each FMU integrates with its own fixed-step solver (forward Euler
//! inside `fmi2DoStep`, or none: Feedthrough, Resource, Stair are algebraic or discrete),
//! so the harness and the reference tool make the same floating-point operations on the
//! same inputs and agree to the bit. The tolerance allows only a few ulps of the values
//! over the run (`RELATIVE`), which a different time rounding at a communication point
//! could cost; a master that is off by one step is off by a whole solver step (10 % of
//! x for Dahlquist at h = 0.1), millions of times more.
use std::path::{Path, PathBuf};

use dualv_harness::plan::Plan;
use dualv_harness::{simulate, SimulationOptions, SimulationResult, StopReason, System};

/// Values agree to within this relative error (and `ABSOLUTE` near zero).
const RELATIVE: f64 = 1e-12;
/// The absolute floor of the comparison, for values near zero.
const ABSOLUTE: f64 = 1e-12;

fn reference_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/peers/reference-fmus");
    assert!(
        dir.join("README.md").is_file(),
        "the Reference FMUs are not at {} (../shared/peers/reference-fmus from the \
         repository root): the test needs them",
        dir.display()
    );
    dir
}

/// A reference result: header names and rows of cells.
struct Reference {
    names: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Reference {
    fn read(model: &str) -> Self {
        let path = reference_dir().join(format!("{model}_out.csv"));
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines = text.lines().filter(|l| !l.trim().is_empty());
        let cells = |l: &str| -> Vec<String> {
            l.split(',')
                .map(|c| c.trim().trim_matches('"').to_string())
                .collect()
        };
        let names = cells(lines.next().unwrap());
        Reference {
            names,
            rows: lines.map(cells).collect(),
        }
    }

    fn time(&self, row: usize) -> f64 {
        self.rows[row][0].parse().unwrap()
    }
}

/// A cell as a number: Booleans as 1 or 0, whichever way they are spelled.
fn number(cell: &str) -> Option<f64> {
    match cell {
        "true" | "True" => Some(1.0),
        "false" | "False" => Some(0.0),
        c => c.parse().ok(),
    }
}

fn close(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= ABSOLUTE + RELATIVE * a.abs().max(b.abs())
}

/// Runs `model` on its reference's grid (h from the first two rows, the stop time from
/// `stop` or the last row), recording every reference column the FMU has.
fn run(model: &str, stop: Option<f64>) -> (Reference, SimulationResult, Vec<String>) {
    let reference = Reference::read(model);
    let system = System::open(&reference_dir().join(format!("{model}.fmu")), None).unwrap();
    let compared: Vec<String> = reference.names[1..]
        .iter()
        .filter(|n| system.lookup(n).is_some())
        .cloned()
        .collect();
    let last = reference.rows.len() - 1;
    let step = reference.time(1) - reference.time(0);
    let options = SimulationOptions {
        start_time: Some(reference.time(0)),
        stop_time: Some(stop.unwrap_or(reference.time(last))),
        step_size: Some(step),
        outputs: Some(compared.clone()),
        ..SimulationOptions::default()
    };
    let result = simulate(&system, &options).unwrap();
    (reference, result, compared)
}

/// Row by row, column by column: the same times, the same values (see `RELATIVE`).
fn assert_matches(
    model: &str,
    reference: &Reference,
    result: &SimulationResult,
    compared: &[String],
) {
    assert!(!compared.is_empty(), "{model}: no column to compare");
    let time = result.time();
    assert_eq!(time.len(), reference.rows.len(), "{model}: rows");
    for (row, t) in time.iter().enumerate() {
        assert!(close(*t, reference.time(row)), "{model} row {row}: t = {t}");
    }
    for name in compared {
        let column = reference.names.iter().position(|n| n == name).unwrap();
        let expected = reference.rows.iter().map(|r| r[column].as_str());
        if let Some(texts) = result.text_column(name) {
            for (row, (ours, theirs)) in texts.iter().zip(expected).enumerate() {
                assert_eq!(ours, theirs, "{model}.{name} row {row}");
            }
            continue;
        }
        let ours = result.column(name).unwrap();
        for (row, (v, theirs)) in ours.iter().zip(expected).enumerate() {
            let r = number(theirs).unwrap();
            assert!(
                close(*v, r),
                "{model}.{name} at t = {}: {v} but the reference has {r}",
                time[row]
            );
        }
    }
}

#[test]
fn dahlquist_matches_its_reference_result() {
    let (reference, result, compared) = run("Dahlquist", None);
    assert!(result.completed(), "{:?}", result.stop);
    assert_matches("Dahlquist", &reference, &result, &compared);
}

#[test]
fn van_der_pol_matches_its_reference_result() {
    let (reference, result, compared) = run("VanDerPol", None);
    assert!(result.completed(), "{:?}", result.stop);
    assert_eq!(compared, ["x0", "x1"]);
    assert_matches("VanDerPol", &reference, &result, &compared);
}

/// The FMI 3 reference has more columns than the FMI 2 build: the common ones, Strings
/// and Booleans among them, are compared.
#[test]
fn feedthrough_matches_its_reference_result() {
    let (reference, result, compared) = run("Feedthrough", None);
    assert!(result.completed(), "{:?}", result.stop);
    for name in [
        "Float64_continuous_output",
        "Boolean_output",
        "String_output",
    ] {
        assert!(compared.iter().any(|c| c == name), "{compared:?}");
    }
    assert_matches("Feedthrough", &reference, &result, &compared);
}

/// Resource reads its output from a file in its resources folder: the resource URI the
/// harness passes is right.
#[test]
fn resource_matches_its_reference_result() {
    let (reference, result, compared) = run("Resource", None);
    assert!(result.completed(), "{:?}", result.stop);
    assert_matches("Resource", &reference, &result, &compared);
}

/// Issue 12, item 11: Stair ends the simulation at t = 9 s (fmi2Discard with
/// fmi2Terminated) in the step from 8.8 s; the reference has its row at t = 9 s, and so
/// must the harness.
#[test]
fn issue_12_stair_keeps_the_point_where_it_terminated() {
    let (reference, result, compared) = run("Stair", Some(10.0));
    match &result.stop {
        StopReason::Terminated { component, time } => {
            assert_eq!(component, "Stair");
            assert!(close(*time, 9.0), "{time}");
        }
        other => panic!("Stair should terminate at 9 s, not {other:?}"),
    }
    assert!(close(result.end_time(), 9.0), "{}", result.end_time());
    assert_matches("Stair", &reference, &result, &compared);
}

/// The comparison fails for a master off by one step: the reference shifted by a row is
/// refused (the check guards something).
#[test]
#[should_panic(expected = "Dahlquist.x at t = 0.1")]
fn a_master_one_step_late_does_not_match() {
    let (mut reference, result, compared) = run("Dahlquist", None);
    let times: Vec<String> = reference.rows.iter().map(|r| r[0].clone()).collect();
    reference.rows.insert(0, reference.rows[0].clone());
    reference.rows.pop();
    for (row, t) in reference.rows.iter_mut().zip(times) {
        row[0] = t;
    }
    assert_matches("Dahlquist", &reference, &result, &compared);
}

/// Issue 12, item 10: stop 1 s with step 0.3 s ends on 1 s with a last step of 0.1 s (the
/// harness used to step to 1.2 s, which Dahlquist refuses past its stop time). Dahlquist
/// integrates x' = -x with forward Euler steps of 0.1 s: x(t) = 0.9^(t / 0.1).
#[test]
fn issue_12_a_stop_time_off_the_grid_is_reached_by_a_shorter_step() {
    let system = System::open(&reference_dir().join("Dahlquist.fmu"), None).unwrap();
    let options = SimulationOptions {
        stop_time: Some(1.0),
        step_size: Some(0.3),
        ..SimulationOptions::default()
    };
    let result = simulate(&system, &options).unwrap();
    assert!(result.completed(), "{:?}", result.stop);
    let time = result.time();
    assert_eq!(time.len(), 5);
    assert_eq!(*time.last().unwrap(), 1.0);
    for (t, x) in time.iter().zip(result.column("x").unwrap()) {
        let euler = 0.9f64.powf((t / 0.1).round());
        assert!(close(x, euler), "t = {t}: {x} vs {euler}");
    }
}

/// Issue 12, item 9: BouncingBall's `<Derivatives>` names a parameter (g), which used to
/// make the harness refuse it, `info` included; it runs and matches its reference (its
/// bounces are events inside its fixed-step solver, the same on the same grid).
#[test]
fn issue_12_bouncing_ball_runs_and_matches_its_reference_result() {
    let (reference, result, compared) = run("BouncingBall", None);
    assert!(result.completed(), "{:?}", result.stop);
    assert_eq!(compared, ["h", "v"]);
    assert_matches("BouncingBall", &reference, &result, &compared);
}

/// `system` from 0 to 1 s at h = 0.1 s with an input file of `header` and two rows (at 0
/// and at a later time), recording `outputs`; it must complete.
fn run_with_inputs(
    system: &System,
    dir: &Path,
    header: &str,
    rows: [&str; 2],
    outputs: &[String],
) -> SimulationResult {
    let input = dir.join("in.csv");
    std::fs::write(&input, format!("{header}\n{}\n{}\n", rows[0], rows[1])).unwrap();
    let options = SimulationOptions {
        stop_time: Some(1.0),
        step_size: Some(0.1),
        outputs: Some(outputs.to_vec()),
        input_file: Some(input),
        ..SimulationOptions::default()
    };
    let result = simulate(system, &options).unwrap();
    assert!(result.completed(), "{:?}", result.stop);
    assert_eq!(result.time().len(), 11);
    result
}

/// The first of `outputs` ramps from `before[0]` at t = 0 to `after[0]` at `switch` and
/// holds (a Real input interpolated); the others are `before` until `switch`, then `after`
/// (held inputs).
fn assert_ramped_then_held(
    result: &SimulationResult,
    outputs: &[String],
    switch: f64,
    before: &[f64],
    after: &[f64],
) {
    for (n, &t) in result.time().iter().enumerate() {
        let later = t >= switch;
        let ramp = before[0] + (after[0] - before[0]) * t / switch;
        let real = result.column(&outputs[0]).unwrap()[n];
        assert!(
            (real - if later { after[0] } else { ramp }).abs() < 1e-12,
            "t = {t}"
        );
        for (k, name) in outputs.iter().enumerate().skip(1) {
            let expected = if later { after[k] } else { before[k] };
            assert_eq!(
                result.column(name).unwrap()[n],
                expected,
                "{name} at t = {t}"
            );
        }
    }
}

/// Integer, Boolean, Enumeration and discrete Real inputs reach an FMU that no one here
/// wrote, held between rows (a continuous Real is interpolated): the Feedthrough FMU copies
/// each input to its output, and its reference result never sets one. From an input file (held between rows), every type is one batch of one value, the
/// master's direct path for Reals and its buffered path for the others.
#[test]
fn issue_13_feedthrough_passes_every_input_type() {
    let dir = tempfile::tempdir().unwrap();
    let system = System::open(&reference_dir().join("Feedthrough.fmu"), None).unwrap();
    let outputs = [
        "Float64_continuous_output",
        "Int32_output",
        "Boolean_output",
        "Enumeration_output",
        "Float64_discrete_output",
    ]
    .map(String::from);
    let header = "time,Float64_continuous_input,Int32_input,Boolean_input,Enumeration_input,\
                  Float64_discrete_input";
    let rows = ["0,0.5,3,false,1,4", "0.35,2.5,-7,true,2,6"];
    let result = run_with_inputs(&system, dir.path(), header, rows, &outputs);
    let (before, after) = ([0.5, 3.0, 0.0, 1.0, 4.0], [2.5, -7.0, 1.0, 2.0, 6.0]);
    assert_ramped_then_held(&result, &outputs, 0.35, &before, &after);
}

/// Two Feedthrough FMUs in a chain: Real, Integer and Boolean pass a connection between FMUs
/// that no one here wrote (the first's outputs, driven by an input file, are the second's
/// inputs), through the master's slots for each type. (String connections are refused by
/// the harness, with a message.)
/// An SSD of one system named `name`, with its components and connections as XML.
fn ssd_document(name: &str, elements: &str, connections: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\
         <ssd:SystemStructureDescription version=\"1.0\" name=\"{name}\" \
         xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\">\
         <ssd:System name=\"{name}\"><ssd:Elements>{elements}</ssd:Elements>\
         <ssd:Connections>{connections}</ssd:Connections></ssd:System>\
         </ssd:SystemStructureDescription>"
    )
}

#[test]
fn issue_13_a_chain_of_feedthroughs_relays_reals_integers_and_booleans() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        reference_dir().join("Feedthrough.fmu"),
        dir.path().join("Feedthrough.fmu"),
    )
    .unwrap();
    let types = [
        ("Float64_continuous", "<ssc:Real/>"),
        ("Int32", "<ssc:Integer/>"),
        ("Boolean", "<ssc:Boolean/>"),
    ];
    let connectors = |kind: &str| -> String {
        let line = |(name, ty): &(&str, &str)| {
            format!("<ssd:Connector name=\"{name}_{kind}\" kind=\"{kind}\">{ty}</ssd:Connector>")
        };
        types.iter().map(line).collect()
    };
    let component = |name: &str| {
        format!(
            "<ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" \
             source=\"Feedthrough.fmu\"><ssd:Connectors>{}{}</ssd:Connectors>\
             </ssd:Component>",
            connectors("input"),
            connectors("output")
        )
    };
    let connections: String = types
        .iter()
        .map(|(name, _)| {
            format!(
                "<ssd:Connection startElement=\"a\" startConnector=\"{name}_output\" \
                 endElement=\"b\" endConnector=\"{name}_input\"/>"
            )
        })
        .collect();
    let elements = [component("b"), component("a")].concat();
    let ssd = ssd_document("Chain", &elements, &connections);
    let path = dir.path().join("chain.ssd");
    std::fs::write(&path, ssd).unwrap();
    let system = System::open(&path, None).unwrap();
    let outputs: Vec<String> = types
        .iter()
        .map(|(name, _)| format!("b.{name}_output"))
        .collect();
    let header = "time,a.Float64_continuous_input,a.Int32_input,a.Boolean_input";
    let rows = ["0,-1,5,true", "0.45,1,-2,false"];
    let result = run_with_inputs(&system, dir.path(), header, rows, &outputs);
    assert_ramped_then_held(
        &result,
        &outputs,
        0.45,
        &[-1.0, 5.0, 1.0],
        &[1.0, -2.0, 0.0],
    );
}

/// Until a source is read, its start value stands in (`Plan::initial`): BouncingBall's h
/// and v are outputs with initial exact (start 1 and 0), read into one slot each however
/// many inputs they feed; Feedthrough's outputs are calculated, so theirs has none.
#[test]
fn issue_15_the_plan_starts_each_slot_with_its_sources_start_value_once() {
    let dir = tempfile::tempdir().unwrap();
    for fmu in ["BouncingBall.fmu", "Feedthrough.fmu"] {
        std::fs::copy(reference_dir().join(fmu), dir.path().join(fmu)).unwrap();
    }
    let connector = |name: &str, kind: &str| {
        format!("<ssd:Connector name=\"{name}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>")
    };
    let feedthrough = |name: &str| {
        format!(
            "<ssd:Component name=\"{name}\" type=\"application/x-fmu-sharedlibrary\" \
             source=\"Feedthrough.fmu\"><ssd:Connectors>{}{}{}</ssd:Connectors>\
             </ssd:Component>",
            connector("Float64_continuous_input", "input"),
            connector("Float64_discrete_input", "input"),
            connector("Float64_continuous_output", "output"),
        )
    };
    let ball = format!(
        "<ssd:Component name=\"ball\" type=\"application/x-fmu-sharedlibrary\" \
         source=\"BouncingBall.fmu\"><ssd:Connectors>{}{}</ssd:Connectors></ssd:Component>",
        connector("h", "output"),
        connector("v", "output"),
    );
    let connection = |from: &str, out: &str, to: &str, input: &str| {
        format!(
            "<ssd:Connection startElement=\"{from}\" startConnector=\"{out}\" \
             endElement=\"{to}\" endConnector=\"{input}\"/>"
        )
    };
    let connections = [
        connection("ball", "h", "a", "Float64_continuous_input"),
        connection("ball", "v", "a", "Float64_discrete_input"),
        connection("ball", "h", "b", "Float64_continuous_input"),
        connection(
            "a",
            "Float64_continuous_output",
            "b",
            "Float64_discrete_input",
        ),
    ]
    .concat();
    let elements = [feedthrough("a"), feedthrough("b"), ball].concat();
    let ssd = ssd_document("Starts", &elements, &connections);
    let path = dir.path().join("starts.ssd");
    std::fs::write(&path, ssd).unwrap();
    let system = System::open(&path, None).unwrap();
    let plan = Plan::new(&system, &SimulationOptions::default(), None).unwrap();
    let slot = |name: &str| plan.columns.iter().find(|c| c.name == name).unwrap().slot;
    let mut initial = plan.initial.clone();
    initial.sort_by_key(|(s, _)| *s);
    let mut expected = vec![(slot("ball.h"), 1.0), (slot("ball.v"), 0.0)];
    expected.sort_by_key(|(s, _)| *s);
    assert_eq!(initial, expected);
}

/// An Enumeration set from the command line is read by its item's name or by its value,
/// and anything else is refused with the items: Feedthrough copies its Enumeration input
/// to its output, so the output shows the value set.
#[test]
fn issue_15_an_enumeration_is_set_by_item_name_or_value() {
    let output_with = |text: &str| -> Result<f64, String> {
        let mut system = System::open(&reference_dir().join("Feedthrough.fmu"), None).unwrap();
        system
            .apply_settings(&[("Enumeration_input".into(), text.into())])
            .map_err(|e| e.to_string())?;
        let o = SimulationOptions {
            stop_time: Some(0.1),
            step_size: Some(0.1),
            ..SimulationOptions::default()
        };
        let result = simulate(&system, &o).unwrap();
        Ok(result.column("Enumeration_output").unwrap()[0])
    };
    assert_eq!(output_with("Option 2"), Ok(2.0));
    assert_eq!(output_with(" Option 1 "), Ok(1.0));
    assert_eq!(output_with("2"), Ok(2.0));
    let refused = output_with("3").unwrap_err();
    assert!(
        refused.contains("Option 1 (1)") && refused.contains("Option 2 (2)"),
        "{refused}"
    );
}
