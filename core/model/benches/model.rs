//! Medians of the model's real-time building blocks (quoted in the README):
//! `cargo bench -p dualv-model --bench model`.

use criterion::{criterion_group, criterion_main, Criterion};
use dualv_model::dynamics::{forward_dynamics, inverse_dynamics, paper_torques};
use dualv_model::{forward_kinematics, inverse_kinematics, Data, FkOptions, Model, Pose};
use std::hint::black_box;

fn model_benches(c: &mut Criterion) {
    let model = Model::dual_v();
    let x = Pose::new(0.03, -0.02, 0.05);
    let xdot = Pose::new(0.4, -0.3, 0.5);
    let xddot = Pose::new(10.0, 5.0, 20.0);
    let mut data = Data::new();
    data.update(&model, &x, &xdot).unwrap();
    let tau = inverse_dynamics(&model, &data, &xddot).unwrap();
    let q = inverse_kinematics(&model, &x).unwrap();
    // The controller's warm start: last tick's pose, 100 us earlier at 0.5 m/s.
    let guess = x - xdot * 1e-4;
    let fk = FkOptions::default();

    c.bench_function("ik_jm_jmdot (Data::update)", |b| {
        b.iter(|| black_box(&mut data).update(&model, black_box(&x), black_box(&xdot)))
    });
    data.update(&model, &x, &xdot).unwrap();
    c.bench_function("inverse_dynamics (exact, min-norm)", |b| {
        b.iter(|| inverse_dynamics(&model, black_box(&data), black_box(&xddot)))
    });
    c.bench_function("forward_dynamics (exact)", |b| {
        b.iter(|| forward_dynamics(&model, black_box(&data), black_box(&tau)))
    });
    c.bench_function("paper_torques (tau1..tau3)", |b| {
        b.iter(|| paper_torques(&model, black_box(&data), black_box(&xddot)))
    });
    c.bench_function("forward_kinematics (warm start)", |b| {
        b.iter(|| forward_kinematics(&model, black_box(&q), black_box(&guess), &fk))
    });
}

criterion_group!(benches, model_benches);
criterion_main!(benches);
