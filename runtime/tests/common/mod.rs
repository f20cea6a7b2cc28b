//! Shared set-up of the runtime tests: a config, a short program, a run in virtual time.
#![allow(dead_code)]

use std::path::Path;
use std::sync::atomic::AtomicBool;

use dualv_formats::ProgramFiles;
use dualv_runtime::bus::Bus;
use dualv_runtime::clock::{Clock, VirtualClock};
use dualv_runtime::config::Config;
use dualv_runtime::cycle::{run, Outcome, Record, Supervisor, Watchdog};
use dualv_runtime::setup;
use dualv_runtime::sim::SimBus;
use dualv_trajectory::Program;

/// Four direct drives with 2^20 counts per revolution (a power of two: the conversions
/// round only in the last bit) and rated torque 127 N m.
pub const DRIVES: &str = r#"
[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
"#;

/// A short program: a rest, a move to a circle, the circle (proposed timing), a rest.
pub const SHORT_PROGRAM: &str = r#"
name = "short"
start = [0.0, 0.0, 0.0]
[[segment]]
kind = "rest"
duration = 0.05
[[segment]]
kind = "move"
duration = 0.3
[[segment]]
kind = "shape"
duration = 0.5
shape = { type = "circle", centre = [0.0, 0.04], radius = 0.04 }
[[segment]]
kind = "rest"
duration = 0.1
"#;

/// The config of `extra` TOML (before the drives) and the four drives.
pub fn config(extra: &str) -> Config {
    Config::from_toml_str(&format!("{extra}\n{DRIVES}"), Path::new(".")).unwrap()
}

/// The short program under the config's timing.
pub fn short_program(config: &Config) -> Program {
    Program::from_toml_str(SHORT_PROGRAM, setup::timing(config).unwrap()).unwrap()
}

/// A finished run on the backend `B`.
pub struct Run<B = SimBus> {
    pub outcome: Outcome,
    pub records: Vec<Record>,
    pub bus: B,
}

/// Runs `program` on the sim backend in virtual time with `clock`, records in memory.
pub fn run_sim_with(config: &Config, program: Program, clock: VirtualClock) -> Run {
    run_sim_around(config, program, clock, || {}, || {})
}

/// [`run_sim`], calling `before` just before the first cycle and `after` just after the
/// last (the disable included).
pub fn run_sim_counting(
    config: &Config,
    program: Program,
    before: impl FnOnce(),
    after: impl FnOnce(),
) -> Run {
    run_sim_around(config, program, VirtualClock::new(), before, after)
}

fn run_sim_around(
    config: &Config,
    program: Program,
    clock: VirtualClock,
    before: impl FnOnce(),
    after: impl FnOnce(),
) -> Run {
    let start = program.start_pose();
    let bus = SimBus::new(config, setup::plant_model(config).unwrap(), start).unwrap();
    run_on(config, program, bus, clock, before, after)
}

/// Runs `program` under `config` on any backend `bus` in virtual time with `clock`,
/// records in memory, calling `before` just before the first cycle and `after` just after
/// the last.
pub fn run_on<B: Bus>(
    config: &Config,
    program: Program,
    mut bus: B,
    mut clock: impl Clock,
    before: impl FnOnce(),
    after: impl FnOnce(),
) -> Run<B> {
    let model = setup::model(config).unwrap();
    let controller = setup::controller_config(config, &model).unwrap();
    let duration = program.duration();
    let tracker = setup::tracker(program, model, controller).unwrap();
    let mut supervisor = Supervisor::new(tracker, config);
    let period_ns = (config.cycle.period_us * 1e3).round() as u64;
    let mut watchdog = Watchdog::new(
        period_ns,
        (config.cycle.hard_limit_us * 1e3) as u64,
        config.cycle.max_overruns,
    );
    let mut records = Vec::with_capacity((duration / config.period()) as usize + 1000);
    let stop = AtomicBool::new(false);
    before();
    let outcome = run(
        &mut supervisor,
        &mut bus,
        &mut clock,
        &mut records,
        &mut watchdog,
        &mut &stop,
        period_ns,
    );
    after();
    Run {
        outcome,
        records,
        bus,
    }
}

/// [`run_on`] on an exact virtual clock, nothing around the cycle.
pub fn run_virtual<B: Bus>(config: &Config, program: Program, bus: B) -> Run<B> {
    run_on(config, program, bus, VirtualClock::new(), || {}, || {})
}

/// [`run_sim_with`] on an exact virtual clock.
pub fn run_sim(config: &Config, program: Program) -> Run {
    run_sim_with(config, program, VirtualClock::new())
}

/// The run's last record is its stop, with `kind`, and no record was dropped.
pub fn assert_stopped_with(run: &Run, kind: &str) {
    let last = run.records.last().expect("no records");
    let reason = last.stop.expect("the last record is not the stop");
    assert_eq!(reason.kind(), kind, "stopped for {reason}");
    assert_eq!(run.outcome.stop, reason);
    assert_eq!(run.outcome.dropped, 0);
    assert_eq!(run.records.iter().filter(|r| r.stop.is_some()).count(), 1);
    assert_eq!(last.tau, [0.0; 4]);
}
