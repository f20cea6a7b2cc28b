//! The group of the four drives in OP, with or without distributed clocks (ethercrab
//! gives the two different types), and one process-data exchange of it: the LRW of the
//! whole image plus each SubDevice's AL state, and with DC the reference clock's time.

use ethercrab::subdevice_group::{HasDc, NoDc, Op};
use ethercrab::{DefaultLock, MainDevice, SubDeviceGroup, SubDeviceState, TxRxResponse};

/// SubDevices a group may hold: more than the four drives, so that a SubDevice past them
/// is found and named at start-up instead of failing the scan.
pub const MAX_SUBDEVICES: usize = 16;

/// Bytes of the group's process data image, both directions.
pub const MAX_PDI: usize = 512;

/// A group of SubDevices in `S`, without or with DC.
pub type GroupIn<S, DC = NoDc> = SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI, DefaultLock, S, DC>;

/// The drives in OP.
pub enum OpGroup {
    /// Without distributed clocks: `tx_rx`.
    Free(GroupIn<Op>),
    /// With SYNC0: `tx_rx_dc`, which also distributes the reference clock's time.
    Dc(GroupIn<Op, HasDc>),
}

/// What one exchange returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Exchange {
    /// The LRW's working counter.
    pub working_counter: u16,
    /// The first SubDevice (bus position) not in OP, with its state.
    pub not_op: Option<(u16, SubDeviceState)>,
    /// With DC: SYNC0 to the reference clock's receipt of this frame [ns].
    pub sync0_offset_ns: Option<u64>,
}

fn first_not_op<T>(response: &TxRxResponse<MAX_SUBDEVICES, T>) -> Option<(u16, SubDeviceState)> {
    response
        .subdevice_states
        .iter()
        .zip(0u16..)
        .find(|(state, _)| **state != SubDeviceState::Op)
        .map(|(state, position)| (position, *state))
}

impl OpGroup {
    /// One exchange of the process data image (outputs out, inputs in).
    pub async fn exchange(
        &self,
        maindevice: &MainDevice<'_>,
    ) -> Result<Exchange, ethercrab::error::Error> {
        match self {
            OpGroup::Free(group) => {
                let response = group.tx_rx(maindevice).await?;
                Ok(Exchange {
                    working_counter: response.working_counter,
                    not_op: first_not_op(&response),
                    sync0_offset_ns: None,
                })
            }
            OpGroup::Dc(group) => {
                let response = group.tx_rx_dc(maindevice).await?;
                Ok(Exchange {
                    working_counter: response.working_counter,
                    not_op: first_not_op(&response),
                    sync0_offset_ns: Some(response.extra.cycle_start_offset.as_nanos() as u64),
                })
            }
        }
    }

    /// `f` of the inputs (TxPDO bytes) of the SubDevice at `position`.
    pub fn inputs<R>(
        &self,
        maindevice: &MainDevice<'_>,
        position: usize,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Option<R> {
        macro_rules! inputs {
            ($group:expr) => {{
                let subdevice = $group.subdevice(maindevice, position).ok()?;
                let inputs = subdevice.inputs_raw();
                Some(f(&inputs))
            }};
        }
        match self {
            OpGroup::Free(group) => inputs!(group),
            OpGroup::Dc(group) => inputs!(group),
        }
    }

    /// `f` of the outputs (RxPDO bytes) of the SubDevice at `position`.
    pub fn outputs<R>(
        &self,
        maindevice: &MainDevice<'_>,
        position: usize,
        f: impl FnOnce(&mut [u8]) -> R,
    ) -> Option<R> {
        macro_rules! outputs {
            ($group:expr) => {{
                let subdevice = $group.subdevice(maindevice, position).ok()?;
                let mut outputs = subdevice.outputs_raw_mut();
                Some(f(&mut outputs))
            }};
        }
        match self {
            OpGroup::Free(group) => outputs!(group),
            OpGroup::Dc(group) => outputs!(group),
        }
    }
}
