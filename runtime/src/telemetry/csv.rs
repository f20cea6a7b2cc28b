//! The CSV log in the harness's layout: a quoted header `"time","name",...`, one row per
//! cycle, reals in the shortest form that reads back (the harness's own formatter), so the
//! tools that read the harness's results read the runtime's.

use std::io::Write;

use dualv_harness::result::format_real;

use crate::cycle::Record;

/// The columns after "time", in order: the phase is [`crate::cycle::Phase::code`], the
/// states [`crate::cia402::PowerState::code`], `stop` is 0 or [`StopReason::code`].
///
/// [`StopReason::code`]: crate::cycle::StopReason::code
pub const COLUMNS: [&str; 26] = [
    "cycle",
    "phase",
    "segment",
    "q1",
    "q2",
    "q3",
    "q4",
    "tau1",
    "tau2",
    "tau3",
    "tau4",
    "x_d",
    "y_d",
    "theta_d",
    "x_est",
    "y_est",
    "theta_est",
    "state1",
    "state2",
    "state3",
    "state4",
    "execution_ns",
    "io_ns",
    "prepare_ns",
    "latency_ns",
    "stop",
];

/// The header line.
pub fn header() -> String {
    let mut line = String::from("\"time\"");
    for name in &COLUMNS {
        line.push_str(",\"");
        line.push_str(name);
        line.push('"');
    }
    line.push('\n');
    line
}

/// Appends the row of `r` to `line`.
pub fn row(line: &mut String, r: &Record) {
    let stop_code = r.stop.map_or(0, |s| s.code());
    use std::fmt::Write as _;
    format_real(line, r.time);
    let _ = write!(line, ",{},{},{}", r.cycle, r.phase.code(), r.segment);
    for v in
        r.q.iter()
            .chain(&r.tau)
            .chain(&r.desired)
            .chain(&r.estimate)
    {
        line.push(',');
        format_real(line, *v);
    }
    for s in r.drive_state {
        let _ = write!(line, ",{s}");
    }
    let _ = writeln!(
        line,
        ",{},{},{},{},{stop_code}",
        r.execution_ns, r.io_ns, r.prepare_ns, r.latency_ns
    );
}

/// Writes `text` to `out`, naming the file in the error.
pub fn write_all(out: &mut impl Write, text: &str, path: &std::path::Path) -> Result<(), String> {
    out.write_all(text.as_bytes())
        .map_err(|e| format!("telemetry: cannot write {}: {e}", path.display()))
}
