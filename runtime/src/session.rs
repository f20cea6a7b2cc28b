//! One run from a config: build everything (all allocation and file reading), start the
//! logger, set up real time, run the cycle on the calling thread, collect the report.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use serde::Serialize;

use std::sync::atomic::Ordering;
use std::sync::mpsc::Receiver;
use std::sync::Arc;

use dualv_control::ControllerConfig;
use dualv_model::Model;
use dualv_trajectory::Program;

use crate::bus::{Bus, BusFault};
use crate::clock::{MonotonicClock, VirtualClock};
use crate::config::Config;
use crate::cycle::{run, Control, Outcome, Supervisor, Watchdog};
use crate::host::{HostLink, HostState, RunPort, Server, Shared};
use crate::pdo::{RxPdo, TxPdo, DRIVES};
use crate::rt::{self, RtReport, RtStep};
use crate::setup;
use crate::sim::SimBus;
use crate::telemetry::{self, Distribution, RingSink};

/// Which clock paces the cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ClockKind {
    /// CLOCK_MONOTONIC with absolute sleeps: the robot's.
    Real,
    /// Virtual time, as fast as the machine goes (no real-time set-up).
    Virtual,
}

/// What the command line adds to the config.
#[derive(Clone, Debug)]
pub struct Options {
    /// The clock.
    pub clock: ClockKind,
    /// A program instead of the config's.
    pub program: Option<PathBuf>,
    /// Any real-time step that fails is fatal.
    pub require_rt: bool,
}

/// How a run went.
#[derive(Clone, Debug)]
pub struct Report {
    /// The cycle's outcome.
    pub outcome: Outcome,
    /// Wake-up latency [ns].
    pub latency: Distribution,
    /// Execution time [ns].
    pub execution: Distribution,
    /// Time in the backend's read and write [ns].
    pub io: Distribution,
    /// The real-time set-up.
    pub rt: RtReport,
    /// Records the logger received.
    pub logged: u64,
    /// True when the logger's last record is the stop's.
    pub last_record_is_stop: bool,
    /// A telemetry write error, if any.
    pub log_error: Option<String>,
    /// What a fieldbus backend did (exchanges, lost frames, working counters, a drive out
    /// of OP); none for a simulated backend.
    pub bus: Option<String>,
}

/// The statistics file (`telemetry.stats`).
#[derive(Serialize)]
struct StatsFile<'a> {
    stop: &'a str,
    stop_reason: String,
    cycles: u64,
    overruns: u64,
    dropped_records: u64,
    logged_records: u64,
    last_record_is_stop: bool,
    latency_ns: Distribution,
    execution_ns: Distribution,
    backend_io_ns: Distribution,
    realtime: Vec<(String, String)>,
    #[serde(skip_serializing_if = "Option::is_none")]
    bus: Option<&'a str>,
}

impl Report {
    /// The JSON of the statistics file.
    pub fn to_json(&self) -> String {
        let file = StatsFile {
            stop: self.outcome.stop.kind(),
            stop_reason: self.outcome.stop.to_string(),
            cycles: self.outcome.cycles,
            overruns: self.outcome.overruns,
            dropped_records: self.outcome.dropped,
            logged_records: self.logged,
            last_record_is_stop: self.last_record_is_stop,
            latency_ns: self.latency,
            execution_ns: self.execution,
            backend_io_ns: self.io,
            realtime: self
                .rt
                .steps
                .iter()
                .map(|s| {
                    let r = match &s.result {
                        Ok(()) => "applied".to_string(),
                        Err(e) => format!("not applied: {e}"),
                    };
                    (s.name.clone(), r)
                })
                .collect(),
            bus: self.bus.as_deref(),
        };
        serde_json::to_string_pretty(&file).unwrap_or_default()
    }
}

impl core::fmt::Display for Report {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{}", self.rt)?;
        writeln!(
            f,
            "stop: {} ({})",
            self.outcome.stop,
            self.outcome.stop.kind()
        )?;
        writeln!(
            f,
            "cycles: {}, overruns: {}, records dropped: {}",
            self.outcome.cycles, self.outcome.overruns, self.outcome.dropped
        )?;
        writeln!(f, "wake-up latency: {}", self.latency)?;
        writeln!(f, "execution time:  {}", self.execution)?;
        writeln!(f, "backend I/O:     {}", self.io)?;
        match &self.bus {
            Some(bus) => writeln!(f, "{bus}"),
            None => Ok(()),
        }
    }
}

/// The backend of a session.
enum Backend {
    Sim(Box<SimBus>),
    Fmu(Box<crate::fmu::FmuBus>),
    #[cfg(feature = "ethercat")]
    Ethercat(Box<crate::ethercat::EthercatBus>),
}

impl Backend {
    /// The backend of `config`, its simulated robot (if any) at rest at `start`.
    fn of(config: &Config, start: dualv_model::Pose) -> Result<Backend, String> {
        let text = |e: crate::config::ConfigError| e.to_string();
        match config.backend.as_str() {
            "sim" => {
                let plant = setup::plant_model(config).map_err(text)?;
                Ok(Backend::Sim(Box::new(
                    SimBus::new(config, plant, start)
                        .map_err(|e| format!("sim: the program's start pose: {e}"))?,
                )))
            }
            #[cfg(feature = "ethercat")]
            "ethercat" => Ok(Backend::Ethercat(Box::new(
                crate::ethercat::EthercatBus::open(
                    config
                        .bus_setup()
                        .ok_or_else(|| crate::ethercat::StartError::NoSection.to_string())?,
                )
                .map_err(|e| e.to_string())?,
            ))),
            _ => Ok(Backend::Fmu(Box::new(crate::fmu::FmuBus::open(
                config, start,
            )?))),
        }
    }

    /// What a fieldbus did during the run, in words (none for a simulated backend).
    fn health(&self) -> Option<String> {
        match self {
            #[cfg(feature = "ethercat")]
            Backend::Ethercat(b) => Some(b.describe_health()),
            _ => None,
        }
    }
}

impl Bus for Backend {
    fn read(&mut self, tx: &mut [TxPdo; DRIVES]) -> Result<(), BusFault> {
        match self {
            Backend::Sim(b) => b.read(tx),
            Backend::Fmu(b) => b.read(tx),
            #[cfg(feature = "ethercat")]
            Backend::Ethercat(b) => b.read(tx),
        }
    }

    fn write(&mut self, rx: &[RxPdo; DRIVES]) -> Result<(), BusFault> {
        match self {
            Backend::Sim(b) => b.write(rx),
            Backend::Fmu(b) => b.write(rx),
            #[cfg(feature = "ethercat")]
            Backend::Ethercat(b) => b.write(rx),
        }
    }

    // Forwarded, not left to the trait's default of 0: without it the binary's EtherCAT
    // cycle never followed the DC time (found by the veth end-to-end run).
    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64 {
        match self {
            Backend::Sim(b) => b.deadline_correction_ns(late_ns),
            Backend::Fmu(b) => b.deadline_correction_ns(late_ns),
            #[cfg(feature = "ethercat")]
            Backend::Ethercat(b) => b.deadline_correction_ns(late_ns),
        }
    }
}

/// The host interface of a session.
struct HostSide {
    shared: Arc<Shared>,
    state: Arc<HostState>,
    starts: Receiver<Program>,
    _server: Server,
}

/// Runs `config` to its stop; `stop` asks for a controlled stop (SIGINT/SIGTERM). With a
/// host socket, the runtime then waits, drives disabled, for the host's `start PROGRAM`
/// (each run logs to its own file: `run.csv`, `run-2.csv`, ...) until SIGINT/SIGTERM.
/// Returns the last run's report.
pub fn run_session(
    config: &Config,
    options: &Options,
    stop: &AtomicBool,
) -> Result<Report, String> {
    let text = |e: crate::config::ConfigError| e.to_string();
    let model = setup::model(config).map_err(text)?;
    let mut program = setup::program(config, options.program.as_deref()).map_err(text)?;
    let controller = setup::controller_config(config, &model).map_err(text)?;
    let start = program.start_pose();
    let mut bus = Backend::of(config, start)?;
    let host = host_side(config)?;
    for index in 1.. {
        let tracker = setup::tracker(program.clone(), model.clone(), controller).map_err(text)?;
        let supervisor = Supervisor::new(tracker, config);
        let port = host.as_ref().map(|h| (h, &program, &model, controller));
        let report = one_run(config, options, stop, supervisor, &mut bus, port, index)?;
        let Some(h) = &host else {
            return Ok(report);
        };
        eprint!("run {index}:\n{report}");
        match wait_for_start(h, stop) {
            Some(next) => program = next,
            None => return Ok(report),
        }
    }
    unreachable!("the runs loop only ends by returning")
}

fn host_side(config: &Config) -> Result<Option<HostSide>, String> {
    let Some(socket) = &config.host.socket else {
        return Ok(None);
    };
    let shared = Arc::new(Shared::default());
    let state = Arc::new(HostState::default());
    let (sender, starts) = std::sync::mpsc::channel();
    let for_loader = config.clone();
    let load = Box::new(move |name: &str| {
        setup::program(&for_loader, Some(std::path::Path::new(name))).map_err(|e| e.to_string())
    });
    let server = Server::spawn(
        &config.resolve(socket),
        shared.clone(),
        state.clone(),
        sender,
        load,
        config.cycle.cpu,
    )?;
    Ok(Some(HostSide {
        shared,
        state,
        starts,
        _server: server,
    }))
}

/// Waits off the cycle for the host's next program; `None` on SIGINT/SIGTERM.
fn wait_for_start(host: &HostSide, stop: &AtomicBool) -> Option<Program> {
    while !stop.load(Ordering::Relaxed) {
        if let Ok(program) = host
            .starts
            .recv_timeout(std::time::Duration::from_millis(50))
        {
            return Some(program);
        }
    }
    None
}

/// `run.csv` for the first run, `run-2.csv` for the second, ...
fn numbered(path: PathBuf, index: u32) -> PathBuf {
    if index == 1 {
        return path;
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match path.extension() {
        Some(ext) => format!("{stem}-{index}.{}", ext.to_string_lossy()),
        None => format!("{stem}-{index}"),
    };
    path.with_file_name(name)
}

/// One run: the logger, the real-time set-up, the cycle on this thread, the report.
fn one_run(
    config: &Config,
    options: &Options,
    stop: &AtomicBool,
    mut supervisor: Supervisor,
    bus: &mut Backend,
    host: Option<(&HostSide, &Program, &Model, ControllerConfig)>,
    index: u32,
) -> Result<Report, String> {
    let period_ns = (config.cycle.period_us * 1e3).round() as u64;
    let mut watchdog = Watchdog::new(
        period_ns,
        (config.cycle.hard_limit_us * 1e3).round() as u64,
        config.cycle.max_overruns,
    );
    let wait = options.clock == ClockKind::Virtual;
    let (mut sink, consumer) = RingSink::new(config.telemetry.ring, wait);
    let csv = config
        .telemetry
        .csv
        .as_ref()
        .map(|p| numbered(config.resolve(p), index));
    let live = host.map(|(h, ..)| h.state.stats.clone());
    let logger = telemetry::spawn(consumer, csv, live, config.cycle.cpu)?;
    let rt_report = realtime(config, options)?;
    let outcome = match host {
        None => cycle(
            config,
            options,
            &mut supervisor,
            bus,
            &mut sink,
            &mut watchdog,
            &mut &*stop,
            period_ns,
        ),
        Some((h, program, model, controller)) => {
            let (commands, from_host) = rtrb::RingBuffer::new(HOST_RING);
            let (returned, to_free) = rtrb::RingBuffer::new(HOST_RING);
            let port = RunPort {
                commands,
                returned: to_free,
                program: program.clone(),
                model: model.clone(),
                config: controller,
            };
            if let Ok(mut slot) = h.state.port.lock() {
                *slot = Some(port);
            }
            h.shared.running.store(true, Ordering::Relaxed);
            let mut link = HostLink::new(stop, from_host, returned, h.shared.clone());
            let outcome = cycle(
                config,
                options,
                &mut supervisor,
                bus,
                &mut sink,
                &mut watchdog,
                &mut link,
                period_ns,
            );
            h.shared.running.store(false, Ordering::Relaxed);
            if let Ok(mut slot) = h.state.port.lock() {
                *slot = None;
            }
            outcome
        }
    };
    drop(sink);
    let logged = logger.join();
    let report = Report {
        outcome,
        latency: logged.stats.latency(),
        execution: logged.stats.execution(),
        io: logged.stats.io(),
        rt: rt_report,
        logged: logged.records,
        last_record_is_stop: logged.last.is_some_and(|r| r.stop == Some(outcome.stop)),
        log_error: logged.error,
        bus: bus.health(),
    };
    if let Some(path) = &config.telemetry.stats {
        let path = numbered(config.resolve(path), index);
        std::fs::write(&path, report.to_json())
            .map_err(|e| format!("telemetry.stats: cannot write {}: {e}", path.display()))?;
    }
    Ok(report)
}

/// The real-time set-up of the calling thread (none in virtual time).
fn realtime(config: &Config, options: &Options) -> Result<RtReport, String> {
    match options.clock {
        ClockKind::Real => {
            let report = rt::prepare(&config.cycle);
            if options.require_rt {
                report.require()?;
            }
            Ok(report)
        }
        ClockKind::Virtual => Ok(RtReport {
            steps: vec![RtStep {
                name: "real-time set-up".into(),
                result: Err("skipped: virtual clock".into()),
            }],
        }),
    }
}

/// Commands the host may queue between two cycle boundaries.
const HOST_RING: usize = 16;

/// The cycle on the clock the options name.
#[allow(clippy::too_many_arguments)]
fn cycle(
    config: &Config,
    options: &Options,
    supervisor: &mut Supervisor,
    bus: &mut Backend,
    sink: &mut RingSink,
    watchdog: &mut Watchdog,
    control: &mut impl Control,
    period_ns: u64,
) -> Outcome {
    match options.clock {
        ClockKind::Real => run(
            supervisor,
            bus,
            &mut MonotonicClock,
            sink,
            watchdog,
            control,
            period_ns,
        ),
        ClockKind::Virtual => {
            let mut clock = virtual_clock(config, period_ns);
            run(
                supervisor, bus, &mut clock, sink, watchdog, control, period_ns,
            )
        }
    }
}

/// The virtual clock, with the overrun streak of `sim.inject.overruns` if any.
fn virtual_clock(config: &Config, period_ns: u64) -> VirtualClock {
    match config.sim.inject.overruns {
        Some([from, cycles, late_us]) => VirtualClock::new().with_lateness(
            (from * 1e9 / period_ns as f64).round() as u64,
            cycles as u64,
            (late_us * 1e3).round() as u64,
        ),
        None => VirtualClock::new(),
    }
}
