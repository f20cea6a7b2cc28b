//! Faults over the emulated EtherCAT bus (feature `ethercat`), each ending in the
//! documented safe state with a message naming the drive. At start-up (a wrong identity,
//! a missing SubDevice, an SDO abort) the backend refuses to start before any process data
//! reached a drive in OP, so no drive was ever enabled. In the run (a drive fault, a
//! SubDevice missing frames for a streak of cycles) the cycle stops with torque zero and
//! the drives are brought to switch on disabled; the bus then goes back to INIT.
#![cfg(feature = "ethercat")]

mod common;
mod emulator;

use std::sync::{Arc, Mutex};
use std::time::Duration;

use common::{run_virtual, short_program, Run};
use dualv_runtime::cia402::PowerState;
use dualv_runtime::config::Config;
use dualv_runtime::cycle::{Phase, StopReason};
use dualv_runtime::ethercat::startup::{Identity, StartupError};
use dualv_runtime::ethercat::{EthercatBus, StartError};
use emulator::esc::AlState;
use emulator::in_process::{transport, Deaf, Served};
use emulator::rig::{bus_config, line_of, pace, served, start, IDENTITY};

/// The drives after the stop's disable: switch on disabled, `faulted` in fault.
fn assert_disabled(run: &Run<EthercatBus>, faulted: Option<usize>) {
    for (j, state) in run.outcome.final_states.iter().enumerate() {
        let expected = if Some(j) == faulted {
            PowerState::Fault
        } else {
            PowerState::SwitchOnDisabled
        };
        assert_eq!(*state, Some(expected), "drive {}", j + 1);
    }
    let last = run.records.last().unwrap();
    assert!(last.stop.is_some(), "the last record is the stop");
    assert_eq!(last.tau, [0.0; 4], "the stop's cycle commands torque zero");
}

/// After the backend is gone: every ESC back in INIT (the drives' outputs in their safe
/// state).
fn assert_bus_released(served: &Arc<Mutex<Served>>) {
    let served = served.lock().unwrap();
    for position in 0..served.line.escs.len() {
        assert_eq!(
            served.line.al_state(position),
            AlState::Init,
            "position {position}"
        );
    }
}

/// A start-up refused: no drive ever had its outputs written in OP, so none was enabled.
fn refused(config: &Config, identities: &[Identity]) -> (StartError, Arc<Mutex<Served>>) {
    let program = short_program(config);
    let served = served(config, line_of(identities), &program);
    let error = match start(config, &served) {
        Ok(bus) => panic!(
            "started; stopped with {}",
            run_virtual(config, program, bus).outcome.stop
        ),
        Err(error) => error,
    };
    let s = served.lock().unwrap();
    for position in 0..s.line.escs.len() {
        assert_ne!(
            s.line.al_state(position),
            AlState::Op,
            "position {position}"
        );
        assert_eq!(s.line.output_writes(position), 0, "position {position}");
    }
    assert_eq!(s.drives.as_ref().unwrap().cycles(), 0);
    drop(s);
    (error, served)
}

#[test]
fn a_drive_that_faults_mid_run_stops_the_robot_naming_it() {
    let config = bus_config(
        "\n[sim.inject]\ndrive_fault = { drive = 2, at = 0.3 }\n",
        [""; 4],
    );
    let program = short_program(&config);
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    let run = run_virtual(
        &config,
        program,
        start(&config, &served).expect("the bus reaches OP"),
    );
    match run.outcome.stop {
        StopReason::DriveFault {
            drive, error_code, ..
        } => {
            assert_eq!(drive, 1);
            // The error code came over the bus in 0x603F.
            assert_eq!(error_code, 0x2310);
        }
        other => panic!("stopped with {other}"),
    }
    println!("{}", run.outcome.stop);
    assert!(run.outcome.stop.to_string().contains("drive 2"));
    assert!(run.records.iter().any(|r| r.phase == Phase::Running));
    assert_disabled(&run, Some(1));
    // The bus itself stayed healthy.
    let health = run.bus.health();
    assert_eq!((health.unanswered, health.wrong_working_counter), (0, 0));
    drop(run);
    assert_bus_released(&served);
}

#[test]
fn a_wrong_identity_at_a_position_is_refused_naming_the_drive() {
    let other = Identity {
        vendor_id: IDENTITY.vendor_id,
        product_code: 0x0001_0999,
    };
    let config = bus_config("", [""; 4]);
    let (error, served) = refused(&config, &[IDENTITY, IDENTITY, other, IDENTITY]);
    match &error {
        StartError::Bus(StartupError::WrongIdentity {
            drive,
            position,
            found,
            ..
        }) => {
            assert_eq!((drive.as_str(), *position), ("q3", 2));
            assert_eq!(*found, other);
        }
        e => panic!("{e}"),
    }
    let message = error.to_string();
    println!("{message}");
    assert!(message.contains("drive q3 at bus position 2"), "{message}");
    assert!(message.contains("product 0x00010999"), "{message}");
    assert_bus_released(&served);
}

#[test]
fn a_missing_subdevice_is_refused_naming_the_drive() {
    let config = bus_config("", [""; 4]);
    let (error, _served) = refused(&config, &[IDENTITY; 3]);
    assert!(
        matches!(
            &error,
            StartError::Bus(StartupError::Missing { drive, position: 3, found: 3 }) if drive == "q4"
        ),
        "{error}"
    );
    println!("{error}");
    assert!(error.to_string().contains("drive q4"), "{error}");
}

#[test]
fn an_sdo_abort_at_start_up_is_refused_naming_the_drive_and_the_object() {
    // 0x2000 does not exist in the emulated drive's dictionary: abort 0x06020000.
    let config = bus_config(
        "",
        [
            "",
            "[[ethercat.drive.sdo]]\nindex = 0x2000\nbits = 16\nvalue = 5",
            "",
            "",
        ],
    );
    let (error, served) = refused(&config, &[IDENTITY; 4]);
    match &error {
        StartError::Sdo(refusal) => {
            assert_eq!((refusal.drive.as_str(), refusal.position), ("q2", 1));
            assert_eq!((refusal.write.index, refusal.write.subindex), (0x2000, 0));
        }
        e => panic!("{e}"),
    }
    let message = error.to_string();
    println!("{message}");
    assert!(message.contains("drive q2 at bus position 1"), "{message}");
    assert!(message.contains("0x2000:00"), "{message}");
    assert_bus_released(&served);
}

#[test]
fn a_subdevice_missing_frames_for_a_streak_of_cycles_stops_the_robot_naming_it() {
    let config = bus_config("", [""; 4]);
    assert_eq!(config.safety.max_stale_cycles, 3);
    let program = short_program(&config);
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    // Well into the run (the drives are enabled after a few hundred cycles), drive q3
    // misses 10 frames in a row.
    served.lock().unwrap().deaf = Some(Deaf {
        position: 2,
        from: 1_500,
        count: 10,
        answers_al_status: false,
    });
    let run = run_virtual(
        &config,
        program,
        start(&config, &served).expect("the bus reaches OP"),
    );
    assert_eq!(run.outcome.stop, StopReason::StaleFeedback { cycles: 4 });
    assert!(run.records.iter().any(|r| r.phase == Phase::Running));
    assert_disabled(&run, None);
    let health = run.bus.health();
    assert_eq!(health.wrong_working_counter, 10);
    assert_eq!(health.last_wrong_working_counter, Some(9));
    let described = run.bus.describe_health();
    println!("{}; {described}", run.outcome.stop);
    assert!(
        described.contains("drive q3 at bus position 2"),
        "{described}"
    );
}

#[test]
fn a_working_counter_error_streak_alone_stops_the_robot() {
    let config = bus_config("", [""; 4]);
    let program = short_program(&config);
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    // Drive q2 still reports OP but its process data are missed: only the working
    // counter shows it.
    served.lock().unwrap().deaf = Some(Deaf {
        position: 1,
        from: 1_500,
        count: 10,
        answers_al_status: true,
    });
    let run = run_virtual(
        &config,
        program,
        start(&config, &served).expect("the bus reaches OP"),
    );
    assert_eq!(run.outcome.stop, StopReason::StaleFeedback { cycles: 4 });
    assert_disabled(&run, None);
    let health = run.bus.health();
    assert_eq!(health.wrong_working_counter, 10);
    assert_eq!(health.first_not_op, None);
    let described = run.bus.describe_health();
    println!("{}; {described}", run.outcome.stop);
    assert!(described.contains("(last 9, expected 12)"), "{described}");
}

#[test]
fn lost_frames_make_stale_cycles_bounded_by_the_exchange_timeout() {
    let config = bus_config("", [""; 4]);
    let program = short_program(&config);
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    served.lock().unwrap().lost = Some((1_500, 10));
    let mut pace = pace();
    // Far above an in-process exchange (microseconds), short enough for ten losses.
    pace.exchange = Duration::from_millis(200);
    let bus = EthercatBus::start(
        config.bus_setup().expect("[ethercat]"),
        transport(served.clone()),
        pace,
    )
    .expect("OP");
    let run = run_virtual(&config, program, bus);
    assert_eq!(run.outcome.stop, StopReason::StaleFeedback { cycles: 4 });
    assert_disabled(&run, None);
    let health = run.bus.health();
    // Every lost frame was given up at the exchange timeout, none answered late.
    assert_eq!(health.unanswered, 10, "{}", run.bus.describe_health());
    assert_eq!(health.wrong_working_counter, 0);
}
