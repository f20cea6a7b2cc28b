//! The `fmu` backend: a plant FMU (DualVPlant.fmu or a customer's robot model) as the
//! robot behind the four simulated drives, through the harness's importer. The same
//! drives as the `sim` backend (power stages, quantisation, delay), another plant.
//!
//! The importer checks each FMI call and may allocate in it: this backend is for
//! software-in-the-loop runs, not for the robot's real-time cycle.

use std::sync::Arc;

use dualv_harness::{Binary, Fmu, Instance, StepOutcome};
use dualv_model::{Joints, Pose};

use crate::bus::{Bus, BusFault};
use crate::config::Config;
use crate::pdo::{RxPdo, TxPdo, DRIVES};
use crate::sim::drives::DriveSet;

/// The plant FMU and its drives.
pub struct FmuBus {
    instance: Instance,
    /// Kept so the extracted folder outlives the instance.
    _fmu: Fmu,
    torque: [u32; DRIVES],
    outputs: [u32; 2 * DRIVES],
    values: [f64; 2 * DRIVES],
    period: f64,
    steps: u64,
    drives: DriveSet,
}

fn reference(fmu: &Fmu, field: &str, name: &str) -> Result<u32, String> {
    fmu.model_description
        .variable(name)
        .map(|v| v.value_reference)
        .ok_or_else(|| {
            format!(
                "fmu.{field}: no variable \"{name}\" in {}",
                fmu.origin.display()
            )
        })
}

/// A binary linked statically against glibc (`-C target-feature=+crt-static`) cannot load a
/// shared library: glibc's `dlopen` in such a binary crashes in the loaded library's start-up
/// (seen: a segmentation fault loading DualVPlant.fmu), so the backend refuses before it.
const STATIC_BUILD: bool = cfg!(target_feature = "crt-static");

/// What a static build says when asked for the `fmu` backend.
pub const STATIC_BUILD_REFUSAL: &str = "backend \"fmu\": this dualv-drive is a static build, \
    which cannot load a plant FMU (a shared library); use the dynamically linked build \
    (cargo build --release -p dualv-runtime) for software-in-the-loop runs";

impl FmuBus {
    /// Opens `fmu.path`, instantiates it with the robot at `start` and initialises it.
    pub fn open(config: &Config, start: Pose) -> Result<Self, String> {
        if STATIC_BUILD {
            return Err(STATIC_BUILD_REFUSAL.into());
        }
        let f = &config.fmu;
        let path = config.resolve(&f.path);
        let fmu = Fmu::open(&path).map_err(|e| format!("fmu.path: {e}"))?;
        let md = &fmu.model_description;
        let refs = |field: &str, names: &[String]| -> Result<Vec<u32>, String> {
            names
                .iter()
                .enumerate()
                .map(|(i, n)| reference(&fmu, &format!("{field}[{}]", i + 1), n))
                .collect()
        };
        let torque = refs("torque", &f.torque)?;
        let mut outputs = refs("position", &f.position)?;
        outputs.extend(refs("velocity", &f.velocity)?);
        let start_refs = refs("start_pose", &f.start_pose)?;
        let binary =
            Arc::new(Binary::load(&fmu.binary_path()).map_err(|e| format!("fmu.path: {e}"))?);
        let fmi = |e: dualv_harness::Error| format!("fmu {}: {e}", path.display());
        let mut instance =
            Instance::instantiate(binary, "plant", &md.guid, &fmu.resource_uri(), false, false)
                .map_err(fmi)?;
        instance.setup_experiment(None, 0.0, None).map_err(fmi)?;
        instance
            .set_real(&start_refs, &start.as_slice()[..start_refs.len()])
            .map_err(fmi)?;
        for (name, value) in &f.parameters {
            let vr = reference(&fmu, &format!("parameters.{name}"), name)?;
            instance.set_real(&[vr], &[*value]).map_err(fmi)?;
        }
        instance.use_model_structure(md);
        instance.enter_initialization_mode().map_err(fmi)?;
        instance.exit_initialization_mode().map_err(fmi)?;
        Ok(FmuBus {
            instance,
            torque: core::array::from_fn(|i| torque[i]),
            outputs: core::array::from_fn(|i| outputs[i]),
            values: [0.0; 2 * DRIVES],
            _fmu: fmu,
            period: config.period(),
            steps: 0,
            drives: DriveSet::new(config),
        })
    }
}

impl Bus for FmuBus {
    fn read(&mut self, tx: &mut [TxPdo; DRIVES]) -> Result<(), BusFault> {
        self.instance
            .get_real(&self.outputs, &mut self.values)
            .map_err(|_| BusFault::Failed("the plant FMU refused fmi2GetReal"))?;
        let q = Joints::from_column_slice(&self.values[..DRIVES]);
        let qdot = Joints::from_column_slice(&self.values[DRIVES..]);
        self.drives.feedback(&q, &qdot, tx);
        Ok(())
    }

    fn write(&mut self, rx: &[RxPdo; DRIVES]) -> Result<(), BusFault> {
        let tau = self.drives.command(rx);
        self.instance
            .set_real(&self.torque, tau.as_slice())
            .map_err(|_| BusFault::Failed("the plant FMU refused fmi2SetReal"))?;
        // t_k = k h, never accumulated, as the harness's grid.
        let time = self.steps as f64 * self.period;
        self.steps += 1;
        match self.instance.do_step(time, self.period) {
            Ok(StepOutcome::Completed) => Ok(()),
            Ok(_) => Err(BusFault::Failed("the plant FMU discarded a step")),
            Err(_) => Err(BusFault::Failed("the plant FMU failed a step")),
        }
    }

    /// No clock of its own: the cycle's clock paces it.
    fn deadline_correction_ns(&mut self, _late_ns: u64) -> i64 {
        0
    }
}

impl Drop for FmuBus {
    fn drop(&mut self) {
        // Best effort: the instance is freed by its own Drop either way.
        let _ = self.instance.terminate();
    }
}
