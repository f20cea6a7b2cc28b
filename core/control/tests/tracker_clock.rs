//! The tracker's clock: tick k runs at t_k = k h on the program's samples, and the run is
//! finished once t_k has passed the program's end. Added for mutants cargo-mutants found
//! alive in tracker.rs (issue 15): the tests that ran tracker.rs's code did not look at its
//! clock.

use dualv_control::{Controller, ControllerConfig, Tracker};
use dualv_model::{inverse_kinematics, Model};
use dualv_trajectory::{Program, Timing};

fn tracker() -> (Model, Tracker) {
    let model = Model::dual_v();
    let config = ControllerConfig::for_model(&model).unwrap();
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
    (model, tracker)
}

#[test]
fn issue_15_tick_k_runs_at_k_h_on_the_programs_sample() {
    let (model, mut t) = tracker();
    let h = t.controller().config().period;
    let q0 = inverse_kinematics(&model, &t.program().start_pose()).unwrap();
    t.start(&q0).unwrap();
    for k in 0..300u64 {
        let time = k as f64 * h;
        assert_eq!(t.time().to_bits(), time.to_bits(), "tick {k}");
        assert_eq!(t.tick_index(), k);
        let expected = t.program().sample(time);
        assert_eq!(t.upcoming().pose, expected.pose, "tick {k}");
        // The robot on its reference.
        let q = inverse_kinematics(&model, &expected.pose).unwrap();
        t.tick(&q).unwrap();
        assert_eq!(t.sample().pose, expected.pose, "tick {k}");
    }
}

#[test]
fn issue_15_finished_once_the_tick_time_has_passed_the_programs_end() {
    let (_, mut t) = tracker();
    let duration = t.program().duration();
    let h = t.controller().config().period;
    let mut state = t.snapshot();
    let last = (duration / h).round() as u64;
    for next_tick in [
        0,
        1,
        2,
        1000,
        last / 2,
        last - 2,
        last - 1,
        last,
        last + 1,
        last + 2,
        last + 5,
    ] {
        state.next_tick = next_tick;
        t.restore(&state).unwrap();
        let time = next_tick as f64 * h;
        assert_eq!(
            t.finished(),
            time > duration,
            "tick {next_tick} at {time} s, program {duration} s"
        );
        // The restored sample is the one the last tick ran on.
        let previous = next_tick.saturating_sub(1) as f64 * h;
        assert_eq!(
            t.sample().pose,
            t.program().sample(previous).pose,
            "tick {next_tick}"
        );
    }
    state.next_tick = last + 1;
    t.restore(&state).unwrap();
    assert!(t.finished());
    state.next_tick = last - 1;
    t.restore(&state).unwrap();
    assert!(!t.finished());
}
