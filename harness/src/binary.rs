//! Loading an FMU's shared library with libloading and resolving all 34 FMI 2.0 CS
//! functions; the C types of the FMI 2.0 ABI.
use std::ffi::{c_char, c_int, c_void, CStr};
use std::fmt;
use std::path::{Path, PathBuf};

use libloading::Library;

use crate::{Error, Result};

/// `fmi2Component`.
pub(crate) type Component = *mut c_void;
/// `fmi2Status` as returned across the ABI.
pub(crate) type RawStatus = c_int;

/// An `fmi2Status`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    /// `fmi2OK`.
    Ok,
    /// `fmi2Warning`.
    Warning,
    /// `fmi2Discard`.
    Discard,
    /// `fmi2Error`.
    Error,
    /// `fmi2Fatal`.
    Fatal,
    /// `fmi2Pending` (only for asynchronous steps, which the harness never requests).
    Pending,
    /// A value outside the enumeration: treated as fatal.
    Invalid(i32),
}

impl Status {
    pub(crate) fn from_raw(raw: RawStatus) -> Self {
        match raw {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            other => Status::Invalid(other),
        }
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("fmi2OK"),
            Status::Warning => f.write_str("fmi2Warning"),
            Status::Discard => f.write_str("fmi2Discard"),
            Status::Error => f.write_str("fmi2Error"),
            Status::Fatal => f.write_str("fmi2Fatal"),
            Status::Pending => f.write_str("fmi2Pending"),
            Status::Invalid(v) => write!(f, "an invalid fmi2Status ({v})"),
        }
    }
}

/// `fmi2CallbackLogger`: variadic in C, provided by the C shim.
pub(crate) type LoggerFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, RawStatus, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub(crate) struct CallbackFunctions {
    pub logger: LoggerFn,
    pub allocate_memory: unsafe extern "C" fn(usize, usize) -> *mut c_void,
    pub free_memory: unsafe extern "C" fn(*mut c_void),
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, RawStatus)>,
    pub component_environment: *mut c_void,
}

/// The non-variadic sink the C shim forwards formatted messages to.
pub(crate) type LogSinkFn =
    unsafe extern "C" fn(*mut c_void, *const c_char, RawStatus, *const c_char, *const c_char);

/// Must match `harness_log_environment` in `csrc/logger_shim.c`.
#[repr(C)]
pub(crate) struct LogEnvironment {
    pub sink: LogSinkFn,
    pub user: *mut c_void,
}

extern "C" {
    /// The variadic logger of `csrc/logger_shim.c`.
    pub(crate) fn harness_fmi2_logger(
        environment: *mut c_void,
        instance_name: *const c_char,
        status: RawStatus,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    /// calloc, for `allocateMemory`.
    pub(crate) fn harness_fmi2_allocate(count: usize, size: usize) -> *mut c_void;
    /// free, for `freeMemory`.
    pub(crate) fn harness_fmi2_free(object: *mut c_void);
}

type ValueRef = u32;

/// The 34 functions of an FMI 2.0 Co-Simulation FMU. Functions the harness does not call
/// are resolved all the same: a CS FMU must export every one (fmpy refuses it otherwise).
#[allow(dead_code)]
pub(crate) struct Functions {
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
    pub set_debug_logging:
        unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> RawStatus,
    pub instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const CallbackFunctions,
        c_int,
        c_int,
    ) -> Component,
    pub free_instance: unsafe extern "C" fn(Component),
    pub setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> RawStatus,
    pub enter_initialization_mode: unsafe extern "C" fn(Component) -> RawStatus,
    pub exit_initialization_mode: unsafe extern "C" fn(Component) -> RawStatus,
    pub terminate: unsafe extern "C" fn(Component) -> RawStatus,
    pub reset: unsafe extern "C" fn(Component) -> RawStatus,
    pub get_real: unsafe extern "C" fn(Component, *const ValueRef, usize, *mut f64) -> RawStatus,
    pub get_integer:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *mut c_int) -> RawStatus,
    pub get_boolean:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *mut c_int) -> RawStatus,
    pub get_string:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *mut *const c_char) -> RawStatus,
    pub set_real: unsafe extern "C" fn(Component, *const ValueRef, usize, *const f64) -> RawStatus,
    pub set_integer:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int) -> RawStatus,
    pub set_boolean:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *const c_int) -> RawStatus,
    pub set_string:
        unsafe extern "C" fn(Component, *const ValueRef, usize, *const *const c_char) -> RawStatus,
    pub get_fmu_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> RawStatus,
    pub set_fmu_state: unsafe extern "C" fn(Component, *mut c_void) -> RawStatus,
    pub free_fmu_state: unsafe extern "C" fn(Component, *mut *mut c_void) -> RawStatus,
    pub serialized_fmu_state_size:
        unsafe extern "C" fn(Component, *mut c_void, *mut usize) -> RawStatus,
    pub serialize_fmu_state:
        unsafe extern "C" fn(Component, *mut c_void, *mut c_char, usize) -> RawStatus,
    pub deserialize_fmu_state:
        unsafe extern "C" fn(Component, *const c_char, usize, *mut *mut c_void) -> RawStatus,
    pub get_directional_derivative: unsafe extern "C" fn(
        Component,
        *const ValueRef,
        usize,
        *const ValueRef,
        usize,
        *const f64,
        *mut f64,
    ) -> RawStatus,
    pub set_real_input_derivatives: unsafe extern "C" fn(
        Component,
        *const ValueRef,
        usize,
        *const c_int,
        *const f64,
    ) -> RawStatus,
    pub get_real_output_derivatives: unsafe extern "C" fn(
        Component,
        *const ValueRef,
        usize,
        *const c_int,
        *mut f64,
    ) -> RawStatus,
    pub do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> RawStatus,
    pub cancel_step: unsafe extern "C" fn(Component) -> RawStatus,
    pub get_status: unsafe extern "C" fn(Component, c_int, *mut RawStatus) -> RawStatus,
    pub get_real_status: unsafe extern "C" fn(Component, c_int, *mut f64) -> RawStatus,
    pub get_integer_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> RawStatus,
    pub get_boolean_status: unsafe extern "C" fn(Component, c_int, *mut c_int) -> RawStatus,
    pub get_string_status: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> RawStatus,
}

/// A loaded FMU binary with all its functions resolved. Instances share it through an
/// `Arc`; the library is unloaded when the last one is dropped.
pub struct Binary {
    // Declared before `library` so that no function pointer outlives the library.
    pub(crate) functions: Functions,
    path: PathBuf,
    /// `fmi2GetTypesPlatform()`.
    pub types_platform: String,
    /// `fmi2GetVersion()`.
    pub version: String,
    _library: Library,
}

impl fmt::Debug for Binary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Binary")
            .field("path", &self.path)
            .field("types_platform", &self.types_platform)
            .field("version", &self.version)
            .finish_non_exhaustive()
    }
}

impl Binary {
    /// Loads the shared library at `path`, resolves every FMI 2.0 CS function and checks
    /// `fmi2GetVersion() == "2.0"` and `fmi2GetTypesPlatform() == "default"`.
    pub fn load(path: &Path) -> Result<Self> {
        // SAFETY: loading a library runs its initialisers. The FMU is code the user chose
        // to run; the harness can do no more than load it from the path the FMU declares.
        let library = unsafe { Library::new(path) }.map_err(|e| Error::LoadLibrary {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        macro_rules! resolve {
            ($name:literal) => {{
                // SAFETY: the symbol is declared by the FMI 2.0 standard with the C
                // signature of the field it is stored in; the pointer is copied out and
                // kept only inside `Binary`, which also owns (and outlives it with) the
                // library.
                let symbol = unsafe { library.get(concat!($name, "\0").as_bytes()) };
                match symbol {
                    Ok(symbol) => *symbol,
                    Err(_) => {
                        return Err(Error::MissingFunction {
                            path: path.to_path_buf(),
                            function: $name,
                        })
                    }
                }
            }};
        }
        let functions = Functions {
            get_types_platform: resolve!("fmi2GetTypesPlatform"),
            get_version: resolve!("fmi2GetVersion"),
            set_debug_logging: resolve!("fmi2SetDebugLogging"),
            instantiate: resolve!("fmi2Instantiate"),
            free_instance: resolve!("fmi2FreeInstance"),
            setup_experiment: resolve!("fmi2SetupExperiment"),
            enter_initialization_mode: resolve!("fmi2EnterInitializationMode"),
            exit_initialization_mode: resolve!("fmi2ExitInitializationMode"),
            terminate: resolve!("fmi2Terminate"),
            reset: resolve!("fmi2Reset"),
            get_real: resolve!("fmi2GetReal"),
            get_integer: resolve!("fmi2GetInteger"),
            get_boolean: resolve!("fmi2GetBoolean"),
            get_string: resolve!("fmi2GetString"),
            set_real: resolve!("fmi2SetReal"),
            set_integer: resolve!("fmi2SetInteger"),
            set_boolean: resolve!("fmi2SetBoolean"),
            set_string: resolve!("fmi2SetString"),
            get_fmu_state: resolve!("fmi2GetFMUstate"),
            set_fmu_state: resolve!("fmi2SetFMUstate"),
            free_fmu_state: resolve!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: resolve!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: resolve!("fmi2SerializeFMUstate"),
            deserialize_fmu_state: resolve!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: resolve!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: resolve!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: resolve!("fmi2GetRealOutputDerivatives"),
            do_step: resolve!("fmi2DoStep"),
            cancel_step: resolve!("fmi2CancelStep"),
            get_status: resolve!("fmi2GetStatus"),
            get_real_status: resolve!("fmi2GetRealStatus"),
            get_integer_status: resolve!("fmi2GetIntegerStatus"),
            get_boolean_status: resolve!("fmi2GetBooleanStatus"),
            get_string_status: resolve!("fmi2GetStringStatus"),
        };
        let read = |f: unsafe extern "C" fn() -> *const c_char| {
            // SAFETY: both functions take no argument and return a static NUL-terminated
            // string (or NULL, handled).
            let p = unsafe { f() };
            if p.is_null() {
                String::from("(null)")
            } else {
                // SAFETY: non-NULL, NUL-terminated per the standard.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let version = read(functions.get_version);
        let types_platform = read(functions.get_types_platform);
        if version != "2.0" {
            return Err(Error::LoadLibrary {
                path: path.to_path_buf(),
                message: format!("fmi2GetVersion: expected \"2.0\" but was {version:?}"),
            });
        }
        if types_platform != "default" {
            return Err(Error::LoadLibrary {
                path: path.to_path_buf(),
                message: format!(
                    "fmi2GetTypesPlatform: expected \"default\" but was {types_platform:?}"
                ),
            });
        }
        Ok(Binary {
            functions,
            path: path.to_path_buf(),
            types_platform,
            version,
            _library: library,
        })
    }

    /// The shared library's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}
