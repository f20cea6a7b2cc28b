//! Cost of sampling one point of the reference program (task space, and task plus joint
//! space through the model). Run: `cargo bench -p dualv-trajectory --bench sample`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use dualv_model::{Data, Model};
use dualv_trajectory::{Program, Timing};

fn sampling(c: &mut Criterion) {
    let model = Model::dual_v();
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
        let duration = program.duration();
        // Walk the program at an irrational step so that every segment kind is hit.
        let step = duration / 997.0 * core::f64::consts::SQRT_2;
        let mut t = 0.0;
        c.bench_function(&format!("sample/{name}"), |b| {
            b.iter(|| {
                t += step;
                if t > duration {
                    t -= duration;
                }
                black_box(program.sample(black_box(t)))
            })
        });
        let mut data = Data::new();
        let mut t = 0.0;
        c.bench_function(&format!("sample_joints/{name}"), |b| {
            b.iter(|| {
                t += step;
                if t > duration {
                    t -= duration;
                }
                black_box(program.sample_joints(black_box(t), &model, &mut data).ok())
            })
        });
    }
}

criterion_group!(benches, sampling);
criterion_main!(benches);
