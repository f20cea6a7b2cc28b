//! DualVPlant through its built binary (libloading), as an importer sees it: legal and
//! illegal call sequences, bad arguments, NaN inputs, two instances at once, reset and
//! re-initialisation, FMU-state round trips. Nothing may crash; every refusal is logged.

use std::path::Path;
use std::ptr::{null, null_mut};

use dualv_fmi2::conformance::parse;
use dualv_fmi2::ffi::fmi2FMUstate;
use dualv_fmi2::importer::{cdylib_path, Binary, Slave};

const OK: i32 = 0;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;

const TAU: [u32; 4] = [1, 2, 3, 4];
const Q: [u32; 4] = [11, 12, 13, 14];
const X: [u32; 3] = [31, 32, 33];
const XDOT: [u32; 3] = [41, 42, 43];
const X0: [u32; 3] = [101, 102, 103];
const ALL_OUTPUTS: [u32; 18] = [
    11, 12, 13, 14, 21, 22, 23, 24, 31, 32, 33, 41, 42, 43, 1, 2, 3, 4,
];

fn binary() -> Binary {
    let path = cdylib_path("dualv_plant_fmu");
    Binary::load(&path)
        .unwrap_or_else(|e| panic!("{e} (build it with cargo build -p dualv-plant-fmu)"))
}

fn guid() -> String {
    let xml =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml"))
            .unwrap();
    parse(&xml).unwrap().guid
}

fn started(bin: &Binary) -> Slave<'_> {
    started_at(bin, 0.0, Some(1.0))
}

/// An instance initialized for an experiment from `start` to `stop` [s].
fn started_at(bin: &Binary, start: f64, stop: Option<f64>) -> Slave<'_> {
    let s = bin.instantiate(
        "plant",
        &guid(),
        Some("file:///nonexistent/resources"),
        false,
    );
    assert!(!s.c.is_null());
    assert_eq!(s.setup(start, stop), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.exit(), OK, "{}", s.last_message());
    s
}

fn run(s: &Slave<'_>, from: usize, to: usize, h: f64, tau: impl Fn(usize) -> [f64; 4]) -> Vec<u64> {
    let mut bits = Vec::new();
    for n in from..to {
        assert_eq!(s.set_real(&TAU, &tau(n)), OK);
        assert_eq!(s.step(n as f64 * h, h), OK, "{}", s.last_message());
        let (st, v) = s.get_real(&ALL_OUTPUTS);
        assert_eq!(st, OK);
        bits.extend(v.iter().map(|x| x.to_bits()));
    }
    bits
}

fn push(n: usize) -> [f64; 4] {
    let t = n as f64 * 1e-4;
    [2.0 * (20.0 * t).sin(), -1.0, 1.5 * (13.0 * t).cos(), 0.5]
}

#[test]
fn outputs_are_valid_after_initialization_and_match_the_home_values() {
    let bin = binary();
    let s = started(&bin);
    let (st, q) = s.get_real(&Q);
    assert_eq!(st, OK);
    // GEOMETRY.md: q at home = (37.1582, 142.8418, -142.8418, -37.1582) deg.
    let expected = [37.1582, 142.8418, -142.8418, -37.1582];
    for (a, e) in q.iter().zip(expected) {
        assert!((a.to_degrees() - e).abs() < 1e-4, "{q:?}");
    }
    assert_eq!(s.get_real(&XDOT).1, vec![0.0; 3]);
    // Outputs are also readable in initialization mode, before the exit.
    let s2 = bin.instantiate("plant2", &guid(), None, false);
    assert_eq!(s2.set_real(&X0, &[0.01, 0.0, 0.0]), OK);
    assert_eq!(s2.setup(0.0, None), OK);
    assert_eq!(s2.enter(), OK);
    let (st, x) = s2.get_real(&X);
    assert_eq!((st, x), (OK, vec![0.01, 0.0, 0.0]));
}

#[test]
fn wrong_guid_and_illegal_sequences_are_refused_with_a_message() {
    let bin = binary();
    let s = bin.instantiate(
        "plant",
        "{00000000-0000-0000-0000-000000000000}",
        None,
        false,
    );
    assert!(s.c.is_null());
    assert!(
        s.last_message().contains("expected GUID"),
        "{}",
        s.last_message()
    );

    let s = bin.instantiate("plant", &guid(), None, false);
    assert_eq!(s.step(0.0, 1e-4), ERROR);
    assert!(s.last_message().contains(
        "fmi2DoStep: illegal call sequence: expected state stepComplete but was instantiated"
    ));
    assert_eq!(s.reset(), OK);
    assert_eq!(s.get_real(&Q).0, ERROR);
    assert!(s
        .last_message()
        .contains("fmi2GetReal: illegal call sequence"));
    assert_eq!(s.reset(), OK);
    assert_eq!(s.exit(), ERROR);
    assert_eq!(s.reset(), OK);
    assert_eq!(s.terminate(), ERROR);
    assert!(s
        .last_message()
        .contains("expected state stepComplete or stepFailed but was instantiated"));
    assert_eq!(s.reset(), OK);
    assert_eq!(s.cancel_step(), ERROR);
    // Every refusal was logged as an error.
    let errors = s
        .messages()
        .iter()
        .filter(|m| m.0 == ERROR && m.1 == "logStatusError")
        .count();
    assert_eq!(errors, 5);
}

#[test]
fn null_and_bad_arguments_and_nan_torques() {
    let bin = binary();
    let s = started(&bin);
    // SAFETY: NULL arrays with length 0 are legal; with length 1 they must be refused.
    unsafe {
        assert_eq!(s.get_real_raw(null(), 0, null_mut()), OK);
        assert_eq!(s.get_real_raw(Q.as_ptr(), 1, null_mut()), ERROR);
    }
    assert!(s
        .last_message()
        .contains("expected a non-NULL value[] but was NULL"));
    assert_eq!(s.reset(), OK);
    let s = started(&bin);
    assert_eq!(s.get_real(&[999]).0, ERROR);
    assert!(s.last_message().contains("unknown value reference 999"));
    let s = started(&bin);
    // An output and a fixed parameter cannot be set after initialization.
    assert_eq!(s.set_real(&[Q[0]], &[1.0]), ERROR);
    let s = started(&bin);
    assert_eq!(s.set_real(&[X0[0]], &[0.01]), ERROR);
    assert!(s
        .last_message()
        .contains("X0[1] cannot be set in state stepComplete"));
    let s = started(&bin);
    assert_eq!(s.set_real(&TAU, &[0.0, f64::NAN, 0.0, 0.0]), ERROR);
    assert!(s
        .last_message()
        .contains("tau[2]: expected a finite torque but was NaN"));
    let s = started(&bin);
    assert_eq!(s.step(0.0, -1e-4), ERROR);
    assert!(s.last_message().contains("communicationStepSize > 0"));
    let s = started(&bin);
    assert_eq!(s.step(0.5, 1e-4), ERROR);
    assert!(s
        .last_message()
        .contains("expected currentCommunicationPoint = 0.0 s but was 0.5 s"));
    // Wrong types.
    let s = started(&bin);
    assert_eq!(s.get_integer(&[Q[0]]).0, ERROR);
    assert!(s.last_message().contains("accessed with fmi2GetReal"));
}

#[test]
fn leaving_the_workspace_is_a_discard_with_status_queries() {
    let bin = binary();
    let s = started(&bin);
    assert_eq!(s.set_real(&TAU, &[-60.0, -60.0, 60.0, 60.0]), OK);
    let h = 1e-3;
    let mut n = 0;
    let status = loop {
        let st = s.step(n as f64 * h, h);
        if st != OK {
            break st;
        }
        n += 1;
        assert!(n < 2000);
    };
    assert_eq!(status, DISCARD);
    assert!(s
        .messages()
        .iter()
        .any(|m| m.0 == DISCARD && m.1 == "logStatusDiscard"));
    assert_eq!(s.last_successful_time(), (OK, n as f64 * h));
    assert_eq!(s.terminated(), (OK, true));
    assert_eq!(s.get_real(&X).0, OK);
    assert_eq!(s.step(n as f64 * h, h), ERROR);
}

#[test]
fn state_round_trip_reproduces_the_outputs_bit_for_bit() {
    let bin = binary();
    let s = started(&bin);
    run(&s, 0, 500, 1e-4, push);
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(s.get_state(&mut state), OK);
    let first = run(&s, 500, 1000, 1e-4, push);
    assert_eq!(s.set_state(state), OK);
    assert_eq!(run(&s, 500, 1000, 1e-4, push), first);

    let (st, bytes) = s.serialize(state);
    assert_eq!(st, OK);
    // A fresh instance (after reset of this one) restored from the bytes continues the same.
    let other = bin.instantiate("other", &guid(), None, false);
    let mut restored: fmi2FMUstate = null_mut();
    assert_eq!(
        other.deserialize(&bytes, &mut restored),
        OK,
        "{}",
        other.last_message()
    );
    assert_eq!(other.set_state(restored), OK);
    assert_eq!(run(&other, 500, 1000, 1e-4, push), first);
    assert_eq!(other.free_state(&mut restored), OK);
    assert!(restored.is_null());
    // A truncated state is refused.
    let mut bad: fmi2FMUstate = null_mut();
    assert_eq!(
        other.deserialize(&bytes[..bytes.len() - 3], &mut bad),
        ERROR
    );
    assert!(bad.is_null());
    // A state of another instance is refused.
    assert_eq!(s.reset(), OK);
    let third = started(&bin);
    assert_eq!(third.set_state(state), ERROR);
    assert!(third
        .last_message()
        .contains("not created by this instance"));
    assert_eq!(s.free_state(&mut state), OK);
}

#[test]
fn two_instances_on_two_threads_are_independent() {
    let bin = binary();
    let reference_a = run(&started(&bin), 0, 2000, 1e-4, push);
    let reference_b = run(&started(&bin), 0, 2000, 1e-4, |n| push(n).map(|t| -t));
    let (a, b) = std::thread::scope(|scope| {
        let a = scope.spawn(|| run(&started(&bin), 0, 2000, 1e-4, push));
        let b = scope.spawn(|| run(&started(&bin), 0, 2000, 1e-4, |n| push(n).map(|t| -t)));
        (a.join().unwrap(), b.join().unwrap())
    });
    assert_eq!(a, reference_a);
    assert_eq!(b, reference_b);
    assert_ne!(a, b);
}

#[test]
fn reset_and_reinitialisation_start_from_the_new_parameters() {
    let bin = binary();
    let s = started(&bin);
    run(&s, 0, 100, 1e-4, push);
    assert_eq!(s.terminate(), OK);
    assert_eq!(s.reset(), OK);
    assert_eq!(s.set_real(&X0, &[0.02, -0.01, 0.1]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.exit(), OK);
    assert_eq!(s.get_real(&X), (OK, vec![0.02, -0.01, 0.1]));
    let again = run(&s, 0, 100, 1e-4, push);
    assert_eq!(s.reset(), OK);
    assert_eq!(s.set_real(&X0, &[0.02, -0.01, 0.1]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.exit(), OK);
    assert_eq!(run(&s, 0, 100, 1e-4, push), again);
    // An unreachable X0 makes initialization fail with the reason.
    assert_eq!(s.reset(), OK);
    assert_eq!(s.set_real(&X0, &[0.6, 0.0, 0.0]), OK);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter(), OK);
    assert_eq!(s.exit(), ERROR);
    assert!(
        s.last_message().contains("X0 is not a usable initial pose"),
        "{}",
        s.last_message()
    );
}

/// A Get batch that mixes outputs with a parameter and the torques (no one plan of the
/// plant covers it) reads every value as a Get of it alone does, before and after a step,
/// the same batch repeated (the glue then keeps its plan).
#[test]
fn issue_15_a_mixed_get_batch_reads_each_value_as_alone() {
    let bin = binary();
    let s = started(&bin);
    let mixed = [Q[0], X0[1], TAU[2], X[2], XDOT[0], TAU[0], Q[3]];
    assert_eq!(s.set_real(&TAU, &push(7)), OK);
    for n in 0..3 {
        let (st, together) = s.get_real(&mixed);
        assert_eq!(st, OK);
        for (vr, value) in mixed.iter().zip(&together) {
            let (st, alone) = s.get_real(&[*vr]);
            assert_eq!(st, OK);
            assert_eq!(value.to_bits(), alone[0].to_bits(), "vr {vr} at step {n}");
        }
        assert_eq!(together[2], push(7)[2]);
        assert_eq!(s.step(n as f64 * 1e-4, 1e-4), OK, "{}", s.last_message());
    }
}

/// An element count whose bytes exceed isize::MAX (no array can be that long; taking it as
/// a slice would be undefined behaviour) is refused before any element is read, with the
/// largest count allowed; the largest allowed is the bound, not the count given.
#[test]
fn issue_15_an_impossible_array_length_is_refused_with_the_bound() {
    let bin = binary();
    let s = started(&bin);
    let most = isize::MAX as usize / size_of::<f64>();
    let mut values = [0.0; 4];
    // SAFETY: the FMU must refuse the length before it reads past the 4 elements given.
    let status = unsafe { s.get_real_raw(Q.as_ptr(), most + 1, values.as_mut_ptr()) };
    assert_eq!(status, ERROR);
    let expected = format!("expected size {most} but was {}", most + 1);
    assert!(s.last_message().contains(&expected), "{}", s.last_message());
}

/// A Set batch remembered where it was allowed is not waved through where it is not: X0
/// (fixed) is set in initialization mode, then the same batch after it is refused (the
/// glue remembers the states in which every reference of a batch may be set).
#[test]
fn issue_15_a_remembered_set_batch_is_still_refused_where_it_is_not_allowed() {
    let bin = binary();
    let s = bin.instantiate("plant", &guid(), None, false);
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter(), OK);
    let x0 = [X0[0], X0[1]];
    assert_eq!(s.set_real(&x0, &[0.01, -0.02]), OK, "{}", s.last_message());
    assert_eq!(s.exit(), OK, "{}", s.last_message());
    assert_eq!(s.set_real(&x0, &[0.03, 0.0]), ERROR);
    assert!(s.last_message().contains("X0"), "{}", s.last_message());
    assert_eq!(s.get_real(&X[..2]).1, vec![0.01, -0.02]);
}

/// fmi2SetupExperiment refuses a start time that is not finite, a stop time before the
/// start and a defined tolerance that is not positive, each with what was expected; a stop
/// time equal to the start and a positive tolerance are accepted.
#[test]
fn issue_15_setup_experiment_checks_its_arguments() {
    let bin = binary();
    let setup = |tolerance: Option<f64>, start: f64, stop: Option<f64>| {
        let s = bin.instantiate("plant", &guid(), None, false);
        let f = bin.functions();
        // SAFETY: fmi2SetupExperiment's signature, on a live instance of this binary.
        let status = unsafe {
            (f.setup_experiment)(
                s.c,
                i32::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                i32::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        };
        (status, s.last_message())
    };
    assert_eq!(setup(Some(1e-6), 0.5, Some(0.5)).0, OK);
    for (tolerance, start, stop, expected) in [
        (Some(0.0), 0.0, None, "expected tolerance > 0 but was 0.0"),
        (
            Some(-1e-6),
            0.0,
            None,
            "expected tolerance > 0 but was -1e-6",
        ),
        (
            Some(f64::NAN),
            0.0,
            None,
            "expected tolerance > 0 but was NaN",
        ),
        (
            None,
            f64::NAN,
            None,
            "expected a finite startTime but was NaN",
        ),
        (
            None,
            1.0,
            Some(0.5),
            "expected stopTime >= startTime = 1.0 but was 0.5",
        ),
    ] {
        let (status, message) = setup(tolerance, start, stop);
        assert_eq!(status, ERROR, "{tolerance:?} {start} {stop:?}");
        assert!(message.contains(expected), "{message}");
    }
}

/// The communication point is matched to the instance's time relative to its size (1e-12
/// of it, at least 1e-12 s): at t = 1000 s, a master 0.5 ns off (a running sum's drift) is
/// accepted, one 5 ns off is refused with both times.
#[test]
fn issue_15_the_communication_point_tolerance_scales_with_the_time() {
    let bin = binary();
    let s = started_at(&bin, 1000.0, None);
    assert_eq!(s.step(1000.0 + 5e-10, 1e-4), OK, "{}", s.last_message());
    let s = started_at(&bin, 1000.0, None);
    assert_eq!(s.step(1000.0 + 5e-9, 1e-4), ERROR);
    assert!(
        s.last_message().contains("1000.000000005"),
        "{}",
        s.last_message()
    );
}

/// A freed FMU state is forgotten by its instance: passing the old handle again is refused
/// (the instance looks it up among the states it holds before touching it), not restored.
#[test]
fn issue_15_a_freed_fmu_state_is_refused_afterwards() {
    let bin = binary();
    let s = started(&bin);
    let mut state: fmi2FMUstate = null_mut();
    assert_eq!(s.get_state(&mut state), OK);
    let handle = state;
    assert_eq!(s.free_state(&mut state), OK);
    assert!(state.is_null());
    assert_eq!(s.set_state(handle), ERROR);
    assert!(
        s.last_message().contains("already freed"),
        "{}",
        s.last_message()
    );
}
