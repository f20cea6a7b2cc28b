//! The instance state machine of FMI 2.0 Co-Simulation and, per function, the mask of the
//! states in which it may be called (the standard's table in section 4.2.4, the same split
//! as the Reference FMUs).

use core::fmt;

/// The state of one instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FmuState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// An asynchronous step runs (never entered: steps are synchronous).
    StepInProgress,
    /// fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// fmi2CancelStep was called (never entered).
    StepCanceled,
    /// After fmi2Terminate.
    Terminated,
    /// A function returned fmi2Error.
    Error,
    /// A function returned fmi2Fatal.
    Fatal,
}

impl FmuState {
    /// The bit of this state in a [`StateMask`].
    pub const fn bit(self) -> u16 {
        1 << (self as u16)
    }

    /// The state's name as in the standard, for messages.
    pub fn name(self) -> &'static str {
        match self {
            FmuState::Instantiated => "instantiated",
            FmuState::InitializationMode => "initializationMode",
            FmuState::StepComplete => "stepComplete",
            FmuState::StepInProgress => "stepInProgress",
            FmuState::StepFailed => "stepFailed",
            FmuState::StepCanceled => "stepCanceled",
            FmuState::Terminated => "terminated",
            FmuState::Error => "error",
            FmuState::Fatal => "fatal",
        }
    }

    /// A stable byte for the serialized FMU state.
    pub(crate) fn to_byte(self) -> u8 {
        self as u8
    }

    /// Inverse of [`FmuState::to_byte`].
    pub(crate) fn from_byte(b: u8) -> Option<FmuState> {
        const ALL: [FmuState; 9] = [
            FmuState::Instantiated,
            FmuState::InitializationMode,
            FmuState::StepComplete,
            FmuState::StepInProgress,
            FmuState::StepFailed,
            FmuState::StepCanceled,
            FmuState::Terminated,
            FmuState::Error,
            FmuState::Fatal,
        ];
        ALL.get(usize::from(b)).copied()
    }
}

impl fmt::Display for FmuState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A set of states.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StateMask(u16);

impl StateMask {
    /// The set of the listed states.
    pub const fn of(states: &[FmuState]) -> StateMask {
        let mut bits = 0;
        let mut i = 0;
        while i < states.len() {
            bits |= states[i].bit();
            i += 1;
        }
        StateMask(bits)
    }

    /// The states in both sets.
    pub const fn and(self, other: StateMask) -> StateMask {
        StateMask(self.0 & other.0)
    }

    /// Whether `state` is in the set.
    #[inline]
    pub const fn contains(self, state: FmuState) -> bool {
        self.0 & state.bit() != 0
    }

    /// The states of the set, joined by " or ", for "expected ... but was ..." messages.
    pub fn describe(self) -> String {
        const ALL: [FmuState; 9] = [
            FmuState::Instantiated,
            FmuState::InitializationMode,
            FmuState::StepComplete,
            FmuState::StepInProgress,
            FmuState::StepFailed,
            FmuState::StepCanceled,
            FmuState::Terminated,
            FmuState::Error,
            FmuState::Fatal,
        ];
        let names: Vec<&str> = ALL
            .iter()
            .filter(|s| self.contains(**s))
            .map(|s| s.name())
            .collect();
        names.join(" or ")
    }
}

use FmuState::*;

/// Allowed states per exported function.
pub mod mask {
    use super::*;

    /// fmi2SetDebugLogging: any state of a live instance but fatal.
    pub const SET_DEBUG_LOGGING: StateMask = StateMask::of(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepInProgress,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    /// fmi2FreeInstance, fmi2Reset and the FMU-state functions.
    pub const FREE_INSTANCE: StateMask = StateMask::of(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    /// fmi2Reset.
    pub const RESET: StateMask = FREE_INSTANCE;
    /// fmi2SetupExperiment.
    pub const SETUP_EXPERIMENT: StateMask = StateMask::of(&[Instantiated]);
    /// fmi2EnterInitializationMode.
    pub const ENTER_INITIALIZATION_MODE: StateMask = StateMask::of(&[Instantiated]);
    /// fmi2ExitInitializationMode.
    pub const EXIT_INITIALIZATION_MODE: StateMask = StateMask::of(&[InitializationMode]);
    /// fmi2Terminate.
    pub const TERMINATE: StateMask = StateMask::of(&[StepComplete, StepFailed]);
    /// fmi2GetReal/Integer/Boolean/String (error: for debugging, the values are those at
    /// the failure).
    pub const GET: StateMask = StateMask::of(&[
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    /// fmi2SetReal/Integer/Boolean/String (which variable, the [`crate::Variable`] rules).
    pub const SET: StateMask = StateMask::of(&[Instantiated, InitializationMode, StepComplete]);
    /// fmi2GetFMUstate, fmi2FreeFMUstate and the serialization functions.
    pub const FMU_STATE: StateMask = FREE_INSTANCE;
    /// fmi2SetFMUstate (also from error: the standard's way to roll back after a failure).
    pub const SET_FMU_STATE: StateMask = FREE_INSTANCE;
    /// fmi2GetDirectionalDerivative.
    pub const GET_DIRECTIONAL_DERIVATIVE: StateMask = StateMask::of(&[
        InitializationMode,
        StepComplete,
        StepFailed,
        StepCanceled,
        Terminated,
        Error,
    ]);
    /// fmi2SetRealInputDerivatives.
    pub const SET_REAL_INPUT_DERIVATIVES: StateMask =
        StateMask::of(&[Instantiated, InitializationMode, StepComplete]);
    /// fmi2GetRealOutputDerivatives.
    pub const GET_REAL_OUTPUT_DERIVATIVES: StateMask =
        StateMask::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
    /// fmi2DoStep.
    pub const DO_STEP: StateMask = StateMask::of(&[StepComplete]);
    /// fmi2CancelStep.
    pub const CANCEL_STEP: StateMask = StateMask::of(&[StepInProgress]);
    /// fmi2Get*Status.
    pub const GET_STATUS: StateMask =
        StateMask::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_follow_the_standard_table() {
        assert!(mask::DO_STEP.contains(StepComplete));
        assert!(!mask::DO_STEP.contains(StepFailed));
        assert!(!mask::GET.contains(Instantiated));
        assert!(mask::TERMINATE.contains(StepFailed));
        assert!(!mask::TERMINATE.contains(Instantiated));
        assert!(!mask::FREE_INSTANCE.contains(Fatal));
        assert_eq!(mask::TERMINATE.describe(), "stepComplete or stepFailed");
        for b in 0..9u8 {
            assert_eq!(FmuState::from_byte(b).map(|s| s.to_byte()), Some(b));
        }
        assert_eq!(FmuState::from_byte(9), None);
    }
}
