//! What the cycle records each time: one fixed-size value, no heap.

use crate::cycle::stop::StopReason;
use crate::pdo::DRIVES;

/// The runtime's phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Bringing the drives to "operation enabled".
    Enabling,
    /// Tracking the program.
    Running,
    /// Stopped (the reason is in the record).
    Stopped,
}

impl Phase {
    /// A number for the log: 0, 1, 2.
    pub fn code(self) -> u8 {
        self as u8
    }
}

/// One cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Record {
    /// Cycle index since the start.
    pub cycle: u64,
    /// Program time t_k of the tick [s] (0 before it starts).
    pub time: f64,
    /// Phase after this cycle.
    pub phase: Phase,
    /// Measured joint angles [rad].
    pub q: [f64; DRIVES],
    /// Joint torques commanded [N m].
    pub tau: [f64; DRIVES],
    /// X_d [m, m, rad].
    pub desired: [f64; 3],
    /// X estimated from q (forward kinematics) [m, m, rad].
    pub estimate: [f64; 3],
    /// Program segment.
    pub segment: u32,
    /// Each drive's power state ([`crate::cia402::PowerState::code`]; 255 for none).
    pub drive_state: [u8; DRIVES],
    /// Execution time of this cycle's decisions (enabling, the tick, the checks), from the
    /// end of the read to the start of the write [ns].
    pub execution_ns: u64,
    /// The backend's read and write [ns] (the `sim` backend integrates its plant in the
    /// write; on EtherCAT, the frame's round trip).
    pub io_ns: u64,
    /// After the write, the preparation of the next tick [ns]
    /// ([`crate::cycle::Supervisor::after_write`]): work of this cycle that no longer delays
    /// its torque.
    pub prepare_ns: u64,
    /// Wake-up latency of this cycle [ns].
    pub latency_ns: u64,
    /// Set on the stop's record (the last one).
    pub stop: Option<StopReason>,
}

impl Record {
    /// An empty record for cycle `cycle`.
    pub fn empty(cycle: u64) -> Self {
        Record {
            cycle,
            time: 0.0,
            phase: Phase::Enabling,
            q: [0.0; DRIVES],
            tau: [0.0; DRIVES],
            desired: [0.0; 3],
            estimate: [0.0; 3],
            segment: 0,
            drive_state: [255; DRIVES],
            execution_ns: 0,
            io_ns: 0,
            prepare_ns: 0,
            latency_ns: 0,
            stop: None,
        }
    }
}
