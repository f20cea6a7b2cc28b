//! The bus emulator of issue 14, test-only, in parts: the CoE object dictionary of an
//! emulated CiA 402 drive and its CoE server, a drive's description and the SII EEPROM image generated from
//! it, and a line of ESCs (registers, AL state machine, SII interface, sync managers and
//! mailboxes, FMMUs and logical addressing, DC registers).
#![allow(dead_code, unused_imports)]

pub mod coe;
pub mod description;
pub mod dictionary;
pub mod drives;
pub mod esc;
#[cfg(feature = "ethercat")]
pub mod in_process;
pub mod mailbox;
#[cfg(feature = "ethercat")]
pub mod pdu_loop;
#[cfg(feature = "ethercat")]
pub mod rig;
pub mod sii;
