//! The cycle's wake-up locked to the DC time over the emulated bus (feature `ethercat`):
//! the line's bus time follows the host's (virtual) clock, running 100 ppm fast and out of
//! phase with it, so only the backend's deadline corrections can bring the frame to the
//! cycle start in the DC cycle and keep it there.
#![cfg(feature = "ethercat")]

mod common;
mod emulator;

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use common::run_on;
use dualv_runtime::clock::{Clock, VirtualClock};
use dualv_runtime::ethercat::dc_align::{DcAlign, ROUNDING_NS};
use dualv_runtime::setup;
use dualv_trajectory::Program;
use emulator::in_process::HostClock;
use emulator::rig::{bus_config, line_of, served, start, CYCLE_US, IDENTITY};

/// The host's virtual clock, published for the bus as the reference clock sees it:
/// `skew` ahead and 1/`ratio` fast.
struct Published {
    clock: VirtualClock,
    dc_now: Arc<AtomicU64>,
    skew_ns: u64,
    ratio: u64,
}

impl Published {
    fn publish(&self, host: u64) -> u64 {
        self.dc_now
            .store(host + self.skew_ns + host / self.ratio, Ordering::Relaxed);
        host
    }
}

impl Clock for Published {
    fn now(&mut self) -> u64 {
        let host = self.clock.now();
        self.publish(host)
    }

    fn sleep_until(&mut self, deadline: u64) -> u64 {
        let host = self.clock.sleep_until(deadline);
        self.publish(host)
    }
}

#[test]
fn a_host_clock_out_of_phase_and_drifting_locks_to_the_dc_cycle() {
    let config = bus_config("", [""; 4]);
    let program = Program::reference(setup::timing(&config).unwrap()).unwrap();
    let served = served(&config, line_of(&[IDENTITY; 4]), &program);
    let dc_now = Arc::new(AtomicU64::new(0));
    served.lock().unwrap().host_clock = Some(HostClock::of(dc_now.clone()));
    let clock = Published {
        clock: VirtualClock::new(),
        dc_now,
        skew_ns: 117_000,
        ratio: 10_000,
    };
    let bus = start(&config, &served).expect("the bus reaches OP");
    let bus_run = run_on(&config, program, bus, clock, || {}, || {});
    let report = bus_run.bus.describe_health();
    println!("{report}");
    assert_eq!(bus_run.outcome.stop.kind(), "program_complete", "{report}");
    let health = bus_run.bus.health();
    assert_eq!((health.unanswered, health.wrong_working_counter), (0, 0));
    // Whatever the phase, at most half a period to make up at 1/16 of it a cycle (8),
    // then 8 confirmations: the exchanges of start-up and the lock within 40.
    let locked_at = health.dc_locked_at.expect(&report);
    assert!(locked_at <= 40, "{report}");
    // Since: the drift (25 ns a cycle) is all the tracking loop has to take up; before
    // its integral has, the error grows at most to what the proportional gain alone
    // would leave, 4 x 25 ns (plus the rounding), far inside the lock window.
    let drift_ns = (CYCLE_US * 1e3) as i64 / 10_000;
    let bound = 4 * drift_ns + ROUNDING_NS;
    let window = DcAlign::new((CYCLE_US * 1e3) as u64, 0).lock_window_ns();
    assert!(bound < window);
    let (lo, hi) = health.dc_error_since_lock_ns.expect(&report);
    assert!(lo >= -bound && hi <= bound, "{report}");
}
