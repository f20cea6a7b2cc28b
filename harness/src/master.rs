//! The fixed-step co-simulation master: communication points on the grid
//! t_n = t_0 + n h (computed, never accumulated), Gauss-Seidel in the feedthrough order or
//! Jacobi, fmi2Discard and fmi2Terminated handled as the standard says, and per instance
//! the sequence Set inputs -> DoStep -> Get outputs, so never a Get after a Set before the
//! next step.
use std::collections::HashMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::binary::Binary;
use crate::instance::{Instance, StepOutcome};
use crate::model_description::{BaseType, Value};
use crate::order::gauss_seidel_order;
use crate::result::{SimulationResult, StopReason};
use crate::system::{System, VariableRef};
use crate::{Error, Result};

/// How components are stepped within one communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Algorithm {
    /// One after the other in the feedthrough order; later components see the outputs
    /// of earlier ones at t_{n+1}.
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

/// A connected Real input's source: store slot, factor, offset (unit conversion).
type RealSource = (usize, f64, f64);

/// Batched transfers between one instance and the value store.
#[derive(Default)]
struct Exchange {
    get_real: (Vec<u32>, Vec<usize>, Vec<f64>),
    get_integer: (Vec<u32>, Vec<usize>, Vec<i32>),
    get_boolean: (Vec<u32>, Vec<usize>, Vec<bool>),
    /// (value reference, source slot, factor, offset).
    set_real: (Vec<u32>, Vec<RealSource>, Vec<f64>),
    set_integer: (Vec<u32>, Vec<usize>, Vec<i32>),
    set_boolean: (Vec<u32>, Vec<usize>, Vec<bool>),
}

impl Exchange {
    fn get(
        &mut self,
        instance: &mut Instance,
        store: &mut [f64],
        known: &mut [bool],
    ) -> Result<()> {
        let (refs, slots, buf) = &mut self.get_real;
        instance.get_real(refs, buf)?;
        for (s, v) in slots.iter().zip(buf.iter()) {
            store[*s] = *v;
            known[*s] = true;
        }
        let (refs, slots, buf) = &mut self.get_integer;
        instance.get_integer(refs, buf)?;
        for (s, v) in slots.iter().zip(buf.iter()) {
            store[*s] = f64::from(*v);
            known[*s] = true;
        }
        let (refs, slots, buf) = &mut self.get_boolean;
        instance.get_boolean(refs, buf)?;
        for (s, v) in slots.iter().zip(buf.iter()) {
            store[*s] = if *v { 1.0 } else { 0.0 };
            known[*s] = true;
        }
        Ok(())
    }

    /// Sets the connected inputs whose sources are known (all of them after the first
    /// exchange); an input whose source is not yet known keeps its own start value.
    fn set(&mut self, instance: &mut Instance, store: &[f64], known: &[bool]) -> Result<()> {
        let (refs, sources, buf) = &mut self.set_real;
        for (b, (s, factor, offset)) in buf.iter_mut().zip(sources.iter()) {
            *b = factor * store[*s] + offset;
        }
        if sources.iter().all(|x| known[x.0]) {
            instance.set_real(refs, buf)?;
        } else {
            for ((r, x), b) in refs.iter().zip(sources.iter()).zip(buf.iter()) {
                if known[x.0] {
                    instance.set_real(&[*r], &[*b])?;
                }
            }
        }
        let (refs, sources, buf) = &mut self.set_integer;
        for (b, s) in buf.iter_mut().zip(sources.iter()) {
            *b = store[*s] as i32;
        }
        if sources.iter().all(|s| known[*s]) {
            instance.set_integer(refs, buf)?;
        } else {
            for ((r, s), b) in refs.iter().zip(sources.iter()).zip(buf.iter()) {
                if known[*s] {
                    instance.set_integer(&[*r], &[*b])?;
                }
            }
        }
        let (refs, sources, buf) = &mut self.set_boolean;
        for (b, s) in buf.iter_mut().zip(sources.iter()) {
            *b = store[*s] != 0.0;
        }
        if sources.iter().all(|s| known[*s]) {
            instance.set_boolean(refs, buf)?;
        } else {
            for ((r, s), b) in refs.iter().zip(sources.iter()).zip(buf.iter()) {
                if known[*s] {
                    instance.set_boolean(&[*r], &[*b])?;
                }
            }
        }
        Ok(())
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
    let mut exchanges: Vec<Exchange> = (0..system.components.len())
        .map(|_| Exchange::default())
        .collect();
    let mut reads: Vec<(VariableRef, usize)> = slot_of.iter().map(|(r, s)| (*r, *s)).collect();
    reads.sort();
    for (r, s) in reads {
        let v = system.variable(r);
        let e = &mut exchanges[r.component];
        match v.base_type() {
            BaseType::Real => {
                e.get_real.0.push(v.value_reference);
                e.get_real.1.push(s);
                e.get_real.2.push(0.0);
            }
            BaseType::Integer | BaseType::Enumeration => {
                e.get_integer.0.push(v.value_reference);
                e.get_integer.1.push(s);
                e.get_integer.2.push(0);
            }
            BaseType::Boolean => {
                e.get_boolean.0.push(v.value_reference);
                e.get_boolean.1.push(s);
                e.get_boolean.2.push(false);
            }
            BaseType::String => {}
        }
    }
    for c in &system.connections {
        let v = system.variable(c.to);
        let s = slot_of[&c.from];
        let e = &mut exchanges[c.to.component];
        match v.base_type() {
            BaseType::Real => {
                e.set_real.0.push(v.value_reference);
                e.set_real.1.push((s, c.factor, c.offset));
                e.set_real.2.push(0.0);
            }
            BaseType::Integer | BaseType::Enumeration => {
                e.set_integer.0.push(v.value_reference);
                e.set_integer.1.push(s);
                e.set_integer.2.push(0);
            }
            BaseType::Boolean => {
                e.set_boolean.0.push(v.value_reference);
                e.set_boolean.1.push(s);
                e.set_boolean.2.push(false);
            }
            BaseType::String => {}
        }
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
        instance.enter_initialization_mode()?;
        instances.push(instance);
    }
    // Initialization in the feedthrough order: Set inputs -> Exit -> Get outputs.
    for &k in &order {
        exchanges[k].set(&mut instances[k], &store, &known)?;
        instances[k].exit_initialization_mode()?;
        exchanges[k].get(&mut instances[k], &mut store, &mut known)?;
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
                    for &k in &order {
                        exchanges[k].set(&mut instances[k], &store, &known)?;
                        let o = instances[k].do_step(t, h)?;
                        if o != StepOutcome::Completed {
                            return Ok(Some((k, o)));
                        }
                        exchanges[k].get(&mut instances[k], &mut store, &mut known)?;
                    }
                }
                Algorithm::Jacobi => {
                    for &k in &order {
                        exchanges[k].set(&mut instances[k], &store, &known)?;
                    }
                    for &k in &order {
                        let o = instances[k].do_step(t, h)?;
                        if o != StepOutcome::Completed {
                            return Ok(Some((k, o)));
                        }
                    }
                    for &k in &order {
                        exchanges[k].get(&mut instances[k], &mut store, &mut known)?;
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
