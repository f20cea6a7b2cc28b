//! The line the veth tests serve: four emulated CiA 402 drives, each with its SII from a
//! drive description and a CoE server over its own object dictionary, each position with
//! its own identity so a drive answering at the wrong place shows.

use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::Direction;

use crate::emulator::coe::CoeServer;
use crate::emulator::description::DriveDescription;
use crate::emulator::dictionary::Dictionary;
use crate::emulator::esc::{Esc, Line};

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

/// An ESC with `description`'s SII and a CoE server on its mailbox.
pub fn drive(description: &DriveDescription) -> Esc {
    let coe = CoeServer::new(
        Dictionary::new(description.identity),
        usize::from(description.mailbox_in.size),
    );
    Esc::drive(description.clone(), Box::new(coe), 0)
}

/// Drives at positions `0..n` and their descriptions.
pub fn drive_line(n: usize) -> (Line, Vec<DriveDescription>) {
    let descriptions: Vec<DriveDescription> = (0..n).map(description).collect();
    (
        Line::of(descriptions.iter().map(drive).collect()),
        descriptions,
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
