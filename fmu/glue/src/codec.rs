//! A small, exact byte format for serialized FMU states: little-endian fixed-width numbers,
//! length-prefixed strings, every read checked.

use core::fmt;

/// Why bytes could not be read back as a state.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CodecError {
    /// Fewer bytes than the state needs.
    Truncated {
        /// What was being read.
        what: &'static str,
        /// Bytes needed.
        needed: usize,
        /// Bytes left.
        left: usize,
    },
    /// More bytes than the state has.
    TrailingBytes {
        /// How many.
        count: usize,
    },
    /// The bytes do not start with this FMU's header.
    WrongHeader,
    /// The checksum does not match: the bytes were changed.
    Checksum,
    /// A value is out of its range.
    BadValue {
        /// Which.
        what: &'static str,
    },
    /// The model refused a part of the state, for the reason given.
    Rejected {
        /// Which part.
        what: &'static str,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for CodecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CodecError::Truncated { what, needed, left } => write!(
                f,
                "serialized state truncated at {what}: expected {needed} more bytes but {left} were left"
            ),
            CodecError::TrailingBytes { count } => {
                write!(f, "serialized state has {count} unexpected trailing bytes")
            }
            CodecError::WrongHeader => write!(
                f,
                "serialized state does not belong to this FMU (header or GUID differs)"
            ),
            CodecError::Checksum => write!(f, "serialized state is corrupt (checksum differs)"),
            CodecError::BadValue { what } => write!(f, "serialized state has an invalid {what}"),
            CodecError::Rejected { what, reason } => {
                write!(f, "serialized state has an invalid {what}: {reason}")
            }
        }
    }
}

impl std::error::Error for CodecError {}

/// Appends values to a byte buffer.
#[derive(Clone, Debug, Default)]
pub struct StateWriter {
    bytes: Vec<u8>,
}

impl StateWriter {
    /// An empty writer.
    pub fn new() -> StateWriter {
        StateWriter::default()
    }
    /// Writes an f64 exactly (its bits).
    pub fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_bits().to_le_bytes());
    }
    /// Writes f64s.
    pub fn f64s(&mut self, v: &[f64]) {
        for x in v {
            self.f64(*x);
        }
    }
    /// Writes a u64.
    pub fn u64(&mut self, v: u64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes an i32.
    pub fn i32(&mut self, v: i32) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    /// Writes a bool.
    pub fn bool(&mut self, v: bool) {
        self.bytes.push(u8::from(v));
    }
    /// Writes a u8.
    pub fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    /// Writes raw bytes (the reader must know how many).
    pub fn bytes(&mut self, v: &[u8]) {
        self.bytes.extend_from_slice(v);
    }
    /// Writes a length-prefixed string.
    pub fn str(&mut self, v: &str) {
        self.u64(v.len() as u64);
        self.bytes.extend_from_slice(v.as_bytes());
    }
    /// The bytes written.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
    /// The bytes written so far.
    pub fn as_bytes(&self) -> &[u8] {
        &self.bytes
    }
}

/// Reads values back in the order they were written.
#[derive(Debug)]
pub struct StateReader<'a> {
    bytes: &'a [u8],
}

impl<'a> StateReader<'a> {
    /// A reader over `bytes`.
    pub fn new(bytes: &'a [u8]) -> StateReader<'a> {
        StateReader { bytes }
    }

    fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], CodecError> {
        if self.bytes.len() < n {
            return Err(CodecError::Truncated {
                what,
                needed: n,
                left: self.bytes.len(),
            });
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], CodecError> {
        let mut out = [0u8; N];
        out.copy_from_slice(self.take(N, what)?);
        Ok(out)
    }

    /// Reads an f64.
    pub fn f64(&mut self, what: &'static str) -> Result<f64, CodecError> {
        Ok(f64::from_bits(u64::from_le_bytes(self.array(what)?)))
    }
    /// Fills `out` with f64s.
    pub fn f64s(&mut self, out: &mut [f64], what: &'static str) -> Result<(), CodecError> {
        for x in out {
            *x = self.f64(what)?;
        }
        Ok(())
    }
    /// Reads a u64.
    pub fn u64(&mut self, what: &'static str) -> Result<u64, CodecError> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }
    /// Reads an i32.
    pub fn i32(&mut self, what: &'static str) -> Result<i32, CodecError> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }
    /// Reads a bool (0 or 1).
    pub fn bool(&mut self, what: &'static str) -> Result<bool, CodecError> {
        match self.u8(what)? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(CodecError::BadValue { what }),
        }
    }
    /// Reads a u8.
    pub fn u8(&mut self, what: &'static str) -> Result<u8, CodecError> {
        Ok(self.take(1, what)?[0])
    }
    /// Reads `n` raw bytes.
    pub fn bytes(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], CodecError> {
        self.take(n, what)
    }
    /// Reads a length-prefixed UTF-8 string.
    pub fn str(&mut self, what: &'static str) -> Result<String, CodecError> {
        let len = self.u64(what)?;
        let len = usize::try_from(len).map_err(|_| CodecError::BadValue { what })?;
        let bytes = self.take(len, what)?;
        String::from_utf8(bytes.to_vec()).map_err(|_| CodecError::BadValue { what })
    }
    /// Fails unless every byte was read.
    pub fn finish(self) -> Result<(), CodecError> {
        if self.bytes.is_empty() {
            Ok(())
        } else {
            Err(CodecError::TrailingBytes {
                count: self.bytes.len(),
            })
        }
    }
}

/// FNV-1a, 64 bit: detects accidental changes of a serialized state, and hashes the
/// interface for the GUID.
pub fn fnv1a(bytes: &[u8], seed: u64) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325 ^ seed;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_exactly_and_rejects_truncation() {
        let mut w = StateWriter::new();
        w.f64(0.1 + 0.2);
        w.f64(f64::NAN);
        w.f64(-0.0);
        w.i32(-7);
        w.bool(true);
        w.str("kp=1 %s");
        w.bytes(&[9, 8, 7]);
        let bytes = w.into_bytes();
        let mut r = StateReader::new(&bytes);
        assert_eq!(r.f64("a").unwrap().to_bits(), (0.1f64 + 0.2).to_bits());
        assert!(r.f64("b").unwrap().is_nan());
        assert_eq!(r.f64("c").unwrap().to_bits(), (-0.0f64).to_bits());
        assert_eq!(r.i32("d").unwrap(), -7);
        assert!(r.bool("e").unwrap());
        assert_eq!(r.str("f").unwrap(), "kp=1 %s");
        assert_eq!(r.bytes(3, "g").unwrap(), &[9, 8, 7]);
        r.finish().unwrap();

        let mut r = StateReader::new(&bytes[..5]);
        assert_eq!(
            r.f64("x"),
            Err(CodecError::Truncated {
                what: "x",
                needed: 8,
                left: 5
            })
        );
        let mut r = StateReader::new(&[2u8]);
        assert_eq!(r.bool("flag"), Err(CodecError::BadValue { what: "flag" }));
        assert_ne!(fnv1a(b"a", 0), fnv1a(b"b", 0));
        assert_ne!(fnv1a(b"a", 0), fnv1a(b"a", 1));
    }
}
