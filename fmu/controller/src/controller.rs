//! The controller model behind the FMI glue: parameters, program loading, the tick loop.

use std::path::{Path, PathBuf};

use dualv_control::{Controller, ControllerConfig, Feedforward, Status, Tracker, TrackerState};
use dualv_fmi2::{
    CodecError, Environment, Experiment, Log, Model as FmiModel, ModelFailure, ModelInfo, RealPlan,
    StateReader, StateWriter,
};
use dualv_formats::{ModelFiles, ProgramFiles};
use dualv_model::{Data, Joints, Model};
use dualv_trajectory::feasibility::{check, Limits};
use dualv_trajectory::{Program, ProgramSpec, Sample, Timing};

use crate::clock::TickClock;
use crate::enumerations::{feedforward, timing, ENUMERATIONS};
use crate::limits::{exceeds_tick_bound, quoted, MAX_PROGRAM_DURATION, MAX_TICKS_PER_STEP};
use crate::outputs::{input_index, Output};
use crate::parameters::Parameters;
use crate::program_file;
use crate::variables::{home_q, vr, INFO};

/// The running part, built at initialization.
#[derive(Clone, Debug)]
struct Running {
    /// The tracker. Between steps it has run the committed ticks, plus (when
    /// `evaluated` is set) the tick due at the current communication point,
    /// evaluated with the current inputs (direct feedthrough: tau at t_k comes from q at t_k,
    /// as on the drive).
    committed: Tracker,
    /// Whether the tick due at the current point has been evaluated (and not yet committed
    /// by `doStep`). It is the tracker's last tick, which [`Tracker::undo_tick`] undoes
    /// without a copy when q is set again before the step.
    evaluated: bool,
    /// Workspace for q_d when it is read before the tick is evaluated.
    reference_data: Data,
    /// That q_d [rad], with the index of the tick it belongs to: a master reads it one value
    /// reference at a time.
    desired_joints_cache: Option<(u64, Joints)>,
    /// Whether the fault (if any) has been reported.
    fault_logged: bool,
}

impl Running {
    /// Running from `tracker`, nothing evaluated.
    fn new(tracker: Tracker, fault_logged: bool) -> Self {
        Running {
            committed: tracker,
            evaluated: false,
            reference_data: Data::new(),
            desired_joints_cache: None,
            fault_logged,
        }
    }
}

/// The DualVController model.
#[derive(Clone, Debug)]
pub struct ControllerFmu {
    params: Parameters,
    resource_dir: Option<PathBuf>,
    q: Joints,
    start_time: f64,
    /// The current communication point [s].
    time: f64,
    running: Option<Running>,
    /// Controller ticks computed so far, the undone ones included (a measurement of the
    /// cost of a master's call order; not part of the FMU state).
    ticks_computed: u64,
}

/// The controller's plans of a Real batch ([`FmiModel::plan_reals`]): the output kinds
/// code each output as [`Output::code`], the inputs by their component.
pub(crate) mod plan {
    /// Outputs of which at least one needs the tick at the current point.
    pub const TICK: u32 = 1;
    /// Outputs that depend on time alone, q_d among them (inverse kinematics).
    pub const TIME_ONLY: u32 = 2;
    /// Outputs that depend on time alone and are read from the reference sample as they
    /// are (X_d and its derivatives, lambda).
    pub const SAMPLE: u32 = 4;
    /// Measured angles (inputs) only.
    pub const INPUTS: u32 = 3;
}

fn fail(message: impl Into<String>) -> ModelFailure {
    ModelFailure::error(message)
}

/// The refusal of a step that holds more than [`MAX_TICKS_PER_STEP`] ticks.
#[cold]
fn too_many_ticks(time: f64, step: f64, clock: &TickClock, first: u64) -> ModelFailure {
    let ticks = clock.before(time + step).saturating_sub(first);
    fail(format!(
        "doStep({time:?}, {step:?}): expected at most {MAX_TICKS_PER_STEP} ticks of {:?} s in one step but it holds {ticks}",
        clock.period
    ))
}

fn failure_text(f: &ModelFailure) -> String {
    match f {
        ModelFailure::Error(m) | ModelFailure::Discard { message: m, .. } => m.clone(),
    }
}

impl ControllerFmu {
    /// Controller ticks computed since instantiation, those undone because q changed after
    /// a read included: one per tick when a master sets q before it reads tau.
    pub fn ticks_computed(&self) -> u64 {
        self.ticks_computed
    }

    /// The loaded program's name, once the controller is built.
    pub fn program_name(&self) -> Option<&str> {
        self.running.as_ref().map(|r| r.committed.program().name())
    }

    fn timing(&self) -> Result<Timing, ModelFailure> {
        let blend = self.params.blend_time;
        let law = match self.params.timing_code {
            0 => self.params.timing,
            code => code,
        };
        // The program checks blend against each shape's duration; its sign is the
        // parameter's alone, so that the message names it.
        if law != timing::CLASSICAL && !(blend > 0.0 && blend.is_finite()) {
            return Err(fail(format!(
                "blend_time: expected a finite time > 0 s but was {blend:?} s"
            )));
        }
        match law {
            timing::CLASSICAL => Ok(Timing::Classical),
            timing::TRAPEZOID => Ok(Timing::Trapezoid { blend }),
            timing::TRAPEZOID_C3 => Ok(Timing::TrapezoidC3 { blend }),
            other => Err(fail(format!("timing: expected 1, 2 or 3 but was {other}"))),
        }
    }

    fn resolve(&self, file: &str) -> PathBuf {
        let path = Path::new(file);
        match (&self.resource_dir, path.is_relative()) {
            (Some(dir), true) => dir.join(path),
            _ => path.to_path_buf(),
        }
    }

    /// The program named by the `program` and `program_file` parameters.
    fn load_program(&self, log: Option<&mut Log<'_>>) -> Result<Program, ModelFailure> {
        let timing = self.timing()?;
        let text = self.params.program.trim();
        let file = self.params.program_file.trim();
        let program = match (text.is_empty(), file.is_empty()) {
            (false, false) => Err(format!(
                "program and program_file are both set (program_file {}): set one of them",
                quoted(file)
            )),
            (false, true) => {
                if text.starts_with('{') {
                    Program::from_json_str(text, timing)
                        .map_err(|e| format!("program (text): read as JSON: {e}"))
                } else {
                    Program::from_toml_str(text, timing)
                        .map_err(|e| format!("program (text): read as TOML: {e}"))
                }
            }
            (true, false) => program_file::load(file, self.resource_dir.as_deref(), timing),
            (true, true) => self.reference_program(log, timing),
        }
        .map_err(fail)?;
        if program.duration().is_nan() || program.duration() > MAX_PROGRAM_DURATION {
            return Err(fail(format!(
                "program \"{}\": expected a duration of at most {MAX_PROGRAM_DURATION} s but was {:?} s",
                program.name(),
                program.duration()
            )));
        }
        Ok(program)
    }

    /// The reference experiment: the shipped file, or the built-in copy without resources.
    fn reference_program(
        &self,
        log: Option<&mut Log<'_>>,
        timing: Timing,
    ) -> Result<Program, String> {
        match &self.resource_dir {
            Some(dir) => {
                let path = dir.join("reference.toml");
                Program::load(&path, timing)
                    .map_err(|e| format!("program (reference experiment {}): {e}", path.display()))
            }
            None => {
                if let Some(log) = log {
                    log.event("no resources folder given: using the built-in copy of the reference experiment");
                }
                Program::build(&ProgramSpec::reference(), timing)
                    .map_err(|e| format!("program (reference experiment): {e}"))
            }
        }
    }

    fn config(&self, model: &Model) -> Result<ControllerConfig, ModelFailure> {
        let p = &self.params;
        let mut c = ControllerConfig::for_model(model).map_err(|e| fail(e.to_string()))?;
        // The declared ranges (the table's), then the library's own checks, once.
        if let Some(problem) = p.range_problem() {
            return Err(fail(problem));
        }
        c.period = p.period;
        c.kp = Joints::repeat(p.kp);
        c.kd = Joints::repeat(p.kd);
        c.velocity_cutoff = p.velocity_cutoff;
        c.feedforward = match p.feedforward {
            feedforward::NONE => Feedforward::None,
            feedforward::PAPER => Feedforward::Paper,
            feedforward::PAPER_NO_TAU3 => Feedforward::PaperNoTau3,
            feedforward::EXACT => Feedforward::Exact,
            other => {
                return Err(fail(format!(
                    "feedforward: expected 1, 2, 3 or 4 but was {other}"
                )))
            }
        };
        c.projection = p.projection;
        c.torque_limit = p.torque_limit;
        c.max_joint_error = p.max_joint_error;
        c.validate().map_err(|e| fail(e.to_string()))?;
        Ok(c)
    }

    /// The mechanism named by the `parameter_file` parameter.
    fn mechanism(&self) -> Result<Model, ModelFailure> {
        let file = self.params.parameter_file.trim();
        if file.is_empty() {
            return Ok(Model::dual_v());
        }
        let path = self.resolve(file);
        Model::load(&path).map_err(|e| fail(format!("parameter_file \"{}\": {e}", path.display())))
    }

    /// Loads the mechanism and the program, checks the program's feasibility and builds the
    /// tracker (idle).
    fn build(&self, log: Option<&mut Log<'_>>) -> Result<Tracker, ModelFailure> {
        let model = self.mechanism()?;
        let program = self.load_program(log)?;
        let config = self.config(&model)?;
        let limits = Limits {
            torque: config.torque_limit,
            ..Limits::for_model(&model)
        };
        check(&program, &model, &limits)
            .map_err(|v| fail(format!("program \"{}\" is infeasible: {v}", program.name())))?;
        let controller = Controller::new(model, config).map_err(|e| fail(e.to_string()))?;
        Ok(Tracker::new(program, controller))
    }

    /// Builds the tracker and starts it from `self.q`.
    fn start(&mut self, log: Option<&mut Log<'_>>) -> Result<(), ModelFailure> {
        let mut log = log;
        let mut tracker = self.build(log.as_deref_mut())?;
        tracker
            .start(&self.q)
            .map_err(|f| fail(format!("cannot start: {f}")))?;
        if let Some(log) = log {
            if log.events_enabled() {
                log.event(&format!(
                    "program \"{}\" loaded: {} segments, {:?} s",
                    tracker.program().name(),
                    tracker.program().segments().len(),
                    tracker.program().duration()
                ));
            }
        }
        self.running = Some(Running::new(tracker, false));
        Ok(())
    }

    /// The tick grid of `running`'s controller.
    fn clock(&self, running: &Running) -> TickClock {
        TickClock {
            start_time: self.start_time,
            period: running.committed.controller().config().period,
        }
    }

    /// Whether the tick at the tracker's next tick time is due at the current point.
    #[inline]
    fn due(&self, running: &Running) -> bool {
        self.clock(running)
            .is_reached(self.time, running.committed.tick_index())
    }

    /// Whether the tick due at the current point has been evaluated.
    #[inline]
    fn evaluated(&self) -> bool {
        self.running.as_ref().is_some_and(|r| r.evaluated)
    }

    /// The running part, started with the current values if outputs are asked for in
    /// initialization mode.
    fn running(&mut self) -> Result<&mut Running, ModelFailure> {
        if self.running.is_none() {
            self.start(None)?;
        }
        self.running.as_mut().ok_or_else(Self::not_ready)
    }

    /// The tracker whose last tick gives the outputs at the current time: the tick due now
    /// is evaluated (once per setting of q) with the current inputs.
    fn current(&mut self) -> Result<&Tracker, ModelFailure> {
        let q = self.q;
        self.running()?;
        let due = self.running.as_ref().is_some_and(|r| self.due(r));
        let running = self.running.as_mut().ok_or_else(Self::not_ready)?;
        if due && !running.evaluated {
            running.evaluated = true;
            // A fault latches in the tracker; it is reported when the tick is committed.
            let _ = running.committed.tick(&q);
            self.ticks_computed += 1;
        }
        Ok(&running.committed)
    }

    /// Undoes the evaluated tick (the inputs it used have changed).
    fn discard_evaluation(&mut self) -> Result<(), ModelFailure> {
        if let Some(running) = self.running.as_mut() {
            // The evaluated tick is the tracker's last, and nothing changed its state since.
            if std::mem::take(&mut running.evaluated) && !running.committed.undo_tick() {
                return Err(fail(
                    "cannot undo the evaluated tick: the controller's state changed after it",
                ));
            }
        }
        Ok(())
    }

    /// The tick due at the current point, if it has not been evaluated yet: then the
    /// outputs that depend only on time are computed without it.
    fn pending(&mut self) -> Result<Option<&mut Tracker>, ModelFailure> {
        self.running()?;
        let due = self.running.as_ref().is_some_and(|r| self.due(r));
        let running = self.running.as_mut().ok_or_else(Self::not_ready)?;
        Ok((due && !running.evaluated).then_some(&mut running.committed))
    }

    /// Real outputs that depend only on time (q_d, X_d and derivatives, lambda; `vrs` must
    /// be such) while the tick of the current point is pending, computed without it: a
    /// master may read them before it sets q, and that must not cost (or commit) a
    /// controller tick. One reference sample for the whole batch. `false` (nothing written)
    /// when there is no pending tick: the last tick's outputs hold them.
    fn pending_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<bool, ModelFailure> {
        let Some(tracker) = self.pending()? else {
            return Ok(false);
        };
        let tick = tracker.tick_index();
        let s = *tracker.upcoming();
        for (r, out) in vrs.iter().zip(values.iter_mut()) {
            *out = match Output::decode(*r) {
                Some(Output::DesiredJoint(i)) => self.desired_joints(tick, &s)?[i],
                Some(Output::DesiredPose(i)) => s.pose[i],
                Some(Output::DesiredVelocity(i)) => s.velocity[i],
                Some(Output::DesiredAcceleration(i)) => s.acceleration[i],
                Some(Output::Lambda) => s.lambda,
                // Not time-only (the callers pass none such): from the tick.
                Some(o) => Self::tick_real(self.current()?, o),
                None => self.read_real(*r)?,
            };
        }
        Ok(true)
    }

    /// [`ControllerFmu::pending_reals`] of outputs copied from the reference sample as
    /// they are (no q_d: the plan's codes are such): one sample, no copy of it.
    fn pending_samples(&mut self, plan: &RealPlan, values: &mut [f64]) -> bool {
        let pending = self
            .running
            .as_ref()
            .is_some_and(|r| !r.evaluated && self.due(r));
        let Some(running) = self.running.as_mut().filter(|_| pending) else {
            return false;
        };
        let s = running.committed.upcoming();
        for (code, out) in plan.codes().iter().zip(values.iter_mut()) {
            *out = match Output::from_code(*code) {
                Output::DesiredPose(i) => s.pose[i],
                Output::DesiredVelocity(i) => s.velocity[i],
                Output::DesiredAcceleration(i) => s.acceleration[i],
                Output::Lambda => s.lambda,
                // Not in such a batch (plan_reals): the general path decides.
                _ => return false,
            };
        }
        true
    }

    /// q_d [rad] of `sample`, the one of tick `tick`: inverse kinematics, once per tick.
    fn desired_joints(&mut self, tick: u64, sample: &Sample) -> Result<Joints, ModelFailure> {
        let running = self.running.as_mut().ok_or_else(Self::not_ready)?;
        if let Some((cached_tick, q_d)) = running.desired_joints_cache {
            if cached_tick == tick {
                return Ok(q_d);
            }
        }
        running
            .reference_data
            .update(
                running.committed.controller().model(),
                &sample.pose,
                &sample.velocity,
            )
            .map_err(|e| fail(format!("desired pose at t = {:?} s: {e}", sample.time)))?;
        let q_d = running.reference_data.q;
        running.desired_joints_cache = Some((tick, q_d));
        Ok(q_d)
    }

    /// The tracker as committed, without evaluating anything.
    fn committed(&self) -> Result<&Tracker, ModelFailure> {
        self.running
            .as_ref()
            .map(|r| &r.committed)
            .ok_or_else(Self::not_ready)
    }

    /// Whether the controller is faulted at the current point.
    fn faulted(&mut self) -> Result<bool, ModelFailure> {
        Ok(matches!(self.current()?.status(), Status::Faulted(_)))
    }

    /// One Real, outside the usual batches of [`FmiModel::get_reals`].
    fn read_real(&mut self, r: u32) -> Result<f64, ModelFailure> {
        // Outputs first: a master reads them every step, parameters and inputs rarely.
        let Some(output) = Output::decode(r) else {
            if let Some(value) = self.params.get_real(r) {
                return Ok(value);
            }
            if let Some(i) = input_index(r) {
                return Ok(self.q[i]);
            }
            return Err(ModelFailure::no_variable("Real", r));
        };
        if let Some(running) = &self.running {
            if running.evaluated {
                return Ok(Self::tick_real(&running.committed, output));
            }
        }
        let mut value = 0.0;
        if output.time_only() && self.pending_reals(&[r], core::slice::from_mut(&mut value))? {
            return Ok(value);
        }
        Ok(Self::tick_real(self.current()?, output))
    }

    /// Outputs `vrs` (each one, checked by the caller) from the tick at the current point,
    /// evaluated first unless `evaluated` says it is. Inlined into both callers (as a call
    /// it cost the closed loop more instructions per step).
    #[inline(always)]
    fn tick_reals(
        &mut self,
        evaluated: bool,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Result<(), ModelFailure> {
        let tracker = match &self.running {
            Some(running) if evaluated => &running.committed,
            _ => self.current()?,
        };
        for (r, out) in vrs.iter().zip(values.iter_mut()) {
            if let Some(o) = Output::decode(*r) {
                *out = Self::tick_real(tracker, o);
            }
        }
        Ok(())
    }

    /// The output of code `code` ([`Output::code`]) as the tracker's last tick computed it.
    #[inline(always)]
    fn coded_tick_real(tracker: &Tracker, code: u8) -> f64 {
        Self::tick_real(tracker, Output::from_code(code))
    }

    /// A Real output as the tracker's last tick computed it.
    #[inline(always)]
    fn tick_real(tracker: &Tracker, output: Output) -> f64 {
        let o = tracker.controller().output();
        match output {
            Output::Torque(i) => o.torque[i],
            Output::DesiredJoint(i) => o.q_desired[i],
            Output::DesiredPose(i) => o.reference.pose[i],
            Output::DesiredVelocity(i) => o.reference.velocity[i],
            Output::DesiredAcceleration(i) => o.reference.acceleration[i],
            Output::PoseEstimate(i) => o.pose_estimate[i],
            Output::TauInternal => o.internal_before,
            Output::Lambda => tracker.sample().lambda,
        }
    }

    fn not_ready() -> ModelFailure {
        fail("the controller could not be started")
    }

    /// The fault message, the first time the committed tracker is faulted.
    fn new_fault(running: &mut Running) -> Option<String> {
        match running.committed.status() {
            Status::Faulted(f) if !running.fault_logged => {
                running.fault_logged = true;
                Some(f.to_string())
            }
            _ => None,
        }
    }
}

impl FmiModel for ControllerFmu {
    const INFO: &'static ModelInfo = &INFO;

    fn new(env: &Environment) -> Result<Self, ModelFailure> {
        Ok(ControllerFmu {
            params: Parameters::defaults(),
            resource_dir: env.resource_dir.clone(),
            q: Joints::from(home_q()),
            start_time: 0.0,
            time: 0.0,
            running: None,
            ticks_computed: 0,
        })
    }

    fn get_real(&mut self, r: u32) -> Result<f64, ModelFailure> {
        let mut value = 0.0;
        self.get_reals(&[r], core::slice::from_mut(&mut value))?;
        Ok(value)
    }

    fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), ModelFailure> {
        // The usual batches, each decided once: outputs of the evaluated tick (once q is
        // set), time-only outputs while the tick is pending (before q is set), or outputs
        // of which one needs the tick (which holds the time-only ones too, the same bits).
        if vrs.is_empty() {
            return Ok(());
        }
        let (mut outputs, mut time_only) = (true, true);
        for r in vrs {
            match Output::decode(*r) {
                Some(o) => time_only &= o.time_only(),
                None => outputs = false,
            }
        }
        if !outputs {
            for (r, out) in vrs.iter().zip(values.iter_mut()) {
                *out = self.read_real(*r)?;
            }
            return Ok(());
        }
        let evaluated = self.evaluated();
        if !evaluated && time_only && self.pending_reals(vrs, values)? {
            return Ok(());
        }
        self.tick_reals(evaluated, vrs, values)
    }

    fn plan_reals(vrs: &[u32]) -> RealPlan {
        let inputs = |r| input_index(r).and_then(|i| u8::try_from(i).ok());
        if vrs.iter().all(|r| input_index(*r).is_some()) {
            return RealPlan::coded(plan::INPUTS, vrs, inputs);
        }
        let mut time_only = true;
        for r in vrs {
            match Output::decode(*r) {
                Some(o) => time_only &= o.time_only(),
                None => return RealPlan::NONE,
            }
        }
        let joints = vrs
            .iter()
            .any(|r| matches!(Output::decode(*r), Some(Output::DesiredJoint(_))));
        let kind = match (time_only, joints) {
            (true, false) => plan::SAMPLE,
            (true, true) => plan::TIME_ONLY,
            (false, _) => plan::TICK,
        };
        RealPlan::coded(kind, vrs, |r| Output::decode(r).map(Output::code))
    }

    #[inline]
    fn get_planned_reals(
        &mut self,
        plan: &RealPlan,
        vrs: &[u32],
        values: &mut [f64],
    ) -> Result<(), ModelFailure> {
        // The batch was decided once: only the tick's state is asked here.
        let known = matches!(plan.kind, plan::TICK | plan::TIME_ONLY | plan::SAMPLE);
        if self.running.is_none() || !known {
            return self.get_reals(vrs, values);
        }
        let evaluated = self.evaluated();
        if plan.kind == plan::SAMPLE && !evaluated && self.pending_samples(plan, values) {
            return Ok(());
        }
        if plan.kind != plan::TICK && !evaluated && self.pending_reals(vrs, values)? {
            return Ok(());
        }
        let tracker = match &self.running {
            Some(running) if evaluated => &running.committed,
            _ => self.current()?,
        };
        let codes = plan.codes();
        for (i, out) in values.iter_mut().enumerate().take(codes.len()) {
            *out = Self::coded_tick_real(tracker, codes[i]);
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
        if plan.kind != plan::INPUTS {
            return self.set_reals(vrs, values);
        }
        // Measured angles only: written, the evaluated tick undone once if any changed.
        let mut changed = false;
        for (i, value) in plan.codes().iter().zip(values) {
            let q = &mut self.q[usize::from(*i)];
            changed |= q.to_bits() != value.to_bits();
            *q = *value;
        }
        if changed {
            self.discard_evaluation()?;
        }
        Ok(())
    }

    fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), ModelFailure> {
        // The usual batch, the measured angles: written, and the evaluated tick undone once
        // if any changed (the same value again keeps it).
        let mut changed = false;
        for (r, value) in vrs.iter().zip(values) {
            match input_index(*r) {
                Some(i) => {
                    if self.q[i].to_bits() != value.to_bits() {
                        self.q[i] = *value;
                        changed = true;
                    }
                }
                None => {
                    if std::mem::take(&mut changed) {
                        self.discard_evaluation()?;
                    }
                    self.set_real(*r, *value)?;
                }
            }
        }
        if changed {
            self.discard_evaluation()?;
        }
        Ok(())
    }

    fn set_real(&mut self, r: u32, value: f64) -> Result<(), ModelFailure> {
        if let Some(i) = input_index(r) {
            // The same value again (a master that sets every input at every point) keeps
            // the tick evaluated with it.
            if self.q[i].to_bits() == value.to_bits() {
                return Ok(());
            }
            // A non-finite measurement is the controller's to handle: it faults at the tick.
            self.q[i] = value;
            return self.discard_evaluation();
        }
        self.params
            .set_real(r, value)
            .map_err(|e| fail(e.to_string()))?;
        self.running = None;
        Ok(())
    }

    fn get_integer(&mut self, r: u32) -> Result<i32, ModelFailure> {
        if let Some(value) = self.params.get_integer(r) {
            return Ok(value);
        }
        if r != vr::SEGMENT {
            return Err(ModelFailure::no_variable("Integer", r));
        }
        // Time only, like X_d: the pending tick's sample, else the last tick's.
        let segment = match self.pending()? {
            Some(tracker) => tracker.upcoming().segment,
            None => self.committed()?.sample().segment,
        };
        Ok(segment as i32 + 1)
    }

    fn set_integer(&mut self, r: u32, value: i32) -> Result<(), ModelFailure> {
        self.params
            .set_integer(r, value, ENUMERATIONS)
            .map_err(|e| fail(e.to_string()))?;
        self.running = None;
        Ok(())
    }

    fn get_boolean(&mut self, r: u32) -> Result<bool, ModelFailure> {
        match self.params.get_boolean(r) {
            Some(value) => Ok(value),
            None if r == vr::FAULT => self.faulted(),
            None => Err(ModelFailure::no_variable("Boolean", r)),
        }
    }

    fn set_boolean(&mut self, r: u32, value: bool) -> Result<(), ModelFailure> {
        self.params
            .set_boolean(r, value)
            .map_err(|e| fail(e.to_string()))?;
        self.running = None;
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
            .map_err(|e| fail(e.to_string()))?;
        self.running = None;
        Ok(())
    }

    fn exit_initialization(
        &mut self,
        e: &Experiment,
        log: &mut Log<'_>,
    ) -> Result<(), ModelFailure> {
        self.start_time = e.start_time;
        self.time = e.start_time;
        self.start(Some(log))
    }

    #[inline]
    fn do_step(&mut self, time: f64, step: f64, log: &mut Log<'_>) -> Result<(), ModelFailure> {
        self.time = time;
        // The usual case: the tick of this point was evaluated when tau was read, and
        // current() would find nothing to do.
        if !self.evaluated() {
            self.current()?;
        }
        let q = self.q;
        let start_time = self.start_time;
        let clock = self.clock(self.running.as_ref().ok_or_else(Self::not_ready)?);
        // Ticks k < end run inside the step (compared as f64: no rounding per step).
        let end = clock.cutoff(time + step);
        let first = self
            .running
            .as_ref()
            .map_or(0, |r| r.committed.tick_index());
        if exceeds_tick_bound(first, end) {
            return Err(too_many_ticks(time, step, &clock, first));
        }
        let running = self.running.as_mut().ok_or_else(Self::not_ready)?;
        let mut fault = None;
        if std::mem::take(&mut running.evaluated) {
            // The evaluated tick stands.
            fault = fault.or(Self::new_fault(running).map(|m| (time, m)));
        }
        // Ticks inside the step see the inputs held (zero-order hold).
        while (running.committed.tick_index() as f64) < end {
            let t = start_time + running.committed.time();
            let _ = running.committed.tick(&q);
            self.ticks_computed += 1;
            fault = fault.or(Self::new_fault(running).map(|m| (t, m)));
        }
        self.time = time + step;
        if let Some((t, message)) = fault {
            log.warning(&format!(
                "controller faulted at t = {t:?} s, torque set to zero: {message}"
            ));
        }
        Ok(())
    }

    fn write_state(&self, out: &mut StateWriter) {
        self.params.write(out);
        out.f64s(self.q.as_slice());
        out.f64(self.start_time);
        out.f64(self.time);
        match &self.running {
            None => out.bool(false),
            Some(r) => {
                out.bool(true);
                // Without the evaluated tick, which is recomputed from the saved q. It is
                // the tracker's last tick while `evaluated` (see `discard_evaluation`).
                let before = r.evaluated.then(|| r.committed.snapshot_before_last_tick());
                let state = before.flatten().unwrap_or_else(|| r.committed.snapshot());
                state.encode(out);
            }
        }
    }

    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), CodecError> {
        let p = Parameters::read(r)?;
        let mut q = [0.0; 4];
        r.f64s(&mut q, "q")?;
        self.params = p;
        self.q = Joints::from(q);
        self.start_time = r.f64("start time")?;
        self.time = r.f64("time")?;
        self.running = None;
        if r.bool("running flag")? {
            let snapshot = TrackerState::decode(r).map_err(|e| CodecError::Rejected {
                what: "controller state",
                reason: e.to_string(),
            })?;
            // Parameters and program are rebuilt as at initialization; the snapshot holds the
            // rest.
            let mut tracker = self.build(None).map_err(|e| CodecError::Rejected {
                what: "program or parameters (the controller cannot be rebuilt from them)",
                reason: failure_text(&e),
            })?;
            tracker
                .restore(&snapshot)
                .map_err(|e| CodecError::Rejected {
                    what: "controller snapshot",
                    reason: e.to_string(),
                })?;
            // A fault before the snapshot was reported when it happened.
            let fault_logged = matches!(tracker.status(), Status::Faulted(_));
            self.running = Some(Running::new(tracker, fault_logged));
        }
        Ok(())
    }
}
