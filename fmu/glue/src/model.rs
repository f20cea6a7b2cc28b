//! What a model implements to become an FMU. The glue has already checked the call's state,
//! the pointers and that every value reference exists with the right type and may be set
//! now, so a model only deals with its own values.

use std::path::PathBuf;

use crate::codec::{StateReader, StateWriter};
use crate::logging::{Category, Logger};
use crate::plan::RealPlan;
use crate::status::Status;
use crate::variable::ModelInfo;

/// Why a model refused a call. The glue logs `message` in the category of the status.
#[derive(Clone, Debug, PartialEq)]
pub enum ModelFailure {
    /// fmi2Discard: the call was not done and the values are those before it. From
    /// fmi2DoStep the instance then waits for the master's decision (stepFailed); from
    /// any other call (FMI 2.0, 2.1.3: the slave cannot give what was asked) the instance
    /// stays in its state and goes on.
    Discard {
        /// What happened.
        message: String,
        /// Whether the model cannot go on at all (reported as fmi2Terminated; read only
        /// for fmi2DoStep).
        terminate: bool,
    },
    /// fmi2Error: this instance needs fmi2Reset or fmi2SetFMUstate.
    Error(String),
}

impl ModelFailure {
    /// An error with `message`.
    pub fn error(message: impl Into<String>) -> ModelFailure {
        ModelFailure::Error(message.into())
    }

    /// The error of a model asked for a variable of `kind` ("Real", "Integer", ...) with
    /// reference `vr` that it does not have.
    pub fn no_variable(kind: &str, vr: u32) -> ModelFailure {
        ModelFailure::error(format!("no {kind} with value reference {vr}"))
    }

    /// The status the glue returns for it.
    pub fn status(&self) -> Status {
        match self {
            ModelFailure::Discard { .. } => Status::Discard,
            ModelFailure::Error(_) => Status::Error,
        }
    }

    /// The message.
    pub fn message(&self) -> &str {
        match self {
            ModelFailure::Discard { message, .. } | ModelFailure::Error(message) => message,
        }
    }
}

/// What a model gets to know at instantiation (and again at fmi2Reset).
#[derive(Clone, Debug, PartialEq)]
pub struct Environment {
    /// The instance name.
    pub instance_name: String,
    /// The FMU's resources folder, if the importer gave a usable location.
    pub resource_dir: Option<PathBuf>,
}

/// fmi2SetupExperiment's arguments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Experiment {
    /// Start time [s].
    pub start_time: f64,
    /// Stop time [s], if defined.
    pub stop_time: Option<f64>,
    /// Relative tolerance, if defined.
    pub tolerance: Option<f64>,
}

impl Default for Experiment {
    fn default() -> Self {
        Experiment {
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
        }
    }
}

/// The logger as a model sees it: it can report events and warnings. A warning makes the
/// current call return at least fmi2Warning.
pub struct Log<'a> {
    logger: &'a Logger,
    warned: bool,
}

impl<'a> Log<'a> {
    /// A log that writes to `logger` (the glue makes one per call; tests may too).
    pub fn new(logger: &'a Logger) -> Log<'a> {
        Log {
            logger,
            warned: false,
        }
    }

    /// A model event (category logEvents).
    pub fn event(&mut self, message: &str) {
        self.logger.log(Status::Ok, Category::Events, message);
    }

    /// A warning: the call still succeeds, with fmi2Warning.
    pub fn warning(&mut self, message: &str) {
        self.warned = true;
        self.logger.log(Status::Warning, Category::Warning, message);
    }

    /// Whether the model warned during the call.
    pub(crate) fn warned(&self) -> bool {
        self.warned
    }

    /// Whether events are logged, to avoid formatting messages nobody reads.
    pub fn events_enabled(&self) -> bool {
        self.logger.is_enabled(Category::Events)
    }
}

/// A model behind the FMI 2.0 CS API. `Clone` is its FMU state: fmi2GetFMUstate stores a
/// clone, fmi2SetFMUstate puts one back. For serialization the model writes the values it
/// cannot rebuild ([`Model::write_state`]); reading starts from a clone of the instance's
/// current model, so derived data (a loaded program, parameters' factorisations) is kept or
/// rebuilt by [`Model::read_state`].
pub trait Model: Clone + Send + 'static {
    /// The static description: variables, units, types.
    const INFO: &'static ModelInfo;

    /// A model with every variable at its start value.
    fn new(env: &Environment) -> Result<Self, ModelFailure>;

    /// Reads a Real (`vr` is a Real of [`Model::INFO`]).
    fn get_real(&mut self, vr: u32) -> Result<f64, ModelFailure>;
    /// Reads the Reals `vrs` (each a Real of [`Model::INFO`], checked) into `values` (as
    /// long): one call per fmi2GetReal, so that a model can decide per batch what it would
    /// otherwise decide per value. By default [`Model::get_real`] for each, in order.
    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), ModelFailure> {
        for (vr, out) in vrs.iter().zip(values.iter_mut()) {
            *out = self.get_real(*vr)?;
        }
        Ok(())
    }
    /// Writes a Real that may be set now.
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelFailure>;
    /// Writes the Reals `vrs` (each checked to be settable now) from `values` (as long), in
    /// order: one call per fmi2SetReal, like [`Model::get_reals`]. By default
    /// [`Model::set_real`] for each.
    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), ModelFailure> {
        for (vr, value) in vrs.iter().zip(values) {
            self.set_real(*vr, *value)?;
        }
        Ok(())
    }
    /// Decodes a batch of Reals once (each a Real of [`Model::INFO`], checked): what the
    /// model would otherwise decide at every call, such as which part of its state the batch
    /// reads and, per value, where ([`RealPlan::coded`]). The glue keeps the plan for as
    /// long as a master repeats the batch (the same references in the same order) and
    /// passes it to [`Model::get_planned_reals`] and [`Model::set_planned_reals`] instead of
    /// checking each reference again. By default [`RealPlan::NONE`].
    fn plan_reals(_vrs: &[u32]) -> RealPlan {
        RealPlan::NONE
    }
    /// [`Model::get_reals`] of a batch that [`Model::plan_reals`] made `plan` of. By
    /// default [`Model::get_reals`].
    fn get_planned_reals(
        &mut self,
        _plan: &RealPlan,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Result<(), ModelFailure> {
        self.get_reals(vrs, values)
    }
    /// [`Model::set_reals`] of a batch that [`Model::plan_reals`] made `plan` of. By
    /// default [`Model::set_reals`].
    fn set_planned_reals(
        &mut self,
        _plan: &RealPlan,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<(), ModelFailure> {
        self.set_reals(vrs, values)
    }
    /// Reads an Integer or Enumeration. By default (a model without any) an error: the
    /// glue checks every reference against [`Model::INFO`] first, so it is not called.
    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelFailure> {
        Err(ModelFailure::no_variable("Integer", vr))
    }
    /// Writes an Integer or Enumeration that may be set now. By default an error, as
    /// [`Model::get_integer`].
    fn set_integer(&mut self, vr: u32, _value: i32) -> Result<(), ModelFailure> {
        Err(ModelFailure::no_variable("Integer", vr))
    }
    /// Reads a Boolean. By default an error, as [`Model::get_integer`].
    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelFailure> {
        Err(ModelFailure::no_variable("Boolean", vr))
    }
    /// Writes a Boolean that may be set now. By default an error, as
    /// [`Model::get_integer`].
    fn set_boolean(&mut self, vr: u32, _value: bool) -> Result<(), ModelFailure> {
        Err(ModelFailure::no_variable("Boolean", vr))
    }
    /// Reads a String.
    fn get_string(&mut self, vr: u32) -> Result<String, ModelFailure>;
    /// Writes a String that may be set now.
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), ModelFailure>;

    /// fmi2EnterInitializationMode.
    fn enter_initialization(
        &mut self,
        _experiment: &Experiment,
        _log: &mut Log<'_>,
    ) -> Result<(), ModelFailure> {
        Ok(())
    }

    /// fmi2ExitInitializationMode: validate the parameters, compute the initial outputs.
    fn exit_initialization(
        &mut self,
        experiment: &Experiment,
        log: &mut Log<'_>,
    ) -> Result<(), ModelFailure>;

    /// fmi2DoStep from `time` (already checked to be the current time) by `step` > 0.
    /// On failure the model must be left as it was before the call.
    fn do_step(&mut self, time: f64, step: f64, log: &mut Log<'_>) -> Result<(), ModelFailure>;

    /// Writes the values that make up the state (for fmi2SerializeFMUstate).
    fn write_state(&self, out: &mut StateWriter);

    /// Reads what [`Model::write_state`] wrote into `self` (a clone of the instance's model).
    fn read_state(&mut self, input: &mut StateReader<'_>) -> Result<(), crate::codec::CodecError>;
}
