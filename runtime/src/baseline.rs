//! The execution-time baseline (`dualv-drive baseline`): the cycle's skeleton (an absolute
//! deadline on the monotonic clock, the configured period, priority and CPU, the same
//! real-time set-up) running a fixed workload calibrated to a given median instead of the
//! controller.
//!
//! The workload executes the same instructions every cycle, so whatever its execution time
//! shows beyond its median comes from the machine: preemption, the host taking the vCPU
//! (steal), interrupts, caches evicted during the sleep. cyclictest does this for the
//! wake-up; this does it for the execution time. The runtime's distribution read next to
//! the baseline's, in the same run, tells the code's part from the machine's.

use core::hint::black_box;

use crate::clock::{Clock, MonotonicClock};
use crate::config::Config;
use crate::cycle::run::next_deadline;
use crate::rt::{self, RtReport};
use crate::telemetry::stats::{Distribution, TimingStats};

/// A fixed amount of work: `steps` dependent floating-point updates, no memory beyond a
/// few registers and the stack slot `black_box` forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FixedWork {
    /// Iterations of the dependent chain.
    pub steps: u64,
}

impl FixedWork {
    /// Runs the work on `seed`; the result depends on every step (nothing can be skipped).
    #[inline(never)]
    pub fn run(&self, seed: f64) -> f64 {
        let mut x = seed;
        for _ in 0..self.steps {
            // black_box keeps the chain a loop of real operations (no closed form, no
            // vectorisation); the constants keep x bounded.
            x = black_box(x) * 0.999_999_9 + 1e-9;
        }
        x
    }
}

/// One baseline cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Sample {
    /// Wake-up latency [ns].
    pub latency_ns: u64,
    /// The workload's execution time [ns].
    pub execution_ns: u64,
}

/// Runs one cycle per slot of `samples` every `period_ns` on `clock`, the workload in each,
/// and fills the slots. Nothing in the loop allocates or makes a system call other than
/// the sleep and the clock; missed deadlines are skipped as the runtime's cycle skips them.
/// Returns the overruns (cycles ending after the next deadline).
pub fn run(
    clock: &mut impl Clock,
    work: &FixedWork,
    period_ns: u64,
    samples: &mut [Sample],
) -> u64 {
    let mut deadline = clock.now() + period_ns;
    let mut value = 1.0;
    let mut overruns = 0;
    for slot in samples.iter_mut() {
        let wake = clock.sleep_until(deadline);
        let start = clock.now();
        value = work.run(value);
        let end = clock.now();
        *slot = Sample {
            latency_ns: wake.saturating_sub(deadline),
            execution_ns: end.saturating_sub(start),
        };
        if end > deadline + period_ns {
            overruns += 1;
        }
        deadline = next_deadline(deadline, end, period_ns);
    }
    black_box(value);
    overruns
}

/// The median execution time of `samples` [ns] (the upper one of an even count); 0 for
/// none. Sorts the slice.
pub fn median_execution(samples: &mut [Sample]) -> u64 {
    samples.sort_unstable_by_key(|s| s.execution_ns);
    samples.get(samples.len() / 2).map_or(0, |s| s.execution_ns)
}

/// The steps that take `target_ns` when `steps` took `measured_ns` (the work is linear in
/// its steps); at least 1.
pub fn rescale(steps: u64, measured_ns: u64, target_ns: u64) -> u64 {
    let ratio = target_ns as f64 / measured_ns.max(1) as f64;
    ((steps as f64 * ratio).round() as u64).max(1)
}

/// Rounds of calibration in the cycle's skeleton (each rescales the steps by the median it
/// measured: the first from a warm guess, the next corrects what the sleep adds).
pub const CALIBRATION_ROUNDS: usize = 3;

/// Finds the workload whose median execution time in the cycle's skeleton (after the sleep,
/// caches as the sleep leaves them) is `target_ns`: a warm guess, then
/// [`CALIBRATION_ROUNDS`] runs over `scratch` (its length in cycles each), each rescaling
/// by the median it measured. Returns the work and the last median measured [ns].
pub fn calibrate(
    clock: &mut impl Clock,
    target_ns: u64,
    period_ns: u64,
    scratch: &mut [Sample],
) -> (FixedWork, u64) {
    // Warm guess: time a fixed number of steps back to back.
    let probe = FixedWork { steps: 10_000 };
    let start = clock.now();
    black_box(probe.run(1.0));
    let warm = clock.now().saturating_sub(start);
    let mut work = FixedWork {
        steps: rescale(probe.steps, warm, target_ns),
    };
    let mut median = 0;
    for _ in 0..CALIBRATION_ROUNDS {
        run(clock, &work, period_ns, scratch);
        median = median_execution(scratch);
        work.steps = rescale(work.steps, median, target_ns);
    }
    (work, median)
}

/// The samples as CSV in the columns of the runtime's log that they share (quoted header,
/// one row per cycle), so that the same scripts bin both.
pub fn to_csv(samples: &[Sample], out: &mut impl std::io::Write) -> std::io::Result<()> {
    writeln!(out, "\"cycle\",\"latency_ns\",\"execution_ns\"")?;
    for (cycle, s) in samples.iter().enumerate() {
        writeln!(out, "{cycle},{},{}", s.latency_ns, s.execution_ns)?;
    }
    Ok(())
}

/// Cycles per calibration round (0.2 s at 10 kHz).
pub const CALIBRATION_CYCLES: usize = 2000;

/// What `dualv-drive baseline` measured.
#[derive(Clone, Debug)]
pub struct BaselineReport {
    /// The real-time set-up, as the runtime reports it.
    pub rt: RtReport,
    /// The calibrated workload.
    pub work: FixedWork,
    /// The median asked for [ns].
    pub target_ns: u64,
    /// The median of the last calibration round [ns].
    pub calibrated_ns: u64,
    /// Cycles that ended after the next deadline.
    pub overruns: u64,
    /// Wake-up latency.
    pub latency: Distribution,
    /// The workload's execution time.
    pub execution: Distribution,
}

impl core::fmt::Display for BaselineReport {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.rt)?;
        writeln!(
            f,
            "fixed work: {} steps, calibrated median {:.2} us (asked {:.2} us)",
            self.work.steps,
            self.calibrated_ns as f64 * 1e-3,
            self.target_ns as f64 * 1e-3
        )?;
        writeln!(
            f,
            "cycles: {}, overruns: {}",
            self.execution.count, self.overruns
        )?;
        writeln!(f, "wake-up latency: {}", self.latency)?;
        writeln!(f, "execution time:  {}", self.execution)
    }
}

/// `dualv-drive baseline`: the real-time set-up of `config.cycle` on the calling thread,
/// the workload calibrated to `target_ns`, then `cycles` cycles at the configured period,
/// written to `csv`. `require_rt` makes a failed set-up step fatal.
pub fn session(
    config: &Config,
    target_ns: u64,
    cycles: usize,
    csv: &std::path::Path,
    require_rt: bool,
) -> Result<BaselineReport, String> {
    let period_ns = (config.cycle.period_us * 1e3).round() as u64;
    // Everything the loop writes exists before the first cycle (and is locked with it).
    let mut samples = vec![Sample::default(); cycles];
    let mut scratch = vec![Sample::default(); CALIBRATION_CYCLES];
    let rt = rt::prepare(&config.cycle);
    if require_rt {
        rt.require()?;
    }
    let mut clock = MonotonicClock;
    let (work, calibrated_ns) = calibrate(&mut clock, target_ns, period_ns, &mut scratch);
    let overruns = run(&mut clock, &work, period_ns, &mut samples);
    rt::normal_priority();
    let mut stats = TimingStats::new();
    for s in &samples {
        stats.record(s.latency_ns, s.execution_ns, 0);
    }
    let file =
        std::fs::File::create(csv).map_err(|e| format!("cannot create {}: {e}", csv.display()))?;
    to_csv(&samples, &mut std::io::BufWriter::new(file))
        .map_err(|e| format!("cannot write {}: {e}", csv.display()))?;
    Ok(BaselineReport {
        rt,
        work,
        target_ns,
        calibrated_ns,
        overruns,
        latency: stats.latency(),
        execution: stats.execution(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Virtual time in which each reading of the clock costs `tick` [ns] (the workload
    /// between two readings then takes exactly `tick`), and wake-ups `late.0..late.1` come
    /// `late.2` [ns] late.
    struct SteppingClock {
        now: u64,
        tick: u64,
        wakes: u64,
        late: (u64, u64, u64),
    }

    impl SteppingClock {
        fn new(tick: u64, late: (u64, u64, u64)) -> Self {
            SteppingClock {
                now: 0,
                tick,
                wakes: 0,
                late,
            }
        }
    }

    impl Clock for SteppingClock {
        fn now(&mut self) -> u64 {
            self.now += self.tick;
            self.now
        }
        fn sleep_until(&mut self, deadline: u64) -> u64 {
            let (from, to, ns) = self.late;
            let late = if (from..to).contains(&self.wakes) {
                ns
            } else {
                0
            };
            self.wakes += 1;
            self.now = self.now.max(deadline + late);
            self.now
        }
    }

    #[test]
    fn the_loop_reports_each_wake_ups_lateness_and_the_work_between_the_readings() {
        let mut clock = SteppingClock::new(1_000, (3, 5, 40_000));
        let mut samples = [Sample::default(); 8];
        let overruns = run(&mut clock, &FixedWork { steps: 5 }, 100_000, &mut samples);
        for (i, s) in samples.iter().enumerate() {
            let late = if (3..5).contains(&i) { 40_000 } else { 0 };
            assert_eq!(s.latency_ns, late, "cycle {i}");
            assert_eq!(s.execution_ns, 1_000, "cycle {i}");
        }
        assert_eq!(overruns, 0);
    }

    #[test]
    fn a_late_wake_up_that_ends_past_the_next_deadline_is_an_overrun_and_is_skipped() {
        let mut clock = SteppingClock::new(1_000, (1, 2, 250_000));
        let mut samples = [Sample::default(); 4];
        let overruns = run(&mut clock, &FixedWork { steps: 1 }, 100_000, &mut samples);
        assert_eq!(overruns, 1);
        // The cycle after the stall sleeps to the first deadline still ahead: on time.
        assert_eq!(samples[2].latency_ns, 0);
    }

    #[test]
    fn median_and_rescale() {
        let mut s: Vec<Sample> = [5, 1, 9, 3, 7]
            .iter()
            .map(|&e| Sample {
                latency_ns: 0,
                execution_ns: e,
            })
            .collect();
        assert_eq!(median_execution(&mut s), 5);
        assert_eq!(median_execution(&mut []), 0);
        assert_eq!(rescale(1000, 500, 1000), 2000);
        assert_eq!(rescale(1000, 2000, 1000), 500);
        assert_eq!(rescale(3, 0, 0), 1);
    }

    #[test]
    fn the_work_depends_on_every_step() {
        let a = FixedWork { steps: 10 }.run(1.0);
        let b = FixedWork { steps: 11 }.run(1.0);
        assert_ne!(a, b);
    }

    #[test]
    fn csv_has_the_runtime_logs_column_names() {
        let mut out = Vec::new();
        let samples = [Sample {
            latency_ns: 7,
            execution_ns: 1200,
        }];
        to_csv(&samples, &mut out).unwrap();
        assert_eq!(
            String::from_utf8(out).unwrap(),
            "\"cycle\",\"latency_ns\",\"execution_ns\"\n0,7,1200\n"
        );
    }
}
