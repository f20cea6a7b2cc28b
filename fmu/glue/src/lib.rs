//! Shared FMI 2.0 Co-Simulation glue: exported C functions, state machine, argument checks,
//! logging.
//!
//! A model implements [`Model`] (its variable table in [`Model::INFO`], get/set by value
//! reference, initialization, `do_step`, state serialization) and a `cdylib` crate calls
//! [`export_fmi2!`] once; this emits all 34 functions of FMI 2.0 CS with the C ABI. What the
//! glue does for every model, as in the Reference FMUs:
//! - a mask of allowed states per function ([`state::mask`]); an illegal call returns
//!   fmi2Error with "fmi2X: illegal call sequence: expected state A but was B";
//! - NULL pointers (allowed with a length of 0), unknown value references, wrong types,
//!   variables that may not be set in the current state, a wrong communication point or a
//!   non-positive step, a wrong GUID at instantiation: refused with a logged message;
//! - a panic is caught in every entry and becomes fmi2Error with a log message;
//! - fmi2Error puts the instance in the error state (fmi2Reset or fmi2SetFMUstate leave it):
//!   the status only gets worse;
//! - FMU states: get, set, free, serialize, deserialize; serialized states carry a header,
//!   a hash of the GUID and a checksum;
//! - no global state: each instance owns all it uses.
#![deny(missing_docs)]

pub mod batch;
pub mod codec;
#[cfg(feature = "conformance")]
pub mod conformance;
pub mod docs;
pub mod entry;
pub mod error;
#[cfg(feature = "conformance")]
pub mod importer;
pub mod instance;
pub mod logging;
pub mod model;
pub mod parameter;
pub mod plan;
pub mod state;
pub mod status;
pub mod units;
pub mod uri;
pub mod variable;
pub mod xml;

pub use codec::{CodecError, ReadError, StateReader, StateWriter};
/// The FMI 2.0 C interface, declared once in `dualv-fmi2-abi`; the exported functions are
/// checked against its [`Functions`](dualv_fmi2_abi::Functions) table at compile time.
pub use dualv_fmi2_abi as ffi;
pub use error::CallError;
pub use logging::Category;
pub use model::{Environment, Experiment, Log, Model, ModelFailure};
pub use plan::RealPlan;
pub use state::FmuState;
pub use status::Status;
pub use variable::{
    Access, BaseUnit, Causality, DefaultExperiment, Enumeration, Initial, InitialDependencies,
    ModelInfo, Start, Unit, VarType, Variability, Variable,
};

/// Emits the 34 `extern "C"` functions of FMI 2.0 Co-Simulation for the model type `$model`
/// (which implements [`Model`]). Call it once, at the root of a `cdylib` crate.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use $crate::ffi::*;
            use $crate::state::mask;

            /// fmi2GetTypesPlatform.
            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> *const ::core::ffi::c_char {
                $crate::entry::types_platform()
            }

            /// fmi2GetVersion.
            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> *const ::core::ffi::c_char {
                $crate::entry::version()
            }

            /// fmi2SetDebugLogging.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(
                c: fmi2Component,
                logging_on: fmi2Boolean,
                n: usize,
                categories: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_debug_logging::<$model>(c, logging_on, n, categories) }
            }

            /// fmi2Instantiate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(
                instance_name: fmi2String,
                fmu_type: fmi2Type,
                guid: fmi2String,
                resource_location: fmi2String,
                functions: *const fmi2CallbackFunctions,
                visible: fmi2Boolean,
                logging_on: fmi2Boolean,
            ) -> fmi2Component {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe {
                    $crate::entry::instantiate::<$model>(
                        instance_name,
                        fmu_type,
                        guid,
                        resource_location,
                        functions,
                        visible,
                        logging_on,
                    )
                }
            }

            /// fmi2FreeInstance.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::free_instance::<$model>(c) }
            }

            /// fmi2SetupExperiment.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(
                c: fmi2Component,
                tolerance_defined: fmi2Boolean,
                tolerance: fmi2Real,
                start_time: fmi2Real,
                stop_time_defined: fmi2Boolean,
                stop_time: fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe {
                    $crate::entry::setup_experiment::<$model>(
                        c,
                        tolerance_defined,
                        tolerance,
                        start_time,
                        stop_time_defined,
                        stop_time,
                    )
                }
            }

            /// fmi2EnterInitializationMode.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::enter_initialization_mode::<$model>(c) }
            }

            /// fmi2ExitInitializationMode.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::exit_initialization_mode::<$model>(c) }
            }

            /// fmi2Terminate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::terminate::<$model>(c) }
            }

            /// fmi2Reset.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::reset::<$model>(c) }
            }

            /// fmi2GetReal.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_real::<$model>(c, vr, nvr, value) }
            }

            /// fmi2GetInteger.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_integer::<$model>(c, vr, nvr, value) }
            }

            /// fmi2GetBoolean.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_boolean::<$model>(c, vr, nvr, value) }
            }

            /// fmi2GetString.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_string::<$model>(c, vr, nvr, value) }
            }

            /// fmi2SetReal.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_real::<$model>(c, vr, nvr, value) }
            }

            /// fmi2SetInteger.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_integer::<$model>(c, vr, nvr, value) }
            }

            /// fmi2SetBoolean.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_boolean::<$model>(c, vr, nvr, value) }
            }

            /// fmi2SetString.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(
                c: fmi2Component,
                vr: *const fmi2ValueReference,
                nvr: usize,
                value: *const fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_string::<$model>(c, vr, nvr, value) }
            }

            /// fmi2GetFMUstate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_fmu_state::<$model>(c, state) }
            }

            /// fmi2SetFMUstate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::set_fmu_state::<$model>(c, state) }
            }

            /// fmi2FreeFMUstate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(
                c: fmi2Component,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::free_fmu_state::<$model>(c, state) }
            }

            /// fmi2SerializedFMUstateSize.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
                c: fmi2Component,
                state: fmi2FMUstate,
                size: *mut usize,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::serialized_fmu_state_size::<$model>(c, state, size) }
            }

            /// fmi2SerializeFMUstate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(
                c: fmi2Component,
                state: fmi2FMUstate,
                bytes: *mut fmi2Byte,
                size: usize,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::serialize_fmu_state::<$model>(c, state, bytes, size) }
            }

            /// fmi2DeSerializeFMUstate.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
                c: fmi2Component,
                bytes: *const fmi2Byte,
                size: usize,
                state: *mut fmi2FMUstate,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::deserialize_fmu_state::<$model>(c, bytes, size, state) }
            }

            /// fmi2GetDirectionalDerivative (providesDirectionalDerivative is false).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
                c: fmi2Component,
                _unknown: *const fmi2ValueReference,
                _n_unknown: usize,
                _known: *const fmi2ValueReference,
                _n_known: usize,
                _dv_known: *const fmi2Real,
                _dv_unknown: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: only `c` is used, checked by the glue.
                unsafe {
                    $crate::entry::unsupported::<$model>(
                        c,
                        "fmi2GetDirectionalDerivative",
                        mask::GET_DIRECTIONAL_DERIVATIVE,
                        "providesDirectionalDerivative=\"false\"",
                    )
                }
            }

            /// fmi2SetRealInputDerivatives (canInterpolateInputs is false).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *const fmi2Real,
            ) -> fmi2Status {
                // SAFETY: only `c` is used, checked by the glue.
                unsafe {
                    $crate::entry::unsupported::<$model>(
                        c,
                        "fmi2SetRealInputDerivatives",
                        mask::SET_REAL_INPUT_DERIVATIVES,
                        "canInterpolateInputs=\"false\"",
                    )
                }
            }

            /// fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder is 0).
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
                c: fmi2Component,
                _vr: *const fmi2ValueReference,
                _nvr: usize,
                _order: *const fmi2Integer,
                _value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: only `c` is used, checked by the glue.
                unsafe {
                    $crate::entry::unsupported::<$model>(
                        c,
                        "fmi2GetRealOutputDerivatives",
                        mask::GET_REAL_OUTPUT_DERIVATIVES,
                        "maxOutputDerivativeOrder=\"0\"",
                    )
                }
            }

            /// fmi2DoStep.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(
                c: fmi2Component,
                current_communication_point: fmi2Real,
                communication_step_size: fmi2Real,
                no_set_fmu_state_prior_to_current_point: fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe {
                    $crate::entry::do_step::<$model>(
                        c,
                        current_communication_point,
                        communication_step_size,
                        no_set_fmu_state_prior_to_current_point,
                    )
                }
            }

            /// fmi2CancelStep.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
                // SAFETY: the importer's argument, checked by the glue.
                unsafe { $crate::entry::cancel_step::<$model>(c) }
            }

            /// fmi2GetStatus.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Status,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_status::<$model>(c, kind, value) }
            }

            /// fmi2GetRealStatus.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Real,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_real_status::<$model>(c, kind, value) }
            }

            /// fmi2GetIntegerStatus.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Integer,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_integer_status::<$model>(c, kind, value) }
            }

            /// fmi2GetBooleanStatus.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2Boolean,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_boolean_status::<$model>(c, kind, value) }
            }

            /// fmi2GetStringStatus.
            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(
                c: fmi2Component,
                kind: fmi2StatusKind,
                value: *mut fmi2String,
            ) -> fmi2Status {
                // SAFETY: the importer's arguments, checked by the glue.
                unsafe { $crate::entry::get_string_status::<$model>(c, kind, value) }
            }

            // Every function above, assigned to its field of the one declaration of the
            // FMI 2.0 C interface: a signature that differs from the standard's, or a
            // function left out, does not compile.
            const _: $crate::ffi::Functions = $crate::ffi::Functions {
                get_types_platform: fmi2GetTypesPlatform,
                get_version: fmi2GetVersion,
                set_debug_logging: fmi2SetDebugLogging,
                instantiate: fmi2Instantiate,
                free_instance: fmi2FreeInstance,
                setup_experiment: fmi2SetupExperiment,
                enter_initialization_mode: fmi2EnterInitializationMode,
                exit_initialization_mode: fmi2ExitInitializationMode,
                terminate: fmi2Terminate,
                reset: fmi2Reset,
                get_real: fmi2GetReal,
                get_integer: fmi2GetInteger,
                get_boolean: fmi2GetBoolean,
                get_string: fmi2GetString,
                set_real: fmi2SetReal,
                set_integer: fmi2SetInteger,
                set_boolean: fmi2SetBoolean,
                set_string: fmi2SetString,
                get_fmu_state: fmi2GetFMUstate,
                set_fmu_state: fmi2SetFMUstate,
                free_fmu_state: fmi2FreeFMUstate,
                serialized_fmu_state_size: fmi2SerializedFMUstateSize,
                serialize_fmu_state: fmi2SerializeFMUstate,
                deserialize_fmu_state: fmi2DeSerializeFMUstate,
                get_directional_derivative: fmi2GetDirectionalDerivative,
                set_real_input_derivatives: fmi2SetRealInputDerivatives,
                get_real_output_derivatives: fmi2GetRealOutputDerivatives,
                do_step: fmi2DoStep,
                cancel_step: fmi2CancelStep,
                get_status: fmi2GetStatus,
                get_real_status: fmi2GetRealStatus,
                get_integer_status: fmi2GetIntegerStatus,
                get_boolean_status: fmi2GetBooleanStatus,
                get_string_status: fmi2GetStringStatus,
            };
        };
    };
}

/// The names of the 34 functions [`export_fmi2!`] exports, for tests that check a binary.
pub use dualv_fmi2_abi::FUNCTION_NAMES as EXPORTED_FUNCTIONS;
