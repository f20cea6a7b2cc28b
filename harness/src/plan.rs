//! The run, planned before anything is loaded: which values the master keeps (slots),
//! what each component gets and sets at a communication point and in which group, what
//! is recorded, and which inputs come from an input file. Pure: built from the system, the
//! options and the input signals, tested without an FMU; the master only executes it.
use std::collections::HashMap;

use crate::input::{InputSignals, Sampling};
use crate::model_description::{BaseType, Causality, Value, Variability};
use crate::options::{Algorithm, Grid, SimulationOptions};
use crate::order::{find_algebraic_loop, gauss_seidel_order};
use crate::system::{System, VariableRef};
use crate::{Error, Result};

/// One value moved between an instance and a slot: Gets read `value_reference` into
/// `slot`; Sets write `factor * slot + offset` (Reals; other types unconverted).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transfer {
    /// The variable's value reference.
    pub value_reference: u32,
    /// Its base type.
    pub base_type: BaseType,
    /// The slot read into or written from.
    pub slot: usize,
    /// Unit conversion factor (Sets of Reals).
    pub factor: f64,
    /// Unit conversion offset (Sets of Reals).
    pub offset: f64,
}

/// What one component exchanges, split by direct feedthrough: `fed_inputs` are its driven
/// inputs (connected or from the input file) that some of its outputs depend on,
/// `fed_outputs` the read outputs that depend on one of them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ComponentPlan {
    /// Outputs read before any input is set.
    pub free_outputs: Vec<Transfer>,
    /// Outputs read after the feedthrough inputs are set.
    pub fed_outputs: Vec<Transfer>,
    /// Inputs that feed through to an output.
    pub fed_inputs: Vec<Transfer>,
    /// The other driven inputs.
    pub other_inputs: Vec<Transfer>,
}

/// A recorded column.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    /// The qualified name.
    pub name: String,
    /// The variable's base type.
    pub base_type: BaseType,
    /// Where its value is at a communication point.
    pub slot: usize,
}

/// A slot that an input file drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalInput {
    /// The slot.
    pub slot: usize,
    /// The input file's column.
    pub column: usize,
    /// How the column is sampled.
    pub sampling: Sampling,
}

/// The whole run.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The communication points.
    pub grid: Grid,
    /// Gauss-Seidel or Jacobi.
    pub algorithm: Algorithm,
    /// The order components are exchanged and stepped in.
    pub order: Vec<usize>,
    /// Per component (system order).
    pub components: Vec<ComponentPlan>,
    /// Number of slots.
    pub slots: usize,
    /// Slots known before anything is read (a source's start value), with their value.
    pub initial: Vec<(usize, f64)>,
    /// The recorded columns, in order.
    pub columns: Vec<Column>,
    /// The slots the input file drives.
    pub external: Vec<ExternalInput>,
}

impl Plan {
    /// Plans a run of `system` with these options and input signals.
    pub fn new(
        system: &System,
        options: &SimulationOptions,
        input: Option<&InputSignals>,
    ) -> Result<Self> {
        let grid = Grid::new(system, options)?;
        let order = component_order(system, options.algorithm)?;
        let recorded = recorded_variables(system, options)?;
        grid.check_recording(recorded.len())?;
        let external = match input {
            Some(signals) => external_inputs(system, signals)?,
            None => Vec::new(),
        };
        let driven = driven_inputs(system, &external);
        let feedthrough = feedthrough_inputs(system, &driven);
        let slots = Slots::assign(system, &recorded, &external, &feedthrough);
        let mut components = vec![ComponentPlan::default(); system.components.len()];
        route_reads(system, &slots, &feedthrough, &mut components);
        route_writes(system, &slots, &feedthrough, &mut components);
        let columns = recorded
            .iter()
            .map(|&r| Column {
                name: system.qualified_name(r),
                base_type: system.variable(r).base_type(),
                slot: slots.of[&r],
            })
            .collect();
        Ok(Plan {
            grid,
            algorithm: options.algorithm,
            order,
            components,
            slots: slots.of.len(),
            initial: initial_values(system, &slots),
            columns,
            external: slots.external.iter().map(|(_, e)| *e).collect(),
        })
    }
}

fn component_order(system: &System, algorithm: Algorithm) -> Result<Vec<usize>> {
    match algorithm {
        Algorithm::GaussSeidel => gauss_seidel_order(system),
        Algorithm::Jacobi => {
            // Jacobi delays every connection by a step, so any order steps it; a loop of
            // variables through direct feedthrough is still reported rather than broken
            // silently, but components that each need the other's newest outputs (which
            // Gauss-Seidel cannot order) are no obstacle.
            if let Some(cycle) = find_algebraic_loop(system) {
                return Err(Error::AlgebraicLoop { cycle });
            }
            let declared = (0..system.components.len()).collect();
            Ok(gauss_seidel_order(system).unwrap_or(declared))
        }
    }
}

/// The variables to record: the options' names, else every output.
fn recorded_variables(system: &System, options: &SimulationOptions) -> Result<Vec<VariableRef>> {
    let Some(names) = &options.outputs else {
        return Ok(system.outputs());
    };
    names
        .iter()
        .map(|n| {
            system.lookup(n).ok_or_else(|| Error::UnknownVariable {
                context: "output".to_string(),
                name: n.clone(),
            })
        })
        .collect()
}

/// The input file's columns as unconnected inputs of the system.
fn external_inputs(system: &System, signals: &InputSignals) -> Result<Vec<(VariableRef, usize)>> {
    let mut out = Vec::new();
    for (column, name) in signals.names.iter().enumerate() {
        let r = system.lookup(name).ok_or_else(|| Error::UnknownVariable {
            context: "input file".to_string(),
            name: name.clone(),
        })?;
        let v = system.variable(r);
        let refuse = |expected: &str| Error::InvalidValue {
            name: name.clone(),
            value: format!("{:?} {}", v.causality, v.base_type()),
            expected: expected.to_string(),
        };
        if v.causality != Causality::Input {
            return Err(refuse("an input variable in the input file"));
        }
        if v.base_type() == BaseType::String {
            return Err(refuse("a Real, Integer, Boolean or Enumeration input"));
        }
        if system.connections.iter().any(|c| c.to == r) {
            return Err(refuse("an input that no connection drives"));
        }
        out.push((r, column));
    }
    Ok(out)
}

/// The value slots: one per variable read (connection sources and recorded variables),
/// then one per input the input file drives; a recorded input that the file drives is
/// recorded from its slot, not read back. The reads are numbered by component, then read
/// group (free before fed outputs), then base type, then variable, so that each batched
/// Get of one group and type fills one contiguous range of slots (the master reads Reals
/// straight into it).
struct Slots {
    of: HashMap<VariableRef, usize>,
    /// The slots read from instances, in slot order.
    reads: Vec<(VariableRef, usize)>,
    /// The inputs the input file drives, with their slots.
    external: Vec<(VariableRef, ExternalInput)>,
}

impl Slots {
    fn assign(
        system: &System,
        recorded: &[VariableRef],
        external: &[(VariableRef, usize)],
        feedthrough: &[Vec<usize>],
    ) -> Self {
        let driven_by_file: HashMap<VariableRef, usize> = external.iter().copied().collect();
        let read = system.connections.iter().map(|c| c.from);
        let mut read: Vec<VariableRef> = read
            .chain(recorded.iter().copied())
            .filter(|r| !driven_by_file.contains_key(r))
            .collect();
        read.sort_by_key(|&r| {
            let fed = read_after_feedthrough(system, r, feedthrough);
            let kind = type_rank(system.variable(r).base_type());
            (r.component, fed, kind, r.variable)
        });
        read.dedup();
        let reads: Vec<(VariableRef, usize)> =
            read.into_iter().enumerate().map(|(s, r)| (r, s)).collect();
        let mut of: HashMap<VariableRef, usize> = reads.iter().copied().collect();
        let mut external_slots = Vec::new();
        for &(r, column) in external {
            let slot = of.len();
            of.insert(r, slot);
            let sampling = match system.variable(r).base_type() {
                BaseType::Real if system.variable(r).variability == Variability::Continuous => {
                    Sampling::Linear
                }
                _ => Sampling::Hold,
            };
            external_slots.push((
                r,
                ExternalInput {
                    slot,
                    column,
                    sampling,
                },
            ));
        }
        Slots {
            of,
            reads,
            external: external_slots,
        }
    }
}

/// The rank of a base type in a group's batches: Real, Integer (and Enumeration),
/// Boolean, String, as the master batches them.
pub(crate) fn type_rank(base_type: BaseType) -> usize {
    match base_type {
        BaseType::Real => 0,
        BaseType::Integer | BaseType::Enumeration => 1,
        BaseType::Boolean => 2,
        BaseType::String => 3,
    }
}

/// Per component, the inputs with a source (a connection or the input file).
fn driven_inputs(system: &System, external: &[(VariableRef, usize)]) -> Vec<Vec<usize>> {
    let mut driven = vec![Vec::new(); system.components.len()];
    let to = system.connections.iter().map(|c| c.to);
    for r in to.chain(external.iter().map(|e| e.0)) {
        driven[r.component].push(r.variable);
    }
    driven
}

/// Whether output `r` depends on a feedthrough input of its component (it is read after
/// they are set).
fn read_after_feedthrough(system: &System, r: VariableRef, feedthrough: &[Vec<usize>]) -> bool {
    let md = &system.components[r.component].fmu.model_description;
    md.output_input_dependencies(r.variable)
        .iter()
        .any(|i| feedthrough[r.component].contains(i))
}

/// Per component, the driven inputs some of its outputs depend on (declared dependencies).
fn feedthrough_inputs(system: &System, driven: &[Vec<usize>]) -> Vec<Vec<usize>> {
    system
        .components
        .iter()
        .zip(driven)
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
        .collect()
}

fn transfer(system: &System, r: VariableRef, slot: usize, factor: f64, offset: f64) -> Transfer {
    let v = system.variable(r);
    Transfer {
        value_reference: v.value_reference,
        base_type: v.base_type(),
        slot,
        factor,
        offset,
    }
}

/// Each read into the free or the fed outputs of its component (in slot order, so each
/// group's reads of one type have ascending, contiguous slots).
fn route_reads(
    system: &System,
    slots: &Slots,
    feedthrough: &[Vec<usize>],
    components: &mut [ComponentPlan],
) {
    for &(r, slot) in &slots.reads {
        let plan = &mut components[r.component];
        let group = if read_after_feedthrough(system, r, feedthrough) {
            &mut plan.fed_outputs
        } else {
            &mut plan.free_outputs
        };
        group.push(transfer(system, r, slot, 1.0, 0.0));
    }
}

/// Each connection, then each input from the file, into the fed or the other inputs.
fn route_writes(
    system: &System,
    slots: &Slots,
    feedthrough: &[Vec<usize>],
    components: &mut [ComponentPlan],
) {
    let connections = system
        .connections
        .iter()
        .map(|c| (c.to, slots.of[&c.from], c.factor, c.offset));
    let file = slots.external.iter().map(|(r, e)| (*r, e.slot, 1.0, 0.0));
    for (to, slot, factor, offset) in connections.chain(file) {
        let plan = &mut components[to.component];
        let group = if feedthrough[to.component].contains(&to.variable) {
            &mut plan.fed_inputs
        } else {
            &mut plan.other_inputs
        };
        group.push(transfer(system, to, slot, factor, offset));
    }
    // In source order: the inputs set from one Get's outputs read one range of slots.
    for plan in components {
        plan.fed_inputs.sort_by_key(|t| t.slot);
        plan.other_inputs.sort_by_key(|t| t.slot);
    }
}

/// Until a source is read, its start value (if it has one) stands in.
fn initial_values(system: &System, slots: &Slots) -> Vec<(usize, f64)> {
    let mut initial: Vec<(usize, f64)> = Vec::new();
    for c in &system.connections {
        let slot = slots.of[&c.from];
        let value = match &system.variable(c.from).start {
            Some(Value::Real(x)) => *x,
            Some(Value::Integer(x) | Value::Enumeration(x)) => f64::from(*x),
            Some(Value::Boolean(x)) => f64::from(u8::from(*x)),
            Some(Value::String(_)) | None => continue,
        };
        if !initial.iter().any(|(s, _)| *s == slot) {
            initial.push((slot, value));
        }
    }
    initial
}
