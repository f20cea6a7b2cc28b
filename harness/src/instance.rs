//! One FMU instance behind a safe API that follows the FMI 2.0 CS state machine, turns
//! statuses into errors with what the FMU logged, and enforces the harness rule on reads
//! after writes:
//!
//! A Get after a Set on the same instance before its next step is allowed only for outputs
//! whose declared dependencies (`<ModelStructure><Outputs>`) include an input set since the
//! last step: exactly the outputs the standard requires the FMU to recompute from the new
//! inputs. Every other Get after a Set is refused, so that no recorded value depends on
//! when an FMU happens to evaluate its inputs. Without a model structure
//! ([`Instance::use_model_structure`]) no output is known to depend on anything and every
//! Get after a Set is refused.
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::NonNull;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use dualv_fmi2_abi::{fmi2GetRealTYPE, fmi2SetRealTYPE};

use crate::binary::{self, Binary, CallbackFunctions, LogEnvironment, RawStatus, Status};
use crate::model_description::{BaseType, Causality, ModelDescription};
use crate::{Error, Result};

/// The value-reference space of a base type (Enumerations share the Integers').
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Space {
    Real,
    Integer,
    Boolean,
    String,
}

impl Space {
    fn of(t: BaseType) -> Self {
        match t {
            BaseType::Real => Space::Real,
            BaseType::Integer | BaseType::Enumeration => Space::Integer,
            BaseType::Boolean => Space::Boolean,
            BaseType::String => Space::String,
        }
    }
}

/// Largest value reference looked up through a dense table; sparser FMUs are searched.
const MAX_DENSE_VR: u32 = 1 << 16;

/// Where each (space, value reference) of a sorted list is: a dense table per space when
/// the references are small (the usual case; masters look them up at every Get and Set of
/// every step), else a binary search.
#[derive(Debug)]
enum Positions {
    /// Per space, position + 1 by value reference (0: not in the list).
    Dense([Vec<u32>; 4]),
    /// The list itself, searched.
    Sorted(Vec<(Space, u32)>),
}

impl Default for Positions {
    fn default() -> Self {
        Positions::Sorted(Vec::new())
    }
}

impl Positions {
    /// `sorted` must be sorted and free of duplicates.
    fn new(sorted: Vec<(Space, u32)>) -> Self {
        let small = sorted.iter().all(|&(_, r)| r <= MAX_DENSE_VR);
        if !small || u32::try_from(sorted.len()).is_err() {
            return Positions::Sorted(sorted);
        }
        let mut dense: [Vec<u32>; 4] = Default::default();
        for (i, &(space, r)) in sorted.iter().enumerate() {
            let table = &mut dense[space as usize];
            if table.len() <= r as usize {
                table.resize(r as usize + 1, 0);
            }
            // Fits: the length was checked above.
            table[r as usize] = i as u32 + 1;
        }
        Positions::Dense(dense)
    }

    #[inline]
    fn find(&self, space: Space, r: u32) -> Option<usize> {
        match self {
            Positions::Dense(dense) => match dense[space as usize].get(r as usize) {
                Some(&p) if p > 0 => Some(p as usize - 1),
                _ => None,
            },
            Positions::Sorted(sorted) => sorted.binary_search(&(space, r)).ok(),
        }
    }
}

/// Which inputs were set since the last step, and which outputs may then be read: the
/// declared direct feedthrough of the model structure, as bit sets over the inputs.
#[derive(Debug, Default)]
struct Feedthrough {
    /// Inputs, sorted by (space, value reference): bit i of a mask is the i-th.
    inputs: Positions,
    /// Outputs, sorted by (space, value reference), with their name.
    outputs: Vec<(Space, u32, String)>,
    /// The inputs each output depends on directly: `words` bit-set words per output, in
    /// the order of `outputs` (one flat table: the check runs at every Get after a Set).
    masks: Vec<u64>,
    /// Words per bit set.
    words: usize,
    /// Where each output is in `outputs`.
    output_positions: Positions,
    /// Inputs set since the last step (bit set over `inputs`).
    set_inputs: Vec<u64>,
    /// Something other than a declared input was set since the last step (a tunable
    /// parameter, or any variable when no model structure is known).
    set_other: bool,
    /// Anything was set since the last step.
    any_set: bool,
    /// Reads allowed before, with the inputs set then: a master repeats the same batches
    /// every step, so each is checked once per pattern of set inputs, not per value
    /// reference at every step.
    approved: Vec<Approval>,
    /// Unique per table built from a model structure (0: none), so that a
    /// [`PreparedRefs`] is used only with the table it was looked up in.
    id: u64,
}

/// Ids of the [`Feedthrough`] tables built so far.
static FEEDTHROUGH_IDS: AtomicU64 = AtomicU64::new(1);

/// Value references of one base type, looked up once in an instance's model structure
/// for repeated batched Gets or Sets ([`Instance::prepare`]): a master repeats the same
/// batches at every step, and the harness rule then costs a few bit operations per call
/// instead of a lookup per value reference.
#[derive(Debug, Clone)]
pub struct PreparedRefs {
    space: Space,
    refs: Vec<u32>,
    /// The [`Feedthrough`] table they were looked up in; with another, the full checks run.
    table: u64,
    /// For a Set: the declared inputs among them (bit set over the inputs) ...
    input_bits: Vec<u64>,
    /// ... and whether any of them is not a declared input.
    sets_other: bool,
    /// For a Get: each one's declared dependencies among the inputs, `words` per
    /// reference (none for a reference that is not an output, which is then refused).
    dependencies: Vec<u64>,
    /// With one word per reference, the word they all have, if they all have the same
    /// (outputs that depend on the same inputs, the usual batch): one test instead of
    /// one per reference.
    common_dependency: Option<u64>,
}

impl PreparedRefs {
    /// The value references.
    pub fn refs(&self) -> &[u32] {
        &self.refs
    }
}

/// A batch of reads found allowed after exactly these inputs were set.
#[derive(Debug)]
struct Approval {
    space: Space,
    refs: Vec<u32>,
    set_inputs: Vec<u64>,
}

/// How many approved batches an instance remembers.
const APPROVALS: usize = 8;

impl Feedthrough {
    fn from_model_description(md: &ModelDescription) -> Self {
        let mut inputs: Vec<(Space, u32)> = md
            .model_variables
            .iter()
            .filter(|v| v.causality == Causality::Input)
            .map(|v| (Space::of(v.base_type()), v.value_reference))
            .collect();
        inputs.sort();
        inputs.dedup();
        let words = inputs.len().div_ceil(64);
        let mut outputs: Vec<(Space, u32, String, Vec<u64>)> = Vec::new();
        for (position, v) in md.model_variables.iter().enumerate() {
            if v.causality != Causality::Output {
                continue;
            }
            let mut mask = vec![0u64; words];
            for d in md.output_input_dependencies(position) {
                let dv = &md.model_variables[d];
                if let Ok(i) =
                    inputs.binary_search(&(Space::of(dv.base_type()), dv.value_reference))
                {
                    mask[i / 64] |= 1 << (i % 64);
                }
            }
            outputs.push((
                Space::of(v.base_type()),
                v.value_reference,
                v.name.clone(),
                mask,
            ));
        }
        outputs.sort_by_key(|a| (a.0, a.1));
        outputs.dedup_by_key(|a| (a.0, a.1));
        let output_positions = Positions::new(outputs.iter().map(|o| (o.0, o.1)).collect());
        let masks = outputs.iter().flat_map(|o| o.3.iter().copied()).collect();
        let outputs = outputs.into_iter().map(|(s, r, n, _)| (s, r, n)).collect();
        Feedthrough {
            inputs: Positions::new(inputs),
            outputs,
            output_positions,
            masks,
            words,
            set_inputs: vec![0; words],
            set_other: false,
            any_set: false,
            approved: Vec::new(),
            id: FEEDTHROUGH_IDS.fetch_add(1, Ordering::Relaxed),
        }
    }

    /// Looks `refs` up once, for [`Feedthrough::note_prepared`] and
    /// [`Feedthrough::allows_prepared`].
    fn prepare(&self, space: Space, refs: &[u32]) -> PreparedRefs {
        let mut input_bits = vec![0u64; self.words];
        let mut sets_other = false;
        for &r in refs {
            match self.inputs.find(space, r) {
                Some(i) => input_bits[i / 64] |= 1 << (i % 64),
                None => sets_other = true,
            }
        }
        let dependencies: Vec<u64> = refs
            .iter()
            .flat_map(|&r| {
                let at = self.output_positions.find(space, r);
                let mask = at.and_then(|i| self.masks.get(i * self.words..(i + 1) * self.words));
                let none = [0].repeat(self.words);
                mask.map_or(none, <[u64]>::to_vec)
            })
            .collect();
        let common_dependency = match dependencies.split_first() {
            Some((first, rest)) if self.words == 1 && rest.iter().all(|m| m == first) => {
                Some(*first)
            }
            _ => None,
        };
        PreparedRefs {
            space,
            refs: refs.to_vec(),
            table: self.id,
            input_bits,
            sets_other,
            dependencies,
            common_dependency,
        }
    }

    /// [`Feedthrough::note_set`] of prepared references.
    #[inline]
    fn note_prepared(&mut self, prepared: &PreparedRefs) {
        if prepared.table != self.id || self.id == 0 {
            return self.note_set(prepared.space, &prepared.refs);
        }
        self.any_set = true;
        self.set_other |= prepared.sets_other;
        match (&mut self.set_inputs[..], &prepared.input_bits[..]) {
            // Up to 64 inputs, the usual case: one word.
            ([w], [b]) => *w |= b,
            (words, bits) => {
                for (w, b) in words.iter_mut().zip(bits) {
                    *w |= b;
                }
            }
        }
    }

    /// Whether every prepared reference may be read now ([`Feedthrough::allows`] of each);
    /// `false` also when they were prepared with another table (then the full check
    /// decides).
    #[inline]
    fn allows_prepared(&self, prepared: &PreparedRefs) -> bool {
        if !self.any_set {
            return true;
        }
        if self.set_other || prepared.table != self.id || self.id == 0 {
            return false;
        }
        match self.set_inputs[..] {
            // Up to 64 inputs, the usual case: one word per output.
            [set] => match prepared.common_dependency {
                Some(m) => m & set != 0,
                None => prepared.dependencies.iter().all(|m| m & set != 0),
            },
            [] => false,
            _ => prepared
                .dependencies
                .chunks(self.words.max(1))
                .all(|m| m.iter().zip(&self.set_inputs).any(|(m, s)| m & s != 0)),
        }
    }

    /// Whether this batch was approved after the same inputs were set (and nothing else).
    fn approved(&self, space: Space, refs: &[u32]) -> bool {
        !self.set_other
            && self
                .approved
                .iter()
                .any(|a| a.space == space && a.refs == refs && a.set_inputs == self.set_inputs)
    }

    /// Remembers an allowed batch (the oldest is forgotten beyond [`APPROVALS`]).
    fn approve(&mut self, space: Space, refs: &[u32]) {
        if self.set_other || refs.len() > 64 {
            return;
        }
        if self.approved.len() == APPROVALS {
            self.approved.remove(0);
        }
        self.approved.push(Approval {
            space,
            refs: refs.to_vec(),
            set_inputs: self.set_inputs.clone(),
        });
    }

    /// The dynamic part as at the start of a step (nothing set), with the same table: to
    /// try a sequence of calls on.
    fn at_step_start(&self) -> Feedthrough {
        Feedthrough {
            words: self.words,
            set_inputs: vec![0; self.words],
            id: self.id,
            ..Feedthrough::default()
        }
    }

    fn clear(&mut self) {
        if self.any_set {
            match &mut self.set_inputs[..] {
                // Up to 64 inputs, the usual case: no call of memset per step.
                [word] => *word = 0,
                words => words.fill(0),
            }
            self.set_other = false;
            self.any_set = false;
        }
    }

    fn note_set(&mut self, space: Space, refs: &[u32]) {
        self.any_set = true;
        for &r in refs {
            match self.inputs.find(space, r) {
                Some(i) => self.set_inputs[i / 64] |= 1 << (i % 64),
                None => self.set_other = true,
            }
        }
    }

    /// Whether `r` may be read now: nothing set since the last step, or an output that
    /// depends on an input set since (the fast path of [`Feedthrough::refusal`]).
    #[inline]
    fn allows(&self, space: Space, r: u32) -> bool {
        if !self.any_set {
            return true;
        }
        if self.set_other {
            return false;
        }
        match self.output_positions.find(space, r) {
            Some(i) => {
                let mask = self.masks.get(i * self.words..(i + 1) * self.words);
                let set = self.set_inputs.iter();
                mask.is_some_and(|m| m.iter().zip(set).any(|(m, s)| m & s != 0))
            }
            None => false,
        }
    }

    /// Why reading `r` now is refused, if it is.
    fn refusal(&self, space: Space, r: u32) -> Option<String> {
        if !self.any_set {
            return None;
        }
        if self.set_other {
            return Some(format!(
                "value reference {r}: a variable that is not a declared input of the model \
                 structure was set on this instance since its last step; nothing is read \
                 before the next step"
            ));
        }
        match self.output_positions.find(space, r) {
            Some(i) => {
                let name = &self.outputs[i].2;
                let mask = &self.masks[i * self.words..(i + 1) * self.words];
                if mask.iter().zip(&self.set_inputs).any(|(m, s)| m & s != 0) {
                    None
                } else {
                    Some(format!(
                        "{name} (value reference {r}) was asked after inputs were set since its \
                         last step, but its declared dependencies include none of them; the \
                         harness reads such outputs before setting inputs (their values must \
                         not depend on when the FMU evaluates its inputs)"
                    ))
                }
            }
            None => Some(format!(
                "value reference {r} is not an output, and a value was set on this instance \
                 since its last step; only outputs that depend on the inputs set may be read \
                 before the next step"
            )),
        }
    }
}

/// The states in which values may be read.
const GETTABLE: [InstanceState; 5] = [
    InstanceState::InitializationMode,
    InstanceState::StepComplete,
    InstanceState::StepFailed,
    InstanceState::Terminated,
    InstanceState::Error,
];

/// The states in which values may be written.
const SETTABLE: [InstanceState; 3] = [
    InstanceState::Instantiated,
    InstanceState::InitializationMode,
    InstanceState::StepComplete,
];

/// fmi2OK as returned across the ABI.
pub(crate) const RAW_OK: RawStatus = 0;

/// How many of an instance's latest log messages are kept for error reports.
const KEPT_MESSAGES: usize = 64;

/// How many of an instance's messages of status fmi2Warning or worse are kept for the
/// run's summary (the first ones; the rest are counted).
const NOTABLE_MESSAGES: usize = 100;

/// One message an FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// The status the FMU gave.
    pub status: Status,
    /// The category.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// What the logger callback collects for one instance.
#[derive(Debug)]
struct LogState {
    echo: bool,
    /// The least status echoed.
    echo_level: Status,
    instance: String,
    pending: Vec<LogRecord>,
    warnings: u64,
    errors: u64,
    /// The first messages of status fmi2Warning or worse.
    notable: Vec<LogRecord>,
    notable_left_off: u64,
}

impl Default for LogState {
    fn default() -> Self {
        LogState {
            echo: false,
            echo_level: Status::Ok,
            instance: String::new(),
            pending: Vec::new(),
            warnings: 0,
            errors: 0,
            notable: Vec::new(),
            notable_left_off: 0,
        }
    }
}

impl LogState {
    fn note(&mut self, record: &LogRecord) {
        match record.status {
            Status::Ok | Status::Discard | Status::Pending => {}
            Status::Warning => self.warnings += 1,
            Status::Error | Status::Fatal | Status::Invalid(_) => self.errors += 1,
        }
        if record.status >= Status::Warning {
            if self.notable.len() < NOTABLE_MESSAGES {
                self.notable.push(record.clone());
            } else {
                self.notable_left_off += 1;
            }
        }
    }
}

/// Called by the C shim with a formatted message; never unwinds into C.
unsafe extern "C" fn log_sink(
    user: *mut c_void,
    _instance_name: *const c_char,
    status: RawStatus,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if user.is_null() {
            return;
        }
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the shim passes NUL-terminated strings valid for this call.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        // SAFETY: `user` is the `Mutex<LogState>` boxed in the `Instance`, which outlives
        // every call the FMU can make on it (FreeInstance is the last).
        let state = unsafe { &*(user as *const Mutex<LogState>) };
        let record = LogRecord {
            status: Status::from_raw(status),
            category: text(category),
            message: text(message),
        };
        let mut state = match state.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        };
        state.note(&record);
        if state.echo && record.status >= state.echo_level {
            eprintln!(
                "[{}] {} {}: {}",
                state.instance, record.status, record.category, record.message
            );
        }
        if state.pending.len() == KEPT_MESSAGES {
            state.pending.remove(0);
        }
        state.pending.push(record);
    }));
}

/// The FMI 2.0 CS states the harness tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InstanceState {
    /// After `fmi2Instantiate` (and `fmi2Reset`).
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    InitializationMode,
    /// Ready for `fmi2DoStep`.
    StepComplete,
    /// The last step was discarded.
    StepFailed,
    /// After `fmi2Terminate`.
    Terminated,
    /// After `fmi2Error`: only FreeInstance and Reset are allowed.
    Error,
    /// After `fmi2Fatal`: nothing may be called, not even FreeInstance.
    Fatal,
}

/// What a `fmi2DoStep` achieved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepOutcome {
    /// The step was completed (fmi2OK or fmi2Warning).
    Completed,
    /// The FMU discarded the step (fmi2Discard).
    Discarded {
        /// `fmi2LastSuccessfulTime`, if the FMU reports it.
        last_successful_time: Option<f64>,
        /// `fmi2Terminated`: the FMU wants the simulation to end.
        terminated: bool,
    },
}

/// A live FMU instance. Dropping it terminates (when needed) and frees it.
pub struct Instance {
    binary: Arc<Binary>,
    component: NonNull<c_void>,
    name: String,
    state: InstanceState,
    feedthrough: Feedthrough,
    /// Scratch for fmi2Boolean (4-byte int) transfers, reused across calls.
    booleans: Vec<c_int>,
    log: Box<Mutex<LogState>>,
    // The FMU may keep pointers to these until FreeInstance: boxed, never moved.
    _environment: Box<LogEnvironment>,
    _callbacks: Box<CallbackFunctions>,
    strings: Vec<CString>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("state", &self.state)
            .finish_non_exhaustive()
    }
}

fn c_string(what: &str, text: &str) -> Result<CString> {
    CString::new(text).map_err(|_| Error::InvalidValue {
        name: what.to_string(),
        value: text.to_string(),
        expected: "a string without NUL characters".to_string(),
    })
}

impl Instance {
    /// Instantiates a Co-Simulation instance (`fmi2Instantiate` with `fmi2CoSimulation`).
    /// `echo_log` prints every message the FMU logs to standard error.
    pub fn instantiate(
        binary: Arc<Binary>,
        instance_name: &str,
        guid: &str,
        resource_uri: &str,
        logging_on: bool,
        echo_log: bool,
    ) -> Result<Self> {
        let log = Box::new(Mutex::new(LogState {
            echo: echo_log,
            instance: instance_name.to_string(),
            ..LogState::default()
        }));
        let environment = Box::new(LogEnvironment {
            sink: log_sink,
            user: (&*log as *const Mutex<LogState>).cast_mut().cast(),
        });
        let callbacks: Box<CallbackFunctions> =
            Box::new(dualv_fmi2_abi::logger::callbacks(&*environment));
        let c_name = c_string("instance name", instance_name)?;
        let c_guid = c_string("guid", guid)?;
        let c_uri = c_string("resource location", resource_uri)?;
        // SAFETY: all strings are NUL-terminated and live across the call; `callbacks`
        // and what it points to are boxed and kept (unmoved) until FreeInstance.
        let component = unsafe {
            (binary.functions.instantiate)(
                c_name.as_ptr(),
                1, // fmi2CoSimulation
                c_guid.as_ptr(),
                c_uri.as_ptr(),
                &*callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        let Some(component) = NonNull::new(component) else {
            let log = take_messages(&log);
            return Err(Error::InstantiateFailed {
                instance: instance_name.to_string(),
                log,
            });
        };
        Ok(Instance {
            binary,
            component,
            name: instance_name.to_string(),
            state: InstanceState::Instantiated,
            feedthrough: Feedthrough::default(),
            booleans: Vec::new(),
            log,
            _environment: environment,
            _callbacks: callbacks,
            strings: Vec::new(),
        })
    }

    /// Declares the FMU's model structure: after a Set, outputs whose declared
    /// dependencies include an input set since the last step may be read (see the module
    /// documentation). Without it every Get after a Set is refused.
    pub fn use_model_structure(&mut self, md: &ModelDescription) {
        self.feedthrough = Feedthrough::from_model_description(md);
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The tracked FMI state.
    pub fn state(&self) -> InstanceState {
        self.state
    }

    /// How many messages with status fmi2Warning the FMU has logged.
    pub fn warning_count(&self) -> u64 {
        self.with_log(|g| g.warnings)
    }

    /// How many messages with status fmi2Error or fmi2Fatal the FMU has logged.
    pub fn error_count(&self) -> u64 {
        self.with_log(|g| g.errors)
    }

    /// The first messages of status fmi2Warning or worse the FMU logged, and how many
    /// more were counted but not kept.
    pub fn notable_messages(&self) -> (Vec<LogRecord>, u64) {
        self.with_log(|g| (g.notable.clone(), g.notable_left_off))
    }

    /// Echo only messages of this status or worse (with `echo_log`).
    pub fn set_echo_level(&mut self, level: Status) {
        self.with_log(|g| g.echo_level = level);
    }

    fn with_log<T>(&self, f: impl FnOnce(&mut LogState) -> T) -> T {
        match self.log.lock() {
            Ok(mut g) => f(&mut g),
            Err(p) => f(&mut p.into_inner()),
        }
    }

    /// Takes the log messages collected since the last call.
    pub fn take_log(&mut self) -> Vec<LogRecord> {
        let mut guard = match self.log.lock() {
            Ok(g) => g,
            Err(p) => p.into_inner(),
        };
        std::mem::take(&mut guard.pending)
    }

    fn refuse(&self, function: &'static str, reason: impl Into<String>) -> Error {
        Error::CallSequence {
            instance: self.name.clone(),
            function,
            reason: reason.into(),
        }
    }

    /// Inline: every call asks, with a constant list that then becomes a few compares.
    #[inline]
    fn require(&self, function: &'static str, allowed: &[InstanceState]) -> Result<()> {
        if allowed.contains(&self.state) {
            Ok(())
        } else {
            Err(self.wrong_state(function, allowed))
        }
    }

    #[cold]
    #[inline(never)]
    fn wrong_state(&self, function: &'static str, allowed: &[InstanceState]) -> Error {
        self.refuse(
            function,
            format!(
                "the instance is in state {:?}; allowed: {:?}",
                self.state, allowed
            ),
        )
    }

    /// [`Instance::check`] for a caller that needs no status: fmi2OK, the status of nearly
    /// every call, is decided inline.
    #[inline]
    pub(crate) fn check_ok(&mut self, function: &'static str, raw: RawStatus) -> Result<()> {
        if raw == RAW_OK {
            return Ok(());
        }
        self.check(function, raw).map(drop)
    }

    /// Turns a status into a result; Error and Fatal move the instance to that state.
    #[inline(never)]
    fn check(&mut self, function: &'static str, raw: RawStatus) -> Result<Status> {
        let status = Status::from_raw(raw);
        match status {
            Status::Ok | Status::Warning => {
                // Keep the buffer small on long runs: messages matter only with an error.
                Ok(status)
            }
            Status::Error | Status::Discard | Status::Pending => {
                self.state = InstanceState::Error;
                Err(self.call_error(function, status))
            }
            Status::Fatal | Status::Invalid(_) => {
                self.state = InstanceState::Fatal;
                Err(self.call_error(function, status))
            }
        }
    }

    fn call_error(&mut self, function: &'static str, status: Status) -> Error {
        let log = take_messages(&self.log);
        Error::FmiCall {
            instance: self.name.clone(),
            function,
            status,
            log,
        }
    }

    fn raw(&self) -> binary::Component {
        self.component.as_ptr()
    }

    /// `fmi2SetDebugLogging` with all categories.
    pub fn set_debug_logging(&mut self, on: bool) -> Result<()> {
        self.require(
            "fmi2SetDebugLogging",
            &[
                InstanceState::Instantiated,
                InstanceState::InitializationMode,
                InstanceState::StepComplete,
                InstanceState::StepFailed,
                InstanceState::Terminated,
            ],
        )?;
        // SAFETY: a live component; zero categories means all, the array may be NULL.
        let s = unsafe {
            (self.binary.functions.set_debug_logging)(
                self.raw(),
                c_int::from(on),
                0,
                std::ptr::null(),
            )
        };
        self.check("fmi2SetDebugLogging", s).map(drop)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<()> {
        self.require("fmi2SetupExperiment", &[InstanceState::Instantiated])?;
        // SAFETY: a live component in state instantiated; plain values.
        let s = unsafe {
            (self.binary.functions.setup_experiment)(
                self.raw(),
                c_int::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start_time,
                c_int::from(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s).map(drop)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.require(
            "fmi2EnterInitializationMode",
            &[InstanceState::Instantiated],
        )?;
        // SAFETY: a live component in state instantiated.
        let s = unsafe { (self.binary.functions.enter_initialization_mode)(self.raw()) };
        self.check("fmi2EnterInitializationMode", s)?;
        self.state = InstanceState::InitializationMode;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`; the outputs it computes may then be read.
    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.require(
            "fmi2ExitInitializationMode",
            &[InstanceState::InitializationMode],
        )?;
        // SAFETY: a live component in initialization mode.
        let s = unsafe { (self.binary.functions.exit_initialization_mode)(self.raw()) };
        self.check("fmi2ExitInitializationMode", s)?;
        self.state = InstanceState::StepComplete;
        self.feedthrough.clear();
        Ok(())
    }

    fn before_get(&mut self, function: &'static str, space: Space, refs: &[u32]) -> Result<()> {
        self.require(function, &GETTABLE)?;
        if self.feedthrough.any_set && !self.feedthrough.approved(space, refs) {
            for &r in refs {
                // `refusal` has the last word (and the message) when the fast path balks.
                if !self.feedthrough.allows(space, r) {
                    if let Some(reason) = self.feedthrough.refusal(space, r) {
                        return Err(self.refuse(function, reason));
                    }
                }
            }
            self.feedthrough.approve(space, refs);
        }
        Ok(())
    }

    fn before_set(&mut self, function: &'static str, space: Space, refs: &[u32]) -> Result<()> {
        self.require(function, &SETTABLE)?;
        if !refs.is_empty() && self.state == InstanceState::StepComplete {
            self.feedthrough.note_set(space, refs);
        }
        Ok(())
    }

    fn length_check(&self, function: &'static str, refs: usize, values: usize) -> Result<()> {
        if refs == values {
            Ok(())
        } else {
            Err(self.refuse(
                function,
                format!("{refs} value references but {values} values"),
            ))
        }
    }

    /// `fmi2GetReal` into `values` (one per reference).
    pub fn get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<()> {
        self.length_check("fmi2GetReal", refs.len(), values.len())?;
        self.before_get("fmi2GetReal", Space::Real, refs)?;
        self.call_get_real(refs, values)
    }

    /// Prepares `refs` of `base_type` for repeated [`Instance::get_real_prepared`] or
    /// [`Instance::set_real_prepared`] (after [`Instance::use_model_structure`]).
    pub fn prepare(&self, base_type: BaseType, refs: &[u32]) -> PreparedRefs {
        self.feedthrough.prepare(Space::of(base_type), refs)
    }

    /// [`Instance::get_real`] of prepared Real references: the same checks and errors. The
    /// usual case (stepComplete, the batch allowed) is decided inline.
    #[inline(always)]
    pub fn get_real_prepared(&mut self, refs: &PreparedRefs, values: &mut [f64]) -> Result<()> {
        let usual = refs.space == Space::Real
            && refs.refs.len() == values.len()
            && self.state == InstanceState::StepComplete
            && (!self.feedthrough.any_set || self.feedthrough.allows_prepared(refs));
        if !usual {
            return self.get_real_prepared_checked(refs, values);
        }
        self.call_get_real(&refs.refs, values)
    }

    /// [`Instance::get_real_prepared`] outside the usual case, every check in order.
    #[inline(never)]
    fn get_real_prepared_checked(&mut self, refs: &PreparedRefs, values: &mut [f64]) -> Result<()> {
        const F: &str = "fmi2GetReal";
        self.length_check(F, refs.refs.len(), values.len())?;
        self.prepared_space(F, refs, Space::Real)?;
        if !self.feedthrough.allows_prepared(refs) || !GETTABLE.contains(&self.state) {
            // The full checks decide, with their message.
            self.before_get(F, Space::Real, &refs.refs)?;
        }
        self.call_get_real(&refs.refs, values)
    }

    /// [`Instance::set_real`] of prepared Real references: the same checks and errors. The
    /// usual case (stepComplete) is decided inline.
    #[inline(always)]
    pub fn set_real_prepared(&mut self, refs: &PreparedRefs, values: &[f64]) -> Result<()> {
        let usual = refs.space == Space::Real
            && refs.refs.len() == values.len()
            && self.state == InstanceState::StepComplete;
        if !usual {
            return self.set_real_prepared_checked(refs, values);
        }
        if !refs.refs.is_empty() {
            self.feedthrough.note_prepared(refs);
        }
        self.call_set_real(&refs.refs, values)
    }

    /// [`Instance::set_real_prepared`] outside the usual case, every check in order.
    #[inline(never)]
    fn set_real_prepared_checked(&mut self, refs: &PreparedRefs, values: &[f64]) -> Result<()> {
        const F: &str = "fmi2SetReal";
        self.length_check(F, refs.refs.len(), values.len())?;
        self.prepared_space(F, refs, Space::Real)?;
        self.require(F, &SETTABLE)?;
        // Nothing to note for the Get-after-Set rule: in stepComplete, with the lengths and
        // the type right, `set_real_prepared` takes the usual path.
        self.call_set_real(&refs.refs, values)
    }

    /// Whether the Get-after-Set rule allows these transfers of prepared Real references
    /// (`true` for a Get), made in this order from the start of a step: what
    /// [`Instance::get_real_prepared`] and [`Instance::set_real_prepared`] would decide at
    /// each, in their usual case. For the proven point of `proven.rs`.
    pub(crate) fn rule_allows_sequence<'a>(
        &self,
        transfers: impl IntoIterator<Item = (bool, &'a PreparedRefs)>,
    ) -> bool {
        let mut probe = self.feedthrough.at_step_start();
        for (get, refs) in transfers {
            if refs.space != Space::Real {
                return false;
            }
            if !get {
                probe.note_prepared(refs);
            } else if !probe.allows_prepared(refs) {
                return false;
            }
        }
        true
    }

    /// In stepComplete with nothing set since the last step: where a proven point starts.
    #[inline]
    pub(crate) fn at_step_start(&self) -> bool {
        self.state == InstanceState::StepComplete && !self.feedthrough.any_set
    }

    /// The component, for the calls of a proven point.
    #[inline]
    pub(crate) fn component(&self) -> binary::Component {
        self.raw()
    }

    /// `fmi2GetReal` and `fmi2SetReal` of the binary, for the calls of a proven point (the
    /// library stays loaded while this instance lives).
    pub(crate) fn real_entry_points(&self) -> (fmi2GetRealTYPE, fmi2SetRealTYPE) {
        let f = &self.binary.functions;
        (f.get_real, f.set_real)
    }

    /// Records a Set of a proven point for the Get-after-Set rule, as
    /// [`Instance::set_real_prepared`] does.
    #[inline]
    pub(crate) fn note_proven_set(&mut self, refs: &PreparedRefs) {
        self.feedthrough.note_prepared(refs);
    }

    /// That prepared references are of the function's base type.
    fn prepared_space(
        &self,
        function: &'static str,
        refs: &PreparedRefs,
        space: Space,
    ) -> Result<()> {
        if refs.space == space {
            return Ok(());
        }
        Err(self.refuse(
            function,
            format!(
                "value references prepared as {:?}, not {space:?}",
                refs.space
            ),
        ))
    }

    #[inline(always)]
    fn call_get_real(&mut self, refs: &[u32], values: &mut [f64]) -> Result<()> {
        if refs.is_empty() {
            return Ok(());
        }
        // SAFETY: both slices have `refs.len()` elements (checked by the callers); a live
        // component.
        let s = unsafe {
            (self.binary.functions.get_real)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check_ok("fmi2GetReal", s)
    }

    #[inline(always)]
    fn call_set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<()> {
        if refs.is_empty() {
            return Ok(());
        }
        // SAFETY: both slices have `refs.len()` elements (checked by the callers).
        let s = unsafe {
            (self.binary.functions.set_real)(self.raw(), refs.as_ptr(), refs.len(), values.as_ptr())
        };
        self.check_ok("fmi2SetReal", s)
    }

    /// `fmi2GetInteger` (also for Enumerations).
    pub fn get_integer(&mut self, refs: &[u32], values: &mut [i32]) -> Result<()> {
        self.length_check("fmi2GetInteger", refs.len(), values.len())?;
        self.before_get("fmi2GetInteger", Space::Integer, refs)?;
        if refs.is_empty() {
            return Ok(());
        }
        // SAFETY: both slices have `refs.len()` elements; i32 is fmi2Integer.
        let s = unsafe {
            (self.binary.functions.get_integer)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                values.as_mut_ptr(),
            )
        };
        self.check_ok("fmi2GetInteger", s)
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, refs: &[u32], values: &mut [bool]) -> Result<()> {
        self.length_check("fmi2GetBoolean", refs.len(), values.len())?;
        self.before_get("fmi2GetBoolean", Space::Boolean, refs)?;
        if refs.is_empty() {
            return Ok(());
        }
        let mut raw = std::mem::take(&mut self.booleans);
        raw.clear();
        raw.resize(refs.len(), 0);
        // SAFETY: `raw` has `refs.len()` 4-byte ints (fmi2Boolean).
        let s = unsafe {
            (self.binary.functions.get_boolean)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                raw.as_mut_ptr(),
            )
        };
        for (v, r) in values.iter_mut().zip(&raw) {
            *v = *r != 0;
        }
        self.booleans = raw;
        self.check("fmi2GetBoolean", s)?;
        Ok(())
    }

    /// `fmi2GetString`, copied out at once (the FMU's pointers are valid only until its
    /// next call).
    pub fn get_string(&mut self, refs: &[u32]) -> Result<Vec<String>> {
        self.before_get("fmi2GetString", Space::String, refs)?;
        if refs.is_empty() {
            return Ok(Vec::new());
        }
        let mut raw: Vec<*const c_char> = vec![std::ptr::null(); refs.len()];
        // SAFETY: `raw` has `refs.len()` slots for the FMU's string pointers.
        let s = unsafe {
            (self.binary.functions.get_string)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                raw.as_mut_ptr(),
            )
        };
        self.check("fmi2GetString", s)?;
        Ok(raw
            .into_iter()
            .map(|p| {
                if p.is_null() {
                    String::new()
                } else {
                    // SAFETY: the FMU returned NUL-terminated strings valid until its next
                    // call; they are copied before any other call.
                    unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
                }
            })
            .collect())
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, refs: &[u32], values: &[f64]) -> Result<()> {
        self.length_check("fmi2SetReal", refs.len(), values.len())?;
        self.before_set("fmi2SetReal", Space::Real, refs)?;
        self.call_set_real(refs, values)
    }

    /// `fmi2SetInteger` (also for Enumerations).
    pub fn set_integer(&mut self, refs: &[u32], values: &[i32]) -> Result<()> {
        self.length_check("fmi2SetInteger", refs.len(), values.len())?;
        self.before_set("fmi2SetInteger", Space::Integer, refs)?;
        if refs.is_empty() {
            return Ok(());
        }
        // SAFETY: both slices have `refs.len()` elements.
        let s = unsafe {
            (self.binary.functions.set_integer)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                values.as_ptr(),
            )
        };
        self.check_ok("fmi2SetInteger", s)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, refs: &[u32], values: &[bool]) -> Result<()> {
        self.length_check("fmi2SetBoolean", refs.len(), values.len())?;
        self.before_set("fmi2SetBoolean", Space::Boolean, refs)?;
        if refs.is_empty() {
            return Ok(());
        }
        let mut raw = std::mem::take(&mut self.booleans);
        raw.clear();
        raw.extend(values.iter().map(|&b| c_int::from(b)));
        // SAFETY: both arrays have `refs.len()` elements; fmi2Boolean is a 4-byte int.
        let s = unsafe {
            (self.binary.functions.set_boolean)(self.raw(), refs.as_ptr(), refs.len(), raw.as_ptr())
        };
        self.booleans = raw;
        self.check_ok("fmi2SetBoolean", s)
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, refs: &[u32], values: &[&str]) -> Result<()> {
        self.length_check("fmi2SetString", refs.len(), values.len())?;
        self.before_set("fmi2SetString", Space::String, refs)?;
        if refs.is_empty() {
            return Ok(());
        }
        self.strings = values
            .iter()
            .map(|v| c_string("String value", v))
            .collect::<Result<_>>()?;
        let pointers: Vec<*const c_char> = self.strings.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: `pointers` holds `refs.len()` NUL-terminated strings kept alive in
        // `self.strings` past the call (the FMU must copy them anyway).
        let s = unsafe {
            (self.binary.functions.set_string)(
                self.raw(),
                refs.as_ptr(),
                refs.len(),
                pointers.as_ptr(),
            )
        };
        self.check("fmi2SetString", s).map(drop)
    }

    /// `fmi2DoStep(t, h, noSetFMUStatePriorToCurrentPoint = true)`; on fmi2Discard asks
    /// `fmi2LastSuccessfulTime` and `fmi2Terminated` as the standard says.
    pub fn do_step(&mut self, current_time: f64, step_size: f64) -> Result<StepOutcome> {
        self.require("fmi2DoStep", &[InstanceState::StepComplete])?;
        // SAFETY: a live component in state stepComplete; plain values.
        let raw =
            unsafe { (self.binary.functions.do_step)(self.raw(), current_time, step_size, 1) };
        self.feedthrough.clear();
        if raw == RAW_OK {
            return Ok(StepOutcome::Completed);
        }
        self.step_outcome(raw)
    }

    /// What a `fmi2DoStep` that did not return fmi2OK achieved.
    #[inline(never)]
    fn step_outcome(&mut self, raw: RawStatus) -> Result<StepOutcome> {
        match Status::from_raw(raw) {
            Status::Discard => {
                self.state = InstanceState::StepFailed;
                let mut last = 0.0f64;
                // SAFETY: status kind 2 = fmi2LastSuccessfulTime, one f64 out.
                let s =
                    unsafe { (self.binary.functions.get_real_status)(self.raw(), 2, &mut last) };
                let last_successful_time = (Status::from_raw(s) == Status::Ok).then_some(last);
                let mut terminated: c_int = 0;
                // SAFETY: status kind 3 = fmi2Terminated, one fmi2Boolean out.
                let s = unsafe {
                    (self.binary.functions.get_boolean_status)(self.raw(), 3, &mut terminated)
                };
                let terminated = Status::from_raw(s) == Status::Ok && terminated != 0;
                Ok(StepOutcome::Discarded {
                    last_successful_time,
                    terminated,
                })
            }
            _ => self
                .check_ok("fmi2DoStep", raw)
                .map(|()| StepOutcome::Completed),
        }
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<()> {
        self.require(
            "fmi2Terminate",
            &[InstanceState::StepComplete, InstanceState::StepFailed],
        )?;
        // SAFETY: a live component in stepComplete or stepFailed.
        let s = unsafe { (self.binary.functions.terminate)(self.raw()) };
        self.check("fmi2Terminate", s)?;
        self.state = InstanceState::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to instantiated.
    pub fn reset(&mut self) -> Result<()> {
        if self.state == InstanceState::Fatal {
            return Err(self.refuse("fmi2Reset", "the instance returned fmi2Fatal"));
        }
        // SAFETY: a live, non-fatal component.
        let s = unsafe { (self.binary.functions.reset)(self.raw()) };
        self.check("fmi2Reset", s)?;
        self.state = InstanceState::Instantiated;
        self.feedthrough.clear();
        Ok(())
    }
}

fn take_messages(log: &Mutex<LogState>) -> Vec<String> {
    let mut guard = match log.lock() {
        Ok(g) => g,
        Err(p) => p.into_inner(),
    };
    std::mem::take(&mut guard.pending)
        .into_iter()
        .map(|r| format!("{} [{}] {}", r.status, r.category, r.message))
        .collect()
}

impl Drop for Instance {
    fn drop(&mut self) {
        match self.state {
            // The standard forbids every call after fmi2Fatal, FreeInstance included.
            InstanceState::Fatal => {}
            state => {
                if matches!(
                    state,
                    InstanceState::StepComplete | InstanceState::StepFailed
                ) {
                    // SAFETY: a live component in a state where Terminate is allowed.
                    unsafe { (self.binary.functions.terminate)(self.raw()) };
                }
                // SAFETY: the component came from this binary's fmi2Instantiate and is
                // freed once; the callbacks it may use are dropped only after this.
                unsafe { (self.binary.functions.free_instance)(self.raw()) };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{
        Feedthrough, LogRecord, LogState, Positions, Space, Status, MAX_DENSE_VR, NOTABLE_MESSAGES,
    };
    use crate::model_description::ModelDescription;

    /// Issue 12, item 12: what the summary lists and the exit status counts. Warnings and
    /// errors are counted apart, Discard is listed but is no error, OK messages are
    /// neither, and beyond the first messages the rest are counted, not kept.
    #[test]
    fn issue_12_log_messages_are_kept_and_counted_by_status() {
        let record = |status| LogRecord {
            status,
            category: "c".into(),
            message: "m".into(),
        };
        let mut log = LogState::default();
        for status in [Status::Ok, Status::Warning, Status::Discard, Status::Error] {
            log.note(&record(status));
        }
        log.note(&record(Status::Fatal));
        assert_eq!((log.warnings, log.errors), (1, 2));
        let kept: Vec<Status> = log.notable.iter().map(|r| r.status).collect();
        assert_eq!(
            kept,
            [
                Status::Warning,
                Status::Discard,
                Status::Error,
                Status::Fatal
            ]
        );
        for _ in 0..NOTABLE_MESSAGES {
            log.note(&record(Status::Warning));
        }
        assert_eq!(log.notable.len(), NOTABLE_MESSAGES);
        assert_eq!(log.notable_left_off, 4);
        assert_eq!(log.warnings, 1 + NOTABLE_MESSAGES as u64);
    }

    /// The dense tables give what a binary search gives, and a list with one large value
    /// reference falls back to the search for all of it.
    #[test]
    fn dense_and_searched_positions_agree() {
        let small = vec![
            (Space::Real, 1),
            (Space::Real, 7),
            (Space::Integer, 1),
            (Space::Boolean, 3),
        ];
        let mut sparse = small.clone();
        sparse.push((Space::String, MAX_DENSE_VR + 1));
        let (dense, searched) = (
            Positions::new(small.clone()),
            Positions::new(sparse.clone()),
        );
        assert!(matches!(dense, Positions::Dense(_)));
        assert!(matches!(searched, Positions::Sorted(_)));
        let refs = (0..12).chain([MAX_DENSE_VR, MAX_DENSE_VR + 1, u32::MAX]);
        for space in [Space::Real, Space::Integer, Space::Boolean, Space::String] {
            for r in refs.clone() {
                assert_eq!(dense.find(space, r), small.binary_search(&(space, r)).ok());
                assert_eq!(
                    searched.find(space, r),
                    sparse.binary_search(&(space, r)).ok()
                );
            }
        }
        assert_eq!(Positions::new(Vec::new()).find(Space::Real, 0), None);
    }

    /// Issue 15 (`1 << (i % 64)` -> `1 << (i / 64)` in the masks survived: the tests built
    /// their tables by hand): the masks read from a model description mark the inputs each
    /// output declares, here the second and third of three, not the first.
    #[test]
    fn issue_15_the_masks_from_a_model_description_mark_the_declared_inputs() {
        let variable = |name: &str, vr: u32, causality: &str| {
            format!(
                "<ScalarVariable name=\"{name}\" valueReference=\"{vr}\" causality=\"{causality}\" \
                 variability=\"continuous\"{}><Real{}/></ScalarVariable>",
                if causality == "output" { " initial=\"calculated\"" } else { "" },
                if causality == "input" { " start=\"0\"" } else { "" },
            )
        };
        let xml = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
             <fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"{{1}}\">\
             <CoSimulation modelIdentifier=\"M\"/><ModelVariables>{}{}{}{}{}</ModelVariables>\
             <ModelStructure><Outputs><Unknown index=\"4\" dependencies=\"2 3\"/>\
             <Unknown index=\"5\" dependencies=\"3\"/></Outputs>\
             <InitialUnknowns><Unknown index=\"4\"/><Unknown index=\"5\"/></InitialUnknowns>\
             </ModelStructure></fmiModelDescription>",
            variable("u1", 1, "input"),
            variable("u2", 2, "input"),
            variable("u3", 3, "input"),
            variable("y10", 10, "output"),
            variable("y11", 11, "output"),
        );
        let md = ModelDescription::parse(&xml, std::path::Path::new("M.xml")).unwrap();
        let allowed_after = |set: &[u32]| {
            let mut f = Feedthrough::from_model_description(&md);
            f.note_set(Space::Real, set);
            [10, 11].map(|r| f.allows(Space::Real, r))
        };
        assert_eq!(allowed_after(&[1]), [false, false]);
        assert_eq!(allowed_after(&[2]), [true, false]);
        assert_eq!(allowed_after(&[3]), [true, true]);
    }

    /// Issue 15 (`note_prepared`'s guard, `!=` -> `==` and `||` -> `&&`, survived: every
    /// foreign table in the tests had the same inputs): references prepared with another
    /// instance's table, whose inputs lie at other positions, are noted as `note_set`
    /// notes them, by reference, not by the other table's bits.
    #[test]
    fn issue_15_references_prepared_with_another_table_are_noted_by_reference() {
        let mut foreign = table(9);
        foreign.inputs = Positions::new(vec![
            (Space::Real, 0),
            (Space::Real, 1),
            (Space::Real, 2),
            (Space::Real, 3),
        ]);
        for refs in [&[1][..], &[2, 3], &[0]] {
            let (mut checked, mut prepared) = (table(7), table(7));
            checked.note_set(Space::Real, refs);
            prepared.note_prepared(&foreign.prepare(Space::Real, refs));
            assert_eq!(checked.set_inputs, prepared.set_inputs, "{refs:?}");
            assert_eq!(
                (checked.set_other, checked.any_set),
                (prepared.set_other, prepared.any_set),
                "{refs:?}"
            );
        }
    }

    /// 70 Real inputs (references 0 to 69, two words of bits); outputs Real 100 (depends on
    /// input 3), 101 (on 66), 102 (on both) and 103 (on none).
    fn wide_table(id: u64) -> Feedthrough {
        let outputs = [100, 101, 102, 103].map(|r| (Space::Real, r));
        Feedthrough {
            inputs: Positions::new((0..70).map(|r| (Space::Real, r)).collect()),
            outputs: outputs
                .iter()
                .map(|&(s, r)| (s, r, format!("y{r}")))
                .collect(),
            masks: vec![1 << 3, 0, 0, 1 << 2, 1 << 3, 1 << 2, 0, 0],
            words: 2,
            output_positions: Positions::new(outputs.to_vec()),
            set_inputs: vec![0, 0],
            set_other: false,
            any_set: false,
            approved: Vec::new(),
            id,
        }
    }

    /// Sets of [`wide_table`]'s inputs on both sides of bit 64, and reads of its outputs.
    const WIDE_SETS: [&[u32]; 3] = [&[3], &[66], &[10]];
    const WIDE_GETS: [&[u32]; 6] = [&[100], &[101], &[102], &[103], &[100, 101], &[100, 102]];

    /// Issue 15 (the general arm of `allows_prepared`, for more than 64 inputs, and the mask
    /// bounds of `allows` and `refusal` survived all their mutants: every table had one
    /// word): with inputs on both sides of bit 64, prepared references are allowed exactly
    /// when the per-reference check allows them, and refused by `refusal` when not.
    #[test]
    fn issue_15_prepared_references_follow_the_rule_past_64_inputs() {
        let (sets, gets) = (WIDE_SETS, WIDE_GETS);
        for subset in 1..1u32 << sets.len() {
            let mut table = wide_table(5);
            for (i, refs) in sets.iter().enumerate() {
                if subset & 1 << i != 0 {
                    let p = table.prepare(Space::Real, refs);
                    table.note_prepared(&p);
                }
            }
            for refs in gets {
                let allowed = refs.iter().all(|r| table.allows(Space::Real, *r));
                let fast = table.allows_prepared(&table.prepare(Space::Real, refs));
                assert_eq!(fast, allowed, "{refs:?} after {subset:b}");
                // The refusal, which has the last word, refuses exactly what is not allowed.
                let refused = refs
                    .iter()
                    .any(|r| table.refusal(Space::Real, *r).is_some());
                assert_eq!(refused, !allowed, "{refs:?} after {subset:b}");
            }
        }
        // And by hand: after input 66 alone, set by reference or prepared, 101 and 102 may
        // be read, 100 and 103 not (issue 15: the prepared Set's `*w |= b` -> `&=` past one
        // word noted no input, and the comparison above, which reads the same noted bits,
        // passed).
        for prepared in [false, true] {
            let mut table = wide_table(5);
            if prepared {
                table.note_prepared(&table.prepare(Space::Real, &[66]));
            } else {
                table.note_set(Space::Real, &[66]);
            }
            let allowed = [100, 101, 102, 103].map(|r| table.allows(Space::Real, r));
            assert_eq!(allowed, [false, true, true, false], "prepared {prepared}");
        }
    }

    /// Issue 13 (the proven point's probe, `Feedthrough::at_step_start`, with its word count
    /// deleted survived: one-word tables do not read it): past 64 inputs too, the probe
    /// answers every prepared read as the table it was taken from does after the same Sets.
    #[test]
    fn issue_13_the_probe_of_a_wide_table_answers_as_the_table() {
        let (sets, gets) = (WIDE_SETS, WIDE_GETS);
        for subset in 0..1u32 << sets.len() {
            let mut table = wide_table(5);
            let mut probe = table.at_step_start();
            for (i, refs) in sets.iter().enumerate() {
                if subset & 1 << i != 0 {
                    let p = table.prepare(Space::Real, refs);
                    table.note_prepared(&p);
                    probe.note_prepared(&p);
                }
            }
            for refs in gets {
                let p = table.prepare(Space::Real, refs);
                assert_eq!(
                    probe.allows_prepared(&p),
                    table.allows_prepared(&p),
                    "{refs:?} after {subset:b}"
                );
            }
        }
    }

    /// Issue 15 (`allows_prepared`'s arm for a table without inputs survived): after a Set
    /// that noted no input, the fast path of a table without inputs allows nothing, as the
    /// per-reference check does not.
    #[test]
    fn issue_15_a_table_without_inputs_allows_no_prepared_read_after_a_set() {
        let mut table = Feedthrough {
            id: 6,
            ..Feedthrough::default()
        };
        table.note_set(Space::Real, &[]);
        assert!(table.any_set && !table.set_other);
        assert!(!table.allows(Space::Real, 1));
        assert!(!table.allows_prepared(&table.prepare(Space::Real, &[1])));
    }

    /// Issue 15 (`approved`'s `!` deleted and its `a.refs == refs` -> `!=` survived): a
    /// batch approved after some inputs were set is approved again only for the same
    /// references after the same inputs, never once a non-input was set too.
    #[test]
    fn issue_15_an_approval_holds_for_the_same_batch_after_the_same_inputs_only() {
        let mut table = table(7);
        table.note_set(Space::Real, &[1]);
        table.approve(Space::Real, &[10]);
        assert!(table.approved(Space::Real, &[10]));
        assert!(!table.approved(Space::Real, &[11]), "another batch");
        assert!(!table.approved(Space::Integer, &[10]), "another type");
        table.note_set(Space::Real, &[5]);
        assert!(table.set_other);
        assert!(
            !table.approved(Space::Real, &[10]),
            "after a non-input was set"
        );
    }

    /// Inputs Real 1, 2, 3 and Integer 1; outputs Real 10 (depends on Real 1), 11 (on
    /// Real 2 and Integer 1) and 12 (on none).
    /// Issue 15 (`set_other |= ..` -> `&=` in `note_prepared` survived): a prepared Set
    /// that writes a variable that is not a declared input (here with an input) rules out
    /// every read before the next step, as the per-reference Set does, and a later Set of
    /// inputs alone does not bring the reads back.
    #[test]
    fn issue_15_a_prepared_set_of_a_non_input_allows_no_read_until_the_step() {
        let mut table = table(8);
        table.note_prepared(&table.prepare(Space::Real, &[1, 99]));
        assert!(table.set_other);
        let reads = table.prepare(Space::Real, &[10]);
        assert!(!table.allows_prepared(&reads));
        table.note_prepared(&table.prepare(Space::Real, &[1]));
        assert!(
            table.set_other,
            "a later Set of inputs keeps the non-input noted"
        );
        assert!(!table.allows_prepared(&reads));
        assert!(table.refusal(Space::Real, 10).is_some());
    }

    fn table(id: u64) -> Feedthrough {
        let outputs = [(Space::Real, 10), (Space::Real, 11), (Space::Real, 12)];
        Feedthrough {
            inputs: Positions::new(vec![
                (Space::Real, 1),
                (Space::Real, 2),
                (Space::Real, 3),
                (Space::Integer, 1),
            ]),
            outputs: outputs
                .iter()
                .map(|&(s, r)| (s, r, format!("y{r}")))
                .collect(),
            masks: vec![0b0001, 0b1010, 0],
            words: 1,
            output_positions: Positions::new(outputs.to_vec()),
            set_inputs: vec![0],
            set_other: false,
            any_set: false,
            approved: Vec::new(),
            id,
        }
    }

    /// Issue 13: prepared references (looked up once, as the master's batches are) follow
    /// the harness rule as the per-reference checks do, for every combination of the sets
    /// below: never allowed where those refuse, and decided alone but for an empty batch
    /// or a set of a non-input; prepared with another table they leave the decision to
    /// those checks.
    #[test]
    fn issue_13_prepared_references_follow_the_same_rule() {
        let sets: [(Space, &[u32]); 5] = [
            (Space::Real, &[1]),
            (Space::Real, &[2, 3]),
            (Space::Integer, &[1]),
            (Space::Real, &[3]),
            (Space::Real, &[5]),
        ];
        let gets: [&[u32]; 7] = [&[10], &[11], &[12], &[10, 11], &[10, 12], &[99], &[]];
        let other = table(8);
        for subset in 0..1u32 << sets.len() {
            let (mut checked, mut prepared) = (table(7), table(7));
            for (i, (space, refs)) in sets.iter().enumerate() {
                if subset & 1 << i != 0 {
                    checked.note_set(*space, refs);
                    prepared.note_prepared(&prepared.prepare(*space, refs));
                }
            }
            assert_eq!(checked.set_inputs, prepared.set_inputs, "sets {subset:b}");
            assert_eq!(
                (checked.set_other, checked.any_set),
                (prepared.set_other, prepared.any_set)
            );
            for refs in gets {
                let allowed = refs.iter().all(|r| checked.allows(Space::Real, *r));
                let p = prepared.prepare(Space::Real, refs);
                let fast = prepared.allows_prepared(&p);
                // Never allows what the full checks refuse; where it balks, they decide.
                assert!(!fast || allowed, "{refs:?} after {subset:b}");
                if !refs.is_empty() && !checked.set_other {
                    assert_eq!(fast, allowed, "{refs:?} after {subset:b}");
                }
                let foreign = other.prepare(Space::Real, refs);
                assert_eq!(prepared.allows_prepared(&foreign), subset == 0);
            }
        }
    }
}
