//! The PDU storages of this process: ethercrab's frame buffers, which its handles borrow
//! for `'static` and which can be split into those handles only once. A bus takes a
//! storage's handles when it starts and gives them back when it is dropped (the MainDevice
//! released, the transport thread's handles returned and reset), so a process that starts
//! its bus again and again (a commissioning session, a test suite) holds as many storages
//! as it ever ran buses at once, not one per start.

use std::sync::Mutex;

use ethercrab::{PduLoop, PduRx, PduStorage, PduTx};

/// Frames the PDU loop holds at once.
const FRAMES: usize = 16;
/// Largest frame payload [bytes] (below a 1500-byte MTU).
const FRAME_DATA: usize = PduStorage::element_size(1100);

/// The three handles of one split storage.
pub(crate) struct Handles {
    pub tx: PduTx<'static>,
    pub rx: PduRx<'static>,
    pub pdu_loop: PduLoop<'static>,
}

/// Handles given back, ready for the next bus; and how many storages were made.
struct Pool {
    spare: Vec<Handles>,
    made: usize,
}

static POOL: Mutex<Pool> = Mutex::new(Pool {
    spare: Vec::new(),
    made: 0,
});

fn pool() -> std::sync::MutexGuard<'static, Pool> {
    // A panic while holding the lock leaves the pool as it was between two calls.
    POOL.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A spare storage's handles, or those of a new storage (allocated for the rest of the
/// process: the handles borrow it for `'static`).
pub(crate) fn take() -> Result<Handles, String> {
    let mut pool = pool();
    if let Some(handles) = pool.spare.pop() {
        return Ok(handles);
    }
    let storage: &'static PduStorage<FRAMES, FRAME_DATA> = Box::leak(Box::new(PduStorage::new()));
    let (tx, rx, pdu_loop) = storage
        .try_split()
        .map_err(|()| "a new PDU storage was already split".to_string())?;
    pool.made += 1;
    Ok(Handles { tx, rx, pdu_loop })
}

/// Gives back the handles of a storage no frame is in flight in (the MainDevice released
/// with `release_all`, the transport thread joined): reset for the next bus.
pub(crate) fn give_back(tx: PduTx<'static>, rx: PduRx<'static>, mut pdu_loop: PduLoop<'static>) {
    pdu_loop.reset();
    let handles = Handles {
        tx: tx.release(),
        rx: rx.release(),
        pdu_loop,
    };
    pool().spare.push(handles);
}

/// How many PDU storages this process has made (each about 18 KB, kept for the
/// process's life): at most the number of buses it ran at the same time.
pub fn pdu_storages() -> usize {
    pool().made
}
