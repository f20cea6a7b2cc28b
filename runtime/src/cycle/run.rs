//! The cycle: sleep to an absolute deadline, read, decide, write, prepare the next cycle,
//! record. Everything it
//! touches was built before; it allocates nothing, locks nothing and logs nothing.

use core::sync::atomic::{AtomicBool, Ordering};

use crate::bus::Bus;
use crate::cia402::{Command, PowerState, Statusword};
use crate::clock::Clock;
use crate::cycle::record::Record;
use crate::cycle::stop::StopReason;
use crate::cycle::supervisor::Supervisor;
use crate::cycle::watchdog::Watchdog;
use crate::pdo::{RxPdo, TxPdo, DRIVES};

/// Where records go (the telemetry ring); `false` when a record had to be dropped.
pub trait Sink {
    /// Takes one record without blocking.
    fn push(&mut self, record: &Record) -> bool;
}

/// A preallocated vector (tests): drops what does not fit its capacity.
impl Sink for Vec<Record> {
    fn push(&mut self, record: &Record) -> bool {
        if self.len() < self.capacity() {
            Vec::push(self, *record);
            true
        } else {
            false
        }
    }
}

/// What steers the cycle from outside, taken at each cycle boundary: the signal flag, the
/// host interface. Neither call may block, allocate or make a system call.
pub trait Control {
    /// Before the read: applies pending commands; true while a stop is asked.
    fn boundary(&mut self, supervisor: &mut Supervisor) -> bool;

    /// After the record: publishes the state.
    fn publish(&mut self, _record: &Record, _overruns: u64) {}
}

/// SIGINT/SIGTERM alone.
impl Control for &AtomicBool {
    fn boundary(&mut self, _: &mut Supervisor) -> bool {
        self.load(Ordering::Relaxed)
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The stop's reason.
    pub stop: StopReason,
    /// Cycles run, the stop's included.
    pub cycles: u64,
    /// Overruns counted by the watchdog.
    pub overruns: u64,
    /// Records the sink could not take.
    pub dropped: u64,
    /// The drives' states after the disable that follows the stop.
    pub final_states: [Option<PowerState>; DRIVES],
}

/// Cycles after the stop to bring the drives to "switch on disabled".
const DISABLE_CYCLES: u64 = 100;

/// Runs cycles every `period_ns` until the supervisor stops, then disables the drives.
pub fn run(
    supervisor: &mut Supervisor,
    bus: &mut impl Bus,
    clock: &mut impl Clock,
    sink: &mut impl Sink,
    watchdog: &mut Watchdog,
    control: &mut impl Control,
    period_ns: u64,
) -> Outcome {
    let mut tx = [TxPdo::default(); DRIVES];
    let mut rx = [RxPdo::default(); DRIVES];
    let mut deadline = clock.now() + period_ns;
    let mut dropped = 0;
    let mut cycle = 0;
    let stop = loop {
        let wake = clock.sleep_until(deadline);
        let mut record = Record::empty(cycle);
        let requested = control.boundary(supervisor);
        let fresh = bus.read(&mut tx);
        let read = clock.now();
        supervisor.step(&tx, fresh, requested, &mut rx, &mut record);
        let decided = clock.now();
        if let Err(fault) = bus.write(&rx) {
            supervisor.latch(StopReason::Backend(match fault {
                crate::bus::BusFault::Failed(what) => what,
                crate::bus::BusFault::Stale => "write not acknowledged",
            }));
        }
        let written = clock.now();
        supervisor.after_write();
        let end = clock.now();
        record.latency_ns = wake.saturating_sub(deadline);
        record.execution_ns = decided.saturating_sub(read);
        record.io_ns = written.saturating_sub(wake) - record.execution_ns;
        record.prepare_ns = end.saturating_sub(written);
        if let Some(reason) = watchdog.check(record.latency_ns, end.saturating_sub(wake)) {
            supervisor.latch(reason);
        }
        control.publish(&record, watchdog.total);
        if !sink.push(&record) {
            dropped += 1;
        }
        cycle += 1;
        let aligned = deadline.saturating_add_signed(bus.deadline_correction_ns(record.latency_ns));
        deadline = next_deadline(aligned, end, period_ns);
        if let Some(reason) = record.stop {
            break reason;
        }
    };
    let final_states = disable(bus, clock, &mut tx, &mut rx, deadline, period_ns);
    Outcome {
        stop,
        cycles: cycle,
        overruns: watchdog.total,
        dropped,
        final_states,
    }
}

/// The next period boundary after `deadline` that is still ahead of `now`: after an
/// overrun the cycle skips the deadlines it missed (the watchdog has counted it) instead of
/// running them back to back, as cyclictest does, so one stall is one late cycle.
pub(crate) fn next_deadline(deadline: u64, now: u64, period_ns: u64) -> u64 {
    let next = deadline + period_ns;
    if now < next {
        next
    } else {
        next + (now - next) / period_ns * period_ns + period_ns
    }
}

/// "Disable voltage" with zero torque until every drive is in "switch on disabled" (or
/// faulted), for at most [`DISABLE_CYCLES`].
fn disable(
    bus: &mut impl Bus,
    clock: &mut impl Clock,
    tx: &mut [TxPdo; DRIVES],
    rx: &mut [RxPdo; DRIVES],
    mut deadline: u64,
    period_ns: u64,
) -> [Option<PowerState>; DRIVES] {
    let mut states = [None; DRIVES];
    for _ in 0..DISABLE_CYCLES {
        clock.sleep_until(deadline);
        deadline += period_ns;
        if bus.read(tx).is_ok() {
            for j in 0..DRIVES {
                states[j] = Statusword(tx[j].statusword).state();
            }
        }
        let done = states
            .iter()
            .all(|s| matches!(s, Some(PowerState::SwitchOnDisabled | PowerState::Fault)));
        if done {
            break;
        }
        for pdo in rx.iter_mut() {
            pdo.controlword = Command::DisableVoltage.word();
            pdo.target_torque = 0.0;
        }
        if bus.write(rx).is_err() {
            break;
        }
    }
    states
}

#[cfg(test)]
mod tests {
    use super::next_deadline;

    #[test]
    fn missed_deadlines_are_skipped_not_run_back_to_back() {
        // On time: the next period.
        assert_eq!(next_deadline(1000, 1050, 100), 1100);
        // Ended exactly at the next deadline or later: the first boundary still ahead.
        assert_eq!(next_deadline(1000, 1100, 100), 1200);
        assert_eq!(next_deadline(1000, 1350, 100), 1400);
        assert_eq!(next_deadline(1000, 1399, 100), 1400);
    }
}
