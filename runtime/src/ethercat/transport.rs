//! Where the MainDevice's frames go: the transport takes the two ends of ethercrab's PDU
//! loop ([`PduTx`], [`PduRx`]) and moves frames between them and a bus on a thread of its
//! own, until the PDU loop asks it to exit (when the backend is dropped). The product's
//! transport is ethercrab's raw-socket TX/RX task; a test serves the frames in-process
//! with an emulated line instead, through the same seam.

use std::thread::JoinHandle;

use ethercrab::{PduRx, PduTx};

use super::block_on::Executor;

/// Starts serving the PDU loop's frames; the thread ends when the PDU loop asks it to.
pub type Transport =
    Box<dyn FnOnce(PduTx<'static>, PduRx<'static>) -> Result<JoinHandle<()>, String> + Send>;

/// ethercrab's TX/RX task on a raw socket (AF_PACKET) bound to `interface`, on its own
/// thread. Opening the socket needs CAP_NET_RAW.
pub fn raw_socket(interface: &str) -> Transport {
    let interface = interface.to_string();
    Box::new(move |tx, rx| {
        let (opened, result) = std::sync::mpsc::channel();
        let name = interface.clone();
        let thread = std::thread::Builder::new()
            .name("ethercat-tx-rx".into())
            .spawn(move || match ethercrab::std::tx_rx_task(&name, tx, rx) {
                Ok(task) => {
                    let _ = opened.send(Ok(()));
                    // Ends when the PDU loop asks the task to exit, or on a socket error,
                    // after which every exchange times out and the cycle sees stale data.
                    let _ = Executor::for_this_thread().block_on(task);
                }
                Err(e) => {
                    let hint = if e.kind() == std::io::ErrorKind::PermissionDenied {
                        " (a raw socket needs CAP_NET_RAW: run as root or `setcap \
                         cap_net_raw+ep` the binary)"
                    } else {
                        ""
                    };
                    let _ = opened.send(Err(format!("{e}{hint}")));
                }
            })
            .map_err(|e| format!("ethercat: cannot start the TX/RX thread: {e}"))?;
        match result.recv() {
            Ok(Ok(())) => Ok(thread),
            Ok(Err(e)) => Err(format!(
                "ethercat.interface {interface:?}: cannot open a raw socket: {e}"
            )),
            Err(_) => Err("ethercat: the TX/RX thread ended before opening the socket".into()),
        }
    })
}
