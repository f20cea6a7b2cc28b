//! DualVController through its built binary, alone and in closed loop with DualVPlant's
//! binary through the reference experiment at h = 100 us.

use std::path::Path;
use std::ptr::null_mut;

use dualv_fmi2::conformance::parse;
use dualv_fmi2::ffi::fmi2FMUstate;
use dualv_fmi2::importer::{cdylib_path, Binary, Slave};

const OK: i32 = 0;
const WARNING: i32 = 1;
const ERROR: i32 = 3;

const Q: [u32; 4] = [1, 2, 3, 4];
const TAU: [u32; 4] = [11, 12, 13, 14];
const X_D: [u32; 3] = [31, 32, 33];
const FAULT: u32 = 73;
const PROGRAM: u32 = 109;
const PROGRAM_FILE: u32 = 113;
const SEGMENT: u32 = 72;
const PLANT_TAU: [u32; 4] = [1, 2, 3, 4];
const PLANT_Q: [u32; 4] = [11, 12, 13, 14];
const PLANT_X: [u32; 3] = [31, 32, 33];

fn guid(dir: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(dir)
        .join("modelDescription.xml");
    parse(&std::fs::read_to_string(path).unwrap()).unwrap().guid
}

fn resources() -> String {
    format!("file://{}/resources", env!("CARGO_MANIFEST_DIR"))
}

fn controller(bin: &Binary) -> Slave<'_> {
    bin.instantiate("controller", &guid("."), Some(&resources()), false)
}

fn init(s: &Slave<'_>) -> i32 {
    assert_eq!(s.setup(0.0, Some(14.5)), OK);
    assert_eq!(s.enter(), OK);
    s.exit()
}

/// How a master computes its communication points.
#[derive(Clone, Copy, Debug)]
enum Times {
    /// t_n = n h.
    Multiplied,
    /// t_(n+1) = t_n + h (OMSimulator, the compliance checker, fmpy's SSP runner).
    Added,
}

/// What a closed-loop run through the reference experiment gives.
struct ClosedLoop {
    /// Plate position x, y [m] at every communication point.
    positions: Vec<[f64; 2]>,
    /// RMS and peak of |X_d - X| [m].
    rms: f64,
    peak: f64,
    peak_tau: f64,
    segments: std::collections::BTreeSet<i32>,
    fault: bool,
}

/// The reference experiment (14.5 s) in closed loop with the plant's binary at step `h`
/// [s], the master setting q, reading tau, then stepping both.
fn closed_loop(cbin: &Binary, pbin: &Binary, h: f64, times: Times) -> ClosedLoop {
    let c = controller(cbin);
    let p = pbin.instantiate("plant", &guid("../plant"), None, false);
    assert_eq!(init(&p), OK);
    let (_, q0) = p.get_real(&PLANT_Q);
    assert_eq!(c.set_real(&Q, &q0), OK);
    assert_eq!(init(&c), OK, "{}", c.last_message());
    let steps = (14.5 / h).round() as usize;
    let (mut sum_sq, mut peak, mut peak_tau) = (0.0f64, 0.0f64, 0.0f64);
    let mut segments = std::collections::BTreeSet::new();
    let mut positions = Vec::with_capacity(steps + 1);
    let mut t = 0.0;
    for n in 0..=steps {
        if let Times::Multiplied = times {
            t = n as f64 * h;
        }
        let (_, q) = p.get_real(&PLANT_Q);
        assert_eq!(c.set_real(&Q, &q), OK);
        let (st, tau) = c.get_real(&TAU);
        assert_eq!(st, OK);
        let (_, xd) = c.get_real(&X_D);
        let (_, x) = p.get_real(&PLANT_X);
        positions.push([x[0], x[1]]);
        let e = ((xd[0] - x[0]).powi(2) + (xd[1] - x[1]).powi(2)).sqrt();
        sum_sq += e * e;
        peak = peak.max(e);
        peak_tau = tau.iter().fold(peak_tau, |m, v| m.max(v.abs()));
        segments.insert(c.get_integer(&[SEGMENT]).1[0]);
        if n == steps {
            break;
        }
        assert_eq!(p.set_real(&PLANT_TAU, &tau), OK);
        assert_eq!(p.step(t, h), OK, "{}", p.last_message());
        assert_eq!(c.step(t, h), OK, "{}", c.last_message());
        t += h;
    }
    ClosedLoop {
        positions,
        rms: (sum_sq / (steps + 1) as f64).sqrt(),
        peak,
        peak_tau,
        segments,
        fault: c.get_boolean(&[FAULT]).1 == vec![true],
    }
}

#[test]
fn closed_loop_reference_experiment_tracks_within_the_control_bound() {
    let cbin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let pbin = Binary::load(&cdylib_path("dualv_plant_fmu")).unwrap();
    let run = closed_loop(&cbin, &pbin, 1e-4, Times::Multiplied);
    let (rms, peak, peak_tau) = (run.rms, run.peak, run.peak_tau);
    assert!(!run.fault);
    println!("closed loop through the FMUs: RMS {rms:.3e} m, peak {peak:.3e} m, peak torque {peak_tau:.2} N m (bits: {rms:?}, {peak:?}, {peak_tau:?})");
    // The control crate's bounds for the proposed timing with the paper's feedforward
    // (verification/tests/closed_loop.rs): 3 um RMS, 15 um peak.
    assert!(rms < 3e-6, "RMS tracking error {rms:.3e} m");
    assert!(peak < 15e-6, "peak tracking error {peak:.3e} m");
    assert!(peak_tau < 127.0);
    // Rest, 4 x (move, shape, rest), move home, rest: 15 segments, all visited.
    assert_eq!(run.segments.len(), 15, "{:?}", run.segments);
}

/// Issue 12 item 1: a master that adds h up (its points drift about 2e-11 s from n h over
/// the run) gets the closed loop of a master that computes n h, to 1e-9 m, at a step equal
/// to the controller's period, a multiple of it and a fraction of it.
#[test]
fn issue_12_time_adding_master_gives_the_closed_loop_of_a_multiplying_one() {
    let cbin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let pbin = Binary::load(&cdylib_path("dualv_plant_fmu")).unwrap();
    for h in [1e-4, 5e-4, 5e-5] {
        let multiplied = closed_loop(&cbin, &pbin, h, Times::Multiplied);
        let added = closed_loop(&cbin, &pbin, h, Times::Added);
        assert!(!multiplied.fault && !added.fault, "h = {h} s");
        let largest = multiplied
            .positions
            .iter()
            .zip(&added.positions)
            .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
            .fold(0.0f64, f64::max);
        println!(
            "h = {h} s: RMS {:.3e} / {:.3e} m, largest difference {largest:.3e} m",
            multiplied.rms, added.rms
        );
        assert!(largest < 1e-9, "h = {h} s: {largest:e} m");
    }
}

#[test]
fn bad_programs_and_bad_starts_fail_initialization_with_the_reason() {
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let c = controller(&bin);
    assert_eq!(
        c.set_string(
            &[PROGRAM],
            &["name = \"x\"\nstart = [0.0, 0.0, 0.0]\n[[segment]]\nkind = \"warp\"\n"]
        ),
        OK
    );
    assert_eq!(init(&c), ERROR);
    assert!(
        c.last_message().contains("program (text)"),
        "{}",
        c.last_message()
    );
    assert_eq!(c.reset(), OK);
    assert_eq!(
        c.set_string(&[PROGRAM_FILE], &["/nonexistent/program.toml"]),
        OK
    );
    assert_eq!(init(&c), ERROR);
    assert!(c.last_message().contains("/nonexistent/program.toml"));
    assert_eq!(c.reset(), OK);
    // A circle that leaves the workspace.
    let far = "name = \"far\"\nstart = [0.0, 0.0, 0.0]\n[[segment]]\nkind = \"move\"\nduration = 1.0\n[[segment]]\nkind = \"shape\"\nduration = 0.5\nshape = { type = \"circle\", centre = [0.0, 0.0], radius = 0.4 }\n";
    assert_eq!(c.set_string(&[PROGRAM], &[far]), OK);
    assert_eq!(init(&c), ERROR);
    assert!(
        c.last_message().contains("infeasible") || c.last_message().contains("program"),
        "{}",
        c.last_message()
    );
    assert_eq!(c.reset(), OK);
    // The robot is not at the program's first pose.
    assert_eq!(c.set_real(&Q, &[0.0, 0.0, 0.0, 0.0]), OK);
    assert_eq!(init(&c), ERROR);
    assert!(
        c.last_message().contains("cannot start"),
        "{}",
        c.last_message()
    );
    // Enumeration values out of range are refused at once.
    assert_eq!(c.reset(), OK);
    assert_eq!(c.set_integer(&[104], &[7]), ERROR);
    assert!(c.last_message().contains("timing: expected 1 (classical)"));
}

#[test]
fn nan_measurement_faults_the_controller_and_zeroes_the_torque() {
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let c = controller(&bin);
    assert_eq!(init(&c), OK);
    for n in 0..10 {
        assert_eq!(c.step(n as f64 * 1e-4, 1e-4), OK);
    }
    assert_eq!(c.set_real(&Q[..1], &[f64::NAN]), OK);
    assert_eq!(c.get_boolean(&[FAULT]).1, vec![true]);
    assert_eq!(c.get_real(&TAU).1, vec![0.0; 4]);
    assert_eq!(c.step(10e-4, 1e-4), WARNING);
    assert!(
        c.last_message().contains("not finite"),
        "{}",
        c.last_message()
    );
    assert_eq!(c.step(11e-4, 1e-4), OK);
    assert_eq!(c.reset(), OK);
    assert_eq!(init(&c), OK);
    assert_eq!(c.get_boolean(&[FAULT]).1, vec![false]);
}

#[test]
fn state_round_trip_and_serialization_reproduce_the_outputs_bit_for_bit() {
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let c = controller(&bin);
    assert_eq!(init(&c), OK);
    let drive = |s: &Slave<'_>, from: usize, to: usize| -> Vec<u64> {
        let mut bits = Vec::new();
        for n in from..to {
            let wobble = 1e-4 * (n as f64 * 0.01).sin();
            let q = [
                0.6485331266956497 + wobble,
                2.493059526894143,
                -2.493059526894143 - wobble,
                -0.6485331266956497,
            ];
            assert_eq!(s.set_real(&Q, &q), OK);
            let (_, tau) = s.get_real(&TAU);
            bits.extend(tau.iter().map(|v| v.to_bits()));
            assert_eq!(s.step(n as f64 * 1e-4, 1e-4), OK);
        }
        bits
    };
    drive(&c, 0, 12_000);
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(c.get_state(&mut state), OK);
    let first = drive(&c, 12_000, 13_000);
    assert_eq!(c.set_state(state), OK);
    assert_eq!(drive(&c, 12_000, 13_000), first);
    let (st, bytes) = c.serialize(state);
    assert_eq!(st, OK);
    let other = controller(&bin);
    let mut restored: fmi2FMUstate = null_mut();
    assert_eq!(
        other.deserialize(&bytes, &mut restored),
        OK,
        "{}",
        other.last_message()
    );
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(drive(&other, 12_000, 13_000), first);
    assert_eq!(c.free_state(&mut state), OK);
}

/// The serialized state does not grow with the run (follow-up of issue 5: it used to hold
/// every tick's angles), and a corrupt controller snapshot inside a well-sealed state is
/// refused with the reason.
#[test]
fn serialized_state_has_a_fixed_size_and_a_corrupt_snapshot_is_refused() {
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let c = controller(&bin);
    assert_eq!(init(&c), OK);
    let mut sizes = Vec::new();
    let mut t = 0.0;
    for ticks in [10, 1_000, 10_000] {
        while t < ticks as f64 * 1e-4 - 1e-9 {
            assert_eq!(c.step(t, 1e-4), OK);
            t += 1e-4;
        }
        let mut state: fmi2FMUstate = null_mut();
        assert_eq!(c.get_state(&mut state), OK);
        let (st, bytes) = c.serialize(state);
        assert_eq!(st, OK);
        assert_eq!(c.free_state(&mut state), OK);
        sizes.push(bytes.len());
        if ticks == 10_000 {
            // The controller's state is the last part of the model's state, before the
            // glue's 8-byte checksum: its status code sits before the fault record (44
            // bytes) and the last output (51 values). Set an unknown code and reseal.
            let mut bad = bytes.clone();
            let n = bad.len();
            bad[n - 8 - 51 * 8 - 44 - 1] = 7;
            let sum = dualv_fmi2::codec::checksum(&bad[..n - 8]);
            bad[n - 8..].copy_from_slice(&sum.to_le_bytes());
            let other = controller(&bin);
            let mut restored: fmi2FMUstate = null_mut();
            assert_eq!(other.deserialize(&bad, &mut restored), ERROR);
            let message = other.last_message();
            assert!(
                message.contains("controller state") && message.contains("status: unknown code 7"),
                "{message}"
            );
        }
    }
    println!("serialized controller state: {sizes:?} bytes after 10, 1000, 10000 ticks");
    assert!(sizes.iter().all(|s| *s == sizes[0]), "{sizes:?}");
    assert!(sizes[0] < 1024, "{sizes:?}");
}

/// The controller's model comes from parameter_file when it is set: the Dual-V's own file
/// gives the built-in model's torques bit for bit, a heavier plate changes the feedforward,
/// and a missing file fails initialization with its name.
#[test]
fn parameter_file_sets_the_controllers_model() {
    const PARAMETER_FILE: u32 = 112;
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let torques = |file: Option<&str>| -> Vec<u64> {
        let c = controller(&bin);
        if let Some(f) = file {
            assert_eq!(c.set_string(&[PARAMETER_FILE], &[f]), OK);
        }
        assert_eq!(init(&c), OK, "{}", c.last_message());
        let (st, got) = c.get_string(&[PARAMETER_FILE]);
        assert_eq!((st, got), (OK, vec![file.unwrap_or("").to_string()]));
        let mut bits = Vec::new();
        // Rest, then the move to the circle: the feedforward depends on the masses.
        for n in 0..12_000 {
            let (_, tau) = c.get_real(&TAU);
            bits.extend(tau.iter().map(|v| v.to_bits()));
            assert_eq!(c.step(n as f64 * 1e-4, 1e-4), OK);
        }
        bits
    };
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../core/model/params/dual_v.toml");
    let built_in = torques(None);
    assert_eq!(torques(Some(shipped.to_str().unwrap())), built_in);

    let text = std::fs::read_to_string(&shipped).unwrap();
    assert!(text.contains("mass = 0.899 "));
    let heavy = std::env::temp_dir().join(format!("dualv_heavy_plate_{}.toml", std::process::id()));
    std::fs::write(&heavy, text.replacen("mass = 0.899 ", "mass = 1.899 ", 1)).unwrap();
    let heavier = torques(Some(heavy.to_str().unwrap()));
    let _ = std::fs::remove_file(&heavy);
    assert_ne!(heavier, built_in);

    let c = controller(&bin);
    assert_eq!(
        c.set_string(&[PARAMETER_FILE], &["/nonexistent/robot.toml"]),
        OK
    );
    assert_eq!(init(&c), ERROR);
    let message = c.last_message();
    assert!(
        message.contains("parameter_file") && message.contains("/nonexistent/robot.toml"),
        "{message}"
    );
}

/// A fault inside a step of many ticks is reported with the time of the tick that
/// faulted: q held at home while a move starts at 1 ms, with a tight following-error
/// limit, faults some ticks into a 50 ms step, not at its start.
#[test]
fn issue_15_a_fault_inside_a_long_step_names_the_tick_time() {
    const MAX_JOINT_ERROR: u32 = 111;
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    let c = controller(&bin);
    let program = "segment = [{ kind = \"rest\", duration = 0.001 }, \
                   { kind = \"move\", duration = 0.1, to = [0.01, 0.005, 0.01] }]";
    assert_eq!(c.set_string(&[PROGRAM], &[program]), OK);
    assert_eq!(c.set_real(&[MAX_JOINT_ERROR], &[1e-3]), OK);
    assert_eq!(init(&c), OK, "{}", c.last_message());
    assert_eq!(c.get_real(&TAU).0, OK);
    assert_eq!(c.step(0.0, 0.05), WARNING, "{}", c.last_message());
    let message = c.last_message();
    let t: f64 = message
        .split("controller faulted at t = ")
        .nth(1)
        .and_then(|rest| rest.split(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no fault time in {message}"));
    assert!(t > 0.001 && t < 0.05, "{message}");
}

/// Issue 15 (the importer's `Drop for Slave` survived deleted: a leaked instance showed
/// nowhere): dropping a slave frees its instance in every state, and the FMU logs the call
/// in logCalls while the slave's logger is still alive.
#[test]
fn issue_15_dropping_a_slave_frees_its_instance() {
    let bin = Binary::load(&cdylib_path("dualv_controller_fmu")).unwrap();
    for initialized in [false, true] {
        let c = controller(&bin);
        if initialized {
            assert_eq!(init(&c), OK);
            assert_eq!(c.step(0.0, 1e-4), OK);
        }
        assert_eq!(c.set_debug_logging(true, &["logCalls"]), OK);
        let log = c.message_log();
        drop(c);
        let freed = (OK, "logCalls".to_string(), "fmi2FreeInstance".to_string());
        assert_eq!(
            log.messages().last(),
            Some(&freed),
            "initialized {initialized}"
        );
    }
}
