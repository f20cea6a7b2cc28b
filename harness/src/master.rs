//! The fixed-step co-simulation master: it executes a [`Plan`]. Communication points on
//! the grid t_n = t_0 + n h (computed, never accumulated; a stop time off the grid is
//! reached by a last shorter step), Gauss-Seidel in the feedthrough order or Jacobi,
//! fmi2Discard and fmi2Terminated handled as the standard says.
//!
//! Gauss-Seidel, at each communication point t_n (t_0 included), for each component in
//! the order the declared direct feedthrough requires: get the outputs that depend on no
//! driven input, set the inputs that feed through (their sources, earlier in the order,
//! are already at t_n), get the outputs that depend on them; once every component is read,
//! set the remaining inputs; record; then `fmi2DoStep(t_n, h)` every component. A
//! controller whose torque is declared to depend on the measured angles thus computes the
//! torque at t_n from the angles at t_n (no computation delay).
//!
//! Jacobi: set every input from the outputs at t_n, step every component, get every
//! output at t_{n+1}: each connection is delayed by one step and no Get follows a Set.
//!
//! Either way the [`Instance`] rule holds: a Get after a Set before the next step only for
//! outputs whose declared dependencies include an input set since that step. Inputs from
//! an input file are set like connected ones, from their value at t_n.
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::binary::Binary;
use crate::exchange::{DirectReals, Exchange, Group, Values};
use crate::input::InputSignals;
use crate::instance::{Instance, InstanceState, StepOutcome};
use crate::model_description::{BaseType, Value};
use crate::options::{Algorithm, SimulationOptions};
use crate::plan::Plan;
use crate::proven::ProvenPoint;
use crate::result::{SimulationResult, StopReason};
use crate::system::{System, SystemComponent};
use crate::{Error, Result};

fn set_start_value(instance: &mut Instance, vr: u32, value: &Value) -> Result<()> {
    match value {
        Value::Real(v) => instance.set_real(&[vr], &[*v]),
        Value::Integer(v) | Value::Enumeration(v) => instance.set_integer(&[vr], &[*v]),
        Value::Boolean(v) => instance.set_boolean(&[vr], &[*v]),
        Value::String(v) => instance.set_string(&[vr], &[v.as_str()]),
    }
}

/// Loads, instantiates and sets up one component, sets its start values and enters
/// initialization mode.
fn instantiate(c: &SystemComponent, plan: &Plan, options: &SimulationOptions) -> Result<Instance> {
    let binary_path = c.fmu.binary_path();
    if !binary_path.is_file() {
        return Err(Error::MissingBinary {
            expected: binary_path,
            available: c.fmu.available_platforms(),
        });
    }
    let binary = Arc::new(Binary::load(&binary_path)?);
    let md = &c.fmu.model_description;
    let mut instance = Instance::instantiate(
        binary,
        &c.name,
        &md.guid,
        &c.fmu.resource_uri(),
        options.debug_logging,
        options.echo_log,
    )?;
    if let Some(level) = options.echo_level {
        instance.set_echo_level(level);
    }
    instance.setup_experiment(
        md.default_experiment.and_then(|d| d.tolerance),
        plan.grid.start_time,
        Some(plan.grid.stop_time),
    )?;
    for sv in &c.start_values {
        let v = &md.model_variables[sv.variable];
        set_start_value(&mut instance, v.value_reference, &sv.value).map_err(|e| {
            Error::InvalidValue {
                name: format!("{}.{}", c.name, v.name),
                value: sv.value.to_string(),
                expected: format!("a value the FMU accepts (from {}): {e}", sv.origin),
            }
        })?;
    }
    instance.use_model_structure(md);
    instance.enter_initialization_mode()?;
    Ok(instance)
}

/// Where a step stopped short: the component and what its step returned.
type ShortStep = Option<(usize, StepOutcome)>;

/// One exchange of a Gauss-Seidel communication point, as the loop runs it.
enum PointOp {
    /// One batched Real Get or Set straight between component `k` and its slots.
    Direct { k: usize, reals: DirectReals },
    /// Group `group` of component `k` through [`Exchange::run`] (any other transfers).
    General { k: usize, group: Group },
}

/// A run in progress: the instances, their exchanges and the slots.
struct Run<'a> {
    plan: &'a Plan,
    input: Option<&'a InputSignals>,
    instances: Vec<Instance>,
    exchanges: Vec<Exchange>,
    /// The Gauss-Seidel exchange at a communication point, the groups without transfers
    /// left out (see [`Exchange::run`]): all [`PointOp::General`] up to the exchange at
    /// t_0, then [`PointOp::Direct`] where a group allows it (see [`Run::direct_ops`]).
    gauss_seidel: Vec<PointOp>,
    /// [`Run::gauss_seidel`] with the Get-after-Set rule proved for it, when every
    /// operation is direct (see [`ProvenPoint`]).
    proven: Option<ProvenPoint>,
    values: Values,
    /// The recorded columns' slots, numbers and strings.
    number_slots: Vec<usize>,
    text_slots: Vec<usize>,
}

impl<'a> Run<'a> {
    /// Instantiates every component and initializes the system up to the exchange at t_0.
    fn start(
        system: &System,
        plan: &'a Plan,
        options: &SimulationOptions,
        input: Option<&'a InputSignals>,
    ) -> Result<Self> {
        let instances = system
            .components
            .iter()
            .map(|c| instantiate(c, plan, options))
            .collect::<Result<Vec<_>>>()?;
        let slots_of = |strings: bool| {
            let columns = plan.columns.iter();
            let chosen = columns.filter(|c| (c.base_type == BaseType::String) == strings);
            chosen.map(|c| c.slot).collect()
        };
        let exchanges = plan.components.iter().zip(&instances);
        let mut run = Run {
            plan,
            input,
            exchanges: exchanges.map(|(c, i)| Exchange::new(c, i)).collect(),
            gauss_seidel: Vec::new(),
            proven: None,
            instances,
            values: Values::new(plan.slots, &plan.initial),
            number_slots: slots_of(false),
            text_slots: slots_of(true),
        };
        run.gauss_seidel = run.gauss_seidel_order();
        run.apply_inputs(plan.grid.start_time);
        // Initialization in the feedthrough order: Set inputs -> Exit -> Get outputs.
        for &k in &plan.order {
            run.exchanges[k].set_all(&mut run.instances[k], &run.values)?;
            run.instances[k].exit_initialization_mode()?;
            run.exchanges[k].get_all(&mut run.instances[k], &mut run.values)?;
        }
        // Gauss-Seidel exchanges at every communication point, t_0 included (components
        // later in the order have only now produced the outputs at t_0 that earlier ones
        // need).
        if plan.algorithm == Algorithm::GaussSeidel {
            run.gauss_seidel_point()?;
            run.direct_ops();
            run.proven = run.prove_point();
        }
        Ok(run)
    }

    /// The input file's values at t into their slots.
    fn apply_inputs(&mut self, t: f64) {
        if let Some(signals) = self.input {
            for e in &self.plan.external {
                self.values.numbers[e.slot] = signals.sample(e.column, t, e.sampling);
                self.values.known[e.slot] = true;
            }
        }
    }

    /// The operations of [`Run::gauss_seidel`], all general.
    fn gauss_seidel_order(&self) -> Vec<PointOp> {
        let order = &self.plan.order;
        let read = [Group::FreeOutputs, Group::FedInputs, Group::FedOutputs];
        let reads = order.iter().flat_map(|&k| read.map(|g| (k, g)));
        let others = order.iter().map(|&k| (k, Group::OtherInputs));
        let all = reads.chain(others);
        all.filter(|&(k, g)| !self.exchanges[k].is_empty(g))
            .map(|(k, group)| PointOp::General { k, group })
            .collect()
    }

    /// Turns the general operations that are one direct Real transfer (now that the
    /// exchange at t_0 has read every output and known every source) into direct ones.
    fn direct_ops(&mut self) {
        for op in self.gauss_seidel.iter_mut() {
            if let PointOp::General { k, group } = *op {
                if let Some(reals) = self.exchanges[k].direct_reals(group) {
                    *op = PointOp::Direct { k, reals };
                }
            }
        }
    }

    /// [`Run::gauss_seidel`] proved once, if it can be (see [`ProvenPoint::prove`]).
    fn prove_point(&self) -> Option<ProvenPoint> {
        let ops = self.gauss_seidel.iter().map(|op| match op {
            PointOp::Direct { k, reals } => (*k, Some(reals)),
            PointOp::General { k, .. } => (*k, None),
        });
        ProvenPoint::prove(ops, &self.instances, self.values.numbers.len())
    }

    fn gauss_seidel_point(&mut self) -> Result<()> {
        if let Some(proven) = &self.proven {
            if proven.run(&mut self.instances, &mut self.values.numbers)? {
                return Ok(());
            }
        }
        for op in &self.gauss_seidel {
            match op {
                PointOp::Direct { k, reals } => {
                    let instance = &mut self.instances[*k];
                    let slots = &mut self.values.numbers[reals.slots.clone()];
                    if reals.get {
                        instance.get_real_prepared(&reals.refs, slots)?;
                    } else {
                        instance.set_real_prepared(&reals.refs, slots)?;
                    }
                }
                PointOp::General { k, group } => {
                    self.exchanges[*k].run(*group, &mut self.instances[*k], &mut self.values)?;
                }
            }
        }
        Ok(())
    }

    fn do_steps(&mut self, t: f64, h: f64) -> Result<ShortStep> {
        for &k in &self.plan.order {
            let outcome = self.instances[k].do_step(t, h)?;
            if outcome != StepOutcome::Completed {
                return Ok(Some((k, outcome)));
            }
        }
        Ok(None)
    }

    /// Communication step n, from t_n = `t` to t_{n+1} = `next` (both from
    /// [`crate::options::Grid::time`]), and the exchanges at t_{n+1}.
    fn step(&mut self, t: f64, next: f64) -> Result<ShortStep> {
        match self.plan.algorithm {
            Algorithm::GaussSeidel => {
                // The inputs at t_n were set at the exchange of t_n.
                if let Some(short) = self.do_steps(t, next - t)? {
                    return Ok(Some(short));
                }
                self.apply_inputs(next);
                self.gauss_seidel_point()?;
            }
            Algorithm::Jacobi => {
                for &k in &self.plan.order {
                    self.exchanges[k].set_all(&mut self.instances[k], &self.values)?;
                }
                if let Some(short) = self.do_steps(t, next - t)? {
                    return Ok(Some(short));
                }
                for &k in &self.plan.order {
                    self.exchanges[k].get_all(&mut self.instances[k], &mut self.values)?;
                }
                self.apply_inputs(next);
            }
        }
        Ok(None)
    }

    fn record(&self, result: &mut SimulationResult, t: f64) {
        let numbers = &self.values.numbers;
        result.push_row(t, &self.number_slots, numbers);
        if !self.text_slots.is_empty() {
            let texts = self
                .text_slots
                .iter()
                .map(|&s| self.values.texts[s].clone());
            result.push_texts(texts);
        }
    }

    /// The stop reason of a short step at communication point t; a lone FMU that ended
    /// the simulation past t has its last point read and recorded (issue 12, item 11).
    fn short_step(
        &mut self,
        system: &System,
        result: &mut SimulationResult,
        (k, outcome): (usize, StepOutcome),
        t: f64,
    ) -> StopReason {
        let StepOutcome::Discarded {
            last_successful_time,
            terminated,
        } = outcome
        else {
            return StopReason::StopTime;
        };
        let component = system.components[k].name.clone();
        if !terminated {
            return StopReason::Discarded {
                component,
                time: t,
                last_successful_time,
            };
        }
        let time = last_successful_time.unwrap_or(t);
        if time > t && self.instances.len() == 1 {
            match self.exchanges[0].get_all(&mut self.instances[0], &mut self.values) {
                Ok(()) => self.record(result, time),
                Err(e) => return StopReason::Error(e),
            }
        }
        StopReason::Terminated { component, time }
    }

    /// Terminates what can be terminated; an error there is the stop reason if the run
    /// had none. Messages and counts go into the result.
    fn finish(mut self, result: &mut SimulationResult, mut stop: StopReason) -> StopReason {
        for instance in self.instances.iter_mut() {
            if matches!(
                instance.state(),
                InstanceState::StepComplete | InstanceState::StepFailed
            ) {
                if let Err(e) = instance.terminate() {
                    if matches!(stop, StopReason::StopTime) {
                        stop = StopReason::Error(e);
                    }
                }
            }
        }
        for instance in &self.instances {
            result.warnings += instance.warning_count();
            result.errors += instance.error_count();
            let (messages, left_off) = instance.notable_messages();
            let name = instance.name();
            let lines = messages
                .iter()
                .map(|m| format!("[{name}] {} {}: {}", m.status, m.category, m.message));
            result.messages.extend(lines);
            result.messages_left_off += left_off;
        }
        // Each instance is freed on Drop.
        drop(self.instances);
        stop
    }
}

fn progress_bar(steps: u64, wanted: bool) -> Option<indicatif::ProgressBar> {
    (wanted && steps >= 1000).then(|| {
        let bar = indicatif::ProgressBar::new(steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps  {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    })
}

/// Runs a system on a fixed grid and returns what was recorded. An FMU error during the
/// run ends it with [`StopReason::Error`] and keeps the rows recorded so far; errors before
/// the first step (planning, loading, instantiation, initialization) are returned as `Err`.
pub fn simulate(system: &System, options: &SimulationOptions) -> Result<SimulationResult> {
    let input = match &options.input_file {
        Some(path) => Some(InputSignals::read(path)?),
        None => None,
    };
    let plan = Plan::new(system, options, input.as_ref())?;
    let wall = Instant::now();
    let mut run = Run::start(system, &plan, options, input.as_ref())?;
    let mut result = SimulationResult::new(&plan.columns, plan.grid);
    run.record(&mut result, plan.grid.start_time);
    let progress = progress_bar(plan.grid.steps, options.progress);
    let tick = (plan.grid.steps / 200).max(1);
    let mut stop = StopReason::StopTime;
    let mut completed = 0u64;
    // t_n carried from one step to the next: each is computed once, as Grid::time does.
    let mut t = plan.grid.time(0);
    for n in 0..plan.grid.steps {
        let next = plan.grid.time(n + 1);
        match run.step(t, next) {
            Ok(None) => {}
            Ok(Some(short)) => {
                stop = run.short_step(system, &mut result, short, t);
                break;
            }
            Err(e) => {
                stop = StopReason::Error(e);
                break;
            }
        }
        completed = n + 1;
        t = next;
        run.record(&mut result, t);
        if let Some(bar) = &progress {
            if completed % tick == 0 {
                bar.set_position(completed);
            }
        }
    }
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    result.stop = run.finish(&mut result, stop);
    result.steps = completed;
    result.wall_time = wall.elapsed().max(Duration::from_nanos(1));
    Ok(result)
}
