//! Checks that a modelDescription.xml and a model's variable table agree, by parsing the XML
//! independently of the code that writes it (quick-xml), and that a model starts at the
//! start values its table declares.

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::model::{Environment, Model};
use crate::variable::{ModelInfo, Start, VarType};

/// One ScalarVariable as read from the XML.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct XmlVariable {
    /// name.
    pub name: String,
    /// valueReference.
    pub vr: u32,
    /// causality.
    pub causality: String,
    /// variability.
    pub variability: String,
    /// initial, if written.
    pub initial: Option<String>,
    /// The type element.
    pub ty: String,
    /// declaredType.
    pub declared_type: Option<String>,
    /// unit.
    pub unit: Option<String>,
    /// start.
    pub start: Option<String>,
}

/// What the XML says about the FMU.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct XmlSummary {
    /// guid.
    pub guid: String,
    /// modelIdentifier of CoSimulation.
    pub model_identifier: String,
    /// The variables, in order.
    pub variables: Vec<XmlVariable>,
    /// Declared units.
    pub units: Vec<String>,
    /// Declared log categories.
    pub categories: Vec<String>,
    /// Output indices listed in ModelStructure/Outputs.
    pub outputs: Vec<usize>,
}

/// Parses the parts of a modelDescription.xml that the table must match.
pub fn parse(xml: &str) -> Result<XmlSummary, String> {
    let mut reader = Reader::from_str(xml);
    let mut out = XmlSummary::default();
    let mut current: Option<XmlVariable> = None;
    let mut in_outputs = false;
    loop {
        let event = reader.read_event().map_err(|e| format!("XML error: {e}"))?;
        let (e, is_end_of_var) = match &event {
            Event::Start(e) | Event::Empty(e) => (Some(e.clone()), false),
            Event::End(e) => {
                match e.name().as_ref() {
                    "ScalarVariable" => {
                        out.variables.extend(current.take());
                    }
                    "Outputs" => in_outputs = false,
                    _ => {}
                }
                (None, true)
            }
            Event::Eof => break,
            _ => (None, false),
        };
        let _ = is_end_of_var;
        let Some(e) = e else { continue };
        let mut attrs = std::collections::HashMap::new();
        for a in e.attributes() {
            let a = a.map_err(|err| format!("XML attribute error: {err}"))?;
            let key: String = a.key.as_ref().to_owned();
            let value = a
                .normalized_value(quick_xml::XmlVersion::Implicit1_0)
                .map_err(|err| format!("XML escape error: {err}"))?
                .into_owned();
            attrs.insert(key, value);
        }
        let get = |k: &str| attrs.get(k).cloned();
        match e.name().as_ref() {
            "fmiModelDescription" => out.guid = get("guid").unwrap_or_default(),
            "CoSimulation" => out.model_identifier = get("modelIdentifier").unwrap_or_default(),
            "Unit" => out.units.extend(get("name")),
            "Category" => out.categories.extend(get("name")),
            "Outputs" => in_outputs = !matches!(event, Event::Empty(_)),
            "Unknown" if in_outputs => {
                let index = get("index").unwrap_or_default();
                out.outputs
                    .push(index.parse().map_err(|_| format!("bad index {index}"))?);
            }
            "ScalarVariable" => {
                let vr = get("valueReference").unwrap_or_default();
                current = Some(XmlVariable {
                    name: get("name").unwrap_or_default(),
                    vr: vr.parse().map_err(|_| format!("bad valueReference {vr}"))?,
                    causality: get("causality").unwrap_or_else(|| "local".into()),
                    variability: get("variability").unwrap_or_else(|| "continuous".into()),
                    initial: get("initial"),
                    ..XmlVariable::default()
                });
            }
            name @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration") => {
                if let Some(v) = current.as_mut() {
                    v.ty = name.to_owned();
                    v.declared_type = get("declaredType");
                    v.unit = get("unit");
                    v.start = get("start");
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

fn start_text(start: Start) -> Option<String> {
    match start {
        Start::None => None,
        Start::Real(v) => Some(format!("{v:?}")),
        Start::Integer(v) => Some(v.to_string()),
        Start::Boolean(v) => Some(v.to_string()),
        Start::String(s) => Some(s.to_owned()),
    }
}

/// Every disagreement between the XML and the table (empty when they agree): identity,
/// names, value references, types, causality, variability, initial, units, start values,
/// the Outputs list, and that every unit used is declared.
pub fn compare(info: &ModelInfo, xml: &str) -> Vec<String> {
    let parsed = match parse(xml) {
        Ok(p) => p,
        Err(e) => return vec![e],
    };
    let mut problems = Vec::new();
    if parsed.guid != info.guid() {
        problems.push(format!(
            "guid: XML {} but code {}",
            parsed.guid,
            info.guid()
        ));
    }
    if parsed.model_identifier != info.model_identifier {
        problems.push(format!(
            "modelIdentifier: XML {} but code {}",
            parsed.model_identifier, info.model_identifier
        ));
    }
    if parsed.variables.len() != info.variables.len() {
        problems.push(format!(
            "XML has {} variables but the code {}",
            parsed.variables.len(),
            info.variables.len()
        ));
    }
    for (x, v) in parsed.variables.iter().zip(info.variables) {
        let mut check = |what: &str, xml: Option<&str>, code: Option<&str>| {
            if xml != code {
                problems.push(format!("{} {what}: XML {xml:?} but code {code:?}", v.name));
            }
        };
        check("name", Some(&x.name), Some(v.name));
        check(
            "valueReference",
            Some(&x.vr.to_string()),
            Some(&v.vr.to_string()),
        );
        check("type", Some(&x.ty), Some(v.ty.element()));
        let declared = match v.ty {
            VarType::Enumeration(n) => Some(n),
            _ => None,
        };
        check("declaredType", x.declared_type.as_deref(), declared);
        check("causality", Some(&x.causality), Some(v.causality.xml()));
        check(
            "variability",
            Some(&x.variability),
            Some(v.variability.xml()),
        );
        check("initial", x.initial.as_deref(), v.initial.xml());
        check("unit", x.unit.as_deref(), v.unit);
        check("start", x.start.as_deref(), start_text(v.start).as_deref());
        if let Some(u) = &x.unit {
            if !parsed.units.contains(u) {
                problems.push(format!("{}: unit {u} is not declared", v.name));
            }
        }
    }
    let outputs: Vec<usize> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == crate::Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    if parsed.outputs != outputs {
        problems.push(format!(
            "ModelStructure/Outputs: XML {:?} but code {outputs:?}",
            parsed.outputs
        ));
    }
    for c in crate::Category::ALL {
        if !parsed.categories.iter().any(|n| n == c.name()) {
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
            Start::Real(s) => m.get_real(v.vr).map(|x| x.to_bits() == s.to_bits()),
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
