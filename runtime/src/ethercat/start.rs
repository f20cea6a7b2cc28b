//! The start-up of the bus with ethercrab, executing the [`StartupPlan`]: scan (INIT ->
//! PRE-OP), the scanned identities checked against the plan, each drive's PRE-OP SDO
//! downloads, the process data sizes checked against the configured layouts, DC SYNC0,
//! SAFE-OP, then OP with process data flowing. Any failure leaves the drives without a
//! single process-data exchange in OP: no drive was enabled. Errors name the drive.

use std::time::{Duration, Instant};

use ethercrab::subdevice_group::{DcConfiguration, Op, PreOpPdi};
use ethercrab::{DcSync, MainDevice};

use super::crab::{download, SdoRefused};
use super::group::{GroupIn, OpGroup, MAX_PDI, MAX_SUBDEVICES};
use super::layout::{Layout, MappingError};
use super::objects::Direction;
use super::startup::{check_bus, Identity, StartupError, StartupPlan};

/// How long SYNC0 waits after its configuration before the first pulse.
const SYNC0_START_DELAY: Duration = Duration::from_millis(100);

/// Why the bus did not reach OP.
#[derive(Debug)]
pub enum StartError {
    /// The config has no `[ethercat]` section.
    NoSection,
    /// A configured mapping has no layout (the config's checks refuse it first).
    Mapping {
        /// The drive.
        drive: String,
        /// RxPDO or TxPDO.
        direction: Direction,
        /// Why.
        error: MappingError,
    },
    /// The frames' transport did not start (the raw socket, its thread).
    Transport(String),
    /// The scan failed (no answer on the interface, a SubDevice's SII or mailbox).
    Scan(ethercrab::error::Error),
    /// The scanned bus is not the configured one.
    Bus(StartupError),
    /// A drive refused a start-up SDO.
    Sdo(SdoRefused),
    /// A drive's process data image is not its configured mapping's size.
    ProcessDataSize {
        /// The drive.
        drive: String,
        /// Its bus position.
        position: u16,
        /// RxPDO (outputs) or TxPDO (inputs).
        direction: Direction,
        /// The configured mapping's size [bytes].
        expected: usize,
        /// What ethercrab mapped [bytes].
        found: usize,
    },
    /// A state change of the group failed.
    Transition {
        /// Into which state.
        to: &'static str,
        /// What ethercrab reported.
        error: ethercrab::error::Error,
    },
    /// A drive did not reach OP in time.
    NotOp {
        /// The drive.
        drive: String,
        /// Its bus position.
        position: u16,
        /// The state it stayed in.
        state: ethercrab::SubDeviceState,
    },
}

impl core::fmt::Display for StartError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            StartError::NoSection => f.write_str("ethercat: the config has no [ethercat] section"),
            StartError::Mapping {
                drive,
                direction,
                error,
            } => write!(f, "ethercat: drive {drive}: {}: {error}", direction.name()),
            StartError::Transport(e) => write!(f, "ethercat: {e}"),
            StartError::Scan(e) => write!(f, "ethercat: the bus scan failed: {e}"),
            StartError::Bus(e) => write!(f, "ethercat: {e}"),
            StartError::Sdo(e) => write!(f, "ethercat: {e}"),
            StartError::ProcessDataSize {
                drive,
                position,
                direction,
                expected,
                found,
            } => write!(
                f,
                "ethercat: drive {drive} at bus position {position}: its {} is {found} bytes \
                 but the configured mapping has {expected}",
                direction.name()
            ),
            StartError::Transition { to, error } => {
                write!(f, "ethercat: the drives did not go to {to}: {error}")
            }
            StartError::NotOp {
                drive,
                position,
                state,
            } => write!(
                f,
                "ethercat: drive {drive} at bus position {position} stayed in {state} instead \
                 of going to OP"
            ),
        }
    }
}

impl std::error::Error for StartError {}

/// One drive's layouts, in joint order.
#[derive(Clone, Debug)]
pub struct DriveLayouts {
    /// Bus position.
    pub position: u16,
    /// Its RxPDO.
    pub rx: Layout,
    /// Its TxPDO.
    pub tx: Layout,
}

/// Runs the start-up to OP. `layouts` are in bus order, as the plan's drives; `period` is
/// the bus cycle, the pace of the exchanges that carry the group from SAFE-OP to OP.
pub async fn start_up(
    maindevice: &MainDevice<'_>,
    plan: &StartupPlan,
    layouts: &[DriveLayouts],
    period: Duration,
    state_timeout: Duration,
) -> Result<OpGroup, StartError> {
    let mut group = maindevice
        .init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercrab::std::ethercat_now)
        .await
        .map_err(StartError::Scan)?;
    let scanned: Vec<Identity> = group
        .iter(maindevice)
        .map(|subdevice| subdevice.identity().into())
        .collect();
    check_bus(plan, &scanned).map_err(StartError::Bus)?;
    for drive in &plan.drives {
        let subdevice = group
            .subdevice(maindevice, usize::from(drive.position))
            .map_err(StartError::Scan)?;
        download(&subdevice, drive).await.map_err(StartError::Sdo)?;
    }
    if plan.sync0_period_ns.is_some() {
        // Which SubDevices configure_dc_sync gives SYNC0: every drive.
        for mut subdevice in group.iter_mut(maindevice) {
            subdevice.set_dc_sync(DcSync::Sync0);
        }
    }
    let transition = |to| move |error| StartError::Transition { to, error };
    let group = group
        .into_pre_op_pdi(maindevice)
        .await
        .map_err(transition("PRE-OP with process data"))?;
    check_sizes(maindevice, &group, plan, layouts)?;
    let group = match plan.sync0_period_ns {
        Some(period_ns) => {
            let dc = DcConfiguration {
                start_delay: SYNC0_START_DELAY,
                sync0_period: Duration::from_nanos(period_ns),
                sync0_shift: Duration::from_nanos(plan.sync0_shift_ns),
            };
            let group = group
                .configure_dc_sync(maindevice, dc)
                .await
                .map_err(transition("PRE-OP with DC SYNC0"))?;
            OpGroup::Dc(request_op(maindevice, group).await?)
        }
        None => OpGroup::Free(request_op(maindevice, group).await?),
    };
    wait_for_op(maindevice, &group, plan, period, state_timeout).await?;
    Ok(group)
}

/// PRE-OP with process data -> SAFE-OP, then OP requested (not yet reached: the drives
/// get process data first, see [`wait_for_op`]).
async fn request_op<DC>(
    maindevice: &MainDevice<'_>,
    group: GroupIn<PreOpPdi, DC>,
) -> Result<GroupIn<Op, DC>, StartError> {
    let transition = |to| move |error| StartError::Transition { to, error };
    let group = group
        .into_safe_op(maindevice)
        .await
        .map_err(transition("SAFE-OP"))?;
    group
        .request_into_op(maindevice)
        .await
        .map_err(transition("OP"))
}

/// Each drive's process data as ethercrab mapped them (from the drive's assignment and
/// mapping objects) against the configured layout.
fn check_sizes(
    maindevice: &MainDevice<'_>,
    group: &GroupIn<PreOpPdi>,
    plan: &StartupPlan,
    layouts: &[DriveLayouts],
) -> Result<(), StartError> {
    for (drive, layout) in plan.drives.iter().zip(layouts) {
        let subdevice = group
            .subdevice(maindevice, usize::from(drive.position))
            .map_err(StartError::Scan)?;
        let io = subdevice.io_raw();
        for (direction, expected, found) in [
            (Direction::Rx, layout.rx.bytes(), io.outputs().len()),
            (Direction::Tx, layout.tx.bytes(), io.inputs().len()),
        ] {
            if expected != found {
                return Err(StartError::ProcessDataSize {
                    drive: drive.name.clone(),
                    position: drive.position,
                    direction,
                    expected,
                    found,
                });
            }
        }
    }
    Ok(())
}

/// Exchanges process data once per `period` until every SubDevice reports OP (drives
/// that want valid SYNC0-timed data before OP get it), at most `timeout`.
async fn wait_for_op(
    maindevice: &MainDevice<'_>,
    group: &OpGroup,
    plan: &StartupPlan,
    period: Duration,
    timeout: Duration,
) -> Result<(), StartError> {
    let start = Instant::now();
    loop {
        let exchange = group
            .exchange(maindevice)
            .await
            .map_err(|error| StartError::Transition { to: "OP", error })?;
        let Some((position, state)) = exchange.not_op else {
            return Ok(());
        };
        if start.elapsed() > timeout {
            let drive = plan
                .drives
                .iter()
                .find(|d| d.position == position)
                .map_or_else(|| format!("at position {position}"), |d| d.name.clone());
            return Err(StartError::NotOp {
                drive,
                position,
                state,
            });
        }
        std::thread::sleep(period);
    }
}
