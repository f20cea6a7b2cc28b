//! The bus emulator of issue 14, test-only, in parts. So far: the CoE object dictionary of
//! an emulated CiA 402 drive, and a line of ESCs answering physical and broadcast
//! datagrams.
#![allow(dead_code)]

pub mod coe;
pub mod dictionary;
pub mod esc;
pub mod mailbox;
