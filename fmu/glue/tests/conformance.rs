//! Issue 13: the glue's XML writer and the shared typed reader (`dualv-fmi2-description`,
//! the co-simulation master's) check each other. The writer's XML of a model with every
//! variable type reads back as its table; a change to any one attribute is caught, and named.
#![cfg(feature = "conformance")]
mod common;

use dualv_fmi2::conformance::{check_generated_file, compare, parse, start_value_problems};
use dualv_fmi2::xml::model_description;
use dualv_fmi2::{
    CodecError, Environment, Experiment, Log, Model, ModelFailure, ModelInfo, StateReader,
    StateWriter,
};

#[test]
fn issue_13_the_shared_reader_reads_the_writers_xml_as_the_table() {
    let xml = model_description(&common::INFO);
    let read = parse(&xml).expect("the shared reader accepts the writer's XML");
    assert_eq!(read.model_variables.len(), common::INFO.variables.len());
    let problems = compare(&common::INFO, &xml);
    assert!(problems.is_empty(), "{problems:#?}");
}

#[test]
fn issue_13_a_changed_attribute_is_caught_and_named() {
    let xml = model_description(&common::INFO);
    // (what the writer wrote, a wrong version, what the problem must name)
    let cases = [
        (
            r#"<Real unit="1/s" start="2.0"/>"#,
            r#"<Real unit="1/s" start="2.5"/>"#,
            "k start",
        ),
        (
            r#"name="u" valueReference="2""#,
            r#"name="u" valueReference="12""#,
            "u valueReference",
        ),
        (
            r#"variability="tunable""#,
            r#"variability="fixed""#,
            "k variability",
        ),
        (
            r#"<Enumeration declaredType="Mode" start="1"/>"#,
            r#"<Enumeration declaredType="Mode" start="2"/>"#,
            "mode start",
        ),
        (
            r#"<Boolean start="false"/>"#,
            r#"<Boolean start="true"/>"#,
            "flag start",
        ),
        (
            r#"<String start=""/>"#,
            r#"<String start="x"/>"#,
            "label start",
        ),
        (r#"<Integer/>"#, r#"<Integer start="0"/>"#, "steps"),
        (
            r#"<Real unit="1/s" start="2.0"/>"#,
            r#"<Real start="2.0"/>"#,
            "k unit",
        ),
        (
            r#"<Category name="logCalls""#,
            r#"<Category name="logOther""#,
            "logCalls",
        ),
    ];
    for (written, wrong, named) in cases {
        assert!(
            xml.contains(written),
            "the writer no longer writes {written}"
        );
        let changed = xml.replacen(written, wrong, 1);
        let problems = compare(&common::INFO, &changed);
        assert!(
            problems.iter().any(|p| p.contains(named)),
            "{wrong}: expected a problem naming {named:?} but got {problems:#?}"
        );
    }
}

#[test]
fn issue_13_an_xml_the_reader_refuses_is_a_problem() {
    let xml = model_description(&common::INFO).replacen(r#"unit="1/s""#, r#"unit="m/s""#, 1);
    let problems = compare(&common::INFO, &xml);
    assert!(
        problems.len() == 1 && problems[0].contains("m/s"),
        "{problems:#?}"
    );
}

/// The test integrator, wrong on purpose as `HOW` says: 0, its gain k does not start at
/// its declared start value; 1, its label cannot be read; 2, it does not start.
#[derive(Clone, Debug)]
struct Miswired<const HOW: u8>(common::Integrator);

impl<const HOW: u8> Model for Miswired<HOW> {
    const INFO: &'static ModelInfo = &common::INFO;

    fn new(env: &Environment) -> Result<Self, ModelFailure> {
        if HOW == 2 {
            return Err(ModelFailure::error("no model today"));
        }
        let mut inner = common::Integrator::new(env)?;
        if HOW == 0 {
            inner.k = 3.0;
        }
        Ok(Miswired(inner))
    }
    fn get_real(&mut self, vr: u32) -> Result<f64, ModelFailure> {
        self.0.get_real(vr)
    }
    fn set_real(&mut self, vr: u32, value: f64) -> Result<(), ModelFailure> {
        self.0.set_real(vr, value)
    }
    fn get_integer(&mut self, vr: u32) -> Result<i32, ModelFailure> {
        self.0.get_integer(vr)
    }
    fn get_boolean(&mut self, vr: u32) -> Result<bool, ModelFailure> {
        self.0.get_boolean(vr)
    }
    fn get_string(&mut self, vr: u32) -> Result<String, ModelFailure> {
        if HOW == 1 {
            return Err(ModelFailure::error("unreadable"));
        }
        self.0.get_string(vr)
    }
    fn set_string(&mut self, vr: u32, value: &str) -> Result<(), ModelFailure> {
        self.0.set_string(vr, value)
    }
    fn exit_initialization(
        &mut self,
        e: &Experiment,
        log: &mut Log<'_>,
    ) -> Result<(), ModelFailure> {
        self.0.exit_initialization(e, log)
    }
    fn do_step(&mut self, t: f64, h: f64, log: &mut Log<'_>) -> Result<(), ModelFailure> {
        self.0.do_step(t, h, log)
    }
    fn write_state(&self, out: &mut StateWriter) {
        self.0.write_state(out)
    }
    fn read_state(&mut self, r: &mut StateReader<'_>) -> Result<(), CodecError> {
        self.0.read_state(r)
    }
}

fn env() -> Environment {
    Environment {
        instance_name: "test".into(),
        resource_dir: None,
    }
}

/// Issue 15: a variable that does not start at its declared start value, one that cannot
/// be read and a model that does not start are each reported, named; the integrator as it
/// is has no problem.
#[test]
fn issue_15_start_value_problems_name_what_differs() {
    assert!(start_value_problems::<common::Integrator>(&env()).is_empty());
    assert_eq!(
        start_value_problems::<Miswired<0>>(&env()),
        ["k: value differs from its start value"]
    );
    let unreadable = start_value_problems::<Miswired<1>>(&env());
    assert_eq!(unreadable, ["label: unreadable"]);
    assert_eq!(
        start_value_problems::<Miswired<2>>(&env()),
        ["model does not start: no model today"]
    );
}

/// Issue 15: a committed file that matches the generated text passes; one that differs or
/// is missing is reported with its path (with DUALV_BLESS set the file is rewritten
/// instead, and the test checks that).
#[test]
fn issue_15_a_generated_file_is_checked_against_the_committed_one() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("modelDescription.xml");
    std::fs::write(&path, "<a/>\n").unwrap();
    if std::env::var_os("DUALV_BLESS").is_some() {
        assert_eq!(check_generated_file(&path, "<b/>\n"), None);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "<b/>\n");
        return;
    }
    assert_eq!(check_generated_file(&path, "<a/>\n"), None);
    let differs = check_generated_file(&path, "<b/>\n").expect("a difference");
    assert!(
        differs.contains("differs from what the code generates"),
        "{differs}"
    );
    assert!(differs.contains(&path.display().to_string()), "{differs}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "<a/>\n",
        "not rewritten"
    );
    let missing = dir.path().join("missing.xml");
    let unread = check_generated_file(&missing, "<a/>\n").expect("a missing file");
    assert!(unread.starts_with("cannot read"), "{unread}");
}
