//! A line of emulated EtherCAT SubDevice controllers (ESCs) answering whole Ethernet
//! frames: each datagram passes every SubDevice in bus order, which reads or writes its
//! memory when addressed (physically, by broadcast, or logically through its FMMUs) and
//! increments the working counter (ETG.1000.4 Table 17); auto-increment addresses count
//! up on the way. The first SubDevice sets the U/L bit of the source MAC, as real ones
//! do, so the MainDevice can tell its own frames from answers. The line keeps a bus clock
//! that each frame advances by its time on the wire, for the DC registers. Test-only.
//!
//! Between frames, the application behind each ESC (an emulated drive) reads the outputs
//! and sets the inputs with [`Line::outputs`] and [`Line::set_inputs`].

pub mod al;
pub mod dc;
mod device;
pub mod fmmu;
pub mod sii_interface;
pub mod sync_manager;

pub use al::{AlState, AlStatusCode};
pub use device::{Access, Esc, AL_CONTROL, AL_STATUS, AL_STATUS_CODE, DL_STATUS, MEMORY};
pub use device::{REGISTERS, STATION_ADDRESS};

use dc::{Passage, Sync0};

/// EtherCAT's EtherType.
pub const ETHERTYPE: u16 = 0x88A4;
/// Time a frame takes through one ESC, each way [ns].
pub const HOP_NS: u64 = 300;
/// Time one byte takes on the wire at 100 Mbit/s [ns].
pub const BYTE_NS: u64 = 80;

/// Datagram command codes (ETG.1000.4).
pub mod command {
    /// Auto-increment physical read.
    pub const APRD: u8 = 1;
    /// Auto-increment physical write.
    pub const APWR: u8 = 2;
    /// Auto-increment physical read-write.
    pub const APRW: u8 = 3;
    /// Configured address physical read.
    pub const FPRD: u8 = 4;
    /// Configured address physical write.
    pub const FPWR: u8 = 5;
    /// Configured address physical read-write.
    pub const FPRW: u8 = 6;
    /// Broadcast read.
    pub const BRD: u8 = 7;
    /// Broadcast write.
    pub const BWR: u8 = 8;
    /// Logical read.
    pub const LRD: u8 = 10;
    /// Logical write.
    pub const LWR: u8 = 11;
    /// Logical read-write.
    pub const LRW: u8 = 12;
    /// Auto-increment read, multiple write.
    pub const ARMW: u8 = 13;
    /// Configured address read, multiple write.
    pub const FRMW: u8 = 14;
}

/// Why a frame was not processed (it is then lost, as on a real bus).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameError {
    /// Shorter than its headers say.
    Truncated,
    /// Not EtherType 0x88A4 or not a PDU frame (type 1).
    NotEthercat,
}

/// The bus: ESCs in bus order.
pub struct Line {
    /// Position 0 first.
    pub escs: Vec<Esc>,
    /// Bus time [ns]: when the next frame enters the line.
    now: u64,
}

const ETHERNET_HEADER: usize = 14;
const DATAGRAM_HEADER: usize = 10;

/// How one ESC is addressed by a datagram.
#[derive(Clone, Copy)]
enum Addressing {
    /// By position: the address counts up, the ESC where it is 0 is addressed.
    Position,
    /// By configured station address.
    Station,
    /// Every ESC.
    Broadcast,
    /// Through the FMMUs.
    Logical,
}

/// One datagram's command, decoded.
#[derive(Clone, Copy)]
struct Command {
    addressing: Addressing,
    access: Access,
    /// ARMW/FRMW: the addressed ESC reads, every other writes.
    multiple_write: bool,
}

fn decode(cmd: u8) -> Option<Command> {
    use command::*;
    use Access::*;
    use Addressing::*;
    let (addressing, access, multiple_write) = match cmd {
        APRD => (Position, Read, false),
        APWR => (Position, Write, false),
        APRW => (Position, ReadWrite, false),
        FPRD => (Station, Read, false),
        FPWR => (Station, Write, false),
        FPRW => (Station, ReadWrite, false),
        BRD => (Broadcast, Read, false),
        BWR => (Broadcast, Write, false),
        LRD => (Logical, Read, false),
        LWR => (Logical, Write, false),
        LRW => (Logical, ReadWrite, false),
        ARMW => (Position, Read, true),
        FRMW => (Station, Read, true),
        _ => return None,
    };
    Some(Command {
        addressing,
        access,
        multiple_write,
    })
}

impl Line {
    /// `n` bare ESCs after power-on (no drive, erased EEPROM).
    pub fn new(n: usize) -> Line {
        Line::of((0..n).map(|_| Esc::new()).collect())
    }

    /// A line of these ESCs, position 0 first.
    pub fn of(mut escs: Vec<Esc>) -> Line {
        let n = escs.len();
        for (i, esc) in escs.iter_mut().enumerate() {
            esc.set_links(i + 1 == n);
        }
        Line { escs, now: 0 }
    }

    /// The RxPDO bytes last written through the SubDevice's SM2.
    pub fn outputs(&self, position: usize) -> &[u8] {
        self.escs[position].outputs()
    }

    /// The TxPDO bytes the SubDevice's SM3 presents to the next read.
    pub fn set_inputs(&mut self, position: usize, bytes: &[u8]) {
        self.escs[position].set_inputs(bytes);
    }

    /// How many times the SubDevice's outputs were written (one per cycle).
    pub fn output_writes(&self, position: usize) -> u64 {
        self.escs[position].output_writes()
    }

    /// The SubDevice's AL state.
    pub fn al_state(&self, position: usize) -> AlState {
        self.escs[position].al_state()
    }

    /// The AL status code of the SubDevice's last refused request, until acknowledged.
    pub fn al_error(&self, position: usize) -> Option<AlStatusCode> {
        self.escs[position].al_error()
    }

    /// The PDO sizes [bytes] the SubDevice's mapping now has (after its PRE-OP SDOs): SM2
    /// and SM3 must have them for SAFE-OP (0x001D / 0x001E otherwise).
    pub fn set_pdo_sizes(&mut self, position: usize, rx: u16, tx: u16) {
        self.escs[position].set_pdo_sizes(rx, tx);
    }

    /// The SubDevice's SYNC0, if activated.
    pub fn sync0(&self, position: usize) -> Option<Sync0> {
        self.escs[position].sync0()
    }

    /// The SubDevice's system time now [ns].
    pub fn system_time(&self, position: usize) -> u64 {
        self.escs[position].system_time(self.now)
    }

    /// Bus time [ns].
    pub fn now(&self) -> u64 {
        self.now
    }

    /// Lets `ns` of bus time pass (between cycles).
    pub fn advance(&mut self, ns: u64) {
        self.now += ns;
    }

    /// When a datagram of a frame entering the line now passes the ESC at `position`.
    fn passage(&self, position: usize) -> Passage {
        let (i, last) = (position as u64, self.escs.len() as u64 - 1);
        Passage {
            forward: self.now + i * HOP_NS,
            back: (i < last).then(|| self.now + (2 * last - i) * HOP_NS),
        }
    }

    /// The frame as it comes back to the MainDevice.
    pub fn process(&mut self, frame: &[u8]) -> Result<Vec<u8>, FrameError> {
        let mut out = frame.to_vec();
        let header = out
            .get(ETHERNET_HEADER..ETHERNET_HEADER + 2)
            .ok_or(FrameError::Truncated)?;
        let ecat = u16::from_le_bytes([header[0], header[1]]);
        if u16::from_be_bytes([out[12], out[13]]) != ETHERTYPE || ecat >> 12 != 1 {
            return Err(FrameError::NotEthercat);
        }
        let end = ETHERNET_HEADER + 2 + usize::from(ecat & 0x07FF);
        let mut at = ETHERNET_HEADER + 2;
        while at < end {
            at = self.datagram(&mut out, at)?;
        }
        if !self.escs.is_empty() {
            out[6] |= 0x02;
        }
        self.now += out.len() as u64 * BYTE_NS + 2 * self.escs.len() as u64 * HOP_NS;
        Ok(out)
    }

    /// Processes the datagram at `at`; the offset of the next one.
    fn datagram(&mut self, out: &mut [u8], at: usize) -> Result<usize, FrameError> {
        let header = out
            .get(at..at + DATAGRAM_HEADER)
            .ok_or(FrameError::Truncated)?;
        let cmd = header[0];
        let address: [u8; 4] = header[2..6].try_into().expect("4 bytes");
        let len = usize::from(u16::from_le_bytes([header[6], header[7]]) & 0x07FF);
        let data_at = at + DATAGRAM_HEADER;
        let wkc_at = data_at + len;
        let wkc_bytes = out.get(wkc_at..wkc_at + 2).ok_or(FrameError::Truncated)?;
        let mut wkc = u16::from_le_bytes([wkc_bytes[0], wkc_bytes[1]]);
        let (adp, wkc_increment) = match decode(cmd) {
            Some(command) => self.pass(command, address, &mut out[data_at..wkc_at]),
            None => (u16::from_le_bytes([address[0], address[1]]), 0),
        };
        wkc = wkc.wrapping_add(wkc_increment);
        if !matches!(decode(cmd).map(|c| c.addressing), Some(Addressing::Logical)) {
            out[at + 2..at + 4].copy_from_slice(&adp.to_le_bytes());
        }
        out[wkc_at..wkc_at + 2].copy_from_slice(&wkc.to_le_bytes());
        Ok(wkc_at + 2)
    }

    /// One datagram through every ESC: the address field as it comes back and the working
    /// counter's increment.
    fn pass(&mut self, command: Command, address: [u8; 4], data: &mut [u8]) -> (u16, u16) {
        let mut adp = u16::from_le_bytes([address[0], address[1]]);
        let ado = usize::from(u16::from_le_bytes([address[2], address[3]]));
        let logical = u32::from_le_bytes(address);
        let mut wkc = 0u16;
        for position in 0..self.escs.len() {
            let p = self.passage(position);
            let esc = &mut self.escs[position];
            let addressed = match command.addressing {
                Addressing::Position => {
                    let here = adp == 0;
                    adp = adp.wrapping_add(1);
                    here
                }
                Addressing::Station => esc.station_address() == adp,
                Addressing::Broadcast => {
                    adp = adp.wrapping_add(1);
                    true
                }
                Addressing::Logical => true,
            };
            wkc += match (command.addressing, command.access) {
                (Addressing::Logical, access) => esc.logical(access, logical, data, p),
                (Addressing::Broadcast, Access::Read) => esc.broadcast_read(ado, data, p),
                _ if command.multiple_write && !addressed => {
                    esc.physical(Access::Write, ado, data, p)
                }
                (_, access) if addressed => esc.physical(access, ado, data, p),
                _ => 0,
            };
        }
        (adp, wkc)
    }
}
