//! The controller's Real outputs as a type: a value reference decodes once into an
//! [`Output`], and every use matches on it exhaustively (adding an output without handling
//! it everywhere does not compile).

use crate::variables::vr;

/// A Real output of DualVController; the index is the component (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// tau[i] [N m].
    Torque(usize),
    /// q_d[i] [rad].
    DesiredJoint(usize),
    /// X_d[i] [m, m, rad].
    DesiredPose(usize),
    /// Xdot_d[i] [m/s, m/s, rad/s].
    DesiredVelocity(usize),
    /// Xddot_d[i] [m/s2, m/s2, rad/s2].
    DesiredAcceleration(usize),
    /// X_est[i] [m, m, rad].
    PoseEstimate(usize),
    /// tau_internal [N m].
    TauInternal,
    /// lambda.
    Lambda,
}

/// The outputs with components, in value-reference order; [`component`] names them.
const BLOCKS: [&[u32]; 6] = [
    &vr::TAU,
    &vr::Q_D,
    &vr::X_D,
    &vr::XDOT_D,
    &vr::XDDOT_D,
    &vr::X_EST,
];

/// Component `i` of block `b` of [`BLOCKS`].
const fn component(b: usize, i: usize) -> Output {
    match b {
        0 => Output::Torque(i),
        1 => Output::DesiredJoint(i),
        2 => Output::DesiredPose(i),
        3 => Output::DesiredVelocity(i),
        4 => Output::DesiredAcceleration(i),
        _ => Output::PoseEstimate(i),
    }
}

/// The outputs without components.
const SINGLES: [(u32, Output); 2] = [
    (vr::TAU_INTERNAL, Output::TauInternal),
    (vr::LAMBDA, Output::Lambda),
];

/// One past the largest output value reference.
const TABLE_LEN: usize = {
    let mut len = 0;
    let mut b = 0;
    while b < BLOCKS.len() {
        let mut i = 0;
        while i < BLOCKS[b].len() {
            len = max(len, BLOCKS[b][i] as usize + 1);
            i += 1;
        }
        b += 1;
    }
    let mut s = 0;
    while s < SINGLES.len() {
        len = max(len, SINGLES[s].0 as usize + 1);
        s += 1;
    }
    len
};

const fn max(a: usize, b: usize) -> usize {
    if a > b {
        a
    } else {
        b
    }
}

/// The output of each value reference below [`TABLE_LEN`], built at compile time: a
/// master reads outputs every step, one value reference at a time.
const TABLE: [Option<Output>; TABLE_LEN] = {
    let mut table = [None; TABLE_LEN];
    let mut b = 0;
    while b < BLOCKS.len() {
        let mut i = 0;
        while i < BLOCKS[b].len() {
            table[BLOCKS[b][i] as usize] = Some(component(b, i));
            i += 1;
        }
        b += 1;
    }
    let mut s = 0;
    while s < SINGLES.len() {
        table[SINGLES[s].0 as usize] = Some(SINGLES[s].1);
        s += 1;
    }
    table
};

/// Position of `r` in `block`.
#[inline]
fn index_in(block: &[u32], r: u32) -> Option<usize> {
    dualv_fmi2::variable::block_index(block, r)
}

impl Output {
    /// The output with value reference `r`, if it is one.
    #[inline]
    pub fn decode(r: u32) -> Option<Output> {
        TABLE.get(r as usize).copied().flatten()
    }

    /// Its code in a plan ([`dualv_fmi2::RealPlan::coded`]): block times 4 plus component,
    /// the blocks numbered as in `BLOCKS`, then tau_internal and lambda.
    pub fn code(self) -> u8 {
        let (block, i) = match self {
            Output::Torque(i) => (0, i),
            Output::DesiredJoint(i) => (1, i),
            Output::DesiredPose(i) => (2, i),
            Output::DesiredVelocity(i) => (3, i),
            Output::DesiredAcceleration(i) => (4, i),
            Output::PoseEstimate(i) => (5, i),
            Output::TauInternal => (6, 0),
            Output::Lambda => (7, 0),
        };
        // Components are below 4 (the widest block is tau's).
        block * 4 + (i as u8 & 3)
    }

    /// The output of code `code` ([`Output::code`]).
    pub fn from_code(code: u8) -> Output {
        match code >> 2 {
            b @ 0..=5 => component(usize::from(b), usize::from(code & 3)),
            6 => Output::TauInternal,
            _ => Output::Lambda,
        }
    }

    /// Whether it depends on time alone (not on the measured angles): it can be read
    /// before q is set without evaluating the tick.
    pub fn time_only(self) -> bool {
        match self {
            Output::DesiredJoint(_)
            | Output::DesiredPose(_)
            | Output::DesiredVelocity(_)
            | Output::DesiredAcceleration(_)
            | Output::Lambda => true,
            Output::Torque(_) | Output::PoseEstimate(_) | Output::TauInternal => false,
        }
    }
}

/// The measured angle q[i] with value reference `r`, if it is one.
pub fn input_index(r: u32) -> Option<usize> {
    index_in(&vr::Q, r)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 13: each output's plan code reads back as that output, and no two outputs
    /// share a code.
    #[test]
    fn issue_13_every_output_code_reads_back_as_its_output() {
        let mut seen = std::collections::HashSet::new();
        for r in 0..TABLE_LEN as u32 {
            if let Some(o) = Output::decode(r) {
                assert_eq!(Output::from_code(o.code()), o, "vr {r}");
                assert!(seen.insert(o.code()), "vr {r}: code {} twice", o.code());
            }
        }
        assert_eq!(seen.len(), 22);
    }
}
