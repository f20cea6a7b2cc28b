//! Checks that a modelDescription.xml and a model's variable table agree, by reading the XML
//! with the shared typed reader (`dualv-fmi2-description`, the one the co-simulation master
//! imports FMUs with) rather than with the code that writes it: the writer and an
//! independent reader check each other. Also that a model starts at the start values its
//! table declares.
use std::path::Path;

use dualv_fmi2_description as description;
use dualv_fmi2_description::{ModelDescription, Value};

use crate::model::{Environment, Model};
use crate::variable::{ModelInfo, Start, VarType};

/// Reads and checks a modelDescription.xml with the shared reader, which refuses what the
/// standard forbids (undeclared units, wrong ModelStructure, bad combinations, ...).
/// Strict: what a master only warns about (structure Co-Simulation does not use) is an
/// error here, since these FMUs' XML must be right everywhere.
pub fn parse(xml: &str) -> Result<ModelDescription, description::Error> {
    let path = Path::new("modelDescription.xml");
    let md = ModelDescription::parse(xml, path)?;
    match md.warnings.first() {
        Some(warning) => Err(description::Error::ModelDescription {
            path: path.to_path_buf(),
            element: "ModelStructure".to_string(),
            message: warning.clone(),
        }),
        None => Ok(md),
    }
}

fn causality_xml(c: description::Causality) -> &'static str {
    use description::Causality as C;
    match c {
        C::Parameter => "parameter",
        C::CalculatedParameter => "calculatedParameter",
        C::Input => "input",
        C::Output => "output",
        C::Local => "local",
        C::Independent => "independent",
    }
}

fn variability_xml(v: description::Variability) -> &'static str {
    use description::Variability as V;
    match v {
        V::Constant => "constant",
        V::Fixed => "fixed",
        V::Tunable => "tunable",
        V::Discrete => "discrete",
        V::Continuous => "continuous",
    }
}

fn initial_xml(i: description::Initial) -> &'static str {
    use description::Initial as I;
    match i {
        I::Exact => "exact",
        I::Approx => "approx",
        I::Calculated => "calculated",
    }
}

/// Whether the reader's start value is the table's (reals to the bit).
fn same_start(code: Start, xml: Option<&Value>) -> bool {
    match (code, xml) {
        (Start::None, None) => true,
        (Start::Real(_) | Start::Derived(_), Some(Value::Real(b))) => {
            code.real().is_some_and(|a| a.to_bits() == b.to_bits())
        }
        (Start::Integer(a), Some(Value::Integer(b) | Value::Enumeration(b))) => a == *b,
        (Start::Boolean(a), Some(Value::Boolean(b))) => a == *b,
        (Start::String(a), Some(Value::String(b))) => a == b,
        _ => false,
    }
}

/// Every disagreement between the XML and the table (empty when they agree): identity,
/// names, value references, types, causality, variability, initial, units, start values,
/// the Outputs list, the log categories; an XML the reader refuses is one problem.
pub fn compare(info: &ModelInfo, xml: &str) -> Vec<String> {
    let parsed = match parse(xml) {
        Ok(p) => p,
        Err(e) => return vec![e.to_string()],
    };
    let mut problems = Vec::new();
    if parsed.guid != info.guid() {
        problems.push(format!(
            "guid: XML {} but code {}",
            parsed.guid,
            info.guid()
        ));
    }
    if parsed.co_simulation.model_identifier != info.model_identifier {
        problems.push(format!(
            "modelIdentifier: XML {} but code {}",
            parsed.co_simulation.model_identifier, info.model_identifier
        ));
    }
    if parsed.model_variables.len() != info.variables.len() {
        problems.push(format!(
            "XML has {} variables but the code {}",
            parsed.model_variables.len(),
            info.variables.len()
        ));
    }
    for (x, v) in parsed.model_variables.iter().zip(info.variables) {
        compare_variable(x, v, &mut problems);
    }
    let outputs: Vec<usize> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == crate::Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let listed: Vec<usize> = parsed
        .model_structure
        .outputs
        .iter()
        .map(|u| u.index)
        .collect();
    if listed != outputs {
        problems.push(format!(
            "ModelStructure/Outputs: XML {listed:?} but code {outputs:?}"
        ));
    }
    for c in crate::Category::ALL {
        if !parsed.log_categories.iter().any(|n| n.name == c.name()) {
            problems.push(format!("log category {} is not declared", c.name()));
        }
    }
    let mut vrs: Vec<u32> = info.variables.iter().map(|v| v.vr).collect();
    vrs.sort_unstable();
    vrs.dedup();
    if vrs.len() != info.variables.len() {
        problems.push("value references are not unique".to_owned());
    }
    problems
}

/// The disagreements between one variable as read and its row of the table.
fn compare_variable(
    x: &description::ScalarVariable,
    v: &crate::Variable,
    problems: &mut Vec<String>,
) {
    let mut check = |what: &str, xml: Option<&str>, code: Option<&str>| {
        if xml != code {
            problems.push(format!("{} {what}: XML {xml:?} but code {code:?}", v.name));
        }
    };
    check("name", Some(&x.name), Some(v.name));
    check(
        "valueReference",
        Some(&x.value_reference.to_string()),
        Some(&v.vr.to_string()),
    );
    check(
        "type",
        Some(&x.base_type().to_string()),
        Some(v.ty.element()),
    );
    let declared = match v.ty {
        VarType::Enumeration(n) => Some(n),
        _ => None,
    };
    check("declaredType", x.declared_type.as_deref(), declared);
    check(
        "causality",
        Some(causality_xml(x.causality)),
        Some(v.causality.xml()),
    );
    check(
        "variability",
        Some(variability_xml(x.variability)),
        Some(v.variability.xml()),
    );
    check("initial", x.initial.map(initial_xml), v.initial.xml());
    check("unit", x.unit(), v.unit);
    if !same_start(v.start, x.start.as_ref()) {
        problems.push(format!(
            "{} start: XML {:?} but code {:?}",
            v.name, x.start, v.start
        ));
    }
}

/// Every variable with a start value reads back as that start value from a new model
/// (after initialization, for outputs it is skipped: they have none).
pub fn start_value_problems<M: Model>(env: &Environment) -> Vec<String> {
    let mut m = match M::new(env) {
        Ok(m) => m,
        Err(e) => return vec![format!("model does not start: {}", e.message())],
    };
    let mut problems = Vec::new();
    for v in M::INFO.variables {
        let ok = match v.start {
            Start::None => continue,
            Start::Real(_) | Start::Derived(_) => {
                let s = v.start.real().unwrap_or(f64::NAN);
                m.get_real(v.vr).map(|x| x.to_bits() == s.to_bits())
            }
            Start::Integer(s) => m.get_integer(v.vr).map(|x| x == s),
            Start::Boolean(s) => m.get_boolean(v.vr).map(|x| x == s),
            Start::String(s) => m.get_string(v.vr).map(|x| x == s),
        };
        match ok {
            Ok(true) => {}
            Ok(false) => problems.push(format!("{}: value differs from its start value", v.name)),
            Err(e) => problems.push(format!("{}: {}", v.name, e.message())),
        }
    }
    problems
}

/// Compares a committed file with the generated text; with `DUALV_BLESS=1` in the
/// environment it rewrites the file instead. Returns a problem description on mismatch.
pub fn check_generated_file(path: &std::path::Path, generated: &str) -> Option<String> {
    if std::env::var_os("DUALV_BLESS").is_some() {
        if let Err(e) = std::fs::write(path, generated) {
            return Some(format!("cannot write {}: {e}", path.display()));
        }
        return None;
    }
    match std::fs::read_to_string(path) {
        Ok(text) if text == generated => None,
        Ok(_) => Some(format!(
            "{} differs from what the code generates; run the tests with DUALV_BLESS=1 to rewrite it and review the diff",
            path.display()
        )),
        Err(e) => Some(format!("cannot read {}: {e}", path.display())),
    }
}
