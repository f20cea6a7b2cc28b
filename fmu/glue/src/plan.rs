//! A model's decision about a batch of Real value references, made once: a master repeats
//! the same fmi2GetReal and fmi2SetReal batches at every communication step, so the glue
//! keeps the plan with the batch ([`crate::batch`]) and hands it to the model at each call
//! ([`crate::Model::get_planned_reals`], [`crate::Model::set_planned_reals`]). What a
//! model would otherwise work out per value at every call (which block of its state a
//! reference reads, which component) is then a small code per value.

/// Longest batch a plan decodes value by value (and the longest the glue remembers).
pub const MAX_PLANNED: usize = 16;

/// The model's plan of one Real batch: a kind of batch and, for the kinds that say so, one
/// code per value reference, in the batch's order. Both are the model's to define; kind 0
/// ([`RealPlan::NONE`]) is the batch decided value by value at every call.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealPlan {
    /// The model's kind of batch (0: none, decided value by value).
    pub kind: u32,
    /// How many of `codes` are the batch's (its length, or 0 without codes).
    len: u8,
    /// The model's code of each value reference, in order.
    codes: [u8; MAX_PLANNED],
}

impl Default for RealPlan {
    fn default() -> Self {
        RealPlan::NONE
    }
}

impl RealPlan {
    /// No plan: the model decides value by value.
    pub const NONE: RealPlan = RealPlan {
        kind: 0,
        len: 0,
        codes: [0; MAX_PLANNED],
    };

    /// A plan of `kind` without codes.
    pub const fn kind(kind: u32) -> RealPlan {
        RealPlan {
            kind,
            ..RealPlan::NONE
        }
    }

    /// A plan of `kind` with `code(r)` for each of `vrs`, or [`RealPlan::NONE`] if a
    /// reference has no code or the batch is longer than [`MAX_PLANNED`].
    pub fn coded(kind: u32, vrs: &[u32], code: impl Fn(u32) -> Option<u8>) -> RealPlan {
        if vrs.len() > MAX_PLANNED {
            return RealPlan::NONE;
        }
        let mut plan = RealPlan {
            kind,
            // At most MAX_PLANNED (16): fits.
            len: vrs.len() as u8,
            codes: [0; MAX_PLANNED],
        };
        for (c, r) in plan.codes.iter_mut().zip(vrs) {
            match code(*r) {
                Some(x) => *c = x,
                None => return RealPlan::NONE,
            }
        }
        plan
    }

    /// The codes, one per value reference of the batch (empty for a plan without codes).
    #[inline(always)]
    pub fn codes(&self) -> &[u8] {
        &self.codes[..usize::from(self.len).min(MAX_PLANNED)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_coded_plan_keeps_one_code_per_reference_in_order() {
        let plan = RealPlan::coded(3, &[7, 5, 9], |r| u8::try_from(r * 2).ok());
        assert_eq!(plan.kind, 3);
        assert_eq!(plan.codes(), &[14, 10, 18]);
    }

    #[test]
    fn a_reference_without_a_code_or_a_long_batch_gives_no_plan() {
        let plan = RealPlan::coded(3, &[7, 300, 9], |r| u8::try_from(r).ok());
        assert_eq!(plan, RealPlan::NONE);
        let long = [1u32; MAX_PLANNED + 1];
        assert_eq!(RealPlan::coded(3, &long, |_| Some(1)), RealPlan::NONE);
        let full = [1u32; MAX_PLANNED];
        assert_eq!(
            RealPlan::coded(3, &full, |_| Some(1)).codes().len(),
            MAX_PLANNED
        );
    }

    #[test]
    fn a_plan_of_a_kind_alone_has_no_codes() {
        assert_eq!(RealPlan::kind(2).kind, 2);
        assert!(RealPlan::kind(2).codes().is_empty());
        assert_eq!(RealPlan::default(), RealPlan::NONE);
    }
}
