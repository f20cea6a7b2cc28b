//! modelDescription.xml and documentation/index.html, both written from the model's
//! [`ModelInfo`]: the variable table is the single source; the committed XML files are
//! checked against this output by each FMU's tests.

use std::fmt::Write;

use crate::codec::fnv1a;
use crate::logging::Category;
use crate::variable::{Causality, Initial, ModelInfo, Start, VarType, Variable};

/// The text of the GUID attribute.
const GUID_PLACEHOLDER: &str = "@GUID@";

fn esc(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A double as xs:double: shortest text that reads back to the same bits.
fn real(v: f64) -> String {
    format!("{v:?}")
}

fn start_attr(start: Start) -> Option<String> {
    match start {
        Start::None => None,
        Start::Real(v) => Some(real(v)),
        Start::Derived(f) => Some(real(f())),
        Start::Integer(v) => Some(v.to_string()),
        Start::Boolean(v) => Some(if v { "true" } else { "false" }.to_owned()),
        Start::String(s) => Some(esc(s)),
    }
}

/// A `min` or `max`: an integer for Integer and Enumeration variables.
fn bound_text(ty: VarType, bound: f64) -> String {
    match ty {
        VarType::Real => real(bound),
        _ => format!("{}", bound as i64),
    }
}

/// The `dependencies` text: the 1-based indices of `vrs`, ascending.
fn dependency_indices(info: &ModelInfo, vrs: &[u32]) -> String {
    let mut deps: Vec<usize> = vrs.iter().map(|vr| index_of(info, *vr)).collect();
    deps.sort_unstable();
    let deps: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
    deps.join(" ")
}

/// A log category's description: logEvents is the model's own.
fn category_description(info: &ModelInfo, c: Category) -> &'static str {
    match c {
        Category::Events => info.log_events,
        _ => c.description(),
    }
}

/// A variable's declared range as the documentation shows it, empty when it has none.
fn range_text(v: &Variable) -> String {
    match (v.min, v.max) {
        (None, None) => String::new(),
        (min, max) => format!(
            "[{}, {}]",
            min.map_or("-inf".to_owned(), |b| bound_text(v.ty, b)),
            max.map_or("inf".to_owned(), |b| bound_text(v.ty, b))
        ),
    }
}

fn index_of(info: &ModelInfo, vr: u32) -> usize {
    info.variables
        .iter()
        .position(|v| v.vr == vr)
        .map(|i| i + 1)
        .unwrap_or(0)
}

fn scalar_variable(out: &mut String, index: usize, v: &Variable) {
    let _ = writeln!(out, "    <!-- index {index} -->");
    let _ = write!(
        out,
        "    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{}\" variability=\"{}\"",
        esc(v.name),
        v.vr,
        esc(v.description),
        v.causality.xml(),
        v.variability.xml()
    );
    if let Some(initial) = v.initial.xml() {
        let _ = write!(out, " initial=\"{initial}\"");
    }
    out.push_str(">\n      <");
    out.push_str(v.ty.element());
    if let VarType::Enumeration(name) = v.ty {
        let _ = write!(out, " declaredType=\"{}\"", esc(name));
    }
    if let Some(unit) = v.unit {
        let _ = write!(out, " unit=\"{}\"", esc(unit));
    }
    if let Some(display) = v.display_unit {
        let _ = write!(out, " displayUnit=\"{}\"", esc(display));
    }
    for (name, bound) in [("min", v.min), ("max", v.max)] {
        if let Some(b) = bound {
            let _ = write!(out, " {name}=\"{}\"", bound_text(v.ty, b));
        }
    }
    if let Some(start) = start_attr(v.start) {
        let _ = write!(out, " start=\"{start}\"");
    }
    out.push_str("/>\n    </ScalarVariable>\n");
}

/// The Outputs and InitialUnknowns of ModelStructure.
fn model_structure(x: &mut String, info: &ModelInfo) {
    let outputs: Vec<(usize, &Variable)> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| (i + 1, v))
        .collect();
    if !outputs.is_empty() {
        x.push_str("    <Outputs>\n");
        for (index, v) in &outputs {
            let _ = writeln!(
                x,
                "      <Unknown index=\"{index}\" dependencies=\"{}\"/>",
                dependency_indices(info, v.depends_on)
            );
        }
        x.push_str("    </Outputs>\n");
    }
    let initial: Vec<&(usize, &Variable)> = outputs
        .iter()
        .filter(|(_, v)| v.initial == Initial::Calculated)
        .collect();
    if !initial.is_empty() {
        x.push_str("    <InitialUnknowns>\n");
        for (index, v) in initial {
            match v.initial_depends_on.value_references(info) {
                None => {
                    let _ = writeln!(x, "      <Unknown index=\"{index}\"/>");
                }
                Some(vrs) => {
                    let _ = writeln!(
                        x,
                        "      <Unknown index=\"{index}\" dependencies=\"{}\"/>",
                        dependency_indices(info, &vrs)
                    );
                }
            }
        }
        x.push_str("    </InitialUnknowns>\n");
    }
}

fn render(info: &ModelInfo, guid: &str) -> String {
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let _ = writeln!(
        x,
        "<fmiModelDescription\n  fmiVersion=\"2.0\"\n  modelName=\"{}\"\n  guid=\"{}\"\n  description=\"{}\"\n  generationTool=\"dualv-fmi2 {}\"\n  variableNamingConvention=\"structured\"\n  numberOfEventIndicators=\"0\">",
        esc(info.model_name),
        guid,
        esc(info.description),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        "  <CoSimulation\n    modelIdentifier=\"{}\"\n    canHandleVariableCommunicationStepSize=\"true\"\n    canInterpolateInputs=\"false\"\n    maxOutputDerivativeOrder=\"0\"\n    canRunAsynchronuously=\"false\"\n    canBeInstantiatedOnlyOncePerProcess=\"false\"\n    canNotUseMemoryManagementFunctions=\"true\"\n    canGetAndSetFMUstate=\"true\"\n    canSerializeFMUstate=\"true\"\n    providesDirectionalDerivative=\"false\"/>",
        esc(info.model_identifier)
    );
    if !info.units.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in info.units {
            let _ = writeln!(x, "    <Unit name=\"{}\">", esc(u.name));
            x.push_str("      <BaseUnit");
            for (name, e) in [
                ("kg", u.base.kg),
                ("m", u.base.m),
                ("s", u.base.s),
                ("rad", u.base.rad),
            ] {
                if e != 0 {
                    let _ = write!(x, " {name}=\"{e}\"");
                }
            }
            x.push_str("/>\n");
            for (name, factor) in u.display {
                let _ = writeln!(
                    x,
                    "      <DisplayUnit name=\"{}\" factor=\"{}\"/>",
                    esc(name),
                    real(*factor)
                );
            }
            x.push_str("    </Unit>\n");
        }
        x.push_str("  </UnitDefinitions>\n");
    }
    if !info.enumerations.is_empty() {
        x.push_str("  <TypeDefinitions>\n");
        for e in info.enumerations {
            let _ = writeln!(
                x,
                "    <SimpleType name=\"{}\" description=\"{}\">\n      <Enumeration>",
                esc(e.name),
                esc(e.description)
            );
            for (name, value, description) in e.items {
                let _ = writeln!(
                    x,
                    "        <Item name=\"{}\" value=\"{value}\" description=\"{}\"/>",
                    esc(name),
                    esc(description)
                );
            }
            x.push_str("      </Enumeration>\n    </SimpleType>\n");
        }
        x.push_str("  </TypeDefinitions>\n");
    }
    x.push_str("  <LogCategories>\n");
    for c in Category::ALL {
        let _ = writeln!(
            x,
            "    <Category name=\"{}\" description=\"{}\"/>",
            c.name(),
            esc(category_description(info, c))
        );
    }
    x.push_str("  </LogCategories>\n");
    let d = info.default_experiment;
    let _ = writeln!(
        x,
        "  <DefaultExperiment startTime=\"{}\" stopTime=\"{}\" stepSize=\"{}\"/>",
        real(d.start_time),
        real(d.stop_time),
        real(d.step_size)
    );
    x.push_str("  <ModelVariables>\n");
    for (i, v) in info.variables.iter().enumerate() {
        scalar_variable(&mut x, i + 1, v);
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n");
    model_structure(&mut x, info);
    x.push_str("  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

impl ModelInfo {
    /// The GUID: a hash of the whole interface, so that it changes whenever the variables,
    /// types or identity change and an importer never pairs an XML with the wrong binary
    /// ([`guid`]). Beside the XML it hashes, so that `variable` does not import `xml`,
    /// which imports it.
    pub fn guid(&self) -> String {
        guid(self)
    }
}

/// The GUID: a 128-bit hash of the XML with a placeholder GUID, in the usual braces form.
pub fn guid(info: &ModelInfo) -> String {
    let text = render(info, GUID_PLACEHOLDER);
    let a = fnv1a(text.as_bytes(), 0);
    let b = fnv1a(text.as_bytes(), 0x9e37_79b9_7f4a_7c15);
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// modelDescription.xml.
pub fn model_description(info: &ModelInfo) -> String {
    render(info, &guid(info))
}

fn type_name(v: &Variable) -> String {
    match v.ty {
        VarType::Enumeration(name) => format!("Enumeration ({name})"),
        t => t.element().to_owned(),
    }
}

fn start_text(v: &Variable) -> String {
    match v.start {
        Start::None => String::new(),
        Start::String("") => "\"\"".to_owned(),
        s => start_attr(s).unwrap_or_default(),
    }
}

/// One block of [`ModelInfo::documentation`]: `## title` is a heading, a block whose lines
/// all start with four spaces is preformatted (an example file), anything else a paragraph.
fn documentation_block(h: &mut String, block: &str) {
    let block = block.trim_matches('\n');
    if block.trim().is_empty() {
        return;
    }
    if let Some(title) = block.trim().strip_prefix("## ") {
        let _ = writeln!(h, "<h2>{}</h2>", esc(title));
    } else if block.lines().all(|l| l.starts_with("    ")) {
        let lines: Vec<&str> = block.lines().map(|l| &l[4..]).collect();
        let _ = writeln!(h, "<pre>{}</pre>", esc(&lines.join("\n")));
    } else {
        let _ = writeln!(h, "<p>{}</p>", esc(block.trim()));
    }
}

/// documentation/index.html: what the FMU does and its variables.
pub fn documentation(info: &ModelInfo) -> String {
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{0}</title>\n<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto;}}table{{border-collapse:collapse;}}td,th{{border:1px solid #999;padding:0.2em 0.5em;text-align:left;vertical-align:top;}}</style>\n</head>\n<body>\n<h1>{0}</h1>\n<p>{1}</p>",
        esc(info.model_name),
        esc(info.description)
    );
    for paragraph in info.documentation.split("\n\n") {
        documentation_block(&mut h, paragraph);
    }
    let _ = writeln!(
        h,
        "<h2>Interface</h2>\n<p>FMI 2.0 Co-Simulation, model identifier <code>{}</code>, GUID <code>{}</code>. \
         Variable step sizes are accepted; FMU state get/set and serialization are supported. \
         Default experiment: {} s to {} s, step {} s.</p>",
        esc(info.model_identifier),
        guid(info),
        real(info.default_experiment.start_time),
        real(info.default_experiment.stop_time),
        real(info.default_experiment.step_size)
    );
    for (title, causality) in [
        ("Inputs", Causality::Input),
        ("Outputs", Causality::Output),
        ("Parameters", Causality::Parameter),
    ] {
        let rows: Vec<&Variable> = info
            .variables
            .iter()
            .filter(|v| v.causality == causality)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(
            h,
            "<h2>{title}</h2>\n<table>\n<tr><th>Name</th><th>Type</th><th>Variability</th><th>Unit</th><th>Start</th><th>Range</th><th>Value reference</th><th>Description</th></tr>"
        );
        for v in rows {
            let _ = writeln!(
                h,
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                esc(v.name),
                esc(&type_name(v)),
                v.variability.xml(),
                esc(v.unit.unwrap_or("")),
                esc(&start_text(v)),
                esc(&range_text(v)),
                v.vr,
                esc(v.description)
            );
        }
        h.push_str("</table>\n");
    }
    for e in info.enumerations {
        let _ = writeln!(
            h,
            "<h2>Enumeration {}</h2>\n<p>{}</p>\n<table>\n<tr><th>Value</th><th>Item</th><th>Meaning</th></tr>",
            esc(e.name),
            esc(e.description)
        );
        for (name, value, description) in e.items {
            let _ = writeln!(
                h,
                "<tr><td>{value}</td><td><code>{}</code></td><td>{}</td></tr>",
                esc(name),
                esc(description)
            );
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Log categories</h2>\n<table>\n<tr><th>Category</th><th>Content</th></tr>\n");
    for c in Category::ALL {
        let _ = writeln!(
            h,
            "<tr><td><code>{}</code></td><td>{}</td></tr>",
            c.name(),
            esc(category_description(info, c))
        );
    }
    h.push_str("</table>\n<p>Status categories are on from instantiation; logEvents and logCalls follow loggingOn and fmi2SetDebugLogging.</p>\n</body>\n</html>\n");
    h
}
