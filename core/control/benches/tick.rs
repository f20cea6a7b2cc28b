//! Cost of one controller tick with exact feedforward and projection (the README quotes
//! the medians): `cargo bench -p dualv-control --bench tick`.
//!
//! The inputs are a recorded stretch of the closed loop in the middle of the circle, replayed
//! in order, so forward kinematics gets the warm start it gets on the robot.

use criterion::{criterion_group, criterion_main, Criterion};
use dualv_control::{Controller, ControllerConfig, Feedforward, Reference, Tracker};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Joints, Model};
use dualv_trajectory::{Program, Timing};
use std::hint::black_box;
use std::time::{Duration, Instant};

/// (measured q, reference) of 2000 consecutive ticks from t = 2.2 s, and the controller as
/// it was before the first of them.
fn recorded_stretch(feedforward: Feedforward) -> (Tracker, Vec<(Joints, Reference)>) {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.feedforward = feedforward;
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let mut tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
    let mut state = PlantState::at_rest(tracker.program().start_pose());
    let mut data = Data::new();
    data.update(&model, &state.pose, &state.rate).unwrap();
    tracker.start(&data.q).unwrap();
    let mut snapshot = None;
    let mut stretch = Vec::new();
    for k in 0..24_000 {
        if k == 22_000 {
            snapshot = Some(tracker.clone());
        }
        let q = data.q;
        let tau = tracker.tick(&q).unwrap().torque;
        if k >= 22_000 {
            stretch.push((q, Reference::from(tracker.sample())));
        }
        state = rk4_step(&model, &mut data, &state, &tau, 1e-4).unwrap();
    }
    (snapshot.unwrap(), stretch)
}

fn tick_benches(c: &mut Criterion) {
    for (name, ff) in [
        ("controller_tick (exact ff, projection)", Feedforward::Exact),
        ("controller_tick (paper ff, projection)", Feedforward::Paper),
    ] {
        let (tracker, stretch) = recorded_stretch(ff);
        c.bench_function(name, |b| {
            // Replay the stretch from the snapshot, restarting from it (untimed) whenever the
            // stretch runs out, so that the controller always sees consistent inputs.
            b.iter_custom(|iters| {
                let mut total = Duration::ZERO;
                let mut done = 0;
                while done < iters {
                    let mut controller = tracker.controller().clone();
                    let n = (iters - done).min(stretch.len() as u64) as usize;
                    let start = Instant::now();
                    for (q, r) in &stretch[..n] {
                        black_box(controller.tick(black_box(q), black_box(r)).unwrap().torque);
                    }
                    total += start.elapsed();
                    done += n as u64;
                }
                total
            })
        });
        if ff == Feedforward::Exact {
            c.bench_function("tracker_tick (program sample + exact tick)", |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    let mut done = 0;
                    while done < iters {
                        let mut t = tracker.clone();
                        let n = (iters - done).min(stretch.len() as u64) as usize;
                        let start = Instant::now();
                        for (q, _) in &stretch[..n] {
                            black_box(t.tick(black_box(q)).unwrap().torque);
                        }
                        total += start.elapsed();
                        done += n as u64;
                    }
                    total
                })
            });
        }
    }
}

criterion_group!(benches, tick_benches);
criterion_main!(benches);
