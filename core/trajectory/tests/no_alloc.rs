//! Sampling a program (task space, and joint space through the model) does not allocate.
//! A counting global allocator counts the heap allocations of the test's own thread: the
//! test runner's main thread allocates while it waits (about 1 run in 100 saw "allocated 4
//! times" when every thread was counted).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use dualv_model::{Data, Model};
use dualv_trajectory::{Program, Timing};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn count() {
    ALLOCATIONS.with(|a| a.set(a.get() + 1));
}

fn allocations() -> usize {
    ALLOCATIONS.with(|a| a.get())
}

// SAFETY: forwards to the system allocator unchanged; the counter only touches a
// const-initialised thread-local, which does not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn sampling_does_not_allocate() {
    let model = Model::dual_v();
    let mut data = Data::new();
    let programs = [
        Program::reference(Timing::Classical).unwrap(),
        Program::reference(Timing::PROPOSED).unwrap(),
        Program::reference(Timing::TrapezoidC3 { blend: 0.1 }).unwrap(),
    ];
    let mut checksum = 0.0;
    let before = allocations();
    for p in &programs {
        let n = 20_000;
        for k in 0..=n {
            let t = p.duration() * k as f64 / n as f64;
            let s = p.sample(t);
            checksum += s.pose.x + p.lambda(t) + p.segment_index(t) as f64;
            if let Ok((_, j)) = p.sample_joints(t, &model, &mut data) {
                checksum += j.qddot[0];
            }
        }
    }
    let after = allocations();
    assert!(checksum.is_finite());
    assert_eq!(
        after - before,
        0,
        "sampling allocated {} times",
        after - before
    );

    // The counter works: building a program allocates (so the assertion above can fail).
    let before = allocations();
    let p = Program::reference(Timing::PROPOSED).unwrap();
    assert!(allocations() > before);
    drop(p);
}
