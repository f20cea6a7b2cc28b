//! The host thread: a Unix-domain socket, one JSON request per line, one reply per line.
//! It validates every request itself; the cycle only ever sees a valid command, at a
//! cycle boundary, through the wait-free ring.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use dualv_control::{Controller, ControllerConfig, Tracker};
use dualv_model::{Joints, Model};
use dualv_trajectory::Program;
use rtrb::{Consumer, Producer};
use serde_json::json;

use crate::cycle::StopReason;
use crate::host::link::{CycleCommand, Shared};
use crate::host::protocol::{self, Request};

/// What the host needs of the run under way: its rings and what it takes to build a
/// tracker with other gains.
pub struct RunPort {
    /// Commands to the cycle.
    pub commands: Producer<CycleCommand>,
    /// Trackers the cycle replaced, freed here.
    pub returned: Consumer<Box<Tracker>>,
    /// The program, the model and the options the run's tracker was built from.
    pub program: Program,
    /// The controller's model.
    pub model: Model,
    /// The controller's options (gains updated by each `set`).
    pub config: ControllerConfig,
}

/// Loads and checks a program named by a `start` request (off the cycle).
pub type ProgramLoader = Box<dyn Fn(&str) -> Result<Program, String> + Send>;

/// State the host thread shares with the session (never with the cycle).
#[derive(Default)]
pub struct HostState {
    /// The run under way, if any.
    pub port: Mutex<Option<RunPort>>,
    /// The logger's latest percentiles (latency, execution).
    pub stats: crate::telemetry::Live,
}

/// The running host thread.
pub struct Server {
    handle: Option<JoinHandle<()>>,
    shutdown: Arc<AtomicBool>,
    path: PathBuf,
}

impl Server {
    /// Binds `path` (replacing a stale socket file) and starts serving, off `cycle_cpu`
    /// (see [`crate::rt::housekeeping`]).
    pub fn spawn(
        path: &Path,
        shared: Arc<Shared>,
        state: Arc<HostState>,
        starts: Sender<Program>,
        load: ProgramLoader,
        cycle_cpu: Option<usize>,
    ) -> Result<Server, String> {
        if path.exists() {
            std::fs::remove_file(path)
                .map_err(|e| format!("host.socket: cannot replace {}: {e}", path.display()))?;
        }
        let listener = UnixListener::bind(path)
            .map_err(|e| format!("host.socket: cannot bind {}: {e}", path.display()))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| format!("host.socket: {e}"))?;
        let shutdown = Arc::new(AtomicBool::new(false));
        let flag = shutdown.clone();
        let handle = std::thread::Builder::new()
            .name("dualv-host".into())
            .spawn(move || {
                crate::rt::housekeeping(cycle_cpu);
                let host = Host {
                    shared,
                    state,
                    starts,
                    load,
                };
                serve(listener, &flag, &host)
            })
            .map_err(|e| format!("host: cannot start the thread: {e}"))?;
        Ok(Server {
            handle: Some(handle),
            shutdown,
            path: path.to_path_buf(),
        })
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.shutdown.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        let _ = std::fs::remove_file(&self.path);
    }
}

const POLL: Duration = Duration::from_millis(10);

/// What the host thread holds.
struct Host {
    shared: Arc<Shared>,
    state: Arc<HostState>,
    starts: Sender<Program>,
    load: ProgramLoader,
}

fn serve(listener: UnixListener, shutdown: &AtomicBool, host: &Host) {
    while !shutdown.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, _)) => connection(stream, shutdown, host),
            Err(_) => std::thread::sleep(POLL),
        }
        if let Some(port) = host
            .state
            .port
            .lock()
            .ok()
            .as_mut()
            .and_then(|p| p.as_mut())
        {
            // Free the trackers the cycle replaced.
            while port.returned.pop().is_ok() {}
        }
    }
}

fn connection(stream: UnixStream, shutdown: &AtomicBool, host: &Host) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(100)));
    let Ok(mut writer) = stream.try_clone() else {
        return;
    };
    let mut reader = BufReader::new(stream);
    let mut line = String::new();
    while !shutdown.load(Ordering::Relaxed) {
        match reader.read_line(&mut line) {
            Ok(0) => return,
            Ok(_) => {
                let reply = match protocol::parse(line.trim()) {
                    Ok(request) => answer(request, host),
                    Err(e) => protocol::error(&e),
                };
                line.clear();
                if writeln!(writer, "{reply}").is_err() {
                    return;
                }
            }
            // A read timeout: look at the shutdown flag, keep what was read.
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) => {}
            Err(_) => return,
        }
    }
}

fn phase_name(code: u8) -> &'static str {
    ["enabling", "running", "stopped"]
        .get(code as usize)
        .copied()
        .unwrap_or("unknown")
}

fn stop_name(code: u8) -> &'static str {
    match code {
        0 => "none",
        c => StopReason::KINDS
            .get(c as usize - 1)
            .copied()
            .unwrap_or("unknown"),
    }
}

fn answer(request: Request, host: &Host) -> String {
    let (shared, state) = (&*host.shared, &*host.state);
    let running = shared.running.load(Ordering::Relaxed);
    match request {
        Request::Status => protocol::ok(json!({
            "running": running,
            "phase": phase_name(shared.phase.load(Ordering::Relaxed)),
            "cycle": shared.cycle.load(Ordering::Relaxed),
            "time": f64::from_bits(shared.time_bits.load(Ordering::Relaxed)),
            "segment": shared.segment.load(Ordering::Relaxed),
            "stop": stop_name(shared.stop.load(Ordering::Relaxed)),
        })),
        Request::Stats => {
            let (latency, execution) = state.stats.lock().map(|s| *s).unwrap_or_default();
            protocol::ok(json!({
                "cycles": shared.cycle.load(Ordering::Relaxed),
                "overruns": shared.overruns.load(Ordering::Relaxed),
                "latency_ns": latency,
                "execution_ns": execution,
                "max_latency_ns": shared.max_latency_ns.load(Ordering::Relaxed),
                "max_execution_ns": shared.max_execution_ns.load(Ordering::Relaxed),
            }))
        }
        Request::Stop => send(state, running, CycleCommand::Stop)
            .map_or_else(|e| protocol::error(&e), |()| protocol::ok(json!({}))),
        Request::Start(program) if running => protocol::error(&format!(
            "start {program}: a program is running; stop it first"
        )),
        Request::Start(name) => match (host.load)(&name) {
            Err(e) => protocol::error(&format!("start: {e}")),
            Ok(program) => match host.starts.send(program) {
                Ok(()) => protocol::ok(json!({ "program": name })),
                Err(_) => protocol::error("start: the runtime is shutting down"),
            },
        },
        Request::Set { kp, kd } => set_gains(kp, kd, shared, state, running),
    }
}

fn send(state: &HostState, running: bool, command: CycleCommand) -> Result<(), String> {
    if !running {
        return Err("no program is running".into());
    }
    let mut port = state
        .port
        .lock()
        .map_err(|_| "host: poisoned state".to_string())?;
    let port = port.as_mut().ok_or("no program is running")?;
    port.commands
        .push(command)
        .map_err(|_| "the cycle has not taken the previous commands yet; try again".to_string())
}

/// Builds a tracker with the new gains off the cycle, hands it over, and waits (up to
/// 1 s) for the cycle to take it at a boundary.
fn set_gains(
    kp: Option<f64>,
    kd: Option<f64>,
    shared: &Shared,
    state: &HostState,
    running: bool,
) -> String {
    let built = (|| -> Result<(Tracker, ControllerConfig), String> {
        let guard = state
            .port
            .lock()
            .map_err(|_| "host: poisoned state".to_string())?;
        let port = guard
            .as_ref()
            .filter(|_| running)
            .ok_or("set: no program is running")?;
        let mut config = port.config;
        if let Some(kp) = kp {
            config.kp = Joints::repeat(kp);
        }
        if let Some(kd) = kd {
            config.kd = Joints::repeat(kd);
        }
        config.validate().map_err(|e| format!("set: {e}"))?;
        let controller =
            Controller::new(port.model.clone(), config).map_err(|e| format!("set: {e}"))?;
        Ok((Tracker::new(port.program.clone(), controller), config))
    })();
    let (tracker, config) = match built {
        Ok(b) => b,
        Err(e) => return protocol::error(&e),
    };
    let before = shared.swaps.load(Ordering::Acquire);
    let refused_before = shared.swaps_refused.load(Ordering::Acquire);
    if let Err(e) = send(state, running, CycleCommand::Swap(Box::new(tracker))) {
        return protocol::error(&format!("set: {e}"));
    }
    let deadline = Instant::now() + Duration::from_secs(1);
    while Instant::now() < deadline {
        if shared.swaps.load(Ordering::Acquire) != before {
            if let Ok(Some(port)) = state.port.lock().as_deref_mut() {
                port.config = config;
            }
            return protocol::ok(
                json!({ "kp": config.kp[0], "kd": config.kd[0], "applied_at_cycle": shared.cycle.load(Ordering::Relaxed) }),
            );
        }
        if shared.swaps_refused.load(Ordering::Acquire) != refused_before {
            return protocol::error("set: the cycle refused the new tracker's state");
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    protocol::error("set: the cycle did not take the new gains within 1 s (is it stopped?)")
}
