//! The emulated line as the backend's transport, in-process: a thread takes each frame
//! ethercrab's PDU loop sends, passes it through the line, lets the drives behind the line
//! run their cycle, and hands the answer back. Deterministic: the drives' cycle is done
//! before the MainDevice sees the answer. A test may make a SubDevice miss the frames
//! for a stretch of cycles.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Wake, Waker};
use std::time::Duration;

use dualv_runtime::ethercat::{Refused, Transport};

use super::drives::EmulatedDrives;
use super::esc::{command, Line, AL_STATUS};

/// A SubDevice that misses frames for a stretch of cycles (a loose cable, a SubDevice
/// resetting): from the `from`-th LRW on (0-based), `count` LRW frames come back as if the
/// SubDevice at `position` had not processed them: the LRW without its 3 increments, its
/// AL status read without data or increment (unless `answers_al_status`: then only its
/// process data are missed, as by a SubDevice whose FMMUs were lost).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Deaf {
    /// Its bus position.
    pub position: usize,
    /// First LRW frame affected.
    pub from: u64,
    /// How many.
    pub count: u64,
    /// Its AL status reads still answered.
    pub answers_al_status: bool,
}

/// What the transport's thread works on; the test reads it after the run.
pub struct Served {
    /// The ESCs.
    pub line: Line,
    /// The application behind them, if any.
    pub drives: Option<EmulatedDrives>,
    /// LRWs answered.
    pub lrws: u64,
    /// A SubDevice missing frames.
    pub deaf: Option<Deaf>,
    /// LRW frames lost on the wire, never answered: from the `.0`-th, `.1` of them.
    pub lost: Option<(u64, u64)>,
    /// Bus time each LRW lets pass (one bus cycle) [ns], for the DC registers.
    pub cycle_ns: u64,
    /// Instead: the bus time follows this host clock [ns] (a test's virtual clock), from
    /// the first LRW on, so that the host's wake-up moves the frame in the DC cycle.
    pub host_clock: Option<HostClock>,
}

/// A host clock the bus time follows: its reading and, once the first LRW came, the host
/// and bus times then.
pub struct HostClock {
    /// The host's time now [ns].
    pub now: Arc<AtomicU64>,
    base: Option<(u64, u64)>,
}

impl HostClock {
    /// Following `now`.
    pub fn of(now: Arc<AtomicU64>) -> HostClock {
        HostClock { now, base: None }
    }

    /// The line's time brought to the host's.
    fn catch_up(&mut self, line: &mut Line) {
        let host = self.now.load(Ordering::Relaxed);
        let (host_base, line_base) = *self.base.get_or_insert((host, line.now()));
        let target = line_base + host.saturating_sub(host_base);
        line.advance(target.saturating_sub(line.now()));
    }
}

impl Served {
    /// A line and the drives behind it (their first feedback presented), one bus cycle
    /// of `cycle_ns` passing with each LRW.
    pub fn new(
        mut line: Line,
        mut drives: Option<EmulatedDrives>,
        cycle_ns: u64,
    ) -> Arc<Mutex<Served>> {
        if let Some(d) = drives.as_mut() {
            d.present(&mut line);
        }
        Arc::new(Mutex::new(Served {
            line,
            drives,
            lrws: 0,
            deaf: None,
            lost: None,
            cycle_ns,
            host_clock: None,
        }))
    }

    /// One frame through the line and the drives' cycle; the answer.
    fn frame(&mut self, bytes: &[u8]) -> Option<Vec<u8>> {
        let datagrams = datagrams(bytes);
        let lrw = datagrams.iter().any(|d| d.command == command::LRW);
        if let Some((from, count)) = self.lost.filter(|_| lrw) {
            if (from..from + count).contains(&self.lrws) {
                self.lrws += 1;
                return None;
            }
        }
        if let Some(host) = self.host_clock.as_mut().filter(|_| lrw) {
            host.catch_up(&mut self.line);
        }
        let mut reply = self.line.process(bytes).ok()?;
        if lrw {
            if let Some(deaf) = self
                .deaf
                .filter(|d| (d.from..d.from + d.count).contains(&self.lrws))
            {
                let station = self.line.escs[deaf.position].station_address();
                for d in &datagrams {
                    if d.command == command::LRW || !deaf.answers_al_status {
                        d.miss(&mut reply, station);
                    }
                }
            }
            self.lrws += 1;
            if self.host_clock.is_none() {
                self.line.advance(self.cycle_ns);
            }
        }
        if let Some(drives) = self.drives.as_mut() {
            drives
                .after_frame(&mut self.line)
                .expect("the plant stays in its workspace");
        }
        Some(reply)
    }
}

/// Where one datagram of a frame sits.
#[derive(Clone, Copy, Debug)]
struct Datagram {
    command: u8,
    /// ADP: the station address of a configured-address datagram.
    address: u16,
    /// ADO: the register.
    offset: u16,
    data: usize,
    len: usize,
}

impl Datagram {
    fn working_counter(&self) -> usize {
        self.data + self.len
    }

    /// As if the SubDevice at `station` had not processed it.
    fn miss(&self, frame: &mut [u8], station: u16) {
        let wkc_at = self.working_counter();
        let wkc = u16::from_le_bytes([frame[wkc_at], frame[wkc_at + 1]]);
        let wkc = match self.command {
            // It reads its inputs (+1) and writes its outputs (+2).
            command::LRW => wkc.saturating_sub(3),
            command::FPRD if self.address == station && usize::from(self.offset) == AL_STATUS => {
                frame[self.data..wkc_at].fill(0);
                wkc.saturating_sub(1)
            }
            _ => wkc,
        };
        frame[wkc_at..wkc_at + 2].copy_from_slice(&wkc.to_le_bytes());
    }
}

/// The datagrams of an EtherCAT frame.
fn datagrams(frame: &[u8]) -> Vec<Datagram> {
    const ETHERNET: usize = 14;
    let mut found = Vec::new();
    let Some(header) = frame.get(ETHERNET..ETHERNET + 2) else {
        return found;
    };
    let end = ETHERNET + 2 + usize::from(u16::from_le_bytes([header[0], header[1]]) & 0x07FF);
    let mut at = ETHERNET + 2;
    while at + 10 <= end.min(frame.len()) {
        let word = |i: usize| u16::from_le_bytes([frame[at + i], frame[at + i + 1]]);
        let datagram = Datagram {
            command: frame[at],
            address: word(2),
            offset: word(4),
            data: at + 10,
            len: usize::from(word(6) & 0x07FF),
        };
        if datagram.working_counter() + 2 > frame.len() {
            break;
        }
        at = datagram.working_counter() + 2;
        found.push(datagram);
    }
    found
}

struct Unpark(std::thread::Thread);

impl Wake for Unpark {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }
}

/// The transport serving `served` until the backend's PDU loop asks it to exit.
pub fn transport(served: Arc<Mutex<Served>>) -> Transport {
    Box::new(move |mut tx, mut rx| {
        std::thread::Builder::new()
            .name("emulated-line".into())
            .spawn(move || {
                let waker: Waker = Arc::new(Unpark(std::thread::current())).into();
                loop {
                    tx.replace_waker(&waker);
                    if tx.should_exit() {
                        return (tx, rx);
                    }
                    let mut sent = false;
                    while let Some(frame) = tx.next_sendable_frame() {
                        sent = true;
                        let mut reply = None;
                        let _ = frame.send_blocking(|bytes| {
                            reply = served.lock().expect("not poisoned").frame(bytes);
                            Ok(bytes.len())
                        });
                        if let Some(reply) = reply {
                            let _ = rx.receive_frame(&reply);
                        }
                    }
                    if !sent {
                        std::thread::park_timeout(Duration::from_millis(1));
                    }
                }
            })
            .map_err(|e| {
                Box::new(Refused {
                    message: e.to_string(),
                    ends: None,
                })
            })
    })
}
