//! Snapshots (follow-up of issue 5, O(1) FMU state serialization): a run resumed from a
//! snapshot, through its bytes, in another tracker gives ticks bit-identical to the run that
//! was never interrupted; a faulted snapshot stays faulted; corrupt bytes are refused and
//! change nothing.

use dualv_control::{
    Controller, ControllerConfig, ControllerState, Fault, Reference, SnapshotError, Status,
    TickOutput, Tracker, TrackerState,
};
use dualv_model::simulation::{rk4_step, PlantState};
use dualv_model::{Data, Joints, Model};
use dualv_trajectory::{Program, Timing};

const H: f64 = 1e-4;

/// The simulated robot the controller drives.
#[derive(Clone)]
struct Robot {
    state: PlantState,
    data: Data,
}

fn setup() -> (Model, Tracker, Robot) {
    let model = Model::dual_v();
    let config = ControllerConfig::for_model(&model).unwrap();
    let program = Program::reference(Timing::PROPOSED).unwrap();
    let tracker = Tracker::new(program, Controller::new(model.clone(), config).unwrap());
    let state = PlantState::at_rest(tracker.program().start_pose());
    let mut data = Data::new();
    data.update(&model, &state.pose, &state.rate).unwrap();
    (model, tracker, Robot { state, data })
}

/// Every value of an output, as bits.
fn bits(o: &TickOutput) -> Vec<u64> {
    let mut v: Vec<f64> = Vec::new();
    for j in [
        o.torque,
        o.feedback,
        o.feedforward,
        o.q_desired,
        o.qdot_desired,
        o.qddot_desired,
        o.qdot_estimate,
        o.joint_error,
    ] {
        v.extend(j.iter());
    }
    for p in [
        o.reference.pose,
        o.reference.velocity,
        o.reference.acceleration,
        o.pose_estimate,
        o.cartesian_error,
    ] {
        v.extend(p.iter());
    }
    v.extend([
        o.internal_before,
        o.internal_sent,
        o.saturation_scale,
        o.fk_residual,
    ]);
    v.into_iter().map(f64::to_bits).collect()
}

/// `ticks` closed-loop ticks; the bits of every output, sample and tick index.
fn run(model: &Model, tracker: &mut Tracker, robot: &mut Robot, ticks: usize) -> Vec<Vec<u64>> {
    let mut trace = Vec::with_capacity(ticks);
    for _ in 0..ticks {
        let out = *tracker.tick(&robot.data.q).unwrap();
        let mut row = bits(&out);
        let s = tracker.sample();
        row.extend([s.lambda.to_bits(), s.segment as u64, tracker.tick_index()]);
        trace.push(row);
        robot.state = rk4_step(model, &mut robot.data, &robot.state, &out.torque, H).unwrap();
    }
    trace
}

#[test]
fn a_run_resumed_from_bytes_is_bit_identical_to_the_uninterrupted_run() {
    let (model, mut tracker, mut robot) = setup();
    tracker.start(&robot.data.q).unwrap();
    // 1.5 s: on the move to the circle, every filter and the FK warm start are in motion.
    run(&model, &mut tracker, &mut robot, 15_000);
    let bytes = tracker.snapshot().to_bytes();
    assert_eq!(bytes.len(), TrackerState::SIZE);
    let at_snapshot = robot.clone();
    // Through the circle's start (2 s) and into it.
    let uninterrupted = run(&model, &mut tracker, &mut robot, 10_000);

    // Another tracker with another history: started and driven off the path for 0.3 s.
    let (_, mut other, mut elsewhere) = setup();
    other.start(&elsewhere.data.q).unwrap();
    for k in 0..3_000 {
        let q = elsewhere.data.q + Joints::repeat(1e-4 * (k as f64 * 0.01).sin());
        let _ = other.tick(&q);
    }
    elsewhere = at_snapshot;
    other
        .restore(&TrackerState::from_bytes(&bytes).unwrap())
        .unwrap();
    assert_eq!(other.tick_index(), 15_000);
    let resumed = run(&model, &mut other, &mut elsewhere, 10_000);
    assert_eq!(resumed.len(), uninterrupted.len());
    for (k, (a, b)) in uninterrupted.iter().zip(&resumed).enumerate() {
        assert_eq!(a, b, "tick {} after the snapshot differs", k);
    }
    assert_eq!(elsewhere.state, robot.state);
}

#[test]
fn a_resumed_idle_tracker_starts_like_a_new_one_and_the_snapshot_is_of_fixed_size() {
    let (model, mut fresh, mut robot) = setup();
    let idle = fresh.snapshot();
    assert_eq!(idle.controller.status, Status::Idle);
    // A tracker that ran, restored to the idle snapshot, is idle and refuses to tick.
    let (_, mut used, used_robot) = setup();
    used.start(&used_robot.data.q).unwrap();
    let _ = used.tick(&used_robot.data.q);
    used.restore(&idle).unwrap();
    assert_eq!(used.status(), Status::Idle);
    assert_eq!(used.tick(&used_robot.data.q), Err(Fault::NotStarted));
    // The snapshot's size does not depend on how long the run was.
    fresh.start(&robot.data.q).unwrap();
    run(&model, &mut fresh, &mut robot, 100);
    let short = fresh.snapshot().to_bytes().len();
    run(&model, &mut fresh, &mut robot, 5_000);
    assert_eq!(fresh.snapshot().to_bytes().len(), short);
}

#[test]
fn a_faulted_snapshot_restores_the_fault_and_zero_torque() {
    let (model, mut tracker, mut robot) = setup();
    tracker.start(&robot.data.q).unwrap();
    run(&model, &mut tracker, &mut robot, 500);
    let mut q = robot.data.q;
    q[2] += 0.2;
    let fault = tracker.tick(&q).unwrap_err();
    assert!(matches!(fault, Fault::TrackingError { joint: 2, .. }));
    let bytes = tracker.snapshot().to_bytes();

    let (_, mut other, other_robot) = setup();
    other.start(&other_robot.data.q).unwrap();
    other
        .restore(&TrackerState::from_bytes(&bytes).unwrap())
        .unwrap();
    assert_eq!(other.status(), Status::Faulted(fault));
    assert_eq!(other.controller().output().torque, Joints::zeros());
    assert_eq!(
        bits(other.controller().output()),
        bits(tracker.controller().output())
    );
    assert_eq!(other.tick(&robot.data.q), Err(fault));
    assert_eq!(other.tick_index(), tracker.tick_index() + 1);
}

#[test]
fn corrupt_bytes_are_refused_and_leave_the_tracker_unchanged() {
    let (model, mut tracker, mut robot) = setup();
    tracker.start(&robot.data.q).unwrap();
    run(&model, &mut tracker, &mut robot, 200);
    let mut bytes = tracker.snapshot().to_bytes();
    // One flipped bit in the filter history.
    bytes[40] ^= 0x04;
    let err = TrackerState::from_bytes(&bytes).unwrap_err();
    assert_eq!(err, SnapshotError::Checksum);
    assert!(err.to_string().contains("corrupt"), "{err}");
    let err = TrackerState::from_bytes(&bytes[..bytes.len() - 1]).unwrap_err();
    assert!(
        err.to_string().contains(&format!(
            "expected {} bytes but was {}",
            TrackerState::SIZE,
            TrackerState::SIZE - 1
        )),
        "{err}"
    );

    // A well-formed but invalid state (NaN in the filter) is refused by restore, which then
    // changes nothing.
    let before = tracker.snapshot();
    let mut bad = before;
    bad.controller.position_rate.outputs[0][1] = f64::NAN;
    let (_, mut other, _) = setup();
    let untouched = other.snapshot();
    assert_eq!(
        other.restore(&bad),
        Err(SnapshotError::NonFinite {
            field: "position_rate filter history"
        })
    );
    assert_eq!(other.snapshot(), untouched);
    assert_eq!(tracker.snapshot(), before);
}

/// cargo-mutants (issue 15): the encoded sizes were only checked through a round trip,
/// which zero-pads a buffer sized too large, so a wrong size of the fault record (72 bytes
/// for 45) survived. The declared sizes are those the encoders write.
#[test]
fn issue_15_declared_snapshot_sizes_are_the_bytes_written() {
    use dualv_codec::{Buffer, FixedBuffer, Writer};
    let model = Model::dual_v();
    let mut c =
        Controller::new(model.clone(), ControllerConfig::for_model(&model).unwrap()).unwrap();
    let home = model.home_pose();
    let q = dualv_model::inverse_kinematics(&model, &home).unwrap();
    c.start(&q, &Reference::at_rest(home)).unwrap();
    let state = c.snapshot();
    // Room for more than the declared size: a larger encoding would show.
    let mut w = Writer::with_buffer(FixedBuffer::<1024>::new());
    state.encode(&mut w);
    assert_eq!(w.into_buffer().written().len(), ControllerState::ENCODED);
    assert_eq!(state.to_bytes().len(), ControllerState::SIZE);
}

/// cargo-mutants (issue 15): `TrackerState::validate` as `Ok(())`, and a fault's chain
/// index left unchecked, survived. A state with a non-finite pose or a chain index out of
/// 0..4 is refused.
#[test]
fn issue_15_invalid_snapshots_are_refused_by_validate() {
    let (_, tracker, _) = setup();
    let good = tracker.snapshot();
    assert!(good.validate().is_ok());
    let mut nan = good;
    nan.controller.last_pose.x = f64::NAN;
    assert!(
        matches!(nan.validate(), Err(SnapshotError::NonFinite { .. })),
        "{:?}",
        nan.validate()
    );
    let mut bad_chain = good;
    bad_chain.controller.status =
        Status::Faulted(Fault::Reference(dualv_model::Error::WrongWorkingMode {
            chain: 4,
        }));
    assert!(
        matches!(bad_chain.validate(), Err(SnapshotError::OutOfRange { .. })),
        "{:?}",
        bad_chain.validate()
    );
}

/// An undone tick (the controller FMU's, when q is set again after tau was read) leaves the
/// tracker as if it had never run: the state and sample before it, and the following ticks
/// bit-identical to those of a run that never made it. The state it offers before the tick
/// is the snapshot taken then.
#[test]
fn an_undone_tick_leaves_the_tracker_as_if_it_had_not_run() {
    let (model, mut tracker, mut robot) = setup();
    tracker.start(&robot.data.q).unwrap();
    run(&model, &mut tracker, &mut robot, 300);
    let mut never = tracker.clone();
    let before = tracker.snapshot();
    let sample_before = *tracker.sample();
    let mut wrong = robot.data.q;
    wrong[2] += 1e-4;
    tracker.tick(&wrong).unwrap();
    assert_ne!(tracker.snapshot(), before);
    assert_eq!(tracker.snapshot_before_last_tick(), Some(before));
    assert!(tracker.undo_tick());
    assert_eq!(tracker.snapshot(), before);
    assert_eq!(tracker.tick_index(), before.next_tick);
    assert_eq!(*tracker.sample(), sample_before);
    assert!(!tracker.undo_tick(), "one undo per tick");
    assert_eq!(tracker.snapshot_before_last_tick(), None);
    let mut robot_never = robot.clone();
    assert_eq!(
        run(&model, &mut tracker, &mut robot, 50),
        run(&model, &mut never, &mut robot_never, 50)
    );
    assert_eq!(tracker.snapshot(), never.snapshot());
}

/// A tick that faults can be undone like any other, and changes nothing but the status and
/// the torque: a start, a restore or a reset since the last tick leaves nothing to undo.
#[test]
fn a_faulted_tick_changes_only_status_and_torque_and_can_be_undone() {
    let (model, mut tracker, mut robot) = setup();
    tracker.start(&robot.data.q).unwrap();
    assert!(!tracker.undo_tick(), "nothing to undo after a start");
    run(&model, &mut tracker, &mut robot, 100);
    let before = tracker.snapshot();
    let mut broken = robot.data.q;
    broken[1] = f64::NAN;
    assert!(tracker.tick(&broken).is_err());
    let after = tracker.snapshot();
    assert_eq!(
        after.controller.status,
        Status::Faulted(Fault::NonFiniteMeasurement { joint: 1 })
    );
    assert_eq!(after.controller.output.torque, Joints::zeros());
    let mut expected = before.controller;
    expected.status = after.controller.status;
    expected.output.torque = Joints::zeros();
    assert_eq!(after.controller, expected);
    assert!(tracker.undo_tick());
    assert_eq!(tracker.snapshot(), before);
    tracker.tick(&robot.data.q).unwrap();
    tracker.restore(&before).unwrap();
    assert!(!tracker.undo_tick(), "nothing to undo after a restore");
}
