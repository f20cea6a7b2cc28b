//! The controller drives the exact-dynamics model through the reference experiment
//! (issue 4), with no FMI involved: plant integrated by RK4 at 100 us, one step per tick.

use dualv_control::{ControllerConfig, Feedforward};
use dualv_model::Model;
use dualv_trajectory::{Program, Timing};
use dualv_verification::{simulate, summarize, RunOptions, Summary};

fn run(timing: Timing, plant: Model, configure: impl Fn(&mut ControllerConfig)) -> Summary {
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model).unwrap();
    configure(&mut config);
    let program = Program::reference(timing).unwrap();
    let records = simulate(program.clone(), model, config, &RunOptions::new(plant)).unwrap();
    summarize(&program, &records)
}

/// Tracking bounds of the proposed timing with the paper's feedforward (tau_3 included).
///
/// With a feedforward that matches the plant, what is left is the sampling of the loop: the
/// torque is held for 100 us while the reference moves on, and the velocity filter lags by
/// ~0.56 ms. Measured: 0.36 um RMS, 1.8 um peak (see the README). The bounds leave ~8x room
/// for arithmetic changes, yet fail for a feedforward that misses tau_3 (14 um RMS, 65 um
/// peak) or for PD alone (265 um RMS, 1.4 mm peak), and are three orders below the
/// classical timing's 1.5 mm peak.
const RMS_BOUND: f64 = 3e-6;
const PEAK_BOUND: f64 = 15e-6;

#[test]
fn proposed_timing_tracks_the_reference_experiment_closely() {
    let s = run(Timing::PROPOSED, Model::dual_v(), |_| {});
    assert!(s.rms_error < RMS_BOUND, "RMS error {:.3e} m", s.rms_error);
    assert!(
        s.peak_error < PEAK_BOUND,
        "peak error {:.3e} m",
        s.peak_error
    );
    assert!(s.peak_torque < 127.0);
}

#[test]
fn tau3_and_feedforward_matter_for_tracking() {
    let no_tau3 = run(Timing::PROPOSED, Model::dual_v(), |c| {
        c.feedforward = Feedforward::PaperNoTau3
    });
    let pd_only = run(Timing::PROPOSED, Model::dual_v(), |c| {
        c.feedforward = Feedforward::None
    });
    assert!(
        no_tau3.peak_error > PEAK_BOUND,
        "{:.3e}",
        no_tau3.peak_error
    );
    assert!(
        pd_only.peak_error > 10.0 * no_tau3.peak_error,
        "{:.3e}",
        pd_only.peak_error
    );
}

/// The classical timing jumps in velocity (circle, ellipse) or acceleration (tear,
/// deltoid) at each shape start; the proposed one does not. The torque peak within 20 ms of
/// each start must be at least 10x higher with the classical timing (measured: 20x at the
/// circle and ellipse, 36x at the tear and deltoid).
#[test]
fn classical_timing_needs_much_higher_torque_at_shape_starts() {
    let classical = run(Timing::Classical, Model::dual_v(), |_| {});
    let proposed = run(Timing::PROPOSED, Model::dual_v(), |_| {});
    assert_eq!(classical.start_torque_peaks.len(), 4);
    for ((name, t, c), (_, _, p)) in classical
        .start_torque_peaks
        .iter()
        .zip(&proposed.start_torque_peaks)
    {
        assert!(
            c / p >= 10.0,
            "{name} at t = {t} s: classical {c:.2} N m vs proposed {p:.2} N m"
        );
    }
    assert!(classical.peak_error > 100.0 * proposed.peak_error);
}

/// With projection on, the torque sent has no internal component (measured against the
/// plant's own Jm, by an independent null-space computation); with it off, it has.
#[test]
fn projection_removes_internal_torque() {
    let on = run(Timing::PROPOSED, Model::dual_v(), |_| {});
    let off = run(Timing::PROPOSED, Model::dual_v(), |c| c.projection = false);
    assert!(
        on.peak_internal_sent < 1e-9,
        "{:.3e} N m",
        on.peak_internal_sent
    );
    assert!(
        on.peak_internal_before > 0.1,
        "{:.3e} N m",
        on.peak_internal_before
    );
    assert!(
        off.peak_internal_sent > 0.1,
        "{:.3e} N m",
        off.peak_internal_sent
    );
    assert!(
        (off.peak_internal_sent - off.peak_internal_before).abs() < 1e-6 * off.peak_internal_before
    );
}

/// A plant with friction and rotor inertia the controller does not know about: the PD
/// absorbs the mismatch, without a fault, and tracking degrades gracefully.
#[test]
fn unmodelled_friction_and_rotor_inertia_are_absorbed_by_the_pd() {
    let mut plant = Model::dual_v();
    plant.drive.viscous_friction = 0.2;
    plant.drive.coulomb_friction = 0.5;
    plant.drive.rotor_inertia = 0.001;
    let s = run(Timing::PROPOSED, plant, |_| {});
    assert!(s.peak_error < 1e-3, "peak error {:.3e} m", s.peak_error);
    assert!(
        s.peak_error > PEAK_BOUND,
        "the mismatch should be visible: {:.3e} m",
        s.peak_error
    );
}
