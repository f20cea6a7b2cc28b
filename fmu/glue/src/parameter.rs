//! A model's parameters as one declarative table: [`parameters!`](crate::parameters) turns
//! one row per parameter into the field of the model's parameter struct, a variant of its
//! parameter enum (decoded once from a value reference, matched exhaustively), the variable
//! table's row (XML, documentation, unit, range, start value), its get and set, its slot in
//! the FMU state and its declared-range check. The pieces the generated code calls are here.

use crate::codec::{CodecError, StateReader, StateWriter};
use crate::variable::{
    Causality, Enumeration, Initial, InitialDependencies, Start, VarType, Variability, Variable,
};

/// The Rust type of a parameter: how it is reached by each accessor family, stored in the
/// FMU state and set from its start value. Implemented for `f64` (Real), `i32` (Integer,
/// Enumeration), `bool` (Boolean) and `String` (String).
pub trait Value: Clone + Default {
    /// The variable type of a parameter of this Rust type (an Integer unless the row names
    /// an enumeration).
    const TYPE: VarType;
    /// As a Real, if it is one.
    fn real(&mut self) -> Option<&mut f64> {
        None
    }
    /// As an Integer, if it is one.
    fn integer(&mut self) -> Option<&mut i32> {
        None
    }
    /// As a Boolean, if it is one.
    fn boolean(&mut self) -> Option<&mut bool> {
        None
    }
    /// As a String, if it is one.
    fn text(&mut self) -> Option<&mut String> {
        None
    }
    /// The value of a start value of its own type (the table's rows are built so that it
    /// is); the type's default otherwise.
    fn from_start(start: Start) -> Self;
    /// Writes it to the FMU state.
    fn write(&self, out: &mut StateWriter);
    /// Reads what [`Value::write`] wrote; `name` for the error.
    fn read(r: &mut StateReader<'_>, name: &'static str) -> Result<Self, CodecError>;
    /// What is wrong with it against `v`'s declared range, for the Reals (checked at
    /// initialization; the Integers are checked when set).
    fn range_problem(&self, _v: &Variable) -> Option<String> {
        None
    }
}

impl Value for f64 {
    const TYPE: VarType = VarType::Real;
    fn real(&mut self) -> Option<&mut f64> {
        Some(self)
    }
    fn from_start(start: Start) -> Self {
        start.real().unwrap_or_default()
    }
    fn write(&self, out: &mut StateWriter) {
        out.f64(*self);
    }
    fn read(r: &mut StateReader<'_>, name: &'static str) -> Result<Self, CodecError> {
        Ok(r.f64(name)?)
    }
    fn range_problem(&self, v: &Variable) -> Option<String> {
        real_range_problem(v, *self)
    }
}

impl Value for i32 {
    const TYPE: VarType = VarType::Integer;
    fn integer(&mut self) -> Option<&mut i32> {
        Some(self)
    }
    fn from_start(start: Start) -> Self {
        match start {
            Start::Integer(s) => s,
            _ => 0,
        }
    }
    fn write(&self, out: &mut StateWriter) {
        out.i32(*self);
    }
    fn read(r: &mut StateReader<'_>, name: &'static str) -> Result<Self, CodecError> {
        Ok(r.i32(name)?)
    }
}

impl Value for bool {
    const TYPE: VarType = VarType::Boolean;
    fn boolean(&mut self) -> Option<&mut bool> {
        Some(self)
    }
    fn from_start(start: Start) -> Self {
        matches!(start, Start::Boolean(true))
    }
    fn write(&self, out: &mut StateWriter) {
        out.bool(*self);
    }
    fn read(r: &mut StateReader<'_>, name: &'static str) -> Result<Self, CodecError> {
        Ok(r.bool(name)?)
    }
}

impl Value for String {
    const TYPE: VarType = VarType::String;
    fn text(&mut self) -> Option<&mut String> {
        Some(self)
    }
    fn from_start(start: Start) -> Self {
        match start {
            Start::String(s) => s.to_owned(),
            _ => String::new(),
        }
    }
    fn write(&self, out: &mut StateWriter) {
        out.str(self);
    }
    fn read(r: &mut StateReader<'_>, name: &'static str) -> Result<Self, CodecError> {
        Ok(r.str(name)?)
    }
}

/// The variable-table row of a parameter (variability fixed, initial exact): what a row of
/// [`parameters!`](crate::parameters) expands to.
#[allow(clippy::too_many_arguments)]
pub const fn variable(
    name: &'static str,
    vr: u32,
    ty: VarType,
    enumeration: Option<&'static str>,
    unit: Option<&'static str>,
    description: &'static str,
    start: Start,
    range: Option<(f64, f64)>,
) -> Variable {
    let ty = match enumeration {
        Some(e) => VarType::Enumeration(e),
        None => ty,
    };
    let (min, max) = match range {
        // An infinite bound is no bound: the XML leaves it out.
        Some((min, max)) => (
            if min.is_finite() { Some(min) } else { None },
            if max.is_finite() { Some(max) } else { None },
        ),
        None => (None, None),
    };
    Variable {
        name,
        vr,
        ty,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        initial: Initial::Exact,
        start,
        unit,
        display_unit: None,
        description,
        depends_on: &[],
        initial_depends_on: InitialDependencies::Parameters(&[]),
        min,
        max,
    }
}

/// `signals` followed by `parameters`, as one table of `N` rows (a model's variable table
/// is its inputs and outputs, then its parameters). A wrong `N` fails to compile.
pub const fn concat<const N: usize>(
    signals: &[Variable],
    parameters: &[Variable],
) -> [Variable; N] {
    assert!(
        signals.len() + parameters.len() == N,
        "N must be the number of rows"
    );
    let mut out = [variable("", 0, VarType::Real, None, None, "", Start::None, None); N];
    let mut i = 0;
    while i < signals.len() {
        out[i] = signals[i];
        i += 1;
    }
    let mut j = 0;
    while j < parameters.len() {
        out[i + j] = parameters[j];
        j += 1;
    }
    out
}

fn unit_suffix(v: &Variable) -> String {
    v.unit.map_or(String::new(), |u| format!(" {u}"))
}

/// What is wrong with the Real `value` of `v` against its declared range (`None` when it
/// is inside; NaN is outside every range).
pub fn real_range_problem(v: &Variable, value: f64) -> Option<String> {
    if v.min.is_none_or(|m| value >= m) && v.max.is_none_or(|m| value <= m) {
        return None;
    }
    let unit = unit_suffix(v);
    let expected = match (v.min, v.max) {
        (Some(min), None) => format!("at least {min:?}{unit}"),
        (None, Some(max)) => format!("at most {max:?}{unit}"),
        (min, max) => format!(
            "a value in [{:?}, {:?}]{unit}",
            min.unwrap_or(f64::NEG_INFINITY),
            max.unwrap_or(f64::INFINITY)
        ),
    };
    Some(format!(
        "{}: expected {expected} but was {value:?}{unit}",
        v.name
    ))
}

/// What is wrong with the Integer `value` of `v` against its declared range: for an
/// Enumeration the message lists its items (from `enumerations`), for an Integer it quotes
/// the row's description (which lists the codes).
pub fn integer_range_problem(
    v: &Variable,
    enumerations: &[Enumeration],
    value: i32,
) -> Option<String> {
    let x = f64::from(value);
    if !(v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m)) {
        return None;
    }
    let items = match v.ty {
        VarType::Enumeration(name) => enumerations.iter().find(|e| e.name == name),
        _ => None,
    };
    Some(match items {
        Some(e) => {
            let names: Vec<String> = e
                .items
                .iter()
                .map(|(n, v, _)| format!("{v} ({n})"))
                .collect();
            let (last, rest) = names
                .split_last()
                .map_or(("", &[][..]), |(l, r)| (l.as_str(), r));
            format!(
                "{}: expected {} or {last} but was {value}",
                v.name,
                rest.join(", ")
            )
        }
        None => format!(
            "{}: expected a value in [{}, {}] but was {value} ({})",
            v.name,
            v.min.unwrap_or(f64::NEG_INFINITY),
            v.max.unwrap_or(f64::INFINITY),
            v.description
        ),
    })
}

/// Why a parameter could not be set.
#[derive(Clone, Debug, PartialEq)]
pub enum SetError {
    /// No parameter of this type has the value reference.
    NoSuch {
        /// The accessor family asked for.
        ty: &'static str,
        /// The value reference.
        vr: u32,
    },
    /// The value is refused (not finite, or outside an Integer's declared range).
    Refused(String),
}

impl core::fmt::Display for SetError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SetError::NoSuch { ty, vr } => {
                write!(f, "no settable {ty} with value reference {vr}")
            }
            SetError::Refused(m) => f.write_str(m),
        }
    }
}

/// Declares a model's parameters, one row each, and derives from the rows: the struct
/// that holds them (one field per row), an enum with one variant per row (named as the
/// field and the XML variable; `decode` from a value reference is one `match`), the
/// variable-table rows (`VARIABLES`), typed get and set by value reference (a Real set must
/// be finite, an Integer inside its declared range), the defaults (the start values), the
/// FMU state (rows in order) and the declared-range check of the Reals.
///
/// A row: doc comment, `name: type = value_reference { keys }` with `type` one of `f64`,
/// `i32`, `bool`, `String` and the keys, in this order, each optional but the description:
/// `xml_name: "X0[1]"` (default: the field's name), `enumeration: "Timing"` (an `i32`
/// declared as that Enumeration), `unit: "N.m"`, `range: [min, max]` (`f64::INFINITY`: no
/// upper bound), `start: value` or `start_from: function` (a `fn() -> f64` evaluated where
/// the XML is written and the instance created, for a Real derived from a library; one of
/// the two is required), `description: "..."` (the XML's).
#[macro_export]
macro_rules! parameters {
    (@name $field:ident) => { stringify!($field) };
    (@name $field:ident $xml:expr) => { $xml };
    (@option) => { None };
    (@option $e:expr) => { Some($e) };
    (@start $ty:ident) => { compile_error!("a parameter needs `start` or `start_from`") };
    (@start f64 = $e:expr) => { $crate::Start::Real($e) };
    (@start f64 from $e:expr) => { $crate::Start::Derived($e) };
    (@start i32 = $e:expr) => { $crate::Start::Integer($e) };
    (@start bool = $e:expr) => { $crate::Start::Boolean($e) };
    (@start String = $e:expr) => { $crate::Start::String($e) };
    (
        $(#[$struct_meta:meta])*
        pub struct $params:ident;
        $(#[$enum_meta:meta])*
        pub enum $param:ident;
        $(
            $(#[$row_meta:meta])*
            $field:ident : $ty:ident = $vr:literal {
                $(xml_name: $xml:expr,)?
                $(enumeration: $enumeration:expr,)?
                $(unit: $unit:expr,)?
                $(range: [$min:expr, $max:expr],)?
                $(start: $start:expr,)?
                $(start_from: $start_from:expr,)?
                description: $description:expr $(,)?
            }
        ),* $(,)?
    ) => {
        $(#[$struct_meta])*
        #[derive(Clone, Debug, PartialEq, Default)]
        pub struct $params {
            $( $(#[$row_meta])* pub $field: $ty, )*
        }

        $(#[$enum_meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[allow(non_camel_case_types)]
        pub enum $param {
            $( $(#[$row_meta])* $field, )*
        }

        impl $param {
            /// Every parameter, in table order (the order of the FMU state).
            pub const ALL: &'static [$param] = &[$($param::$field),*];

            /// The variable-table rows of the parameters, in table order.
            pub const VARIABLES: &'static [$crate::Variable] = &[$($param::$field.variable()),*];

            /// The parameter with value reference `vr`.
            #[inline]
            pub const fn decode(vr: u32) -> Option<Self> {
                match vr {
                    $($vr => Some($param::$field),)*
                    _ => None,
                }
            }

            /// Its value reference.
            pub const fn vr(self) -> u32 {
                match self {
                    $($param::$field => $vr,)*
                }
            }

            /// Its row of the variable table.
            pub const fn variable(self) -> $crate::Variable {
                match self {
                    $($param::$field => $crate::parameter::variable(
                        $crate::parameters!(@name $field $($xml)?),
                        $vr,
                        <$ty as $crate::parameter::Value>::TYPE,
                        $crate::parameters!(@option $($enumeration)?),
                        $crate::parameters!(@option $($unit)?),
                        $description,
                        $crate::parameters!(@start $ty $(= $start)? $(from $start_from)?),
                        $crate::parameters!(@option $(($min, $max))?),
                    ),)*
                }
            }
        }

        impl $params {
            /// Every parameter at its start value.
            pub fn defaults() -> Self {
                $params {
                    $($field: <$ty as $crate::parameter::Value>::from_start(
                        $param::$field.variable().start,
                    ),)*
                }
            }

            /// The Real parameter `p`, if it is one.
            #[inline]
            pub fn real(&mut self, p: $param) -> Option<&mut f64> {
                match p {
                    $($param::$field => $crate::parameter::Value::real(&mut self.$field),)*
                }
            }

            /// The Integer or Enumeration parameter `p`, if it is one.
            #[inline]
            pub fn integer(&mut self, p: $param) -> Option<&mut i32> {
                match p {
                    $($param::$field => $crate::parameter::Value::integer(&mut self.$field),)*
                }
            }

            /// The Boolean parameter `p`, if it is one.
            #[inline]
            pub fn boolean(&mut self, p: $param) -> Option<&mut bool> {
                match p {
                    $($param::$field => $crate::parameter::Value::boolean(&mut self.$field),)*
                }
            }

            /// The String parameter `p`, if it is one.
            #[inline]
            pub fn text(&mut self, p: $param) -> Option<&mut String> {
                match p {
                    $($param::$field => $crate::parameter::Value::text(&mut self.$field),)*
                }
            }

            /// The Real parameter with value reference `vr`, if there is one.
            #[inline]
            pub fn get_real(&mut self, vr: u32) -> Option<f64> {
                $param::decode(vr).and_then(|p| self.real(p)).map(|v| *v)
            }

            /// The Integer (or Enumeration) parameter with value reference `vr`.
            #[inline]
            pub fn get_integer(&mut self, vr: u32) -> Option<i32> {
                $param::decode(vr).and_then(|p| self.integer(p)).map(|v| *v)
            }

            /// The Boolean parameter with value reference `vr`.
            #[inline]
            pub fn get_boolean(&mut self, vr: u32) -> Option<bool> {
                $param::decode(vr).and_then(|p| self.boolean(p)).map(|v| *v)
            }

            /// The String parameter with value reference `vr`.
            pub fn get_text(&mut self, vr: u32) -> Option<&str> {
                $param::decode(vr).and_then(|p| self.text(p)).map(|v| v.as_str())
            }

            /// Sets the Real parameter `vr`; it must be finite (its declared range is
            /// checked at initialization, see [`Self::range_problem`]).
            pub fn set_real(&mut self, vr: u32, value: f64) -> Result<(), $crate::parameter::SetError> {
                let p = $param::decode(vr);
                let Some(slot) = p.and_then(|p| self.real(p)) else {
                    return Err($crate::parameter::SetError::NoSuch { ty: "Real", vr });
                };
                if !value.is_finite() {
                    let name = p.map_or("?", |p| p.variable().name);
                    return Err($crate::parameter::SetError::Refused(format!(
                        "{name}: expected a finite value but was {value:?}"
                    )));
                }
                *slot = value;
                Ok(())
            }

            /// Sets the Integer (or Enumeration) parameter `vr`, which must be inside its
            /// declared range (an Enumeration's message lists the items of
            /// `enumerations`).
            pub fn set_integer(
                &mut self,
                vr: u32,
                value: i32,
                enumerations: &[$crate::Enumeration],
            ) -> Result<(), $crate::parameter::SetError> {
                let p = $param::decode(vr);
                let Some((p, slot)) = p.and_then(|p| self.integer(p).map(|s| (p, s))) else {
                    return Err($crate::parameter::SetError::NoSuch { ty: "Integer", vr });
                };
                if let Some(m) =
                    $crate::parameter::integer_range_problem(&p.variable(), enumerations, value)
                {
                    return Err($crate::parameter::SetError::Refused(m));
                }
                *slot = value;
                Ok(())
            }

            /// Sets the Boolean parameter `vr`.
            pub fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), $crate::parameter::SetError> {
                let Some(slot) = $param::decode(vr).and_then(|p| self.boolean(p)) else {
                    return Err($crate::parameter::SetError::NoSuch { ty: "Boolean", vr });
                };
                *slot = value;
                Ok(())
            }

            /// Sets the String parameter `vr`.
            pub fn set_text(&mut self, vr: u32, value: &str) -> Result<(), $crate::parameter::SetError> {
                let Some(slot) = $param::decode(vr).and_then(|p| self.text(p)) else {
                    return Err($crate::parameter::SetError::NoSuch { ty: "String", vr });
                };
                value.clone_into(slot);
                Ok(())
            }

            /// The first Real outside its declared range, in table order: the check at
            /// initialization, before the model's own validation.
            pub fn range_problem(&self) -> Option<String> {
                None$(.or_else(|| $crate::parameter::Value::range_problem(
                    &self.$field,
                    &$param::$field.variable(),
                )))*
            }

            /// Writes every parameter, in table order, to the FMU state.
            pub fn write(&self, out: &mut $crate::StateWriter) {
                $($crate::parameter::Value::write(&self.$field, out);)*
            }

            /// Reads what [`Self::write`] wrote.
            pub fn read(r: &mut $crate::StateReader<'_>) -> Result<Self, $crate::CodecError> {
                Ok($params {
                    $($field: <$ty as $crate::parameter::Value>::read(
                        r,
                        $param::$field.variable().name,
                    )?,)*
                })
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    const PERIOD: Variable = variable(
        "period",
        110,
        VarType::Real,
        None,
        Some("s"),
        "",
        Start::Real(1e-4),
        Some((1e-6, f64::INFINITY)),
    );

    /// A Real is checked against its declared range with inclusive bounds, NaN is outside
    /// every range, and the message names the variable, the bound and the unit.
    #[test]
    fn real_ranges_are_inclusive_and_refuse_nan() {
        assert_eq!(PERIOD.max, None);
        assert_eq!(real_range_problem(&PERIOD, 1e-6), None);
        assert_eq!(
            real_range_problem(&PERIOD, 1e-20).as_deref(),
            Some("period: expected at least 1e-6 s but was 1e-20 s")
        );
        assert!(real_range_problem(&PERIOD, f64::NAN).is_some());
        let margin = variable(
            "m",
            1,
            VarType::Real,
            None,
            None,
            "",
            Start::Real(0.0),
            Some((0.0, 1.0)),
        );
        assert_eq!(real_range_problem(&margin, 1.0), None);
        assert_eq!(
            real_range_problem(&margin, 1.5).as_deref(),
            Some("m: expected a value in [0.0, 1.0] but was 1.5")
        );
    }

    /// The table is the signals, then the parameters, in order.
    #[test]
    fn concat_keeps_both_tables_in_order() {
        let a = variable(
            "a",
            1,
            VarType::Real,
            None,
            None,
            "",
            Start::Real(0.0),
            None,
        );
        let all: [Variable; 3] = concat(&[a], &[PERIOD, a]);
        assert_eq!(all.map(|v| v.vr), [1, 110, 1]);
    }

    /// Each Rust type takes a start value of its own type as it is, and its default from
    /// any other (no model's String parameter has a non-empty start today).
    #[test]
    fn issue_15_a_start_value_of_its_own_type_is_taken_as_it_is() {
        assert_eq!(String::from_start(Start::String("left.toml")), "left.toml");
        assert_eq!(String::from_start(Start::Real(2.0)), "");
        assert_eq!(f64::from_start(Start::Real(-2.5)), -2.5);
        assert_eq!(i32::from_start(Start::Integer(-3)), -3);
        assert!(bool::from_start(Start::Boolean(true)));
        assert_eq!(i32::from_start(Start::None), 0);
    }

    /// The standard's table (FMI 2.0, 4.2.4) for fmi2Set*: inputs in instantiated,
    /// initialization mode and stepComplete; parameters with initial exact in the first two,
    /// tunable ones also in stepComplete; never an output, whatever its initial.
    #[test]
    fn issue_15_who_may_be_set_in_which_state() {
        use crate::state::FmuState::*;
        use crate::variable::{Causality, Variability};
        let states = [
            Instantiated,
            InitializationMode,
            StepComplete,
            Terminated,
            Error,
        ];
        let settable = |v: &Variable| states.map(|s| v.settable_in(s));
        let tunable = Variable {
            variability: Variability::Tunable,
            ..PERIOD
        };
        let input = Variable {
            causality: Causality::Input,
            variability: Variability::Continuous,
            initial: Initial::None,
            ..PERIOD
        };
        let output = Variable {
            causality: Causality::Output,
            variability: Variability::Continuous,
            initial: Initial::Exact,
            ..PERIOD
        };
        assert_eq!(settable(&PERIOD), [true, true, false, false, false]);
        assert_eq!(settable(&tunable), [true, true, true, false, false]);
        assert_eq!(settable(&input), [true, true, true, false, false]);
        assert_eq!(settable(&output), [false; 5]);
        assert_eq!(PERIOD.settable_when(), "instantiated or initializationMode");
        let always = "instantiated, initializationMode or stepComplete";
        assert_eq!(
            (tunable.settable_when(), input.settable_when()),
            (always, always)
        );
        assert_eq!(output.settable_when(), "never (it is an output)");
    }
}
