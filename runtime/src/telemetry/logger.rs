//! The logger thread: drains the ring into the CSV file and the histograms, until the stop's
//! record (the last one a run pushes) or until the cycle drops its end of the ring.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rtrb::Consumer;

use crate::cycle::Record;
use crate::telemetry::csv;
use crate::telemetry::stats::{Distribution, TimingStats};

/// What the logger saw.
#[derive(Clone, Debug)]
pub struct LoggerResult {
    /// Histograms of every record.
    pub stats: TimingStats,
    /// Records received.
    pub records: u64,
    /// The last record (the stop's, when nothing was lost).
    pub last: Option<Record>,
    /// A write error (the run went on; the log is incomplete).
    pub error: Option<String>,
}

/// The running logger.
pub struct Logger {
    handle: JoinHandle<LoggerResult>,
}

impl Logger {
    /// Waits for the logger to write the last record.
    pub fn join(self) -> LoggerResult {
        self.handle.join().unwrap_or_else(|_| LoggerResult {
            stats: TimingStats::new(),
            records: 0,
            last: None,
            error: Some("telemetry: the logger thread panicked".into()),
        })
    }
}

/// How long the logger sleeps when the ring is empty: 1 ms is 10 records at 10 kHz, far
/// below any ring's capacity.
const IDLE: Duration = Duration::from_millis(1);

/// Starts the logger on `consumer`, writing the CSV to `csv_path` when given. The file is
/// created here, so a bad path fails before the first cycle.
/// `live`, when given, receives the percentiles (latency, execution) every 100 ms, for the
/// host interface's `stats`. The thread stays off `cycle_cpu` (see [`crate::rt::housekeeping`]).
pub fn spawn(
    consumer: Consumer<Record>,
    csv_path: Option<PathBuf>,
    live: Option<Live>,
    cycle_cpu: Option<usize>,
) -> Result<Logger, String> {
    let file = match &csv_path {
        Some(path) => Some(BufWriter::new(File::create(path).map_err(|e| {
            format!("telemetry.csv: cannot create {}: {e}", path.display())
        })?)),
        None => None,
    };
    let handle = std::thread::Builder::new()
        .name("dualv-logger".into())
        .spawn(move || {
            crate::rt::housekeeping(cycle_cpu);
            drain(consumer, file, csv_path.unwrap_or_default(), live)
        })
        .map_err(|e| format!("telemetry: cannot start the logger thread: {e}"))?;
    Ok(Logger { handle })
}

/// Where the logger publishes its percentiles while the run goes on.
pub type Live = Arc<Mutex<(Distribution, Distribution)>>;

const LIVE_EVERY: Duration = Duration::from_millis(100);

fn drain(
    mut consumer: Consumer<Record>,
    mut file: Option<BufWriter<File>>,
    path: PathBuf,
    live: Option<Live>,
) -> LoggerResult {
    let mut published = Instant::now();
    let mut result = LoggerResult {
        stats: TimingStats::new(),
        records: 0,
        last: None,
        error: None,
    };
    let mut text = csv::header();
    loop {
        let available = consumer.slots();
        if available == 0 {
            if consumer.is_abandoned() && consumer.slots() == 0 {
                break;
            }
            std::thread::sleep(IDLE);
            continue;
        }
        let mut stopped = false;
        if let Ok(chunk) = consumer.read_chunk(available) {
            for record in chunk {
                result
                    .stats
                    .record(record.latency_ns, record.execution_ns, record.io_ns);
                result.records += 1;
                if file.is_some() {
                    csv::row(&mut text, &record);
                }
                stopped |= record.stop.is_some();
                result.last = Some(record);
            }
        }
        flush(&mut file, &mut text, &path, &mut result.error);
        if let Some(live) = live.as_ref().filter(|_| published.elapsed() >= LIVE_EVERY) {
            if let Ok(mut shown) = live.lock() {
                *shown = (result.stats.latency(), result.stats.execution());
            }
            published = Instant::now();
        }
        if stopped {
            break;
        }
    }
    flush(&mut file, &mut text, &path, &mut result.error);
    if let Some(f) = file.as_mut() {
        if let Err(e) = f.flush() {
            result
                .error
                .get_or_insert(format!("telemetry: {}: {e}", path.display()));
        }
    }
    result
}

fn flush(
    file: &mut Option<BufWriter<File>>,
    text: &mut String,
    path: &std::path::Path,
    error: &mut Option<String>,
) {
    if let Some(f) = file.as_mut() {
        if let Err(e) = csv::write_all(f, text, path) {
            error.get_or_insert(e);
        }
    }
    text.clear();
}
