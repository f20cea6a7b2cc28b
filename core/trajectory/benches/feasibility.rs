//! Cost of the feasibility check of the whole reference program (10.5 s, 105 015 instants
//! at the 1e-4 s control period), which the controller FMU runs in
//! fmi2ExitInitializationMode. Run: `cargo bench -p dualv-trajectory --bench feasibility`.
//!
//! Instruction counts (the reliable figure on a shared machine): build the bench
//! (`--no-run` prints its path), run one check under callgrind in criterion's test mode,
//! `valgrind --tool=callgrind --callgrind-out-file=cg.out <bench binary> --exact check/trapezoid`,
//! and read the inclusive count of `dualv_trajectory::feasibility::check` in
//! `callgrind_annotate --inclusive=yes cg.out`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use dualv_model::Model;
use dualv_trajectory::feasibility::{self, Limits};
use dualv_trajectory::{Program, Timing};

fn feasibility_check(c: &mut Criterion) {
    let model = Model::dual_v();
    let limits = Limits::for_model(&model);
    let mut group = c.benchmark_group("check");
    // 10.5 s of program (105,015 instants) per iteration: few samples are enough.
    group.sample_size(10);
    for (name, timing) in [
        ("classical", Timing::Classical),
        ("trapezoid", Timing::PROPOSED),
        ("trapezoid_c3", Timing::TrapezoidC3 { blend: 0.1 }),
    ] {
        let program = match Program::reference(timing) {
            Ok(p) => p,
            Err(e) => {
                eprintln!("cannot build the reference program: {e}");
                return;
            }
        };
        group.bench_function(name, |b| {
            b.iter(|| black_box(feasibility::check(black_box(&program), &model, &limits).is_ok()))
        });
    }
    group.finish();
}

criterion_group!(benches, feasibility_check);
criterion_main!(benches);
