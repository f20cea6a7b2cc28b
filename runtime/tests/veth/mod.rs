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

/// Set by `scripts/test-all.sh` (and so by CI), which installs pysoem and runs as root: there
/// a test that cannot run is a failure, not a skip, so that a broken set-up cannot pass
/// silently.
pub const REQUIRE: &str = "DUALV_REQUIRE_INTEROP";

/// Prints why the test does not run, or fails it when [`REQUIRE`] is set.
pub fn skip(reason: &str) {
    if std::env::var_os(REQUIRE).is_some() {
        panic!("{reason} ({REQUIRE} is set: this test must run here)");
    }
    eprintln!("skipped: {reason}");
}
