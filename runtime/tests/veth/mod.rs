//! The real raw-socket path of issue 14, test-only: a veth pair inside a network namespace
//! the test creates (and always deletes), the emulated ESC line served on one end over an
//! AF_PACKET socket, and a MainDevice (ethercrab, or pysoem) on the other end. Nothing
//! touches the host's own network namespace.
#![allow(dead_code)]

pub mod capture;
pub mod drive_line;
pub mod frame_server;
pub mod namespace;
pub mod raw_socket;
