//! Issue 6: the closed loop through the FMI C ABI (the two FMUs, the shipped SSP system, the
//! harness' Gauss-Seidel master) reproduces the Rust-only closed loop point by point: same
//! grid, zero computation delay in both. Needs the built FMUs: `DUALV_FMU_DIR` (set by
//! scripts/test-all.sh) or out/fmu.
use std::path::PathBuf;

use dualv_control::ControllerConfig;
use dualv_model::Model;
use dualv_trajectory::{Program, Timing};
use dualv_verification::fmi::{agreement, simulate_fmi, FmiOptions};
use dualv_verification::{simulate, RunOptions};

fn fmu_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("DUALV_FMU_DIR") {
        return Some(PathBuf::from(dir));
    }
    let local = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../out/fmu");
    local.join("DualVController.fmu").is_file().then_some(local)
}

#[test]
fn fmi_closed_loop_matches_the_rust_only_loop_in_both_timings() {
    let Some(dir) = fmu_dir() else {
        eprintln!(
            "skipped: no FMUs (set DUALV_FMU_DIR or run cargo run -p dualv-fmu-pack --release \
             -- out/fmu)"
        );
        return;
    };
    let model = Model::dual_v();
    let config = ControllerConfig::for_model(&model).unwrap();
    for (timing, name) in [
        (Timing::Classical, "classical"),
        (Timing::PROPOSED, "trapezoid"),
    ] {
        let options = FmiOptions {
            settings: vec![("controller.timing".into(), name.into())],
            ..FmiOptions::new(&dir)
        };
        let run = simulate_fmi(&options, &model).unwrap();
        let program = Program::reference(timing).unwrap();
        let settle = run.result.grid.stop_time - program.duration();
        let reference = simulate(
            program,
            model.clone(),
            config,
            &RunOptions {
                settle,
                ..RunOptions::new(model.clone())
            },
        )
        .unwrap();
        assert_eq!(run.records.len(), reference.len(), "{name}");
        let a = agreement(&run.records, &reference);
        // Measured: 8e-16 m and 9e-11 N m (torques up to 46 N m). A one-step delay in the
        // master would make these micrometres and newton metres.
        assert!(a.time < 1e-12, "{name}: {a:?}");
        assert!(a.position < 1e-12, "{name}: {a:?}");
        assert!(a.torque < 1e-8, "{name}: {a:?}");
        // The projection holds through the FMI: no internal torque is sent.
        assert!(run
            .records
            .iter()
            .all(|r| r.internal_sent < 1e-9 && r.internal_before.is_finite()));
    }
}
