//! Sync manager channels (ETG.1000.4, 6.7) as the MainDevice writes them at 0x0800 + 8n:
//! start, length, control (mode and direction), activation; what role a channel has, and
//! whether SM0..=SM3 are configured as the SubDevice's description needs.

use dualv_runtime::ethercat::Direction;

use super::super::description::{Area, DriveDescription};
use super::al::AlStatusCode;

/// SM0's registers.
pub const SM_BASE: usize = 0x0800;
/// Bytes per channel.
pub const SM_SIZE: usize = 8;
/// Channels the ESC has.
pub const SM_COUNT: usize = 8;
/// Offset of the status byte in a channel (ESC-owned: read-only to the MainDevice).
pub const STATUS: usize = 5;
/// Offset of the PDI control byte (ESC-owned).
pub const PDI_CONTROL: usize = 7;
/// Status bit: the mailbox is full.
pub const MAILBOX_FULL: u8 = 0x08;

/// What a channel does, from its control byte.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Mailbox the MainDevice writes (SM0).
    MailboxOut,
    /// Mailbox the MainDevice reads (SM1).
    MailboxIn,
    /// Buffered, the MainDevice writes (outputs, SM2).
    Outputs,
    /// Buffered, the MainDevice reads (inputs, SM3).
    Inputs,
}

/// One channel's configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SyncManager {
    /// Physical start address.
    pub start: usize,
    /// Length [bytes].
    pub len: usize,
    /// Control byte: mode bits 0..=1, direction bits 2..=3.
    pub control: u8,
    /// Activation bit 0.
    pub enabled: bool,
}

impl SyncManager {
    /// Channel `n` from the register file.
    pub fn read(registers: &[u8], n: usize) -> SyncManager {
        let r = &registers[SM_BASE + SM_SIZE * n..][..SM_SIZE];
        SyncManager {
            start: usize::from(u16::from_le_bytes([r[0], r[1]])),
            len: usize::from(u16::from_le_bytes([r[2], r[3]])),
            control: r[4],
            enabled: r[6] & 0x01 != 0,
        }
    }

    /// The role its mode and direction give it; `None` for a reserved code.
    pub fn role(self) -> Option<Role> {
        let mailbox = match self.control & 0x03 {
            0b00 => false,
            0b10 => true,
            _ => return None,
        };
        let master_writes = match (self.control >> 2) & 0x03 {
            0b00 => false,
            0b01 => true,
            _ => return None,
        };
        Some(match (mailbox, master_writes) {
            (true, true) => Role::MailboxOut,
            (true, false) => Role::MailboxIn,
            (false, true) => Role::Outputs,
            (false, false) => Role::Inputs,
        })
    }

    /// Whether `[offset, offset + len)` touches the channel's area.
    pub fn overlaps(self, offset: usize, len: usize) -> bool {
        self.len > 0 && offset < self.start + self.len && self.start < offset + len
    }

    /// Whether an access of `[offset, offset + len)` includes the area's last byte, which
    /// completes a mailbox or a buffer.
    pub fn completes(self, offset: usize, len: usize) -> bool {
        let last = self.start + self.len - 1;
        offset <= last && last < offset + len
    }

    fn matches(self, area: Area, role: Role) -> bool {
        self.enabled
            && self.start == usize::from(area.start)
            && self.len == usize::from(area.size)
            && self.role() == Some(role)
    }
}

/// SM0 and SM1 as the SII's mailbox offsets and sizes say.
pub fn check_mailbox(registers: &[u8], drive: &DriveDescription) -> Result<(), AlStatusCode> {
    let out = SyncManager::read(registers, 0).matches(drive.mailbox_out, Role::MailboxOut);
    let inp = SyncManager::read(registers, 1).matches(drive.mailbox_in, Role::MailboxIn);
    if out && inp {
        Ok(())
    } else {
        Err(AlStatusCode::InvalidMailboxConfiguration)
    }
}

/// SM2 and SM3 at the description's addresses with the PDOs' sizes [bytes] (a PDO of 0
/// bytes needs no channel).
pub fn check_process_data(
    registers: &[u8],
    drive: &DriveDescription,
    sizes: [u16; 2],
) -> Result<(), AlStatusCode> {
    let rows = [
        (2, Direction::Rx, drive.outputs_start, Role::Outputs),
        (3, Direction::Tx, drive.inputs_start, Role::Inputs),
    ];
    for ((n, direction, start, role), size) in rows.into_iter().zip(sizes) {
        let area = Area { start, size };
        if size > 0 && !SyncManager::read(registers, n).matches(area, role) {
            return Err(match direction {
                Direction::Rx => AlStatusCode::InvalidOutputConfiguration,
                Direction::Tx => AlStatusCode::InvalidInputConfiguration,
            });
        }
    }
    Ok(())
}
