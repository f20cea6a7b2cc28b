//! What a simulation recorded, and writing it as CSV in fmpy's layout: a `time` column,
//! then one column per variable, names quoted in the header.
use std::io::Write;
use std::path::Path;
use std::time::Duration;

use crate::model_description::BaseType;
use crate::options::Grid;
use crate::plan::Column;
use crate::{Error, Result};

/// Why a simulation ended.
#[derive(Debug)]
pub enum StopReason {
    /// The stop time was reached.
    StopTime,
    /// An FMU discarded a step and reported fmi2Terminated: it ended the simulation.
    Terminated {
        /// The component.
        component: String,
        /// Its last successful time [s].
        time: f64,
    },
    /// An FMU discarded a step without terminating; a fixed-step master cannot retry it
    /// with a smaller step, so the run ends at the last completed communication point.
    Discarded {
        /// The component.
        component: String,
        /// The communication point the step started from [s].
        time: f64,
        /// `fmi2LastSuccessfulTime`, if reported.
        last_successful_time: Option<f64>,
    },
    /// An FMU call failed during the run.
    Error(Error),
}

/// The recorded trajectories, row by row, and run statistics.
#[derive(Debug)]
pub struct SimulationResult {
    names: Vec<String>,
    types: Vec<BaseType>,
    /// Row-major: time, then one value per column (0 for a String column).
    data: Vec<f64>,
    /// Row-major: one text per String column.
    texts: Vec<String>,
    /// Whether any column is a String.
    has_texts: bool,
    /// The grid that was run.
    pub grid: Grid,
    /// Communication steps completed.
    pub steps: u64,
    /// Wall-clock time of the run (loading to freeing).
    pub wall_time: Duration,
    /// Why it ended.
    pub stop: StopReason,
    /// Messages with status fmi2Warning the FMUs logged.
    pub warnings: u64,
    /// Messages with status fmi2Error or worse the FMUs logged.
    pub errors: u64,
    /// The FMUs' messages of status fmi2Warning or worse, `[instance] status category:
    /// message`, the first ones of each instance (see `messages_left_off`).
    pub messages: Vec<String>,
    /// How many such messages were counted but not kept.
    pub messages_left_off: u64,
}

impl SimulationResult {
    pub(crate) fn new(columns: &[Column], grid: Grid) -> Self {
        let width = columns.len() + 1;
        let capacity = usize::try_from(grid.steps.saturating_add(1))
            .unwrap_or(0)
            .saturating_mul(width)
            .min(1 << 28);
        SimulationResult {
            names: columns.iter().map(|c| c.name.clone()).collect(),
            types: columns.iter().map(|c| c.base_type).collect(),
            data: Vec::with_capacity(capacity),
            texts: Vec::new(),
            has_texts: columns.iter().any(|c| c.base_type == BaseType::String),
            grid,
            steps: 0,
            wall_time: Duration::ZERO,
            stop: StopReason::StopTime,
            warnings: 0,
            errors: 0,
            messages: Vec::new(),
            messages_left_off: 0,
        }
    }

    /// A row of the numeric columns (String columns take no value here): `numbers[s]` for
    /// each of `slots`, copied straight when no column is a String.
    #[inline]
    pub(crate) fn push_row(&mut self, time: f64, slots: &[usize], numbers: &[f64]) {
        self.data.push(time);
        if !self.has_texts {
            self.data.extend(slots.iter().map(|&s| numbers[s]));
            return;
        }
        let mut values = slots.iter().map(|&s| numbers[s]);
        for t in &self.types {
            let v = match t {
                BaseType::String => 0.0,
                _ => values.next().unwrap_or(f64::NAN),
            };
            self.data.push(v);
        }
    }

    /// The String columns of the row just pushed.
    pub(crate) fn push_texts(&mut self, texts: impl Iterator<Item = String>) {
        self.texts.extend(texts);
    }

    /// The recorded variables' names (without `time`).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of rows (communication points recorded, t_0 included).
    pub fn rows(&self) -> usize {
        self.data.len() / (self.names.len() + 1)
    }

    /// The time column [s].
    pub fn time(&self) -> Vec<f64> {
        self.data
            .iter()
            .step_by(self.names.len() + 1)
            .copied()
            .collect()
    }

    /// The time of the last row [s]: where the run ended.
    pub fn end_time(&self) -> f64 {
        let width = self.names.len() + 1;
        let last = self.data.len().saturating_sub(width);
        self.data.get(last).copied().unwrap_or(self.grid.start_time)
    }

    /// A recorded column by name (Integer and Boolean values as f64; Booleans 0 or 1;
    /// None for a String column, see [`SimulationResult::text_column`]).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.names.iter().position(|n| n == name)?;
        if self.types[i] == BaseType::String {
            return None;
        }
        Some(
            self.data
                .iter()
                .skip(i + 1)
                .step_by(self.names.len() + 1)
                .copied()
                .collect(),
        )
    }

    /// A recorded String column by name.
    pub fn text_column(&self, name: &str) -> Option<Vec<String>> {
        let i = self.names.iter().position(|n| n == name)?;
        if self.types[i] != BaseType::String {
            return None;
        }
        let strings = self
            .types
            .iter()
            .filter(|t| **t == BaseType::String)
            .count();
        let k = self.types[..i]
            .iter()
            .filter(|t| **t == BaseType::String)
            .count();
        Some(
            self.texts
                .iter()
                .skip(k)
                .step_by(strings)
                .cloned()
                .collect(),
        )
    }

    /// Simulated time over wall-clock time.
    pub fn real_time_factor(&self) -> f64 {
        let simulated = self.end_time() - self.grid.start_time;
        simulated / self.wall_time.as_secs_f64()
    }

    /// Whether the run reached its stop time.
    pub fn completed(&self) -> bool {
        matches!(self.stop, StopReason::StopTime)
    }

    /// Writes the CSV as fmpy's `write_csv` does: header `"time","name",...`; Reals in
    /// the shortest form that reads back to the same f64; Integers and Enumerations as
    /// integers; Booleans `True` or `False` (Python's text of a NumPy bool); Strings
    /// as they are.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let file = std::fs::File::create(path).map_err(|e| Error::io("creating", path, e))?;
        let mut out = std::io::BufWriter::new(file);
        let io = |e| Error::io("writing", path, e);
        let mut header = String::from("\"time\"");
        for n in &self.names {
            header.push_str(",\"");
            header.push_str(&n.replace('"', "\"\""));
            header.push('"');
        }
        writeln!(out, "{header}").map_err(io)?;
        let width = self.names.len() + 1;
        let strings = self
            .types
            .iter()
            .filter(|t| **t == BaseType::String)
            .count();
        let mut texts = self.texts.chunks(strings.max(1));
        let mut line = String::new();
        for row in self.data.chunks_exact(width) {
            line.clear();
            format_real(&mut line, row[0]);
            let mut row_texts = texts.next().unwrap_or_default().iter();
            for (v, t) in row[1..].iter().zip(&self.types) {
                line.push(',');
                match t {
                    BaseType::Real => format_real(&mut line, *v),
                    BaseType::Boolean => line.push_str(if *v != 0.0 { "True" } else { "False" }),
                    BaseType::String => line.push_str(row_texts.next().map_or("", |s| s)),
                    BaseType::Integer | BaseType::Enumeration => {
                        use std::fmt::Write as _;
                        let _ = write!(line, "{}", *v as i64);
                    }
                }
            }
            line.push('\n');
            out.write_all(line.as_bytes()).map_err(io)?;
        }
        out.flush().map_err(io)
    }
}

/// Shortest round-trip text of an f64; it lives with the description reader, which prints
/// start values with it.
pub use dualv_fmi2_description::format_real;

#[cfg(test)]
mod tests {
    use super::*;

    fn column(name: &str, base_type: BaseType) -> Column {
        Column {
            name: name.into(),
            base_type,
            slot: 0,
        }
    }

    /// Issue 15 (the String-column counts in `text_column` and `write_csv`, `==` -> `!=`,
    /// survived: the test FMUs' one String output is constant): two String columns beside
    /// a Real, with texts that change from row to row, read back by column and in the CSV.
    #[test]
    fn issue_15_string_columns_keep_their_rows_apart() {
        let columns = [
            column("x", BaseType::Real),
            column("mode", BaseType::String),
            column("label", BaseType::String),
        ];
        let mut result = SimulationResult::new(&columns, Grid::from_times(0.0, 2.0, 1.0).unwrap());
        for (n, (mode, label)) in [("idle", "a"), ("run", "b"), ("stop", "c")]
            .into_iter()
            .enumerate()
        {
            result.push_row(n as f64, &[0], &[0.5 * n as f64]);
            result.push_texts([mode.to_string(), label.to_string()].into_iter());
        }
        assert_eq!(result.text_column("mode").unwrap(), ["idle", "run", "stop"]);
        assert_eq!(result.text_column("label").unwrap(), ["a", "b", "c"]);
        assert_eq!(result.text_column("x"), None);

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        result.write_csv(&path).unwrap();
        let csv = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            csv,
            "\"time\",\"x\",\"mode\",\"label\"\n0,0,idle,a\n1,0.5,run,b\n2,1,stop,c\n"
        );
    }
}
