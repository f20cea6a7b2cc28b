//! The Gauss-Seidel order against orders worked out by hand (issue 15: the Dual-V system's
//! test derived its expected order from the same dependency query the ordering uses). Each
//! system is built here from two kinds of component: `G`, a static gain whose input feeds
//! through to its output, and `L`, a lag whose output depends on no input (the harness's
//! fixture model descriptions, opened without binaries). Rule: a component whose input feeds
//! through comes after the component driving that input; otherwise declaration order.
//! Jacobi, which delays every connection, is refused only a loop of variables.
mod common;

use std::path::Path;

use dualv_harness::order::gauss_seidel_order;
use dualv_harness::plan::Plan;
use dualv_harness::{Algorithm, Error, SimulationOptions, System};

/// Writes the system's SSD, and the two description-only FMUs it refers to, into `dir`.
/// `components` are (name, 'G' or 'L'); `connections` are (from component, to component),
/// always output `y` to input `u`.
fn write_system(dir: &Path, components: &[(&str, char)], connections: &[(&str, &str)]) -> System {
    let mut elements = String::new();
    for (name, kind) in components {
        let source = match kind {
            'G' => "LinearGain.fmu",
            'L' => "LinearLag.fmu",
            other => panic!("unknown component kind {other}"),
        };
        elements += &format!(
            r#"<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="{source}">
          <ssd:Connectors>
            <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
            <ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector>
          </ssd:Connectors>
        </ssd:Component>
"#
        );
    }
    let mut wiring = String::new();
    for (from, to) in connections {
        wiring += &format!(
            r#"<ssd:Connection startElement="{from}" startConnector="y" endElement="{to}" endConnector="u"/>
"#
        );
    }
    open_system(dir, "ByHand", &elements, &wiring, &[])
}

/// Writes the description-only FMUs (LinearGain, LinearLag and `extra`, as (file, XML)) and
/// an SSD named `name` with `elements` and `wiring` into `dir`, and opens it.
fn open_system(
    dir: &Path,
    name: &str,
    elements: &str,
    wiring: &str,
    extra: &[(&str, String)],
) -> System {
    let fixtures = [
        ("LinearGain.fmu", common::gain_xml()),
        ("LinearLag.fmu", common::lag_xml()),
    ];
    for (file, xml) in fixtures.iter().chain(extra) {
        std::fs::create_dir_all(dir.join(file)).unwrap();
        std::fs::write(dir.join(file).join("modelDescription.xml"), xml).unwrap();
    }
    let ssd = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="{name}"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="{name}">
    <ssd:Elements>
{elements}    </ssd:Elements>
    <ssd:Connections>
{wiring}    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#
    );
    let path = dir.join(format!("{name}.ssd"));
    std::fs::write(&path, ssd).unwrap();
    System::open(&path, None).unwrap_or_else(|e| panic!("{e}"))
}

fn order(components: &[(&str, char)], connections: &[(&str, &str)]) -> Result<Vec<usize>, Error> {
    let dir = tempfile::tempdir().unwrap();
    gauss_seidel_order(&write_system(dir.path(), components, connections))
}

#[test]
fn issue_15_orders_worked_out_by_hand() {
    // (what, components in declaration order, connections, expected order).
    type Case<'a> = (
        &'a str,
        &'a [(&'a str, char)],
        &'a [(&'a str, &'a str)],
        &'a [usize],
    );
    let cases: &[Case] = &[
        (
            // lag -> g1 -> g2 -> g3 -> lag, declared backwards: each gain waits for its driver.
            "feedthrough chain declared backwards",
            &[("g3", 'G'), ("g2", 'G'), ("g1", 'G'), ("lag", 'L')],
            &[("lag", "g1"), ("g1", "g2"), ("g2", "g3"), ("g3", "lag")],
            &[3, 2, 1, 0],
        ),
        (
            // Two lags in a loop: no feedthrough, nothing to wait for.
            "lags only",
            &[("a", 'L'), ("b", 'L')],
            &[("a", "b"), ("b", "a")],
            &[0, 1],
        ),
        (
            // The gain waits for lag_a; lag_b, fed by the gain, does not feed through, so it
            // keeps its place at the end.
            "gain between two lags",
            &[("gain", 'G'), ("lag_a", 'L'), ("lag_b", 'L')],
            &[("lag_a", "gain"), ("gain", "lag_b"), ("lag_b", "lag_a")],
            &[1, 0, 2],
        ),
        (
            // One lag drives two gains, declared before it: the lag first, then the gains in
            // declaration order.
            "fan-out from a lag",
            &[("g2", 'G'), ("g1", 'G'), ("lag", 'L')],
            &[("lag", "g1"), ("lag", "g2"), ("g1", "lag")],
            &[2, 0, 1],
        ),
        (
            // A loop through a lag is not algebraic: lag, then g1, then g2.
            "loop broken by a lag",
            &[("g1", 'G'), ("g2", 'G'), ("lag", 'L')],
            &[("g1", "g2"), ("g2", "lag"), ("lag", "g1")],
            &[2, 0, 1],
        ),
        (
            // A gain driving a lag: the lag's input does not feed through, declaration order.
            "gain into a lag",
            &[("lag", 'L'), ("gain", 'G')],
            &[("gain", "lag")],
            &[0, 1],
        ),
    ];
    for (what, components, connections, expected) in cases {
        assert_eq!(
            order(components, connections).unwrap_or_else(|e| panic!("{what}: {e}")),
            *expected,
            "{what}"
        );
    }
}

#[test]
fn issue_15_a_loop_of_gains_is_refused_naming_every_variable_on_it() {
    let result = order(
        &[("g1", 'G'), ("g2", 'G'), ("g3", 'G')],
        &[("g1", "g2"), ("g2", "g3"), ("g3", "g1")],
    );
    let Err(error @ Error::AlgebraicLoop { .. }) = result else {
        panic!("a loop of three gains must be refused, got {result:?}");
    };
    let Error::AlgebraicLoop { cycle } = &error else {
        unreachable!()
    };
    let mut on_the_loop = cycle.clone();
    on_the_loop.sort();
    assert_eq!(
        on_the_loop,
        ["g1.u", "g1.y", "g2.u", "g2.y", "g3.u", "g3.y"],
        "{cycle:?}"
    );
    let message = error.to_string();
    assert!(
        message.contains("algebraic loop") && message.contains("g2.u"),
        "the message must say what is wrong and where: {message}"
    );
}

/// A description-only FMU `Split`: input `u` feeds through to `y` but not to `z`, which
/// depends on no input (the one shape that makes a cycle between components without a
/// cycle between variables).
fn split_xml() -> String {
    r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Split" guid="{5d0f7c1e-3a61-4e0b-9d1f-15c0a7e2b001}">
  <CoSimulation modelIdentifier="Split"/>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
      <Real start="0"/>
    </ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="2" dependencies="1"/>
      <Unknown index="3" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="2"/>
      <Unknown index="3"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
"#
    .to_string()
}

/// A lag (placed first: nothing feeds through into it), then `split.z -> gain.u` and
/// `gain.y -> split.u`: no variable feeds back into itself (z depends on no input), yet each
/// of split and gain has a feedthrough input driven by the other, so neither can go first.
#[test]
fn issue_15_a_cycle_between_components_names_only_the_components_on_it() {
    let dir = tempfile::tempdir().unwrap();
    let component = |name: &str, source: &str, connectors: &[(&str, &str)]| {
        let connectors: String = connectors
            .iter()
            .map(|(c, kind)| {
                format!(r#"<ssd:Connector name="{c}" kind="{kind}"><ssc:Real/></ssd:Connector>"#)
            })
            .collect();
        format!(
            r#"<ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="{source}"><ssd:Connectors>{connectors}</ssd:Connectors></ssd:Component>
"#
        )
    };
    let elements = component("lag", "LinearLag.fmu", &[("u", "input"), ("y", "output")])
        + &component(
            "split",
            "Split.fmu",
            &[("u", "input"), ("y", "output"), ("z", "output")],
        )
        + &component("gain", "LinearGain.fmu", &[("u", "input"), ("y", "output")]);
    let connection = |from: &str, out: &str, to: &str, inp: &str| {
        format!(
            r#"<ssd:Connection startElement="{from}" startConnector="{out}" endElement="{to}" endConnector="{inp}"/>
"#
        )
    };
    let wiring = connection("split", "z", "gain", "u")
        + &connection("gain", "y", "split", "u")
        + &connection("split", "y", "lag", "u");
    let system = open_system(
        dir.path(),
        "Split",
        &elements,
        &wiring,
        &[("Split.fmu", split_xml())],
    );
    let result = gauss_seidel_order(&system);
    let Err(Error::AlgebraicLoop { cycle }) = &result else {
        panic!("a cycle between components must be refused, got {result:?}");
    };
    let mut named = cycle.clone();
    named.sort();
    assert_eq!(
        named,
        ["gain (direct feedthrough)", "split (direct feedthrough)"],
        "the lag was placed; only the two components waiting for each other are on the cycle"
    );
    // Jacobi delays every connection: the same system is planned, in the declared order.
    let jacobi = SimulationOptions {
        algorithm: Algorithm::Jacobi,
        ..SimulationOptions::default()
    };
    let plan = Plan::new(&system, &jacobi, None).unwrap();
    assert_eq!(plan.order, [0, 1, 2]);
}
