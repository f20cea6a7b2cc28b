//! fmi2Status as a Rust enum whose order is its severity, so that a function's result can
//! only get worse as it goes (`status = status.max(other)`).

use crate::ffi::fmi2Status;

/// The result of an FMI call, ordered from best to worst (fmi2Pending is never used: every
/// step is synchronous).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Status {
    /// fmi2OK.
    Ok,
    /// fmi2Warning: done, but look at the log.
    Warning,
    /// fmi2Discard: the step was not done; the instance is still usable.
    Discard,
    /// fmi2Error: the instance cannot go on without fmi2Reset or fmi2SetFMUstate.
    Error,
    /// fmi2Fatal: the instance is lost.
    Fatal,
}

impl Status {
    /// The C value (fmi2OK = 0 ... fmi2Fatal = 4).
    pub fn to_c(self) -> fmi2Status {
        match self {
            Status::Ok => 0,
            Status::Warning => 1,
            Status::Discard => 2,
            Status::Error => 3,
            Status::Fatal => 4,
        }
    }

    /// The value for a C status, `None` for fmi2Pending (5) and out-of-range values.
    pub fn from_c(value: fmi2Status) -> Option<Status> {
        match value {
            0 => Some(Status::Ok),
            1 => Some(Status::Warning),
            2 => Some(Status::Discard),
            3 => Some(Status::Error),
            4 => Some(Status::Fatal),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_severity_and_c_values_round_trip() {
        let all = [
            Status::Ok,
            Status::Warning,
            Status::Discard,
            Status::Error,
            Status::Fatal,
        ];
        for (i, s) in all.iter().enumerate() {
            assert_eq!(s.to_c(), i as i32);
            assert_eq!(Status::from_c(s.to_c()), Some(*s));
        }
        assert!(all.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(Status::from_c(5), None);
        assert_eq!(Status::Warning.max(Status::Ok), Status::Warning);
    }
}
