//! The Dual-V drive runtime: the controller of `core/` (the same [`dualv_control::Tracker`]
//! the controller FMU runs) in a periodic real-time cycle against four CiA 402 drives,
//! simulated drives on the exact plant, a plant FMU, or an EtherCAT bus.
//!
//! - [`cia402`]: the power state machine as pure functions; [`pdo`]: the process data;
//!   [`bus`]: the interface every backend implements.
//! - [`config`]: the TOML configuration, over [`sections`] (`[cycle]` and the drives, which
//!   the backends' own sections build on); [`units`]: counts and per mille to rad and N m;
//!   [`setup`]: the tracker from the config.
//! - [`cycle`]: the loop and its decisions; [`clock`]: monotonic or virtual time;
//!   [`baseline`]: the cycle running a fixed workload (the machine's part of its timing).
//! - [`sim`]: simulated drives on the exact plant; [`fmu`]: those drives on a plant FMU;
//!   [`rt`]: real-time set-up; [`session`]: runs from a config; [`host`]: the socket.
//! - [`ethercat`]: the EtherCAT backend: its config, PDO layout and start-up plan, and with
//!   the `ethercat` feature the backend itself on ethercrab (`backend = "ethercat"`).
//! - [`telemetry`]: the ring, the logger thread, the CSV log and the timing histograms.
#![deny(missing_docs)]

pub mod baseline;
pub mod bus;
pub mod cia402;
pub mod clock;
pub mod config;
pub mod cycle;
pub mod ethercat;
pub mod fmu;
pub mod host;
pub mod pdo;
pub mod rt;
pub mod sections;
pub mod session;
pub mod setup;
pub mod sim;
pub mod telemetry;
pub mod units;
