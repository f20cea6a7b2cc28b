//! The plan, without running anything: the order, the feedthrough groups, the value
//! slots and what is recorded, on the fixture feedback loop and on lone FMUs driven by an
//! input file.
mod common;

use std::path::Path;

use dualv_harness::input::{InputSignals, Sampling};
use dualv_harness::model_description::BaseType;
use dualv_harness::plan::{Plan, Transfer};
use dualv_harness::{Algorithm, SimulationOptions, System};

fn feedback(dir: &Path) -> System {
    common::fixture_archives(dir);
    let src = common::fixtures().join("ssd");
    for file in ["lag.ssv", "feedback.ssd"] {
        std::fs::copy(src.join(file), dir.join(file)).unwrap();
    }
    System::open(&dir.join("feedback.ssd"), None).unwrap()
}

fn refs(transfers: &[Transfer]) -> Vec<(BaseType, u32)> {
    transfers
        .iter()
        .map(|t| (t.base_type, t.value_reference))
        .collect()
}

fn slot(plan: &Plan, name: &str) -> usize {
    plan.columns.iter().find(|c| c.name == name).unwrap().slot
}

#[test]
fn feedback_plan_reads_free_outputs_then_sets_feedthrough_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let system = feedback(dir.path());
    let plan = Plan::new(&system, &SimulationOptions::default(), None).unwrap();
    // The gain (declared first) feeds u through to y: it follows the lag.
    assert_eq!(plan.order, [1, 0]);
    let (gain, lag) = (&plan.components[0], &plan.components[1]);
    assert_eq!(refs(&gain.fed_inputs), [(BaseType::Real, 0)]);
    assert!(gain.other_inputs.is_empty());
    // y and positive depend on u, steps does not.
    assert_eq!(
        refs(&gain.fed_outputs),
        [(BaseType::Real, 1), (BaseType::Boolean, 0)]
    );
    assert_eq!(refs(&gain.free_outputs), [(BaseType::Integer, 0)]);
    // The lag's outputs depend on no input: its u is set once every component is read.
    assert!(lag.fed_inputs.is_empty() && lag.fed_outputs.is_empty());
    assert_eq!(refs(&lag.other_inputs), [(BaseType::Real, 0)]);
    // Each input is set from the slot its source is read into.
    assert_eq!(gain.fed_inputs[0].slot, slot(&plan, "lag.y"));
    assert_eq!(lag.other_inputs[0].slot, slot(&plan, "gain.y"));
    // Every output is recorded, in component then document order.
    let names: Vec<&str> = plan.columns.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "gain.y",
            "gain.steps",
            "gain.positive",
            "lag.y",
            "lag.steps",
            "lag.positive"
        ]
    );
    // Each slot is read exactly once per point.
    let mut read: Vec<usize> = plan
        .components
        .iter()
        .flat_map(|c| c.free_outputs.iter().chain(&c.fed_outputs))
        .map(|t| t.slot)
        .collect();
    read.sort_unstable();
    assert_eq!(read, (0..plan.slots).collect::<Vec<_>>());
    assert_eq!((plan.grid.steps, plan.grid.step_size), (100, 0.01));
}

#[test]
fn jacobi_keeps_the_order_and_the_groups() {
    let dir = tempfile::tempdir().unwrap();
    let system = feedback(dir.path());
    let options = SimulationOptions {
        algorithm: Algorithm::Jacobi,
        ..SimulationOptions::default()
    };
    let jacobi = Plan::new(&system, &options, None).unwrap();
    let seidel = Plan::new(&system, &SimulationOptions::default(), None).unwrap();
    assert_eq!(jacobi.algorithm, Algorithm::Jacobi);
    assert_eq!(jacobi.components, seidel.components);
    assert_eq!(jacobi.order, seidel.order);
}

#[test]
fn an_input_file_drives_inputs_like_connections() {
    let dir = tempfile::tempdir().unwrap();
    let gain = System::open(&common::gain_folder(dir.path()), None).unwrap();
    let signals = InputSignals::parse("\"time\",\"u\"\n0,0\n1,2\n", Path::new("in.csv")).unwrap();
    let options = SimulationOptions {
        outputs: Some(vec!["y".into(), "u".into()]),
        ..SimulationOptions::default()
    };
    let plan = Plan::new(&gain, &options, Some(&signals)).unwrap();
    let c = &plan.components[0];
    // u feeds through to y and positive: set before they are read.
    assert_eq!(refs(&c.fed_inputs), [(BaseType::Real, 0)]);
    assert_eq!(refs(&c.fed_outputs), [(BaseType::Real, 1)]);
    // u is recorded from its slot, not read back from the FMU.
    assert_eq!(plan.external.len(), 1);
    assert_eq!(plan.external[0].sampling, Sampling::Linear);
    assert_eq!(slot(&plan, "u"), plan.external[0].slot);
    assert_eq!(c.fed_inputs[0].slot, plan.external[0].slot);
    assert!(c.free_outputs.is_empty());

    // The lag's y does not depend on u: u is one of the other inputs.
    let lag = System::open(&common::lag_folder(dir.path()), None).unwrap();
    let plan = Plan::new(&lag, &SimulationOptions::default(), Some(&signals)).unwrap();
    assert_eq!(
        refs(&plan.components[0].other_inputs),
        [(BaseType::Real, 0)]
    );
    assert!(plan.components[0].fed_inputs.is_empty());
}

#[test]
fn an_input_file_names_only_unconnected_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let gain = System::open(&common::gain_folder(dir.path()), None).unwrap();
    let plan_with = |text: &str| {
        let signals = InputSignals::parse(text, Path::new("in.csv")).unwrap();
        Plan::new(&gain, &SimulationOptions::default(), Some(&signals))
    };
    let e = plan_with("time,d\n0,1\n").unwrap_err().to_string();
    assert!(e.contains("an input variable in the input file"), "{e}");
    let e = plan_with("time,nope\n0,1\n").unwrap_err().to_string();
    assert!(e.contains("input file: no variable named \"nope\""), "{e}");
    let sub = tempfile::tempdir().unwrap();
    let system = feedback(sub.path());
    let signals = InputSignals::parse("time,gain.u\n0,1\n", Path::new("in.csv")).unwrap();
    let e = Plan::new(&system, &SimulationOptions::default(), Some(&signals))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no connection drives"), "{e}");
}

/// Issue 13: each batched Get of one group and type reads one ascending range of slots,
/// and each Set group's inputs come in slot order (the master then moves Reals straight
/// between the instance and the slots, without a buffer).
#[test]
fn issue_13_each_read_batch_fills_one_range_of_slots() {
    let dir = tempfile::tempdir().unwrap();
    let system = feedback(dir.path());
    let plan = Plan::new(&system, &SimulationOptions::default(), None).unwrap();
    let mut next = 0;
    for c in &plan.components {
        for group in [&c.free_outputs, &c.fed_outputs] {
            for t in group.iter() {
                assert_eq!(t.slot, next, "{group:?}");
                next += 1;
            }
            let types: Vec<BaseType> = group.iter().map(|t| t.base_type).collect();
            let mut sorted = types.clone();
            sorted.sort_by_key(|b| {
                [BaseType::Real, BaseType::Integer, BaseType::Boolean]
                    .iter()
                    .position(|x| x == b)
            });
            assert_eq!(types, sorted);
        }
        for group in [&c.fed_inputs, &c.other_inputs] {
            assert!(group.windows(2).all(|w| w[0].slot < w[1].slot), "{group:?}");
        }
    }
    assert_eq!(next, plan.slots);
}

/// An input file's errors name the file's line, counted from 1 with blank lines included:
/// a bad time, a time that goes back and a bad value, each on the line where it is.
#[test]
fn issue_15_input_file_errors_name_the_line() {
    let line_of = |text: &str| match InputSignals::parse(text, Path::new("in.csv")) {
        Err(dualv_harness::Error::InvalidValue { name, .. }) => name,
        other => panic!("expected an invalid value, got {other:?}"),
    };
    assert_eq!(line_of("time,u\n0,1\n\nx,2\n"), "in.csv:4");
    assert_eq!(line_of("time,u\n0,1\n\n1,2\n0.5,3\n"), "in.csv:5");
    assert_eq!(line_of("time,u\n0,1\n1,oops\n"), "in.csv:3");
}
