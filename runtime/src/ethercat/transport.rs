//! Where the MainDevice's frames go: the transport takes the two ends of ethercrab's PDU
//! loop ([`PduTx`], [`PduRx`]) and moves frames between them and a bus on a thread of its
//! own, until the PDU loop asks it to exit (when the backend is dropped). The product's
//! transport is ethercrab's raw-socket TX/RX task; a test serves the frames in-process
//! with an emulated line instead, through the same seam.

use std::sync::Arc;
use std::task::{Wake, Waker};
use std::thread::JoinHandle;

use ethercrab::{PduRx, PduTx};

use super::packet_socket::{Event, PacketSocket};

/// What a transport thread hands back when it ends: the PDU loop's two ends, for the
/// next bus of the process (see [`super::storage`]).
pub type Returned = (PduTx<'static>, PduRx<'static>);

/// A transport that could not start: why, and the two ends if it still has them.
pub struct Refused {
    /// What went wrong.
    pub message: String,
    /// The PDU loop's ends it was given, unless they were lost with it.
    pub ends: Option<Returned>,
}

impl Refused {
    /// A refusal that hands the ends back.
    pub fn with_ends(message: String, tx: PduTx<'static>, rx: PduRx<'static>) -> Box<Refused> {
        Box::new(Refused {
            message,
            ends: Some((tx, rx)),
        })
    }
}

/// Starts serving the PDU loop's frames; the thread ends when the PDU loop asks it to,
/// and returns the two ends.
pub type Transport = Box<
    dyn FnOnce(PduTx<'static>, PduRx<'static>) -> Result<JoinHandle<Returned>, Box<Refused>> + Send,
>;

/// Largest Ethernet frame the bus carries (1514 bytes without FCS), with room.
const FRAME_BUFFER: usize = 2048;

/// Longest wait between two looks at the PDU loop when nothing wakes the thread [ms].
const LONGEST_WAIT_MS: i32 = 10;

/// The PDU loop's frames on a raw socket (AF_PACKET) bound to `interface`, on a thread of
/// its own at SCHED_FIFO `priority` (the cycle's: the cycle waits for it in each
/// exchange, and at an ordinary priority a loaded machine delayed it past the exchange's
/// deadline; best effort: without the right it runs at the normal priority, as the cycle's
/// own set-up reports). Opening the socket needs CAP_NET_RAW.
///
/// Not ethercrab's own `tx_rx_task`: that task ends at the first frame its PDU loop does
/// not expect, which is what an answer is that comes after the cycle gave the exchange up
/// (half the bus cycle) and released its frame; every later exchange then goes unsent and
/// the run stops stale (`tests/ethercat_drive_over_veth.rs` saw it over veth). Here such
/// an answer is dropped, as a lost frame, and the bus goes on.
pub fn raw_socket(interface: &str, priority: i32) -> Transport {
    let interface = interface.to_string();
    Box::new(move |tx, rx| {
        let hint = |e: std::io::Error| {
            let hint = if e.kind() == std::io::ErrorKind::PermissionDenied {
                " (a raw socket needs CAP_NET_RAW: run as root or `setcap cap_net_raw+ep` the \
                 binary)"
            } else {
                ""
            };
            format!("ethercat.interface {interface:?}: cannot open a raw socket: {e}{hint}")
        };
        let socket = match PacketSocket::open(&interface) {
            Ok(socket) => socket,
            Err(e) => return Err(Refused::with_ends(hint(e), tx, rx)),
        };
        let event = match Event::new() {
            Ok(event) => event,
            Err(e) => {
                let message = format!("ethercat: no eventfd: {e}");
                return Err(Refused::with_ends(message, tx, rx));
            }
        };
        std::thread::Builder::new()
            .name("ethercat-tx-rx".into())
            .spawn(move || {
                let _ = crate::rt::set_fifo(priority);
                serve(&socket, Arc::new(EventWaker(event)), tx, rx)
            })
            // The ends went with the thread that could not start.
            .map_err(|e| {
                Box::new(Refused {
                    message: format!("ethercat: cannot start the TX/RX thread: {e}"),
                    ends: None,
                })
            })
    })
}

/// Wakes the TX/RX thread: a frame is ready to send, or the PDU loop asks it to exit.
struct EventWaker(Event);

impl Wake for EventWaker {
    fn wake(self: Arc<Self>) {
        self.0.signal();
    }

    fn wake_by_ref(self: &Arc<Self>) {
        self.0.signal();
    }
}

/// Sends what the PDU loop has ready, hands it what came back, waits for either; until
/// the PDU loop asks it to exit, then returns its two ends. Allocates once, before the
/// loop.
fn serve(
    socket: &PacketSocket,
    event: Arc<EventWaker>,
    mut tx: PduTx<'static>,
    mut rx: PduRx<'static>,
) -> Returned {
    let waker: Waker = event.clone().into();
    let mut buffer = vec![0u8; FRAME_BUFFER];
    loop {
        event.0.clear();
        tx.replace_waker(&waker);
        if tx.should_exit() {
            return (tx, rx);
        }
        while let Some(frame) = tx.next_sendable_frame() {
            // A frame that cannot be sent is never answered: its exchange times out.
            let _ = frame.send_blocking(|bytes| {
                socket
                    .send(bytes)
                    .map_err(|_| ethercrab::error::Error::SendFrame)
            });
        }
        let mut received = false;
        while let Ok(Some(n)) = socket.receive(&mut buffer) {
            received = true;
            // Not ours (another MainDevice's frame, our own sent frame as the socket sees
            // it) or no longer awaited (given up at its deadline): dropped, as a lost frame.
            let _ = rx.receive_frame(&buffer[..n]);
        }
        if !received {
            socket.wait(&event.0, LONGEST_WAIT_MS);
        }
    }
}
