//! The `sim` backend: four simulated CiA 402 drives ([`drives`]) on the exact plant of
//! `core/model`, integrated by the same RK4 step as the plant FMU.

pub mod drive;
pub mod drives;

use dualv_model::simulation::{integrate, PlantState};
use dualv_model::{Data, Joints, Model, Pose};

use crate::bus::{Bus, BusFault};
use crate::config::Config;
use crate::pdo::{RxPdo, TxPdo, DRIVES};
use drive::SimDrive;
use drives::DriveSet;

/// Four simulated drives on the simulated robot.
#[derive(Clone, Debug)]
pub struct SimBus {
    plant: Model,
    data: Data,
    state: PlantState,
    period: f64,
    plant_step: f64,
    drives: DriveSet,
}

impl SimBus {
    /// The simulated robot `plant` at rest at `start`, its drives as `config` says.
    pub fn new(config: &Config, plant: Model, start: Pose) -> Result<Self, dualv_model::Error> {
        let period = config.period();
        let mut data = Data::new();
        let state = PlantState::at_rest(start);
        data.update(&plant, &state.pose, &state.rate)?;
        Ok(SimBus {
            plant,
            data,
            state,
            period,
            plant_step: config.sim.plant_step.unwrap_or(period),
            drives: DriveSet::new(config),
        })
    }

    /// The simulated robot's true state (for tests and reports; a real bus has none).
    pub fn plant_state(&self) -> &PlantState {
        &self.state
    }

    /// The true joint angles [rad].
    pub fn joints(&self) -> &Joints {
        &self.data.q
    }

    /// The drives (for tests: their power states, error codes).
    pub fn drives(&self) -> &[SimDrive; DRIVES] {
        self.drives.drives()
    }
}

impl Bus for SimBus {
    fn read(&mut self, tx: &mut [TxPdo; DRIVES]) -> Result<(), BusFault> {
        self.drives.feedback(&self.data.q, &self.data.qdot, tx);
        Ok(())
    }

    fn write(&mut self, rx: &[RxPdo; DRIVES]) -> Result<(), BusFault> {
        let tau = self.drives.command(rx);
        integrate(
            &self.plant,
            &mut self.data,
            &mut self.state,
            &tau,
            self.period,
            self.plant_step,
        )
        .map(|_| ())
        .map_err(|_| BusFault::Failed("the simulated robot left its workspace"))
    }

    /// No clock of its own: the cycle's clock paces it.
    fn deadline_correction_ns(&mut self, _late_ns: u64) -> i64 {
        0
    }
}
