//! A trajectory program and a controller run together on the tick grid t_k = k h: what the
//! controller FMU and the drive runtime both execute.

use dualv_model::Joints;
use dualv_trajectory::{Program, Sample};

use crate::controller::Controller;
use crate::fault::Fault;
use crate::state::{Reference, Status, TickOutput, TrackerState};
use crate::state_error::SnapshotError;

/// Samples the program at t_k = k h (never accumulated) and ticks the controller.
#[derive(Clone, Debug)]
pub struct Tracker {
    program: Program,
    controller: Controller,
    next_tick: u64,
    sample: Sample,
    /// The sample of tick `.0` when it was asked for before that tick ran
    /// ([`Tracker::upcoming`]), so the tick does not sample the program twice.
    upcoming: Option<(u64, Sample)>,
}

impl Tracker {
    /// Pairs a loaded program with a built controller (idle until [`Tracker::start`]).
    pub fn new(program: Program, controller: Controller) -> Self {
        let sample = program.sample(0.0);
        Tracker {
            program,
            controller,
            next_tick: 0,
            sample,
            upcoming: None,
        }
    }

    /// Starts at tick 0 from measured angles `q` [rad]; refuses if the robot is not at the
    /// program's first pose (see [`Controller::start`]).
    pub fn start(&mut self, q: &Joints) -> Result<(), Fault> {
        self.controller.reset();
        self.next_tick = 0;
        self.upcoming = None;
        self.sample = self.program.sample(0.0);
        self.controller.start(q, &Reference::from(&self.sample))
    }

    /// Time of the next tick [s].
    pub fn time(&self) -> f64 {
        self.next_tick as f64 * self.controller.config().period
    }

    /// Index of the next tick.
    pub fn tick_index(&self) -> u64 {
        self.next_tick
    }

    /// One tick at [`Tracker::time`] with measured angles `q` [rad]. After the program's
    /// end the reference holds its last pose.
    pub fn tick(&mut self, q: &Joints) -> Result<&TickOutput, Fault> {
        self.sample = match self.upcoming.take() {
            Some((tick, sample)) if tick == self.next_tick => sample,
            _ => self.program.sample(self.time()),
        };
        self.next_tick += 1;
        let reference = Reference::from(&self.sample);
        self.controller.tick(q, &reference)
    }

    /// The reference sample of the next tick (at [`Tracker::time`]), before it runs: what a
    /// master reads as the desired pose at the current communication point. Kept for that
    /// tick, which then does not sample the program again; borrowed, not copied, since a
    /// master reads it at every communication point.
    pub fn upcoming(&mut self) -> &Sample {
        let tick = self.next_tick;
        if !matches!(self.upcoming, Some((kept, _)) if kept == tick) {
            self.upcoming = None;
        }
        let (time, program) = (self.time(), &self.program);
        let (_, sample) = self
            .upcoming
            .get_or_insert_with(|| (tick, program.sample(time)));
        sample
    }

    /// Samples the next tick's reference (as [`Tracker::upcoming`]) and computes the part of
    /// that tick that does not depend on the measured angles ([`Controller::prepare`]: the
    /// desired joint state and the feedforward), for a loop to call after it has sent a
    /// torque, so that the next torque goes out sooner. The next tick's results are the same
    /// bits with or without it.
    pub fn prepare_next(&mut self) {
        let reference = Reference::from(self.upcoming());
        self.controller.prepare(&reference);
    }

    /// The reference sample of the last tick (segment, lambda, X_d and derivatives).
    pub fn sample(&self) -> &Sample {
        &self.sample
    }

    /// True once the tick time has passed the program's end.
    pub fn finished(&self) -> bool {
        self.time() > self.program.duration()
    }

    /// The program.
    pub fn program(&self) -> &Program {
        &self.program
    }

    /// The controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    /// Idle, running or faulted.
    pub fn status(&self) -> Status {
        self.controller.status()
    }

    /// The runtime state, to resume this run later with [`Tracker::restore`].
    pub fn snapshot(&self) -> TrackerState {
        TrackerState {
            next_tick: self.next_tick,
            controller: self.controller.snapshot(),
        }
    }

    /// Goes back to the state before the last tick, as if it had not run (see
    /// [`Controller::undo_tick`]: no copy); `false`, and nothing changed, when the state was
    /// changed since (start, restore, an undo) or no tick ran. The reference sample of the
    /// tick before is recomputed exactly as [`Tracker::tick`] computed it.
    pub fn undo_tick(&mut self) -> bool {
        if !self.controller.undo_tick() {
            return false;
        }
        // The undone tick's sample is kept for it, which runs again next.
        self.next_tick -= 1;
        self.upcoming = Some((self.next_tick, self.sample));
        self.sample = self.sample_of_last_tick();
        true
    }

    /// The state before the last tick, while [`Tracker::undo_tick`] could go back to it: what
    /// a snapshot taken just before that tick would have given.
    pub fn snapshot_before_last_tick(&self) -> Option<TrackerState> {
        self.controller
            .state_before_last_tick()
            .map(|controller| TrackerState {
                next_tick: self.next_tick - 1,
                controller: *controller,
            })
    }

    /// The reference sample of the tick before [`Tracker::tick_index`] (of tick 0 before any).
    fn sample_of_last_tick(&self) -> Sample {
        let last = self.next_tick.saturating_sub(1);
        self.program
            .sample(last as f64 * self.controller.config().period)
    }

    /// Puts back a state taken by [`Tracker::snapshot`] of a tracker built with the same
    /// program, model and options (see [`Controller::restore`]). The reference sample of the
    /// last tick is recomputed exactly as [`Tracker::tick`] computed it. Refuses an invalid
    /// state and leaves the tracker unchanged.
    pub fn restore(&mut self, state: &TrackerState) -> Result<(), SnapshotError> {
        self.controller.restore(&state.controller)?;
        self.next_tick = state.next_tick;
        self.upcoming = None;
        self.sample = self.sample_of_last_tick();
        Ok(())
    }
}
