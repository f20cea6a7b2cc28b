//! The plant model behind the FMI glue: parameters, sub-stepping of the shared RK4
//! integrator ([`dualv_model::simulation`]), the outputs.

use std::path::{Path, PathBuf};

use dualv_fmi2::{
    CodecError, Environment, Experiment, Log, Model as FmiModel, ModelFailure, ModelInfo, RealPlan,
    StateReader, StateWriter,
};
use dualv_formats::ModelFiles;
use dualv_model::simulation::{rk4_step, substeps, PlantState};
use dualv_model::{Data, Error as ModelError, Joints, Model, Pose};

use crate::parameters::{Parameters, MIN_MAX_STEP};
use crate::variables::{vr, INFO, MAX_SUBSTEPS_PER_STEP};

/// Position of `r` in `block`.
#[inline]
fn index_in(block: &[u32], r: u32) -> Option<usize> {
    dualv_fmi2::variable::block_index(block, r)
}

/// A block of Real outputs; with a component index, one output.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Output {
    /// q [rad].
    Angle,
    /// qdot [rad/s].
    Rate,
    /// X [m, m, rad].
    Pose,
    /// Xdot [m/s, m/s, rad/s].
    PoseRate,
}

/// The output blocks.
const BLOCKS: [(&[u32], Output); 4] = [
    (&vr::Q, Output::Angle),
    (&vr::QDOT, Output::Rate),
    (&vr::X, Output::Pose),
    (&vr::XDOT, Output::PoseRate),
];

/// One past the largest output value reference.
const TABLE_LEN: usize = {
    let mut len = 0;
    let mut b = 0;
    while b < BLOCKS.len() {
        let mut i = 0;
        while i < BLOCKS[b].0.len() {
            if BLOCKS[b].0[i] as usize >= len {
                len = BLOCKS[b].0[i] as usize + 1;
            }
            i += 1;
        }
        b += 1;
    }
    len
};

/// Block and component of each value reference below [`TABLE_LEN`], built at compile time:
/// a master reads outputs every step, one value reference at a time.
const TABLE: [Option<(Output, usize)>; TABLE_LEN] = {
    let mut table = [None; TABLE_LEN];
    let mut b = 0;
    while b < BLOCKS.len() {
        let mut i = 0;
        while i < BLOCKS[b].0.len() {
            table[BLOCKS[b].0[i] as usize] = Some((BLOCKS[b].1, i));
            i += 1;
        }
        b += 1;
    }
    table
};

impl Output {
    /// The output block and component of value reference `r`, if it is an output.
    #[inline]
    fn decode(r: u32) -> Option<(Output, usize)> {
        TABLE.get(r as usize).copied().flatten()
    }

    /// The code of output `r` in a plan ([`RealPlan::coded`]): block (its place in
    /// [`Plant::coded_output`]) times 4 plus component.
    fn code(r: u32) -> Option<u8> {
        let (output, i) = Output::decode(r)?;
        let block = match output {
            Output::Angle => 0,
            Output::Rate => 1,
            Output::Pose => 2,
            Output::PoseRate => 3,
        };
        u8::try_from(i).ok().map(|i| block * 4 + i)
    }
}

/// The DualVPlant model.
#[derive(Clone, Debug)]
pub struct Plant {
    params: Parameters,
    resource_dir: Option<PathBuf>,
    /// The mechanism, rebuilt from the parameters when they change before initialization.
    model: Model,
    /// Whether `model`, `state` and `data` reflect the current parameters.
    built: bool,
    /// Plate pose X and rate Xdot: the integrator state.
    state: PlantState,
    /// Input torques [N m], held over a step.
    tau: Joints,
    /// Kinematics at the state (the outputs q, qdot come from here), and the integrator's
    /// workspace during a step: a step that fails puts the kinematics at the state back.
    data: Data,
    /// The last [`substeps`] asked: (step bits, max_step bits, sub-steps). A master steps
    /// by the same h every time.
    last_substeps: (u64, u64, usize),
}

/// The plant's plans of a Real batch ([`FmiModel::plan_reals`]).
pub(crate) mod plan {
    /// Outputs only, one code each ([`super::Output::code`]).
    pub const OUTPUTS: u32 = 1;
    /// Torques (inputs) only, their component as code.
    pub const TORQUES: u32 = 2;
}

fn describe(e: &ModelError) -> String {
    e.to_string()
}

impl Plant {
    fn resolve(&self, file: &str) -> PathBuf {
        let path = Path::new(file);
        match (&self.resource_dir, path.is_relative()) {
            (Some(dir), true) => dir.join(path),
            _ => path.to_path_buf(),
        }
    }

    /// Builds the mechanism from the parameters and puts the plate at rest at X0.
    fn build(&mut self) -> Result<(), ModelFailure> {
        if self.built {
            return Ok(());
        }
        let p = &self.params;
        let mut model = if p.parameter_file.is_empty() {
            Model::dual_v()
        } else {
            let path = self.resolve(&p.parameter_file);
            Model::load(&path).map_err(|e| {
                ModelFailure::error(format!("parameter_file \"{}\": {e}", path.display()))
            })?
        };
        let p = &self.params;
        model.drive.viscous_friction = p.viscous_friction;
        model.drive.coulomb_friction = p.coulomb_friction;
        model.drive.coulomb_smoothing = p.coulomb_smoothing;
        model.drive.rotor_inertia = p.rotor_inertia;
        model
            .validate()
            .map_err(|e| ModelFailure::error(describe(&e)))?;
        if !(p.max_step >= MIN_MAX_STEP && p.max_step.is_finite()) {
            return Err(ModelFailure::error(format!(
                "max_step: expected a finite step of at least {MIN_MAX_STEP:e} s but was {:?} s",
                p.max_step
            )));
        }
        if !(0.0..1.0).contains(&p.singularity_margin) {
            return Err(ModelFailure::error(format!(
                "singularity_margin: expected a value in [0, 1) but was {:?}",
                p.singularity_margin
            )));
        }
        let x = Pose::new(p.x0_x, p.x0_y, p.x0_theta);
        let mut data = Data::new();
        data.update(&model, &x, &Pose::zeros()).map_err(|e| {
            ModelFailure::error(format!("X0 is not a usable initial pose: {}", describe(&e)))
        })?;
        self.check_margin(&data)
            .map_err(|m| ModelFailure::error(format!("X0 is not a usable initial pose: {m}")))?;
        self.model = model;
        self.state = PlantState::at_rest(x);
        self.data = data;
        self.built = true;
        Ok(())
    }

    fn check_margin(&self, data: &Data) -> Result<(), String> {
        // Only the transmissions are checked: the full margins (with the singular values of
        // Jm) would cost an eigen-decomposition per step.
        for (i, chain) in data.chains.iter().enumerate() {
            let t = chain.transmission.abs();
            if t < self.params.singularity_margin {
                return Err(format!(
                    "chain {} is near a serial singularity: |sin(phi - q)| = {t:.4} below singularity_margin = {}",
                    i + 1,
                    self.params.singularity_margin
                ));
            }
        }
        Ok(())
    }

    /// The outputs' state, built if the parameters changed. Inline: every output read
    /// asks, and the answer is almost always that it is built.
    #[inline]
    fn output_state(&mut self) -> Result<(), ModelFailure> {
        if self.built {
            return Ok(());
        }
        self.build()
    }

    /// The output of code `code` ([`Output::code`]).
    #[inline(always)]
    fn coded_output(&self, code: u8) -> f64 {
        let block = match code >> 2 {
            0 => self.data.q.as_slice(),
            1 => self.data.qdot.as_slice(),
            2 => self.state.pose.as_slice(),
            _ => self.state.rate.as_slice(),
        };
        block[usize::from(code & 3)]
    }

    /// The values of an output block.
    #[inline]
    fn output(&self, output: Output) -> &[f64] {
        match output {
            Output::Angle => self.data.q.as_slice(),
            Output::Rate => self.data.qdot.as_slice(),
            Output::Pose => self.state.pose.as_slice(),
            Output::PoseRate => self.state.rate.as_slice(),
        }
    }

    /// `n` equal RK4 sub-steps over `step` from `time` in the workspace `data`: the state at
    /// their end, checked against the singularity margin (`self.state` is left as it was).
    fn integrate(&mut self, time: f64, step: f64, n: usize) -> Result<PlantState, ModelFailure> {
        let dt = step / n as f64;
        let mut state = self.state;
        for k in 0..n {
            state = rk4_step(&self.model, &mut self.data, &state, &self.tau, dt).map_err(|e| {
                // The sub-step's start, for the message only.
                let t = time + k as f64 * dt;
                match e {
                    ModelError::NonFinite { .. } => {
                        ModelFailure::error(format!("at t = {t:?} s the integration diverged: {e}"))
                    }
                    _ => discard(t, e),
                }
            })?;
        }
        self.check_margin(&self.data)
            .map_err(|m| discard(time + step, m))?;
        Ok(state)
    }

    /// The kinematic workspace at the current state (for tests).
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// The integrator's workspace, which the next step's first stage reuses (for tests).
    #[cfg(test)]
    pub(crate) fn integrator_workspace(&self) -> &Data {
        &self.data
    }

    /// The mechanism in use (for tests).
    pub fn mechanism(&self) -> &Model {
        &self.model
    }
}

fn discard(time: f64, e: impl core::fmt::Display) -> ModelFailure {
    ModelFailure::Discard {
        message: format!("at t = {time:?} s: {e}"),
        terminate: true,
    }
}

impl FmiModel for Plant {
    const INFO: &'static ModelInfo = &INFO;

    fn new(env: &Environment) -> Result<Self, ModelFailure> {
        Ok(Plant {
            params: Parameters::defaults(),
            resource_dir: env.resource_dir.clone(),
            model: Model::dual_v(),
            built: false,
            state: PlantState::at_rest(Pose::zeros()),
            tau: Joints::zeros(),
            data: Data::new(),
            last_substeps: (0, 0, 0),
        })
    }

    fn get_real(&mut self, r: u32) -> Result<f64, ModelFailure> {
        // Outputs first: a master reads them every step, parameters and inputs rarely.
        if let Some((output, i)) = Output::decode(r) {
            self.output_state()?;
            return Ok(self.output(output)[i]);
        }
        if let Some(value) = self.params.get_real(r) {
            return Ok(value);
        }
        if let Some(i) = index_in(&vr::TAU, r) {
            return Ok(self.tau[i]);
        }
        Err(ModelFailure::no_variable("Real", r))
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), ModelFailure> {
        // The usual batch: outputs of the built plant, read without a call per value.
        for (r, out) in vrs.iter().zip(values.iter_mut()) {
            *out = match Output::decode(*r) {
                Some((output, i)) if self.built => self.output(output)[i],
                _ => self.get_real(*r)?,
            };
        }
        Ok(())
    }

    fn plan_reals(vrs: &[u32]) -> RealPlan {
        let outputs = RealPlan::coded(plan::OUTPUTS, vrs, Output::code);
        if outputs.kind == plan::OUTPUTS {
            return outputs;
        }
        let torques = |r| index_in(&vr::TAU, r).and_then(|i| u8::try_from(i).ok());
        RealPlan::coded(plan::TORQUES, vrs, torques)
    }

    #[inline]
    fn get_planned_reals(
        &mut self,
        plan: &RealPlan,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Result<(), ModelFailure> {
        if plan.kind != plan::OUTPUTS || !self.built {
            return self.get_reals(vrs, values);
        }
        for (code, out) in plan.codes().iter().zip(values.iter_mut()) {
            *out = self.coded_output(*code);
        }
        Ok(())
    }

    #[inline]
    fn set_planned_reals(
        &mut self,
        plan: &RealPlan,
        vrs: &[u32],
        values: &[f64],
    ) -> Result<(), ModelFailure> {
        if plan.kind != plan::TORQUES || !values.iter().all(|v| v.is_finite()) {
            return self.set_reals(vrs, values);
        }
        for (i, value) in plan.codes().iter().zip(values) {
            self.tau[usize::from(*i)] = *value;
        }
        Ok(())
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), ModelFailure> {
        // The usual batch: finite torques, written without a call per value.
        for (r, value) in vrs.iter().zip(values) {
            match index_in(&vr::TAU, *r) {
                Some(i) if value.is_finite() => self.tau[i] = *value,
                _ => self.set_real(*r, *value)?,
            }
        }
        Ok(())
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), ModelFailure> {
        if let Some(i) = index_in(&vr::TAU, r) {
            if !value.is_finite() {
                return Err(ModelFailure::error(format!(
                    "tau[{}]: expected a finite torque but was {value:?} N m",
                    i + 1
                )));
            }
            self.tau[i] = value;
            return Ok(());
        }
        self.params
            .set_real(r, value)
            .map_err(|e| ModelFailure::error(e.to_string()))?;
        self.built = false;
        Ok(())
    }

    fn get_string(&mut self, r: u32) -> Result<String, ModelFailure> {
        match self.params.get_text(r) {
            Some(text) => Ok(text.to_owned()),
            None => Err(ModelFailure::no_variable("String", r)),
        }
    }

    fn set_string(&mut self, r: u32, value: &str) -> Result<(), ModelFailure> {
        self.params
            .set_text(r, value)
            .map_err(|e| ModelFailure::error(e.to_string()))?;
        self.built = false;
        Ok(())
    }

    fn exit_initialization(
        &mut self,
        _experiment: &Experiment,
        log: &mut Log<'_>,
    ) -> Result<(), ModelFailure> {
        self.built = false;
        self.build()?;
        if log.events_enabled() {
            log.event(&format!(
                "DualVPlant ready at X0 = ({:?}, {:?}, {:?}), q = {:?} rad, {} RK4 sub-step(s) per 100 us",
                self.state.pose.x,
                self.state.pose.y,
                self.state.pose.z,
                self.data.q.as_slice(),
                substeps(1e-4, self.params.max_step)
            ));
        }
        Ok(())
    }

    #[inline]
    fn do_step(&mut self, time: f64, step: f64, _log: &mut Log<'_>) -> Result<(), ModelFailure> {
        let key = (step.to_bits(), self.params.max_step.to_bits());
        let n = match self.last_substeps {
            (s, m, n) if n > 0 && (s, m) == key => n,
            _ => {
                let n = substeps(step, self.params.max_step);
                self.last_substeps = (key.0, key.1, n);
                n
            }
        };
        if n > MAX_SUBSTEPS_PER_STEP {
            return Err(ModelFailure::error(format!(
                "doStep({time:?}, {step:?}): expected at most {MAX_SUBSTEPS_PER_STEP} RK4 sub-steps of max_step = {:?} s in one step but it needs {n}",
                self.params.max_step
            )));
        }
        match self.integrate(time, step, n) {
            Ok(state) => {
                // `data` holds the kinematics at the end of the last sub-step, which the next
                // step's first RK4 stage reuses (no copy of the workspace per step).
                self.state = state;
                Ok(())
            }
            Err(failure) => {
                // A discarded step leaves the outputs at its start: the kinematics there
                // again (they were computed at this state before, so this cannot fail).
                let _ = self
                    .data
                    .update(&self.model, &self.state.pose, &self.state.rate);
                Err(failure)
            }
        }
    }

    fn write_state(&self, out: &mut StateWriter) {
        self.params.write(out);
        out.bool(self.built);
        out.f64s(self.state.pose.as_slice());
        out.f64s(self.state.rate.as_slice());
        out.f64s(self.tau.as_slice());
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), CodecError> {
        let p = Parameters::read(r)?;
        let built = r.bool("built flag")?;
        let mut x = [0.0; 3];
        let mut xdot = [0.0; 3];
        let mut tau = [0.0; 4];
        r.f64s(&mut x, "X")?;
        r.f64s(&mut xdot, "Xdot")?;
        r.f64s(&mut tau, "tau")?;
        self.params = p;
        self.built = false;
        self.tau = Joints::from(tau);
        if built {
            // Rebuild the mechanism from the parameters, then put back the integrator state.
            self.build().map_err(|_| {
                CodecError::bad_value("parameters (the mechanism cannot be rebuilt from them)")
            })?;
            self.state = PlantState {
                pose: Pose::from(x),
                rate: Pose::from(xdot),
            };
            self.data
                .update(&self.model, &self.state.pose, &self.state.rate)
                .map_err(|_| CodecError::bad_value("pose"))?;
        }
        Ok(())
    }
}
