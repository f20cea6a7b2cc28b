//! The shipped Dual-V closed-loop system against the project's model descriptions (the
//! controller's at the repository root, the plant's in fmu/plant): every connector,
//! connection, unit and parameter must resolve. Runs without binaries: it checks the
//! description, not the dynamics (verification/tests/fmi_closed_loop.rs and
//! tests/interop/test_harness_vs_fmpy.py run the built FMUs).
use std::path::{Path, PathBuf};

use dualv_harness::order::gauss_seidel_order;
use dualv_harness::System;

fn repository() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A folder `<dir>/<name>.fmu/` holding just a modelDescription.xml: enough for the
/// harness to open the FMU and check a system against it.
fn description_only(dir: &Path, name: &str, xml: &Path) {
    let root = dir.join(format!("{name}.fmu"));
    std::fs::create_dir_all(&root).unwrap();
    std::fs::copy(xml, root.join("modelDescription.xml")).unwrap();
}

#[test]
fn shipped_closed_loop_resolves_against_the_project_fmus() {
    let dir = tempfile::tempdir().unwrap();
    description_only(
        dir.path(),
        "DualVController",
        &repository().join("modelDescription.xml"),
    );
    description_only(
        dir.path(),
        "DualVPlant",
        &repository().join("fmu/plant/modelDescription.xml"),
    );
    let ssd = Path::new(env!("CARGO_MANIFEST_DIR")).join("systems/dualv_closed_loop.ssd");
    let system = System::open(&ssd, Some(dir.path())).unwrap();
    assert_eq!(system.components.len(), 2);
    assert_eq!(system.connections.len(), 8);
    assert!(system
        .connections
        .iter()
        .all(|c| c.factor == 1.0 && c.offset == 0.0));
    assert_eq!(system.default_step_size, Some(1e-4));
    assert_eq!(system.default_stop_time, Some(14.5));
    // The controller (component 0) computes tau(t_k) from q(t_k): its description must say
    // so, and the plant (component 1), whose q depends on no input, must then be stepped
    // first. The order is written out, not derived from the same dependency query the
    // ordering uses (issue 15).
    let md = &system.components[0].fmu.model_description;
    for j in 1..=4 {
        let tau = md.variable_position(&format!("tau[{j}]")).unwrap();
        let q = md.variable_position(&format!("q[{j}]")).unwrap();
        assert!(
            md.output_input_dependencies(tau).contains(&q),
            "the controller must declare tau[{j}] directly dependent on q[{j}]"
        );
    }
    assert_eq!(gauss_seidel_order(&system).unwrap(), [1, 0]);
    // No parameter is bound (libcosim aborts on an ssv:Enumeration value, issue 12): the
    // controller runs its default timing. The step is the OSP annotation's.
    assert!(system.components.iter().all(|c| c.start_values.is_empty()));
    assert!(matches!(
        system.default_step_origin,
        Some(dualv_harness::ssp::StepOrigin::OspAnnotation { .. })
    ));
}
