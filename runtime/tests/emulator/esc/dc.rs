//! Distributed clocks of an emulated ESC (ETG.1000.4, 6.8): a local clock, the port
//! receive times a write to 0x0900 latches, the system time (local time + offset 0x0920)
//! read at 0x0910, the time control that a write to 0x0910 starts (the ESC takes the
//! written time plus its propagation delay 0x0928 as its own: ideal, drift-free clocks,
//! so one write aligns it), and SYNC0 activation (0x0981, start 0x0990, cycle 0x09A0).

/// Receive time port 0 (u32; ports 1..=3 follow).
pub const PORT_TIMES: usize = 0x0900;
/// System time (u64).
pub const SYSTEM_TIME: usize = 0x0910;
/// Receive time of the processing unit (u64).
pub const RECEIVE_TIME: usize = 0x0918;
/// System time offset (u64).
pub const OFFSET: usize = 0x0920;
/// System time delay (u32).
pub const DELAY: usize = 0x0928;
/// System time difference (u32, sign in bit 31).
pub const DIFFERENCE: usize = 0x092C;
/// Sync activation (u8): bit 0 cyclic operation, bit 1 SYNC0, bit 2 SYNC1.
pub const ACTIVATION: usize = 0x0981;
/// Start time of cyclic operation (u64 system time).
pub const START_TIME: usize = 0x0990;
/// SYNC0 cycle time [ns] (u32).
pub const SYNC0_CYCLE: usize = 0x09A0;
/// The DC register block.
pub const DC_REGISTERS: std::ops::Range<usize> = 0x0900..0x0A00;

/// When a datagram passes an ESC, in bus time [ns].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Passage {
    /// Arrival at port 0, on the way out.
    pub forward: u64,
    /// Arrival at port 1, on the way back; `None` at the end of the line (port 1 closed).
    pub back: Option<u64>,
}

/// SYNC0 as the MainDevice activated it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sync0 {
    /// First pulse [ns system time].
    pub start: u64,
    /// Cycle [ns].
    pub cycle: u32,
}

impl Sync0 {
    /// The first pulse at or after `system_time`.
    pub fn next_pulse(self, system_time: u64) -> u64 {
        if system_time <= self.start || self.cycle == 0 {
            return self.start;
        }
        let cycle = u64::from(self.cycle);
        self.start + (system_time - self.start).div_ceil(cycle) * cycle
    }
}

fn u64_at(registers: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(registers[at..at + 8].try_into().expect("8 bytes"))
}

fn u32_at(registers: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(registers[at..at + 4].try_into().expect("4 bytes"))
}

/// One ESC's clock: its local time is the bus time plus a start offset of its own (ESCs
/// power up at different times).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Clock {
    /// Local time at bus time 0 [ns].
    pub local_at_zero: u64,
}

impl Clock {
    /// Local time at `bus` [ns].
    pub fn local(self, bus: u64) -> u64 {
        self.local_at_zero.wrapping_add(bus)
    }

    /// System time at `bus`: local time plus the offset the MainDevice wrote.
    pub fn system_time(self, registers: &[u8], bus: u64) -> u64 {
        self.local(bus).wrapping_add(u64_at(registers, OFFSET))
    }

    /// Puts the system time at `bus` into 0x0910 before a read.
    pub fn refresh(self, registers: &mut [u8], bus: u64) {
        let time = self.system_time(registers, bus);
        registers[SYSTEM_TIME..SYSTEM_TIME + 8].copy_from_slice(&time.to_le_bytes());
    }

    /// A write to 0x0900: latch the receive times of the ports and the processing unit.
    pub fn latch(self, registers: &mut [u8], passage: Passage) {
        let forward = self.local(passage.forward);
        let back = passage.back.map_or(0, |b| self.local(b) as u32);
        registers[PORT_TIMES..PORT_TIMES + 4].copy_from_slice(&(forward as u32).to_le_bytes());
        registers[PORT_TIMES + 4..PORT_TIMES + 8].copy_from_slice(&back.to_le_bytes());
        registers[PORT_TIMES + 8..PORT_TIMES + 16].fill(0);
        registers[RECEIVE_TIME..RECEIVE_TIME + 8].copy_from_slice(&forward.to_le_bytes());
    }

    /// A write of `received` to 0x0910 at `bus`: the difference to the own system time is
    /// recorded (0x092C) and taken into the offset.
    pub fn control(self, registers: &mut [u8], received: u64, bus: u64) {
        let target = received.wrapping_add(u64::from(u32_at(registers, DELAY)));
        let own = self.system_time(registers, bus);
        let difference = target.wrapping_sub(own) as i64;
        let magnitude = (difference.unsigned_abs().min(0x7FFF_FFFF)) as u32;
        let sign = if difference > 0 { 0x8000_0000 } else { 0 };
        registers[DIFFERENCE..DIFFERENCE + 4].copy_from_slice(&(magnitude | sign).to_le_bytes());
        let offset = u64_at(registers, OFFSET).wrapping_add(difference as u64);
        registers[OFFSET..OFFSET + 8].copy_from_slice(&offset.to_le_bytes());
    }

    /// SYNC0 when cyclic operation and SYNC0 are activated.
    pub fn sync0(registers: &[u8]) -> Option<Sync0> {
        (registers[ACTIVATION] & 0x03 == 0x03).then(|| Sync0 {
            start: u64_at(registers, START_TIME),
            cycle: u32_at(registers, SYNC0_CYCLE),
        })
    }
}
