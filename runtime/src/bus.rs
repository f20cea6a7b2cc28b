//! The drive interface the cycle talks to: one exchange of process data per cycle with the
//! four drives. A backend (simulated drives, a plant FMU, a fieldbus) implements it; the
//! cycle never knows which. Calls must not allocate, lock or log.

use crate::pdo::{RxPdo, TxPdo, DRIVES};

/// Why a backend could not exchange process data this cycle. Plain data: the cycle
/// records it without formatting.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BusFault {
    /// No fresh feedback this cycle (a lost frame, a wrong working counter); the cycle
    /// tolerates a configured number in a row.
    Stale,
    /// The backend failed for good (the simulated robot left its workspace, the FMU
    /// returned an error); the robot stops.
    Failed(&'static str),
}

impl core::fmt::Display for BusFault {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BusFault::Stale => f.write_str("no fresh feedback"),
            BusFault::Failed(what) => write!(f, "backend failed: {what}"),
        }
    }
}

/// The four drives' process data, exchanged once per cycle: `read` then `write`.
pub trait Bus {
    /// The drives' TxPDOs at the start of this cycle.
    fn read(&mut self, tx: &mut [TxPdo; DRIVES]) -> Result<(), BusFault>;

    /// Sends this cycle's RxPDOs. A simulated backend advances its plant by one period
    /// here.
    fn write(&mut self, rx: &[RxPdo; DRIVES]) -> Result<(), BusFault>;

    /// After the cycle's exchange: how far to move the cycle's next deadline [ns]
    /// (negative: earlier), so that a bus with its own clock (EtherCAT's DC) paces the
    /// cycle. `late_ns` is how late this cycle woke after its deadline: its exchange went
    /// out that much later, which is the OS's latency, not a phase error of the deadline.
    /// Taken once per cycle; a backend without a clock of its own returns 0. No default:
    /// a backend that wraps another must forward it (a default once let the session's
    /// dispatch swallow the EtherCAT backend's corrections).
    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64;
}
