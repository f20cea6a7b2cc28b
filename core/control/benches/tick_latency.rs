//! Distribution of the tick time over a whole closed-loop run of the reference experiment,
//! for the worst case the README quotes: `cargo bench -p dualv-control --bench tick_latency`.
//! Each tick is timed alone with `Instant`; the maximum includes whatever the OS does to the
//! process (this is not a real-time kernel), so read it as an upper bound.

use std::time::{Duration, Instant};

use dualv_control::{Controller, ControllerConfig, Feedforward, Tracker};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Model};
use dualv_trajectory::{Program, Timing};

fn main() {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.feedforward = Feedforward::Exact;
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let duration = program.duration();
    let mut tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
    let mut state = PlantState::at_rest(tracker.program().start_pose());
    let mut data = Data::new();
    data.update(&model, &state.pose, &state.rate).unwrap();
    tracker.start(&data.q).unwrap();
    let ticks = (duration / 1e-4) as usize;
    let mut times: Vec<Duration> = Vec::with_capacity(ticks);
    for _ in 0..3 {
        // Three passes so the figures do not hinge on one scheduler hiccup.
        tracker
            .start(&{
                state = PlantState::at_rest(tracker.program().start_pose());
                data.update(&model, &state.pose, &state.rate).unwrap();
                data.q
            })
            .unwrap();
        for _ in 0..ticks {
            let q = data.q;
            let start = Instant::now();
            let tau = tracker.tick(&q).unwrap().torque;
            times.push(start.elapsed());
            state = rk4_step(&model, &mut data, &state, &tau, 1e-4).unwrap();
        }
    }
    times.sort();
    let pct = |p: f64| times[((times.len() - 1) as f64 * p) as usize];
    println!(
        "tracker tick (exact ff, projection) over {} ticks: median {:?}, p99 {:?}, p99.9 {:?}, max {:?}",
        times.len(),
        pct(0.5),
        pct(0.99),
        pct(0.999),
        times[times.len() - 1]
    );
}
