//! The object dictionary of an emulated CiA 402 drive in PRE-OP, as its CoE server
//! (`coe.rs`) answers SDO downloads and uploads: the PDO mapping objects and their
//! assignment with the rules of CiA 301 / ETG.1020 (entries only while the count is 0, the
//! count checked against what may be mapped, assignments only of mapping objects of their
//! direction), modes of operation and limits, the read-only identity objects (0x1000,
//! 0x1008, 0x1018, 0x1C00, 0x6061), with the standard abort codes. Test-only: part of the
//! bus emulator of issue 14.

use std::collections::BTreeMap;

use dualv_runtime::ethercat::objects::default_mapping;
use dualv_runtime::ethercat::startup::{Identity, SdoValue, SdoWrite};
use dualv_runtime::ethercat::{Direction, MappedObject};

use super::description::DriveDescription;

/// SDO abort codes (CiA 301, ETG.1000.6 Table 41).
pub mod abort {
    /// Toggle bit not alternated.
    pub const TOGGLE_BIT: u32 = 0x0503_0000;
    /// Client/server command specifier not valid or unknown.
    pub const INVALID_COMMAND: u32 = 0x0504_0001;
    /// Unsupported access to an object (here: complete access, which the drive does not
    /// implement).
    pub const UNSUPPORTED_ACCESS: u32 = 0x0601_0000;
    /// Attempt to write a read only object.
    pub const READ_ONLY: u32 = 0x0601_0002;
    /// Object does not exist in the object dictionary.
    pub const NO_OBJECT: u32 = 0x0602_0000;
    /// Object cannot be mapped to the PDO.
    pub const NOT_MAPPABLE: u32 = 0x0604_0041;
    /// The number and length of the objects to be mapped would exceed the PDO length.
    pub const PDO_TOO_LONG: u32 = 0x0604_0042;
    /// Data type does not match, length of service parameter does not match.
    pub const WRONG_LENGTH: u32 = 0x0607_0010;
    /// Sub-index does not exist.
    pub const NO_SUBINDEX: u32 = 0x0609_0011;
    /// Invalid value for parameter (download only).
    pub const BAD_VALUE: u32 = 0x0609_0030;
    /// Data cannot be transferred or stored because of the present device state.
    pub const DEVICE_STATE: u32 = 0x0800_0022;
}

/// Mapping entries one mapping object holds.
const MAX_ENTRIES: u8 = 8;
/// Largest PDO [bits].
const MAX_PDO_BITS: u32 = 256;
/// Modes of operation the emulated drive supports: CSP, CSV, CST.
const MODES: [i8; 3] = [8, 9, 10];
/// 0x1000 device type: CiA 402 profile (0x0192) of a servo drive (type 0x02 in bits 16..23,
/// ETG.6010).
pub const DEVICE_TYPE: u32 = 0x0002_0192;
/// 0x1008 in a factory drive. Longer than one 128-byte mailbox holds, as real drives' names
/// with a firmware version can be, so that reading it takes a segmented upload.
pub const DEVICE_NAME: &str = "Dual-V emulated CiA 402 servo drive (CSP/CSV/CST, PDO mappings \
0x1600-0x1603 and 0x1A00-0x1A03), test-only SubDevice of the dualv-runtime bus emulator, issue 14";
/// Objects that exist but refuse downloads.
const READ_ONLY_OBJECTS: [u16; 5] = [0x1000, 0x1008, 0x1018, 0x1C00, 0x6061];
/// The objects of one value at sub-index 0.
const VARIABLES: [u16; 7] = [0x1000, 0x1008, 0x6060, 0x6061, 0x6072, 0x6073, 0x6076];

/// What SDO access an existing entry allows (CiA 301 access types).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Uploads only.
    ReadOnly,
    /// Uploads and downloads.
    ReadWrite,
}

/// The objects that may be mapped, with their size [bits] and direction.
const MAPPABLE: [(u16, u8, Direction); 9] = [
    (0x6040, 16, Direction::Rx),
    (0x6060, 8, Direction::Rx),
    (0x6071, 16, Direction::Rx),
    (0x6041, 16, Direction::Tx),
    (0x6064, 32, Direction::Tx),
    (0x606C, 32, Direction::Tx),
    (0x6077, 16, Direction::Tx),
    (0x603F, 16, Direction::Tx),
    (0x60FD, 32, Direction::Tx),
];

/// One emulated drive's dictionary.
#[derive(Clone, Debug)]
pub struct Dictionary {
    /// 0x1018.
    pub identity: Identity,
    /// 0x1600..=0x1603 and 0x1A00..=0x1A03.
    mappings: BTreeMap<u16, List>,
    /// 0x1C12, 0x1C13: the assigned mapping objects.
    assignments: BTreeMap<u16, List>,
    /// 0x6060.
    pub mode: i8,
    /// 0x6072 [per mille].
    pub max_torque: u16,
    /// 0x6073 [per mille of the rated current].
    pub max_current: u16,
    /// 0x6076 motor rated torque [mN m].
    pub rated_torque: u32,
    /// 0x1018:03 revision number.
    pub revision: u32,
    /// 0x1018:04 serial number.
    pub serial: u32,
    /// 0x1008 manufacturer device name (VISIBLE_STRING, no terminator on the wire).
    pub device_name: String,
}

fn direction_of_mapping(index: u16) -> Option<Direction> {
    match index {
        0x1600..=0x1603 => Some(Direction::Rx),
        0x1A00..=0x1A03 => Some(Direction::Tx),
        _ => None,
    }
}

fn width(value: SdoValue) -> u8 {
    match value {
        SdoValue::U8(_) => 8,
        SdoValue::U16(_) => 16,
        SdoValue::U32(_) => 32,
    }
}

fn raw(value: SdoValue) -> u32 {
    match value {
        SdoValue::U8(v) => v.into(),
        SdoValue::U16(v) => v.into(),
        SdoValue::U32(v) => v,
    }
}

/// A list object (a mapping or an assignment): sub-index 0 is the count, entries
/// 1..=MAX_ENTRIES are written only while the count is 0.
#[derive(Clone, Copy, Debug, Default)]
struct List {
    count: u8,
    entries: [u32; MAX_ENTRIES as usize],
}

impl List {
    /// A list holding `entries`.
    fn of(entries: &[u32]) -> List {
        let mut list = List::default();
        list.entries[..entries.len()].copy_from_slice(entries);
        list.count = entries.len() as u8;
        list
    }

    fn live(&self) -> &[u32] {
        &self.entries[..usize::from(self.count)]
    }

    /// Sub-index 0 as UNSIGNED8, an entry (also one beyond the count: it keeps its value)
    /// as `bytes` little-endian bytes.
    fn read(&self, sub: u8, bytes: usize) -> Result<Vec<u8>, u32> {
        match sub {
            0 => Ok(vec![self.count]),
            1..=MAX_ENTRIES => {
                Ok(self.entries[usize::from(sub) - 1].to_le_bytes()[..bytes].to_vec())
            }
            _ => Err(abort::NO_SUBINDEX),
        }
    }

    /// `valid` checks one entry when written, `check` the whole list when the count is set.
    fn write(
        &mut self,
        sub: u8,
        value: u32,
        valid: impl Fn(u32) -> bool,
        check: impl Fn(&[u32]) -> Result<(), u32>,
    ) -> Result<(), u32> {
        if sub > MAX_ENTRIES {
            return Err(abort::NO_SUBINDEX);
        }
        if sub == 0 {
            if value > u32::from(MAX_ENTRIES) {
                return Err(abort::BAD_VALUE);
            }
            check(&self.entries[..value as usize])?;
            self.count = value as u8;
            return Ok(());
        }
        if self.count != 0 {
            return Err(abort::DEVICE_STATE);
        }
        if !valid(value) {
            return Err(abort::BAD_VALUE);
        }
        self.entries[usize::from(sub) - 1] = value;
        Ok(())
    }
}

impl Dictionary {
    /// A drive in its factory state, mode 0, with the default PDO assignment as real
    /// drives ship: 0x1C12:01 = 0x1600 and 0x1C13:01 = 0x1A00, holding the default mapping
    /// (the runtime's, as the SII's PDO categories describe it), so a MainDevice that only
    /// reads the assignment reaches OP; the other mapping objects are empty.
    pub fn new(identity: Identity) -> Dictionary {
        let mut mappings = BTreeMap::new();
        for index in (0x1600..=0x1603).chain(0x1A00..=0x1A03) {
            mappings.insert(index, List::default());
        }
        let mut assignments = BTreeMap::new();
        for (assignment, mapping, direction) in [
            (0x1C12, 0x1600, Direction::Rx),
            (0x1C13, 0x1A00, Direction::Tx),
        ] {
            let entries: Vec<u32> = default_mapping(direction)
                .iter()
                .map(|o| o.mapping_value())
                .collect();
            mappings.insert(mapping, List::of(&entries));
            assignments.insert(assignment, List::of(&[u32::from(mapping)]));
        }
        Dictionary {
            identity,
            mappings,
            assignments,
            mode: 0,
            max_torque: 3000,
            max_current: 3000,
            // The Dual-V's motors: rated_torque = 127 N m in runtime/config/dual-v.toml.
            rated_torque: 127_000,
            revision: 1,
            serial: 0,
            device_name: DEVICE_NAME.to_string(),
        }
    }

    /// A described drive in its factory state: 0x1018 as its SII says (identity, revision,
    /// serial), so that the MainDevice reads the same by SDO as from the EEPROM.
    pub fn of(drive: &DriveDescription) -> Dictionary {
        Dictionary {
            revision: drive.revision,
            serial: drive.serial,
            ..Dictionary::new(drive.identity)
        }
    }

    /// This dictionary with no PDO assigned and no mapping object holding entries (every
    /// count 0), as the start-up plan's first downloads leave a drive: for tests that write
    /// the assignment or mapping by hand from an empty one.
    pub fn without_pdo_assignment(mut self) -> Dictionary {
        for list in self
            .assignments
            .values_mut()
            .chain(self.mappings.values_mut())
        {
            list.count = 0;
        }
        self
    }

    /// One SDO upload: the entry's value as it goes on the wire (little-endian, the size of
    /// its data type), or the abort code of a missing object or sub-index.
    pub fn upload(&self, index: u16, sub: u8) -> Result<Vec<u8>, u32> {
        let id = &self.identity;
        let four = |v: u32| v.to_le_bytes().to_vec();
        match (index, sub) {
            (0x1000, 0) => Ok(four(DEVICE_TYPE)),
            (0x1008, 0) => Ok(self.device_name.as_bytes().to_vec()),
            (0x1018, 0) | (0x1C00, 0) => Ok(vec![4]),
            (0x1018, 1..=4) => {
                let values = [id.vendor_id, id.product_code, self.revision, self.serial];
                Ok(four(values[usize::from(sub) - 1]))
            }
            // Sync manager communication types: SM0 mailbox out (1), SM1 mailbox in (2),
            // SM2 outputs (3), SM3 inputs (4): the type equals the sub-index.
            (0x1C00, 1..=4) => Ok(vec![sub]),
            (0x1600..=0x1603 | 0x1A00..=0x1A03, _) => self.mappings[&index].read(sub, 4),
            (0x1C12 | 0x1C13, _) => self.assignments[&index].read(sub, 2),
            (0x6060 | 0x6061, 0) => Ok(vec![self.mode as u8]),
            (0x6072, 0) => Ok(self.max_torque.to_le_bytes().to_vec()),
            (0x6073, 0) => Ok(self.max_current.to_le_bytes().to_vec()),
            (0x6076, 0) => Ok(four(self.rated_torque)),
            (0x1018 | 0x1C00, _) => Err(abort::NO_SUBINDEX),
            _ if VARIABLES.contains(&index) => Err(abort::NO_SUBINDEX),
            _ => Err(abort::NO_OBJECT),
        }
    }

    /// The access an entry allows; the abort code of a missing object or sub-index.
    pub fn access(&self, index: u16, sub: u8) -> Result<Access, u32> {
        self.upload(index, sub)?;
        Ok(if READ_ONLY_OBJECTS.contains(&index) {
            Access::ReadOnly
        } else {
            Access::ReadWrite
        })
    }

    /// One SDO download as the bytes came in a mailbox: their count gives the data type
    /// (1, 2 or 4 bytes: every writable entry of this drive is one of them).
    pub fn download_bytes(&mut self, index: u16, sub: u8, data: &[u8]) -> Result<(), u32> {
        if self.access(index, sub)? == Access::ReadOnly {
            return Err(abort::READ_ONLY);
        }
        let value = match *data {
            [b] => SdoValue::U8(b),
            [b0, b1] => SdoValue::U16(u16::from_le_bytes([b0, b1])),
            [b0, b1, b2, b3] => SdoValue::U32(u32::from_le_bytes([b0, b1, b2, b3])),
            _ => return Err(abort::WRONG_LENGTH),
        };
        self.download(&SdoWrite {
            index,
            subindex: sub,
            value,
        })
    }

    /// One SDO download; an abort code when the drive refuses it.
    pub fn download(&mut self, write: &SdoWrite) -> Result<(), u32> {
        let (index, sub, value) = (write.index, write.subindex, write.value);
        match index {
            _ if READ_ONLY_OBJECTS.contains(&index) => Err(abort::READ_ONLY),
            0x1600..=0x1603 | 0x1A00..=0x1A03 => self.write_mapping(index, sub, value),
            0x1C12 | 0x1C13 => self.write_assignment(index, sub, value),
            _ if VARIABLES.contains(&index) && sub != 0 => Err(abort::NO_SUBINDEX),
            0x6060 => self.write_mode(value),
            0x6072 | 0x6073 if width(value) != 16 => Err(abort::WRONG_LENGTH),
            0x6076 if width(value) != 32 => Err(abort::WRONG_LENGTH),
            0x6076 => {
                self.rated_torque = raw(value);
                Ok(())
            }
            0x6072 => {
                self.max_torque = raw(value) as u16;
                Ok(())
            }
            0x6073 => {
                self.max_current = raw(value) as u16;
                Ok(())
            }
            _ => Err(abort::NO_OBJECT),
        }
    }

    fn write_mode(&mut self, value: SdoValue) -> Result<(), u32> {
        let mode = raw(value) as u8 as i8;
        if width(value) != 8 {
            Err(abort::WRONG_LENGTH)
        } else if MODES.contains(&mode) {
            self.mode = mode;
            Ok(())
        } else {
            Err(abort::BAD_VALUE)
        }
    }

    fn write_mapping(&mut self, index: u16, sub: u8, value: SdoValue) -> Result<(), u32> {
        if width(value) != if sub == 0 { 8 } else { 32 } {
            return Err(abort::WRONG_LENGTH);
        }
        let assigned = self
            .assignments
            .values()
            .any(|a| a.live().contains(&u32::from(index)));
        if assigned {
            // An assigned mapping may not change: the assignment must be cleared first.
            return Err(abort::DEVICE_STATE);
        }
        let direction = direction_of_mapping(index).expect("a mapping object");
        let list = self.mappings.get_mut(&index).expect("a mapping object");
        list.write(
            sub,
            raw(value),
            |_| true,
            |entries| check_mappable(entries, direction),
        )
    }

    fn write_assignment(&mut self, index: u16, sub: u8, value: SdoValue) -> Result<(), u32> {
        if width(value) != if sub == 0 { 8 } else { 16 } {
            return Err(abort::WRONG_LENGTH);
        }
        let direction = if index == 0x1C12 {
            Direction::Rx
        } else {
            Direction::Tx
        };
        let mappings = &self.mappings;
        let list = self.assignments.get_mut(&index).expect("an assignment");
        let valid = |v: u32| direction_of_mapping(v as u16) == Some(direction);
        list.write(sub, raw(value), valid, |objects| {
            let bits: u32 = objects
                .iter()
                .flat_map(|&o| mappings[&(o as u16)].live())
                .map(|e| e & 0xFF)
                .sum();
            if bits > MAX_PDO_BITS {
                Err(abort::PDO_TOO_LONG)
            } else {
                Ok(())
            }
        })
    }

    /// The effective mapping of one direction: the assigned objects' entries in order.
    pub fn mapping(&self, direction: Direction) -> Vec<MappedObject> {
        let assign = match direction {
            Direction::Rx => 0x1C12,
            Direction::Tx => 0x1C13,
        };
        self.assignments[&assign]
            .live()
            .iter()
            .flat_map(|&o| self.mappings[&(o as u16)].live())
            .map(|&e| MappedObject {
                index: (e >> 16) as u16,
                subindex: (e >> 8) as u8,
                bits: e as u8,
            })
            .collect()
    }
}

/// Every entry of a mapping is a mappable object of its direction and size, or a gap
/// (index 0); the whole fits the PDO.
fn check_mappable(entries: &[u32], direction: Direction) -> Result<(), u32> {
    let mut bits = 0u32;
    for &e in entries {
        let (index, sub, size) = ((e >> 16) as u16, (e >> 8) as u8, e as u8);
        let known = MAPPABLE
            .iter()
            .any(|&(i, s, d)| i == index && s == size && d == direction && sub == 0);
        if !(known || (index == 0 && size > 0)) {
            return Err(abort::NOT_MAPPABLE);
        }
        bits += u32::from(size);
    }
    if bits > MAX_PDO_BITS {
        return Err(abort::PDO_TOO_LONG);
    }
    Ok(())
}
