//! One cycle's decisions, between reading the drives and writing them: enabling, the
//! tracker's tick, the safety checks, and the one safe stop they all lead to. No
//! allocation, no I/O: the cycle calls it with the process data it exchanged.

use dualv_control::{Fault, SnapshotError, Tracker};
use dualv_model::Joints;

use crate::bus::BusFault;
use crate::cia402::{Command, PowerState, Statusword};
use crate::config::{Config, SafetyConfig};
use crate::cycle::enable::EnableWatch;
use crate::cycle::record::{Phase, Record};
use crate::cycle::stop::StopReason;
use crate::pdo::{RxPdo, TxPdo, DRIVES};
use crate::sections::DriveConfig;

/// The runtime's state between cycles.
#[derive(Clone, Debug)]
pub struct Supervisor {
    tracker: Tracker,
    drives: [DriveConfig; DRIVES],
    safety: SafetyConfig,
    enable: EnableWatch,
    phase: Phase,
    /// The first reason, latched.
    stop: Option<StopReason>,
    /// A reason found after the write (watchdog, host): acted on at the next cycle.
    pending: Option<StopReason>,
    /// After a stop request: the segment to finish.
    finish_segment: Option<usize>,
    stale: u32,
    last_q: Joints,
}

impl Supervisor {
    /// A supervisor for `tracker` (idle) and the drives of `config`.
    pub fn new(tracker: Tracker, config: &Config) -> Self {
        // Whole cycles that cover the timeout; the slack keeps 20 ms / 100 us at 200.
        let ratio = config.cycle.enable_timeout_ms * 1e3 / config.cycle.period_us;
        let cycles = (ratio - 1e-9 * ratio).ceil() as u64;
        Supervisor {
            tracker,
            drives: core::array::from_fn(|i| config.drive[i].clone()),
            safety: config.safety.clone(),
            enable: EnableWatch::new(cycles.max(1)),
            phase: Phase::Enabling,
            stop: None,
            pending: None,
            finish_segment: None,
            stale: 0,
            last_q: Joints::zeros(),
        }
    }

    /// The phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The latched stop reason.
    pub fn stop_reason(&self) -> Option<StopReason> {
        self.stop
    }

    /// The tracker.
    pub fn tracker(&self) -> &Tracker {
        &self.tracker
    }

    /// Moves the running state (tick index, filter histories, status) into `other`, a
    /// tracker of the same program with other gains, and makes it the one that runs; the
    /// old one is left in `other`. Refused (nothing changes) if the state does not restore.
    pub fn swap_tracker(&mut self, other: &mut Tracker) -> Result<(), SnapshotError> {
        other.restore(&self.tracker.snapshot())?;
        core::mem::swap(&mut self.tracker, other);
        Ok(())
    }

    /// Stops at the next cycle for `reason` (a cause found outside the decisions: the
    /// watchdog). The first reason wins.
    pub fn latch(&mut self, reason: StopReason) {
        if self.stop.is_none() && self.pending.is_none() {
            self.pending = Some(reason);
        }
    }

    /// One cycle: from the drives' `tx` (and whether they were fresh) to the commands in
    /// `rx`, filling `record`. `stop_requested` asks for a controlled stop.
    pub fn step(
        &mut self,
        tx: &[TxPdo; DRIVES],
        fresh: Result<(), BusFault>,
        stop_requested: bool,
        rx: &mut [RxPdo; DRIVES],
        record: &mut Record,
    ) {
        // Decoded once: the record and the running cycle's checks read the same states.
        let states = tx.map(|pdo| Statusword(pdo.statusword).state());
        for (code, state) in record.drive_state.iter_mut().zip(states) {
            *code = state.map_or(255, PowerState::code);
        }
        if self.phase == Phase::Running {
            // The tick this cycle runs (or would have run, when it stops first).
            record.time = self.tracker.time();
        }
        let reason = match (self.pending.take(), self.phase) {
            (Some(reason), _) => Some(reason),
            (None, Phase::Stopped) => None,
            // The cycle that enables the last drive runs the first tick, as the closed loop
            // starts and ticks on the same measurement.
            (None, Phase::Enabling) => match self.enable_cycle(tx, fresh, stop_requested, rx) {
                None if self.phase == Phase::Running => {
                    self.run_cycle(tx, &states, fresh, stop_requested, rx, record)
                }
                other => other,
            },
            (None, Phase::Running) => {
                self.run_cycle(tx, &states, fresh, stop_requested, rx, record)
            }
        };
        if let Some(reason) = reason {
            self.stop = Some(reason);
            self.phase = Phase::Stopped;
            record.stop = Some(reason);
        }
        if self.phase == Phase::Stopped {
            let command = match self.stop {
                Some(r) if r.is_normal() => Command::SwitchOn,
                _ => Command::QuickStop,
            };
            for pdo in rx.iter_mut() {
                pdo.controlword = command.word();
                pdo.target_torque = 0.0;
            }
            record.tau = [0.0; DRIVES];
        }
        record.phase = self.phase;
    }

    /// After the write: what the next cycle needs that does not depend on its measurement,
    /// done now so that its torque goes out sooner: the next tick's reference sample, its
    /// desired joint state and its feedforward ([`Tracker::prepare_next`], which that tick
    /// then uses instead of computing them itself: the same values, bit for bit).
    pub fn after_write(&mut self) {
        if self.phase == Phase::Running {
            self.tracker.prepare_next();
        }
    }

    // Cold: runs only until the drives are enabled; kept out of line so that the running
    // cycle's code stays compact in the instruction cache.
    #[cold]
    #[inline(never)]
    fn enable_cycle(
        &mut self,
        tx: &[TxPdo; DRIVES],
        fresh: Result<(), BusFault>,
        stop_requested: bool,
        rx: &mut [RxPdo; DRIVES],
    ) -> Option<StopReason> {
        if stop_requested {
            return Some(StopReason::Requested);
        }
        if let Err(BusFault::Failed(what)) = fresh {
            return Some(StopReason::Backend(what));
        }
        match self.enable.step(tx, rx) {
            Err(reason) => Some(reason),
            Ok(false) => None,
            Ok(true) => {
                let q = match self.joints(tx) {
                    Ok(q) => q,
                    Err(reason) => return Some(reason),
                };
                if let Err(fault) = self.tracker.start(&q) {
                    return Some(StopReason::Controller(fault));
                }
                self.phase = Phase::Running;
                None
            }
        }
    }

    fn run_cycle(
        &mut self,
        tx: &[TxPdo; DRIVES],
        states: &[Option<PowerState>; DRIVES],
        fresh: Result<(), BusFault>,
        stop_requested: bool,
        rx: &mut [RxPdo; DRIVES],
        record: &mut Record,
    ) -> Option<StopReason> {
        let q = match fresh {
            Err(BusFault::Failed(what)) => return Some(StopReason::Backend(what)),
            Err(BusFault::Stale) => {
                self.stale += 1;
                if self.stale > self.safety.max_stale_cycles {
                    return Some(StopReason::StaleFeedback { cycles: self.stale });
                }
                self.last_q
            }
            Ok(()) => {
                self.stale = 0;
                if let Err(reason) = self.check_drives(tx, states) {
                    return Some(reason);
                }
                match self.joints(tx) {
                    Ok(q) => q,
                    Err(reason) => return Some(reason),
                }
            }
        };
        self.last_q = q;
        // Only what the cycle sends and records, not the whole output (51 values).
        let (torque, estimate) = match self.tracker.tick(&q) {
            Ok(out) => (out.torque, out.pose_estimate),
            Err(Fault::TrackingError {
                joint,
                error,
                limit,
            }) => {
                return Some(StopReason::FollowingError {
                    drive: joint,
                    error,
                    limit,
                })
            }
            Err(fault) => return Some(StopReason::Controller(fault)),
        };
        let sample = self.tracker.sample();
        for j in 0..DRIVES {
            rx[j].controlword = Command::EnableOperation.word();
            rx[j].target_torque = self.drives[j].nm_to_per_mille(torque[j]);
            record.q[j] = q[j];
            record.tau[j] = torque[j];
        }
        for i in 0..3 {
            record.desired[i] = sample.pose[i];
            record.estimate[i] = estimate[i];
        }
        record.time = sample.time;
        record.segment = sample.segment as u32;
        if stop_requested && self.finish_segment.is_none() {
            self.finish_segment = Some(sample.segment);
        }
        match self.finish_segment {
            Some(segment) if segment != sample.segment => Some(StopReason::Requested),
            _ if self.tracker.finished() => Some(StopReason::ProgramComplete),
            _ => None,
        }
    }

    /// Each drive must be in "operation enabled" (`states`, decoded from `tx`), report no
    /// fault and no torque beyond its limit.
    fn check_drives(
        &self,
        tx: &[TxPdo; DRIVES],
        states: &[Option<PowerState>; DRIVES],
    ) -> Result<(), StopReason> {
        for (j, (pdo, &state)) in tx.iter().zip(states).enumerate() {
            let word = Statusword(pdo.statusword);
            if word.fault() || state != Some(PowerState::OperationEnabled) {
                return Err(StopReason::DriveFault {
                    drive: j,
                    state,
                    error_code: pdo.error_code,
                });
            }
            let torque = self.drives[j].per_mille_to_nm(pdo.torque);
            if torque.abs() > self.drives[j].torque_limit * (1.0 + self.safety.torque_tolerance) {
                return Err(StopReason::TorqueLimit { drive: j, torque });
            }
        }
        Ok(())
    }

    /// The joint angles [rad], finite and inside their windows.
    fn joints(&self, tx: &[TxPdo; DRIVES]) -> Result<Joints, StopReason> {
        let mut q = Joints::zeros();
        for j in 0..DRIVES {
            if !tx[j].position.is_finite() {
                return Err(StopReason::NonFinitePosition { drive: j });
            }
            q[j] = self.drives[j].counts_to_rad(tx[j].position);
            if !(self.safety.joint_min[j]..=self.safety.joint_max[j]).contains(&q[j]) {
                return Err(StopReason::JointWindow {
                    drive: j,
                    angle: q[j],
                });
            }
        }
        Ok(q)
    }
}
