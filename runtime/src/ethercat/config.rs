//! The `[ethercat]` section of the runtime's config: the bus, its cycle and distributed
//! clocks, and per drive (in joint order q1..q4) what its description (ESI file, manual)
//! says: bus position, identity, shortest cycle, PDO mapping, extra start-up SDOs. Checked
//! once when the config is read, with errors naming the drive and the object.

use serde::Deserialize;

use super::layout::Layout;
use super::objects::{default_mapping, Direction, MappedObject};
use super::startup::max_torque_per_mille;
use super::timing::{check_bus_cycle, check_drive_cycle};
use crate::pdo::DRIVES;
use crate::sections::{error, positive, ConfigError, CycleConfig, DriveConfig};

/// `[ethercat]`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EthercatConfig {
    /// Network interface of the bus (`enp2s0`).
    pub interface: String,
    /// Bus cycle [us]. Default `cycle.period_us`, the only value accepted today (one
    /// exchange per controller cycle); written out, it documents the commissioning.
    #[serde(default)]
    pub cycle_us: Option<f64>,
    /// Distributed clocks.
    #[serde(default)]
    pub dc: DcConfig,
    /// The four drives, in joint order q1..q4 (`[[ethercat.drive]]`).
    pub drive: Vec<EthercatDrive>,
}

/// What a bus is started from: its `[ethercat]` section, the cycle and the drive tables
/// (joint order q1..q4), all checked together by the config that holds them.
#[derive(Clone, Copy, Debug)]
pub struct BusSetup<'a> {
    /// `[ethercat]`.
    pub section: &'a EthercatConfig,
    /// `[cycle]`.
    pub cycle: &'a CycleConfig,
    /// The `[[drive]]` tables.
    pub drives: &'a [DriveConfig],
}

/// `[ethercat.dc]`: SYNC0 of every drive, one pulse per bus cycle.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DcConfig {
    /// Synchronise the drives with DC SYNC0. Default true (CST drives expect it).
    pub enabled: bool,
    /// SYNC0 shift after the cycle start [us], 0 <= shift < bus cycle. Default 0.
    pub sync0_shift_us: f64,
}

impl Default for DcConfig {
    fn default() -> Self {
        DcConfig {
            enabled: true,
            sync0_shift_us: 0.0,
        }
    }
}

/// One drive on the bus (`[[ethercat.drive]]`).
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EthercatDrive {
    /// Position on the bus, 0 for the SubDevice next to the MainDevice, as scanned.
    pub position: u16,
    /// Vendor ID (SII 0x0008, object 0x1018:01).
    pub vendor_id: u32,
    /// Product code (SII 0x000A, object 0x1018:02).
    pub product_code: u32,
    /// Shortest bus cycle the drive supports [us] (its manual). Default 125.
    #[serde(default = "default_min_cycle")]
    pub min_cycle_us: f64,
    /// RxPDO mapping object, 0x1600..=0x17FF. Default 0x1600.
    #[serde(default = "default_rxpdo_object")]
    pub rxpdo_object: u16,
    /// TxPDO mapping object, 0x1A00..=0x1BFF. Default 0x1A00.
    #[serde(default = "default_txpdo_object")]
    pub txpdo_object: u16,
    /// RxPDO entries in order. Default 0x6040, 0x6060, 0x6071.
    #[serde(default = "default_rxpdo")]
    pub rxpdo: Vec<MappedObject>,
    /// TxPDO entries in order. Default 0x6041, 0x6064, 0x606C, 0x6077, 0x603F.
    #[serde(default = "default_txpdo")]
    pub txpdo: Vec<MappedObject>,
    /// Further SDOs written at start-up, in order, after the runtime's own.
    #[serde(default)]
    pub sdo: Vec<SdoSetting>,
}

/// One start-up SDO write (`[[ethercat.drive.sdo]]`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SdoSetting {
    /// Object index.
    pub index: u16,
    /// Sub-index. Default 0.
    #[serde(default)]
    pub subindex: u8,
    /// Size [bits]: 8, 16 or 32.
    pub bits: u8,
    /// Value; negative values are written in two's complement.
    pub value: i64,
}

fn default_min_cycle() -> f64 {
    125.0
}
fn default_rxpdo_object() -> u16 {
    0x1600
}
fn default_txpdo_object() -> u16 {
    0x1A00
}
fn default_rxpdo() -> Vec<MappedObject> {
    default_mapping(Direction::Rx)
}
fn default_txpdo() -> Vec<MappedObject> {
    default_mapping(Direction::Tx)
}

/// Objects the runtime writes itself at start-up from the mapping and the drive table: an
/// extra SDO may not overwrite them.
pub const OWNED_OBJECTS: [(u16, &str); 4] = [
    (0x1C12, "the RxPDO assignment"),
    (0x1C13, "the TxPDO assignment"),
    (0x6060, "modes of operation (cyclic synchronous torque)"),
    (0x6072, "max torque (from drive.torque_limit)"),
];

impl EthercatDrive {
    /// The layout of one of its PDOs.
    pub fn layout(&self, direction: Direction) -> Result<Layout, super::layout::MappingError> {
        match direction {
            Direction::Rx => Layout::new(direction, &self.rxpdo),
            Direction::Tx => Layout::new(direction, &self.txpdo),
        }
    }
}

impl EthercatConfig {
    /// The bus cycle [us].
    pub fn bus_cycle_us(&self, cycle: &CycleConfig) -> f64 {
        self.cycle_us.unwrap_or(cycle.period_us)
    }

    /// Checks the section against the cycle and the drive tables (`drives`, joint order).
    pub fn validate(&self, cycle: &CycleConfig, drives: &[DriveConfig]) -> Result<(), ConfigError> {
        if self.interface.trim().is_empty() {
            return Err(error(
                "ethercat.interface",
                "expected a network interface but was empty",
            ));
        }
        if self.drive.len() != DRIVES {
            return Err(error(
                "ethercat.drive",
                format!(
                    "expected {DRIVES} [[ethercat.drive]] tables but found {}",
                    self.drive.len()
                ),
            ));
        }
        let bus_us = self.bus_cycle_us(cycle);
        positive("ethercat.cycle_us", bus_us)?;
        let mut data_bytes = 0;
        for (i, (d, joint)) in self.drive.iter().zip(drives).enumerate() {
            data_bytes += validate_drive(i, d, joint, bus_us)?;
        }
        self.validate_positions(drives)?;
        check_bus_cycle(bus_us, cycle.period_us, data_bytes, DRIVES)
            .map_err(|r| error("ethercat.cycle_us", r.to_string()))?;
        let shift = self.dc.sync0_shift_us;
        if !(shift.is_finite() && shift >= 0.0 && shift < bus_us) {
            return Err(error(
                "ethercat.dc.sync0_shift_us",
                format!("expected 0 <= shift < the bus cycle {bus_us} us but was {shift}"),
            ));
        }
        Ok(())
    }

    /// The bus holds exactly the four drives: positions 0..=3, each once.
    fn validate_positions(&self, drives: &[DriveConfig]) -> Result<(), ConfigError> {
        for (i, d) in self.drive.iter().enumerate() {
            let field = format!("ethercat.drive[{}].position", i + 1);
            if usize::from(d.position) >= DRIVES {
                return Err(error(
                    field,
                    format!(
                        "drive {}: expected a bus position 0..={} (the bus holds the four drives \
                         only) but was {}",
                        drives[i].name,
                        DRIVES - 1,
                        d.position
                    ),
                ));
            }
            if let Some(j) = self.drive[..i]
                .iter()
                .position(|o| o.position == d.position)
            {
                return Err(error(
                    field,
                    format!(
                        "drive {}: bus position {} is already drive {}'s",
                        drives[i].name, d.position, drives[j].name
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// Checks one drive; returns its process data size [bytes] (both directions).
fn validate_drive(
    i: usize,
    d: &EthercatDrive,
    joint: &DriveConfig,
    bus_us: f64,
) -> Result<usize, ConfigError> {
    let field = |f: &str| format!("ethercat.drive[{}].{f}", i + 1);
    let named = |m: String| format!("drive {} (bus position {}): {m}", joint.name, d.position);
    positive(field("min_cycle_us"), d.min_cycle_us)?;
    check_drive_cycle(bus_us, d.min_cycle_us)
        .map_err(|r| error(field("min_cycle_us"), named(r.to_string())))?;
    check_range(
        field("rxpdo_object"),
        &named,
        d.rxpdo_object,
        0x1600..=0x17FF,
    )?;
    check_range(
        field("txpdo_object"),
        &named,
        d.txpdo_object,
        0x1A00..=0x1BFF,
    )?;
    let max_torque = max_torque_per_mille(joint);
    if max_torque > f64::from(u16::MAX) {
        return Err(error(
            format!("drive[{}].torque_limit", i + 1),
            named(format!(
                "0x6072 max torque would be {max_torque} per mille, more than UNSIGNED16 holds"
            )),
        ));
    }
    let mut bytes = 0;
    for (direction, key, mapping) in [
        (Direction::Rx, "rxpdo", &d.rxpdo),
        (Direction::Tx, "txpdo", &d.txpdo),
    ] {
        if mapping.len() > usize::from(u8::MAX) {
            return Err(error(
                field(key),
                named(format!(
                    "expected at most 255 entries but found {}",
                    mapping.len()
                )),
            ));
        }
        let layout = d
            .layout(direction)
            .map_err(|e| error(field(key), named(format!("{}: {e}", direction.name()))))?;
        bytes += layout.bytes();
    }
    for (k, sdo) in d.sdo.iter().enumerate() {
        validate_sdo(sdo, d).map_err(|m| {
            error(
                format!("ethercat.drive[{}].sdo[{}]", i + 1, k + 1),
                named(m),
            )
        })?;
    }
    Ok(bytes)
}

fn check_range(
    field: String,
    named: &dyn Fn(String) -> String,
    value: u16,
    range: core::ops::RangeInclusive<u16>,
) -> Result<(), ConfigError> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(error(
            field,
            named(format!(
                "expected 0x{:04X}..=0x{:04X} but was 0x{value:04X}",
                range.start(),
                range.end()
            )),
        ))
    }
}

fn validate_sdo(sdo: &SdoSetting, d: &EthercatDrive) -> Result<(), String> {
    let object = format!("0x{:04X}:{:02X}", sdo.index, sdo.subindex);
    if let Some((_, what)) = OWNED_OBJECTS.iter().find(|(index, _)| *index == sdo.index) {
        return Err(format!(
            "{object} is {what}, which the runtime writes itself"
        ));
    }
    if sdo.index == d.rxpdo_object || sdo.index == d.txpdo_object {
        return Err(format!(
            "{object} is a PDO mapping, which the runtime writes from rxpdo / txpdo"
        ));
    }
    if !matches!(sdo.bits, 8 | 16 | 32) {
        return Err(format!(
            "{object}: expected 8, 16 or 32 bits but was {}",
            sdo.bits
        ));
    }
    let (lo, hi) = (-(1i64 << (sdo.bits - 1)), (1i64 << sdo.bits) - 1);
    if !(lo..=hi).contains(&sdo.value) {
        return Err(format!(
            "{object}: value {} does not fit {} bits ({lo}..={hi})",
            sdo.value, sdo.bits
        ));
    }
    Ok(())
}
