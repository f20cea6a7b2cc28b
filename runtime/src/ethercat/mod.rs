//! The EtherCAT backend's foundations, pure and transport-free: the CiA 402 process data
//! objects ([`objects`]), the `[ethercat]` config section taken from the drives'
//! descriptions ([`config`]), whether a bus cycle can be met ([`timing`]), the PDO byte
//! layout ([`layout`]) and the start-up plan checked against the scanned bus ([`startup`]).
//! With the `ethercat` feature, the backend itself: `backend::EthercatBus` (the `Bus` of
//! `backend = "ethercat"`), its start-up executing the plan with ethercrab (`start`,
//! `crab`), the group's exchange (`group`), the frames' transport (`transport`: the raw
//! socket, or a test's emulated line), the process's PDU storages (`storage`) and a
//! minimal executor (`block_on`).
//! The CiA 402 power state machine is [`crate::cia402`]'s; the process data are
//! [`crate::pdo`]'s, mapped one to one.

#[cfg(feature = "ethercat")]
pub mod backend;
#[cfg(feature = "ethercat")]
pub mod block_on;
pub mod config;
#[cfg(feature = "ethercat")]
pub mod crab;
pub mod dc_align;
#[cfg(feature = "ethercat")]
pub mod group;
pub mod layout;
pub mod objects;
#[cfg(feature = "ethercat")]
pub mod packet_socket;
#[cfg(feature = "ethercat")]
pub mod start;
pub mod startup;
#[cfg(feature = "ethercat")]
pub mod storage;
pub mod timing;
#[cfg(feature = "ethercat")]
pub mod transport;

#[cfg(test)]
mod tests;

#[cfg(feature = "ethercat")]
pub use backend::{BusHealth, EthercatBus, Pace};
pub use config::{BusSetup, DcConfig, EthercatConfig, EthercatDrive, SdoSetting};
pub use layout::{Layout, MappingError, PackError};
pub use objects::{DataType, Direction, MappedObject, ProcessObject};
#[cfg(feature = "ethercat")]
pub use start::StartError;
pub use startup::{check_bus, plan, Identity, StartupError, StartupPlan};
#[cfg(feature = "ethercat")]
pub use storage::pdu_storages;
#[cfg(feature = "ethercat")]
pub use transport::{raw_socket, Refused, Returned, Transport};
