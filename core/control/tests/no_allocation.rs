//! The tick allocates nothing: a counting global allocator watches this thread while the
//! tracker runs a second of the reference experiment against the simulated robot.
//! The count is per thread, so tests running in parallel do not disturb it.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use dualv_control::{Controller, ControllerConfig, Feedforward, Tracker};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Model};
use dualv_trajectory::{Program, Timing};

struct Counting;

thread_local! {
    static WATCHING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    if WATCHING.with(|w| w.get()) {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
    }
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

// SAFETY: every call is forwarded unchanged to the system allocator; the counter only
// touches const-initialised thread-locals, which do not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as our caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as our caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as our caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn tick_does_not_allocate() {
    let model = Model::dual_v();
    for feedforward in [
        Feedforward::Exact,
        Feedforward::Paper,
        Feedforward::PaperNoTau3,
        Feedforward::None,
    ] {
        let mut config = ControllerConfig::for_model(&model).unwrap();
        config.feedforward = feedforward;
        let program = Program::reference(Timing::PROPOSED).unwrap();
        let mut tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
        let mut state = PlantState::at_rest(tracker.program().start_pose());
        let mut data = Data::new();
        data.update(&model, &state.pose, &state.rate).unwrap();
        tracker.start(&data.q).unwrap();

        let before = allocations();
        WATCHING.with(|w| w.set(true));
        // 2.5 s: rest, the move to the circle and the whole circle.
        for _ in 0..25_000 {
            let tau = tracker.tick(&data.q).unwrap().torque;
            state = rk4_step(&model, &mut data, &state, &tau, 1e-4).unwrap();
        }
        WATCHING.with(|w| w.set(false));
        assert_eq!(allocations() - before, 0, "{feedforward:?} allocated");
    }
}

/// The counter works: an allocation while watching is seen (so the test above can fail).
#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    WATCHING.with(|w| w.set(true));
    let v: Vec<u64> = Vec::with_capacity(16);
    std::hint::black_box(&v);
    WATCHING.with(|w| w.set(false));
    assert_eq!(allocations() - before, 1);
}
