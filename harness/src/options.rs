//! What the user asks of a run: the [`SimulationOptions`], the master [`Algorithm`], and
//! the [`Grid`] of communication points they resolve to on a system.
use std::path::PathBuf;

use crate::binary::Status;
use crate::system::System;
use crate::{Error, Result};

/// How components are stepped within one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// At each communication point, components are exchanged one after the other in the
    /// feedthrough order, so an input that feeds through gets its source's output at the
    /// same point (see the master's documentation).
    #[default]
    GaussSeidel,
    /// All from the outputs at t_n.
    Jacobi,
}

/// What to run and record.
#[derive(Debug, Clone, Default)]
pub struct SimulationOptions {
    /// Start time [s]; default: the system's, else 0.
    pub start_time: Option<f64>,
    /// Stop time [s]; default: the system's, else start + 1.
    pub stop_time: Option<f64>,
    /// Communication step h [s]; default: the system's, else (stop - start) / 500.
    pub step_size: Option<f64>,
    /// Gauss-Seidel (default) or Jacobi.
    pub algorithm: Algorithm,
    /// Qualified names of the variables to record; default: every output.
    pub outputs: Option<Vec<String>>,
    /// A CSV of input signals (fmpy's `input=`, the layout the harness writes): a `time`
    /// column, then one column per unconnected input, by qualified name.
    pub input_file: Option<PathBuf>,
    /// Call `fmi2SetDebugLogging`-style logging on at instantiation.
    pub debug_logging: bool,
    /// Print every message the FMUs log to standard error.
    pub echo_log: bool,
    /// The least status of the messages printed with `echo_log` (default: every message).
    pub echo_level: Option<Status>,
    /// Show a progress bar on standard error.
    pub progress: bool,
}

/// The most values (times included) a run may record: 2^28 f64, 2 GiB. A grid whose rows
/// would exceed it is refused before anything is loaded (issue 12, item 14).
pub const MAX_RECORDED_VALUES: u64 = 1 << 28;

/// The resolved grid of an experiment: t_n = t_0 + n h for n < N, and t_N the stop time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// t_0 [s].
    pub start_time: f64,
    /// The stop time [s].
    pub stop_time: f64,
    /// h [s].
    pub step_size: f64,
    /// N: the number of communication steps.
    pub steps: u64,
    /// Whether the last step is shorter than h, ending on a stop time off the grid.
    pub short_last_step: bool,
}

impl Grid {
    /// The grid for these options on this system.
    pub fn new(system: &System, options: &SimulationOptions) -> Result<Self> {
        let start_time = options
            .start_time
            .or(system.default_start_time)
            .unwrap_or(0.0);
        let stop_time = options
            .stop_time
            .or(system.default_stop_time)
            .unwrap_or(start_time + 1.0);
        let step_size = options
            .step_size
            .or(system.default_step_size)
            .unwrap_or((stop_time - start_time) / 500.0);
        Self::from_times(start_time, stop_time, step_size)
    }

    /// The grid from t_0 to the stop time with step h: N steps of h when the stop time is
    /// on the grid up to rounding (1e-9 of a step), else the whole steps that fit and a
    /// last shorter one that ends on the stop time, as fmpy does.
    pub fn from_times(start_time: f64, stop_time: f64, step_size: f64) -> Result<Self> {
        let invalid = |message: String| Err(Error::InvalidExperiment { message });
        if !start_time.is_finite() || !stop_time.is_finite() || stop_time < start_time {
            return invalid(format!(
                "the stop time {stop_time} must be finite and not before the start time \
                 {start_time}"
            ));
        }
        if !(step_size.is_finite() && step_size > 0.0) {
            return invalid(format!(
                "the step size must be positive but was {step_size}"
            ));
        }
        let end = start_time.abs().max(stop_time.abs());
        if end + step_size == end {
            return invalid(format!(
                "the step size {step_size} s is below the resolution of the time {end} s \
                 (t + h == t)"
            ));
        }
        let ratio = (stop_time - start_time) / step_size;
        let whole = ratio.round();
        let on_grid = (ratio - whole).abs() <= 1e-9 * ratio.max(1.0);
        let steps = if on_grid { whole } else { ratio.ceil() };
        if steps > MAX_RECORDED_VALUES as f64 {
            return invalid(format!(
                "{steps} steps ((stop {stop_time} - start {start_time}) / step {step_size}) is \
                 more than the harness runs ({MAX_RECORDED_VALUES}); use a larger step"
            ));
        }
        Ok(Grid {
            start_time,
            stop_time,
            step_size,
            steps: steps as u64,
            short_last_step: !on_grid,
        })
    }

    /// t_n: t_0 + n h, computed, never accumulated; the stop time itself at the end of a
    /// short last step.
    pub fn time(&self, n: u64) -> f64 {
        if self.short_last_step && n >= self.steps {
            self.stop_time
        } else {
            self.start_time + n as f64 * self.step_size
        }
    }

    /// Refuses a grid whose rows of `columns` values (time excluded) would exceed
    /// [`MAX_RECORDED_VALUES`].
    pub fn check_recording(&self, columns: usize) -> Result<()> {
        let values = (self.steps + 1).saturating_mul(columns as u64 + 1);
        if values > MAX_RECORDED_VALUES {
            return Err(Error::InvalidExperiment {
                message: format!(
                    "{} rows of {} values is more than the harness records \
                     ({MAX_RECORDED_VALUES} values); use a larger step or record fewer \
                     variables",
                    self.steps + 1,
                    columns + 1
                ),
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The experiment's times are checked each on its own: a non-finite start or stop,
    /// a stop before the start (equal is a run of no step), and a step that is not > 0,
    /// each with its own words.
    #[test]
    fn issue_15_each_bad_time_of_an_experiment_is_refused() {
        let message = |start: f64, stop: f64, h: f64| match Grid::from_times(start, stop, h) {
            Err(Error::InvalidExperiment { message }) => message,
            other => panic!("({start}, {stop}, {h}): expected a refusal, got {other:?}"),
        };
        for (start, stop) in [(f64::NAN, 1.0), (0.0, f64::INFINITY), (1.0, 0.5)] {
            assert!(message(start, stop, 0.1).contains("must be finite and not before"));
        }
        for h in [0.0, -0.1, f64::NAN] {
            assert!(message(0.0, 1.0, h).contains("must be positive"), "{h}");
        }
        let empty = Grid::from_times(0.5, 0.5, 0.1).unwrap();
        assert_eq!(empty.steps, 0);
    }

    /// Issue 12, item 10: stop 0.5 with step 0.3 ends at 0.5 after a step of 0.2.
    #[test]
    fn issue_12_stop_time_off_the_grid_ends_with_a_shorter_step() {
        let grid = Grid::from_times(0.0, 0.5, 0.3).unwrap();
        assert_eq!(grid.steps, 2);
        assert_eq!(grid.time(1), 0.3);
        assert_eq!(grid.time(2), 0.5);
        let grid = Grid::from_times(0.0, 1.0, 0.3).unwrap();
        assert_eq!(grid.steps, 4);
        assert_eq!(grid.time(4), 1.0);
        assert!(grid.time(4) - grid.time(3) < 0.3);
    }

    /// A stop time on the grid up to rounding keeps t_0 + N h (the closed loop's last row).
    #[test]
    fn a_stop_time_on_the_grid_keeps_whole_steps() {
        let grid = Grid::from_times(0.0, 14.5, 1e-4).unwrap();
        assert_eq!(grid.steps, 145_000);
        assert!(!grid.short_last_step);
        assert_eq!(
            grid.time(145_000).to_bits(),
            (145_000.0 * 1e-4f64).to_bits()
        );
        let grid = Grid::from_times(0.0, 1.0, 0.1).unwrap();
        assert_eq!(grid.steps, 10);
    }

    /// Issue 12, item 14: a step count from the command line is bounded with a clear error.
    #[test]
    fn issue_12_step_counts_from_input_are_bounded() {
        let e = Grid::from_times(0.0, 1e6, 1e-9).unwrap_err().to_string();
        assert!(e.contains("1000000000000000 steps"), "{e}");
        assert!(e.contains("more than the harness runs"), "{e}");
        // Stop 1e9 with step 1e-9: t_n + h rounds back to t_n near the end.
        let e = Grid::from_times(0.0, 1e9, 1e-9).unwrap_err().to_string();
        assert!(e.contains("below the resolution"), "{e}");
        let grid = Grid::from_times(0.0, 10.0, 1e-4).unwrap();
        assert!(grid.check_recording(9).is_ok());
        let e = grid.check_recording(100_000).unwrap_err().to_string();
        assert!(e.contains("record fewer"), "{e}");
    }

    /// The grid's arithmetic at its edges: steps counted from a non-zero start, a stop a
    /// fraction of the on-grid tolerance (1e-9 of a step) off the grid, a step below the
    /// resolution of the times at 1.0 (where the ulp below is half the one above), and
    /// the step and recording bounds, each inclusive.
    #[test]
    fn issue_15_grid_edges() {
        let from_one = Grid::from_times(1.0, 2.0, 0.1).unwrap();
        assert_eq!((from_one.steps, from_one.short_last_step), (10, false));
        let near = Grid::from_times(0.0, 1.0 + 5e-10, 1e-4).unwrap();
        assert_eq!((near.steps, near.short_last_step), (10_000, false));
        let e = Grid::from_times(0.0, 1.0, 1e-16).unwrap_err().to_string();
        assert!(e.contains("below the resolution"), "{e}");
        let most = MAX_RECORDED_VALUES as f64;
        assert_eq!(
            Grid::from_times(0.0, most, 1.0).unwrap().steps,
            MAX_RECORDED_VALUES
        );
        assert!(Grid::from_times(0.0, most + 1.0, 1.0).is_err());
        // 2^14 rows of 2^14 values (time included) is the most recorded.
        let grid = Grid::from_times(0.0, 16_383.0, 1.0).unwrap();
        assert!(grid.check_recording(16_383).is_ok());
        let e = grid.check_recording(16_384).unwrap_err().to_string();
        assert!(e.contains("16384 rows of 16385 values"), "{e}");
    }

    /// Issue 12, item 13: a negative step is refused by what it is, not as a flag.
    #[test]
    fn issue_12_negative_step_must_be_positive() {
        let e = Grid::from_times(0.0, 1.0, -0.001).unwrap_err().to_string();
        assert!(e.contains("must be positive but was -0.001"), "{e}");
    }
}
