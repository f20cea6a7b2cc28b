//! The line the veth tests serve: four emulated CiA 402 drives, each with its SII from a
//! drive description and a CoE server over its own object dictionary, each position with
//! its own identity so a drive answering at the wrong place shows.

use dualv_runtime::config::Config;
use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::{plan, Direction, StartupPlan};

use crate::emulator::coe::CoeServer;
use crate::emulator::description::DriveDescription;
use crate::emulator::dictionary::Dictionary;
use crate::emulator::esc::{Esc, Line};
use crate::veth::namespace::MAINDEVICE_END;

/// The drive at `position` (0-based).
pub fn description(position: usize) -> DriveDescription {
    let identity = Identity {
        vendor_id: 0x0000_0A5D,
        product_code: 0x0001_0400 + position as u32,
    };
    let mut description = DriveDescription::cia402(identity, &format!("Servo q{}", position + 1));
    description.serial = 2000 + position as u32;
    description
}

/// An ESC with `description`'s SII and a CoE server on `dictionary`.
pub fn drive(description: &DriveDescription, dictionary: Dictionary) -> Esc {
    let coe = CoeServer::new(dictionary, usize::from(description.mailbox_in.size));
    Esc::drive(description.clone(), Box::new(coe), 0)
}

/// Drives with no PDO assigned in 0x1C12/0x1C13 (their factory assignment cleared) at
/// positions `0..n` and their descriptions: a MainDevice takes the sizes from the SII.
pub fn drive_line(n: usize) -> (Line, Vec<DriveDescription>) {
    let descriptions: Vec<DriveDescription> = (0..n).map(description).collect();
    let escs = descriptions
        .iter()
        .map(|d| drive(d, Dictionary::new(d.identity).without_pdo_assignment()))
        .collect();
    (Line::of(escs), descriptions)
}

/// Drives configured earlier (as a drive keeps its mapping in flash): the runtime's
/// PRE-OP SDOs already downloaded into each dictionary, so a MainDevice reads the PDO
/// assignment and mapping over CoE.
pub fn configured_drive_line(n: usize) -> (Line, Vec<DriveDescription>) {
    let descriptions: Vec<DriveDescription> = (0..n).map(description).collect();
    let plan = startup_plan(&descriptions);
    let escs = descriptions
        .iter()
        .zip(&plan.drives)
        .map(|(d, drive_plan)| {
            let mut dictionary = Dictionary::new(d.identity);
            for write in &drive_plan.writes {
                dictionary
                    .download(write)
                    .unwrap_or_else(|code| panic!("{}: {write:?}: abort {code:#010x}", d.name));
            }
            drive(d, dictionary)
        })
        .collect();
    (Line::of(escs), descriptions)
}

/// The runtime's start-up plan for the Dual-V config on these drives (bus cycle 250 us,
/// above the drives' 125 us minimum).
pub fn startup_plan(descriptions: &[DriveDescription]) -> StartupPlan {
    let mut text =
        include_str!("../../config/dual-v.toml").replace("period_us = 100.0", "period_us = 250.0");
    text += &format!("\n[ethercat]\ninterface = \"{MAINDEVICE_END}\"\n");
    for (position, d) in descriptions.iter().enumerate() {
        text += &format!(
            "[[ethercat.drive]]\nposition = {position}\nvendor_id = {}\nproduct_code = {}\n",
            d.identity.vendor_id, d.identity.product_code
        );
    }
    let config = Config::from_toml_str(&text, std::path::Path::new(".")).expect("valid config");
    plan(
        config.ethercat.as_ref().expect("[ethercat]"),
        &config.cycle,
        &config.drive,
    )
}

/// A byte image of `len` bytes, different for each position and direction: the process
/// data a test writes on one side and expects on the other.
pub fn image(position: usize, direction: Direction, len: u16) -> Vec<u8> {
    let base = match direction {
        Direction::Rx => 0xA0,
        Direction::Tx => 0x10,
    };
    (0..len)
        .map(|k| base + 0x10 * position as u8 + k as u8)
        .collect()
}
