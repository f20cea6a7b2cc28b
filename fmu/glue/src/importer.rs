//! A minimal importer for tests: loads an FMU binary with libloading, resolves all 34
//! functions (failing like fmpy if one is missing) and records the log messages of each
//! instance. It calls the C functions as any importer would, including with bad arguments.

use core::ffi::{c_char, c_void, CStr};
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use crate::ffi::logger::{callbacks, LogEnvironment};
use crate::ffi::*;

/// The path of a workspace cdylib built for the running test: `lib<crate>.so` beside the
/// test executable (target/<profile>/deps, where `cargo test` puts the library it builds
/// for the test) or else in the profile folder (where `cargo build` puts it).
pub fn cdylib_path(crate_name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("target/<profile>/deps layout");
    let file = format!("lib{}.so", crate_name.replace('-', "_"));
    let beside = deps.join(&file);
    if beside.exists() {
        return beside;
    }
    deps.parent().map_or(beside.clone(), |p| p.join(&file))
}

/// A loaded FMU binary.
pub struct Binary {
    library: Library,
}

/// One log message: status, category, text.
pub type Message = (i32, String, String);

/// The messages of one instance, shared with its [`Slave`]: a handle taken before the
/// slave is dropped still reads what the FMU logged while fmi2FreeInstance ran.
#[derive(Clone, Debug, Default)]
pub struct MessageLog(Arc<Mutex<Vec<Message>>>);

impl MessageLog {
    /// The messages logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.0.lock().map(|m| m.clone()).unwrap_or_default()
    }
}

/// Texts as the C array of strings an fmi2 function takes, valid while this lives.
struct CStrings {
    _owned: Vec<CString>,
    pointers: Vec<*const c_char>,
}

impl CStrings {
    fn new(texts: &[&str]) -> CStrings {
        let owned: Vec<CString> = texts.iter().map(|t| CString::new(*t).unwrap()).collect();
        let pointers = owned.iter().map(|t| t.as_ptr()).collect();
        CStrings {
            _owned: owned,
            pointers,
        }
    }
}

/// An instance of a loaded binary, freed on drop.
pub struct Slave<'a> {
    bin: &'a Binary,
    /// The raw instance pointer (NULL if instantiation failed).
    pub c: fmi2Component,
    // The FMU's logger points at both until `drop` has freed the instance.
    _environment: Box<LogEnvironment>,
    messages: MessageLog,
}

/// The sink of the shared C logger: appends the formatted message to the slave's list.
unsafe extern "C" fn record(
    user: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    if user.is_null() || category.is_null() || message.is_null() {
        return;
    }
    // SAFETY: `user` is the Mutex<Vec<Message>> of the slave's MessageLog, an Arc the
    // slave holds until after fmi2FreeInstance has returned; the strings are valid
    // NUL-terminated strings for the duration of the call.
    unsafe {
        let messages = &*(user as *const Mutex<Vec<Message>>);
        let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
        let msg = CStr::from_ptr(message).to_string_lossy().into_owned();
        if let Ok(mut m) = messages.lock() {
            m.push((status, cat, msg));
        }
    }
}

impl Binary {
    /// Loads the binary and checks that all 34 functions are exported.
    pub fn load(path: &Path) -> Result<Binary, String> {
        // SAFETY: these are the project's own FMU binaries, whose initialisers are Rust's
        // and whose fmi2 functions are checked against the one declaration when built.
        let library = unsafe { Library::load(path) }.map_err(|e| e.to_string())?;
        Ok(Binary { library })
    }

    /// The binary's functions.
    pub fn functions(&self) -> &Functions {
        self.library.functions()
    }

    /// fmi2Instantiate as Co-Simulation with the given GUID and resource URI.
    pub fn instantiate(
        &self,
        name: &str,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Slave<'_> {
        let messages = MessageLog::default();
        let environment = Box::new(LogEnvironment {
            sink: record,
            user: Arc::as_ptr(&messages.0).cast_mut().cast(),
        });
        let callbacks = callbacks(&*environment);
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: the fmi2Instantiate signature; valid strings and callbacks for the call
        // (the FMU copies what it keeps).
        let c = unsafe {
            (self.functions().instantiate)(
                name.as_ptr(),
                FMI2_CO_SIMULATION,
                guid.as_ptr(),
                res.as_ref().map_or(core::ptr::null(), |r| r.as_ptr()),
                &callbacks,
                FMI2_FALSE,
                if logging_on { FMI2_TRUE } else { FMI2_FALSE },
            )
        };
        Slave {
            bin: self,
            c,
            _environment: environment,
            messages,
        }
    }
}

impl Slave<'_> {
    /// The messages logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.messages.messages()
    }

    /// A handle on this instance's messages that outlives it.
    pub fn message_log(&self) -> MessageLog {
        self.messages.clone()
    }

    /// The text of the last message.
    pub fn last_message(&self) -> String {
        self.messages()
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }

    fn f(&self) -> &Functions {
        self.bin.functions()
    }

    fn simple(&self, function: fmi2TerminateTYPE) -> i32 {
        // SAFETY: a function of the binary taking only the instance; `c` is this slave's.
        unsafe { function(self.c) }
    }

    /// fmi2SetDebugLogging(on, categories).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> i32 {
        let categories = CStrings::new(categories);
        // SAFETY: fmi2SetDebugLogging's signature; an array of categories.len() valid
        // strings for the call.
        unsafe {
            (self.f().set_debug_logging)(
                self.c,
                if on { FMI2_TRUE } else { FMI2_FALSE },
                categories.pointers.len(),
                categories.pointers.as_ptr(),
            )
        }
    }

    /// fmi2SetupExperiment(no tolerance, start, stop).
    pub fn setup(&self, start: f64, stop: Option<f64>) -> i32 {
        // SAFETY: fmi2SetupExperiment's signature.
        unsafe {
            (self.f().setup_experiment)(
                self.c,
                FMI2_FALSE,
                0.0,
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    /// fmi2EnterInitializationMode.
    pub fn enter(&self) -> i32 {
        self.simple(self.f().enter_initialization_mode)
    }
    /// fmi2ExitInitializationMode.
    pub fn exit(&self) -> i32 {
        self.simple(self.f().exit_initialization_mode)
    }
    /// fmi2Terminate.
    pub fn terminate(&self) -> i32 {
        self.simple(self.f().terminate)
    }
    /// fmi2Reset.
    pub fn reset(&self) -> i32 {
        self.simple(self.f().reset)
    }
    /// fmi2CancelStep.
    pub fn cancel_step(&self) -> i32 {
        self.simple(self.f().cancel_step)
    }
    /// fmi2DoStep.
    pub fn step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: fmi2DoStep's signature.
        unsafe { (self.f().do_step)(self.c, t, h, FMI2_FALSE) }
    }
    /// fmi2GetReal of `vrs`.
    pub fn get_real(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: fmi2GetReal's signature; arrays of vrs.len() elements.
        let s = unsafe { (self.f().get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// fmi2GetReal with raw pointers (for NULL tests).
    ///
    /// # Safety
    /// Non-NULL pointers must be valid for `n` elements.
    pub unsafe fn get_real_raw(&self, vr: *const u32, n: usize, out: *mut f64) -> i32 {
        // SAFETY: per the contract.
        unsafe { (self.f().get_real)(self.c, vr, n, out) }
    }
    /// fmi2SetReal.
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: fmi2SetReal's signature; arrays of vrs.len() elements.
        unsafe { (self.f().set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2SetReal with raw pointers (for NULL tests).
    ///
    /// # Safety
    /// Non-NULL pointers must be valid for `n` elements.
    pub unsafe fn set_real_raw(&self, vr: *const u32, n: usize, values: *const f64) -> i32 {
        // SAFETY: per the contract.
        unsafe { (self.f().set_real)(self.c, vr, n, values) }
    }
    /// fmi2GetInteger.
    pub fn get_integer(&self, vrs: &[u32]) -> (i32, Vec<i32>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: fmi2GetInteger's signature; arrays of vrs.len() elements.
        let s =
            unsafe { (self.f().get_integer)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    /// fmi2SetInteger.
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> i32 {
        // SAFETY: fmi2SetInteger's signature; arrays of vrs.len() elements.
        unsafe { (self.f().set_integer)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32]) -> (i32, Vec<bool>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: fmi2GetBoolean's signature (fmi2Boolean = int); arrays of vrs.len().
        let s =
            unsafe { (self.f().get_boolean)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out.into_iter().map(|b| b != 0).collect())
    }
    /// fmi2SetBoolean.
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> i32 {
        let v: Vec<i32> = values.iter().map(|b| i32::from(*b)).collect();
        // SAFETY: fmi2SetBoolean's signature; arrays of vrs.len() elements.
        unsafe { (self.f().set_boolean)(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr()) }
    }
    /// fmi2GetString.
    pub fn get_string(&self, vrs: &[u32]) -> (i32, Vec<String>) {
        let mut out: Vec<fmi2String> = vec![core::ptr::null(); vrs.len()];
        // SAFETY: fmi2GetString's signature; the returned strings are copied before the
        // next call.
        unsafe {
            let s = (self.f().get_string)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr());
            let strings = out
                .iter()
                .map(|p| {
                    if p.is_null() {
                        String::new()
                    } else {
                        CStr::from_ptr(*p).to_string_lossy().into_owned()
                    }
                })
                .collect();
            (s, strings)
        }
    }
    /// fmi2SetString.
    pub fn set_string(&self, vrs: &[u32], values: &[&str]) -> i32 {
        let values = CStrings::new(values);
        let ptrs = values.pointers.as_ptr();
        // SAFETY: fmi2SetString's signature; arrays of vrs.len() valid strings.
        unsafe { (self.f().set_string)(self.c, vrs.as_ptr(), vrs.len(), ptrs) }
    }
    /// fmi2GetFMUstate into `state`.
    pub fn get_state(&self, state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2GetFMUstate's signature; a writable slot.
        unsafe { (self.f().get_fmu_state)(self.c, state) }
    }
    /// fmi2SetFMUstate.
    // The handle is opaque: the FMU checks that it is one of its own before using it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, state: fmi2FMUstate) -> i32 {
        // SAFETY: fmi2SetFMUstate's signature.
        unsafe { (self.f().set_fmu_state)(self.c, state) }
    }
    /// fmi2FreeFMUstate.
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2FreeFMUstate's signature; a writable slot.
        unsafe { (self.f().free_fmu_state)(self.c, state) }
    }
    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    // The handle is opaque: the FMU checks that it is one of its own before using it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, state: fmi2FMUstate) -> (i32, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: the functions' signatures; a buffer of the reported size.
        unsafe {
            let s = (self.f().serialized_fmu_state_size)(self.c, state, &mut size);
            if s != 0 {
                return (s, Vec::new());
            }
            let mut bytes = vec![0u8; size];
            let s = (self.f().serialize_fmu_state)(self.c, state, bytes.as_mut_ptr().cast(), size);
            (s, bytes)
        }
    }
    /// fmi2DeSerializeFMUstate into `state`.
    pub fn deserialize(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2DeSerializeFMUstate's signature; `bytes` valid for its length.
        unsafe {
            (self.f().deserialize_fmu_state)(self.c, bytes.as_ptr().cast(), bytes.len(), state)
        }
    }
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (i32, f64) {
        let mut t = f64::NAN;
        // SAFETY: fmi2GetRealStatus's signature.
        let s = unsafe { (self.f().get_real_status)(self.c, 2, &mut t) };
        (s, t)
    }
    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> (i32, bool) {
        let mut b = 0;
        // SAFETY: fmi2GetBooleanStatus's signature.
        let s = unsafe { (self.f().get_boolean_status)(self.c, 3, &mut b) };
        (s, b != 0)
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: fmi2FreeInstance's signature; the instance is freed once.
            unsafe { (self.f().free_instance)(self.c) }
        }
    }
}
