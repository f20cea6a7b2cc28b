//! The start-up of the bus as a pure plan, made from the config before any frame is sent:
//! per drive (in bus order) its expected identity and the SDO writes that map and assign
//! its PDOs, select cyclic synchronous torque and set its torque limit; the DC settings;
//! the working counter every cycle must return. Checked against the scanned bus before
//! anything is written, with errors naming the drive.

use super::config::{EthercatConfig, SdoSetting};
use super::objects::MappedObject;
use crate::bus::BusFault;
use crate::pdo::{DRIVES, MODE_CYCLIC_SYNCHRONOUS_TORQUE};
use crate::sections::{CycleConfig, DriveConfig};

/// Sync manager 2 (outputs) PDO assignment.
pub const RXPDO_ASSIGN: u16 = 0x1C12;
/// Sync manager 3 (inputs) PDO assignment.
pub const TXPDO_ASSIGN: u16 = 0x1C13;
/// Modes of operation.
pub const MODES_OF_OPERATION: u16 = 0x6060;
/// Max torque [per mille of the rated torque], UNSIGNED16.
pub const MAX_TORQUE: u16 = 0x6072;

/// Working-counter increments of one SubDevice in a logical read/write (LRW) that both
/// writes its outputs (+2) and reads its inputs (+1).
pub const LRW_INCREMENTS_PER_SUBDEVICE: u16 = 3;

/// A SubDevice's identity, as its SII EEPROM and object 0x1018 give it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Identity {
    /// Vendor ID.
    pub vendor_id: u32,
    /// Product code.
    pub product_code: u32,
}

impl core::fmt::Display for Identity {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "vendor 0x{:08X}, product 0x{:08X}",
            self.vendor_id, self.product_code
        )
    }
}

/// A value written by an SDO download, of the object's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SdoValue {
    /// 8 bits.
    U8(u8),
    /// 16 bits.
    U16(u16),
    /// 32 bits.
    U32(u32),
}

/// One SDO download.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SdoWrite {
    /// Object index.
    pub index: u16,
    /// Sub-index.
    pub subindex: u8,
    /// Value.
    pub value: SdoValue,
}

/// What happens to one drive at start-up.
#[derive(Clone, Debug, PartialEq)]
pub struct DrivePlan {
    /// Joint, 0-based (q1 = 0): where its process data go in the runtime's arrays.
    pub joint: usize,
    /// Name in messages.
    pub name: String,
    /// Bus position.
    pub position: u16,
    /// The identity the scanned SubDevice must have.
    pub identity: Identity,
    /// SDO downloads in PRE-OP, in order.
    pub writes: Vec<SdoWrite>,
}

/// The whole start-up.
#[derive(Clone, Debug, PartialEq)]
pub struct StartupPlan {
    /// The drives in bus order (position 0 first).
    pub drives: Vec<DrivePlan>,
    /// SYNC0 period [ns], the bus cycle; none without distributed clocks.
    pub sync0_period_ns: Option<u64>,
    /// SYNC0 shift [ns].
    pub sync0_shift_ns: u64,
    /// The working counter of every cycle's LRW.
    pub expected_working_counter: u16,
}

/// Why the scanned bus is not the configured one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StartupError {
    /// Fewer SubDevices than drives: the first position without one.
    Missing {
        /// The drive expected there.
        drive: String,
        /// Its position.
        position: u16,
        /// SubDevices found.
        found: usize,
    },
    /// A SubDevice past the four drives.
    Unexpected {
        /// Its position.
        position: u16,
        /// Its identity.
        identity: Identity,
    },
    /// A SubDevice of another identity than its drive's.
    WrongIdentity {
        /// The drive expected there.
        drive: String,
        /// Its position.
        position: u16,
        /// What the config says.
        expected: Identity,
        /// What the bus holds.
        found: Identity,
    },
}

impl core::fmt::Display for StartupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StartupError::Missing {
                drive,
                position,
                found,
            } => write!(
                f,
                "drive {drive}: no SubDevice at bus position {position} (the bus holds {found})"
            ),
            StartupError::Unexpected { position, identity } => write!(
                f,
                "bus position {position}: a SubDevice the config does not know ({identity})"
            ),
            StartupError::WrongIdentity {
                drive,
                position,
                expected,
                found,
            } => write!(
                f,
                "drive {drive} at bus position {position}: expected {expected} but found {found}"
            ),
        }
    }
}

impl std::error::Error for StartupError {}

/// The plan of a validated config (`bus` checked against `cycle` and `drives`).
pub fn plan(bus: &EthercatConfig, cycle: &CycleConfig, drives: &[DriveConfig]) -> StartupPlan {
    let mut plans: Vec<DrivePlan> = bus
        .drive
        .iter()
        .zip(drives)
        .enumerate()
        .map(|(joint, (d, config))| DrivePlan {
            joint,
            name: config.name.clone(),
            position: d.position,
            identity: Identity {
                vendor_id: d.vendor_id,
                product_code: d.product_code,
            },
            writes: drive_writes(d, config),
        })
        .collect();
    plans.sort_by_key(|p| p.position);
    let to_ns = |us: f64| (us * 1e3).round() as u64;
    StartupPlan {
        drives: plans,
        sync0_period_ns: bus.dc.enabled.then(|| to_ns(bus.bus_cycle_us(cycle))),
        sync0_shift_ns: to_ns(bus.dc.sync0_shift_us),
        expected_working_counter: LRW_INCREMENTS_PER_SUBDEVICE * DRIVES as u16,
    }
}

/// A drive's torque limit as object 0x6072 [per mille of the rated motor torque], rounded
/// down so the drive never allows more than the config.
pub fn max_torque_per_mille(drive: &DriveConfig) -> f64 {
    drive.nm_to_per_mille(drive.torque_limit).abs().floor()
}

fn drive_writes(d: &super::config::EthercatDrive, config: &DriveConfig) -> Vec<SdoWrite> {
    let write = |index, subindex, value| SdoWrite {
        index,
        subindex,
        value,
    };
    let mut writes = vec![
        write(RXPDO_ASSIGN, 0, SdoValue::U8(0)),
        write(TXPDO_ASSIGN, 0, SdoValue::U8(0)),
    ];
    writes.extend(mapping_writes(d.rxpdo_object, &d.rxpdo));
    writes.extend(mapping_writes(d.txpdo_object, &d.txpdo));
    for (assign, object) in [
        (RXPDO_ASSIGN, d.rxpdo_object),
        (TXPDO_ASSIGN, d.txpdo_object),
    ] {
        writes.push(write(assign, 1, SdoValue::U16(object)));
        writes.push(write(assign, 0, SdoValue::U8(1)));
    }
    writes.push(write(
        MODES_OF_OPERATION,
        0,
        SdoValue::U8(MODE_CYCLIC_SYNCHRONOUS_TORQUE as u8),
    ));
    // The config refused a limit that does not fit UNSIGNED16.
    let max_torque = max_torque_per_mille(config) as u16;
    writes.push(write(MAX_TORQUE, 0, SdoValue::U16(max_torque)));
    writes.extend(d.sdo.iter().map(setting_write));
    writes
}

/// Clear the mapping object's count, write the entries, then set the count.
fn mapping_writes(object: u16, entries: &[MappedObject]) -> Vec<SdoWrite> {
    let mut writes = vec![SdoWrite {
        index: object,
        subindex: 0,
        value: SdoValue::U8(0),
    }];
    writes.extend(entries.iter().zip(1u8..).map(|(e, subindex)| SdoWrite {
        index: object,
        subindex,
        value: SdoValue::U32(e.mapping_value()),
    }));
    writes.push(SdoWrite {
        index: object,
        subindex: 0,
        // The config refused more than 255 entries.
        value: SdoValue::U8(entries.len() as u8),
    });
    writes
}

/// A configured SDO in two's complement of its size (the config checked the range).
fn setting_write(s: &SdoSetting) -> SdoWrite {
    let value = match s.bits {
        8 => SdoValue::U8(s.value as u8),
        16 => SdoValue::U16(s.value as u16),
        _ => SdoValue::U32(s.value as u32),
    };
    SdoWrite {
        index: s.index,
        subindex: s.subindex,
        value,
    }
}

/// Checks the scanned SubDevices (in bus order) against the plan.
pub fn check_bus(plan: &StartupPlan, scanned: &[Identity]) -> Result<(), StartupError> {
    for drive in &plan.drives {
        let Some(found) = scanned.get(usize::from(drive.position)) else {
            return Err(StartupError::Missing {
                drive: drive.name.clone(),
                position: drive.position,
                found: scanned.len(),
            });
        };
        if *found != drive.identity {
            return Err(StartupError::WrongIdentity {
                drive: drive.name.clone(),
                position: drive.position,
                expected: drive.identity,
                found: *found,
            });
        }
    }
    match scanned.get(plan.drives.len()) {
        Some(identity) => Err(StartupError::Unexpected {
            position: plan.drives.len() as u16,
            identity: *identity,
        }),
        None => Ok(()),
    }
}

/// A cycle's working counter against the plan's: a wrong count means the process data
/// are not fresh (a SubDevice missed the frame), counted as a stale cycle.
pub fn check_working_counter(plan: &StartupPlan, working_counter: u16) -> Result<(), BusFault> {
    if working_counter == plan.expected_working_counter {
        Ok(())
    } else {
        Err(BusFault::Stale)
    }
}
