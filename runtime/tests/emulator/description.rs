//! What an emulated SubDevice is, as its vendor's ESI file would say: identity, name,
//! where its mailboxes and process data sit in the ESC's memory, which mailbox protocols
//! and clocks it has, and its default PDO mapping. The SII EEPROM image (`sii.rs`) and the
//! ESC's checks of the MainDevice's sync manager configuration (`esc/`) both read it.

use dualv_runtime::ethercat::objects::default_mapping;
use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::{Direction, MappedObject};

/// One area of the ESC's process memory that a sync manager covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Area {
    /// Physical start address (0x1000 and up).
    pub start: u16,
    /// Size [bytes].
    pub size: u16,
}

/// An emulated SubDevice's description.
#[derive(Clone, Debug)]
pub struct DriveDescription {
    /// Vendor ID and product code (SII words 0x0008, 0x000A; object 0x1018).
    pub identity: Identity,
    /// Revision number (SII word 0x000C).
    pub revision: u32,
    /// Serial number (SII word 0x000E).
    pub serial: u32,
    /// Device name (general category's name string).
    pub name: String,
    /// The mailbox the MainDevice writes (SM0). Every drive has one (CiA 402 over CoE);
    /// without `coe` it is there but carries no protocol ethercrab uses.
    pub mailbox_out: Area,
    /// The mailbox the MainDevice reads (SM1).
    pub mailbox_in: Area,
    /// CoE in the mailbox (SII word 0x001C bit 2): ethercrab then reads the PDO assignment
    /// by SDO; without it, from the SII's PDO categories.
    pub coe: bool,
    /// Distributed clocks (64 bit) in the ESC.
    pub dc: bool,
    /// Where the RxPDO (SM2, outputs) starts in the ESC's memory.
    pub outputs_start: u16,
    /// Where the TxPDO (SM3, inputs) starts.
    pub inputs_start: u16,
    /// RxPDO 0x1600's default entries.
    pub rx_mapping: Vec<MappedObject>,
    /// TxPDO 0x1A00's default entries.
    pub tx_mapping: Vec<MappedObject>,
}

impl DriveDescription {
    /// A CiA 402 servo drive with the runtime's default mapping, 128-byte mailboxes at
    /// 0x1000 / 0x1080, process data at 0x1100 / 0x1180, CoE and DC.
    pub fn cia402(identity: Identity, name: &str) -> DriveDescription {
        DriveDescription {
            identity,
            revision: 0x0001_0000,
            serial: 0,
            name: name.to_owned(),
            mailbox_out: Area {
                start: 0x1000,
                size: 128,
            },
            mailbox_in: Area {
                start: 0x1080,
                size: 128,
            },
            coe: true,
            dc: true,
            outputs_start: 0x1100,
            inputs_start: 0x1180,
            rx_mapping: default_mapping(Direction::Rx),
            tx_mapping: default_mapping(Direction::Tx),
        }
    }

    /// The default mapping of one direction.
    pub fn mapping(&self, direction: Direction) -> &[MappedObject] {
        match direction {
            Direction::Rx => &self.rx_mapping,
            Direction::Tx => &self.tx_mapping,
        }
    }

    /// Size of one direction's default PDO [bytes], rounded up.
    pub fn pdo_bytes(&self, direction: Direction) -> u16 {
        let bits: u16 = self
            .mapping(direction)
            .iter()
            .map(|e| u16::from(e.bits))
            .sum();
        bits.div_ceil(8)
    }
}
