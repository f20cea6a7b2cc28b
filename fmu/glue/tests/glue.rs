//! The glue through its C entry points, with a small test model: call sequences, argument
//! checks, logging, FMU states, independence of instances.

mod common;

use std::ptr::{null, null_mut};

use common::*;
use dualv_fmi2::entry;
use dualv_fmi2::ffi::*;
use dualv_fmi2::{Model, Status};

dualv_fmi2::export_fmi2!(common::Integrator);

extern "C" {
    fn fmi2GetVersion() -> *const core::ffi::c_char;
    fn fmi2GetTypesPlatform() -> *const core::ffi::c_char;
}

type M = Integrator;
const OK: i32 = 0;
const WARNING: i32 = 1;
const DISCARD: i32 = 2;
const ERROR: i32 = 3;

struct Fmu {
    c: fmi2Component,
}

impl Fmu {
    fn new(messages: &Messages) -> Fmu {
        let c = instantiate(messages, &M::INFO.guid(), FMI2_CO_SIMULATION, "inst");
        assert!(
            !c.is_null(),
            "instantiate failed: {}",
            last_message(messages)
        );
        Fmu { c }
    }
    fn setup(&self) -> i32 {
        // SAFETY: live instance.
        unsafe { entry::setup_experiment::<M>(self.c, 0, 0.0, 0.0, 1, 10.0) }
    }
    fn enter(&self) -> i32 {
        // SAFETY: live instance.
        unsafe { entry::enter_initialization_mode::<M>(self.c) }
    }
    fn exit(&self) -> i32 {
        // SAFETY: live instance.
        unsafe { entry::exit_initialization_mode::<M>(self.c) }
    }
    fn init(&self) {
        assert_eq!(self.setup(), OK);
        assert_eq!(self.enter(), OK);
        assert_eq!(self.exit(), OK);
    }
    fn step(&self, t: f64, h: f64) -> i32 {
        // SAFETY: live instance.
        unsafe { entry::do_step::<M>(self.c, t, h, 1) }
    }
    fn set_real(&self, vr: u32, v: f64) -> i32 {
        // SAFETY: live instance; one-element arrays.
        unsafe { entry::set_real::<M>(self.c, &vr, 1, &v) }
    }
    fn get_real(&self, vr: u32) -> (i32, f64) {
        let mut v = f64::NAN;
        // SAFETY: live instance; one-element arrays.
        let s = unsafe { entry::get_real::<M>(self.c, &vr, 1, &mut v) };
        (s, v)
    }
    fn reset(&self) -> i32 {
        // SAFETY: live instance.
        unsafe { entry::reset::<M>(self.c) }
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe { entry::free_instance::<M>(self.c) }
    }
}

fn instantiate(messages: &Messages, guid: &str, ty: i32, name: &str) -> fmi2Component {
    let cb = callbacks(messages);
    let name = cstr(name);
    let guid = cstr(guid);
    let res = cstr("file:///tmp/some%20dir/resources");
    // SAFETY: valid strings and callbacks for the call.
    unsafe { entry::instantiate::<M>(ptr(&name), ty, ptr(&guid), ptr(&res), &cb, 0, 0) }
}

#[test]
fn the_macro_exports_the_version_functions() {
    // SAFETY: the functions emitted by export_fmi2! in this test binary.
    let (v, p) = unsafe { (fmi2GetVersion(), fmi2GetTypesPlatform()) };
    // SAFETY: static NUL-terminated strings.
    unsafe {
        assert_eq!(core::ffi::CStr::from_ptr(v).to_str().unwrap(), "2.0");
        assert_eq!(core::ffi::CStr::from_ptr(p).to_str().unwrap(), "default");
    }
}

#[test]
fn instantiate_refuses_bad_arguments_and_logs_why() {
    let m = Messages::default();
    assert!(instantiate(&m, "{wrong}", FMI2_CO_SIMULATION, "x").is_null());
    let msg = last_message(&m);
    assert!(
        msg.contains("expected GUID") && msg.contains("{wrong}"),
        "{msg}"
    );
    assert!(instantiate(&m, &M::INFO.guid(), 0, "x").is_null());
    assert!(last_message(&m).contains("fmi2CoSimulation"));
    assert!(instantiate(&m, &M::INFO.guid(), FMI2_CO_SIMULATION, "").is_null());
    assert!(last_message(&m).contains("instanceName"));
    let guid = cstr(&M::INFO.guid());
    let name = cstr("x");
    // SAFETY: NULL callbacks is one of the cases under test.
    let c = unsafe { entry::instantiate::<M>(ptr(&name), 1, ptr(&guid), null(), null(), 0, 0) };
    assert!(c.is_null());
    let mut cb = callbacks(&m);
    cb.logger = None;
    // SAFETY: valid arguments except the NULL logger under test.
    let c = unsafe { entry::instantiate::<M>(ptr(&name), 1, ptr(&guid), null(), &cb, 0, 0) };
    assert!(c.is_null());
    // SAFETY: FreeInstance(NULL) must do nothing.
    unsafe { entry::free_instance::<M>(null_mut()) };
}

#[test]
fn illegal_calls_name_the_function_and_the_states() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    // DoStep before initialization.
    assert_eq!(f.step(0.0, 0.1), ERROR);
    let msg = last_message(&m);
    assert!(
        msg.contains("fmi2DoStep")
            && msg.contains("expected state stepComplete but was instantiated"),
        "{msg}"
    );
    // Now in the error state: only reset helps.
    assert_eq!(f.setup(), ERROR);
    assert!(last_message(&m).contains("but was error"));
    assert_eq!(f.reset(), OK);
    f.init();
    // ExitInitializationMode twice.
    assert_eq!(f.exit(), ERROR);
    assert!(last_message(&m).contains("fmi2ExitInitializationMode: illegal call sequence: expected state initializationMode but was stepComplete"));
    // Every refusal is logged in logStatusError.
    assert!(m
        .lock()
        .unwrap()
        .iter()
        .filter(|x| x.0 == ERROR)
        .all(|x| x.1 == "logStatusError"));
}

#[test]
fn argument_checks() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    // NULL arrays are fine with length 0.
    // SAFETY: NULL with length 0 is allowed.
    assert_eq!(
        unsafe { entry::get_real::<M>(f.c, null(), 0, null_mut()) },
        OK
    );
    // ...but not with length 1.
    let vr = VR_Y;
    // SAFETY: the NULL value array is under test.
    assert_eq!(
        unsafe { entry::get_real::<M>(f.c, &vr, 1, null_mut()) },
        ERROR
    );
    assert!(last_message(&m).contains("fmi2GetReal: expected a non-NULL value[] but was NULL"));
    f.reset();
    f.init();
    assert_eq!(f.get_real(77).0, ERROR);
    assert!(last_message(&m).contains("unknown value reference 77"));
    // The gap in the table (8) and the ends of the range, through the dense index.
    for vr in [0, 8, u32::MAX] {
        f.reset();
        f.init();
        assert_eq!(f.get_real(vr).0, ERROR);
        assert!(last_message(&m).contains(&format!("unknown value reference {vr}")));
    }
    f.reset();
    f.init();
    // A Boolean read as Real.
    assert_eq!(f.get_real(VR_FLAG).0, ERROR);
    assert!(last_message(&m)
        .contains("variable flag (value reference 5) is accessed with fmi2GetBoolean"));
    f.reset();
    f.init();
    // Outputs and fixed parameters cannot be set after initialization.
    assert_eq!(f.set_real(VR_Y, 1.0), ERROR);
    assert!(last_message(&m).contains("variable y cannot be set in state stepComplete"));
    f.reset();
    f.init();
    let mode = 2;
    let vr = VR_MODE;
    // SAFETY: one-element arrays.
    assert_eq!(
        unsafe { entry::set_integer::<M>(f.c, &vr, 1, &mode) },
        ERROR
    );
    assert!(last_message(&m).contains("variable mode cannot be set in state stepComplete"));
    f.reset();
    f.init();
    // Tunable parameter and input are fine; a refused model value is logged.
    assert_eq!(f.set_real(VR_K, 3.0), OK);
    assert_eq!(f.set_real(VR_U, f64::NAN), ERROR);
    assert!(last_message(&m).contains("fmi2SetReal: u: expected a finite value but was NaN"));
    f.reset();
    f.init();
    // Communication point and step size.
    assert_eq!(f.step(0.5, 0.1), ERROR);
    assert!(last_message(&m).contains("expected currentCommunicationPoint = 0.0 s but was 0.5 s"));
    f.reset();
    f.init();
    assert_eq!(f.step(0.0, 0.0), ERROR);
    assert!(last_message(&m).contains("expected communicationStepSize > 0 but was 0.0 s"));
    f.reset();
    f.init();
    assert_eq!(f.step(0.0, f64::NAN), ERROR);
    f.reset();
    f.init();
    // Issue 15: an infinite step is refused as well (`< inf` as `<=` survived).
    assert_eq!(f.step(0.0, f64::INFINITY), ERROR);
    assert!(last_message(&m).contains("expected communicationStepSize > 0 but was inf s"));
    f.reset();
    // A master's t_n = n h is accepted although the running sum differs by ULPs.
    f.init();
    let h = 0.1;
    for n in 0..30 {
        assert_eq!(f.step(n as f64 * h, h), OK, "{}", last_message(&m));
    }
    // Unsupported functions are refused with their flag.
    // SAFETY: only `c` is used.
    let s = unsafe {
        entry::unsupported::<M>(
            f.c,
            "fmi2GetDirectionalDerivative",
            dualv_fmi2::state::mask::GET_DIRECTIONAL_DERIVATIVE,
            "providesDirectionalDerivative=\"false\"",
        )
    };
    assert_eq!(s, ERROR);
    assert!(last_message(&m).contains("providesDirectionalDerivative"));
}

#[test]
fn strings_booleans_and_setup_in_instantiated() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    let vr = VR_LABEL;
    let s = cstr("a 100% label");
    let p = ptr(&s);
    // SAFETY: one-element arrays of valid strings.
    assert_eq!(unsafe { entry::set_string::<M>(f.c, &vr, 1, &p) }, OK);
    let nul: fmi2String = null();
    // SAFETY: a NULL string element is under test.
    assert_eq!(unsafe { entry::set_string::<M>(f.c, &vr, 1, &nul) }, ERROR);
    assert!(last_message(&m).contains("value[i]"));
    f.reset();
    // SAFETY: as above.
    assert_eq!(unsafe { entry::set_string::<M>(f.c, &vr, 1, &p) }, OK);
    let bvr = VR_FLAG;
    let t = FMI2_TRUE;
    // SAFETY: one-element arrays.
    assert_eq!(unsafe { entry::set_boolean::<M>(f.c, &bvr, 1, &t) }, OK);
    f.init();
    let mut out: fmi2String = null();
    // SAFETY: one-element arrays; the string is read before the next call.
    unsafe {
        assert_eq!(entry::get_string::<M>(f.c, &vr, 1, &mut out), OK);
        assert_eq!(
            core::ffi::CStr::from_ptr(out).to_str().unwrap(),
            "a 100% label"
        );
    }
    let mut b = 0;
    // SAFETY: one-element arrays.
    assert_eq!(unsafe { entry::get_boolean::<M>(f.c, &bvr, 1, &mut b) }, OK);
    assert_eq!(b, FMI2_TRUE);
}

#[test]
fn warnings_and_model_errors_at_initialization() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    let vr = VR_LABEL;
    for (label, status) in [("warn", WARNING), ("fail", ERROR)] {
        f.reset();
        let s = cstr(label);
        let p = ptr(&s);
        // SAFETY: one-element arrays.
        assert_eq!(unsafe { entry::set_string::<M>(f.c, &vr, 1, &p) }, OK);
        assert_eq!(f.setup(), OK);
        assert_eq!(f.enter(), OK);
        assert_eq!(f.exit(), status);
    }
    let msgs = m.lock().unwrap();
    assert!(msgs
        .iter()
        .any(|x| x.0 == WARNING && x.1 == "logStatusWarning" && x.2.contains("label says warn")));
    assert!(msgs
        .iter()
        .any(|x| x.0 == ERROR && x.2 == "fmi2ExitInitializationMode: label says fail"));
}

#[test]
fn a_panic_becomes_an_error_with_a_message() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    assert_eq!(f.set_real(VR_PANIC, 1.0), ERROR);
    let msg = last_message(&m);
    assert!(
        msg.contains("fmi2SetReal: internal error") && msg.contains("boom requested"),
        "{msg}"
    );
    assert_eq!(f.step(0.0, 0.1), ERROR);
    assert_eq!(f.reset(), OK);
    f.init();
    assert_eq!(f.step(0.0, 0.1), OK);
}

/// FMI 2.0 (2.1.3) allows fmi2Discard from other calls than fmi2DoStep in co-simulation
/// (e.g. when the slave cannot give what was asked); it is not an error, so the instance
/// must not be put in the Error state, where only fmi2Reset and fmi2SetFMUstate help.
#[test]
fn issue_15_a_model_discard_outside_a_step_is_a_discard_and_the_instance_goes_on() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    assert_eq!(f.set_real(VR_PANIC, 2.0), DISCARD);
    let msg = last_message(&m);
    assert!(msg.contains("discard requested"), "{msg}");
    assert!(m
        .lock()
        .unwrap()
        .iter()
        .any(|x| x.0 == DISCARD && x.1 == "logStatusDiscard" && x.2.contains("discard requested")));
    assert_eq!(f.set_real(VR_U, 1.0), OK);
    assert_eq!(f.step(0.0, 0.1), OK, "{}", last_message(&m));
    assert_eq!(f.get_real(VR_Y), (OK, 0.2));
}

#[test]
fn discard_then_status_queries_and_terminate() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    assert_eq!(f.set_real(VR_U, 1000.0), OK);
    assert_eq!(f.step(0.0, 0.01), OK); // y = 20
    let mut going_on = FMI2_TRUE;
    // SAFETY: live instance, writable output.
    unsafe {
        assert_eq!(entry::get_boolean_status::<M>(f.c, 3, &mut going_on), OK);
    }
    assert_eq!(
        going_on, FMI2_FALSE,
        "not terminated after a completed step"
    );
    assert_eq!(f.step(0.01, 0.1), DISCARD); // y would be 220
    assert!(m
        .lock()
        .unwrap()
        .iter()
        .any(|x| x.0 == DISCARD && x.1 == "logStatusDiscard" && x.2.contains("would exceed 100")));
    let mut t = 0.0;
    let mut terminated = 0;
    // SAFETY: live instance, writable outputs.
    unsafe {
        assert_eq!(entry::get_real_status::<M>(f.c, 2, &mut t), OK);
        assert_eq!(entry::get_boolean_status::<M>(f.c, 3, &mut terminated), OK);
    }
    assert_eq!(t, 0.01);
    assert_eq!(terminated, FMI2_TRUE);
    assert_eq!(f.get_real(VR_Y), (OK, 20.0));
    assert_eq!(f.step(0.01, 0.001), ERROR); // stepFailed
    assert!(last_message(&m).contains("but was stepFailed"));
}

#[test]
fn fmu_state_round_trip_is_bit_exact_and_serialization_is_checked() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    assert_eq!(f.set_real(VR_U, 0.3), OK);
    for n in 0..5 {
        assert_eq!(f.step(n as f64 * 0.1, 0.1), OK);
    }
    let mut state: fmi2FMUstate = null_mut();
    // SAFETY: live instance, writable slot.
    assert_eq!(unsafe { entry::get_fmu_state::<M>(f.c, &mut state) }, OK);
    let run = |f: &Fmu| -> Vec<u64> {
        (5..10)
            .map(|n| {
                assert_eq!(f.step(n as f64 * 0.1, 0.1), OK);
                f.get_real(VR_Y).1.to_bits()
            })
            .collect()
    };
    let first = run(&f);
    // SAFETY: a state of this instance.
    assert_eq!(unsafe { entry::set_fmu_state::<M>(f.c, state) }, OK);
    assert_eq!(run(&f), first);

    // Serialize, deserialize into a fresh state, restore, rerun.
    let mut size = 0usize;
    // SAFETY: a state of this instance and writable buffers of the reported size.
    unsafe {
        assert_eq!(
            entry::serialized_fmu_state_size::<M>(f.c, state, &mut size),
            OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            entry::serialize_fmu_state::<M>(f.c, state, bytes.as_mut_ptr(), size - 1),
            ERROR
        );
        assert!(last_message(&m).contains(&format!("expected size {size} but was {}", size - 1)));
        f.reset();
        assert_eq!(
            entry::serialize_fmu_state::<M>(f.c, state, bytes.as_mut_ptr(), size),
            OK
        );
        let mut restored: fmi2FMUstate = null_mut();
        assert_eq!(
            entry::deserialize_fmu_state::<M>(f.c, bytes.as_ptr(), size, &mut restored),
            OK
        );
        // The instance is in instantiated after the reset; restoring brings back stepComplete.
        assert_eq!(entry::set_fmu_state::<M>(f.c, restored), OK);
        assert_eq!(run(&f), first);
        // A changed byte is detected.
        bytes[size / 2] ^= 1;
        let mut other: fmi2FMUstate = null_mut();
        assert_eq!(
            entry::deserialize_fmu_state::<M>(f.c, bytes.as_ptr(), size, &mut other),
            ERROR
        );
        assert!(last_message(&m).contains("corrupt"), "{}", last_message(&m));
        assert!(other.is_null());
        f.reset();
        // A state from elsewhere is refused, freeing clears the pointer.
        let mut foreign = 0u64;
        assert_eq!(
            entry::set_fmu_state::<M>(f.c, (&mut foreign as *mut u64).cast()),
            ERROR
        );
        assert!(last_message(&m).contains("not created by this instance"));
        f.reset();
        assert_eq!(entry::free_fmu_state::<M>(f.c, &mut restored), OK);
        assert!(restored.is_null());
        assert_eq!(entry::free_fmu_state::<M>(f.c, &mut restored), OK);
        // `state` stays held by the instance and is freed with it.
    }
}

/// fmi2FreeInstance also frees the FMU states the importer still holds (FMI 2.0 leaves
/// them to the FMU then): a state never given to fmi2FreeFMUstate is not leaked.
#[test]
fn issue_15_free_instance_frees_the_fmu_states_still_held() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    f.init();
    let (mut first, mut second): (fmi2FMUstate, fmi2FMUstate) = (null_mut(), null_mut());
    // SAFETY: live instance, writable slots.
    unsafe {
        assert_eq!(entry::get_fmu_state::<M>(f.c, &mut first), OK);
        assert_eq!(entry::get_fmu_state::<M>(f.c, &mut second), OK);
    }
    assert_eq!(live_copies_of_last_model(), 3, "the model and two states");
    drop(f);
    assert_eq!(
        live_copies_of_last_model(),
        0,
        "fmi2FreeInstance left FMU states alive"
    );
}

/// A model's event reaches the importer's logger in category logEvents, when that
/// category is on, and the call's status stays OK.
#[test]
fn issue_15_a_model_event_is_logged_in_log_events() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    let events = cstr("logEvents");
    let label = cstr("event");
    let (vr, p) = (VR_LABEL, ptr(&label));
    // SAFETY: one-element arrays of valid strings.
    unsafe {
        let cats = [ptr(&events)];
        assert_eq!(entry::set_debug_logging::<M>(f.c, 1, 1, cats.as_ptr()), OK);
        assert_eq!(entry::set_string::<M>(f.c, &vr, 1, &p), OK);
    }
    f.init();
    let logged = m
        .lock()
        .unwrap()
        .iter()
        .any(|x| x.0 == OK && x.1 == "logEvents" && x.2 == "label says event");
    assert!(logged, "{:?}", m.lock().unwrap());
}

/// Issue 15: fmi2FreeInstance is logged in logCalls like every other call, before the
/// instance is gone (the importer's logger is valid until the call returns).
#[test]
fn issue_15_free_instance_is_logged_in_log_calls() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    let calls = cstr("logCalls");
    let cats = [ptr(&calls)];
    // SAFETY: live instance; an array of one valid string.
    let status = unsafe { entry::set_debug_logging::<M>(f.c, 1, 1, cats.as_ptr()) };
    assert_eq!(status, OK);
    drop(f);
    let freed = (OK, "logCalls".to_string(), "fmi2FreeInstance".to_string());
    assert_eq!(m.lock().unwrap().last(), Some(&freed));
}

#[test]
fn debug_logging_categories() {
    let m = Messages::default();
    let f = Fmu::new(&m);
    let known = cstr("logCalls");
    let unknown = cstr("logEverything");
    // SAFETY: arrays of valid strings.
    unsafe {
        let cats = [ptr(&known)];
        assert_eq!(entry::set_debug_logging::<M>(f.c, 1, 1, cats.as_ptr()), OK);
        f.setup();
        assert!(m
            .lock()
            .unwrap()
            .iter()
            .any(|x| x.1 == "logCalls" && x.2 == "fmi2SetupExperiment"));
        assert_eq!((f.enter(), f.exit(), f.step(0.0, 0.25)), (OK, OK, OK));
        let call = "fmi2DoStep(currentCommunicationPoint=0.0, communicationStepSize=0.25)";
        assert!(m
            .lock()
            .unwrap()
            .iter()
            .any(|x| x.1 == "logCalls" && x.2 == call));
        f.reset();
        let cats = [ptr(&unknown)];
        assert_eq!(
            entry::set_debug_logging::<M>(f.c, 1, 1, cats.as_ptr()),
            ERROR
        );
        assert!(last_message(&m).contains("\"logEverything\""));
        f.reset();
        // All off: even errors are not reported any more.
        assert_eq!(entry::set_debug_logging::<M>(f.c, 0, 0, null()), OK);
        let before = m.lock().unwrap().len();
        assert_eq!(f.step(0.0, 0.1), ERROR);
        assert_eq!(m.lock().unwrap().len(), before);
    }
    // Every category used is declared in the XML.
    let xml = dualv_fmi2::xml::model_description(&INFO);
    for (_, cat, _) in m.lock().unwrap().iter() {
        assert!(xml.contains(&format!("<Category name=\"{cat}\"")), "{cat}");
    }
}

#[test]
fn two_instances_on_two_threads_are_independent() {
    let run = |u: f64| {
        let m = Messages::default();
        let f = Fmu::new(&m);
        f.init();
        assert_eq!(f.set_real(VR_U, u), OK);
        for n in 0..1000 {
            assert_eq!(f.step(n as f64 * 1e-3, 1e-3), OK);
        }
        f.get_real(VR_Y).1
    };
    let reference = (run(1.0), run(-2.0));
    let a = std::thread::spawn(move || run(1.0));
    let b = std::thread::spawn(move || run(-2.0));
    assert_eq!((a.join().unwrap(), b.join().unwrap()), reference);
    assert!((reference.0 - 2.0).abs() < 1e-12 && (reference.1 + 4.0).abs() < 1e-12);
}

#[test]
fn xml_is_well_formed_and_the_guid_tracks_the_interface() {
    let xml = dualv_fmi2::xml::model_description(&INFO);
    assert!(xml.contains(&format!("guid=\"{}\"", INFO.guid())));
    assert!(xml.contains("<Enumeration declaredType=\"Mode\" start=\"1\"/>"));
    assert!(xml.contains("canNotUseMemoryManagementFunctions=\"true\""));
    // Outputs y (index 3) and steps (index 7) are the initial unknowns.
    assert!(xml
        .contains("<InitialUnknowns>\n      <Unknown index=\"3\"/>\n      <Unknown index=\"7\"/>"));
    let mut changed = INFO;
    changed.description = "another";
    assert_ne!(changed.guid(), INFO.guid());
    let _ = Status::Ok;
}

#[test]
fn lookup_finds_every_row_and_refuses_an_out_of_order_table() {
    assert!(common::INFO.table_problems().is_empty());
    for v in common::INFO.variables {
        assert_eq!(common::INFO.variable(v.vr).map(|f| f.name), Some(v.name));
    }
    assert!(common::INFO.variable(8).is_none());
    let mut rows = common::INFO.variables.to_vec();
    rows.swap(0, 1);
    let swapped = dualv_fmi2::ModelInfo {
        variables: Box::leak(rows.into_boxed_slice()),
        ..common::INFO
    };
    let problems = swapped.table_problems();
    assert_eq!(problems.len(), 1, "{problems:?}");
    assert!(problems[0].contains("out of order"), "{problems:?}");
}
