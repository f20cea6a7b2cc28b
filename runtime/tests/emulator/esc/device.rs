//! One emulated ESC: its memory (registers 0x0000..0x0FFF and process memory), what the
//! MainDevice may read and write there and what such accesses set off: AL control requests,
//! SII commands, DC latches and time control, mailboxes handed to the SubDevice's
//! `MailboxHandler` and its replies, outputs taken over and inputs presented through the
//! process data sync managers, logical accesses through the FMMUs.

use std::collections::VecDeque;

use dualv_runtime::ethercat::Direction;

use super::super::description::DriveDescription;
use super::super::mailbox::{MailboxHandler, MAILBOX_HEADER};
use super::super::sii;
use super::al::{AlState, AlStatus, AlStatusCode, Configured};
use super::dc::{self, Clock, Passage, Sync0};
use super::fmmu::{Fmmu, FMMU_COUNT};
use super::sii_interface;
use super::sync_manager::{self, Role, SyncManager, MAILBOX_FULL, SM_BASE, SM_COUNT, SM_SIZE};

/// Size of the register space [bytes].
pub const REGISTERS: usize = 0x1000;
/// Size of the whole memory: registers and 8 KiB of process memory [bytes].
pub const MEMORY: usize = 0x3000;
/// Configured station address register.
pub const STATION_ADDRESS: usize = 0x0010;
/// ESC features supported (u16): bit 2 DC, bit 3 64-bit DC.
const SUPPORT_FLAGS: usize = 0x0008;
/// DL status (u16).
pub const DL_STATUS: usize = 0x0110;
/// AL control (u16).
pub const AL_CONTROL: usize = 0x0120;
/// AL status (u16).
pub const AL_STATUS: usize = 0x0130;
/// AL status code (u16).
pub const AL_STATUS_CODE: usize = 0x0134;

/// What a datagram does with the memory it addresses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// Read into the datagram.
    Read,
    /// Write from the datagram.
    Write,
    /// Read the old contents into the datagram, write the datagram's.
    ReadWrite,
}

/// What an access reaches: refused (outside the memory, DC registers of an ESC without
/// DC, a channel the application has not activated), plain memory, or a sync manager
/// channel (number, configuration, role).
enum Target {
    Refused,
    Plain,
    Channel(usize, SyncManager, Role),
}

/// The SubDevice behind an ESC.
struct Drive {
    description: DriveDescription,
    handler: Box<dyn MailboxHandler + Send>,
}

/// One emulated ESC.
pub struct Esc {
    /// The memory 0x0000..MEMORY.
    pub registers: Vec<u8>,
    /// The SII EEPROM (erased for an ESC without a drive).
    pub sii: Vec<u8>,
    drive: Option<Drive>,
    al: AlStatus,
    clock: Clock,
    /// RxPDO and TxPDO sizes the drive's mapping has [bytes]: SM2/SM3 must match them.
    pdo_sizes: [u16; 2],
    replies: VecDeque<Vec<u8>>,
    outputs: Vec<u8>,
    output_writes: u64,
}

/// The ESC's configuration as the AL state machine asks about it.
struct Checks<'a> {
    registers: &'a [u8],
    drive: Option<&'a DriveDescription>,
    pdo_sizes: [u16; 2],
}

impl Configured for Checks<'_> {
    fn mailbox(&self) -> Result<(), AlStatusCode> {
        self.drive
            .map_or(Ok(()), |d| sync_manager::check_mailbox(self.registers, d))
    }

    fn process_data(&self) -> Result<(), AlStatusCode> {
        self.drive.map_or(Ok(()), |d| {
            sync_manager::check_process_data(self.registers, d, self.pdo_sizes)
        })
    }
}

/// Bytes the MainDevice cannot write: ESC information, DL status, AL status and code,
/// sync manager status and PDI control, DC receive and system times (a write to those
/// latches or controls instead).
fn read_only(address: usize) -> bool {
    let sm_registers = SM_BASE..SM_BASE + SM_SIZE * SM_COUNT;
    matches!(address, 0x0000..=0x000F | 0x0110..=0x0111 | 0x0130..=0x0135 | 0x0900..=0x091F)
        || (sm_registers.contains(&address)
            && matches!(
                (address - SM_BASE) % SM_SIZE,
                sync_manager::STATUS | sync_manager::PDI_CONTROL
            ))
}

fn overlaps(offset: usize, len: usize, register: usize, size: usize) -> bool {
    offset < register + size && register < offset + len
}

impl Esc {
    /// An ESC after power-on without a drive behind it: type 0x11 (ET1100-like), 8 FMMUs,
    /// 8 sync managers, no DC, station address 0, INIT, erased EEPROM.
    pub fn new() -> Esc {
        let mut registers = vec![0; MEMORY];
        registers[0x0000] = 0x11;
        registers[0x0004] = FMMU_COUNT as u8;
        registers[0x0005] = SM_COUNT as u8;
        registers[0x0006] = 8; // process memory [KiB]
        registers[0x0007] = 0x0F; // ports 0 and 1: MII
        sii_interface::power_on(&mut registers);
        let mut esc = Esc {
            registers,
            sii: vec![0xFF; sii::SII_BYTES],
            drive: None,
            al: AlStatus::new(),
            clock: Clock { local_at_zero: 0 },
            pdo_sizes: [0, 0],
            replies: VecDeque::new(),
            outputs: Vec::new(),
            output_writes: 0,
        };
        esc.show_al_status();
        esc
    }

    /// An ESC with `description`'s drive behind it, its mailboxes answered by `handler`;
    /// its local clock started `local_at_zero` ns before the bus clock.
    pub fn drive(
        description: DriveDescription,
        handler: Box<dyn MailboxHandler + Send>,
        local_at_zero: u64,
    ) -> Esc {
        let mut esc = Esc::new();
        esc.sii = sii::image(&description);
        if description.dc {
            esc.registers[SUPPORT_FLAGS] = 0x0C;
        }
        esc.pdo_sizes = [
            description.pdo_bytes(Direction::Rx),
            description.pdo_bytes(Direction::Tx),
        ];
        esc.clock = Clock { local_at_zero };
        esc.drive = Some(Drive {
            description,
            handler,
        });
        esc
    }

    fn has_dc(&self) -> bool {
        self.drive.as_ref().is_some_and(|d| d.description.dc)
    }

    /// Port links as its place in the line gives them (port 1 closed at the end).
    pub fn set_links(&mut self, last: bool) {
        let pdi = u8::from(self.drive.is_some());
        let (low, high) = if last {
            (pdi | 0x10, 0x02 | 0x04 | 0x10 | 0x40)
        } else {
            (pdi | 0x30, 0x02 | 0x08 | 0x10 | 0x40)
        };
        self.registers[DL_STATUS] = low;
        self.registers[DL_STATUS + 1] = high;
    }

    /// The configured station address.
    pub fn station_address(&self) -> u16 {
        u16::from_le_bytes([
            self.registers[STATION_ADDRESS],
            self.registers[STATION_ADDRESS + 1],
        ])
    }

    /// The AL state.
    pub fn al_state(&self) -> AlState {
        self.al.state
    }

    /// The AL status code of a refused request not yet acknowledged.
    pub fn al_error(&self) -> Option<AlStatusCode> {
        self.al.error
    }

    /// The RxPDO bytes last written through SM2 (empty before the first write).
    pub fn outputs(&self) -> &[u8] {
        &self.outputs
    }

    /// How many times the outputs were written whole.
    pub fn output_writes(&self) -> u64 {
        self.output_writes
    }

    /// The TxPDO bytes SM3 presents to the next read; panics when `bytes` is not the
    /// TxPDO's size.
    pub fn set_inputs(&mut self, bytes: &[u8]) {
        let start = self
            .drive
            .as_ref()
            .expect("an ESC with a drive")
            .description
            .inputs_start;
        assert_eq!(
            bytes.len(),
            usize::from(self.pdo_sizes[1]),
            "inputs of {} bytes for a TxPDO of {}",
            bytes.len(),
            self.pdo_sizes[1]
        );
        let start = usize::from(start);
        self.registers[start..start + bytes.len()].copy_from_slice(bytes);
    }

    /// The PDO sizes [bytes] the drive's mapping now has (after PRE-OP SDOs): SM2 and SM3
    /// must have them for SAFE-OP.
    pub fn set_pdo_sizes(&mut self, rx: u16, tx: u16) {
        self.pdo_sizes = [rx, tx];
    }

    /// SYNC0 if activated.
    pub fn sync0(&self) -> Option<Sync0> {
        Clock::sync0(&self.registers)
    }

    /// The system time at bus time `bus`.
    pub fn system_time(&self, bus: u64) -> u64 {
        self.clock.system_time(&self.registers, bus)
    }

    fn show_al_status(&mut self) {
        let status = self.al.register().to_le_bytes();
        self.registers[AL_STATUS..AL_STATUS + 2].copy_from_slice(&status);
        let code = self.al.code().to_le_bytes();
        self.registers[AL_STATUS_CODE..AL_STATUS_CODE + 2].copy_from_slice(&code);
    }

    /// The active sync manager whose area `[offset, offset + len)` touches.
    fn sync_manager_at(&self, offset: usize, len: usize) -> Option<(usize, SyncManager, Role)> {
        (0..SM_COUNT)
            .map(|n| (n, SyncManager::read(&self.registers, n)))
            .find(|(_, sm)| sm.enabled && sm.overlaps(offset, len))
            .and_then(|(n, sm)| sm.role().map(|role| (n, sm, role)))
    }

    /// The application activates the mailbox from PRE-OP, the process data from SAFE-OP.
    fn pdi_active(&self, role: Role) -> bool {
        match role {
            Role::MailboxOut | Role::MailboxIn => self.al.state.at_least(AlState::PreOp),
            Role::Outputs | Role::Inputs => self.al.state.at_least(AlState::SafeOp),
        }
    }

    fn status(&mut self, n: usize) -> &mut u8 {
        &mut self.registers[SM_BASE + SM_SIZE * n + sync_manager::STATUS]
    }

    fn addressable(&self, offset: usize, len: usize) -> bool {
        let dc = dc::DC_REGISTERS;
        offset + len <= MEMORY && (self.has_dc() || !overlaps(offset, len, dc.start, dc.len()))
    }

    /// What an access of `[offset, offset + len)` reaches.
    fn target(&self, offset: usize, len: usize) -> Target {
        if !self.addressable(offset, len) {
            return Target::Refused;
        }
        match self.sync_manager_at(offset, len) {
            None => Target::Plain,
            Some((_, _, role)) if !self.pdi_active(role) => Target::Refused,
            Some((n, sm, role)) => Target::Channel(n, sm, role),
        }
    }

    /// A read of `[offset, offset + data.len())`; whether the ESC took it (a read of an
    /// empty mailbox, of a write channel or of a channel not yet active is refused).
    pub fn read(&mut self, offset: usize, data: &mut [u8], passage: Passage) -> bool {
        let len = data.len();
        match self.target(offset, len) {
            Target::Refused => false,
            Target::Plain => {
                if overlaps(offset, len, dc::SYSTEM_TIME, 8) {
                    self.clock.refresh(&mut self.registers, passage.forward);
                }
                data.copy_from_slice(&self.registers[offset..offset + len]);
                true
            }
            Target::Channel(n, sm, role) => {
                match role {
                    Role::MailboxIn if *self.status(n) & MAILBOX_FULL == 0 => return false,
                    Role::MailboxOut | Role::Outputs => return false,
                    Role::MailboxIn | Role::Inputs => {}
                }
                data.copy_from_slice(&self.registers[offset..offset + len]);
                if role == Role::MailboxIn && sm.completes(offset, len) {
                    *self.status(n) &= !MAILBOX_FULL;
                    self.present_reply();
                }
                true
            }
        }
    }

    /// A write of `data` at `offset`; whether the ESC took it (a write to a full mailbox,
    /// to a read channel or to a channel not yet active is refused).
    pub fn write(&mut self, offset: usize, data: &[u8], passage: Passage) -> bool {
        let len = data.len();
        match self.target(offset, len) {
            Target::Refused => false,
            Target::Plain => {
                for (i, &byte) in data.iter().enumerate() {
                    if !read_only(offset + i) {
                        self.registers[offset + i] = byte;
                    }
                }
                self.after_register_write(offset, data, passage);
                true
            }
            Target::Channel(n, sm, role) => {
                match role {
                    Role::MailboxOut if *self.status(n) & MAILBOX_FULL != 0 => return false,
                    Role::MailboxIn | Role::Inputs => return false,
                    Role::MailboxOut | Role::Outputs => {}
                }
                self.registers[offset..offset + len].copy_from_slice(data);
                if sm.completes(offset, len) {
                    self.complete(sm, role);
                }
                true
            }
        }
    }

    /// The MainDevice wrote a channel's last byte: the application takes the mailbox or the
    /// outputs.
    fn complete(&mut self, sm: SyncManager, role: Role) {
        let area = self.registers[sm.start..sm.start + sm.len].to_vec();
        if role == Role::Outputs {
            self.outputs = area;
            self.output_writes += 1;
            return;
        }
        let length = usize::from(u16::from_le_bytes([area[0], area[1]]));
        let request = &area[..(MAILBOX_HEADER + length).min(sm.len)];
        if let Some(drive) = self.drive.as_mut() {
            if let Some(reply) = drive.handler.handle(request) {
                self.replies.push_back(reply);
            }
        }
        self.present_reply();
    }

    /// The next reply into the read mailbox (SM1), when it is empty.
    fn present_reply(&mut self) {
        let Some((n, sm)) = (0..SM_COUNT)
            .map(|n| (n, SyncManager::read(&self.registers, n)))
            .find(|(_, sm)| sm.enabled && sm.role() == Some(Role::MailboxIn))
        else {
            return;
        };
        if *self.status(n) & MAILBOX_FULL != 0 {
            return;
        }
        let Some(reply) = self.replies.pop_front() else {
            return;
        };
        assert!(
            reply.len() <= sm.len,
            "a reply of {} bytes for a mailbox of {}",
            reply.len(),
            sm.len
        );
        let area = &mut self.registers[sm.start..sm.start + sm.len];
        area.fill(0);
        area[..reply.len()].copy_from_slice(&reply);
        *self.status(n) |= MAILBOX_FULL;
    }

    fn after_register_write(&mut self, offset: usize, data: &[u8], passage: Passage) {
        let len = data.len();
        if overlaps(offset, len, AL_CONTROL, 2) {
            self.al_request();
        }
        if overlaps(offset, len, sii_interface::CONTROL, 2) {
            sii_interface::command(&mut self.registers, &mut self.sii);
        }
        if overlaps(offset, len, SM_BASE, SM_SIZE * SM_COUNT) {
            self.sync_managers_written();
        }
        if self.has_dc() && overlaps(offset, len, dc::PORT_TIMES, 4) {
            self.clock.latch(&mut self.registers, passage);
        }
        if self.has_dc() && offset <= dc::SYSTEM_TIME && dc::SYSTEM_TIME < offset + len {
            let from = dc::SYSTEM_TIME - offset;
            let mut bytes = [0u8; 8];
            let n = (len - from).min(8);
            bytes[..n].copy_from_slice(&data[from..from + n]);
            let received = u64::from_le_bytes(bytes);
            self.clock
                .control(&mut self.registers, received, passage.forward);
        }
    }

    fn al_request(&mut self) {
        let control =
            u16::from_le_bytes([self.registers[AL_CONTROL], self.registers[AL_CONTROL + 1]]);
        let checks = Checks {
            registers: &self.registers,
            drive: self.drive.as_ref().map(|d| &d.description),
            pdo_sizes: self.pdo_sizes,
        };
        self.al.request(control, &checks);
        if self.al.state == AlState::Init {
            // The application deactivates the mailbox: what was in it is gone.
            self.replies.clear();
            for n in 0..SM_COUNT {
                *self.status(n) &= !MAILBOX_FULL;
            }
        }
        self.show_al_status();
    }

    /// A disabled channel forgets its state; an enabled read mailbox gets a pending reply.
    fn sync_managers_written(&mut self) {
        for n in 0..SM_COUNT {
            if !SyncManager::read(&self.registers, n).enabled {
                *self.status(n) = 0;
            }
        }
        self.present_reply();
    }

    /// A physical access by a datagram; the working-counter increment (+1 read, +1 write,
    /// +1 read and +2 write for read-write).
    pub fn physical(&mut self, access: Access, offset: usize, data: &mut [u8], p: Passage) -> u16 {
        match access {
            Access::Read => u16::from(self.read(offset, data, p)),
            Access::Write => u16::from(self.write(offset, data, p)),
            Access::ReadWrite => {
                let incoming = data.to_vec();
                let read = self.read(offset, data, p);
                let written = self.write(offset, &incoming, p);
                u16::from(read) + 2 * u16::from(written)
            }
        }
    }

    /// A broadcast read ORs the memory into the data (every ESC adds its bits).
    pub fn broadcast_read(&mut self, offset: usize, data: &mut [u8], p: Passage) -> u16 {
        let mut own = vec![0; data.len()];
        if !self.read(offset, &mut own, p) {
            return 0;
        }
        data.iter_mut().zip(own).for_each(|(d, o)| *d |= o);
        1
    }

    /// A logical access at `address` through the FMMUs; the working-counter increment: +1
    /// if any FMMU read, +1 (LWR) or +2 (LRW) if any wrote (ETG.1000.4 Table 17).
    pub fn logical(&mut self, access: Access, address: u32, data: &mut [u8], p: Passage) -> u16 {
        let incoming = data.to_vec();
        let (mut read, mut written) = (false, false);
        for n in 0..FMMU_COUNT {
            let fmmu = Fmmu::read(&self.registers, n);
            let Some(s) = fmmu.segment(address, data.len()) else {
                continue;
            };
            if fmmu.write && access != Access::Read {
                written |= self.write(s.physical, &incoming[s.data..s.data + s.len], p);
            }
            if fmmu.read && access != Access::Write {
                read |= self.read(s.physical, &mut data[s.data..s.data + s.len], p);
            }
        }
        let write_increment = if access == Access::ReadWrite { 2 } else { 1 };
        u16::from(read) + write_increment * u16::from(written)
    }
}
