//! A minimal importer for tests: loads an FMU binary with libloading, resolves all 34
//! functions (failing like fmpy if one is missing) and records the log messages of each
//! instance. It calls the C functions as any importer would, including with bad arguments.

use core::ffi::{c_char, CStr};
use std::ffi::CString;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::ffi::*;
use crate::EXPORTED_FUNCTIONS;

type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Free = unsafe extern "C" fn(fmi2Component);
type Setup =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status;
type Simple = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type GetR = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status;
type SetR = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status;
type GetI = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status;
type SetI = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status;
type GetS = unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut fmi2String) -> fmi2Status;
type SetS = unsafe extern "C" fn(fmi2Component, *const u32, usize, *const fmi2String) -> fmi2Status;
type DoStep = unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status;
type GetState = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
type SetState = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
type StateSize = unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
type Serialize =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
type Deserialize =
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
type RealStatus = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut f64) -> fmi2Status;
type BoolStatus =
    unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status;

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
    lib: libloading::Library,
}

/// One log message: status, category, text.
pub type Message = (i32, String, String);

/// An instance of a loaded binary, freed on drop.
pub struct Slave<'a> {
    bin: &'a Binary,
    /// The raw instance pointer (NULL if instantiation failed).
    pub c: fmi2Component,
    messages: Box<Mutex<Vec<Message>>>,
}

extern "C" fn record(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    if env.is_null() || category.is_null() || message.is_null() {
        return;
    }
    // SAFETY: `env` is the Mutex<Vec<Message>> boxed by Slave; the strings are valid
    // NUL-terminated strings for the duration of the call.
    unsafe {
        let messages = &*(env as *const Mutex<Vec<Message>>);
        let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
        let msg = CStr::from_ptr(message).to_string_lossy().replace("%%", "%");
        if let Ok(mut m) = messages.lock() {
            m.push((status, cat, msg));
        }
    }
}

fn logger() -> fmi2CallbackLogger {
    type Fixed =
        extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String);
    // SAFETY: the FMUs of this project call the logger with the five named arguments only
    // (no variadic ones), which on SysV x86-64 and AAPCS64 is the same call as to this
    // non-variadic function.
    Some(unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(
                fmi2ComponentEnvironment,
                fmi2String,
                fmi2Status,
                fmi2String,
                fmi2String,
                ...
            ),
        >(record)
    })
}

impl Binary {
    /// Loads the binary and checks that all 34 functions are exported.
    pub fn load(path: &Path) -> Result<Binary, String> {
        // SAFETY: loading a library runs its initialisers; these are the project's own FMU
        // binaries, which have none besides Rust's.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))?;
        for name in EXPORTED_FUNCTIONS {
            // SAFETY: only the address is looked up, nothing is called.
            unsafe { lib.get::<*const ()>(name.as_bytes()) }
                .map_err(|e| format!("{} does not export {name}: {e}", path.display()))?;
        }
        Ok(Binary { lib })
    }

    /// A function of the binary.
    ///
    /// # Safety
    /// `T` must be the C signature of `name`.
    pub unsafe fn function<T: Copy>(&self, name: &str) -> T {
        // SAFETY: per the contract; all names were checked at load.
        *unsafe { self.lib.get::<T>(name.as_bytes()) }.expect("checked at load")
    }

    /// fmi2Instantiate as Co-Simulation with the given GUID and resource URI.
    pub fn instantiate(
        &self,
        name: &str,
        guid: &str,
        resources: Option<&str>,
        logging_on: bool,
    ) -> Slave<'_> {
        let messages: Box<Mutex<Vec<Message>>> = Box::default();
        let callbacks = fmi2CallbackFunctions {
            logger: logger(),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: (&*messages as *const Mutex<Vec<Message>>) as *mut _,
        };
        let name = CString::new(name).unwrap();
        let guid = CString::new(guid).unwrap();
        let res = resources.map(|r| CString::new(r).unwrap());
        // SAFETY: the fmi2Instantiate signature; valid strings and callbacks for the call
        // (the FMU copies what it keeps).
        let c = unsafe {
            self.function::<Instantiate>("fmi2Instantiate")(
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
            messages,
        }
    }
}

impl Slave<'_> {
    /// The messages logged so far.
    pub fn messages(&self) -> Vec<Message> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// The text of the last message.
    pub fn last_message(&self) -> String {
        self.messages()
            .last()
            .map(|m| m.2.clone())
            .unwrap_or_default()
    }

    fn simple(&self, name: &str) -> i32 {
        // SAFETY: `name` is a function of signature Simple; `c` is this slave's instance.
        unsafe { self.bin.function::<Simple>(name)(self.c) }
    }

    /// fmi2SetupExperiment(no tolerance, start, stop).
    pub fn setup(&self, start: f64, stop: Option<f64>) -> i32 {
        // SAFETY: fmi2SetupExperiment's signature.
        unsafe {
            self.bin.function::<Setup>("fmi2SetupExperiment")(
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
        self.simple("fmi2EnterInitializationMode")
    }
    /// fmi2ExitInitializationMode.
    pub fn exit(&self) -> i32 {
        self.simple("fmi2ExitInitializationMode")
    }
    /// fmi2Terminate.
    pub fn terminate(&self) -> i32 {
        self.simple("fmi2Terminate")
    }
    /// fmi2Reset.
    pub fn reset(&self) -> i32 {
        self.simple("fmi2Reset")
    }
    /// fmi2CancelStep.
    pub fn cancel_step(&self) -> i32 {
        self.simple("fmi2CancelStep")
    }
    /// fmi2DoStep.
    pub fn step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: fmi2DoStep's signature.
        unsafe { self.bin.function::<DoStep>("fmi2DoStep")(self.c, t, h, FMI2_FALSE) }
    }
    /// fmi2GetReal of `vrs`.
    pub fn get_real(&self, vrs: &[u32]) -> (i32, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        // SAFETY: fmi2GetReal's signature; arrays of vrs.len() elements.
        let s = unsafe {
            self.bin.function::<GetR>("fmi2GetReal")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    /// fmi2GetReal with raw pointers (for NULL tests).
    ///
    /// # Safety
    /// Non-NULL pointers must be valid for `n` elements.
    pub unsafe fn get_real_raw(&self, vr: *const u32, n: usize, out: *mut f64) -> i32 {
        // SAFETY: per the contract.
        unsafe { self.bin.function::<GetR>("fmi2GetReal")(self.c, vr, n, out) }
    }
    /// fmi2SetReal.
    pub fn set_real(&self, vrs: &[u32], values: &[f64]) -> i32 {
        assert_eq!(vrs.len(), values.len());
        // SAFETY: fmi2SetReal's signature; arrays of vrs.len() elements.
        unsafe {
            self.bin.function::<SetR>("fmi2SetReal")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
            )
        }
    }
    /// fmi2SetReal with raw pointers (for NULL tests).
    ///
    /// # Safety
    /// Non-NULL pointers must be valid for `n` elements.
    pub unsafe fn set_real_raw(&self, vr: *const u32, n: usize, values: *const f64) -> i32 {
        // SAFETY: per the contract.
        unsafe { self.bin.function::<SetR>("fmi2SetReal")(self.c, vr, n, values) }
    }
    /// fmi2GetInteger.
    pub fn get_integer(&self, vrs: &[u32]) -> (i32, Vec<i32>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: fmi2GetInteger's signature; arrays of vrs.len() elements.
        let s = unsafe {
            self.bin.function::<GetI>("fmi2GetInteger")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
            )
        };
        (s, out)
    }
    /// fmi2SetInteger.
    pub fn set_integer(&self, vrs: &[u32], values: &[i32]) -> i32 {
        // SAFETY: fmi2SetInteger's signature; arrays of vrs.len() elements.
        unsafe {
            self.bin.function::<SetI>("fmi2SetInteger")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
            )
        }
    }
    /// fmi2GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32]) -> (i32, Vec<bool>) {
        let mut out = vec![0; vrs.len()];
        // SAFETY: fmi2GetBoolean's signature (fmi2Boolean = int); arrays of vrs.len().
        let s = unsafe {
            self.bin.function::<GetI>("fmi2GetBoolean")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
            )
        };
        (s, out.into_iter().map(|b| b != 0).collect())
    }
    /// fmi2SetBoolean.
    pub fn set_boolean(&self, vrs: &[u32], values: &[bool]) -> i32 {
        let v: Vec<i32> = values.iter().map(|b| i32::from(*b)).collect();
        // SAFETY: fmi2SetBoolean's signature; arrays of vrs.len() elements.
        unsafe {
            self.bin.function::<SetI>("fmi2SetBoolean")(self.c, vrs.as_ptr(), vrs.len(), v.as_ptr())
        }
    }
    /// fmi2GetString.
    pub fn get_string(&self, vrs: &[u32]) -> (i32, Vec<String>) {
        let mut out: Vec<fmi2String> = vec![core::ptr::null(); vrs.len()];
        // SAFETY: fmi2GetString's signature; the returned strings are copied before the
        // next call.
        unsafe {
            let s = self.bin.function::<GetS>("fmi2GetString")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                out.as_mut_ptr(),
            );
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
        let owned: Vec<CString> = values.iter().map(|s| CString::new(*s).unwrap()).collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: fmi2SetString's signature; arrays of vrs.len() valid strings.
        unsafe {
            self.bin.function::<SetS>("fmi2SetString")(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                ptrs.as_ptr(),
            )
        }
    }
    /// fmi2GetFMUstate into `state`.
    pub fn get_state(&self, state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2GetFMUstate's signature; a writable slot.
        unsafe { self.bin.function::<GetState>("fmi2GetFMUstate")(self.c, state) }
    }
    /// fmi2SetFMUstate.
    // The handle is opaque: the FMU checks that it is one of its own before using it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_state(&self, state: fmi2FMUstate) -> i32 {
        // SAFETY: fmi2SetFMUstate's signature.
        unsafe { self.bin.function::<SetState>("fmi2SetFMUstate")(self.c, state) }
    }
    /// fmi2FreeFMUstate.
    pub fn free_state(&self, state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2FreeFMUstate's signature; a writable slot.
        unsafe { self.bin.function::<GetState>("fmi2FreeFMUstate")(self.c, state) }
    }
    /// fmi2SerializedFMUstateSize + fmi2SerializeFMUstate.
    // The handle is opaque: the FMU checks that it is one of its own before using it.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize(&self, state: fmi2FMUstate) -> (i32, Vec<u8>) {
        let mut size = 0usize;
        // SAFETY: the functions' signatures; a buffer of the reported size.
        unsafe {
            let s = self.bin.function::<StateSize>("fmi2SerializedFMUstateSize")(
                self.c, state, &mut size,
            );
            if s != 0 {
                return (s, Vec::new());
            }
            let mut bytes = vec![0u8; size];
            let s = self.bin.function::<Serialize>("fmi2SerializeFMUstate")(
                self.c,
                state,
                bytes.as_mut_ptr().cast(),
                size,
            );
            (s, bytes)
        }
    }
    /// fmi2DeSerializeFMUstate into `state`.
    pub fn deserialize(&self, bytes: &[u8], state: &mut fmi2FMUstate) -> i32 {
        // SAFETY: fmi2DeSerializeFMUstate's signature; `bytes` valid for its length.
        unsafe {
            self.bin.function::<Deserialize>("fmi2DeSerializeFMUstate")(
                self.c,
                bytes.as_ptr().cast(),
                bytes.len(),
                state,
            )
        }
    }
    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn last_successful_time(&self) -> (i32, f64) {
        let mut t = f64::NAN;
        // SAFETY: fmi2GetRealStatus's signature.
        let s = unsafe { self.bin.function::<RealStatus>("fmi2GetRealStatus")(self.c, 2, &mut t) };
        (s, t)
    }
    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn terminated(&self) -> (i32, bool) {
        let mut b = 0;
        // SAFETY: fmi2GetBooleanStatus's signature.
        let s =
            unsafe { self.bin.function::<BoolStatus>("fmi2GetBooleanStatus")(self.c, 3, &mut b) };
        (s, b != 0)
    }
}

impl Drop for Slave<'_> {
    fn drop(&mut self) {
        if !self.c.is_null() {
            // SAFETY: fmi2FreeInstance's signature; the instance is freed once.
            unsafe { self.bin.function::<Free>("fmi2FreeInstance")(self.c) }
        }
    }
}
