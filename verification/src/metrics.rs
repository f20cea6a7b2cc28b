//! Figures of merit of a closed-loop run: tracking errors, torque peaks at the shape starts,
//! internal torques.

use dualv_trajectory::Program;

use crate::closed_loop::Record;

/// Half-width of the window around a shape start in which the torque peak is taken [s].
pub const START_WINDOW: f64 = 0.02;

/// Summary of one run.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// RMS of the Cartesian position error |X_d - X|_xy over the run [m].
    pub rms_error: f64,
    /// Peak of the same [m].
    pub peak_error: f64,
    /// Peak |theta_d - theta| [rad].
    pub peak_rotation_error: f64,
    /// Per shape: its label, start time and the peak |tau_i| within START_WINDOW of the start.
    pub start_torque_peaks: Vec<(String, f64, f64)>,
    /// Peak |tau_i| over the run [N m].
    pub peak_torque: f64,
    /// Peak null-space torque before projection [N m].
    pub peak_internal_before: f64,
    /// Peak null-space torque sent, with the plant's true Jm [N m].
    pub peak_internal_sent: f64,
}

/// Summarises `records` of a run of `program`.
pub fn summarize(program: &Program, records: &[Record]) -> Summary {
    let mut sum_sq = 0.0;
    let mut peak_error: f64 = 0.0;
    let mut peak_rotation_error: f64 = 0.0;
    let mut peak_torque: f64 = 0.0;
    let mut peak_internal_before: f64 = 0.0;
    let mut peak_internal_sent: f64 = 0.0;
    for r in records {
        let e = (r.desired - r.actual).fixed_rows::<2>(0).norm();
        sum_sq += e * e;
        peak_error = peak_error.max(e);
        peak_rotation_error = peak_rotation_error.max((r.desired.z - r.actual.z).abs());
        peak_torque = peak_torque.max(r.torque.amax());
        peak_internal_before = peak_internal_before.max(r.internal_before);
        peak_internal_sent = peak_internal_sent.max(r.internal_sent);
    }
    let start_torque_peaks = program
        .segments()
        .iter()
        .filter(|s| s.kind() == "shape")
        .map(|s| {
            let peak = records
                .iter()
                .filter(|r| (r.time - s.start_time).abs() <= START_WINDOW)
                .map(|r| r.torque.amax())
                .fold(0.0, f64::max);
            (s.label.clone(), s.start_time, peak)
        })
        .collect();
    Summary {
        rms_error: (sum_sq / records.len().max(1) as f64).sqrt(),
        peak_error,
        peak_rotation_error,
        start_torque_peaks,
        peak_torque,
        peak_internal_before,
        peak_internal_sent,
    }
}
