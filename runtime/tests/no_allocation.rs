//! Nothing in the cycle allocates: a counting allocator over a whole run, enabling and the
//! drives' disable included, on the sim backend with quantisation, delay and noise.

mod common;

use common::{config, short_program};
use dualv_tests::counting_alloc::{allocations, watch, CountingAllocator};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_whole_run_allocates_nothing_in_the_cycle() {
    let c = config("[sim]\nnoise_counts = 2.0\ndelay_cycles = 2");
    let program = short_program(&c);
    // The counter is on only on this thread, from the first cycle to the last.
    let run = common::run_sim_counting(
        &c,
        program,
        || {
            watch(true);
        },
        || {
            watch(false);
        },
    );
    assert_eq!(run.outcome.stop.kind(), "program_complete");
    assert!(run.outcome.cycles > 9000);
    assert_eq!(allocations(), 0);
    // The counter counts: an allocation on this thread is seen.
    watch(true);
    let v = std::hint::black_box(vec![1u8; 16]);
    watch(false);
    drop(v);
    assert_eq!(allocations(), 1);
}

/// The host link in the cycle: a `set kp=...` swap taken at a boundary, commands popped,
/// the state published, the old tracker pushed back: no allocation either.
#[test]
fn a_gain_swap_through_the_host_link_allocates_nothing_in_the_cycle() {
    use dualv_runtime::clock::VirtualClock;
    use dualv_runtime::cycle::{run, Supervisor, Watchdog};
    use dualv_runtime::host::{CycleCommand, HostLink, Shared};
    use dualv_runtime::setup;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;

    let c = config("");
    let program = short_program(&c);
    let model = setup::model(&c).unwrap();
    let controller = setup::controller_config(&c, &model).unwrap();
    let mut softer = controller;
    softer.kp = dualv_model::Joints::repeat(1500.0);
    let replacement = Box::new(setup::tracker(program.clone(), model.clone(), softer).unwrap());
    let start = program.start_pose();
    let tracker = setup::tracker(program, model.clone(), controller).unwrap();
    let mut supervisor = Supervisor::new(tracker, &c);
    let mut bus = dualv_runtime::sim::SimBus::new(&c, model, start).unwrap();
    let (mut commands, from_host) = rtrb::RingBuffer::new(4);
    let (returned, mut to_free) = rtrb::RingBuffer::new(4);
    let shared = Arc::new(Shared::default());
    let signal = AtomicBool::new(false);
    let mut link = HostLink::new(&signal, from_host, returned, shared.clone());
    assert!(commands.push(CycleCommand::Swap(replacement)).is_ok());
    let mut records = Vec::with_capacity(20_000);
    watch(true);
    let outcome = run(
        &mut supervisor,
        &mut bus,
        &mut VirtualClock::new(),
        &mut records,
        &mut Watchdog::new(100_000, 1_000_000, 10),
        &mut link,
        100_000,
    );
    watch(false);
    assert_eq!(outcome.stop.kind(), "program_complete");
    assert_eq!(shared.swaps.load(Ordering::Relaxed), 1);
    assert_eq!(supervisor.tracker().controller().config().kp[0], 1500.0);
    assert!(
        to_free.pop().is_ok(),
        "the old tracker came back to be freed"
    );
    assert_eq!(allocations(), 0);
}

/// The baseline's loop (`dualv-drive baseline`), calibration included, allocates nothing
/// either: its execution times are read beside the runtime's as the machine's share, so it
/// must not carry costs the cycle does not have. Calibration needs a clock that measures
/// (the monotonic one, a few hundred cycles); the long run is on virtual time.
#[test]
fn the_baseline_loop_allocates_nothing() {
    use dualv_runtime::baseline::{calibrate, run, Sample};
    use dualv_runtime::clock::{MonotonicClock, VirtualClock};

    let mut samples = vec![Sample::default(); 10_000];
    let mut scratch = vec![Sample::default(); 200];
    watch(true);
    let (work, _) = calibrate(&mut MonotonicClock, 2_000, 100_000, &mut scratch);
    let overruns = run(&mut VirtualClock::new(), &work, 100_000, &mut samples);
    watch(false);
    assert_eq!(overruns, 0, "a virtual clock never overruns");
    assert!(samples.iter().all(|s| s.latency_ns == 0));
    assert_eq!(allocations(), 0);
}
