//! Each fault ends in one safe stop: torque zero, drives quick-stopped then disabled, the
//! reason latched and recorded in the log's last record.

mod common;

use common::{assert_stopped_with, config, run_sim, run_sim_with, short_program};
use dualv_runtime::cia402::PowerState;
use dualv_runtime::clock::VirtualClock;
use dualv_runtime::cycle::{Phase, StopReason};

fn run(extra: &str) -> common::Run {
    let c = config(extra);
    run_sim(&c, short_program(&c))
}

fn disabled(states: &[Option<PowerState>; 4], faulted: Option<usize>) {
    for (j, s) in states.iter().enumerate() {
        let expected = if Some(j) == faulted {
            PowerState::Fault
        } else {
            PowerState::SwitchOnDisabled
        };
        assert_eq!(*s, Some(expected), "drive {}", j + 1);
    }
}

#[test]
fn healthy_run_completes_and_disables_the_drives() {
    let r = run("");
    assert_stopped_with(&r, "program_complete");
    disabled(&r.outcome.final_states, None);
    let ticks = r
        .records
        .iter()
        .filter(|r| r.phase != Phase::Enabling)
        .count();
    // 0.95 s of program at 10 kHz, plus the tick at its end (the stop's record).
    assert_eq!(ticks, 9501);
    assert_eq!(r.records.last().unwrap().time, 0.95);
}

#[test]
fn drive_that_faults_mid_run_stops_the_robot() {
    let r = run("[sim.inject]\ndrive_fault = { drive = 2, at = 0.5 }");
    assert_stopped_with(&r, "drive_fault");
    match r.outcome.stop {
        StopReason::DriveFault {
            drive,
            state,
            error_code,
        } => {
            assert_eq!(drive, 1);
            assert_eq!(error_code, 0x2310);
            assert!(matches!(
                state,
                Some(PowerState::FaultReactionActive | PowerState::Fault)
            ));
        }
        other => panic!("{other}"),
    }
    let last = r.records.last().unwrap();
    assert!((last.time - 0.5).abs() < 2e-3, "stopped at {}", last.time);
    assert!(r.outcome.stop.to_string().contains("drive 2"));
    disabled(&r.outcome.final_states, Some(1));
}

#[test]
fn drive_that_never_reaches_operation_enabled_times_out_naming_it() {
    let r = run("[cycle]\nenable_timeout_ms = 20\n[sim.inject]\nnever_enable = 3");
    assert_stopped_with(&r, "enable_timeout");
    assert_eq!(
        r.outcome.stop,
        StopReason::EnableTimeout {
            drive: 2,
            state: Some(PowerState::SwitchOnDisabled)
        }
    );
    let text = r.outcome.stop.to_string();
    assert!(
        text.contains("drive 3") && text.contains("switch on disabled"),
        "{text}"
    );
    // 20 ms at 100 us, and the tracker never started.
    assert_eq!(r.records.len(), 201);
    assert!(r.records.iter().all(|r| r.phase != Phase::Running));
}

#[test]
fn nan_position_stops_the_robot() {
    let r = run("[sim.inject]\nnan_position = { drive = 4, at = 0.3 }");
    assert_stopped_with(&r, "non_finite_position");
    assert_eq!(r.outcome.stop, StopReason::NonFinitePosition { drive: 3 });
    disabled(&r.outcome.final_states, None);
}

#[test]
fn following_error_excursion_from_a_torque_disturbance_stops_the_robot() {
    let r =
        run("[safety]\nfollowing_error = 0.005\n[sim.inject]\ndisturbance = [1, 0.4, 0.6, 80.0]");
    assert_stopped_with(&r, "following_error");
    let last = r.records.last().unwrap();
    assert!(
        last.time > 0.4 && last.time < 0.6,
        "stopped at {}",
        last.time
    );
    match r.outcome.stop {
        StopReason::FollowingError { error, limit, .. } => {
            assert_eq!(limit, 0.005);
            assert!(error > limit);
        }
        other => panic!("{other}"),
    }
    // Without the disturbance the same limit holds.
    assert_stopped_with(
        &run("[safety]\nfollowing_error = 0.005"),
        "program_complete",
    );
}

#[test]
fn joint_leaving_its_window_stops_the_robot() {
    let c = config("");
    let program = short_program(&c);
    // The window of joint 1 around where it is at home, +- 0.01 rad: the move leaves it.
    let q1 = common::run_sim(&c, program).records[100].q[0];
    let r = run(&format!(
        "[safety]\njoint_min = [{}, -3.2, -3.2, -3.2]\njoint_max = [{}, 3.2, 3.2, 3.2]",
        q1 - 0.01,
        q1 + 0.01
    ));
    assert_stopped_with(&r, "joint_window");
}

#[test]
fn overrun_streak_trips_the_watchdog() {
    let c = config("[cycle]\nmax_overruns = 10");
    // 15 wake-ups from the 2000th, each 150 us late (past the 100 us period).
    let r = run_sim_with(
        &c,
        short_program(&c),
        VirtualClock::new().with_lateness(2000, 15, 150_000),
    );
    assert_stopped_with(&r, "overruns");
    assert_eq!(r.outcome.stop, StopReason::Overruns { count: 10 });
    // Detected at the 10th late cycle, acted on at the next.
    assert_eq!(r.records.len(), 2011);
    assert!(r.outcome.overruns >= 10);
    // 9 late cycles in a row do not stop it.
    let ok = run_sim_with(
        &c,
        short_program(&c),
        VirtualClock::new().with_lateness(2000, 9, 150_000),
    );
    assert_stopped_with(&ok, "program_complete");
    assert_eq!(ok.outcome.overruns, 9);
}

#[test]
fn one_cycle_above_the_hard_limit_trips_the_watchdog() {
    let c = config("[cycle]\nhard_limit_us = 500");
    let r = run_sim_with(
        &c,
        short_program(&c),
        VirtualClock::new().with_lateness(3000, 1, 600_000),
    );
    assert_stopped_with(&r, "hard_overrun");
    assert_eq!(r.outcome.stop, StopReason::HardOverrun { nanos: 600_000 });
}

/// The sim bus, with its feedback stale for cycles `from..from + count`.
struct Stale {
    bus: dualv_runtime::sim::SimBus,
    cycle: u64,
    from: u64,
    count: u64,
}

impl dualv_runtime::bus::Bus for Stale {
    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64 {
        self.bus.deadline_correction_ns(late_ns)
    }

    fn read(
        &mut self,
        tx: &mut [dualv_runtime::pdo::TxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        self.cycle += 1;
        self.bus.read(tx)?;
        if (self.from..self.from + self.count).contains(&(self.cycle - 1)) {
            Err(dualv_runtime::bus::BusFault::Stale)
        } else {
            Ok(())
        }
    }

    fn write(
        &mut self,
        rx: &[dualv_runtime::pdo::RxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        self.bus.write(rx)
    }
}

fn run_on(
    bus: impl dualv_runtime::bus::Bus,
    c: &dualv_runtime::config::Config,
) -> (
    dualv_runtime::cycle::Outcome,
    Vec<dualv_runtime::cycle::Record>,
) {
    use dualv_runtime::setup;
    let mut bus = bus;
    let program = short_program(c);
    let model = setup::model(c).unwrap();
    let controller = setup::controller_config(c, &model).unwrap();
    let tracker = setup::tracker(program, model, controller).unwrap();
    let mut supervisor = dualv_runtime::cycle::Supervisor::new(tracker, c);
    let mut records = Vec::with_capacity(20_000);
    let outcome = dualv_runtime::cycle::run(
        &mut supervisor,
        &mut bus,
        &mut VirtualClock::new(),
        &mut records,
        &mut dualv_runtime::cycle::Watchdog::new(100_000, 1_000_000, 10),
        &mut &std::sync::atomic::AtomicBool::new(false),
        100_000,
    );
    (outcome, records)
}

fn sim_bus(
    c: &dualv_runtime::config::Config,
    start: dualv_model::Pose,
) -> dualv_runtime::sim::SimBus {
    dualv_runtime::sim::SimBus::new(c, dualv_runtime::setup::plant_model(c).unwrap(), start)
        .unwrap()
}

#[test]
fn stale_feedback_beyond_the_limit_stops_the_robot() {
    let c = config("[safety]\nmax_stale_cycles = 3");
    let start = short_program(&c).start_pose();
    // Three stale cycles are ridden out; four are not.
    let (ok, _) = run_on(
        Stale {
            bus: sim_bus(&c, start),
            cycle: 0,
            from: 3000,
            count: 3,
        },
        &c,
    );
    assert_eq!(ok.stop.kind(), "program_complete");
    let (outcome, records) = run_on(
        Stale {
            bus: sim_bus(&c, start),
            cycle: 0,
            from: 3000,
            count: 4,
        },
        &c,
    );
    assert_eq!(outcome.stop, StopReason::StaleFeedback { cycles: 4 });
    assert_eq!(records.len(), 3004);
    assert_eq!(records.last().unwrap().stop, Some(outcome.stop));
}

#[test]
fn robot_away_from_the_programs_first_pose_is_refused_at_start() {
    let c = config("");
    let start = short_program(&c).start_pose() + dualv_model::Pose::new(0.01, 0.0, 0.0);
    let (outcome, records) = run_on(sim_bus(&c, start), &c);
    assert_eq!(outcome.stop.kind(), "controller", "{}", outcome.stop);
    assert!(
        outcome.stop.to_string().contains("first pose"),
        "{}",
        outcome.stop
    );
    assert!(records.iter().all(|r| r.phase != Phase::Running));
    assert_eq!(records.last().unwrap().tau, [0.0; 4]);
}

/// The sim bus with drive 3 reporting twice the torque it applies (a drive whose rated
/// torque is not the config's).
struct Overreporting(dualv_runtime::sim::SimBus);

impl dualv_runtime::bus::Bus for Overreporting {
    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64 {
        self.0.deadline_correction_ns(late_ns)
    }

    fn read(
        &mut self,
        tx: &mut [dualv_runtime::pdo::TxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        self.0.read(tx)?;
        tx[2].torque *= 2.0;
        Ok(())
    }

    fn write(
        &mut self,
        rx: &[dualv_runtime::pdo::RxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        self.0.write(rx)
    }
}

#[test]
fn torque_actual_above_the_limit_stops_the_robot() {
    // The limit at 0.7 of joint 3's peak torque in a healthy run: reported twice over,
    // the torque passes 1.05 x the limit during the move.
    let healthy = run("");
    let peak = healthy
        .records
        .iter()
        .map(|r| r.tau[2].abs())
        .fold(0.0, f64::max);
    let limit = 0.7 * peak;
    let low = dualv_runtime::config::Config::from_toml_str(
        &common::DRIVES.replace("torque_limit = 127.0", &format!("torque_limit = {limit}")),
        std::path::Path::new("."),
    )
    .unwrap();
    let start = short_program(&low).start_pose();
    let (outcome, records) = run_on(Overreporting(sim_bus(&low, start)), &low);
    match outcome.stop {
        StopReason::TorqueLimit { drive, torque } => {
            assert_eq!(drive, 2);
            assert!(torque.abs() > 1.05 * limit, "{torque}");
        }
        other => panic!("{other}"),
    }
    assert_eq!(records.last().unwrap().stop, Some(outcome.stop));
    // Twice the torque is still within the default 127 N m: no stop.
    let normal = config("");
    assert!(2.0 * peak < 127.0);
    let (ok, _) = run_on(Overreporting(sim_bus(&normal, start)), &normal);
    assert_eq!(ok.stop.kind(), "program_complete", "{}", ok.stop);
}
