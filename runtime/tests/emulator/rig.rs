//! The `ethercat` backend's test rig: the Dual-V config with `backend = "ethercat"` and
//! its four drives at positions 0..=3, a line of emulated CiA 402 drives (SII from their
//! description, CoE over their dictionary, the runtime's sim drives and plant behind),
//! and the backend started over it (a test runs the cycle on it with `common::run_on`).

use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use dualv_runtime::config::Config;
use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::{EthercatBus, Pace, StartError};
use dualv_trajectory::Program;
use ethercrab::{MainDeviceConfig, RetryBehaviour, Timeouts};

use super::coe::CoeServer;
use super::description::DriveDescription;
use super::drives::EmulatedDrives;
use super::esc::{Esc, Line};
use super::in_process::{transport, Served};

/// The drives' identity, as in `ethercat_startup.rs`.
pub const IDENTITY: Identity = Identity {
    vendor_id: 0x0000_0A5D,
    product_code: 0x0001_0402,
};

/// Bus cycle of the tests [us]: above the drives' default shortest cycle (125 us).
pub const CYCLE_US: f64 = 250.0;

/// In-process exchanges take microseconds, but a loaded test machine may take far
/// longer, which a virtual-time test must not see as a lost frame or an SII timeout; the
/// emulated clocks do not drift, so a short static DC synchronisation does.
pub fn pace() -> Pace {
    let long = Duration::from_secs(5);
    Pace {
        exchange: long,
        timeouts: Timeouts {
            state_transition: long,
            pdu: long,
            eeprom: long,
            wait_loop_delay: Duration::ZERO,
            mailbox_echo: long,
            mailbox_response: long,
        },
        maindevice: MainDeviceConfig {
            dc_static_sync_iterations: 100,
            retry_behaviour: RetryBehaviour::None,
        },
    }
}

const DUAL_V: &str = include_str!("../../config/dual-v.toml");

/// The Dual-V at [`CYCLE_US`] on the `ethercat` backend, `extra` TOML before the
/// `[ethercat]` section, `drive_tables[j]` added to joint j's `[[ethercat.drive]]` table.
pub fn bus_config(extra: &str, drive_tables: [&str; 4]) -> Config {
    let text = bus_config_text(CYCLE_US, "emulated", extra, drive_tables);
    Config::from_toml_str(&text, Path::new(".")).expect("a valid config")
}

/// The text of [`bus_config`] at `cycle_us` on `interface`: what a config file holds.
pub fn bus_config_text(
    cycle_us: f64,
    interface: &str,
    extra: &str,
    drive_tables: [&str; 4],
) -> String {
    let mut text = DUAL_V
        .replace("backend = \"sim\"", "backend = \"ethercat\"")
        .replace("period_us = 100.0", &format!("period_us = {cycle_us:.1}"));
    text += extra;
    text += &format!("\n[ethercat]\ninterface = \"{interface}\"\n");
    for (position, table) in drive_tables.iter().enumerate() {
        text += &format!(
            "[[ethercat.drive]]\nposition = {position}\nvendor_id = {}\nproduct_code = {}\n{table}\n",
            IDENTITY.vendor_id, IDENTITY.product_code,
        );
    }
    text
}

/// One emulated drive per identity, position 0 first: CoE over a factory dictionary,
/// DC, local clocks started 1 ms apart.
pub fn line_of(identities: &[Identity]) -> Line {
    Line::of(
        identities
            .iter()
            .zip(1u64..)
            .map(|(identity, n)| {
                let description = DriveDescription::cia402(*identity, &format!("Servo {n}"));
                let server = CoeServer::of(&description);
                Esc::drive(description, Box::new(server), 1_000_000 * n)
            })
            .collect(),
    )
}

/// The line of `line`, `config`'s drives and plant behind it at the program's start.
pub fn served(config: &Config, line: Line, program: &Program) -> Arc<Mutex<Served>> {
    let drives = EmulatedDrives::new(config, program.start_pose());
    let cycle_ns = (config.cycle.period_us * 1e3).round() as u64;
    Served::new(line, Some(drives), cycle_ns)
}

/// The backend started over `served`.
pub fn start(config: &Config, served: &Arc<Mutex<Served>>) -> Result<EthercatBus, StartError> {
    EthercatBus::start(
        config.bus_setup().expect("[ethercat]"),
        transport(served.clone()),
        pace(),
    )
}
