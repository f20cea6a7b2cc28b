//! Parsing and checking `modelDescription.xml`: the valid fixtures parse to the expected
//! structures; every malformed or inconsistent one is refused with a message that names
//! the element.
use std::path::{Path, PathBuf};

use dualv_harness::model_description::*;

fn fixture(relative: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(relative)
}

#[test]
fn lag_fixture_parses_with_all_attributes() {
    let md = ModelDescription::from_file(&fixture("linear_lag/modelDescription.xml")).unwrap();
    assert_eq!(md.model_name, "LinearLag");
    assert_eq!(md.guid, "{8c4e810f-3df3-4a00-8276-176fa3c9f000}");
    assert_eq!(md.variable_naming_convention, NamingConvention::Structured);
    assert_eq!(md.co_simulation.model_identifier, "LinearLag");
    assert!(md.co_simulation.can_handle_variable_communication_step_size);
    assert!(!md.co_simulation.can_get_and_set_fmu_state);
    assert_eq!(md.units.len(), 2);
    assert_eq!(md.units[0].base_unit.unwrap().exponents[2], -1);
    assert_eq!(md.log_categories.len(), 3);
    let de = md.default_experiment.unwrap();
    assert_eq!(
        (de.start_time, de.stop_time, de.step_size),
        (Some(0.0), Some(2.0), Some(0.01))
    );
    assert_eq!(md.model_variables.len(), 13);
    let a = md.variable("a").unwrap();
    assert_eq!(a.causality, Causality::Parameter);
    assert_eq!(a.variability, Variability::Fixed);
    assert_eq!(a.start, Some(Value::Real(-1.0)));
    // The declared type's unit is inherited.
    assert_eq!(a.unit(), Some("1/s"));
    assert_eq!(a.effective_initial(), Some(Initial::Exact));
    let y = md.variable("y").unwrap();
    assert_eq!(y.effective_initial(), Some(Initial::Calculated));
    assert_eq!(md.variable("steps").unwrap().base_type(), BaseType::Integer);
    assert_eq!(
        md.variable("positive").unwrap().base_type(),
        BaseType::Boolean
    );
    assert_eq!(
        md.variable("label").unwrap().start,
        Some(Value::String("lag".into()))
    );
    assert_eq!(md.model_structure.outputs.len(), 3);
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![]));
    // The lag has no direct feedthrough.
    assert!(md.output_input_dependencies(1).is_empty());
}

#[test]
fn gain_fixture_declares_direct_feedthrough() {
    let md = ModelDescription::from_file(&fixture("linear_gain/modelDescription.xml")).unwrap();
    let y = md.variable_position("y").unwrap();
    assert_eq!(md.output_input_dependencies(y), vec![0]);
    assert_eq!(
        md.model_structure.outputs[0].dependencies_kind,
        Some(vec![DependencyKind::Constant])
    );
}

/// Each invalid fixture, the element its error must name and a phrase of the message.
const INVALID: &[(&str, &str, &str)] = &[
    (
        "output_not_listed",
        "ModelStructure/Outputs",
        "output variable 2 (\"y\") is not listed",
    ),
    (
        "unsorted_outputs",
        "ModelStructure/Outputs/Unknown[2]",
        "sorted",
    ),
    (
        "dependency_out_of_range",
        "ModelStructure/Outputs/Unknown[1]",
        "1..=10",
    ),
    (
        "dependency_on_parameter",
        "Unknown index=\"2\"",
        "neither an input nor a state",
    ),
    (
        "integer_continuous",
        "ScalarVariable[8] \"steps\"",
        "illegal for a Integer",
    ),
    (
        "input_with_initial",
        "ScalarVariable[1] \"u\"",
        "initial Exact is illegal",
    ),
    (
        "parameter_without_start",
        "ScalarVariable[5] \"c\"",
        "start value is required",
    ),
    (
        "calculated_output_with_start",
        "ScalarVariable[2] \"y\"",
        "start value is forbidden",
    ),
    (
        "undeclared_unit",
        "ScalarVariable[7] \"discard_at\"/Real",
        "unit \"ms\" is not declared",
    ),
    (
        "unknown_declared_type",
        "ScalarVariable[3] \"a\"/Real",
        "declaredType \"Speed\"",
    ),
    (
        "duplicate_name",
        "ScalarVariable[5] \"b\"",
        "name used by an earlier variable",
    ),
    (
        "duplicate_value_reference",
        "ScalarVariable \"c\"",
        "valueReference 3 of type Real",
    ),
    (
        "wrong_fmi_version",
        "fmiModelDescription",
        "expected \"2.0\" but was \"3.0\"",
    ),
    (
        "bad_start_value",
        "ScalarVariable[3] \"a\"/Real",
        "start: expected a real number",
    ),
    ("bad_model_identifier", "CoSimulation", "C identifier"),
    (
        "children_out_of_order",
        "fmiModelDescription/DefaultExperiment",
        "schema's order",
    ),
    (
        "no_co_simulation",
        "fmiModelDescription",
        "missing element <CoSimulation>",
    ),
    (
        "two_type_elements",
        "ScalarVariable[1] \"u\"",
        "found Real, Integer",
    ),
    (
        "missing_value_reference",
        "ScalarVariable[5] \"c\"",
        "missing attribute valueReference",
    ),
    (
        "dependencies_kind_length",
        "ModelStructure/Outputs/Unknown[1]",
        "2 entries",
    ),
    (
        "negative_step_size",
        "DefaultExperiment",
        "stepSize must be positive",
    ),
    (
        "unknown_causality",
        "ScalarVariable[1] \"u\"",
        "but was \"inpt\"",
    ),
];

/// Fixtures whose faults are in structure Co-Simulation does not use (issue 12, item 9):
/// accepted with a warning that names the element and says what is wrong.
const WARNED: &[(&str, &str)] = &[
    (
        "initial_unknown_missing",
        "ModelStructure/InitialUnknowns: variable 2 (\"y\")",
    ),
    (
        "initial_unknown_extra",
        "ModelStructure/InitialUnknowns: variable 1 (\"u\") must not be listed",
    ),
];

#[test]
fn issue_12_bookkeeping_structure_is_a_warning_not_an_error() {
    for (name, phrase) in WARNED {
        let path = fixture(&format!("invalid/{name}.xml"));
        let md = ModelDescription::from_file(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(md.warnings.len(), 1, "{name}: {:?}", md.warnings);
        assert!(md.warnings[0].contains(phrase), "{name}: {:?}", md.warnings);
    }
    // BouncingBall's case: a derivative that depends on a parameter.
    let path = fixture("structure/derivative_on_parameter.xml");
    let md = ModelDescription::from_file(&path).unwrap();
    assert_eq!(
        md.warnings,
        [
            "ModelStructure/Derivatives/Unknown index=\"12\": depends on variable \
          3 (\"a\"), which is neither an input nor a state"
        ]
    );
    // The valid fixtures have none.
    let lag = ModelDescription::from_file(&fixture("linear_lag/modelDescription.xml")).unwrap();
    assert!(lag.warnings.is_empty(), "{:?}", lag.warnings);
}

#[test]
fn every_invalid_fixture_is_refused_naming_the_element() {
    for (name, element, phrase) in INVALID {
        let path = fixture(&format!("invalid/{name}.xml"));
        match ModelDescription::from_file(&path) {
            Ok(_) => panic!("{name}: accepted"),
            Err(Error::ModelDescription {
                element: e,
                message,
                ..
            }) => {
                assert!(
                    e.contains(element),
                    "{name}: element {e:?} lacks {element:?}"
                );
                let full = format!("{e}: {message}");
                assert!(full.contains(phrase), "{name}: {full:?} lacks {phrase:?}");
            }
            Err(other) => panic!("{name}: unexpected error {other}"),
        }
    }
}

#[test]
fn every_invalid_fixture_is_listed() {
    let mut on_disk: Vec<String> = std::fs::read_dir(fixture("invalid"))
        .unwrap()
        .map(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .trim_end_matches(".xml")
                .to_string()
        })
        .filter(|n| n != "malformed_xml")
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = INVALID.iter().map(|(n, _, _)| n.to_string()).collect();
    listed.extend(WARNED.iter().map(|(n, _)| n.to_string()));
    listed.sort();
    assert_eq!(on_disk, listed);
}

#[test]
fn malformed_xml_reports_line_and_open_element() {
    let path = fixture("invalid/malformed_xml.xml");
    match ModelDescription::from_file(&path) {
        Err(Error::XmlSyntax { line, element, .. }) => {
            assert_eq!(line, 26);
            assert_eq!(element.as_deref(), Some("ScalarVariable"));
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn empty_and_non_fmi_documents_are_refused() {
    let p = Path::new("inline.xml");
    assert!(matches!(
        ModelDescription::parse("", p),
        Err(Error::XmlSyntax { .. })
    ));
    let err = ModelDescription::parse("<fmiModelDescriptio/>", p).unwrap_err();
    assert!(
        err.to_string().contains("expected the root element"),
        "{err}"
    );
    let err = ModelDescription::parse("<fmiModelDescription fmiVersion=\"2.0\"/>", p).unwrap_err();
    assert!(err.to_string().contains("modelName"), "{err}");
}
