//! The bodies of the exported functions, generic over the model: pointer checks, the state
//! mask, `catch_unwind`, logging of every refusal. [`crate::export_fmi2`] emits thin
//! `extern "C"` wrappers that call these.
//!
//! Every function here is `unsafe` because its pointer arguments come from C: the caller
//! (the importer) promises what the FMI standard promises, namely that a non-NULL pointer
//! points to as many valid elements as the length argument says. NULL pointers, foreign
//! instance pointers (as far as a header check can tell), foreign FMU states, unknown value
//! references and sizes are all checked and refused with a logged message.

use core::ffi::{c_char, CStr};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::error::CallError;
use crate::ffi::*;
use crate::instance::{Instance, Snapshot, INSTANCE_MAGIC};
use crate::logging::{Category, Logger};
use crate::model::{Environment, Model};
use crate::state::{mask, StateMask};
use crate::status::Status;
use crate::uri::resource_path;

/// fmi2GetTypesPlatform.
pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_owned()
    }
}

/// The instance behind `c`, if `c` is non-NULL and carries the instance header.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`instantiate`] for the same `M` and not yet freed.
#[inline(always)]
unsafe fn instance<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    if c.is_null() || !c.cast::<Instance<M>>().is_aligned() {
        return None;
    }
    // SAFETY: per this function's contract `c` came from Box::into_raw of an Instance<M>;
    // the magic check refuses (most) pointers that did not.
    let inst = unsafe { &mut *c.cast::<Instance<M>>() };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

/// Runs `op` on the instance if its state is in `allowed`, catching panics; every refusal is
/// logged and moves the instance to the error state. The usual path is a mask test and
/// `op`: logging, messages and refusals are out of line.
///
/// # Safety
/// As for [`instance`].
#[inline(always)]
unsafe fn call<M: Model>(
    c: fmi2Component,
    function: &'static str,
    allowed: StateMask,
    op: impl FnOnce(&mut Instance<M>) -> Result<Status, CallError>,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return Status::Error.to_c();
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if inst.logger.is_enabled(Category::Calls) {
            log_call(inst, function);
        }
        if !allowed.contains(inst.state) {
            return illegal_state(inst, function, allowed);
        }
        match op(&mut *inst) {
            Ok(status) => status,
            Err(e) => refuse(inst, &e),
        }
    }));
    match outcome {
        Ok(status) => status.to_c(),
        Err(payload) => panicked(inst, function, payload),
    }
}

#[cold]
#[inline(never)]
fn log_call<M: Model>(inst: &Instance<M>, function: &'static str) {
    inst.logger.log(Status::Ok, Category::Calls, function);
}

#[cold]
#[inline(never)]
fn illegal_state<M: Model>(
    inst: &mut Instance<M>,
    function: &'static str,
    expected: StateMask,
) -> Status {
    let e = CallError::IllegalState {
        function,
        expected,
        actual: inst.state,
    };
    inst.refuse(&e)
}

#[cold]
#[inline(never)]
fn refuse<M: Model>(inst: &mut Instance<M>, e: &CallError) -> Status {
    inst.refuse(e)
}

#[cold]
#[inline(never)]
fn panicked<M: Model>(
    inst: &mut Instance<M>,
    function: &'static str,
    payload: Box<dyn std::any::Any + Send>,
) -> fmi2Status {
    let e = CallError::Panic {
        function,
        message: panic_message(payload.as_ref()),
    };
    // Logging can only panic on allocation failure; then give up quietly.
    let _ = catch_unwind(AssertUnwindSafe(|| inst.refuse(&e)));
    Status::Error.to_c()
}

/// A slice from a C array: empty for length 0 (whatever the pointer), else the pointer
/// must be non-NULL and aligned.
///
/// # Safety
/// A non-NULL `ptr` points to `len` valid `T` that outlive `'a`.
#[inline(always)]
unsafe fn input<'a, T>(
    ptr: *const T,
    len: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a [T], CallError> {
    if len == 0 {
        return Ok(&[]);
    }
    check_array(ptr, len, function, argument)?;
    // SAFETY: non-NULL, aligned, size in range (checked); validity per the contract.
    Ok(unsafe { core::slice::from_raw_parts(ptr, len) })
}

/// Like [`input`], for an array the function writes.
///
/// # Safety
/// A non-NULL `ptr` points to `len` writable `T`, not aliased during the call.
#[inline(always)]
unsafe fn output<'a, T>(
    ptr: *mut T,
    len: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a mut [T], CallError> {
    if len == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, len, function, argument)?;
    // SAFETY: as in `input`, plus exclusivity per the contract.
    Ok(unsafe { core::slice::from_raw_parts_mut(ptr, len) })
}

#[inline(always)]
fn check_array<T>(
    ptr: *const T,
    len: usize,
    function: &'static str,
    argument: &'static str,
) -> Result<(), CallError> {
    if ptr.is_null() {
        return Err(CallError::NullPointer { function, argument });
    }
    if !ptr.is_aligned() {
        return Err(CallError::Unsupported {
            function,
            why: "the array pointer is not aligned for its element type",
        });
    }
    if len
        .checked_mul(size_of::<T>())
        .is_none_or(|b| b > isize::MAX as usize)
    {
        return Err(CallError::BadSize {
            function,
            expected: isize::MAX as usize / size_of::<T>().max(1),
            actual: len,
        });
    }
    Ok(())
}

/// A Rust string from a C string.
///
/// # Safety
/// A non-NULL `ptr` is NUL-terminated and valid for the call.
unsafe fn string<'a>(
    ptr: *const c_char,
    function: &'static str,
    argument: &'static str,
) -> Result<&'a str, CallError> {
    if ptr.is_null() {
        return Err(CallError::NullPointer { function, argument });
    }
    // SAFETY: non-NULL and NUL-terminated per the contract.
    unsafe { CStr::from_ptr(ptr) }
        .to_str()
        .map_err(|_| CallError::NotUtf8 { function, argument })
}

/// fmi2Instantiate. Returns NULL (after logging why, when a logger exists) for a NULL
/// callbacks struct or logger, a NULL or empty instance name, Model Exchange, a wrong GUID,
/// or a model that cannot start.
///
/// # Safety
/// Non-NULL pointers are valid NUL-terminated strings / a valid callbacks struct.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() || !functions.is_aligned() {
            return core::ptr::null_mut();
        }
        // SAFETY: non-NULL and aligned; valid per the contract. Copied: the importer need
        // not keep the struct alive.
        let functions = unsafe { *functions };
        if functions.logger.is_none() {
            return core::ptr::null_mut();
        }
        const F: &str = "fmi2Instantiate";
        // SAFETY: per the contract.
        let name = unsafe { string(instance_name, F, "instanceName") };
        let shown_name = name.as_deref().unwrap_or("");
        let logger = Logger::new(
            functions.logger,
            functions.component_environment,
            shown_name,
            logging_on != FMI2_FALSE,
        );
        let fail = |message: String| {
            logger.log(Status::Error, Category::Error, &message);
            core::ptr::null_mut()
        };
        let name = match name {
            Ok("") => {
                return fail(format!(
                    "{F}: expected a non-empty instanceName but was \"\""
                ))
            }
            Ok(n) => n.to_owned(),
            Err(e) => return fail(e.to_string()),
        };
        if fmu_type != FMI2_CO_SIMULATION {
            return fail(format!(
                "{F}: expected fmuType fmi2CoSimulation (1) but was {fmu_type}: this FMU supports Co-Simulation only"
            ));
        }
        let expected_guid = M::INFO.guid();
        // SAFETY: per the contract.
        match unsafe { string(guid, F, "fmuGUID") } {
            Ok(g) if g == expected_guid => {}
            Ok(g) => {
                return fail(format!(
                    "{F}: expected GUID {expected_guid} but was {g}: the modelDescription.xml does not belong to this binary"
                ))
            }
            Err(e) => return fail(e.to_string()),
        }
        let resource_dir = if resource_location.is_null() {
            None
        } else {
            // SAFETY: per the contract.
            match unsafe { string(resource_location, F, "fmuResourceLocation") } {
                Ok(uri) => match resource_path(uri) {
                    Ok(path) => Some(path),
                    Err(e) => {
                        logger.log(
                            Status::Warning,
                            Category::Warning,
                            &format!("{F}: fmuResourceLocation ignored: {e}"),
                        );
                        None
                    }
                },
                Err(e) => {
                    logger.log(Status::Warning, Category::Warning, &e.to_string());
                    None
                }
            }
        };
        let env = Environment {
            instance_name: name,
            resource_dir,
        };
        match Instance::<M>::new(env, logger) {
            Ok(inst) => Box::into_raw(Box::new(inst)).cast(),
            Err(e) => {
                let logger = Logger::new(
                    functions.logger,
                    functions.component_environment,
                    shown_name,
                    false,
                );
                logger.log(Status::Error, Category::Error, &e.to_string());
                core::ptr::null_mut()
            }
        }
    }));
    outcome.unwrap_or(core::ptr::null_mut())
}

/// fmi2FreeInstance: NULL does nothing; frees the saved FMU states too. Logged in logCalls
/// like every other call, before the instance is gone (the importer's logger is valid
/// until fmi2FreeInstance returns).
///
/// # Safety
/// As for `call`; `c` is not used afterwards.
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: forwarded contract.
    let Some(inst) = (unsafe { instance::<M>(c) }) else {
        return;
    };
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if inst.logger.is_enabled(Category::Calls) {
            log_call(inst, "fmi2FreeInstance");
        }
        // SAFETY: `c` is a live instance (checked above) from Box::into_raw; the magic is
        // cleared so that a second free of the same pointer is refused, as far as the
        // memory is still readable.
        let mut inst = unsafe { Box::from_raw(c.cast::<Instance<M>>()) };
        inst.magic = 0;
        drop(inst);
    }));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// As for `call`; `categories` points to `n` valid strings when `n > 0`.
pub unsafe fn set_debug_logging<M: Model>(
    c: fmi2Component,
    logging_on: fmi2Boolean,
    n: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::SET_DEBUG_LOGGING, |inst| {
            let ptrs = input(categories, n, F, "categories[]")?;
            let mut names = Vec::with_capacity(n);
            for p in ptrs {
                names.push(string(*p, F, "categories[i]")?);
            }
            inst.set_debug_logging(logging_on != FMI2_FALSE, &names)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// As for `call`.
pub unsafe fn setup_experiment<M: Model>(
    c: fmi2Component,
    tolerance_defined: fmi2Boolean,
    tolerance: f64,
    start_time: f64,
    stop_time_defined: fmi2Boolean,
    stop_time: f64,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, "fmi2SetupExperiment", mask::SETUP_EXPERIMENT, |inst| {
            inst.setup_experiment(
                (tolerance_defined != FMI2_FALSE).then_some(tolerance),
                start_time,
                (stop_time_defined != FMI2_FALSE).then_some(stop_time),
            )
        })
    }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// As for `call`.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            "fmi2EnterInitializationMode",
            mask::ENTER_INITIALIZATION_MODE,
            |inst| inst.enter_initialization_mode(),
        )
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// As for `call`.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(
            c,
            "fmi2ExitInitializationMode",
            mask::EXIT_INITIALIZATION_MODE,
            |inst| inst.exit_initialization_mode(),
        )
    }
}

/// fmi2Terminate.
///
/// # Safety
/// As for `call`.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { call::<M>(c, "fmi2Terminate", mask::TERMINATE, |inst| inst.terminate()) }
}

/// fmi2Reset.
///
/// # Safety
/// As for `call`.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { call::<M>(c, "fmi2Reset", mask::RESET, |inst| inst.reset()) }
}

macro_rules! getter {
    // The C and Rust types are the same (fmi2Real = f64, fmi2Integer = i32): the model
    // writes into the caller's array, so a Get every step allocates nothing.
    (@read $inst:ident, $method:ident, $vrs:ident, $out:ident, direct) => {
        $inst.$method($vrs, $out)
    };
    (@read $inst:ident, $method:ident, $vrs:ident, $out:ident, $rust:ty, $to_c:expr) => {{
        let mut tmp: Vec<$rust> = vec![Default::default(); $vrs.len()];
        let status = $inst.$method($vrs, &mut tmp)?;
        for (o, v) in $out.iter_mut().zip(tmp) {
            *o = $to_c(v);
        }
        Ok(status)
    }};
    ($(#[$doc:meta])* $fn:ident, $method:ident, $name:literal, $c:ty, $($how:tt)+) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `call`; `vr` and `value` point to `nvr` elements when `nvr > 0`.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *mut $c,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                call::<M>(c, $name, mask::GET, |inst| {
                    let vrs = input(vr, nvr, $name, "vr[]")?;
                    let out = output(value, nvr, $name, "value[]")?;
                    getter!(@read inst, $method, vrs, out, $($how)+)
                })
            }
        }
    };
}

macro_rules! setter {
    // Same C and Rust types: the caller's array is passed on as it is.
    (@write $inst:ident, $method:ident, $vrs:ident, $values:ident, direct) => {
        $inst.$method($vrs, $values)
    };
    (@write $inst:ident, $method:ident, $vrs:ident, $values:ident, $from_c:expr) => {{
        let converted: Vec<_> = $values.iter().map($from_c).collect();
        $inst.$method($vrs, &converted)
    }};
    ($(#[$doc:meta])* $fn:ident, $method:ident, $name:literal, $c:ty, $($how:tt)+) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// As for `call`; `vr` and `value` point to `nvr` elements when `nvr > 0`.
        pub unsafe fn $fn<M: Model>(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            nvr: usize,
            value: *const $c,
        ) -> fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                call::<M>(c, $name, mask::SET, |inst| {
                    let vrs = input(vr, nvr, $name, "vr[]")?;
                    let values = input(value, nvr, $name, "value[]")?;
                    setter!(@write inst, $method, vrs, values, $($how)+)
                })
            }
        }
    };
}

getter!(
    /// fmi2GetReal.
    get_real, get_real, "fmi2GetReal", fmi2Real, direct
);
getter!(
    /// fmi2GetInteger.
    get_integer, get_integer, "fmi2GetInteger", fmi2Integer, direct
);
getter!(
    /// fmi2GetBoolean.
    get_boolean, get_boolean, "fmi2GetBoolean", fmi2Boolean, bool, |v: bool| if v { FMI2_TRUE } else { FMI2_FALSE }
);
setter!(
    /// fmi2SetReal.
    set_real, set_real, "fmi2SetReal", fmi2Real, direct
);
setter!(
    /// fmi2SetInteger.
    set_integer, set_integer, "fmi2SetInteger", fmi2Integer, direct
);
setter!(
    /// fmi2SetBoolean.
    set_boolean, set_boolean, "fmi2SetBoolean", fmi2Boolean, |v: &i32| *v != FMI2_FALSE
);

/// fmi2GetString: the strings stay valid until the next call of this instance.
///
/// # Safety
/// As for `call`; `vr` and `value` point to `nvr` elements when `nvr > 0`.
pub unsafe fn get_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET, |inst| {
            let vrs = input(vr, nvr, F, "vr[]")?;
            let out = output(value, nvr, F, "value[]")?;
            let strings = inst.get_string(vrs)?;
            for (o, s) in out.iter_mut().zip(strings) {
                *o = s.as_ptr();
            }
            Ok(Status::Ok)
        })
    }
}

/// fmi2SetString.
///
/// # Safety
/// As for `call`; `vr` and `value` point to `nvr` elements when `nvr > 0`, each string
/// NUL-terminated.
pub unsafe fn set_string<M: Model>(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::SET, |inst| {
            let vrs = input(vr, nvr, F, "vr[]")?;
            let ptrs = input(value, nvr, F, "value[]")?;
            let mut values = Vec::with_capacity(nvr);
            for p in ptrs {
                values.push(string(*p, F, "value[i]")?);
            }
            inst.set_string(vrs, &values)
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// As for `call`.
pub unsafe fn do_step<M: Model>(
    c: fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior_to_current_point: fmi2Boolean,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, "fmi2DoStep", mask::DO_STEP, |inst| {
            inst.do_step(current_communication_point, communication_step_size)
        })
    }
}

/// fmi2CancelStep: only legal in stepInProgress, which this FMU never enters.
///
/// # Safety
/// As for `call`.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { call::<M>(c, "fmi2CancelStep", mask::CANCEL_STEP, |_| Ok(Status::Ok)) }
}

const LAST_SUCCESSFUL_TIME: fmi2StatusKind = 2;
const TERMINATED: fmi2StatusKind = 3;

/// fmi2GetStatus: fmi2DoStepStatus is only defined after fmi2Pending, never returned here.
///
/// # Safety
/// As for `call`.
pub unsafe fn get_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Status,
) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET_STATUS, |_| {
            Err(CallError::BadStatusKind {
                function: F,
                kind,
                expected:
                    "none (fmi2DoStepStatus needs an asynchronous step, which this FMU never runs)",
            })
        })
    }
}

/// fmi2GetRealStatus(fmi2LastSuccessfulTime).
///
/// # Safety
/// As for `call`; `value` is NULL or writable.
pub unsafe fn get_real_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut f64,
) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET_STATUS, |inst| {
            if kind != LAST_SUCCESSFUL_TIME {
                return Err(CallError::BadStatusKind {
                    function: F,
                    kind,
                    expected: "fmi2LastSuccessfulTime (2)",
                });
            }
            output(value, 1, F, "value")?[0] = inst.last_successful_time();
            Ok(Status::Ok)
        })
    }
}

/// fmi2GetIntegerStatus: no integer status kind exists.
///
/// # Safety
/// As for `call`.
pub unsafe fn get_integer_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2Integer,
) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET_STATUS, |_| {
            Err(CallError::BadStatusKind {
                function: F,
                kind,
                expected: "none (FMI 2.0 defines no integer status)",
            })
        })
    }
}

/// fmi2GetBooleanStatus(fmi2Terminated).
///
/// # Safety
/// As for `call`; `value` is NULL or writable.
pub unsafe fn get_boolean_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET_STATUS, |inst| {
            if kind != TERMINATED {
                return Err(CallError::BadStatusKind {
                    function: F,
                    kind,
                    expected: "fmi2Terminated (3)",
                });
            }
            output(value, 1, F, "value")?[0] = if inst.terminated() {
                FMI2_TRUE
            } else {
                FMI2_FALSE
            };
            Ok(Status::Ok)
        })
    }
}

/// fmi2GetStringStatus: fmi2PendingStatus is only defined after fmi2Pending.
///
/// # Safety
/// As for `call`.
pub unsafe fn get_string_status<M: Model>(
    c: fmi2Component,
    kind: fmi2StatusKind,
    _value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::GET_STATUS, |_| {
            Err(CallError::BadStatusKind {
                function: F,
                kind,
                expected:
                    "none (fmi2PendingStatus needs an asynchronous step, which this FMU never runs)",
            })
        })
    }
}

/// fmi2GetFMUstate: a new state, or overwrites `*state` if it is one of this instance's.
///
/// # Safety
/// As for `call`; `state` is NULL or points to a writable fmi2FMUstate.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::FMU_STATE, |inst| {
            let slot = &mut output(state, 1, F, "FMUstate")?[0];
            let current = slot.cast::<Snapshot<M>>();
            let reuse = if current.is_null() {
                None
            } else if inst.owns(current) {
                Some(current)
            } else {
                return Err(CallError::UnknownFmuState { function: F });
            };
            *slot = inst.save_state(reuse).cast();
            Ok(Status::Ok)
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// As for `call`.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::SET_FMU_STATE, |inst| {
            let ptr = state.cast::<Snapshot<M>>();
            if state.is_null() {
                return Err(CallError::NullPointer {
                    function: F,
                    argument: "FMUstate",
                });
            }
            if !inst.owns(ptr) {
                return Err(CallError::UnknownFmuState { function: F });
            }
            // A live snapshot of this instance (checked), distinct from `inst`; the
            // enclosing unsafe block covers this read.
            let snap = (*ptr).clone();
            inst.restore(&snap);
            Ok(Status::Ok)
        })
    }
}

/// fmi2FreeFMUstate: `*state` NULL does nothing; sets `*state` to NULL.
///
/// # Safety
/// As for `call`; `state` is NULL or points to a writable fmi2FMUstate.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::FMU_STATE, |inst| {
            let slot = &mut output(state, 1, F, "FMUstate")?[0];
            let ptr = slot.cast::<Snapshot<M>>();
            if ptr.is_null() {
                return Ok(Status::Ok);
            }
            if !inst.owns(ptr) {
                return Err(CallError::UnknownFmuState { function: F });
            }
            inst.free_state(ptr);
            *slot = core::ptr::null_mut();
            Ok(Status::Ok)
        })
    }
}

/// The bytes of one of this instance's states.
fn serialized<M: Model>(
    inst: &Instance<M>,
    state: fmi2FMUstate,
    function: &'static str,
) -> Result<Vec<u8>, CallError> {
    let ptr = state.cast::<Snapshot<M>>();
    if !inst.owns(ptr) {
        return Err(CallError::UnknownFmuState { function });
    }
    // SAFETY: a live snapshot of this instance (checked).
    Ok(Instance::<M>::serialize(unsafe { &*ptr }))
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// As for `call`; `size` is NULL or writable.
pub unsafe fn serialized_fmu_state_size<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::FMU_STATE, |inst| {
            let out = output(size, 1, F, "size")?;
            out[0] = serialized(inst, state, F)?.len();
            Ok(Status::Ok)
        })
    }
}

/// fmi2SerializeFMUstate: `size` must be the one fmi2SerializedFMUstateSize gave.
///
/// # Safety
/// As for `call`; `bytes` points to `size` writable bytes.
pub unsafe fn serialize_fmu_state<M: Model>(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::FMU_STATE, |inst| {
            let data = serialized(inst, state, F)?;
            if size != data.len() {
                return Err(CallError::BadSize {
                    function: F,
                    expected: data.len(),
                    actual: size,
                });
            }
            let out = output(bytes.cast::<u8>(), size, F, "serializedState[]")?;
            out.copy_from_slice(&data);
            Ok(Status::Ok)
        })
    }
}

/// fmi2DeSerializeFMUstate: into `*state` if it is one of this instance's, else new.
///
/// # Safety
/// As for `call`; `bytes` points to `size` bytes; `state` is NULL or writable.
pub unsafe fn deserialize_fmu_state<M: Model>(
    c: fmi2Component,
    bytes: *const fmi2Byte,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, F, mask::FMU_STATE, |inst| {
            let data = input(bytes.cast::<u8>(), size, F, "serializedState[]")?;
            let slot = &mut output(state, 1, F, "FMUstate")?[0];
            let current = slot.cast::<Snapshot<M>>();
            let reuse = if current.is_null() {
                None
            } else if inst.owns(current) {
                Some(current)
            } else {
                return Err(CallError::UnknownFmuState { function: F });
            };
            let snap = inst.deserialize(data).map_err(CallError::Codec)?;
            *slot = inst.adopt(snap, reuse).cast();
            Ok(Status::Ok)
        })
    }
}

/// A function whose capability flag is false: checks the state, then refuses.
///
/// # Safety
/// As for `call`.
pub unsafe fn unsupported<M: Model>(
    c: fmi2Component,
    function: &'static str,
    allowed: StateMask,
    why: &'static str,
) -> fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        call::<M>(c, function, allowed, |_| {
            Err(CallError::Unsupported { function, why })
        })
    }
}
