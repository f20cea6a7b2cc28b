//! The master's transfers, as the plan lays them out: per component and group, one
//! batched Get or Set per base type between the instance and the value slots, with buffers
//! allocated once.
use std::ops::Range;

use crate::instance::{Instance, PreparedRefs};
use crate::model_description::BaseType;
use crate::plan::{type_rank, ComponentPlan, Transfer};
use crate::Result;

/// The values the master holds at a communication point, one per slot.
#[derive(Debug, Clone, Default)]
pub(crate) struct Values {
    /// Numbers (Integers, Booleans and Enumerations as f64).
    pub numbers: Vec<f64>,
    /// Whether a slot holds a value yet (read, a start value, or from the input file).
    pub known: Vec<bool>,
    /// Strings (only String slots are used).
    pub texts: Vec<String>,
}

impl Values {
    pub fn new(slots: usize, initial: &[(usize, f64)]) -> Self {
        let mut values = Values {
            numbers: vec![0.0; slots],
            known: vec![false; slots],
            texts: vec![String::new(); slots],
        };
        for &(slot, value) in initial {
            values.numbers[slot] = value;
            values.known[slot] = true;
        }
        values
    }
}

/// A set input's source: slot, factor, offset (the unit conversion, applied to Reals
/// only).
type Source = (usize, f64, f64);

/// A base type as the master moves it: through the f64 slots, with the instance's batched
/// Get and Set of that type.
trait Exchanged: Copy + Default {
    fn to_store(self) -> f64;
    fn from_store(value: f64, factor: f64, offset: f64) -> Self;
    const BASE_TYPE: BaseType;
    fn get(instance: &mut Instance, refs: &PreparedRefs, values: &mut [Self]) -> Result<()>;
    fn set(instance: &mut Instance, refs: &PreparedRefs, values: &[Self]) -> Result<()>;
    /// [`Exchanged::get`] straight into the slots, for a type stored as it is (Real);
    /// `None` for the others.
    fn get_stored(_: &mut Instance, _: &PreparedRefs, _: &mut [f64]) -> Option<Result<()>> {
        None
    }
    /// [`Exchanged::set`] straight from the slots, as [`Exchanged::get_stored`].
    fn set_stored(_: &mut Instance, _: &PreparedRefs, _: &[f64]) -> Option<Result<()>> {
        None
    }
}

impl Exchanged for f64 {
    fn to_store(self) -> f64 {
        self
    }
    fn from_store(value: f64, factor: f64, offset: f64) -> Self {
        // A connection without conversion passes the value's bits as they are, as the
        // direct path does (1 * -0.0 + 0.0 would be +0.0).
        if factor == 1.0 && offset == 0.0 {
            return value;
        }
        factor * value + offset
    }
    const BASE_TYPE: BaseType = BaseType::Real;
    #[inline(always)]
    fn get(instance: &mut Instance, refs: &PreparedRefs, values: &mut [Self]) -> Result<()> {
        instance.get_real_prepared(refs, values)
    }
    #[inline(always)]
    fn set(instance: &mut Instance, refs: &PreparedRefs, values: &[Self]) -> Result<()> {
        instance.set_real_prepared(refs, values)
    }
    #[inline(always)]
    fn get_stored(i: &mut Instance, refs: &PreparedRefs, s: &mut [f64]) -> Option<Result<()>> {
        Some(Self::get(i, refs, s))
    }
    #[inline(always)]
    fn set_stored(i: &mut Instance, refs: &PreparedRefs, s: &[f64]) -> Option<Result<()>> {
        Some(Self::set(i, refs, s))
    }
}

impl Exchanged for i32 {
    fn to_store(self) -> f64 {
        f64::from(self)
    }
    fn from_store(value: f64, _: f64, _: f64) -> Self {
        value as i32
    }
    const BASE_TYPE: BaseType = BaseType::Integer;
    fn get(instance: &mut Instance, refs: &PreparedRefs, values: &mut [Self]) -> Result<()> {
        instance.get_integer(refs.refs(), values)
    }
    fn set(instance: &mut Instance, refs: &PreparedRefs, values: &[Self]) -> Result<()> {
        instance.set_integer(refs.refs(), values)
    }
}

impl Exchanged for bool {
    fn to_store(self) -> f64 {
        if self {
            1.0
        } else {
            0.0
        }
    }
    fn from_store(value: f64, _: f64, _: f64) -> Self {
        value != 0.0
    }
    const BASE_TYPE: BaseType = BaseType::Boolean;
    fn get(instance: &mut Instance, refs: &PreparedRefs, values: &mut [Self]) -> Result<()> {
        instance.get_boolean(refs.refs(), values)
    }
    fn set(instance: &mut Instance, refs: &PreparedRefs, values: &[Self]) -> Result<()> {
        instance.set_boolean(refs.refs(), values)
    }
}

/// One batched transfer of one base type: value references (prepared on the instance),
/// what each is read into or written from (`L`: a slot for reads, a [`Source`] for
/// writes), and a buffer.
struct Batch<T, L> {
    refs: PreparedRefs,
    links: Vec<L>,
    buf: Vec<T>,
    /// Sets: every source is known; Gets: every slot has been read (true from the first
    /// exchange on: no more checks, no more marks).
    all_known: bool,
    /// The slots, when they are one ascending range without unit conversion: a type stored
    /// as it is (Real: [`Exchanged::get_stored`]) then moves with no buffer and no copy.
    direct: Option<Range<usize>>,
}

/// What a link says about its slot, for [`Batch::direct`].
trait Link {
    fn slot(&self) -> usize;
    /// Whether the value moves unconverted.
    fn as_is(&self) -> bool;
}

impl Link for usize {
    fn slot(&self) -> usize {
        *self
    }
    fn as_is(&self) -> bool {
        true
    }
}

impl Link for Source {
    fn slot(&self) -> usize {
        self.0
    }
    fn as_is(&self) -> bool {
        self.1 == 1.0 && self.2 == 0.0
    }
}

/// The one range of slots `links` moves as they are, if it is one.
fn direct_range<L: Link>(links: &[L]) -> Option<Range<usize>> {
    let first = links.first()?.slot();
    let in_range = links
        .iter()
        .enumerate()
        .all(|(i, l)| l.slot() == first + i && l.as_is());
    in_range.then(|| first..first + links.len())
}

impl<T: Exchanged, L: Link> Batch<T, L> {
    /// The transfers `(value reference, link)` of `T`'s base type, prepared on `instance`.
    fn new(instance: &Instance, transfers: Vec<(u32, L)>) -> Self {
        let (refs, links): (Vec<u32>, Vec<L>) = transfers.into_iter().unzip();
        Batch {
            refs: instance.prepare(T::BASE_TYPE, &refs),
            buf: vec![T::default(); links.len()],
            direct: direct_range(&links),
            links,
            all_known: false,
        }
    }
}

impl<T, L> Batch<T, L> {
    /// The references and the one range of slots, if the batch moves straight between
    /// them now (see [`DirectReals`]): an ascending range without conversion, and every
    /// slot read (Gets) or every source known (Sets).
    fn ready_direct(&self) -> Option<(&PreparedRefs, Range<usize>)> {
        let slots = self
            .direct
            .clone()
            .filter(|r| self.all_known && !r.is_empty())?;
        Some((&self.refs, slots))
    }
}

impl<T: Exchanged> Batch<T, usize> {
    /// Reads the outputs into their slots.
    #[inline(always)]
    fn get(&mut self, instance: &mut Instance, values: &mut Values) -> Result<()> {
        if self.links.is_empty() {
            return Ok(());
        }
        let direct = self.direct.clone();
        let refs = &self.refs;
        match direct.and_then(|range| T::get_stored(instance, refs, &mut values.numbers[range])) {
            Some(done) => done?,
            None => {
                T::get(instance, &self.refs, &mut self.buf)?;
                for (s, v) in self.links.iter().zip(&self.buf) {
                    values.numbers[*s] = v.to_store();
                }
            }
        }
        // A slot once known stays known.
        if !self.all_known {
            for s in &self.links {
                values.known[*s] = true;
            }
            self.all_known = true;
        }
        Ok(())
    }
}

impl<T: Exchanged> Batch<T, Source> {
    /// Sets the inputs whose sources are known (all of them after the first exchange); an
    /// input whose source is not yet known keeps its own start value.
    #[inline(always)]
    fn set(&mut self, instance: &mut Instance, values: &Values) -> Result<()> {
        if self.links.is_empty() {
            return Ok(());
        }
        if let (true, Some(range)) = (self.all_known, &self.direct) {
            let stored = &values.numbers[range.clone()];
            if let Some(done) = T::set_stored(instance, &self.refs, stored) {
                return done;
            }
        }
        for (b, (s, factor, offset)) in self.buf.iter_mut().zip(&self.links) {
            *b = T::from_store(values.numbers[*s], *factor, *offset);
        }
        if !self.all_known {
            self.all_known = self.links.iter().all(|x| values.known[x.0]);
        }
        if self.all_known {
            return T::set(instance, &self.refs, &self.buf);
        }
        for ((r, x), b) in self.refs.refs().iter().zip(&self.links).zip(&self.buf) {
            if values.known[x.0] {
                let one = instance.prepare(T::BASE_TYPE, &[*r]);
                T::set(instance, &one, &[*b])?;
            }
        }
        Ok(())
    }
}

/// Batched reads of one group of outputs into the slots, per base type.
struct Gets {
    real: Batch<f64, usize>,
    integer: Batch<i32, usize>,
    boolean: Batch<bool, usize>,
    /// String outputs (recorded only): value references and slots.
    string: (Vec<u32>, Vec<usize>),
    /// Whether only Reals are read (the usual case: one batch, nothing else to look at).
    reals_only: bool,
}

/// The `(value reference, link)` of the transfers of each base type (Enumerations with
/// the Integers), in order: Real, Integer, Boolean, String.
fn by_type<L>(transfers: &[Transfer], link: impl Fn(&Transfer) -> L) -> [Vec<(u32, L)>; 4] {
    let mut split: [Vec<(u32, L)>; 4] = Default::default();
    for t in transfers {
        split[type_rank(t.base_type)].push((t.value_reference, link(t)));
    }
    split
}

impl Gets {
    fn new(instance: &Instance, transfers: &[Transfer]) -> Self {
        let [real, integer, boolean, string] = by_type(transfers, |t| t.slot);
        let reals_only = integer.is_empty() && boolean.is_empty() && string.is_empty();
        Gets {
            real: Batch::new(instance, real),
            integer: Batch::new(instance, integer),
            boolean: Batch::new(instance, boolean),
            string: string.into_iter().unzip(),
            reals_only,
        }
    }

    fn is_empty(&self) -> bool {
        self.real.links.is_empty()
            && self.integer.links.is_empty()
            && self.boolean.links.is_empty()
            && self.string.0.is_empty()
    }

    /// The Real batch's [`Batch::ready_direct`], if the group reads Reals only.
    fn ready_direct(&self) -> Option<(&PreparedRefs, Range<usize>)> {
        self.reals_only.then(|| self.real.ready_direct())?
    }

    #[inline(always)]
    fn run(&mut self, instance: &mut Instance, values: &mut Values) -> Result<()> {
        if self.reals_only {
            return self.real.get(instance, values);
        }
        self.real.get(instance, values)?;
        self.integer.get(instance, values)?;
        self.boolean.get(instance, values)?;
        if !self.string.0.is_empty() {
            let texts = instance.get_string(&self.string.0)?;
            for (slot, text) in self.string.1.iter().zip(texts) {
                values.texts[*slot] = text;
                values.known[*slot] = true;
            }
        }
        Ok(())
    }
}

/// Batched writes of one group of inputs from the slots, per base type.
struct Sets {
    real: Batch<f64, Source>,
    integer: Batch<i32, Source>,
    boolean: Batch<bool, Source>,
    /// Whether only Reals are set.
    reals_only: bool,
}

impl Sets {
    fn new(instance: &Instance, transfers: &[Transfer]) -> Self {
        // The plan drives no String input (the system refuses such connections).
        let [real, integer, boolean, _] = by_type(transfers, |t| (t.slot, t.factor, t.offset));
        let reals_only = integer.is_empty() && boolean.is_empty();
        Sets {
            real: Batch::new(instance, real),
            integer: Batch::new(instance, integer),
            boolean: Batch::new(instance, boolean),
            reals_only,
        }
    }

    fn is_empty(&self) -> bool {
        self.real.links.is_empty() && self.integer.links.is_empty() && self.boolean.links.is_empty()
    }

    /// The Real batch's [`Batch::ready_direct`], if the group writes Reals only.
    fn ready_direct(&self) -> Option<(&PreparedRefs, Range<usize>)> {
        self.reals_only.then(|| self.real.ready_direct())?
    }

    #[inline(always)]
    fn run(&mut self, instance: &mut Instance, values: &Values) -> Result<()> {
        if self.reals_only {
            return self.real.set(instance, values);
        }
        self.real.set(instance, values)?;
        self.integer.set(instance, values)?;
        self.boolean.set(instance, values)
    }
}

/// A group whose transfers are one batched Real Get or Set between the instance and one
/// ascending range of slots, without unit conversion (every source known, for a Set):
/// what most exchanges are once the first communication point is past. The master runs
/// these without the per-type dispatch of [`Exchange::run`]; the instance's checks (its
/// state, the Get-after-Set rule) are the same.
#[derive(Debug, Clone)]
pub(crate) struct DirectReals {
    /// The value references, prepared on the instance.
    pub refs: PreparedRefs,
    /// The slots they are read into or written from.
    pub slots: Range<usize>,
    /// A Get (else a Set).
    pub get: bool,
}

/// One group of an [`Exchange`]'s transfers (see [`ComponentPlan`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Group {
    /// The outputs that depend on no driven input.
    FreeOutputs,
    /// The inputs that feed through to some output.
    FedInputs,
    /// The outputs that depend on them.
    FedOutputs,
    /// The inputs that feed through to no output.
    OtherInputs,
}

/// The transfers between one instance and the slots (see [`ComponentPlan`]).
pub(crate) struct Exchange {
    free_outputs: Gets,
    fed_outputs: Gets,
    fed_inputs: Sets,
    other_inputs: Sets,
}

impl Exchange {
    /// The transfers of `plan`, prepared on its `instance` (after its model structure is
    /// declared).
    pub fn new(plan: &ComponentPlan, instance: &Instance) -> Self {
        Exchange {
            free_outputs: Gets::new(instance, &plan.free_outputs),
            fed_outputs: Gets::new(instance, &plan.fed_outputs),
            fed_inputs: Sets::new(instance, &plan.fed_inputs),
            other_inputs: Sets::new(instance, &plan.other_inputs),
        }
    }

    /// Every read output (no Set since the last step).
    pub fn get_all(&mut self, instance: &mut Instance, values: &mut Values) -> Result<()> {
        self.free_outputs.run(instance, values)?;
        self.fed_outputs.run(instance, values)
    }

    /// Every driven input.
    pub fn set_all(&mut self, instance: &mut Instance, values: &Values) -> Result<()> {
        self.fed_inputs.run(instance, values)?;
        self.other_inputs.run(instance, values)
    }

    /// `group` as one direct Real transfer, if it is one now (see [`DirectReals`]).
    pub fn direct_reals(&self, group: Group) -> Option<DirectReals> {
        let (ready, get) = match group {
            Group::FreeOutputs => (self.free_outputs.ready_direct(), true),
            Group::FedOutputs => (self.fed_outputs.ready_direct(), true),
            Group::FedInputs => (self.fed_inputs.ready_direct(), false),
            Group::OtherInputs => (self.other_inputs.ready_direct(), false),
        };
        let (refs, slots) = ready?;
        Some(DirectReals {
            refs: refs.clone(),
            slots,
            get,
        })
    }

    /// Whether `group` has no transfer (running it does nothing).
    pub fn is_empty(&self, group: Group) -> bool {
        match group {
            Group::FreeOutputs => self.free_outputs.is_empty(),
            Group::FedInputs => self.fed_inputs.is_empty(),
            Group::FedOutputs => self.fed_outputs.is_empty(),
            Group::OtherInputs => self.other_inputs.is_empty(),
        }
    }

    /// The transfers of `group`. Gauss-Seidel at a communication point runs, per
    /// component in the order, the outputs that depend on no driven input, then the
    /// feedthrough inputs (their sources were exchanged earlier in the order), then the
    /// outputs that depend on them; the other inputs once every component has been read.
    #[inline(always)]
    pub fn run(
        &mut self,
        group: Group,
        instance: &mut Instance,
        values: &mut Values,
    ) -> Result<()> {
        match group {
            Group::FreeOutputs => self.free_outputs.run(instance, values),
            Group::FedInputs => self.fed_inputs.run(instance, values),
            Group::FedOutputs => self.fed_outputs.run(instance, values),
            Group::OtherInputs => self.other_inputs.run(instance, values),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{direct_range, Exchanged};

    #[test]
    fn values_are_stored_as_they_are_and_converted_only_with_a_unit() {
        let same = |v: f64| f64::from_store(v, 1.0, 0.0).to_bits() == v.to_bits();
        assert!(same(-0.0));
        assert!(same(f64::from_bits(0x7ff8_0000_0000_0001)));
        assert!(same(-1.5e-310));
        assert_eq!(f64::from_store(2500.0, 0.001, 0.0), 2.5);
        assert_eq!(f64::from_store(25.0, 1.0, 273.15), 298.15);
        // Read into a slot as they are (a Real's buffered path, taken when a batch's slots
        // are not one range, which the plan does not lay out today).
        assert_eq!((-2.5f64).to_store().to_bits(), (-2.5f64).to_bits());
        assert_eq!((-7i32).to_store(), -7.0);
        assert_eq!((true.to_store(), false.to_store()), (1.0, 0.0));
    }

    #[test]
    fn only_an_ascending_unconverted_run_of_slots_is_moved_directly() {
        assert_eq!(direct_range::<usize>(&[]), None);
        assert_eq!(direct_range(&[7usize, 8, 9]), Some(7..10));
        assert_eq!(direct_range(&[7usize, 9]), None);
        assert_eq!(direct_range(&[8usize, 7]), None);
        assert_eq!(direct_range(&[(3, 1.0, 0.0), (4, 1.0, -0.0)]), Some(3..5));
        assert_eq!(direct_range(&[(3, 1.0, 0.0), (4, 0.001, 0.0)]), None);
        assert_eq!(direct_range(&[(3, 1.0, 273.15), (4, 1.0, 0.0)]), None);
        assert_eq!(direct_range(&[(3, 1.0, 0.0), (5, 1.0, 0.0)]), None);
    }
}
