//! A Gauss-Seidel communication point proved once (issue 13): when every exchange of the
//! point is one direct Real transfer ([`DirectReals`]), the Get-after-Set rule of each
//! instance is decided for the whole sequence when the point is planned, from the
//! declared dependencies, instead of at every call. The loop then checks only what can
//! change between points (each instance at the start of a step, the slots where they
//! were) and makes the calls through the binary's table.
//!
//! What the checked calls ([`Instance::get_real_prepared`], [`Instance::set_real_prepared`])
//! decide and this does not: the base type, the lengths and the slots (proved here once),
//! the state (every instance is in stepComplete with nothing set when the point starts,
//! and a call that fails ends the run), the rule (proved). A status other than fmi2OK is
//! turned into a result by the instance, as there; a Set is recorded for the rule, as
//! there.

use std::ops::Range;

use dualv_fmi2_abi::{fmi2GetRealTYPE, fmi2SetRealTYPE};

use crate::binary::Component;
use crate::exchange::DirectReals;
use crate::instance::{Instance, PreparedRefs, RAW_OK};
use crate::Result;

/// The entry point of one transfer.
#[derive(Clone, Copy)]
enum Call {
    Get(fmi2GetRealTYPE),
    Set(fmi2SetRealTYPE),
}

/// One transfer of the point, resolved.
struct Transfer {
    /// The instance's index.
    k: usize,
    call: Call,
    /// The value references (prepared on instance `k`).
    refs: PreparedRefs,
    /// The slots, `refs`' length long, inside the slot vector.
    slots: Range<usize>,
}

/// The transfers of a Gauss-Seidel point in their order, with the rule proved for it.
pub(crate) struct ProvenPoint {
    transfers: Vec<Transfer>,
    /// Each instance's component when the point was proved: it runs with the same ones.
    components: Vec<Component>,
    /// The length of the slot vector the slots were checked against.
    slot_count: usize,
}

impl std::fmt::Debug for ProvenPoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProvenPoint")
            .field("transfers", &self.transfers.len())
            .finish_non_exhaustive()
    }
}

impl ProvenPoint {
    /// The point of `ops` (each `(k, Some(direct))`, or `(k, None)` for an exchange that is
    /// not one direct Real transfer), if every one is direct, its slots lie in `slot_count`
    /// slots, and each instance's rule allows its transfers in this order from the start of
    /// a step. `None` leaves the point to the checked loop.
    pub(crate) fn prove<'a>(
        ops: impl IntoIterator<Item = (usize, Option<&'a DirectReals>)>,
        instances: &[Instance],
        slot_count: usize,
    ) -> Option<Self> {
        let mut transfers = Vec::new();
        for (k, direct) in ops {
            let d = direct?;
            let instance = instances.get(k)?;
            let fits = d.slots.end <= slot_count && d.slots.len() == d.refs.refs().len();
            if !fits || d.refs.refs().is_empty() {
                return None;
            }
            let (get_real, set_real) = instance.real_entry_points();
            transfers.push(Transfer {
                k,
                call: if d.get {
                    Call::Get(get_real)
                } else {
                    Call::Set(set_real)
                },
                refs: d.refs.clone(),
                slots: d.slots.clone(),
            });
        }
        for (k, instance) in instances.iter().enumerate() {
            let own = transfers.iter().filter(|t| t.k == k);
            let sequence = own.map(|t| (matches!(t.call, Call::Get(_)), &t.refs));
            if !instance.rule_allows_sequence(sequence) {
                return None;
            }
        }
        Some(ProvenPoint {
            transfers,
            components: instances.iter().map(Instance::component).collect(),
            slot_count,
        })
    }

    /// Runs the point between `instances` and the slots `numbers`; `Ok(false)` (nothing
    /// done) when they are not as proved: an instance not at the start of a step, another
    /// instance or slot vector. Then the checked loop decides, with its messages.
    #[inline]
    pub(crate) fn run(&self, instances: &mut [Instance], numbers: &mut [f64]) -> Result<bool> {
        let same = instances.len() == self.components.len()
            && numbers.len() == self.slot_count
            && instances
                .iter()
                .zip(&self.components)
                .all(|(i, c)| i.component() == *c && i.at_step_start());
        if !same {
            return Ok(false);
        }
        let base = numbers.as_mut_ptr();
        for t in &self.transfers {
            let (refs, n) = (t.refs.refs().as_ptr(), t.refs.refs().len());
            let component = self.components[t.k];
            // SAFETY: `component` is instance `k`'s live component (checked above), whose
            // binary stays loaded while the instance lives; `refs` holds `n` references;
            // `slots` has `n` elements and ends inside `numbers` (checked when proved, and
            // `numbers` has the length it had then), so `base + slots.start` points to `n`
            // f64 of `numbers`, which nothing else borrows during the call.
            let status = unsafe {
                let values = base.add(t.slots.start);
                match t.call {
                    Call::Get(get_real) => get_real(component, refs, n, values),
                    Call::Set(set_real) => set_real(component, refs, n, values),
                }
            };
            let instance = &mut instances[t.k];
            if let Call::Set(_) = t.call {
                instance.note_proven_set(&t.refs);
            }
            if status != RAW_OK {
                let function = match t.call {
                    Call::Get(_) => "fmi2GetReal",
                    Call::Set(_) => "fmi2SetReal",
                };
                instance.check_ok(function, status)?;
            }
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;
    use std::sync::Arc;

    use super::ProvenPoint;
    use crate::exchange::DirectReals;
    use crate::model_description::BaseType;
    use crate::{Binary, Error, Fmu, Instance, InstanceState};

    /// The test-fixture FMU `stem` (linear_lag: y depends on no input; linear_gain: y = d u
    /// depends on u, d = 2), instantiated with its model structure and in stepComplete.
    fn fixture(dir: &Path, stem: &str) -> Instance {
        let root = dir.join(stem);
        let xml = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/fixtures")
            .join(stem)
            .join("modelDescription.xml");
        let bin = root.join("binaries/linux64");
        std::fs::create_dir_all(&bin).unwrap();
        std::fs::copy(xml, root.join("modelDescription.xml")).unwrap();
        let fmu_binary =
            Path::new(env!("DUALV_HARNESS_FIXTURE_BIN_DIR")).join(format!("{stem}.so"));
        let fmu = Fmu::open(&root).unwrap();
        std::fs::copy(fmu_binary, fmu.binary_path()).unwrap();
        let binary = Arc::new(Binary::load(&fmu.binary_path()).unwrap());
        let md = &fmu.model_description;
        let mut instance =
            Instance::instantiate(binary, stem, &md.guid, &fmu.resource_uri(), false, false)
                .unwrap();
        instance.use_model_structure(md);
        instance.setup_experiment(None, 0.0, None).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
        instance
    }

    /// A direct Real transfer of `refs` on `instance` to or from `slots`.
    fn direct(
        instance: &Instance,
        get: bool,
        refs: &[u32],
        slots: std::ops::Range<usize>,
    ) -> DirectReals {
        DirectReals {
            refs: instance.prepare(BaseType::Real, refs),
            slots,
            get,
        }
    }

    /// The Gauss-Seidel point of a gain: set u from slot 0, read y into slot 1.
    fn gain_point(gain: &Instance) -> [DirectReals; 2] {
        [
            direct(gain, false, &[0], 0..1),
            direct(gain, true, &[1], 1..2),
        ]
    }

    /// A point the rule allows is proved; it reads what the checked calls read, and notes
    /// its Set for the rule as they do (the parameter d may no longer be read).
    #[test]
    fn issue_13_a_proven_point_transfers_as_the_checked_calls_do() {
        let dir = tempfile::tempdir().unwrap();
        let mut instances = [fixture(dir.path(), "linear_gain")];
        let ops = gain_point(&instances[0]);
        let point = ProvenPoint::prove(ops.iter().map(|d| (0, Some(d))), &instances, 2).unwrap();
        let mut numbers = [3.0, f64::NAN];
        assert!(point.run(&mut instances, &mut numbers).unwrap());
        let other = tempfile::tempdir().unwrap();
        let mut checked = fixture(other.path(), "linear_gain");
        checked.set_real(&[0], &[3.0]).unwrap();
        let mut y = [f64::NAN];
        checked.get_real(&[1], &mut y).unwrap();
        assert_eq!(numbers[1], y[0]);
        assert_eq!(y[0], 6.0);
        let d_read = instances[0].get_real(&[5], &mut y);
        assert!(
            matches!(d_read, Err(Error::CallSequence { .. })),
            "{d_read:?}"
        );
        // Not at the start of a step any more: the point is left to the checked loop.
        numbers[1] = f64::NAN;
        assert!(!point.run(&mut instances, &mut numbers).unwrap());
        assert!(numbers[1].is_nan());
        instances[0].do_step(0.0, 0.1).unwrap();
        assert!(point.run(&mut instances, &mut numbers).unwrap());
        instances[0].do_step(0.1, 0.1).unwrap();
        assert!(
            !point.run(&mut instances, &mut [3.0, 0.0, 0.0]).unwrap(),
            "another slot vector"
        );
        assert!(point.run(&mut instances, &mut numbers).unwrap());
    }

    /// What is not proved: a Get the rule refuses after a Set of the same point (the lag's
    /// y does not depend on u; the gain's parameter d depends on nothing), an exchange
    /// that is not one direct transfer, slots outside the vector or of another length.
    #[test]
    fn issue_13_what_the_rule_or_the_slots_refuse_is_not_proved() {
        let dir = tempfile::tempdir().unwrap();
        let lag = [fixture(dir.path(), "linear_lag")];
        let gain = [fixture(dir.path(), "linear_gain")];
        let prove = |instances: &[Instance], ops: &[DirectReals], slots: usize| {
            ProvenPoint::prove(ops.iter().map(|d| (0, Some(d))), instances, slots).is_some()
        };
        assert!(!prove(&lag, &gain_point(&lag[0]), 2));
        assert!(prove(&gain, &gain_point(&gain[0]), 2));
        let d_after_u = [
            direct(&gain[0], false, &[0], 0..1),
            direct(&gain[0], true, &[5], 1..2),
        ];
        assert!(!prove(&gain, &d_after_u, 2));
        let d_before_u = [
            direct(&gain[0], true, &[5], 1..2),
            direct(&gain[0], false, &[0], 0..1),
        ];
        assert!(prove(&gain, &d_before_u, 2));
        assert!(
            !prove(&gain, &gain_point(&gain[0]), 1),
            "slot 1 outside one slot"
        );
        let short = [direct(&gain[0], true, &[1, 5], 0..1)];
        assert!(!prove(&gain, &short, 2));
        let mut integer = direct(&gain[0], true, &[0], 0..1);
        integer.refs = gain[0].prepare(BaseType::Integer, &[0]);
        assert!(!prove(&gain, &[integer], 2), "a Get prepared as Integer");
        let ops = gain_point(&gain[0]);
        let general = [(0, Some(&ops[0])), (0, None)];
        assert!(ProvenPoint::prove(general, &gain, 2).is_none());
    }

    /// Issue 13: the rule proved for a sequence is the one the checked calls apply, call by
    /// call: every sequence of up to three transfers (Set u, Get y, Get d, Get y and d) on
    /// both fixtures, from the start of a step.
    #[test]
    fn issue_13_the_proved_rule_is_the_checked_calls_rule() {
        let dir = tempfile::tempdir().unwrap();
        let alphabet: [(bool, &[u32]); 4] =
            [(false, &[0]), (true, &[1]), (true, &[5]), (true, &[1, 5])];
        for stem in ["linear_lag", "linear_gain"] {
            let mut instance = fixture(dir.path(), stem);
            let mut t = 0.0;
            for length in 1..=3u32 {
                for code in 0..4usize.pow(length) {
                    let sequence: Vec<(bool, &[u32])> = (0..length)
                        .map(|i| alphabet[code / 4usize.pow(i) % 4])
                        .collect();
                    let prepared: Vec<_> = sequence
                        .iter()
                        .map(|(get, refs)| (*get, instance.prepare(BaseType::Real, refs)))
                        .collect();
                    let proved =
                        instance.rule_allows_sequence(prepared.iter().map(|(g, r)| (*g, r)));
                    let mut checked = true;
                    for (get, refs) in &sequence {
                        let mut values = vec![1.0; refs.len()];
                        let result = if *get {
                            instance.get_real(refs, &mut values)
                        } else {
                            instance.set_real(refs, &values)
                        };
                        checked &= result.is_ok();
                    }
                    assert_eq!(proved, checked, "{stem}: {sequence:?}");
                    assert_eq!(instance.state(), InstanceState::StepComplete);
                    instance.do_step(t, 0.1).unwrap();
                    t += 0.1;
                }
            }
        }
    }

    /// An FMU that fails a call of a proven point fails the run as a checked call would:
    /// the error names the function, and the instance is in the Error state.
    #[test]
    fn issue_13_an_fmu_error_in_a_proven_point_is_the_instances_error() {
        let dir = tempfile::tempdir().unwrap();
        let mut lag = [fixture(dir.path(), "linear_lag")];
        // Value reference 99 is no variable: the fixture answers fmi2Error.
        let ops = [direct(&lag[0], true, &[99], 0..1)];
        let point = ProvenPoint::prove(ops.iter().map(|d| (0, Some(d))), &lag, 1).unwrap();
        match point.run(&mut lag, &mut [0.0]) {
            Err(Error::FmiCall { function, .. }) => assert_eq!(function, "fmi2GetReal"),
            other => panic!("expected the FMU's error, got {other:?}"),
        }
        assert_eq!(lag[0].state(), InstanceState::Error);
    }
}
