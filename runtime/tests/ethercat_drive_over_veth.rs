//! The product's own path end to end (feature `ethercat`): the `dualv-drive` binary, run
//! as a commissioning engineer runs it (`dualv-drive run --config FILE`, which runs the
//! reference experiment, `backend = "ethercat"`), inside a network namespace the test makes (`ip netns exec`),
//! its frames going out through ethercrab's raw socket on one end of a veth pair; on the
//! other end the emulated line of four CiA 402 drives with the exact plant behind it
//! (`emulator/drives.rs`, run after each frame by the frame server). The reference
//! experiment runs in closed loop on the real clock to `program_complete` (10.5 s). Skipped with the reason where
//! namespaces cannot be made (not root), failed instead under `DUALV_REQUIRE_INTEROP`.
#![cfg(feature = "ethercat")]

mod common;
mod emulator;
mod veth;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use dualv_runtime::config::Config;
use dualv_runtime::cycle::{Phase, Record};
use dualv_runtime::setup;
use emulator::drives::EmulatedDrives;
use emulator::esc::AlState;
use emulator::rig::{bus_config_text, line_of, IDENTITY};
use veth::frame_server::FrameServer;
use veth::namespace::{Namespace, Unavailable, MAINDEVICE_END};

/// The bus (and controller) cycle [us]. 1 ms rather than 250 us: the backend gives an
/// exchange half the bus cycle before the cycle counts as stale, and over veth on the
/// shared 2-core development VM an answer took up to 72 us (max of 830 frames, median
/// 4.5 us, README "Commissioning on a real bus") with the emulator answering from an
/// ordinary thread of this test while other builds load the cores. 500 us leaves that
/// tail a margin of 7 x; 125 us (at 250 us) would leave under 2 x, and a stale cycle here
/// would be the test machine's scheduling, not the product's path. The controller is
/// stable at 1 kHz with the model's 20 Hz gains and 400 Hz velocity filter (below 500 Hz).
const CYCLE_US: f64 = 1000.0;

/// The same shared VM wakes a cycle up to several ms late (README "Measured timing", max
/// 6.5 ms at SCHED_FIFO 80): the default hard limit (1 ms) would stop the run for the
/// OS's latency, which this test does not measure. A late cycle only runs later: the
/// drives behind the line move one period per exchange, not per wall-clock period, so
/// the tracking does not depend on it.
const HARD_LIMIT: (&str, &str) = ("hard_limit_us = 1000.0", "hard_limit_us = 100000.0");

/// For the same reason a streak of exchanges given up on this VM is its scheduling, not the
/// product's path (the streak rule itself is tested in `ethercat_faults.rs`): over the
/// reference experiment's 10,500 cycles the test allows streaks of up to 10, and bounds
/// the total below.
const STALE_STREAK: (&str, &str) = ("max_stale_cycles = 3", "max_stale_cycles = 10");

/// A folder of its own for the config, the program and the run's files; removed on drop.
struct Scratch(PathBuf);

impl Scratch {
    fn new() -> Scratch {
        let path = std::env::temp_dir().join(format!("dualv-ecat-e2e-{}", std::process::id()));
        std::fs::create_dir_all(&path).expect("a scratch folder");
        Scratch(path)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The columns of the run's CSV log by header name, every value parsed back exactly (the
/// log writes the shortest round-trip form).
fn csv_columns(path: &Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).expect("the run's CSV log");
    let mut lines = text.lines();
    let names: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(|n| n.trim_matches('"').to_owned())
        .collect();
    let mut columns: HashMap<String, Vec<f64>> =
        names.iter().map(|n| (n.clone(), Vec::new())).collect();
    for line in lines {
        for (name, value) in names.iter().zip(line.split(',')) {
            let value = value.parse().unwrap_or(f64::NAN);
            columns.get_mut(name).expect("a named column").push(value);
        }
    }
    columns
}

/// `N` in the bus report's "..., N {what}, ..." (`EthercatBus::describe_health`).
fn bus_count(report: &str, what: &str) -> u64 {
    let before = report
        .split(what)
        .next()
        .filter(|b| b.len() < report.len())
        .unwrap_or_else(|| panic!("no {what:?} in the bus report {report:?}"));
    before
        .trim_end()
        .rsplit(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no count before {what:?} in {report:?}"))
}

/// The running cycles' `column` (phase 1) of the bus run's log.
fn running(columns: &HashMap<String, Vec<f64>>, column: &str) -> Vec<f64> {
    let phase = &columns["phase"];
    columns[column]
        .iter()
        .zip(phase)
        .filter(|(_, p)| **p == 1.0)
        .map(|(v, _)| *v)
        .collect()
}

/// The running records' value by the log's column name.
fn record_value(record: &Record, column: &str) -> f64 {
    let digit = |prefix: &str| {
        column
            .strip_prefix(prefix)
            .and_then(|d| d.parse::<usize>().ok())
    };
    match column {
        "time" => record.time,
        "x_est" => record.estimate[0],
        "y_est" => record.estimate[1],
        "theta_est" => record.estimate[2],
        _ if column.starts_with("tau") => record.tau[digit("tau").expect("tauN") - 1],
        _ => record.q[digit("q").expect("qN") - 1],
    }
}

#[test]
fn dualv_drive_runs_the_reference_experiment_to_its_end_over_a_veth_pair() {
    let namespace = match Namespace::create() {
        Ok(namespace) => namespace,
        Err(Unavailable(reason)) => return veth::skip(&reason),
    };
    let scratch = Scratch::new();
    let text = bus_config_text(CYCLE_US, MAINDEVICE_END, "", [""; 4]);
    assert!(
        text.contains(HARD_LIMIT.0),
        "the Dual-V config's hard limit moved"
    );
    assert!(
        text.contains(STALE_STREAK.0),
        "the Dual-V config's stale-feedback limit moved"
    );
    let text = text
        .replace(HARD_LIMIT.0, HARD_LIMIT.1)
        .replace(STALE_STREAK.0, STALE_STREAK.1);
    let config_file = scratch.file("drive.toml");
    std::fs::write(&config_file, &text).unwrap();
    let config = Config::from_toml_str(&text, &scratch.0).expect("a valid config");
    // No `--program` and none in the config: the runtime runs the reference experiment.
    assert!(config.controller.program.is_none());
    let program = dualv_trajectory::Program::reference(setup::timing(&config).unwrap()).unwrap();

    // A run the machine could not schedule (the cycle overran and then stopped on stale
    // feedback, which is the product's correct answer to late frames) is tried again, up
    // to ATTEMPTS times; any other stop fails at once, and so does the last attempt.
    let mut attempt = 1;
    let Run {
        stats,
        served,
        states,
        status,
    } = loop {
        let run = run_once(&namespace, &config, &config_file, &scratch, &program);
        let overruns = run.stats["overruns"].as_u64().unwrap_or(0);
        if run.stats["stop"] != "stale_feedback" || overruns == 0 || attempt == ATTEMPTS {
            break run;
        }
        println!(
            "attempt {attempt} of {ATTEMPTS}: stopped on stale feedback after {overruns} \
             overruns (the machine did not give the cycle its time): again"
        );
        attempt += 1;
    };
    let bus = stats["bus"].as_str().expect("the bus report");
    assert_eq!(
        stats["stop"], "program_complete",
        "{}; {bus}; {served} frames served",
        stats["stop_reason"]
    );
    assert!(status.success(), "dualv-drive exited with {status}");
    // The product released the bus when it ended: every drive back in INIT.
    assert_eq!(states, [AlState::Init; 4]);
    // Every exchange with the plan's working counter (12). Stale cycles: the line
    // answers each LRW within tens of us (a capture shows it), but the MainDevice's thread
    // hops (cycle -> TX/RX -> socket and back) share the 2-core VM with other engineers'
    // builds, and an exchange is now and then given up at half the cycle (0 to 10 of 959
    // in ten runs). The product's rule is the streak: more than `safety.max_stale_cycles`
    // in a row stop the robot, which `program_complete` above rules out. The total is
    // bounded at 5 % of the exchanges, so that a systematic loss still fails here.
    let exchanges = bus_count(bus, "exchanges");
    let unanswered = bus_count(bus, "unanswered");
    assert!(unanswered * 20 <= exchanges, "{bus}");
    assert_eq!(bus_count(bus, "with a wrong working counter"), 0, "{bus}");
    assert!(bus.contains("SYNC0 to frame"), "DC exchanges: {bus}");
    // The binary's cycle follows the DC time (issue 14: the session once dropped the
    // backend's deadline corrections, and the wake-up never locked).
    assert!(bus.contains("wake-up locked to DC"), "{bus}");
    // One exchange per cycle, then those of the disable after the stop.
    assert!(exchanges >= stats["cycles"].as_u64().unwrap(), "{bus}");
    // The start-up's frames and the cycles' LRWs all went over the veth pair.
    assert!(
        served > exchanges,
        "{served} frames served, {exchanges} exchanges"
    );
    assert_tracks_as_the_sim_backend(&config, program, &scratch.file("run.csv"), unanswered);
}

/// The run's log against the `sim` backend's run of the same config and program. With
/// every exchange fresh the drives moved one period per cycle, in lock-step with the
/// cycle: the run is the `sim` backend's (same quantisation, one-cycle delay) bit for bit,
/// so it tracks within that backend's bound (tests/closed_loop.rs). A stale cycle holds
/// the joint angles one cycle (the drives moved on): the PD then sees a position error of
/// at most |qdot| h and, through the velocity filter, a velocity error of at most |qdot|
/// (0 in the stale cycle, 2 qdot in the next), a torque error of at most
/// |qdot| (kp h + kd) for a cycle or two; quasi-statically that deflects a joint by at
/// most |qdot| (h + kd / kp) (the critically damped loop does not overshoot: README
/// "Tracking with quantisation and delay"), plus one count where the two runs' rounding
/// then differs. |qdot| is the sim run's largest joint speed.
fn assert_tracks_as_the_sim_backend(
    config: &Config,
    program: dualv_trajectory::Program,
    log: &Path,
    stale: u64,
) {
    let log = csv_columns(log);
    let sim = common::run_sim(config, program);
    assert_eq!(sim.outcome.stop.kind(), "program_complete");
    let on_sim: Vec<&Record> = sim
        .records
        .iter()
        .filter(|r| r.phase == Phase::Running)
        .collect();
    let h = config.period();
    let speed = on_sim
        .windows(2)
        .flat_map(|w| (0..4).map(move |j| (w[1].q[j] - w[0].q[j]).abs() / h))
        .fold(0.0, f64::max);
    let model = setup::model(config).unwrap();
    let gains = setup::controller_config(config, &model).unwrap();
    let (kp, kd) = (gains.kp[0], gains.kd[0]);
    let count = core::f64::consts::TAU / config.drive[0].counts_per_rev;
    let bound = if stale == 0 {
        0.0
    } else {
        stale as f64 * speed * (h + kd / kp) + count
    };
    let exact = [
        "time",
        "x_est",
        "y_est",
        "theta_est",
        "tau1",
        "tau2",
        "tau3",
        "tau4",
    ];
    let joints = ["q1", "q2", "q3", "q4"];
    let mut worst: f64 = 0.0;
    for column in exact.iter().chain(&joints) {
        let over_veth = running(&log, column);
        assert_eq!(over_veth.len(), on_sim.len(), "running cycles");
        for (k, (bus, sim)) in over_veth.iter().zip(&on_sim).enumerate() {
            let sim = record_value(sim, column);
            if joints.contains(column) {
                worst = worst.max((bus - sim).abs());
            } else if stale == 0 || *column == "time" {
                assert_eq!(*bus, sim, "{column} at running cycle {k}");
            }
        }
    }
    println!(
        "{} running cycles, {stale} stale; joints within {worst:.3e} rad of the sim \
         backend's (bound {bound:.3e} rad: speed {speed:.3} rad/s, kp {kp:.1}, kd {kd:.2})",
        on_sim.len()
    );
    assert!(
        worst <= bound,
        "joints {worst:e} rad from the sim backend's, bound {bound:e}"
    );
}

/// Runs of the end-to-end test that stopped for the machine's timing before one is judged.
const ATTEMPTS: usize = 3;

/// One run of the binary over the veth pair, and what the test judges of it.
struct Run {
    stats: serde_json::Value,
    served: u64,
    states: Vec<AlState>,
    status: std::process::ExitStatus,
}

/// Serves the emulated drives on the namespace's veth pair and runs `dualv-drive` with
/// `config_file` in the namespace, to its stop.
fn run_once(
    namespace: &Namespace,
    config: &Config,
    config_file: &std::path::Path,
    scratch: &Scratch,
    program: &dualv_trajectory::Program,
) -> Run {
    let mut drives = EmulatedDrives::new(config, program.start_pose());
    let mut line = line_of(&[IDENTITY; 4]);
    drives.present(&mut line);
    let server = FrameServer::start_with(
        namespace,
        line,
        Box::new(move |line| {
            drives
                .after_frame(line)
                .map_err(|fault| format!("the emulated drives: {fault:?}"))
        }),
    )
    .expect("the line served on the veth pair");

    let out = Command::new("ip")
        .args(["netns", "exec", namespace.name()])
        .arg(env!("CARGO_BIN_EXE_dualv-drive"))
        .arg("run")
        .arg("--config")
        .arg(config_file)
        .output()
        .expect("dualv-drive runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("dualv-drive said:\n{stdout}{stderr}");
    let served = server.served();
    let states: Vec<AlState> = (0..4).map(|p| server.line().al_state(p)).collect();
    server
        .finish()
        .expect("the frame server and the drives ran to the end");
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(scratch.file("run-stats.json")).unwrap())
            .expect("the statistics file");
    Run {
        stats,
        served,
        states,
        status: out.status,
    }
}
