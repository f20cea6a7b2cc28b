//! ethercrab's MainDevice against an emulated line, in-process through its `PduTx` /
//! `PduRx` (feature `ethercat`): a second thread hands every frame the MainDevice sends to
//! the line and its answer back. Deterministic, no network; the test reaches the line
//! between frames (outputs, inputs, AL state, bus time) through the mutex.

use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Wake};
use std::time::Duration;

use ethercrab::{MainDevice, MainDeviceConfig, PduStorage, RetryBehaviour, Timeouts};

use super::esc::Line;

const FRAMES: usize = 16;
const FRAME_DATA: usize = PduStorage::element_size(1100);

struct Unpark(std::thread::Thread);

impl Wake for Unpark {
    fn wake(self: Arc<Self>) {
        self.0.unpark();
    }
}

/// A bound on one future: far above what the in-process loop takes, so that a frame the
/// MainDevice never gets an answer to fails the test instead of hanging it.
const NO_ANSWER: Duration = Duration::from_secs(30);

/// Runs a future on this thread (ethercrab's futures are woken by the PDU loop).
pub fn block_on<F: Future>(future: F) -> F::Output {
    let mut future = std::pin::pin!(future);
    let waker = Arc::new(Unpark(std::thread::current())).into();
    let mut context = Context::from_waker(&waker);
    let start = std::time::Instant::now();
    loop {
        if let Poll::Ready(output) = future.as_mut().poll(&mut context) {
            return output;
        }
        assert!(
            start.elapsed() < NO_ANSWER,
            "no answer within {NO_ANSWER:?}"
        );
        std::thread::park_timeout(Duration::from_millis(1));
    }
}

/// The MainDevice's configuration for the emulated line: a short static DC
/// synchronisation (the emulated clocks do not drift), no retries (a lost frame is a
/// failure to see).
pub fn config() -> MainDeviceConfig {
    MainDeviceConfig {
        dc_static_sync_iterations: 100,
        retry_behaviour: RetryBehaviour::None,
    }
}

/// `test` against a MainDevice whose frames `line` answers on a second thread.
pub fn with_line<T>(line: Line, test: impl FnOnce(&MainDevice<'_>, &Mutex<Line>) -> T) -> T {
    let storage = PduStorage::<FRAMES, FRAME_DATA>::new();
    let (mut tx, mut rx, pdu_loop) = storage.try_split().expect("split once");
    // The emulated line answers at once, but the machine may be loaded (tests in
    // parallel, other builds): ethercrab's default 10 ms for an EEPROM read or 30 ms for a
    // frame are too short for a thread that is not scheduled. These only bound a hang.
    let bound = Duration::from_secs(2);
    let timeouts = Timeouts {
        state_transition: bound,
        pdu: bound,
        eeprom: bound,
        mailbox_echo: bound,
        mailbox_response: bound,
        ..Timeouts::default()
    };
    let maindevice = MainDevice::new(pdu_loop, timeouts, config());
    let line = Mutex::new(line);
    let done = AtomicBool::new(false);
    std::thread::scope(|s| {
        s.spawn(|| {
            while !done.load(Ordering::Relaxed) {
                while let Some(frame) = tx.next_sendable_frame() {
                    let mut reply = None;
                    frame
                        .send_blocking(|bytes| {
                            reply = line.lock().expect("line").process(bytes).ok();
                            Ok(bytes.len())
                        })
                        .expect("sent");
                    if let Some(reply) = reply {
                        rx.receive_frame(&reply).expect("received");
                    }
                }
                std::thread::sleep(Duration::from_micros(20));
            }
        });
        // Stops the loop thread also when the test panics, so the scope can end.
        let _stop = Stop(&done);
        test(&maindevice, &line)
    })
}

struct Stop<'a>(&'a AtomicBool);

impl Drop for Stop<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Relaxed);
    }
}
