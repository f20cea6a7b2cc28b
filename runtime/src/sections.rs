//! The config sections that every backend reads, `[cycle]` and the four `[[drive]]`
//! tables, each with its own checks, and the error that names a field. They sit below
//! [`crate::config`] (the whole file), so that a backend's own section (`[ethercat]`) is
//! checked and started from them without the whole file.

use serde::Deserialize;

/// Which way a drive's counts turn the joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// Counts grow with the joint angle.
    #[default]
    Positive,
    /// Counts fall as the joint angle grows.
    Negative,
}

impl Direction {
    /// +1 or -1.
    pub fn sign(self) -> f64 {
        match self {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        }
    }
}

/// One drive (`[[drive]]` table, four of them, in joint order q1..q4).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DriveConfig {
    /// Name in messages. Default `q1`..`q4`.
    #[serde(default)]
    pub name: String,
    /// Encoder counts per motor revolution (> 0).
    pub counts_per_rev: f64,
    /// Rated motor torque, object 0x6076 [N m] (> 0): what 1000 per mille means.
    pub rated_torque: f64,
    /// Motor revolutions per joint revolution (> 0). Default 1 (direct drive).
    #[serde(default = "one")]
    pub gear_ratio: f64,
    /// Counting direction. Default positive.
    #[serde(default)]
    pub direction: Direction,
    /// Position actual value at q = 0 [counts] (from homing). Default 0.
    #[serde(default)]
    pub offset: f64,
    /// Largest joint torque [N m] (> 0) the drive may be asked for or report.
    pub torque_limit: f64,
}

/// `[cycle]`: period, real-time set-up, watchdog.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CycleConfig {
    /// Cycle period [us], at least [`MIN_PERIOD_US`]. Default 100 (10 kHz).
    pub period_us: f64,
    /// SCHED_FIFO priority of the cycle thread, 1..=99. Default 80.
    pub priority: i32,
    /// CPU the cycle thread is pinned to. Default none (not pinned).
    pub cpu: Option<usize>,
    /// Consecutive overruns that stop the robot. Default 10.
    pub max_overruns: u32,
    /// One cycle whose wake-up latency plus execution time exceeds this stops the robot
    /// [us]. Default 1000.
    pub hard_limit_us: f64,
    /// Longest time a drive may stay in one state while being enabled [ms]. Default 500.
    pub enable_timeout_ms: f64,
}

impl Default for CycleConfig {
    fn default() -> Self {
        CycleConfig {
            period_us: 100.0,
            priority: 80,
            cpu: None,
            max_overruns: 10,
            hard_limit_us: 1000.0,
            enable_timeout_ms: 500.0,
        }
    }
}

impl CycleConfig {
    /// Cycle period [s].
    pub fn period(&self) -> f64 {
        self.period_us * 1e-6
    }

    /// Checks every value of `[cycle]` the types do not.
    pub fn validate(&self) -> Result<(), ConfigError> {
        at_least("cycle.period_us", self.period_us, MIN_PERIOD_US)?;
        positive("cycle.hard_limit_us", self.hard_limit_us)?;
        positive("cycle.enable_timeout_ms", self.enable_timeout_ms)?;
        if !(1..=99).contains(&self.priority) {
            return Err(error(
                "cycle.priority",
                format!("expected 1..=99 (SCHED_FIFO) but was {}", self.priority),
            ));
        }
        if self.max_overruns == 0 {
            return Err(error("cycle.max_overruns", "expected at least 1 but was 0"));
        }
        Ok(())
    }
}

impl DriveConfig {
    /// Checks every value of the `number`th `[[drive]]` table (1-based, as the file's
    /// fields are named) the types do not.
    pub fn validate(&self, number: usize) -> Result<(), ConfigError> {
        let field = |f: &str| format!("drive[{number}].{f}");
        positive(field("counts_per_rev"), self.counts_per_rev)?;
        positive(field("rated_torque"), self.rated_torque)?;
        positive(field("gear_ratio"), self.gear_ratio)?;
        positive(field("torque_limit"), self.torque_limit)?;
        if !self.offset.is_finite() {
            return Err(error(
                field("offset"),
                format!("expected finite but was {}", self.offset),
            ));
        }
        Ok(())
    }
}

fn one() -> f64 {
    1.0
}

/// Why a configuration was refused: the field and what was wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// The field, as written in the file (`drive[2].counts_per_rev`, 1-based).
    pub field: String,
    /// What was wrong.
    pub message: String,
}

impl core::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "config: {}: {}", self.field, self.message)
    }
}

impl std::error::Error for ConfigError {}

pub(crate) fn error(field: impl Into<String>, message: impl Into<String>) -> ConfigError {
    ConfigError {
        field: field.into(),
        message: message.into(),
    }
}

/// Smallest cycle period [us] (1 MHz, the controller FMU's `MIN_PERIOD`): the cycles of a
/// program are counted from it (issue 12 item 14, bounded work).
pub const MIN_PERIOD_US: f64 = 1.0;

pub(crate) fn at_least(field: impl Into<String>, value: f64, min: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value >= min {
        Ok(())
    } else {
        Err(error(
            field,
            format!("expected finite and >= {min:e} but was {value}"),
        ))
    }
}

pub(crate) fn positive(field: impl Into<String>, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(error(
            field,
            format!("expected finite and > 0 but was {value}"),
        ))
    }
}
