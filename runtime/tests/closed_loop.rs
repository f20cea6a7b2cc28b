//! The runtime on the sim backend against the Rust-only closed loop of `verification`.

mod common;

use common::{config, run_sim};
use dualv_runtime::cycle::Phase;
use dualv_runtime::setup;
use dualv_trajectory::Program;
use dualv_verification::{simulate, RunOptions};

/// Zero delay, no quantisation, virtual time: the runtime is the verification closed loop
/// (same program, same gains, same RK4 plant), to 1e-12 m over the whole reference
/// experiment. Only the unit conversions (counts, per mille) stand between them.
#[test]
fn sim_without_delay_or_quantisation_reproduces_the_verification_closed_loop() {
    let c = config(
        "[sim]\ndelay_cycles = 0\nencoder_quantisation = false\ntorque_quantisation = false",
    );
    let timing = setup::timing(&c).unwrap();
    let model = setup::model(&c).unwrap();
    let controller = setup::controller_config(&c, &model).unwrap();
    let program = Program::reference(timing).unwrap();
    let reference = simulate(
        program.clone(),
        model.clone(),
        controller,
        &RunOptions::new(model.clone()),
    )
    .unwrap();
    let run = run_sim(&c, program);
    assert_eq!(run.outcome.stop.kind(), "program_complete");
    let ticks: Vec<_> = run
        .records
        .iter()
        .filter(|r| r.phase == Phase::Running)
        .collect();
    // The closed loop records one tick past the end; the runtime stops at the end.
    assert!(
        ticks.len() + 2 >= reference.len(),
        "{} vs {}",
        ticks.len(),
        reference.len()
    );
    let mut worst: f64 = 0.0;
    for (r, v) in ticks.iter().zip(&reference) {
        assert_eq!(r.time, v.time);
        for i in 0..2 {
            worst = worst.max((r.estimate[i] - v.estimate[i]).abs());
            worst = worst.max((r.desired[i] - v.desired[i]).abs());
        }
    }
    assert!(worst < 1e-12, "largest difference {worst:e} m");
}

/// The sim bus, keeping the simulated robot's true pose at each read (what a real bus
/// cannot give: the test's ground truth).
struct Truth {
    bus: dualv_runtime::sim::SimBus,
    poses: Vec<[f64; 2]>,
}

impl dualv_runtime::bus::Bus for Truth {
    fn deadline_correction_ns(&mut self, late_ns: u64) -> i64 {
        self.bus.deadline_correction_ns(late_ns)
    }

    fn read(
        &mut self,
        tx: &mut [dualv_runtime::pdo::TxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        let x = self.bus.plant_state().pose;
        self.poses.push([x[0], x[1]]);
        self.bus.read(tx)
    }

    fn write(
        &mut self,
        rx: &[dualv_runtime::pdo::RxPdo; 4],
    ) -> Result<(), dualv_runtime::bus::BusFault> {
        self.bus.write(rx)
    }
}

/// A run of the reference experiment on the sim bus configured by `sim`.
struct Tracking {
    /// Peak |X_d - X| over the running cycles [m].
    peak: f64,
    /// Largest change of a commanded joint torque from one cycle to the next [N m].
    torque_step: f64,
    /// Largest gain from joint errors to the plate's position, the largest singular value of
    /// the translation rows of Jm^+ over the desired poses [m/rad].
    compliance: f64,
}

fn tracking(sim: &str) -> Tracking {
    use dualv_runtime::clock::VirtualClock;
    use dualv_runtime::cycle::{run, Supervisor, Watchdog};
    let c = config(sim);
    let model = setup::model(&c).unwrap();
    let controller = setup::controller_config(&c, &model).unwrap();
    let program = Program::reference(setup::timing(&c).unwrap()).unwrap();
    let start = program.start_pose();
    let tracker = setup::tracker(program, model.clone(), controller).unwrap();
    let mut supervisor = Supervisor::new(tracker, &c);
    let bus = dualv_runtime::sim::SimBus::new(&c, model.clone(), start).unwrap();
    let mut truth = Truth {
        bus,
        poses: Vec::with_capacity(120_000),
    };
    let mut records = Vec::with_capacity(120_000);
    let outcome = run(
        &mut supervisor,
        &mut truth,
        &mut VirtualClock::new(),
        &mut records,
        &mut Watchdog::new(100_000, 1_000_000, 10),
        &mut &std::sync::atomic::AtomicBool::new(false),
        100_000,
    );
    assert_eq!(outcome.stop.kind(), "program_complete", "{}", outcome.stop);
    let running: Vec<_> = records
        .iter()
        .zip(&truth.poses)
        .filter(|(r, _)| r.phase == Phase::Running)
        .collect();
    let mut t = Tracking {
        peak: 0.0,
        torque_step: 0.0,
        compliance: 0.0,
    };
    let mut data = dualv_model::Data::new();
    for (k, (r, x)) in running.iter().enumerate() {
        let e = ((r.desired[0] - x[0]).powi(2) + (r.desired[1] - x[1]).powi(2)).sqrt();
        t.peak = t.peak.max(e);
        if k > 0 {
            for j in 0..4 {
                t.torque_step = t
                    .torque_step
                    .max((r.tau[j] - running[k - 1].0.tau[j]).abs());
            }
        }
        if k % 100 == 0 {
            let pose = dualv_model::Pose::from(r.desired);
            data.update(&model, &pose, &dualv_model::Pose::zeros())
                .unwrap();
            // dX = Jm^+ dq: the translation rows of the pseudo-inverse, their largest gain.
            let pinv = data.jm.pseudo_inverse(1e-12).unwrap();
            let translation = pinv.fixed_rows::<2>(0).into_owned();
            let gain = translation.svd(false, false).singular_values.max();
            t.compliance = t.compliance.max(gain);
        }
    }
    t
}

/// The default quantisation (20-bit encoders, whole per mille of 127 N m) and a one-cycle
/// transport delay: the proposed timing still tracks within the bound derived in
/// runtime/README.md ("Tracking with quantisation and delay"): the ideal loop's peak plus
/// the joint deflection that the PD stiffness kp allows under each error, mapped to the
/// plate by the largest 1/sigma_min(Jm) (and sqrt(4) = 2 from four joints):
/// half a count, half a per mille of the rated torque, and the torque's largest change
/// in one cycle (what a one-cycle delay misapplies).
#[test]
fn quantised_delayed_sim_tracks_within_the_derived_bound() {
    let ideal = tracking(
        "[sim]\ndelay_cycles = 0\nencoder_quantisation = false\ntorque_quantisation = false",
    );
    let real = tracking("");
    let c = config("");
    let model = setup::model(&c).unwrap();
    let kp = setup::controller_config(&c, &model).unwrap().kp[0];
    let half_count = core::f64::consts::PI / 1048576.0;
    let half_per_mille = 0.5e-3 * 127.0;
    let deflection = half_count + (half_per_mille + real.torque_step) / kp;
    let bound = ideal.peak + real.compliance * 2.0 * deflection;
    println!(
        "ideal peak {:.3e} m; quantised + delayed peak {:.3e} m; bound {bound:.3e} m \
         (kp {kp:.1} N m/rad, torque step {:.3} N m, gain {:.4} m/rad)",
        ideal.peak, real.peak, real.torque_step, real.compliance
    );
    assert!(
        real.peak < bound,
        "peak {:.3e} m above the bound {bound:.3e} m",
        real.peak
    );
    // The delay and quantisation are really there: the run is not the ideal one.
    assert!(real.peak > ideal.peak);
}
