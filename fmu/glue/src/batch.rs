//! Batches of value references checked once: a master repeats the same fmi2GetReal and
//! fmi2SetReal batches at every communication step, so an instance remembers the last few
//! it found valid (with the model's [`crate::Model::plan_reals`] of them) and a batch equal
//! to one of those (same references, compared element by element) skips the checks of
//! each reference. Fixed size: remembering allocates nothing.

use crate::plan::{RealPlan, MAX_PLANNED};
use crate::state::{FmuState, StateMask};
use crate::variable::Access;

/// Longest batch remembered; longer ones are checked reference by reference every time.
pub const MAX_BATCH: usize = MAX_PLANNED;

/// How many batches of each direction an instance remembers (the oldest is forgotten
/// first).
const ENTRIES: usize = 4;

/// Whether a batch is read or written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Direction {
    Get,
    Set,
}

/// One remembered batch.
#[derive(Clone, Copy, Debug)]
struct Entry {
    /// [`key`] of the batch (0: an empty entry), compared first.
    key: u64,
    /// For a Set: the states in which every reference of the batch may be set.
    settable: StateMask,
    /// The model's plan of the batch ([`crate::Model::plan_reals`]; none for other types).
    plan: RealPlan,
    vrs: [u32; MAX_BATCH],
}

const EMPTY: Entry = Entry {
    key: 0,
    settable: StateMask::of(&[]),
    plan: RealPlan::NONE,
    vrs: [0; MAX_BATCH],
};

/// Length, type and first reference of a non-empty batch in one word (the direction is
/// the table the entry is in): one compare rules out (nearly) every other batch.
#[inline]
fn key(access: Access, vrs: &[u32]) -> Option<u64> {
    let first = *vrs.first()?;
    let len = u8::try_from(vrs.len()).ok()?;
    Some(u64::from(first) << 32 | u64::from(len) << 8 | access as u64)
}

/// The batches an instance found valid, per direction.
#[derive(Clone, Debug)]
pub(crate) struct BatchMemo {
    entries: [[Entry; ENTRIES]; 2],
    /// Per direction, the entry the next remembered batch replaces.
    next: [usize; 2],
}

impl Default for BatchMemo {
    fn default() -> Self {
        BatchMemo {
            entries: [[EMPTY; ENTRIES]; 2],
            next: [0; 2],
        }
    }
}

impl BatchMemo {
    /// The plan of `vrs` if it was found valid for `direction` and `access` before (and,
    /// for a Set, may be set in `state`).
    #[inline(always)]
    pub(crate) fn find(
        &self,
        direction: Direction,
        access: Access,
        state: FmuState,
        vrs: &[u32],
    ) -> Option<&RealPlan> {
        let key = key(access, vrs)?;
        // The rest element by element: a call of memcmp would cost more than these few
        // compares.
        if vrs.len() > MAX_BATCH {
            return None;
        }
        let rest = &vrs[1..];
        let e = self.entries[direction as usize].iter().find(|e| {
            e.key == key && e.vrs[1..=rest.len()].iter().zip(rest).all(|(a, b)| a == b)
        })?;
        (direction == Direction::Get || e.settable.contains(state)).then_some(&e.plan)
    }

    /// Remembers a batch just found valid (nothing for an empty or too long one).
    pub(crate) fn remember(
        &mut self,
        direction: Direction,
        access: Access,
        settable: StateMask,
        vrs: &[u32],
        plan: RealPlan,
    ) {
        let Some(key) = key(access, vrs) else {
            return;
        };
        if vrs.len() > MAX_BATCH {
            return;
        }
        let mut entry = Entry {
            key,
            settable,
            plan,
            vrs: [0; MAX_BATCH],
        };
        entry.vrs[..vrs.len()].copy_from_slice(vrs);
        let d = direction as usize;
        self.entries[d][self.next[d]] = entry;
        self.next[d] = (self.next[d] + 1) % ENTRIES;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STEP: StateMask = StateMask::of(&[FmuState::StepComplete]);

    #[test]
    fn a_batch_is_found_only_with_the_same_references_direction_type_and_state() {
        let mut memo = BatchMemo::default();
        memo.remember(
            Direction::Set,
            Access::Real,
            STEP,
            &[1, 2, 3],
            RealPlan::kind(7),
        );
        let find = |d, a, s, v: &[u32]| memo.find(d, a, s, v);
        assert_eq!(
            find(
                Direction::Set,
                Access::Real,
                FmuState::StepComplete,
                &[1, 2, 3]
            ),
            Some(&RealPlan::kind(7))
        );
        assert_eq!(
            find(
                Direction::Set,
                Access::Real,
                FmuState::StepComplete,
                &[1, 2]
            ),
            None
        );
        assert_eq!(
            find(
                Direction::Set,
                Access::Real,
                FmuState::StepComplete,
                &[1, 2, 4]
            ),
            None
        );
        assert_eq!(
            find(
                Direction::Set,
                Access::Real,
                FmuState::StepComplete,
                &[3, 2, 1]
            ),
            None
        );
        assert_eq!(
            find(
                Direction::Get,
                Access::Real,
                FmuState::StepComplete,
                &[1, 2, 3]
            ),
            None
        );
        assert_eq!(
            find(
                Direction::Set,
                Access::Integer,
                FmuState::StepComplete,
                &[1, 2, 3]
            ),
            None
        );
        assert_eq!(
            find(
                Direction::Set,
                Access::Real,
                FmuState::Instantiated,
                &[1, 2, 3]
            ),
            None
        );
    }

    #[test]
    fn the_oldest_batch_is_forgotten_and_long_or_empty_ones_are_not_kept() {
        let mut memo = BatchMemo::default();
        let all = StateMask::of(&[FmuState::StepComplete]);
        for r in 0..=ENTRIES as u32 {
            memo.remember(Direction::Get, Access::Real, all, &[r], RealPlan::kind(r));
        }
        let state = FmuState::StepComplete;
        assert_eq!(memo.find(Direction::Get, Access::Real, state, &[0]), None);
        for r in 1..=ENTRIES as u32 {
            assert_eq!(
                memo.find(Direction::Get, Access::Real, state, &[r]),
                Some(&RealPlan::kind(r))
            );
        }
        let long = [5u32; MAX_BATCH + 1];
        memo.remember(Direction::Get, Access::Real, all, &long, RealPlan::kind(9));
        assert_eq!(memo.find(Direction::Get, Access::Real, state, &long), None);
        memo.remember(Direction::Get, Access::Real, all, &[], RealPlan::kind(9));
        assert_eq!(memo.find(Direction::Get, Access::Real, state, &[]), None);
    }
}
