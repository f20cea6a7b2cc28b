//! An independent MainDevice against the emulated drives (feature `ethercat`): SOEM through
//! pysoem (`tests/interop/pysoem_maindevice.py`, from `.venv`, see
//! `scripts/setup-python.sh`) on one end of a veth pair, four emulated CiA 402 drives (ESC
//! with SII and CoE) served on the other, in a network namespace the test makes. pysoem
//! must find the drives with their described identities, read objects over CoE, map the
//! process data, reach OP, and read the inputs the emulator presents while the emulator
//! receives the outputs pysoem writes. Skipped with the reason where namespaces cannot be
//! made (not root) or `.venv` has no pysoem.
#![cfg(feature = "ethercat")]

mod emulator;
mod veth;

use std::path::PathBuf;
use std::process::Command;

use dualv_runtime::ethercat::Direction;
use emulator::description::DriveDescription;
use emulator::dictionary::Dictionary;
use emulator::esc::AlState;
use emulator::esc::Line;
use serde_json::Value;
use veth::drive_line::{configured_drive_line, drive_line, image};
use veth::frame_server::FrameServer;
use veth::namespace::{Namespace, Unavailable, MAINDEVICE_END};

const DRIVES: usize = 4;
/// Process-data exchanges pysoem makes in OP.
const CYCLES: usize = 10;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// `.venv/bin/python` when it imports pysoem; otherwise `None` after printing the skip.
fn python_with_pysoem() -> Option<PathBuf> {
    let python = root().join(".venv/bin/python");
    let imports = Command::new(&python)
        .args(["-c", "import pysoem"])
        .status()
        .is_ok_and(|status| status.success());
    if !imports {
        veth::skip(&format!(
            "{} cannot import pysoem (run scripts/setup-python.sh)",
            python.display()
        ));
        return None;
    }
    Some(python)
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Runs the pysoem MainDevice in the namespace; its JSON report.
fn run_pysoem(namespace: &Namespace, python: &PathBuf, outputs: &[Vec<u8>]) -> Value {
    let script = root().join("tests/interop/pysoem_maindevice.py");
    let outputs: Vec<String> = outputs.iter().map(|o| hex(o)).collect();
    let out = Command::new("ip")
        .args(["netns", "exec", namespace.name()])
        .arg(python)
        .arg(script)
        .args([
            "--interface",
            MAINDEVICE_END,
            "--cycles",
            &CYCLES.to_string(),
        ])
        .args(["--outputs", &outputs.join(",")])
        .output()
        .expect("run ip netns exec");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let report: Value = serde_json::from_str(stdout.trim())
        .unwrap_or_else(|e| panic!("pysoem printed no report ({e}): {stdout}\n{stderr}"));
    assert!(
        out.status.success(),
        "pysoem stopped: {}\nreport: {report:#}\nstderr: {stderr}",
        report["error"]
    );
    report
}

/// Drives that assign no PDO by CoE (their assignment cleared): SOEM then takes the
/// process data sizes from the SII's PDO categories.
#[test]
fn pysoem_reaches_op_on_unassigned_drives_over_veth_with_the_sii_mapping() {
    pysoem_reaches_op_and_exchanges_process_data(drive_line(DRIVES));
}

/// Configured drives: SOEM reads 0x1C12/0x1C13 and the mapping objects over CoE.
#[test]
fn pysoem_reaches_op_on_configured_drives_over_veth_with_the_mapping_read_by_coe() {
    pysoem_reaches_op_and_exchanges_process_data(configured_drive_line(DRIVES));
}

fn pysoem_reaches_op_and_exchanges_process_data(
    (line, descriptions): (Line, Vec<DriveDescription>),
) {
    let Some(python) = python_with_pysoem() else {
        return;
    };
    let namespace = match Namespace::create() {
        Ok(namespace) => namespace,
        Err(Unavailable(reason)) => return veth::skip(&reason),
    };
    let server = FrameServer::start(&namespace, line).expect("frame server");
    let inputs: Vec<Vec<u8>> = descriptions
        .iter()
        .enumerate()
        .map(|(p, d)| image(p, Direction::Tx, d.pdo_bytes(Direction::Tx)))
        .collect();
    let outputs: Vec<Vec<u8>> = descriptions
        .iter()
        .enumerate()
        .map(|(p, d)| image(p, Direction::Rx, d.pdo_bytes(Direction::Rx)))
        .collect();
    for (position, bytes) in inputs.iter().enumerate() {
        server.line().set_inputs(position, bytes);
    }

    let report = run_pysoem(&namespace, &python, &outputs);
    println!("pysoem: {report}");

    assert_eq!(report["found"], DRIVES);
    let process_bytes: u16 = descriptions
        .iter()
        .map(|d| d.pdo_bytes(Direction::Rx) + d.pdo_bytes(Direction::Tx))
        .sum();
    assert_eq!(report["io_map_bytes"], process_bytes);
    // One LRW: each drive's outputs written (+2 in SOEM's count) and inputs read (+1).
    assert_eq!(report["expected_wkc"], 3 * DRIVES);
    assert_eq!(report["wkc"], serde_json::json!(vec![3 * DRIVES; CYCLES]));
    let line = server.line();
    for (position, d) in descriptions.iter().enumerate() {
        let seen = &report["subdevices"][position];
        assert_eq!(seen["vendor_id"], d.identity.vendor_id, "{seen}");
        assert_eq!(seen["product_code"], d.identity.product_code, "{seen}");
        assert_eq!(seen["revision"], d.revision, "{seen}");
        assert_eq!(seen["name"], d.name.as_str(), "{seen}");
        assert_eq!(seen["state"], "OP", "{seen}");
        let sdo = &report["sdo"][position];
        assert_eq!(sdo["vendor_id"], d.identity.vendor_id, "{sdo}");
        let name = Dictionary::new(d.identity)
            .upload(0x1008, 0)
            .expect("0x1008");
        assert_eq!(
            sdo["device_name"],
            String::from_utf8(name).unwrap(),
            "{sdo}"
        );
        assert_eq!(report["inputs"][position], hex(&inputs[position]));
        assert_eq!(line.outputs(position), outputs[position].as_slice());
        assert!(line.output_writes(position) >= CYCLES as u64);
        assert_eq!(line.al_state(position), AlState::Op);
    }
    drop(line);
    server.finish().expect("frame server");
}
