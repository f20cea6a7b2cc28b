//! The SII EEPROM image of an emulated SubDevice, generated from its description in the
//! layout of ETG.2010: the word-addressed header (PDI control, station alias, checksum,
//! identity, mailbox offsets and sizes, mailbox protocols, EEPROM size, version), then
//! the categories from word 0x0040 (strings, general, FMMU, sync managers, TxPDO, RxPDO),
//! ended by 0xFFFF.

use dualv_runtime::ethercat::{DataType, Direction, MappedObject, ProcessObject};

use super::description::DriveDescription;

/// Size of the emulated EEPROM [bytes] (16 kbit).
pub const SII_BYTES: usize = 2048;

/// Word addresses of the header (ETG.2010 Table 2).
pub mod word {
    /// PDI control.
    pub const PDI_CONTROL: usize = 0x0000;
    /// Configured station alias.
    pub const STATION_ALIAS: usize = 0x0004;
    /// CRC-8 of words 0..=6 in the low byte.
    pub const CHECKSUM: usize = 0x0007;
    /// Vendor ID (2 words).
    pub const VENDOR_ID: usize = 0x0008;
    /// Product code (2 words).
    pub const PRODUCT_CODE: usize = 0x000A;
    /// Revision number (2 words).
    pub const REVISION: usize = 0x000C;
    /// Serial number (2 words).
    pub const SERIAL: usize = 0x000E;
    /// Standard receive mailbox offset (the SubDevice receives: SM0).
    pub const RECEIVE_MAILBOX_OFFSET: usize = 0x0018;
    /// Standard receive mailbox size.
    pub const RECEIVE_MAILBOX_SIZE: usize = 0x0019;
    /// Standard send mailbox offset (SM1).
    pub const SEND_MAILBOX_OFFSET: usize = 0x001A;
    /// Standard send mailbox size.
    pub const SEND_MAILBOX_SIZE: usize = 0x001B;
    /// Supported mailbox protocols.
    pub const MAILBOX_PROTOCOLS: usize = 0x001C;
    /// EEPROM size [kbit] - 1.
    pub const SIZE: usize = 0x003E;
    /// Version.
    pub const VERSION: usize = 0x003F;
    /// The first category.
    pub const FIRST_CATEGORY: usize = 0x0040;
}

/// Category types (ETG.2010 Table 3).
pub mod category {
    /// Strings.
    pub const STRINGS: u16 = 10;
    /// General.
    pub const GENERAL: u16 = 30;
    /// FMMU usage.
    pub const FMMU: u16 = 40;
    /// Sync managers.
    pub const SYNC_MANAGER: u16 = 41;
    /// TxPDOs (inputs).
    pub const TXPDO: u16 = 50;
    /// RxPDOs (outputs).
    pub const RXPDO: u16 = 51;
    /// End of the category list.
    pub const END: u16 = 0xFFFF;
}

/// Mailbox protocol bit of CoE (word 0x001C).
pub const PROTOCOL_COE: u16 = 0x0004;

/// CoE details of the general category: SDO, PDO assignment, PDO configuration.
const COE_DETAILS: u8 = 0x01 | 0x04 | 0x08;

/// Sync manager control bytes (ETG.1000.4 Table 59): mode in bits 0..=1 (00 buffered,
/// 10 mailbox), direction in bits 2..=3 (00 the MainDevice reads, 01 it writes), PDI
/// interrupt bit 5, watchdog bit 6.
pub mod sm_control {
    /// SM0: mailbox, MainDevice writes, PDI interrupt.
    pub const MAILBOX_OUT: u8 = 0x26;
    /// SM1: mailbox, MainDevice reads, PDI interrupt.
    pub const MAILBOX_IN: u8 = 0x22;
    /// SM2: buffered, MainDevice writes, PDI interrupt, watchdog.
    pub const OUTPUTS: u8 = 0x64;
    /// SM3: buffered, MainDevice reads, PDI interrupt.
    pub const INPUTS: u8 = 0x20;
}

/// CRC-8 of ETG.2010 over the header words 0..=6: polynomial 0x07, initial value 0xFF.
const SII_CRC: crc::Crc<u8> = crc::Crc::<u8>::new(&crc::Algorithm {
    width: 8,
    poly: 0x07,
    init: 0xFF,
    refin: false,
    refout: false,
    xorout: 0x00,
    check: 0x80,
    residue: 0x00,
});

/// The EEPROM image of `drive`, [`SII_BYTES`] long (unused bytes 0xFF, as erased).
pub fn image(drive: &DriveDescription) -> Vec<u8> {
    let mut header = [0u16; word::FIRST_CATEGORY];
    header[word::PDI_CONTROL] = 0x0005; // SPI slave, an ordinary drive's PDI.
    let id = drive.identity;
    for (at, value) in [
        (word::VENDOR_ID, id.vendor_id),
        (word::PRODUCT_CODE, id.product_code),
        (word::REVISION, drive.revision),
        (word::SERIAL, drive.serial),
    ] {
        header[at] = value as u16;
        header[at + 1] = (value >> 16) as u16;
    }
    header[word::RECEIVE_MAILBOX_OFFSET] = drive.mailbox_out.start;
    header[word::RECEIVE_MAILBOX_SIZE] = drive.mailbox_out.size;
    header[word::SEND_MAILBOX_OFFSET] = drive.mailbox_in.start;
    header[word::SEND_MAILBOX_SIZE] = drive.mailbox_in.size;
    header[word::MAILBOX_PROTOCOLS] = if drive.coe { PROTOCOL_COE } else { 0 };
    header[word::SIZE] = (SII_BYTES * 8 / 1024 - 1) as u16;
    header[word::VERSION] = 1;
    let mut bytes: Vec<u8> = header.iter().flat_map(|w| w.to_le_bytes()).collect();
    bytes[word::CHECKSUM * 2] = SII_CRC.checksum(&bytes[..word::CHECKSUM * 2]);
    for (kind, data) in categories(drive) {
        push_category(&mut bytes, kind, &data);
    }
    bytes.extend(category::END.to_le_bytes());
    assert!(
        bytes.len() <= SII_BYTES,
        "SII image of {} too long",
        drive.name
    );
    bytes.resize(SII_BYTES, 0xFF);
    bytes
}

fn categories(drive: &DriveDescription) -> [(u16, Vec<u8>); 6] {
    [
        (category::STRINGS, strings(&[&drive.name])),
        (category::GENERAL, general(drive)),
        // FMMU0 outputs, FMMU1 inputs, FMMU2 sync manager status, FMMU3 unused.
        (category::FMMU, vec![0x01, 0x02, 0x03, 0xFF]),
        (category::SYNC_MANAGER, sync_managers(drive)),
        (
            category::TXPDO,
            pdo(0x1A00, 3, drive.mapping(Direction::Tx)),
        ),
        (
            category::RXPDO,
            pdo(0x1600, 2, drive.mapping(Direction::Rx)),
        ),
    ]
}

/// A category: type, length [words], data padded to a whole word.
fn push_category(bytes: &mut Vec<u8>, kind: u16, data: &[u8]) {
    let words = data.len().div_ceil(2);
    bytes.extend(kind.to_le_bytes());
    bytes.extend((words as u16).to_le_bytes());
    bytes.extend(data);
    bytes.resize(bytes.len() + words * 2 - data.len(), 0);
}

/// Strings category: count, then each string's length and bytes; string 1 is the first.
fn strings(texts: &[&str]) -> Vec<u8> {
    let mut data = vec![texts.len() as u8];
    for text in texts {
        data.push(text.len() as u8);
        data.extend(text.as_bytes());
    }
    data
}

/// General category (ETG.2010 Table 5), 32 bytes: the name is string 1.
fn general(drive: &DriveDescription) -> Vec<u8> {
    let mut data = vec![0u8; 32];
    data[2] = 1; // order index
    data[3] = 1; // name index
    data[5] = if drive.coe { COE_DETAILS } else { 0 };
    data[16..18].copy_from_slice(&0x0011u16.to_le_bytes()); // ports 0 and 1: MII
    data
}

/// Sync manager category: per SM start, length, control, status, enable, type (1 mailbox
/// out, 2 mailbox in, 3 outputs, 4 inputs).
fn sync_managers(drive: &DriveDescription) -> Vec<u8> {
    let rows = [
        (
            drive.mailbox_out.start,
            drive.mailbox_out.size,
            sm_control::MAILBOX_OUT,
            1,
        ),
        (
            drive.mailbox_in.start,
            drive.mailbox_in.size,
            sm_control::MAILBOX_IN,
            2,
        ),
        (
            drive.outputs_start,
            drive.pdo_bytes(Direction::Rx),
            sm_control::OUTPUTS,
            3,
        ),
        (
            drive.inputs_start,
            drive.pdo_bytes(Direction::Tx),
            sm_control::INPUTS,
            4,
        ),
    ];
    let mut data = Vec::new();
    for (start, size, control, kind) in rows {
        data.extend(start.to_le_bytes());
        data.extend(size.to_le_bytes());
        data.extend([control, 0, 0x01, kind]);
    }
    data
}

/// One PDO: index, entry count, sync manager, DC sync, name, flags, then per entry index,
/// sub-index, name, data type, bit length, flags.
fn pdo(index: u16, sync_manager: u8, entries: &[MappedObject]) -> Vec<u8> {
    let mut data = index.to_le_bytes().to_vec();
    data.extend([entries.len() as u8, sync_manager, 0, 0, 0, 0]);
    for entry in entries {
        data.extend(entry.index.to_le_bytes());
        data.extend([entry.subindex, 0, data_type_code(entry), entry.bits, 0, 0]);
    }
    data
}

/// The data type's code in the object dictionary (ETG.1000.6 Table 64); 0 for a gap.
fn data_type_code(entry: &MappedObject) -> u8 {
    match ProcessObject::from_index(entry.index).map(ProcessObject::data_type) {
        Some(DataType::I8) => 0x02,
        Some(DataType::I16) => 0x03,
        Some(DataType::I32) => 0x04,
        Some(DataType::U16) => 0x06,
        None => 0x00,
    }
}
