//! A minimal model and a recording logger for the glue's tests.
#![allow(dead_code)]

use std::cell::RefCell;
use std::ffi::{c_char, c_void, CStr, CString};
use std::sync::{Arc, Mutex, Weak};

use dualv_fmi2::ffi::*;
use dualv_fmi2::*;

/// y' = k u, plus one variable of every other type; panics on demand (vr 9 set to 1) to
/// test the catch_unwind path, and discards on demand (vr 9 set to 2).
#[derive(Clone, Debug)]
pub struct Integrator {
    pub k: f64,
    pub u: f64,
    pub y: f64,
    pub mode: i32,
    pub flag: bool,
    pub label: String,
    pub steps: i32,
    /// Shared by every copy of this model (the instance's and its FMU states'): how many
    /// are alive, for the tests that check nothing is leaked.
    pub copies: Arc<()>,
}

thread_local! {
    /// The copy count of the model last created on this thread.
    static LAST_COPIES: RefCell<Weak<()>> = const { RefCell::new(Weak::new()) };
}

/// How many copies of the model last created on this thread (by fmi2Instantiate or
/// fmi2Reset) are alive.
pub fn live_copies_of_last_model() -> usize {
    LAST_COPIES.with(|w| w.borrow().strong_count())
}

pub const VR_K: u32 = 1;
pub const VR_U: u32 = 2;
pub const VR_Y: u32 = 3;
pub const VR_MODE: u32 = 4;
pub const VR_FLAG: u32 = 5;
pub const VR_LABEL: u32 = 6;
pub const VR_STEPS: u32 = 7;
pub const VR_PANIC: u32 = 9;

const VARS: &[Variable] = &[
    Variable {
        name: "k",
        vr: VR_K,
        ty: VarType::Real,
        causality: Causality::Parameter,
        variability: Variability::Tunable,
        initial: Initial::Exact,
        start: Start::Real(2.0),
        unit: Some("1/s"),
        display_unit: None,
        description: "gain",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "u",
        vr: VR_U,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: Initial::None,
        start: Start::Real(0.0),
        unit: None,
        display_unit: None,
        description: "input",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "y",
        vr: VR_Y,
        ty: VarType::Real,
        causality: Causality::Output,
        variability: Variability::Continuous,
        initial: Initial::Calculated,
        start: Start::None,
        unit: None,
        display_unit: None,
        description: "integral",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "mode",
        vr: VR_MODE,
        ty: VarType::Enumeration("Mode"),
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        start: Start::Integer(1),
        unit: None,
        display_unit: None,
        description: "mode",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "flag",
        vr: VR_FLAG,
        ty: VarType::Boolean,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        start: Start::Boolean(false),
        unit: None,
        display_unit: None,
        description: "flag",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "label",
        vr: VR_LABEL,
        ty: VarType::String,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        start: Start::String(""),
        unit: None,
        display_unit: None,
        description: "label",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "steps",
        vr: VR_STEPS,
        ty: VarType::Integer,
        causality: Causality::Output,
        variability: Variability::Discrete,
        initial: Initial::Calculated,
        start: Start::None,
        unit: None,
        display_unit: None,
        description: "steps taken",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
    Variable {
        name: "boom",
        vr: VR_PANIC,
        ty: VarType::Real,
        causality: Causality::Input,
        variability: Variability::Continuous,
        initial: Initial::None,
        start: Start::Real(0.0),
        unit: None,
        display_unit: None,
        description: "panics when set to 1, discards the call when set to 2",
        depends_on: &[],
        initial_depends_on: InitialDependencies::Knowns,
        min: None,
        max: None,
    },
];

pub static INFO: ModelInfo = ModelInfo {
    model_name: "Integrator",
    model_identifier: "Integrator",
    description: "test model",
    documentation: "",
    log_events: "Model events",
    units: &[Unit {
        name: "1/s",
        base: BaseUnit {
            kg: 0,
            m: 0,
            s: -1,
            rad: 0,
        },
        display: &[],
    }],
    enumerations: &[Enumeration {
        name: "Mode",
        description: "mode",
        items: &[("a", 1, "a"), ("b", 2, "b")],
    }],
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 1.0,
        step_size: 0.1,
    },
    variables: VARS,
};

impl Model for Integrator {
    const INFO: &'static ModelInfo = &INFO;

    fn new(_env: &Environment) -> Result<Self, ModelFailure> {
        let copies = Arc::new(());
        LAST_COPIES.with(|w| *w.borrow_mut() = Arc::downgrade(&copies));
        Ok(Integrator {
            copies,
            k: 2.0,
            u: 0.0,
            y: 0.0,
            mode: 1,
            flag: false,
            label: String::new(),
            steps: 0,
        })
    }
    fn get_real(&mut self, vr: u32) -> Result<f64, ModelFailure> {
        Ok(match vr {
            VR_K => self.k,
            VR_U => self.u,
            VR_Y => self.y,
            _ => 0.0,
        })
    }
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelFailure> {
        match vr {
            VR_K => self.k = value,
            VR_U if !value.is_finite() => {
                return Err(ModelFailure::error(format!(
                    "u: expected a finite value but was {value}"
                )))
            }
            VR_U => self.u = value,
            VR_PANIC if value == 1.0 => panic!("boom requested"),
            VR_PANIC if value == 2.0 => {
                return Err(ModelFailure::Discard {
                    message: "discard requested".into(),
                    terminate: false,
                })
            }
            _ => {}
        }
        Ok(())
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelFailure> {
        Ok(if vr == VR_MODE { self.mode } else { self.steps })
    }
    fn set_integer(&mut self, _vr: u32, value: i32) -> Result<(), ModelFailure> {
        if !(1..=2).contains(&value) {
            return Err(ModelFailure::error(format!(
                "mode: expected 1 or 2 but was {value}"
            )));
        }
        self.mode = value;
        Ok(())
    }
    fn get_boolean(&mut self, _vr: u32) -> Result<bool, ModelFailure> {
        Ok(self.flag)
    }
    fn set_boolean(&mut self, _vr: u32, value: bool) -> Result<(), ModelFailure> {
        self.flag = value;
        Ok(())
    }
    fn get_string(&mut self, _vr: u32) -> Result<String, ModelFailure> {
        Ok(self.label.clone())
    }
    fn set_string(&mut self, _vr: u32, value: &str) -> Result<(), ModelFailure> {
        self.label = value.to_owned();
        Ok(())
    }
    fn exit_initialization(
        &mut self,
        _e: &Experiment,
        log: &mut Log<'_>,
    ) -> Result<(), ModelFailure> {
        if self.label == "warn" {
            log.warning("label says warn");
        }
        if self.label == "event" && log.events_enabled() {
            log.event("label says event");
        }
        if self.label == "fail" {
            return Err(ModelFailure::error("label says fail"));
        }
        Ok(())
    }
    fn do_step(&mut self, _t: f64, h: f64, _log: &mut Log<'_>) -> Result<(), ModelFailure> {
        let y = self.y + self.k * self.u * h;
        if y.abs() > 100.0 {
            return Err(ModelFailure::Discard {
                message: format!("|y| = {y} would exceed 100"),
                terminate: true,
            });
        }
        self.y = y;
        self.steps += 1;
        Ok(())
    }
    fn write_state(&self, out: &mut StateWriter) {
        out.f64s(&[self.k, self.u, self.y]);
        out.i32(self.mode);
        out.bool(self.flag);
        out.str(&self.label);
        out.i32(self.steps);
    }
    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), CodecError> {
        self.k = r.f64("k")?;
        self.u = r.f64("u")?;
        self.y = r.f64("y")?;
        self.mode = r.i32("mode")?;
        self.flag = r.bool("flag")?;
        self.label = r.str("label")?;
        self.steps = r.i32("steps")?;
        Ok(())
    }
}

/// Messages received: (status, category, message).
pub type Messages = Mutex<Vec<(i32, String, String)>>;

/// The sink of the shared C logger (`dualv_fmi2_abi::logger`), which has formatted the
/// message already.
unsafe extern "C" fn record(
    user: *mut c_void,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    // SAFETY: user is the &Messages the test passed; the strings are valid for the call.
    unsafe {
        let messages = &*(user as *const Messages);
        let cat = CStr::from_ptr(category).to_string_lossy().into_owned();
        let msg = CStr::from_ptr(message).to_string_lossy().into_owned();
        messages.lock().unwrap().push((status, cat, msg));
    }
}

/// Callbacks whose logger (the one every importer in the tree uses) records into
/// `messages`, which must outlive the instance.
pub fn callbacks(messages: &Messages) -> fmi2CallbackFunctions {
    // The FMU keeps the environment pointer for the instance's life, which the test does not
    // tell this function: a few bytes per instance are leaked rather than risk a dangling one.
    let environment = Box::leak(Box::new(logger::LogEnvironment {
        sink: record,
        user: (messages as *const Messages).cast_mut().cast(),
    }));
    logger::callbacks(environment)
}

pub fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

pub fn last_message(messages: &Messages) -> String {
    messages
        .lock()
        .unwrap()
        .last()
        .map(|m| m.2.clone())
        .unwrap_or_default()
}

pub fn ptr(s: &CString) -> *const c_char {
    s.as_ptr()
}
