//! The fixed-step co-simulation master: communication points on the grid
//! t_n = t_0 + n h (computed, never accumulated), Gauss-Seidel in the feedthrough order or
//! Jacobi, fmi2Discard and fmi2Terminated handled as the standard says.
//!
//! Gauss-Seidel, at each communication point t_n (t_0 included), for each component in
//! the order the declared direct feedthrough requires: get the outputs that depend on no
//! connected input, set the inputs that feed through (their sources, earlier in the order,
//! are already at t_n), get the outputs that depend on them; once every component is read,
//! set the remaining inputs; record; then `fmi2DoStep(t_n, h)` every component. A
//! controller whose torque is declared to depend on the measured angles thus computes the
//! torque at t_n from the angles at t_n (no computation delay).
//!
//! Jacobi: set every input from the outputs at t_n, step every component, get every
//! output at t_{n+1}: each connection is delayed by one step and no Get follows a Set.
//!
//! Either way the [`Instance`] rule holds: a Get after a Set before the next step only for
//! outputs whose declared dependencies include an input set since that step.
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::binary::Binary;
use crate::instance::{Instance, StepOutcome};
use crate::model_description::{BaseType, Causality, Value};
use crate::order::gauss_seidel_order;
use crate::result::{SimulationResult, StopReason};
use crate::system::{System, VariableRef};
use crate::{Error, Result};

/// How components are stepped within one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// At each communication point, components are exchanged one after the other in the
    /// feedthrough order, so an input that feeds through gets its source's output at the
    /// same point (see the module documentation).
    #[default]
    GaussSeidel,
    /// All from the outputs at t_n.
    Jacobi,
}

/// What to run and record.
#[derive(Debug, Clone, Default)]
pub struct SimulationOptions {
    /// Start time [s]; default: the system's, else 0.
    pub start_time: Option<f64>,
    /// Stop time [s]; default: the system's, else start + 1.
    pub stop_time: Option<f64>,
    /// Communication step h [s]; default: the system's, else (stop - start) / 500.
    pub step_size: Option<f64>,
    /// Gauss-Seidel (default) or Jacobi.
    pub algorithm: Algorithm,
    /// Qualified names of the variables to record; default: every output.
    pub outputs: Option<Vec<String>>,
    /// Call `fmi2SetDebugLogging`-style logging on at instantiation.
    pub debug_logging: bool,
    /// Print every message the FMUs log to standard error.
    pub echo_log: bool,
    /// Show a progress bar on standard error.
    pub progress: bool,
}

/// The resolved grid of an experiment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// t_0 [s].
    pub start_time: f64,
    /// The stop time [s].
    pub stop_time: f64,
    /// h [s].
    pub step_size: f64,
    /// N: the last communication point is t_0 + N h.
    pub steps: u64,
}

impl Grid {
    /// The grid for these options on this system.
    pub fn new(system: &System, options: &SimulationOptions) -> Result<Self> {
        let start_time = options
            .start_time
            .or(system.default_start_time)
            .unwrap_or(0.0);
        let stop_time = options
            .stop_time
            .or(system.default_stop_time)
            .unwrap_or(start_time + 1.0);
        let step_size = options
            .step_size
            .or(system.default_step_size)
            .unwrap_or((stop_time - start_time) / 500.0);
        if !start_time.is_finite() || !stop_time.is_finite() || stop_time < start_time {
            return Err(Error::InvalidExperiment {
                message: format!(
                    "the stop time {stop_time} must be finite and not before the start time \
                     {start_time}"
                ),
            });
        }
        if !(step_size.is_finite() && step_size > 0.0) {
            return Err(Error::InvalidExperiment {
                message: format!("the step size must be positive but was {step_size}"),
            });
        }
        let ratio = (stop_time - start_time) / step_size;
        // A stop time on the grid up to rounding ends there; otherwise one more step.
        let steps = (ratio - 1e-9 * ratio.max(1.0)).ceil().max(0.0);
        if steps > 1e12 {
            return Err(Error::InvalidExperiment {
                message: format!("{steps} steps is more than the harness will run"),
            });
        }
        Ok(Grid {
            start_time,
            stop_time,
            step_size,
            steps: steps as u64,
        })
    }

    /// t_n = t_0 + n h.
    pub fn time(&self, n: u64) -> f64 {
        self.start_time + n as f64 * self.step_size
    }
}

/// A connected input's source: store slot, factor, offset (the unit conversion, applied to
/// Reals only).
type Source = (usize, f64, f64);

/// A base type as the master moves it: through the f64 value store, with the instance's
/// batched Get and Set of that type.
trait Exchanged: Copy + Default {
    fn to_store(self) -> f64;
    fn from_store(value: f64, factor: f64, offset: f64) -> Self;
    fn get(instance: &mut Instance, refs: &[u32], values: &mut [Self]) -> Result<()>;
    fn set(instance: &mut Instance, refs: &[u32], values: &[Self]) -> Result<()>;
}

impl Exchanged for f64 {
    fn to_store(self) -> f64 {
        self
    }
    fn from_store(value: f64, factor: f64, offset: f64) -> Self {
        factor * value + offset
    }
    fn get(instance: &mut Instance, refs: &[u32], values: &mut [Self]) -> Result<()> {
        instance.get_real(refs, values)
    }
    fn set(instance: &mut Instance, refs: &[u32], values: &[Self]) -> Result<()> {
        instance.set_real(refs, values)
    }
}

impl Exchanged for i32 {
    fn to_store(self) -> f64 {
        f64::from(self)
    }
    fn from_store(value: f64, _: f64, _: f64) -> Self {
        value as i32
    }
    fn get(instance: &mut Instance, refs: &[u32], values: &mut [Self]) -> Result<()> {
        instance.get_integer(refs, values)
    }
    fn set(instance: &mut Instance, refs: &[u32], values: &[Self]) -> Result<()> {
        instance.set_integer(refs, values)
    }
}

impl Exchanged for bool {
    fn to_store(self) -> f64 {
        if self {
            1.0
        } else {
            0.0
        }
    }
    fn from_store(value: f64, _: f64, _: f64) -> Self {
        value != 0.0
    }
    fn get(instance: &mut Instance, refs: &[u32], values: &mut [Self]) -> Result<()> {
        instance.get_boolean(refs, values)
    }
    fn set(instance: &mut Instance, refs: &[u32], values: &[Self]) -> Result<()> {
        instance.set_boolean(refs, values)
    }
}

/// One batched transfer of one base type: value references, what each is read into or
/// written from (`L`: a store slot for reads, a [`Source`] for writes), and a buffer
/// (preallocated, reused every step).
struct Batch<T, L> {
    refs: Vec<u32>,
    links: Vec<L>,
    buf: Vec<T>,
}

impl<T, L> Default for Batch<T, L> {
    fn default() -> Self {
        Batch {
            refs: Vec::new(),
            links: Vec::new(),
            buf: Vec::new(),
        }
    }
}

impl<T: Exchanged, L> Batch<T, L> {
    fn push(&mut self, vr: u32, link: L) {
        self.refs.push(vr);
        self.links.push(link);
        self.buf.push(T::default());
    }
}

impl<T: Exchanged> Batch<T, usize> {
    /// Reads the outputs into their store slots.
    fn get(
        &mut self,
        instance: &mut Instance,
        store: &mut [f64],
        known: &mut [bool],
    ) -> Result<()> {
        if self.refs.is_empty() {
            return Ok(());
        }
        T::get(instance, &self.refs, &mut self.buf)?;
        for (s, v) in self.links.iter().zip(&self.buf) {
            store[*s] = v.to_store();
            known[*s] = true;
        }
        Ok(())
    }
}

impl<T: Exchanged> Batch<T, Source> {
    /// Sets the inputs whose sources are known (all of them after the first exchange); an
    /// input whose source is not yet known keeps its own start value.
    fn set(&mut self, instance: &mut Instance, store: &[f64], known: &[bool]) -> Result<()> {
        if self.refs.is_empty() {
            return Ok(());
        }
        for (b, (s, factor, offset)) in self.buf.iter_mut().zip(&self.links) {
            *b = T::from_store(store[*s], *factor, *offset);
        }
        if self.links.iter().all(|x| known[x.0]) {
            return T::set(instance, &self.refs, &self.buf);
        }
        for ((r, x), b) in self.refs.iter().zip(&self.links).zip(&self.buf) {
            if known[x.0] {
                T::set(instance, &[*r], &[*b])?;
            }
        }
        Ok(())
    }
}

/// Batched reads of one instance's outputs into the value store, per base type.
#[derive(Default)]
struct Gets {
    real: Batch<f64, usize>,
    integer: Batch<i32, usize>,
    boolean: Batch<bool, usize>,
}

impl Gets {
    fn push(&mut self, base_type: BaseType, vr: u32, slot: usize) {
        match base_type {
            BaseType::Real => self.real.push(vr, slot),
            BaseType::Integer | BaseType::Enumeration => self.integer.push(vr, slot),
            BaseType::Boolean => self.boolean.push(vr, slot),
            BaseType::String => {}
        }
    }

    fn run(
        &mut self,
        instance: &mut Instance,
        store: &mut [f64],
        known: &mut [bool],
    ) -> Result<()> {
        self.real.get(instance, store, known)?;
        self.integer.get(instance, store, known)?;
        self.boolean.get(instance, store, known)
    }
}

/// Batched writes of one instance's connected inputs from the value store, per base type.
#[derive(Default)]
struct Sets {
    real: Batch<f64, Source>,
    integer: Batch<i32, Source>,
    boolean: Batch<bool, Source>,
}

impl Sets {
    fn push(&mut self, base_type: BaseType, vr: u32, source: Source) {
        match base_type {
            BaseType::Real => self.real.push(vr, source),
            BaseType::Integer | BaseType::Enumeration => self.integer.push(vr, source),
            BaseType::Boolean => self.boolean.push(vr, source),
            BaseType::String => {}
        }
    }

    fn run(&mut self, instance: &mut Instance, store: &[f64], known: &[bool]) -> Result<()> {
        self.real.set(instance, store, known)?;
        self.integer.set(instance, store, known)?;
        self.boolean.set(instance, store, known)
    }
}

/// The transfers between one instance and the value store, split by direct feedthrough:
/// `fed_inputs` are the connected inputs that some output of the same FMU depends on
/// (declared dependencies), `fed_outputs` the read outputs that depend on one of them.
#[derive(Default)]
struct Exchange {
    free_outputs: Gets,
    fed_outputs: Gets,
    fed_inputs: Sets,
    other_inputs: Sets,
}

impl Exchange {
    /// Every read output (no Set since the last step).
    fn get_all(
        &mut self,
        instance: &mut Instance,
        store: &mut [f64],
        known: &mut [bool],
    ) -> Result<()> {
        self.free_outputs.run(instance, store, known)?;
        self.fed_outputs.run(instance, store, known)
    }

    /// Every connected input.
    fn set_all(&mut self, instance: &mut Instance, store: &[f64], known: &[bool]) -> Result<()> {
        self.fed_inputs.run(instance, store, known)?;
        self.other_inputs.run(instance, store, known)
    }

    /// Gauss-Seidel at a communication point: the outputs that depend on no connected
    /// input, then the feedthrough inputs (their sources were exchanged earlier in the
    /// order), then the outputs that depend on them. The other inputs are set once every
    /// component has been read ([`Exchange::set_other`]).
    fn gauss_seidel(
        &mut self,
        instance: &mut Instance,
        store: &mut [f64],
        known: &mut [bool],
    ) -> Result<()> {
        self.free_outputs.run(instance, store, known)?;
        self.fed_inputs.run(instance, store, known)?;
        self.fed_outputs.run(instance, store, known)
    }

    /// The inputs that feed through to no output, from the outputs at the current point.
    fn set_other(&mut self, instance: &mut Instance, store: &[f64], known: &[bool]) -> Result<()> {
        self.other_inputs.run(instance, store, known)
    }
}

fn set_start_value(instance: &mut Instance, vr: u32, value: &Value) -> Result<()> {
    match value {
        Value::Real(v) => instance.set_real(&[vr], &[*v]),
        Value::Integer(v) | Value::Enumeration(v) => instance.set_integer(&[vr], &[*v]),
        Value::Boolean(v) => instance.set_boolean(&[vr], &[*v]),
        Value::String(v) => instance.set_string(&[vr], &[v.as_str()]),
    }
}

/// Runs a system on a fixed grid and returns what was recorded. An FMU error during the
/// run ends it with [`StopReason::Error`] and keeps the rows recorded so far; errors before
/// the first step (loading, instantiation, initialization) are returned as `Err`.
pub fn simulate(system: &System, options: &SimulationOptions) -> Result<SimulationResult> {
    let grid = Grid::new(system, options)?;
    let order: Vec<usize> = match options.algorithm {
        Algorithm::GaussSeidel => gauss_seidel_order(system)?,
        Algorithm::Jacobi => {
            // Jacobi delays every connection by a step, but a loop through direct
            // feedthrough is still reported rather than broken silently.
            if let Some(cycle) = crate::order::find_algebraic_loop(system) {
                return Err(Error::AlgebraicLoop { cycle });
            }
            gauss_seidel_order(system)?
        }
    };

    // What to record.
    let recorded: Vec<VariableRef> = match &options.outputs {
        None => system.outputs(),
        Some(names) => names
            .iter()
            .map(|n| {
                let r = system.lookup(n).ok_or_else(|| Error::UnknownVariable {
                    context: "output".to_string(),
                    name: n.clone(),
                })?;
                if system.variable(r).base_type() == BaseType::String {
                    return Err(Error::InvalidValue {
                        name: n.clone(),
                        value: "String".to_string(),
                        expected: "a Real, Integer, Boolean or Enumeration variable to record"
                            .to_string(),
                    });
                }
                Ok(r)
            })
            .collect::<Result<_>>()?,
    };

    // One slot per variable that is read: connection sources and recorded variables.
    let mut slot_of: HashMap<VariableRef, usize> = HashMap::new();
    for r in system
        .connections
        .iter()
        .map(|c| c.from)
        .chain(recorded.iter().copied())
    {
        let next = slot_of.len();
        slot_of.entry(r).or_insert(next);
    }
    let mut store = vec![0.0f64; slot_of.len()];
    let mut known = vec![false; slot_of.len()];
    // Per component: the connected inputs, and which of them feed through to an output.
    let mut connected_inputs: Vec<Vec<usize>> = vec![Vec::new(); system.components.len()];
    for c in &system.connections {
        connected_inputs[c.to.component].push(c.to.variable);
    }
    let feedthrough: Vec<Vec<usize>> = system
        .components
        .iter()
        .zip(&connected_inputs)
        .map(|(c, inputs)| {
            let md = &c.fmu.model_description;
            let mut fed: Vec<usize> = md
                .model_variables
                .iter()
                .enumerate()
                .filter(|(_, v)| v.causality == Causality::Output)
                .flat_map(|(position, _)| md.output_input_dependencies(position))
                .filter(|i| inputs.contains(i))
                .collect();
            fed.sort_unstable();
            fed.dedup();
            fed
        })
        .collect();
    let mut exchanges: Vec<Exchange> = (0..system.components.len())
        .map(|_| Exchange::default())
        .collect();
    let mut reads: Vec<(VariableRef, usize)> = slot_of.iter().map(|(r, s)| (*r, *s)).collect();
    reads.sort();
    for (r, s) in reads {
        let v = system.variable(r);
        let md = &system.components[r.component].fmu.model_description;
        let fed = md
            .output_input_dependencies(r.variable)
            .iter()
            .any(|i| feedthrough[r.component].contains(i));
        let e = &mut exchanges[r.component];
        let gets = if fed {
            &mut e.fed_outputs
        } else {
            &mut e.free_outputs
        };
        gets.push(v.base_type(), v.value_reference, s);
    }
    for c in &system.connections {
        let v = system.variable(c.to);
        let s = slot_of[&c.from];
        let e = &mut exchanges[c.to.component];
        let sets = if feedthrough[c.to.component].contains(&c.to.variable) {
            &mut e.fed_inputs
        } else {
            &mut e.other_inputs
        };
        sets.push(v.base_type(), v.value_reference, (s, c.factor, c.offset));
        // Until the source is read, the source's start value (if it has one) stands in.
        if let Some(start) = &system.variable(c.from).start {
            if !known[s] {
                store[s] = match start {
                    Value::Real(x) => *x,
                    Value::Integer(x) | Value::Enumeration(x) => f64::from(*x),
                    Value::Boolean(x) => f64::from(u8::from(*x)),
                    Value::String(_) => 0.0,
                };
                known[s] = true;
            }
        }
    }
    let record_slots: Vec<usize> = recorded.iter().map(|r| slot_of[r]).collect();

    let wall = Instant::now();
    // Load, instantiate, set start values, enter initialization.
    let mut instances: Vec<Instance> = Vec::with_capacity(system.components.len());
    for c in &system.components {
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
        instance.setup_experiment(
            md.default_experiment.and_then(|d| d.tolerance),
            grid.start_time,
            Some(grid.stop_time),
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
        instances.push(instance);
    }
    // Initialization in the feedthrough order: Set inputs -> Exit -> Get outputs.
    for &k in &order {
        exchanges[k].set_all(&mut instances[k], &store, &known)?;
        instances[k].exit_initialization_mode()?;
        exchanges[k].get_all(&mut instances[k], &mut store, &mut known)?;
    }
    // Gauss-Seidel exchanges at every communication point, t_0 included (the components
    // later in the order have only now produced the outputs at t_0 that earlier ones need).
    let gauss_seidel_point = |instances: &mut [Instance],
                              exchanges: &mut [Exchange],
                              store: &mut [f64],
                              known: &mut [bool]|
     -> Result<()> {
        for &k in &order {
            exchanges[k].gauss_seidel(&mut instances[k], store, known)?;
        }
        for &k in &order {
            exchanges[k].set_other(&mut instances[k], store, known)?;
        }
        Ok(())
    };
    if options.algorithm == Algorithm::GaussSeidel {
        gauss_seidel_point(&mut instances, &mut exchanges, &mut store, &mut known)?;
    }

    let mut result = SimulationResult::new(
        recorded.iter().map(|r| system.qualified_name(*r)).collect(),
        recorded
            .iter()
            .map(|r| system.variable(*r).base_type())
            .collect(),
        grid,
    );
    result.push_row(grid.start_time, record_slots.iter().map(|&s| store[s]));

    let progress = (options.progress && grid.steps >= 1000).then(|| {
        let bar = indicatif::ProgressBar::new(grid.steps);
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} steps  {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        bar
    });
    let tick = (grid.steps / 200).max(1);

    let mut stop = StopReason::StopTime;
    let mut completed = 0u64;
    'steps: for n in 0..grid.steps {
        let t = grid.time(n);
        let h = grid.time(n + 1) - t;
        let outcome = (|| -> Result<Option<(usize, StepOutcome)>> {
            match options.algorithm {
                Algorithm::GaussSeidel => {
                    // The inputs at t_n were set at the exchange of t_n.
                    for &k in &order {
                        let o = instances[k].do_step(t, h)?;
                        if o != StepOutcome::Completed {
                            return Ok(Some((k, o)));
                        }
                    }
                    gauss_seidel_point(&mut instances, &mut exchanges, &mut store, &mut known)?;
                }
                Algorithm::Jacobi => {
                    for &k in &order {
                        exchanges[k].set_all(&mut instances[k], &store, &known)?;
                    }
                    for &k in &order {
                        let o = instances[k].do_step(t, h)?;
                        if o != StepOutcome::Completed {
                            return Ok(Some((k, o)));
                        }
                    }
                    for &k in &order {
                        exchanges[k].get_all(&mut instances[k], &mut store, &mut known)?;
                    }
                }
            }
            Ok(None)
        })();
        match outcome {
            Ok(None) => {}
            Ok(Some((
                k,
                StepOutcome::Discarded {
                    last_successful_time,
                    terminated,
                },
            ))) => {
                let component = system.components[k].name.clone();
                stop = if terminated {
                    StopReason::Terminated {
                        component,
                        time: last_successful_time.unwrap_or(t),
                    }
                } else {
                    StopReason::Discarded {
                        component,
                        time: t,
                        last_successful_time,
                    }
                };
                break 'steps;
            }
            Ok(Some((_, StepOutcome::Completed))) => {}
            Err(e) => {
                stop = StopReason::Error(e);
                break 'steps;
            }
        }
        completed = n + 1;
        result.push_row(grid.time(n + 1), record_slots.iter().map(|&s| store[s]));
        if let Some(bar) = &progress {
            if completed % tick == 0 {
                bar.set_position(completed);
            }
        }
    }
    if let Some(bar) = progress {
        bar.finish_and_clear();
    }
    // Terminate what can be terminated; free in reverse order (Drop).
    for instance in instances.iter_mut() {
        if matches!(
            instance.state(),
            crate::InstanceState::StepComplete | crate::InstanceState::StepFailed
        ) {
            if let Err(e) = instance.terminate() {
                if matches!(stop, StopReason::StopTime) {
                    stop = StopReason::Error(e);
                }
            }
        }
    }
    result.warnings = instances.iter().map(Instance::warning_count).sum();
    drop(instances);
    result.steps = completed;
    result.wall_time = wall.elapsed().max(Duration::from_nanos(1));
    result.stop = stop;
    Ok(result)
}
