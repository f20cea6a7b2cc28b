//! The `ethercat` backend: the four drives on an EtherCAT bus through ethercrab, as a
//! [`Bus`]. Built (all allocation, the whole start-up) before the cycle; in the cycle,
//! `read` makes the one exchange of the cycle (an LRW carrying the RxPDOs the previous
//! cycle's `write` packed, and returning fresh TxPDOs) and `write` only packs. So a target
//! torque reaches the drives at the start of the next cycle: one cycle of transport delay,
//! as the `sim` backend's `delay_cycles = 1`.
//!
//! A lost frame, an exchange not answered within half the bus cycle, a wrong working
//! counter or a drive out of OP make the cycle stale (`safety.max_stale_cycles` in a row
//! stop the robot); [`BusHealth`] keeps what happened, as plain data, for the report.

use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use ethercrab::{MainDevice, MainDeviceConfig, SubDeviceState, Timeouts};

use super::block_on::Executor;
use super::config::{BusSetup, EthercatConfig};
use super::dc_align::{DcAlign, Phase};
use super::group::{Exchange, OpGroup};
use super::objects::Direction;
use super::start::{start_up, DriveLayouts, StartError};
use super::startup::{check_working_counter, plan, StartupPlan};
use super::storage;
use super::timing::BUS_SHARE;
use super::transport::{raw_socket, Returned, Transport};
use crate::bus::{Bus, BusFault};
use crate::pdo::{RxPdo, TxPdo, DRIVES};

/// How long the backend waits, and how ethercrab runs the bus.
#[derive(Clone, Copy, Debug)]
pub struct Pace {
    /// Longest wait for a cycle's exchange: past it the cycle is stale.
    pub exchange: Duration,
    /// ethercrab's waits at start-up (a datagram's answer, the SII, a mailbox, a state
    /// change of the group).
    pub timeouts: Timeouts,
    /// ethercrab's MainDevice (DC static synchronisation, retries).
    pub maindevice: MainDeviceConfig,
}

impl Pace {
    /// The product's: an exchange may take [`BUS_SHARE`] of the bus cycle (as
    /// `timing.rs` planned it); ethercrab's own waits and configuration, with a 30 ms
    /// datagram timeout and 5 s for a state change.
    pub fn of_bus_cycle(bus_cycle: Duration) -> Pace {
        Pace {
            exchange: bus_cycle.mul_f64(BUS_SHARE),
            timeouts: Timeouts {
                pdu: Duration::from_millis(30),
                state_transition: Duration::from_secs(5),
                ..Timeouts::default()
            },
            maindevice: MainDeviceConfig::default(),
        }
    }
}

/// What the bus did during the run, plain data written by the cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BusHealth {
    /// Exchanges attempted.
    pub exchanges: u64,
    /// Exchanges without an answer in time (a lost frame, a timeout).
    pub unanswered: u64,
    /// Exchanges with a wrong working counter.
    pub wrong_working_counter: u64,
    /// The last wrong working counter.
    pub last_wrong_working_counter: Option<u16>,
    /// The first drive seen out of OP: its bus position and state.
    pub first_not_op: Option<(u16, SubDeviceState)>,
    /// Smallest and largest SYNC0-to-frame offset [ns] (with DC).
    pub sync0_offset_ns: Option<(u64, u64)>,
    /// With DC: the exchange (1-based) at which the cycle's wake-up locked to the DC
    /// cycle; `None` while it has not.
    pub dc_locked_at: Option<u64>,
    /// Smallest and largest phase error of the frame in the DC cycle [ns] since the lock.
    pub dc_error_since_lock_ns: Option<(i64, i64)>,
}

impl BusHealth {
    fn record(&mut self, exchange: &Exchange, expected: u16) {
        if exchange.working_counter != expected {
            self.wrong_working_counter += 1;
            self.last_wrong_working_counter = Some(exchange.working_counter);
        }
        if self.first_not_op.is_none() {
            self.first_not_op = exchange.not_op;
        }
        if let Some(offset) = exchange.sync0_offset_ns {
            self.sync0_offset_ns = Some(match self.sync0_offset_ns {
                Some((lo, hi)) => (lo.min(offset), hi.max(offset)),
                None => (offset, offset),
            });
        }
    }
}

/// One drive's place on the bus and its PDO layouts, in joint order.
#[derive(Clone, Debug)]
struct JointIo {
    position: usize,
    layouts: DriveLayouts,
}

/// The four drives on an EtherCAT bus.
pub struct EthercatBus {
    maindevice: Option<MainDevice<'static>>,
    group: Option<OpGroup>,
    joints: [JointIo; DRIVES],
    plan: StartupPlan,
    executor: Executor,
    pace: Pace,
    /// The transport thread, which hands the PDU storage's handles back when it ends.
    transport: Option<JoinHandle<Returned>>,
    health: BusHealth,
    /// With DC: the controller aligning the cycle's wake-up to the DC cycle.
    align: Option<DcAlign>,
    /// The SYNC0-to-frame offset of this cycle's exchange [ns], until the cycle asks for its
    /// correction.
    frame_offset_ns: Option<u64>,
}

impl EthercatBus {
    /// The bus of `setup` (`backend = "ethercat"`) on its interface's raw socket, started
    /// to OP.
    pub fn open(setup: BusSetup<'_>) -> Result<EthercatBus, StartError> {
        let bus = setup.section;
        let cycle = Duration::from_secs_f64(bus.bus_cycle_us(setup.cycle) * 1e-6);
        EthercatBus::start(
            setup,
            raw_socket(&bus.interface, setup.cycle.priority),
            Pace::of_bus_cycle(cycle),
        )
    }

    /// The bus of `setup`, its frames carried by `transport`, started to OP.
    pub fn start(
        setup: BusSetup<'_>,
        transport: Transport,
        pace: Pace,
    ) -> Result<EthercatBus, StartError> {
        let plan = plan(setup.section, setup.cycle, setup.drives);
        let layouts = bus_order_layouts(setup.section, &plan)?;
        // The MainDevice and the transport thread share a PDU storage, taken from the
        // process's spare ones and given back when the bus is dropped.
        let storage::Handles { tx, rx, pdu_loop } =
            storage::take().map_err(StartError::Transport)?;
        let thread = match transport(tx, rx) {
            Ok(thread) => thread,
            Err(refused) => {
                if let Some((tx, rx)) = refused.ends {
                    storage::give_back(tx, rx, pdu_loop);
                }
                return Err(StartError::Transport(refused.message));
            }
        };
        let maindevice = MainDevice::new(pdu_loop, pace.timeouts, pace.maindevice);
        let mut backend = EthercatBus {
            maindevice: None,
            group: None,
            joints: joints(&plan, &layouts),
            plan,
            executor: Executor::for_this_thread(),
            pace,
            transport: Some(thread),
            health: BusHealth::default(),
            align: None,
            frame_offset_ns: None,
        };
        // The frame passes the reference clock at the DC cycle's start, so it reaches the
        // drives `sync0_shift_us` before their SYNC0.
        backend.align = backend
            .plan
            .sync0_period_ns
            .map(|period| DcAlign::new(period, 0));
        let period = Duration::from_secs_f64(setup.cycle.period());
        let started = backend.executor.block_on(start_up(
            &maindevice,
            &backend.plan,
            &layouts,
            period,
            pace.timeouts.state_transition,
        ));
        // Held by the bus from here on, so that on an error dropping `backend` takes the
        // drives to INIT, stops the transport thread and gives the PDU storage back.
        backend.maindevice = Some(maindevice);
        backend.group = Some(started?);
        // Until the cycle's first write: every drive disabled, in CST.
        if let Err(fault) = backend.write(&[RxPdo::default(); DRIVES]) {
            return Err(StartError::Transport(fault.to_string()));
        }
        Ok(backend)
    }

    /// What the bus did so far.
    pub fn health(&self) -> BusHealth {
        self.health
    }

    /// The start-up plan it executed.
    pub fn plan(&self) -> &StartupPlan {
        &self.plan
    }

    /// [`BusHealth`] in words, naming the drives (after the run: it allocates).
    pub fn describe_health(&self) -> String {
        let h = &self.health;
        let mut text = format!(
            "ethercat: {} exchanges, {} unanswered, {} with a wrong working counter",
            h.exchanges, h.unanswered, h.wrong_working_counter
        );
        if let Some(wkc) = h.last_wrong_working_counter {
            text += &format!(
                " (last {wkc}, expected {})",
                self.plan.expected_working_counter
            );
        }
        if let Some((position, state)) = h.first_not_op {
            let name = self
                .plan
                .drives
                .iter()
                .find(|d| d.position == position)
                .map_or("?", |d| d.name.as_str());
            text += &match state {
                SubDeviceState::None => format!(
                    "; drive {name} at bus position {position} did not answer (its AL status \
                     came back unread)"
                ),
                state => format!("; drive {name} at bus position {position} left OP ({state})"),
            };
        }
        if let Some((lo, hi)) = h.sync0_offset_ns {
            text += &format!("; SYNC0 to frame {lo}..{hi} ns");
            text += &match h.dc_locked_at {
                Some(n) => {
                    let (lo, hi) = h.dc_error_since_lock_ns.unwrap_or_default();
                    format!(
                        ", wake-up locked to DC at exchange {n}, phase error {lo}..{hi} ns since"
                    )
                }
                None => ", wake-up not locked to DC".to_string(),
            };
        }
        text
    }

    fn exchange(&mut self) -> Result<(), BusFault> {
        let (Some(maindevice), Some(group)) = (&self.maindevice, &self.group) else {
            return Err(BusFault::Failed("ethercat: the bus is not started"));
        };
        self.health.exchanges += 1;
        let deadline = Instant::now() + self.pace.exchange;
        let exchange = match self
            .executor
            .block_on_until(group.exchange(maindevice), deadline)
        {
            Some(Ok(exchange)) => exchange,
            Some(Err(_)) | None => {
                self.health.unanswered += 1;
                return Err(BusFault::Stale);
            }
        };
        self.health
            .record(&exchange, self.plan.expected_working_counter);
        self.frame_offset_ns = exchange.sync0_offset_ns;
        check_working_counter(&self.plan, exchange.working_counter)?;
        if exchange.not_op.is_some() {
            return Err(BusFault::Stale);
        }
        Ok(())
    }
}

/// Each drive's layouts in bus order (as the plan's drives), checked by the config.
fn bus_order_layouts(
    section: &EthercatConfig,
    plan: &StartupPlan,
) -> Result<Vec<DriveLayouts>, StartError> {
    plan.drives
        .iter()
        .map(|d| {
            let drive = &section.drive[d.joint];
            let layout = |direction| {
                drive
                    .layout(direction)
                    .map_err(|error| StartError::Mapping {
                        drive: d.name.clone(),
                        direction,
                        error,
                    })
            };
            Ok(DriveLayouts {
                position: d.position,
                rx: layout(Direction::Rx)?,
                tx: layout(Direction::Tx)?,
            })
        })
        .collect()
}

fn joints(plan: &StartupPlan, layouts: &[DriveLayouts]) -> [JointIo; DRIVES] {
    core::array::from_fn(|joint| {
        let (d, layouts) = plan
            .drives
            .iter()
            .zip(layouts)
            .find(|(d, _)| d.joint == joint)
            .expect("the plan holds every joint once");
        JointIo {
            position: usize::from(d.position),
            layouts: layouts.clone(),
        }
    })
}

impl Bus for EthercatBus {
    fn read(&mut self, tx: &mut [TxPdo; DRIVES]) -> Result<(), BusFault> {
        self.exchange()?;
        let (Some(maindevice), Some(group)) = (&self.maindevice, &self.group) else {
            return Err(BusFault::Failed("ethercat: the bus is not started"));
        };
        for (joint, out) in self.joints.iter().zip(tx.iter_mut()) {
            let unpacked = group.inputs(maindevice, joint.position, |bytes| {
                joint.layouts.tx.unpack_tx(bytes)
            });
            match unpacked {
                Some(Ok(pdo)) => *out = pdo,
                _ => return Err(BusFault::Failed("ethercat: a TxPDO not of its layout")),
            }
        }
        Ok(())
    }

    fn write(&mut self, rx: &[RxPdo; DRIVES]) -> Result<(), BusFault> {
        let (Some(maindevice), Some(group)) = (&self.maindevice, &self.group) else {
            return Err(BusFault::Failed("ethercat: the bus is not started"));
        };
        for (joint, pdo) in self.joints.iter().zip(rx) {
            let packed = group.outputs(maindevice, joint.position, |bytes| {
                joint.layouts.rx.pack_rx(pdo, bytes)
            });
            if !matches!(packed, Some(Ok(()))) {
                return Err(BusFault::Failed(
                    "ethercat: a target torque outside INTEGER16 per mille",
                ));
            }
        }
        Ok(())
    }

    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64 {
        let (Some(align), Some(frame)) = (self.align.as_mut(), self.frame_offset_ns.take()) else {
            return 0;
        };
        // The deadline's place in the DC cycle: the frame's, less the cycle's late wake-up.
        let period = align.period_ns();
        let offset = (frame % period + period - late_ns % period) % period;
        if self.health.dc_locked_at.is_some() {
            let error = align.error_ns(offset);
            self.health.dc_error_since_lock_ns = Some(match self.health.dc_error_since_lock_ns {
                Some((lo, hi)) => (lo.min(error), hi.max(error)),
                None => (error, error),
            });
        }
        let correction = align.correction_ns(offset);
        if self.health.dc_locked_at.is_none() && matches!(align.phase(), Phase::Tracking(_)) {
            self.health.dc_locked_at = Some(self.health.exchanges);
        }
        correction
    }
}

impl Drop for EthercatBus {
    /// Best effort: every SubDevice back to INIT (the drives' outputs go to their safe
    /// state), also after a refused start-up; then the transport thread asked to exit and
    /// joined, and the PDU storage given back for the next bus.
    fn drop(&mut self) {
        // The group's typestate is not needed for a broadcast: dropped first.
        self.group = None;
        if let Some(maindevice) = &self.maindevice {
            let _ = self.executor.block_on(to_init(maindevice));
        }
        // SAFETY: the group built with this MainDevice was dropped above and is never used
        // again; `release_all` resets the PDU loop and tells the transport to exit.
        let pdu_loop = self.maindevice.take().map(|m| unsafe { m.release_all() });
        let returned = self.transport.take().map(JoinHandle::join);
        // With no frame in flight (the transport thread has ended) the storage is reused
        // by the next bus; a transport thread that panicked keeps its handles, and the
        // storage is not reused.
        if let (Some(pdu_loop), Some(Ok((tx, rx)))) = (pdu_loop, returned) {
            storage::give_back(tx, rx, pdu_loop);
        }
    }
}

/// AL control (ETG.1000.4): INIT requested, with an error acknowledge.
const INIT_ACKNOWLEDGE: u16 = 0x0011;

/// Every SubDevice on the line to INIT, whatever state the start-up or the run left it
/// in (one broadcast write), and wait until they report it.
async fn to_init(maindevice: &MainDevice<'_>) -> Result<(), ethercrab::error::Error> {
    ethercrab::Command::bwr(ethercrab::RegisterAddress::AlControl.into())
        .ignore_wkc()
        .send(maindevice, INIT_ACKNOWLEDGE)
        .await?;
    maindevice.wait_for_state(SubDeviceState::Init).await
}
