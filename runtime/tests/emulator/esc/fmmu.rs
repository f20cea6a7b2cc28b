//! Fieldbus memory management units (ETG.1000.4, 6.6) as the MainDevice writes them at
//! 0x0600 + 16n: which bytes of the logical address space map to which physical bytes, for
//! reading, writing or both. Byte-granular: start bit 0 and end bit 7, as ethercrab and the
//! runtime's whole-byte PDOs use; other bit offsets are not emulated.

/// FMMU0's registers.
pub const FMMU_BASE: usize = 0x0600;
/// Bytes per FMMU.
pub const FMMU_SIZE: usize = 16;
/// FMMUs the ESC has.
pub const FMMU_COUNT: usize = 8;

/// One FMMU's configuration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fmmu {
    /// Logical start address.
    pub logical_start: u32,
    /// Length [bytes].
    pub len: usize,
    /// Physical start address.
    pub physical_start: usize,
    /// Type bit 0: the MainDevice reads through it.
    pub read: bool,
    /// Type bit 1: the MainDevice writes through it.
    pub write: bool,
    /// Activation bit 0.
    pub enabled: bool,
}

/// Where a logical datagram and an FMMU overlap.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Segment {
    /// Offset in the datagram's data.
    pub data: usize,
    /// Physical address.
    pub physical: usize,
    /// Length [bytes].
    pub len: usize,
}

impl Fmmu {
    /// FMMU `n` from the register file.
    pub fn read(registers: &[u8], n: usize) -> Fmmu {
        let r = &registers[FMMU_BASE + FMMU_SIZE * n..][..FMMU_SIZE];
        Fmmu {
            logical_start: u32::from_le_bytes([r[0], r[1], r[2], r[3]]),
            len: usize::from(u16::from_le_bytes([r[4], r[5]])),
            physical_start: usize::from(u16::from_le_bytes([r[8], r[9]])),
            read: r[11] & 0x01 != 0,
            write: r[11] & 0x02 != 0,
            enabled: r[12] & 0x01 != 0,
        }
    }

    /// The overlap with a datagram at logical `address` of `len` bytes.
    pub fn segment(self, address: u32, len: usize) -> Option<Segment> {
        let (start, end) = (
            u64::from(self.logical_start),
            u64::from(self.logical_start) + self.len as u64,
        );
        let (from, to) = (u64::from(address), u64::from(address) + len as u64);
        let (lo, hi) = (start.max(from), end.min(to));
        (self.enabled && lo < hi).then(|| Segment {
            data: (lo - from) as usize,
            physical: self.physical_start + (lo - start) as usize,
            len: (hi - lo) as usize,
        })
    }
}
