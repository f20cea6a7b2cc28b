//! Four CiA 402 drives on the exact plant behind the emulated line: the runtime's own
//! simulated drives and RK4 plant ([`SimBus`], through the library, not a copy) as the
//! application behind each ESC. Between frames, when the MainDevice wrote the drives'
//! outputs (a new cycle), their RxPDOs go to the power stages, the plant moves one period
//! and the drives' new TxPDOs are presented for the next read.
//!
//! The bus itself delays a target torque by one cycle (written in one cycle's LRW, read
//! back in the next), so the drives behind it take one cycle less of `sim.delay_cycles`
//! than configured: the whole loop then has the delay the `sim` backend would have.

use dualv_model::Pose;
use dualv_runtime::bus::{Bus, BusFault};
use dualv_runtime::config::Config;
use dualv_runtime::ethercat::{Direction, Layout};
use dualv_runtime::pdo::{RxPdo, TxPdo, DRIVES};
use dualv_runtime::setup;
use dualv_runtime::sim::SimBus;

use super::esc::Line;

/// One drive's place on the line and its PDO layouts (the configured mapping: the
/// start-up wrote exactly it into the drive's dictionary).
#[derive(Clone, Debug)]
struct Place {
    position: usize,
    rx: Layout,
    tx: Layout,
}

/// The four drives and the plant behind the line.
pub struct EmulatedDrives {
    sim: SimBus,
    places: [Place; DRIVES],
    writes_seen: u64,
    cycles: u64,
    buffer: Vec<u8>,
}

impl EmulatedDrives {
    /// The drives of `config` (its `[sim]` table: quantisation, noise, injected faults,
    /// `delay_cycles` of at least 1, one of which is the bus's) with the robot at rest at
    /// `start`.
    pub fn new(config: &Config, start: Pose) -> EmulatedDrives {
        let mut behind = config.clone();
        behind.sim.delay_cycles = config
            .sim
            .delay_cycles
            .checked_sub(1)
            .expect("the bus delays by one cycle: sim.delay_cycles must be at least 1");
        let plant = setup::plant_model(config).expect("a plant model");
        let sim = SimBus::new(&behind, plant, start).expect("the start pose");
        let section = config.ethercat.as_ref().expect("an [ethercat] section");
        let places = core::array::from_fn(|joint| {
            let drive = &section.drive[joint];
            Place {
                position: usize::from(drive.position),
                rx: drive.layout(Direction::Rx).expect("a valid RxPDO mapping"),
                tx: drive.layout(Direction::Tx).expect("a valid TxPDO mapping"),
            }
        });
        EmulatedDrives {
            sim,
            places,
            writes_seen: 0,
            cycles: 0,
            buffer: Vec::new(),
        }
    }

    /// The simulated robot and drives (the test's ground truth).
    pub fn sim(&self) -> &SimBus {
        &self.sim
    }

    /// Cycles the drives ran (output writes taken).
    pub fn cycles(&self) -> u64 {
        self.cycles
    }

    /// Presents the drives' TxPDOs in the line's inputs (of the drives the line has). A value no TxPDO can carry
    /// (a NaN position of a broken encoder) leaves that drive's last inputs.
    pub fn present(&mut self, line: &mut Line) {
        let mut tx = [TxPdo::default(); DRIVES];
        let _ = self.sim.read(&mut tx);
        let present = line.escs.len();
        for (place, pdo) in self.places.iter().zip(&tx) {
            if place.position >= present {
                continue;
            }
            self.buffer.resize(place.tx.bytes(), 0);
            if place.tx.pack_tx(pdo, &mut self.buffer).is_ok() {
                line.set_inputs(place.position, &self.buffer);
            }
        }
    }

    /// After a frame: when the first present drive's outputs were written since the last call, one
    /// cycle of the drives and the plant, then the new feedback presented.
    pub fn after_frame(&mut self, line: &mut Line) -> Result<(), BusFault> {
        let Some(first) = self.places.iter().find(|p| p.position < line.escs.len()) else {
            return Ok(());
        };
        let writes = line.output_writes(first.position);
        if writes == self.writes_seen {
            return Ok(());
        }
        self.writes_seen = writes;
        let mut rx = [RxPdo::default(); DRIVES];
        let present = line.escs.len();
        for (place, pdo) in self.places.iter().zip(rx.iter_mut()) {
            if place.position >= present {
                continue;
            }
            if let Ok(unpacked) = place.rx.unpack_rx(line.outputs(place.position)) {
                *pdo = unpacked;
            }
        }
        self.cycles += 1;
        self.sim.write(&rx)?;
        self.present(line);
        Ok(())
    }
}
