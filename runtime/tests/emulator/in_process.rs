//! The emulated line as the backend's transport, in-process: a thread takes each frame
//! ethercrab's PDU loop sends, passes it through the line, lets the drives behind the line
//! run their cycle, and hands the answer back. Deterministic: the drives' cycle is done
//! before the MainDevice sees the answer. A test may make the line lose working-counter
//! increments for a stretch of cycles (a SubDevice missing the frames).

use std::sync::{Arc, Mutex};
use std::task::{Wake, Waker};
use std::time::Duration;

use dualv_runtime::ethercat::Transport;

use super::drives::EmulatedDrives;
use super::esc::Line;

/// Logical read-write, the process data exchange.
const LRW: u8 = 12;

/// LRW answers whose working counter is lowered: from the `from`-th LRW on (0-based),
/// `count` of them, by `missing`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LostIncrements {
    /// First LRW affected.
    pub from: u64,
    /// How many.
    pub count: u64,
    /// Increments missing from each.
    pub missing: u16,
}

/// What the transport's thread works on; the test reads it after the run.
pub struct Served {
    /// The ESCs.
    pub line: Line,
    /// The application behind them, if any.
    pub drives: Option<EmulatedDrives>,
    /// LRWs answered.
    pub lrws: u64,
    /// A stretch of lost increments.
    pub lost: Option<LostIncrements>,
    /// Bus time each LRW lets pass (one bus cycle) [ns], for the DC registers.
    pub cycle_ns: u64,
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
            lost: None,
            cycle_ns,
        }))
    }

    /// One frame through the line and the drives' cycle; the answer.
    fn frame(&mut self, bytes: &[u8]) -> Option<Vec<u8>> {
        let mut reply = self.line.process(bytes).ok()?;
        let lrws = self.lrws;
        for_each_lrw(&mut reply, |wkc| {
            if let Some(lost) = self.lost {
                if (lost.from..lost.from + lost.count).contains(&self.lrws) {
                    *wkc = wkc.saturating_sub(lost.missing);
                }
            }
            self.lrws += 1;
        });
        if self.lrws > lrws {
            self.line.advance(self.cycle_ns);
        }
        if let Some(drives) = self.drives.as_mut() {
            drives
                .after_frame(&mut self.line)
                .expect("the plant stays in its workspace");
        }
        Some(reply)
    }
}

/// Calls `f` with the working counter of each LRW datagram of an EtherCAT frame.
fn for_each_lrw(frame: &mut [u8], mut f: impl FnMut(&mut u16)) {
    const ETHERNET: usize = 14;
    let Some(header) = frame.get(ETHERNET..ETHERNET + 2) else {
        return;
    };
    let end = ETHERNET + 2 + usize::from(u16::from_le_bytes([header[0], header[1]]) & 0x07FF);
    let mut at = ETHERNET + 2;
    while at + 10 <= end.min(frame.len()) {
        let len = usize::from(u16::from_le_bytes([frame[at + 6], frame[at + 7]]) & 0x07FF);
        let wkc_at = at + 10 + len;
        if wkc_at + 2 > frame.len() {
            return;
        }
        if frame[at] == LRW {
            let mut wkc = u16::from_le_bytes([frame[wkc_at], frame[wkc_at + 1]]);
            f(&mut wkc);
            frame[wkc_at..wkc_at + 2].copy_from_slice(&wkc.to_le_bytes());
        }
        at = wkc_at + 2;
    }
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
                        return;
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
            .map_err(|e| e.to_string())
    })
}
