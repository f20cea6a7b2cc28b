//! Why the glue refused a call. Every message names the function and says what was expected
//! and what was found.

use core::fmt;

use crate::codec::CodecError;
use crate::model::ModelFailure;
use crate::state::{FmuState, StateMask};
use crate::status::Status;
use crate::variable::Access;

/// A refused call.
#[derive(Clone, Debug, PartialEq)]
pub enum CallError {
    /// The function may not be called in the instance's state.
    IllegalState {
        /// The function.
        function: &'static str,
        /// Where it may be called.
        expected: StateMask,
        /// Where the instance is.
        actual: FmuState,
    },
    /// A pointer argument is NULL (and its length not 0).
    NullPointer {
        /// The function.
        function: &'static str,
        /// The argument.
        argument: &'static str,
    },
    /// A string argument is not UTF-8.
    NotUtf8 {
        /// The function.
        function: &'static str,
        /// The argument.
        argument: &'static str,
    },
    /// No variable has this value reference.
    UnknownValueReference {
        /// The function.
        function: &'static str,
        /// The value reference.
        vr: u32,
    },
    /// The variable exists but is read through another function.
    WrongType {
        /// The function.
        function: &'static str,
        /// The variable.
        name: &'static str,
        /// Its value reference.
        vr: u32,
        /// Its accessor family.
        actual: Access,
    },
    /// The variable may not be set in this state.
    NotSettable {
        /// The function.
        function: &'static str,
        /// The variable.
        name: &'static str,
        /// The instance's state.
        state: FmuState,
        /// When it may be set.
        when: &'static str,
    },
    /// doStep's currentCommunicationPoint is not the instance's time.
    CommunicationPoint {
        /// The instance's time [s].
        expected: f64,
        /// The argument [s].
        actual: f64,
    },
    /// doStep's communicationStepSize is not a positive finite number.
    NonPositiveStep {
        /// The argument [s].
        step: f64,
    },
    /// fmi2SetupExperiment's times are not usable.
    BadExperiment {
        /// What is wrong.
        reason: String,
    },
    /// The function is not supported by this FMU (its capability flag is false).
    Unsupported {
        /// The function.
        function: &'static str,
        /// Which flag says so.
        why: &'static str,
    },
    /// fmi2SetDebugLogging got a category the XML does not declare.
    UnknownCategory {
        /// The name given.
        name: String,
    },
    /// An fmi2FMUstate that this instance did not create (or already freed).
    UnknownFmuState {
        /// The function.
        function: &'static str,
    },
    /// A size argument differs from the one required.
    BadSize {
        /// The function.
        function: &'static str,
        /// The size required.
        expected: usize,
        /// The size given.
        actual: usize,
    },
    /// A status kind that this function does not answer.
    BadStatusKind {
        /// The function.
        function: &'static str,
        /// The kind given.
        kind: i32,
        /// What it answers.
        expected: &'static str,
    },
    /// A serialized state could not be read.
    Codec(CodecError),
    /// The model refused.
    Model {
        /// The function.
        function: &'static str,
        /// The model's reason.
        failure: ModelFailure,
    },
    /// The model panicked: a bug, caught before it could cross the C boundary.
    Panic {
        /// The function.
        function: &'static str,
        /// The panic message.
        message: String,
    },
}

impl CallError {
    /// The status to return.
    pub fn status(&self) -> Status {
        match self {
            CallError::Model { failure, .. } => failure.status(),
            _ => Status::Error,
        }
    }
}

impl fmt::Display for CallError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CallError::IllegalState {
                function,
                expected,
                actual,
            } => write!(
                f,
                "{function}: illegal call sequence: expected state {} but was {actual}",
                expected.describe()
            ),
            CallError::NullPointer { function, argument } => {
                write!(f, "{function}: expected a non-NULL {argument} but was NULL")
            }
            CallError::NotUtf8 { function, argument } => {
                write!(f, "{function}: expected UTF-8 in {argument} but it was not")
            }
            CallError::UnknownValueReference { function, vr } => {
                write!(f, "{function}: unknown value reference {vr}")
            }
            CallError::WrongType {
                function,
                name,
                vr,
                actual,
            } => write!(
                f,
                "{function}: variable {name} (value reference {vr}) is accessed with fmi2Get{0}/fmi2Set{0}",
                actual.name()
            ),
            CallError::NotSettable {
                function,
                name,
                state,
                when,
            } => write!(
                f,
                "{function}: variable {name} cannot be set in state {state}: it may be set in {when}"
            ),
            CallError::CommunicationPoint { expected, actual } => write!(
                f,
                "fmi2DoStep: expected currentCommunicationPoint = {expected:?} s but was {actual:?} s"
            ),
            CallError::NonPositiveStep { step } => write!(
                f,
                "fmi2DoStep: expected communicationStepSize > 0 but was {step:?} s"
            ),
            CallError::BadExperiment { reason } => write!(f, "fmi2SetupExperiment: {reason}"),
            CallError::Unsupported { function, why } => {
                write!(f, "{function}: not supported by this FMU ({why})")
            }
            CallError::UnknownCategory { name } => {
                let known: Vec<&str> = crate::logging::Category::ALL
                    .iter()
                    .map(|c| c.name())
                    .collect();
                write!(
                    f,
                    "fmi2SetDebugLogging: expected a category of {} but was \"{name}\"",
                    known.join(", ")
                )
            }
            CallError::UnknownFmuState { function } => write!(
                f,
                "{function}: the FMU state was not created by this instance or was already freed"
            ),
            CallError::BadSize {
                function,
                expected,
                actual,
            } => write!(f, "{function}: expected size {expected} but was {actual}"),
            CallError::BadStatusKind {
                function,
                kind,
                expected,
            } => write!(
                f,
                "{function}: expected status kind {expected} but was {kind}"
            ),
            CallError::Codec(e) => write!(f, "fmi2DeSerializeFMUstate: {e}"),
            CallError::Model { function, failure } => {
                write!(f, "{function}: {}", failure.message())
            }
            CallError::Panic { function, message } => write!(
                f,
                "{function}: internal error (a bug, please report it): {message}"
            ),
        }
    }
}

impl std::error::Error for CallError {}
