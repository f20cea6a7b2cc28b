//! The SSD reader as a whole: what a well-formed description yields, and, for each element
//! the harness refuses, the message with the element and its line (counted here from the
//! text, not by the parser).
use std::path::Path;

use super::*;
use crate::model_description::BaseType;
use crate::Result;

/// An SSD whose `<ssd:System name="s">` holds `system` (components, connections, ...).
fn ssd(system: &str) -> String {
    format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="d" xmlns:ssd="s" xmlns:ssc="c"
    xmlns:ssv="v">
  <ssd:System name="s">
{system}
  </ssd:System>
</ssd:SystemStructureDescription>
"#
    )
}

/// Line (from 1) of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    let at = text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle:?} not in the text"));
    1 + text[..at].matches('\n').count()
}

fn parse(text: &str) -> Result<SystemStructure> {
    SystemStructure::parse(text, Path::new("t.ssd"))
}

/// Parses `system` in [`ssd`] and expects the error `element (line of marker): message`.
fn assert_refused(system: &str, marker: &str, element: &str, message: &str) {
    let text = ssd(system);
    let line = line_of(&text, marker);
    let error = parse(&text).expect_err(system).to_string();
    assert_eq!(
        error,
        format!("t.ssd: {element} (line {line}): {message}"),
        "{system}"
    );
}

const COMPONENT_A: &str = r#"<ssd:Component name="a" source="a.fmu"/>"#;

/// A system that uses every element the harness reads, each kind of connector and value.
const WELL_FORMED_SYSTEM: &str = r#"    <ssd:Elements>
      <ssd:Component name="a" source="resources/a.fmu" type="application/x-fmu-sharedlibrary"
          implementation="CoSimulation">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="output"><ssc:Real unit="N.m"/></ssd:Connector>
          <ssd:Connector name="u" kind="input"><ssc:Integer/></ssd:Connector>
          <ssd:Connector name="k" kind="parameter"/>
          <ssd:Connector name="c" kind="calculatedParameter"><ssc:Boolean/></ssd:Connector>
          <ssd:Connector name="io" kind="inout"><ssc:Enumeration name="E"/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding prefix="a." type="application/x-ssp-parameter-set">
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="p">
                <ssv:Parameters>
                  <ssv:Parameter name="a.kp"><ssv:Real value="2.5"/></ssv:Parameter>
                  <ssv:Parameter name="a.n"><ssv:Integer value=" -3 "/></ssv:Parameter>
                  <ssv:Parameter name="a.on"><ssv:Boolean value="true"/></ssv:Parameter>
                  <ssv:Parameter name="a.tag"><ssv:String value="x y"/></ssv:Parameter>
                  <ssv:Parameter name="a.mode"><ssv:Enumeration value="fast"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="b.fmu" implementation="any"/>
    </ssd:Elements>
    <ssd:Connectors/>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"/>
      <ssd:Connection startElement="b" startConnector="v" endElement="a" endConnector="u"/>
    </ssd:Connections>
    <ssd:Annotations/>
    <ssd:SystemGeometry/>
    <ssd:GraphicalElements/>"#;

#[test]
fn a_well_formed_system_is_read_in_full() {
    let text = ssd(WELL_FORMED_SYSTEM).replace(
        "</ssd:System>\n",
        "</ssd:System>\n  <ssd:DefaultExperiment startTime=\"0.5\" stopTime=\"2\"/>\n",
    );
    let line = |needle: &str| line_of(&text, needle);
    let parsed = parse(&text).unwrap();
    let connector = |name: &str, kind, base_type, unit: Option<&str>| Connector {
        name: name.to_string(),
        kind,
        base_type,
        unit: unit.map(str::to_string),
        line: line(&format!("Connector name=\"{name}\"")),
    };
    let parameter = |name: &str, value| Parameter {
        name: name.to_string(),
        value,
        origin: format!("t.ssd:{}", line(&format!("Parameter name=\"a.{name}\""))),
    };
    let connection = |start: &str, sc: &str, end: &str, ec: &str| Connection {
        start_element: start.to_string(),
        start_connector: sc.to_string(),
        end_element: end.to_string(),
        end_connector: ec.to_string(),
        line: line(&format!("startElement=\"{start}\"")),
    };
    let expected = SystemStructure {
        path: Path::new("t.ssd").to_path_buf(),
        name: "d".to_string(),
        version: "1.0".to_string(),
        system: SystemElement {
            name: "s".to_string(),
            components: vec![
                Component {
                    name: "a".to_string(),
                    source: "resources/a.fmu".to_string(),
                    connectors: vec![
                        connector(
                            "y",
                            ConnectorKind::Output,
                            Some(BaseType::Real),
                            Some("N.m"),
                        ),
                        connector("u", ConnectorKind::Input, Some(BaseType::Integer), None),
                        connector("k", ConnectorKind::Parameter, None, None),
                        connector(
                            "c",
                            ConnectorKind::CalculatedParameter,
                            Some(BaseType::Boolean),
                            None,
                        ),
                        connector(
                            "io",
                            ConnectorKind::Inout,
                            Some(BaseType::Enumeration),
                            None,
                        ),
                    ],
                    parameters: vec![
                        parameter("kp", ParameterValue::Real(2.5)),
                        parameter("n", ParameterValue::Integer(-3)),
                        parameter("on", ParameterValue::Boolean(true)),
                        parameter("tag", ParameterValue::String("x y".to_string())),
                        parameter("mode", ParameterValue::Enumeration("fast".to_string())),
                    ],
                    line: line("Component name=\"a\""),
                },
                Component {
                    name: "b".to_string(),
                    source: "b.fmu".to_string(),
                    connectors: Vec::new(),
                    parameters: Vec::new(),
                    line: line("Component name=\"b\""),
                },
            ],
            connections: vec![
                connection("a", "y", "b", "u"),
                connection("b", "v", "a", "u"),
            ],
            draft_step_size: None,
        },
        default_experiment: Some(SspDefaultExperiment {
            start_time: Some(0.5),
            stop_time: Some(2.0),
        }),
        step: None,
    };
    assert_eq!(parsed, expected);
}

#[test]
fn a_parameter_set_file_is_read_beside_the_ssd_with_its_name_percent_decoded() {
    let dir = tempfile::tempdir().unwrap();
    let ssv = r#"<ssv:ParameterSet version="1.0" name="p" xmlns:ssv="v">
  <ssv:Parameters>
    <ssv:Parameter name="kd"><ssv:Real value="7"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>"#;
    std::fs::write(dir.path().join("my gains.ssv"), ssv).unwrap();
    // Two bindings: a file, then inline values; both are kept, in order.
    let text = ssd(r#"<ssd:Elements><ssd:Component name="a" source="a.fmu">
      <ssd:ParameterBindings>
        <ssd:ParameterBinding source="my%20gains.ssv"/>
        <ssd:ParameterBinding><ssd:ParameterValues>
          <ssv:ParameterSet version="1.0" name="q"><ssv:Parameters>
            <ssv:Parameter name="kd"><ssv:Real value="8"/></ssv:Parameter>
          </ssv:Parameters></ssv:ParameterSet>
        </ssd:ParameterValues></ssd:ParameterBinding>
      </ssd:ParameterBindings>
    </ssd:Component></ssd:Elements>"#);
    let path = dir.path().join("t.ssd");
    let parsed = SystemStructure::parse(&text, &path).unwrap();
    let parameters = &parsed.system.components[0].parameters;
    assert_eq!(
        parameters,
        &[
            Parameter {
                name: "kd".to_string(),
                value: ParameterValue::Real(7.0),
                origin: format!("{}:3", dir.path().join("my gains.ssv").display()),
            },
            Parameter {
                name: "kd".to_string(),
                value: ParameterValue::Real(8.0),
                origin: format!("{}:{}", path.display(), line_of(&text, "value=\"8\"")),
            },
        ]
    );
    let missing = text.replace("my%20gains", "absent");
    let error = SystemStructure::parse(&missing, &path)
        .unwrap_err()
        .to_string();
    assert!(
        error.starts_with(&format!(
            "reading the parameter set {}:",
            dir.path().join("absent.ssv").display()
        )),
        "{error}"
    );
}

#[test]
fn the_system_refuses_what_the_harness_cannot_honour() {
    assert_refused(
        r#"<ssd:Connectors><ssd:Connector name="x" kind="input"/></ssd:Connectors>"#,
        "<ssd:Connectors>",
        "System/Connectors",
        "system-level connectors are not supported by the harness: connect the components \
         to each other",
    );
    assert_refused(
        "<ssd:ParameterBindings/>",
        "<ssd:ParameterBindings",
        "System/ParameterBindings",
        "system-level parameter bindings are not supported: bind parameters on the components",
    );
    assert_refused(
        "<ssd:SignalDictionaries/>",
        "<ssd:SignalDictionaries",
        "System/SignalDictionaries",
        "signal dictionaries are not supported by the harness",
    );
    assert_refused(
        "<ssd:Elements/>\n<ssd:Wiring/>",
        "<ssd:Wiring",
        "System/Wiring",
        "unexpected element in <ssd:System>",
    );
    assert_refused(
        &format!("<ssd:Elements>{COMPONENT_A}\n<ssd:Component name=\"a\" source=\"b.fmu\"/>\n</ssd:Elements>"),
        "source=\"b.fmu\"",
        "Component \"a\"",
        "name used by an earlier component",
    );
    assert_refused(
        "<ssd:Elements>\n<ssd:System name=\"inner\"/></ssd:Elements>",
        "name=\"inner\"",
        "Elements/System",
        "nested systems are not supported by the harness",
    );
    assert_refused(
        "<ssd:Elements>\n<ssd:SignalDictionaryReference/></ssd:Elements>",
        "<ssd:SignalDictionaryReference",
        "Elements/SignalDictionaryReference",
        "unsupported element (the harness runs FMU components)",
    );
    assert_refused(
        r#"<ssd:SimulationInformation>
  <ssd:FixedStepMaster/></ssd:SimulationInformation>"#,
        "<ssd:FixedStepMaster",
        "FixedStepMaster",
        "missing attribute stepSize",
    );
    for bad in ["0", "-1", "inf"] {
        assert_refused(
            &format!(
                "<ssd:SimulationInformation>\n<ssd:FixedStepMaster stepSize=\"{bad}\"/>\
                 </ssd:SimulationInformation>"
            ),
            "<ssd:FixedStepMaster",
            "FixedStepMaster",
            &format!(
                "stepSize must be positive but was {}",
                bad.parse::<f64>().unwrap()
            ),
        );
    }
    assert_refused(
        "<ssd:SimulationInformation>\n<ssd:FixedStepMaster stepSize=\"x\"/>\
         </ssd:SimulationInformation>",
        "<ssd:FixedStepMaster",
        "<FixedStepMaster>",
        "stepSize: expected a real number but was \"x\"",
    );
    let draft = ssd(
        "<ssd:SimulationInformation><ssd:FixedStepMaster stepSize=\"1e-3\"/>\
                     </ssd:SimulationInformation>",
    );
    assert_eq!(parse(&draft).unwrap().system.draft_step_size, Some(1e-3));
    let unnamed = ssd("").replace("<ssd:System name=\"s\">", "<ssd:System>");
    assert_eq!(
        parse(&unnamed).unwrap_err().to_string(),
        format!(
            "t.ssd: <System> (line {}): missing attribute name",
            line_of(&unnamed, "<ssd:System>")
        )
    );
}

#[test]
fn connections_are_refused_when_transformed_or_to_the_system() {
    for transformation in [
        "LinearTransformation",
        "BooleanMappingTransformation",
        "IntegerMappingTransformation",
        "EnumerationMappingTransformation",
    ] {
        assert_refused(
            &format!(
                "<ssd:Connections>\n<ssd:Connection startElement=\"a\" startConnector=\"y\" \
                 endElement=\"b\" endConnector=\"u\"><ssc:{transformation}/></ssd:Connection>\
                 </ssd:Connections>"
            ),
            "<ssd:Connection ",
            "Connection",
            "connection transformations are not supported by the harness",
        );
    }
    for (missing, attribute) in [
        ("startConnector=\"y\"", "startConnector"),
        ("endConnector=\"u\"", "endConnector"),
    ] {
        let connection = "<ssd:Connections>\n<ssd:Connection startElement=\"a\" \
                          startConnector=\"y\" endElement=\"b\" endConnector=\"u\"/>\
                          </ssd:Connections>";
        assert_refused(
            &connection.replace(missing, ""),
            "<ssd:Connection ",
            "<Connection>",
            &format!("missing attribute {attribute}"),
        );
    }
    for end in ["startElement=\"a\"", "endElement=\"b\""] {
        let connection = "<ssd:Connections>\n<ssd:Connection startElement=\"a\" \
                          startConnector=\"y\" endElement=\"b\" endConnector=\"u\"/>\
                          </ssd:Connections>";
        assert_refused(
            &connection.replace(end, ""),
            "<ssd:Connection ",
            "Connection",
            "a connection to the system's own connectors (no startElement or endElement) is \
             not supported by the harness",
        );
    }
}

#[test]
fn a_component_refuses_what_the_harness_cannot_honour() {
    let component = |attributes: &str, children: &str| {
        format!(
            "<ssd:Elements>\n<ssd:Component name=\"a\" source=\"a.fmu\" {attributes}>\n\
             {children}</ssd:Component></ssd:Elements>"
        )
    };
    assert_refused(
        "<ssd:Elements>\n<ssd:Component source=\"a.fmu\"/></ssd:Elements>",
        "<ssd:Component",
        "<Component>",
        "missing attribute name",
    );
    assert_refused(
        "<ssd:Elements>\n<ssd:Component name=\"a\"/></ssd:Elements>",
        "<ssd:Component",
        "<Component>",
        "missing attribute source",
    );
    assert_refused(
        &component("type=\"application/x-fmu-sourcecode\"", ""),
        "<ssd:Component",
        "Component \"a\"",
        "type \"application/x-fmu-sourcecode\": the harness runs \
         application/x-fmu-sharedlibrary",
    );
    assert_refused(
        &component("implementation=\"ModelExchange\"", ""),
        "<ssd:Component",
        "Component \"a\"",
        "implementation \"ModelExchange\": the harness runs CoSimulation",
    );
    assert_refused(
        &component(
            "",
            "<ssd:Connectors><ssd:Connector name=\"x\" kind=\"in\"/></ssd:Connectors>",
        ),
        "<ssd:Connector ",
        "Component \"a\"/Connector \"x\"",
        "kind: expected input, output, parameter, calculatedParameter or inout but was \"in\"",
    );
    assert_refused(
        &component(
            "",
            "<ssd:Connectors><ssd:Connector name=\"x\"/></ssd:Connectors>",
        ),
        "<ssd:Connector ",
        "<Connector>",
        "missing attribute kind",
    );
    let binding = |attributes: &str, children: &str| {
        component(
            "",
            &format!(
                "<ssd:ParameterBindings><ssd:ParameterBinding {attributes}>{children}\
                 </ssd:ParameterBinding></ssd:ParameterBindings>"
            ),
        )
    };
    assert_refused(
        &binding("source=\"p.ssv\"", "<ssd:ParameterMapping/>"),
        "<ssd:ParameterBinding ",
        "Component \"a\"/ParameterBinding",
        "parameter mappings are not supported by the harness",
    );
    assert_refused(
        &binding("type=\"text/csv\"", ""),
        "<ssd:ParameterBinding ",
        "Component \"a\"/ParameterBinding",
        "type \"text/csv\": expected application/x-ssp-parameter-set",
    );
    assert_refused(
        &binding("", ""),
        "<ssd:ParameterBinding ",
        "Component \"a\"/ParameterBinding",
        "needs a source attribute or <ssd:ParameterValues>",
    );
    assert_refused(
        &binding(
            "prefix=\"b.\"",
            "<ssd:ParameterValues><ssv:ParameterSet><ssv:Parameters>\n\
             <ssv:Parameter name=\"a.kp\"><ssv:Real value=\"1\"/></ssv:Parameter>\
             </ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues>",
        ),
        "<ssv:Parameter ",
        "Parameter \"a.kp\"",
        "the name does not start with the binding's prefix \"b.\"",
    );
}

/// The root element's version attribute in [`ssd`].
const ROOT_VERSION: &str = "Description version=\"1.0\"";

/// Issue 15: the description's version must be SSP 1.x (or the 2017 draft libcosim reads):
/// another is refused with the version named, the draft is read.
#[test]
fn issue_15_only_an_ssp_1_version_or_the_draft_is_read() {
    let text = ssd(&format!("<ssd:Elements>{COMPONENT_A}</ssd:Elements>"));
    for accepted in ["1.0", "1.0.1", "Draft20171219"] {
        let with = text.replace(ROOT_VERSION, &format!("Description version=\"{accepted}\""));
        assert_eq!(parse(&with).expect(accepted).version, accepted);
    }
    for refused in ["2.0", "0.9", "draft"] {
        let with = text.replace(ROOT_VERSION, &format!("Description version=\"{refused}\""));
        let error = parse(&with).expect_err(refused).to_string();
        let expected = format!("version: expected an SSP 1.x version but was {refused:?}");
        assert!(error.ends_with(&expected), "{error}");
    }
}

/// Issue 15: a default experiment may end where it starts but not before.
#[test]
fn issue_15_a_default_experiment_ending_before_its_start_is_refused() {
    let with = |start: &str, stop: &str| {
        ssd(&format!("<ssd:Elements>{COMPONENT_A}</ssd:Elements>")).replace(
            "</ssd:System>\n",
            &format!(
                "</ssd:System>\n  <ssd:DefaultExperiment startTime=\"{start}\" stopTime=\"{stop}\"/>\n"
            ),
        )
    };
    let equal = parse(&with("1.5", "1.5")).unwrap();
    assert_eq!(
        equal.default_experiment,
        Some(SspDefaultExperiment {
            start_time: Some(1.5),
            stop_time: Some(1.5),
        })
    );
    let text = with("2", "1");
    let error = parse(&text).unwrap_err().to_string();
    let line = line_of(&text, "<ssd:DefaultExperiment");
    assert_eq!(
        error,
        format!("t.ssd: DefaultExperiment (line {line}): stopTime 1 is before startTime 2")
    );
}
