//! Runs the closed loop of the reference experiment for profiling the tick, e.g.
//! `valgrind --tool=callgrind target/release/examples/profile_tick` (instruction counts do
//! not depend on the machine's load).
use dualv_control::{Controller, ControllerConfig, Feedforward, Tracker};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Model};
use dualv_trajectory::{Program, Timing};

fn main() {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    config.feedforward = Feedforward::Exact;
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let mut tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
    let mut state = PlantState::at_rest(tracker.program().start_pose());
    let mut data = Data::new();
    data.update(&model, &state.pose, &state.rate).unwrap();
    tracker.start(&data.q).unwrap();
    for _ in 0..30_000 {
        let tau = tracker.tick(&data.q).unwrap().torque;
        state = rk4_step(&model, &mut data, &state, &tau, 1e-4).unwrap();
    }
    println!("{:?}", state.pose);
}
