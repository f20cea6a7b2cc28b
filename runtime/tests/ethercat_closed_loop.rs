//! The reference experiment in closed loop over the emulated EtherCAT bus (feature
//! `ethercat`): the `ethercat` backend scans the line, checks the identities, writes the
//! start-up SDOs through CoE, configures DC SYNC0, reaches OP, and the runtime's cycle
//! enables the four drives and runs the program with one LRW per cycle. The drives behind
//! the line are the runtime's sim drives on the exact plant, so the run must track exactly
//! as the `sim` backend does with the same quantisation and the same one-cycle delay.
#![cfg(feature = "ethercat")]

mod common;
mod emulator;

use common::run_virtual;
use dualv_runtime::bus::Bus;
use dualv_runtime::cycle::{Phase, Record};
use dualv_runtime::pdo::{RxPdo, TxPdo};
use dualv_runtime::setup;
use dualv_tests::counting_alloc::{allocations, watch, CountingAllocator};
use dualv_trajectory::Program;
use emulator::esc::AlState;
use emulator::rig::{bus_config, line_of, served, start, IDENTITY};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

fn running(records: &[Record]) -> Vec<&Record> {
    records
        .iter()
        .filter(|r| r.phase == Phase::Running)
        .collect()
}

#[test]
fn the_reference_experiment_over_the_emulated_bus_tracks_exactly_as_the_sim_backend() {
    let config = bus_config("", [""; 4]);
    assert_eq!(config.sim.delay_cycles, 1);
    assert!(config.sim.encoder_quantisation && config.sim.torque_quantisation);
    let program = Program::reference(setup::timing(&config).unwrap()).unwrap();
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    let bus_run = run_virtual(
        &config,
        program.clone(),
        start(&config, &served).expect("the bus reaches OP"),
    );
    assert_eq!(
        bus_run.outcome.stop.kind(),
        "program_complete",
        "{}",
        bus_run.outcome.stop
    );
    let health = bus_run.bus.health();
    assert_eq!(health.unanswered, 0, "{}", bus_run.bus.describe_health());
    assert_eq!(health.wrong_working_counter, 0);
    // DC was configured: every exchange was a tx_rx_dc and every drive has SYNC0.
    assert!(health.sync0_offset_ns.is_some());
    {
        let served = served.lock().unwrap();
        for position in 0..4 {
            assert_eq!(served.line.al_state(position), AlState::Op);
            let sync0 = served.line.sync0(position).expect("SYNC0 active");
            assert_eq!(sync0.cycle as u64, 250_000);
        }
        // One drive cycle per LRW after the drives' first outputs.
        let drives = served.drives.as_ref().unwrap();
        assert!(drives.cycles() >= bus_run.outcome.cycles);
    }

    // The same config and program on the `sim` backend (its `delay_cycles = 1`, the bus's).
    let sim = common::run_sim(&config, program);
    assert_eq!(
        sim.outcome.stop.kind(),
        "program_complete",
        "{}",
        sim.outcome.stop
    );
    let (over_bus, on_sim) = (running(&bus_run.records), running(&sim.records));
    println!(
        "{} running cycles, {} in all; {}",
        over_bus.len(),
        bus_run.outcome.cycles,
        bus_run.bus.describe_health()
    );
    assert!(over_bus.len() > 40_000, "{} running cycles", over_bus.len());
    assert_eq!(over_bus.len(), on_sim.len());
    let mut worst: f64 = 0.0;
    for (b, s) in over_bus.iter().zip(&on_sim) {
        assert_eq!(b.time, s.time);
        for i in 0..3 {
            worst = worst.max((b.estimate[i] - s.estimate[i]).abs());
        }
        for j in 0..4 {
            worst = worst.max((b.q[j] - s.q[j]).abs());
            worst = worst.max((b.tau[j] - s.tau[j]).abs());
        }
    }
    // The same drives, the same plant, the same rounding (whole counts, whole per mille)
    // and the same delay: nothing but the bus stands between the two, and it carries
    // whole numbers losslessly.
    assert_eq!(worst, 0.0, "largest difference {worst:e}");
}

/// The backend's part of the cycle, `read` (the exchange, the unpacking) and `write` (the
/// packing), allocates nothing on the cycle's thread; the emulated line's thread may.
#[test]
fn the_exchange_of_a_cycle_allocates_nothing() {
    let config = bus_config("", [""; 4]);
    let program = Program::reference(setup::timing(&config).unwrap()).unwrap();
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    let mut bus = start(&config, &served).expect("the bus reaches OP");
    let mut tx = [TxPdo::default(); 4];
    let rx = [RxPdo::default(); 4];
    watch(true);
    for _ in 0..2_000 {
        bus.read(&mut tx).expect("fresh process data");
        bus.write(&rx).expect("packed");
    }
    watch(false);
    assert_eq!(allocations(), 0);
    let health = bus.health();
    assert_eq!((health.exchanges, health.unanswered), (2_000, 0));
    // The counter counts on this thread.
    watch(true);
    let v = std::hint::black_box(vec![1u8; 16]);
    watch(false);
    drop(v);
    assert_eq!(allocations(), 1);
}
