//! The static description of an FMU: its variables (one table per model, from which the
//! glue checks value references and the XML and documentation are written) and its
//! identity, units and types.

use crate::state::FmuState;

/// A variable's type as seen through the C API (an Enumeration is read and written with
/// fmi2GetInteger / fmi2SetInteger).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    /// fmi2Real.
    Real,
    /// fmi2Integer.
    Integer,
    /// An Enumeration declared in [`ModelInfo::enumerations`], by its type name.
    Enumeration(&'static str),
    /// fmi2Boolean.
    Boolean,
    /// fmi2String.
    String,
}

/// The C accessor family of a type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// fmi2GetReal / fmi2SetReal.
    Real,
    /// fmi2GetInteger / fmi2SetInteger (Integer and Enumeration).
    Integer,
    /// fmi2GetBoolean / fmi2SetBoolean.
    Boolean,
    /// fmi2GetString / fmi2SetString.
    String,
}

impl Access {
    /// The type word used in messages.
    pub fn name(self) -> &'static str {
        match self {
            Access::Real => "Real",
            Access::Integer => "Integer",
            Access::Boolean => "Boolean",
            Access::String => "String",
        }
    }
}

impl VarType {
    /// Which accessor family reads and writes it.
    pub fn access(self) -> Access {
        match self {
            VarType::Real => Access::Real,
            VarType::Integer | VarType::Enumeration(_) => Access::Integer,
            VarType::Boolean => Access::Boolean,
            VarType::String => Access::String,
        }
    }

    /// The XML element name.
    pub fn element(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Enumeration(_) => "Enumeration",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    /// Set before initialization (and, if tunable, between steps).
    Parameter,
    /// Set by the master at every communication point.
    Input,
    /// Read by the master.
    Output,
}

impl Causality {
    /// The XML value.
    pub fn xml(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    /// Fixed after initialization.
    Fixed,
    /// May change between steps (parameters only).
    Tunable,
    /// Changes only at communication points or events.
    Discrete,
    /// Real, changes continuously.
    Continuous,
}

impl Variability {
    /// The XML value.
    pub fn xml(self) -> &'static str {
        match self {
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// initial.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    /// Not written (inputs).
    None,
    /// The start value is the value.
    Exact,
    /// Computed during initialization (no start value).
    Calculated,
}

impl Initial {
    /// The XML value, if written.
    pub fn xml(self) -> Option<&'static str> {
        match self {
            Initial::None => None,
            Initial::Exact => Some("exact"),
            Initial::Calculated => Some("calculated"),
        }
    }
}

/// A start value.
#[derive(Clone, Copy, Debug)]
pub enum Start {
    /// No start value (initial calculated).
    None,
    /// Real start.
    Real(f64),
    /// Real start computed by a function where the XML is written and the instance created:
    /// a default derived from a library (the gains from the mechanism), not copied into the
    /// table.
    Derived(fn() -> f64),
    /// Integer or Enumeration start.
    Integer(i32),
    /// Boolean start.
    Boolean(bool),
    /// String start.
    String(&'static str),
}

/// Start values are equal when they give the same value: a derived Real by what its
/// function computes (function addresses say nothing), to the bit.
impl PartialEq for Start {
    fn eq(&self, other: &Self) -> bool {
        match (self, other) {
            (Start::None, Start::None) => true,
            (Start::Integer(a), Start::Integer(b)) => a == b,
            (Start::Boolean(a), Start::Boolean(b)) => a == b,
            (Start::String(a), Start::String(b)) => a == b,
            (a, b) => match (a.real(), b.real()) {
                (Some(x), Some(y)) => x.to_bits() == y.to_bits(),
                _ => false,
            },
        }
    }
}

impl Start {
    /// The value of a Real start ([`Start::Real`] or [`Start::Derived`]).
    pub fn real(self) -> Option<f64> {
        match self {
            Start::Real(v) => Some(v),
            Start::Derived(f) => Some(f()),
            _ => None,
        }
    }
}

/// One row of a model's variable table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    /// Structured name, e.g. `q[1]`.
    pub name: &'static str,
    /// Value reference (unique in the whole table, not only per type).
    pub vr: u32,
    /// Type.
    pub ty: VarType,
    /// causality.
    pub causality: Causality,
    /// variability.
    pub variability: Variability,
    /// initial.
    pub initial: Initial,
    /// Start value.
    pub start: Start,
    /// Unit, declared in [`ModelInfo::units`]; `None` for dimensionless or non-Real.
    pub unit: Option<&'static str>,
    /// Display unit of `unit`, if any.
    pub display_unit: Option<&'static str>,
    /// What it is (goes to the XML and the documentation).
    pub description: &'static str,
    /// For outputs: the value references of the inputs it depends on directly (`&[]`: on
    /// none, only on the state and time).
    pub depends_on: &'static [u32],
    /// For outputs with initial calculated: what they depend on in initialization mode
    /// (`<InitialUnknowns>`).
    pub initial_depends_on: InitialDependencies,
    /// Smallest value (Real, Integer), written as `min`; the model's validation refuses a
    /// smaller one with a message. `None`: unbounded.
    pub min: Option<f64>,
    /// Largest value (Real, Integer), written as `max`.
    pub max: Option<f64>,
}

/// What an initial unknown depends on, for its `dependencies` attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InitialDependencies {
    /// Every known, the inputs included (the attribute is left out).
    Knowns,
    /// The table's parameters with initial exact, and the listed value references
    /// (inputs): `Parameters(&[])` for an output computed from the parameters alone.
    Parameters(&'static [u32]),
}

impl InitialDependencies {
    /// The value references it names in `info`, in table order; `None` for
    /// [`InitialDependencies::Knowns`].
    pub fn value_references(self, info: &ModelInfo) -> Option<Vec<u32>> {
        let InitialDependencies::Parameters(inputs) = self else {
            return None;
        };
        Some(
            info.variables
                .iter()
                .filter(|v| {
                    inputs.contains(&v.vr)
                        || (v.causality == Causality::Parameter && v.initial == Initial::Exact)
                })
                .map(|v| v.vr)
                .collect(),
        )
    }
}

impl Variable {
    /// Whether fmi2Set* may write it in `state` (the standard's table, section 4.2.4):
    /// in instantiated: parameters with initial exact and inputs; in initialization mode:
    /// the same; in stepComplete: inputs and tunable parameters.
    pub fn settable_in(&self, state: FmuState) -> bool {
        match state {
            FmuState::Instantiated | FmuState::InitializationMode => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter && self.initial == Initial::Exact)
            }
            FmuState::StepComplete => {
                self.causality == Causality::Input || self.variability == Variability::Tunable
            }
            _ => false,
        }
    }

    /// In words, when it may be set, for refusal messages.
    pub fn settable_when(&self) -> &'static str {
        match (self.causality, self.variability) {
            (Causality::Input, _) => "instantiated, initializationMode or stepComplete",
            (Causality::Parameter, Variability::Tunable) => {
                "instantiated, initializationMode or stepComplete"
            }
            (Causality::Parameter, _) => "instantiated or initializationMode",
            (Causality::Output, _) => "never (it is an output)",
        }
    }
}

/// One base-unit exponent set with its display units, for UnitDefinitions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Unit {
    /// Unit name as used in [`Variable::unit`].
    pub name: &'static str,
    /// Exponents of kg, m, s, rad.
    pub base: BaseUnit,
    /// Display units: (name, factor) with display = factor * value.
    pub display: &'static [(&'static str, f64)],
}

/// SI base-unit exponents (those the Dual-V needs).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct BaseUnit {
    /// kilogram.
    pub kg: i32,
    /// metre.
    pub m: i32,
    /// second.
    pub s: i32,
    /// radian.
    pub rad: i32,
}

/// An Enumeration type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Enumeration {
    /// Type name.
    pub name: &'static str,
    /// What it chooses.
    pub description: &'static str,
    /// Items: (name, value, description).
    pub items: &'static [(&'static str, i32, &'static str)],
}

/// DefaultExperiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DefaultExperiment {
    /// startTime [s].
    pub start_time: f64,
    /// stopTime [s].
    pub stop_time: f64,
    /// stepSize [s].
    pub step_size: f64,
}

/// Everything about an FMU that is not per-instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelInfo {
    /// modelName.
    pub model_name: &'static str,
    /// modelIdentifier: the binary's name, a C identifier.
    pub model_identifier: &'static str,
    /// One-line description.
    pub description: &'static str,
    /// Longer text for documentation/index.html (plain text, paragraphs separated by blank
    /// lines).
    pub documentation: &'static str,
    /// What this model reports in the logEvents category (its LogCategories description).
    pub log_events: &'static str,
    /// Units used by the variables.
    pub units: &'static [Unit],
    /// Enumeration types used by the variables.
    pub enumerations: &'static [Enumeration],
    /// DefaultExperiment.
    pub default_experiment: DefaultExperiment,
    /// The variable table, in ModelVariables order.
    pub variables: &'static [Variable],
}

impl ModelInfo {
    /// The row with value reference `vr`: a binary search, since every Get and Set looks
    /// up each of its value references (the table is in ascending order, see
    /// [`ModelInfo::table_problems`]).
    pub fn variable(&self, vr: u32) -> Option<&'static Variable> {
        let variables: &'static [Variable] = self.variables;
        variables
            .binary_search_by_key(&vr, |v| v.vr)
            .ok()
            .map(|i| &variables[i])
    }

    /// What is wrong with the table itself: value references must be strictly ascending (no
    /// duplicates, and the lookup relies on the order). Empty when the table is usable; each
    /// FMU's tests assert it.
    pub fn table_problems(&self) -> Vec<String> {
        self.variables
            .windows(2)
            .filter(|w| w[0].vr >= w[1].vr)
            .map(|w| {
                format!(
                    "value references out of order: {} ({}) before {} ({})",
                    w[0].name, w[0].vr, w[1].name, w[1].vr
                )
            })
            .collect()
    }
}

/// Position of value reference `r` in `block` (the references of an array variable's
/// elements). Inline and direct when the block is consecutive, as value references of
/// arrays usually are (one subtraction, one compare), else searched.
#[inline]
pub fn block_index(block: &[u32], r: u32) -> Option<usize> {
    let first = *block.first()?;
    let i = r.wrapping_sub(first) as usize;
    if block.get(i) == Some(&r) {
        return Some(i);
    }
    block.iter().position(|b| *b == r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_index_finds_every_element_of_consecutive_and_scattered_blocks_and_nothing_else() {
        for block in [&[11u32, 12, 13, 14][..], &[7, 3, 40, 8], &[5], &[]] {
            for (i, r) in block.iter().enumerate() {
                assert_eq!(block_index(block, *r), Some(i), "{r} in {block:?}");
            }
            for r in [0, 1, 2, 4, 6, 9, 10, 15, 39, 41, u32::MAX] {
                assert_eq!(block_index(block, r), None, "{r} in {block:?}");
            }
        }
    }

    /// Start values compare by the value they give: a derived Real by what its function
    /// returns, to the bit; values of different types never equal.
    #[test]
    fn issue_15_start_values_are_equal_when_they_give_the_same_value() {
        fn one() -> f64 {
            1.0
        }
        assert_eq!(Start::Real(1.0), Start::Derived(one));
        assert_ne!(Start::Real(1.5), Start::Derived(one));
        assert_ne!(Start::Real(0.0), Start::Real(-0.0));
        assert_ne!(Start::Real(1.0), Start::Integer(1));
        assert_ne!(Start::Integer(1), Start::Boolean(true));
        assert_ne!(Start::String("a"), Start::String("b"));
        assert_eq!(Start::None, Start::None);
        assert_ne!(Start::None, Start::Integer(0));
    }

    const fn row(vr: u32, causality: Causality, initial: Initial) -> Variable {
        Variable {
            name: "v",
            vr,
            ty: VarType::Real,
            causality,
            variability: Variability::Continuous,
            initial,
            start: Start::None,
            unit: None,
            display_unit: None,
            description: "",
            depends_on: &[],
            initial_depends_on: InitialDependencies::Knowns,
            min: None,
            max: None,
        }
    }

    /// Only parameters with initial exact join the listed inputs: an output with initial
    /// exact (FMI 2.0 allows one) or a computed parameter is no initial dependency.
    #[test]
    fn issue_15_initial_dependencies_are_the_exact_parameters_and_the_listed_inputs() {
        static ROWS: [Variable; 5] = [
            row(1, Causality::Parameter, Initial::Exact),
            row(2, Causality::Output, Initial::Exact),
            row(3, Causality::Parameter, Initial::Calculated),
            row(4, Causality::Input, Initial::None),
            row(5, Causality::Input, Initial::None),
        ];
        static INFO: ModelInfo = ModelInfo {
            model_name: "m",
            model_identifier: "m",
            description: "",
            documentation: "",
            log_events: "",
            units: &[],
            enumerations: &[],
            default_experiment: DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.1,
            },
            variables: &ROWS,
        };
        let listed = InitialDependencies::Parameters(&[5]);
        assert_eq!(listed.value_references(&INFO), Some(vec![1, 5]));
        assert_eq!(InitialDependencies::Knowns.value_references(&INFO), None);
    }
}
