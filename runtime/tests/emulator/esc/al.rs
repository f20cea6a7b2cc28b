//! The application layer (AL) state machine of an emulated SubDevice (ETG.1000.6, 6.4):
//! which state a request from AL control (0x0120) leads to, and the AL status code
//! (0x0134) of a refusal. Pure: the ESC says whether its sync managers are configured as
//! the next state needs.

/// AL states, as AL control and AL status code them in bits 0..=3.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum AlState {
    /// INIT.
    Init = 1,
    /// PRE-OPERATIONAL: mailbox.
    PreOp = 2,
    /// BOOTSTRAP: firmware update; the emulated drives refuse it.
    Boot = 3,
    /// SAFE-OPERATIONAL: inputs, outputs in their safe state.
    SafeOp = 4,
    /// OPERATIONAL.
    Op = 8,
}

impl AlState {
    fn from_code(code: u8) -> Option<AlState> {
        [
            AlState::Init,
            AlState::PreOp,
            AlState::Boot,
            AlState::SafeOp,
            AlState::Op,
        ]
        .into_iter()
        .find(|s| *s as u8 == code)
    }

    /// Whether the state is `other` or a higher one of INIT < PRE-OP < SAFE-OP < OP.
    pub fn at_least(self, other: AlState) -> bool {
        self.rank() >= other.rank()
    }

    fn rank(self) -> u8 {
        match self {
            AlState::Init | AlState::Boot => 0,
            AlState::PreOp => 1,
            AlState::SafeOp => 2,
            AlState::Op => 3,
        }
    }
}

/// AL status codes of a refused request (ETG.1000.6 Table 11).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub enum AlStatusCode {
    /// A transition the state machine does not have (e.g. INIT to OP).
    InvalidRequestedStateChange = 0x0011,
    /// A state code that is no state.
    UnknownRequestedState = 0x0012,
    /// BOOT requested of a SubDevice without a bootloader.
    BootstrapNotSupported = 0x0013,
    /// INIT to PRE-OP with SM0/SM1 not as the SII's mailbox offsets and sizes.
    InvalidMailboxConfiguration = 0x0016,
    /// PRE-OP to SAFE-OP with SM2 not matching the RxPDO (outputs).
    InvalidOutputConfiguration = 0x001D,
    /// PRE-OP to SAFE-OP with SM3 not matching the TxPDO (inputs).
    InvalidInputConfiguration = 0x001E,
}

/// AL control's acknowledge bit: clears a pending error.
pub const ACKNOWLEDGE: u16 = 0x0010;
/// AL status's error bit.
pub const ERROR_INDICATION: u16 = 0x0010;

/// What the ESC's configuration allows, asked only for the transition requested.
pub trait Configured {
    /// SM0/SM1 as the SII's mailbox says (INIT to PRE-OP).
    fn mailbox(&self) -> Result<(), AlStatusCode>;
    /// SM2/SM3 as the PDOs need (PRE-OP to SAFE-OP).
    fn process_data(&self) -> Result<(), AlStatusCode>;
}

/// AL status: the state and the error of the last refused request, if not acknowledged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AlStatus {
    /// The current state.
    pub state: AlState,
    /// The refusal shown until acknowledged.
    pub error: Option<AlStatusCode>,
}

impl AlStatus {
    /// After power-on: INIT, no error.
    pub fn new() -> AlStatus {
        AlStatus {
            state: AlState::Init,
            error: None,
        }
    }

    /// AL status register 0x0130: state, error bit.
    pub fn register(self) -> u16 {
        u16::from(self.state as u8)
            | if self.error.is_some() {
                ERROR_INDICATION
            } else {
                0
            }
    }

    /// AL status code register 0x0134 (0: no error).
    pub fn code(self) -> u16 {
        self.error.map_or(0, |e| e as u16)
    }

    /// A write of `control` to AL control. The acknowledge bit clears a pending error; while
    /// an error is pending and not acknowledged, requests for a higher state are ignored
    /// (the MainDevice must read the code first), lower ones are carried out.
    pub fn request(&mut self, control: u16, configured: &dyn Configured) {
        let requested = (control & 0x000F) as u8;
        if control & ACKNOWLEDGE != 0 {
            self.error = None;
        }
        let target = AlState::from_code(requested);
        if self.error.is_some() && target.is_none_or(|t| !self.state.at_least(t)) {
            return;
        }
        match transition(self.state, target, configured) {
            Ok(state) => self.state = state,
            Err(code) => self.error = Some(code),
        }
    }
}

/// The state a request leads to from `current`, or why not.
fn transition(
    current: AlState,
    target: Option<AlState>,
    configured: &dyn Configured,
) -> Result<AlState, AlStatusCode> {
    use AlState::*;
    let target = target.ok_or(AlStatusCode::UnknownRequestedState)?;
    match (current, target) {
        (_, Init) => Ok(Init),
        (from, to) if from == to => Ok(to),
        (Init, PreOp) => configured.mailbox().map(|()| PreOp),
        (SafeOp | Op, PreOp) => Ok(PreOp),
        (PreOp, SafeOp) => configured.process_data().map(|()| SafeOp),
        (Op, SafeOp) => Ok(SafeOp),
        (SafeOp, Op) => Ok(Op),
        (Init, Boot) => Err(AlStatusCode::BootstrapNotSupported),
        _ => Err(AlStatusCode::InvalidRequestedStateChange),
    }
}
