//! One FMU instance: the state machine, the argument checks that need the variable table,
//! and the FMU-state store. Everything here is safe Rust over slices; [`crate::entry`] turns
//! the C pointers into those slices.

// `!(a <= b)` on purpose: a NaN argument must fail every range check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::HashSet;
use std::ffi::CString;

use crate::batch::{BatchMemo, Direction};
use crate::codec::{fnv1a, CodecError, Frame, ReadError, StateWriter};
use crate::error::CallError;
use crate::logging::{to_c_string, Category, Logger};
use crate::model::{Environment, Experiment, Log, Model};
use crate::plan::RealPlan;
use crate::state::{FmuState, StateMask};
use crate::status::Status;
use crate::variable::{Access, Variable};

/// Written at the head of every instance; checked on every call so that a stray pointer is
/// refused rather than used (as far as reading one word of it allows).
pub(crate) const INSTANCE_MAGIC: u64 = 0x4455_414c_5646_4d49; // "DUALVFMI"
const STATE_MAGIC: &[u8; 8] = b"DVFMI2S1";

/// A saved FMU state (what an fmi2FMUstate points to).
#[derive(Clone)]
pub(crate) struct Snapshot<M: Model> {
    state: FmuState,
    experiment: Experiment,
    time: f64,
    last_successful_time: f64,
    terminated: bool,
    model: M,
}

/// An FMU instance.
pub struct Instance<M: Model> {
    pub(crate) magic: u64,
    env: Environment,
    pub(crate) logger: Logger,
    pub(crate) state: FmuState,
    experiment: Experiment,
    time: f64,
    last_successful_time: f64,
    terminated: bool,
    model: M,
    /// Strings returned by the last fmi2GetString (valid until the next call).
    strings: Vec<CString>,
    /// Addresses of the snapshots this instance handed out and has not freed.
    pub(crate) snapshots: HashSet<usize>,
    /// Row, accessor family and the states it may be set in, of each value reference in the
    /// variable table (`None` where there is none): every Get and Set checks each
    /// reference, and masters call them every step.
    rows: Vec<Option<IndexedRow>>,
    /// The Real batches found valid lately, with their plans: a master repeats them.
    batches: BatchMemo,
}

/// A variable's row in the table, its accessor family and the states it may be set in
/// ([`Variable::settable_in`], evaluated once).
#[derive(Clone, Copy)]
struct IndexedRow {
    row: u16,
    access: Access,
    settable: StateMask,
}

/// The states a variable can be set in at all (`settable_in` is false in every other).
const SETTABLE_STATES: [FmuState; 3] = [
    FmuState::Instantiated,
    FmuState::InitializationMode,
    FmuState::StepComplete,
];

fn settable_mask(v: &Variable) -> StateMask {
    let mut states = [FmuState::Instantiated; 3];
    let mut n = 0;
    for s in SETTABLE_STATES {
        if v.settable_in(s) {
            states[n] = s;
            n += 1;
        }
    }
    StateMask::of(&states[..n])
}

/// Tables whose largest value reference is above this are searched instead of indexed.
const MAX_INDEXED_VR: u32 = 1 << 14;

/// The row of each value reference up to the largest, or empty if the references are too
/// sparse for a dense index (or the table too long for u16 rows).
fn index_rows(variables: &[Variable]) -> Vec<Option<IndexedRow>> {
    let Some(max) = variables.iter().map(|v| v.vr).max() else {
        return Vec::new();
    };
    if max > MAX_INDEXED_VR || u16::try_from(variables.len()).is_err() {
        return Vec::new();
    }
    let mut rows = vec![None; max as usize + 1];
    for (i, v) in variables.iter().enumerate() {
        // In range: the table length fits u16 (checked above).
        rows[v.vr as usize] = Some(IndexedRow {
            row: i as u16,
            access: v.ty.access(),
            settable: settable_mask(v),
        });
    }
    rows
}

/// The communication point must equal the instance's time up to this relative tolerance:
/// masters compute t_n = t_0 + n h, which differs from a running sum by a few ULPs.
const TIME_TOLERANCE: f64 = 1e-12;

impl<M: Model> Instance<M> {
    /// A new instance in state instantiated.
    pub fn new(env: Environment, logger: Logger) -> Result<Instance<M>, CallError> {
        let model = M::new(&env).map_err(|failure| CallError::Model {
            function: "fmi2Instantiate",
            failure,
        })?;
        Ok(Instance {
            magic: INSTANCE_MAGIC,
            env,
            logger,
            state: FmuState::Instantiated,
            experiment: Experiment::default(),
            time: 0.0,
            last_successful_time: 0.0,
            terminated: false,
            model,
            strings: Vec::new(),
            snapshots: HashSet::new(),
            rows: index_rows(M::INFO.variables),
            batches: BatchMemo::default(),
        })
    }

    /// The instance's state.
    pub fn state(&self) -> FmuState {
        self.state
    }

    /// Logs a refusal in its status category and moves the instance into the error (or
    /// fatal) state for fmi2Error (fmi2Fatal): the status only gets worse.
    pub(crate) fn refuse(&mut self, error: &CallError) -> Status {
        let status = error.status();
        self.logger
            .log(status, Category::for_status(status), &error.to_string());
        match status {
            Status::Error if self.state != FmuState::Fatal => self.state = FmuState::Error,
            Status::Fatal => self.state = FmuState::Fatal,
            _ => {}
        }
        status
    }

    #[inline(always)]
    fn with_log<T>(
        &mut self,
        function: &'static str,
        f: impl FnOnce(&mut M, &Experiment, &mut Log<'_>) -> Result<T, crate::ModelFailure>,
    ) -> Result<(T, Status), CallError> {
        let mut log = Log::new(&self.logger);
        let result = f(&mut self.model, &self.experiment, &mut log);
        let warned = log.warned();
        match result {
            Ok(v) => Ok((v, if warned { Status::Warning } else { Status::Ok })),
            Err(failure) => Err(CallError::Model { function, failure }),
        }
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<Status, CallError> {
        if !start_time.is_finite() {
            return Err(CallError::BadExperiment {
                reason: format!("expected a finite startTime but was {start_time:?}"),
            });
        }
        if let Some(stop) = stop_time {
            if !(stop >= start_time) {
                return Err(CallError::BadExperiment {
                    reason: format!(
                        "expected stopTime >= startTime = {start_time:?} but was {stop:?}"
                    ),
                });
            }
        }
        if let Some(tol) = tolerance {
            if !(tol > 0.0) {
                return Err(CallError::BadExperiment {
                    reason: format!("expected tolerance > 0 but was {tol:?}"),
                });
            }
        }
        self.experiment = Experiment {
            start_time,
            stop_time,
            tolerance,
        };
        self.time = start_time;
        self.last_successful_time = start_time;
        Ok(Status::Ok)
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Result<Status, CallError> {
        let ((), status) = self.with_log("fmi2EnterInitializationMode", |m, e, log| {
            m.enter_initialization(e, log)
        })?;
        self.state = FmuState::InitializationMode;
        Ok(status)
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Result<Status, CallError> {
        let ((), status) = self.with_log("fmi2ExitInitializationMode", |m, e, log| {
            m.exit_initialization(e, log)
        })?;
        self.time = self.experiment.start_time;
        self.last_successful_time = self.time;
        self.state = FmuState::StepComplete;
        Ok(status)
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Result<Status, CallError> {
        self.state = FmuState::Terminated;
        Ok(Status::Ok)
    }

    /// fmi2Reset: start values, state instantiated. Saved FMU states stay valid.
    pub fn reset(&mut self) -> Result<Status, CallError> {
        self.model = M::new(&self.env).map_err(|failure| CallError::Model {
            function: "fmi2Reset",
            failure,
        })?;
        self.experiment = Experiment::default();
        self.time = 0.0;
        self.last_successful_time = 0.0;
        self.terminated = false;
        self.state = FmuState::Instantiated;
        Ok(Status::Ok)
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[&str],
    ) -> Result<Status, CallError> {
        let mut parsed = Vec::with_capacity(categories.len());
        for name in categories {
            parsed.push(
                Category::from_name(name).ok_or_else(|| CallError::UnknownCategory {
                    name: (*name).to_owned(),
                })?,
            );
        }
        self.logger.set(on, &parsed);
        Ok(Status::Ok)
    }

    fn lookup(
        &self,
        function: &'static str,
        vr: u32,
        access: Access,
    ) -> Result<&'static Variable, CallError> {
        let found = if self.rows.is_empty() {
            M::INFO.variable(vr)
        } else {
            match self.rows.get(vr as usize) {
                Some(Some(r)) => Some(&M::INFO.variables[usize::from(r.row)]),
                _ => None,
            }
        };
        let v = found.ok_or(CallError::UnknownValueReference { function, vr })?;
        if v.ty.access() != access {
            return Err(CallError::WrongType {
                function,
                name: v.name,
                vr,
                actual: v.ty.access(),
            });
        }
        Ok(v)
    }

    /// That `vr` is a variable read with `access`: the index alone on the usual path, the
    /// full lookup (with its error) otherwise.
    #[inline]
    fn check_gettable(
        &self,
        function: &'static str,
        vr: u32,
        access: Access,
    ) -> Result<(), CallError> {
        match self.rows.get(vr as usize) {
            Some(Some(r)) if r.access == access => Ok(()),
            _ => self.lookup(function, vr, access).map(drop),
        }
    }

    /// Checks every value reference of a set call before any value is written, so a
    /// refused call changes nothing: the index alone on the usual path (inline), the full
    /// lookup (with its error) otherwise.
    #[inline]
    fn check_settable(
        &self,
        function: &'static str,
        vrs: &[u32],
        access: Access,
    ) -> Result<(), CallError> {
        let state = self.state;
        let indexed = vrs.iter().all(|vr| {
            matches!(self.rows.get(*vr as usize),
                Some(Some(r)) if r.access == access && r.settable.contains(state))
        });
        if indexed {
            return Ok(());
        }
        self.settable_refusal(function, vrs, access)
    }

    /// The refusal of a set call that the index does not allow (or that has no index).
    #[cold]
    #[inline(never)]
    fn settable_refusal(
        &self,
        function: &'static str,
        vrs: &[u32],
        access: Access,
    ) -> Result<(), CallError> {
        for vr in vrs {
            let v = self.lookup(function, *vr, access)?;
            if !v.settable_in(self.state) {
                return Err(CallError::NotSettable {
                    function,
                    name: v.name,
                    state: self.state,
                    when: v.settable_when(),
                });
            }
        }
        Ok(())
    }

    fn model_error(function: &'static str) -> impl Fn(crate::ModelFailure) -> CallError {
        move |failure| CallError::Model { function, failure }
    }

    /// fmi2GetReal: every value reference is checked (once per batch that a master
    /// repeats), then the model reads the batch.
    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<Status, CallError> {
        const F: &str = "fmi2GetReal";
        let n = vrs.len().min(values.len());
        let (vrs, values) = (&vrs[..n], &mut values[..n]);
        let plan = match self
            .batches
            .find(Direction::Get, Access::Real, self.state, vrs)
        {
            Some(plan) => *plan,
            None => self.new_real_batch(F, Direction::Get, vrs)?,
        };
        self.model
            .get_planned_reals(&plan, vrs, values)
            .map_err(Self::model_error(F))?;
        Ok(Status::Ok)
    }

    /// Checks a Real batch not seen before, reference by reference, and remembers it with
    /// the model's plan of it.
    #[inline(never)]
    fn new_real_batch(
        &mut self,
        function: &'static str,
        direction: Direction,
        vrs: &[u32],
    ) -> Result<RealPlan, CallError> {
        let settable = match direction {
            Direction::Get => {
                for vr in vrs {
                    self.check_gettable(function, *vr, Access::Real)?;
                }
                StateMask::of(&[])
            }
            Direction::Set => {
                self.check_settable(function, vrs, Access::Real)?;
                self.settable_states(vrs)
            }
        };
        let plan = M::plan_reals(vrs);
        self.batches
            .remember(direction, Access::Real, settable, vrs, plan);
        Ok(plan)
    }

    /// The states in which every one of `vrs` (each a variable, checked) may be set.
    fn settable_states(&self, vrs: &[u32]) -> StateMask {
        let all = StateMask::of(&SETTABLE_STATES);
        vrs.iter().fold(all, |mask, vr| {
            let states = match self.rows.get(*vr as usize) {
                Some(Some(r)) => r.settable,
                _ => M::INFO
                    .variable(*vr)
                    .map_or(StateMask::of(&[]), settable_mask),
            };
            mask.and(states)
        })
    }

    /// fmi2GetInteger.
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<Status, CallError> {
        const F: &str = "fmi2GetInteger";
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            self.check_gettable(F, *vr, Access::Integer)?;
            *out = self.model.get_integer(*vr).map_err(Self::model_error(F))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2GetBoolean.
    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<Status, CallError> {
        const F: &str = "fmi2GetBoolean";
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            self.check_gettable(F, *vr, Access::Boolean)?;
            *out = self.model.get_boolean(*vr).map_err(Self::model_error(F))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2GetString: the returned strings stay valid until the next call of this instance.
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<&[CString], CallError> {
        const F: &str = "fmi2GetString";
        let mut strings = Vec::with_capacity(vrs.len());
        for vr in vrs {
            self.check_gettable(F, *vr, Access::String)?;
            let s = self.model.get_string(*vr).map_err(Self::model_error(F))?;
            strings.push(to_c_string(&s));
        }
        self.strings = strings;
        Ok(&self.strings)
    }

    /// fmi2SetReal: every value reference is checked (once per batch that a master
    /// repeats, in each state), then the model writes the batch.
    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<Status, CallError> {
        const F: &str = "fmi2SetReal";
        let plan = match self
            .batches
            .find(Direction::Set, Access::Real, self.state, vrs)
        {
            Some(plan) => *plan,
            None => self.new_real_batch(F, Direction::Set, vrs)?,
        };
        let n = vrs.len().min(values.len());
        self.model
            .set_planned_reals(&plan, &vrs[..n], &values[..n])
            .map_err(Self::model_error(F))?;
        Ok(Status::Ok)
    }

    /// fmi2SetInteger.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<Status, CallError> {
        const F: &str = "fmi2SetInteger";
        self.check_settable(F, vrs, Access::Integer)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_integer(*vr, *v)
                .map_err(Self::model_error(F))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<Status, CallError> {
        const F: &str = "fmi2SetBoolean";
        self.check_settable(F, vrs, Access::Boolean)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_boolean(*vr, *v)
                .map_err(Self::model_error(F))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2SetString.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<Status, CallError> {
        const F: &str = "fmi2SetString";
        self.check_settable(F, vrs, Access::String)?;
        for (vr, v) in vrs.iter().zip(values) {
            self.model
                .set_string(*vr, v)
                .map_err(Self::model_error(F))?;
        }
        Ok(Status::Ok)
    }

    /// fmi2DoStep.
    #[inline(always)]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<Status, CallError> {
        // `step > 0 && finite`, as two compares (NaN fails both).
        if !(step > 0.0 && step < f64::INFINITY) {
            return Err(CallError::NonPositiveStep { step });
        }
        let tolerance = TIME_TOLERANCE * self.time.abs().max(1.0);
        if !((time - self.time).abs() <= tolerance) {
            return Err(CallError::CommunicationPoint {
                expected: self.time,
                actual: time,
            });
        }
        if self.logger.is_enabled(Category::Calls) {
            self.log_step(time, step);
        }
        match self.with_log("fmi2DoStep", |m, _, log| m.do_step(time, step, log)) {
            Ok(((), status)) => {
                self.time = time + step;
                self.last_successful_time = self.time;
                Ok(status)
            }
            Err(CallError::Model {
                failure: crate::ModelFailure::Discard { message, terminate },
                ..
            }) => {
                self.state = FmuState::StepFailed;
                self.terminated = terminate;
                self.last_successful_time = self.time;
                self.logger.log(
                    Status::Discard,
                    Category::Discard,
                    &format!("fmi2DoStep: step from {time:?} s by {step:?} s discarded: {message}"),
                );
                Ok(Status::Discard)
            }
            Err(e) => Err(e),
        }
    }

    #[cold]
    #[inline(never)]
    fn log_step(&self, time: f64, step: f64) {
        self.logger.log(
            Status::Ok,
            Category::Calls,
            &format!(
                "fmi2DoStep(currentCommunicationPoint={time:?}, communicationStepSize={step:?})"
            ),
        );
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> bool {
        self.terminated
    }

    fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            experiment: self.experiment,
            time: self.time,
            last_successful_time: self.last_successful_time,
            terminated: self.terminated,
            model: self.model.clone(),
        }
    }

    /// Stores the current state into a new or an existing snapshot; returns its address.
    pub(crate) fn save_state(&mut self, reuse: Option<*mut Snapshot<M>>) -> *mut Snapshot<M> {
        let snap = self.snapshot();
        match reuse {
            Some(ptr) => {
                // SAFETY: `ptr` is in `self.snapshots`, so it came from Box::into_raw below
                // and has not been freed; the instance is the only user of it.
                unsafe { *ptr = snap };
                ptr
            }
            None => {
                let ptr = Box::into_raw(Box::new(snap));
                self.snapshots.insert(ptr as usize);
                ptr
            }
        }
    }

    /// Whether `ptr` is a live snapshot of this instance.
    pub(crate) fn owns(&self, ptr: *mut Snapshot<M>) -> bool {
        !ptr.is_null() && self.snapshots.contains(&(ptr as usize))
    }

    /// Makes a snapshot the current state.
    pub(crate) fn restore(&mut self, snap: &Snapshot<M>) {
        self.state = snap.state;
        self.experiment = snap.experiment;
        self.time = snap.time;
        self.last_successful_time = snap.last_successful_time;
        self.terminated = snap.terminated;
        self.model = snap.model.clone();
    }

    /// Frees a snapshot of this instance.
    pub(crate) fn free_state(&mut self, ptr: *mut Snapshot<M>) {
        if self.snapshots.remove(&(ptr as usize)) {
            // SAFETY: the address was in the set, so it came from Box::into_raw and is freed
            // exactly once (it has just been removed from the set).
            drop(unsafe { Box::from_raw(ptr) });
        }
    }

    /// Frees every snapshot still held (fmi2FreeInstance).
    pub(crate) fn free_all_states(&mut self) {
        for addr in std::mem::take(&mut self.snapshots) {
            // SAFETY: as in free_state: each address came from Box::into_raw, once.
            drop(unsafe { Box::from_raw(addr as *mut Snapshot<M>) });
        }
    }

    /// The frame of this FMU's serialized states: the magic and the hash of the GUID.
    fn frame() -> Frame {
        Frame {
            magic: *STATE_MAGIC,
            identity: fnv1a(M::INFO.guid().as_bytes(), 0),
        }
    }

    /// The bytes of a snapshot.
    pub(crate) fn serialize(snap: &Snapshot<M>) -> Vec<u8> {
        let mut w = StateWriter::new();
        Self::frame().begin(&mut w);
        w.u8(snap.state.to_byte());
        w.f64(snap.experiment.start_time);
        w.bool(snap.experiment.stop_time.is_some());
        w.f64(snap.experiment.stop_time.unwrap_or(0.0));
        w.bool(snap.experiment.tolerance.is_some());
        w.f64(snap.experiment.tolerance.unwrap_or(0.0));
        w.f64(snap.time);
        w.f64(snap.last_successful_time);
        w.bool(snap.terminated);
        snap.model.write_state(&mut w);
        Frame::seal(&mut w);
        w.into_bytes()
    }

    /// A snapshot from bytes, starting from a clone of the current model.
    pub(crate) fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot<M>, CodecError> {
        let mut r = Self::frame().open(bytes)?;
        let state =
            FmuState::from_byte(r.u8("state")?).ok_or(ReadError::BadValue { what: "state" })?;
        let start_time = r.f64("start time")?;
        let has_stop = r.bool("stop time flag")?;
        let stop = r.f64("stop time")?;
        let has_tol = r.bool("tolerance flag")?;
        let tol = r.f64("tolerance")?;
        let time = r.f64("time")?;
        let last_successful_time = r.f64("last successful time")?;
        let terminated = r.bool("terminated")?;
        let mut model = self.model.clone();
        model.read_state(&mut r)?;
        r.finish()?;
        Ok(Snapshot {
            state,
            experiment: Experiment {
                start_time,
                stop_time: has_stop.then_some(stop),
                tolerance: has_tol.then_some(tol),
            },
            time,
            last_successful_time,
            terminated,
            model,
        })
    }

    /// Adopts a deserialized snapshot into `reuse` or a new allocation.
    pub(crate) fn adopt(
        &mut self,
        snap: Snapshot<M>,
        reuse: Option<*mut Snapshot<M>>,
    ) -> *mut Snapshot<M> {
        match reuse {
            Some(ptr) => {
                // SAFETY: `ptr` is a live snapshot of this instance (checked by the caller).
                unsafe { *ptr = snap };
                ptr
            }
            None => {
                let ptr = Box::into_raw(Box::new(snap));
                self.snapshots.insert(ptr as usize);
                ptr
            }
        }
    }
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        self.free_all_states();
    }
}
