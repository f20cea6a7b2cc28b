//! Serves the emulated ESC line on the namespace's `LINE_END`: every EtherCAT frame that
//! arrives passes the line (`Line::process`) and goes back, as a real line sends it back
//! through the last SubDevice's loop. Runs on its own thread, which enters the namespace;
//! the line stays reachable from the test between frames. An application behind the ESCs
//! (the emulated drives and their plant) may run after each frame, once its answer is on
//! its way: what it presents is read by the next frame, as on a real drive.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::namespace::{Namespace, LINE_END};
use super::raw_socket::RawSocket;
use crate::emulator::esc::Line;

/// How often the server looks at its stop flag when no frame comes.
const POLL: Duration = Duration::from_millis(20);
/// Larger than any Ethernet frame (1514 bytes without FCS).
const BUFFER: usize = 2048;

/// What runs behind the line after each answered frame (the drives' cycle); an error
/// stops the server, and the test sees it in [`FrameServer::finish`].
pub type AfterFrame = Box<dyn FnMut(&mut Line) -> Result<(), String> + Send>;

/// The running server; stopped when dropped.
pub struct FrameServer {
    line: Arc<Mutex<Line>>,
    served: Arc<AtomicU64>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<Result<(), String>>>,
}

impl FrameServer {
    /// Starts serving `line` in `namespace`; returns once the socket is open.
    pub fn start(namespace: &Namespace, line: Line) -> Result<FrameServer, String> {
        FrameServer::start_with(namespace, line, Box::new(|_| Ok(())))
    }

    /// [`FrameServer::start`] with `after_frame` run behind the line after each answer.
    pub fn start_with(
        namespace: &Namespace,
        line: Line,
        mut after_frame: AfterFrame,
    ) -> Result<FrameServer, String> {
        let line = Arc::new(Mutex::new(line));
        let served = Arc::new(AtomicU64::new(0));
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_tx, ready_rx) = mpsc::channel();
        let name = namespace.name().to_owned();
        let thread = {
            let (line, served, stop) = (line.clone(), served.clone(), stop.clone());
            std::thread::spawn(move || -> Result<(), String> {
                Namespace::enter_named(&name)
                    .map_err(|e| format!("entering network namespace {name}: {e}"))?;
                answer_promptly();
                let socket = RawSocket::open(LINE_END, POLL)
                    .map_err(|e| format!("AF_PACKET socket on {LINE_END}: {e}"))?;
                // The test waits for this before its MainDevice sends the first frame.
                let _ = ready_tx.send(());
                serve(&socket, &line, &served, &stop, &mut after_frame)
            })
        };
        let mut server = FrameServer {
            line,
            served,
            stop,
            thread: Some(thread),
        };
        match ready_rx.recv() {
            Ok(()) => Ok(server),
            Err(_) => Err(server.join()),
        }
    }

    /// The line, between frames (the server waits while it is held).
    pub fn line(&self) -> MutexGuard<'_, Line> {
        self.line.lock().expect("frame server panicked")
    }

    /// How many frames the line has answered.
    pub fn served(&self) -> u64 {
        self.served.load(Ordering::Relaxed)
    }

    /// Stops the server; the error that stopped it early, if one did.
    pub fn finish(mut self) -> Result<(), String> {
        match self.join() {
            message if message.is_empty() => Ok(()),
            message => Err(message),
        }
    }

    fn join(&mut self) -> String {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(Err(message))) => message,
            Some(Err(_)) => "frame server panicked".into(),
            Some(Ok(Ok(()))) | None => String::new(),
        }
    }
}

impl Drop for FrameServer {
    fn drop(&mut self) {
        self.join();
    }
}

/// SCHED_FIFO for the server's thread, best effort: a real line answers in hardware time,
/// and the emulator standing in for it should not wait behind the other processes of a
/// loaded test machine (priority 70, below the runtime cycle's default 80).
fn answer_promptly() {
    let param = libc::sched_param { sched_priority: 70 };
    // SAFETY: pthread_self() is the calling thread; `param` is valid for the call.
    let _ = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
}

/// Answers frames until `stop`; an I/O error ends it (and the test sees it in `finish`).
fn serve(
    socket: &RawSocket,
    line: &Mutex<Line>,
    served: &AtomicU64,
    stop: &AtomicBool,
    after_frame: &mut AfterFrame,
) -> Result<(), String> {
    let mut buffer = vec![0; BUFFER];
    let started = Instant::now();
    while !stop.load(Ordering::Relaxed) {
        let Some(n) = socket
            .receive(&mut buffer)
            .map_err(|e| format!("receiving on {LINE_END}: {e}"))?
        else {
            continue;
        };
        let mut line = line.lock().map_err(|_| "line poisoned")?;
        // The bus clock (the ESCs' local clocks, DC) runs with the real one from the
        // server's start, as the ESCs' clocks run while the MainDevice waits.
        let elapsed = u64::try_from(started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let behind = elapsed.saturating_sub(line.now());
        line.advance(behind);
        // A frame the line cannot parse is lost, as on a real bus.
        let Ok(reply) = line.process(&buffer[..n]) else {
            continue;
        };
        socket
            .send(&reply)
            .map_err(|e| format!("sending on {LINE_END}: {e}"))?;
        served.fetch_add(1, Ordering::Relaxed);
        after_frame(&mut line)?;
    }
    Ok(())
}
