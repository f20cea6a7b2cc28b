//! Feasibility: before anything moves, the whole program is sampled against the model.
//! At every sample (a fixed step, plus every segment's first and last instant) the pose
//! must be reachable, the transmissions and the smallest singular value of the homogenised
//! Jm above their thresholds, the joint speeds and the minimum-norm torques
//! ([`dualv_model::dynamics::inverse_dynamics`]) within the limits. A per-segment summary
//! (peaks and worst margins) is produced either way.

use core::fmt;

use dualv_model::{dynamics, singularity_margins, Data, Model, Pose, NUM_CHAINS};

use crate::program::{Motion, Program, Segment};

/// Thresholds of the feasibility check.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest |tau_i| [N m]. Default: the model's `drive.torque_limit` (127 N m).
    pub torque: f64,
    /// Largest |qdot_i| [rad/s]. Default 20 rad/s (~190 rpm), an assumed rating of the
    /// direct drives (the paper gives none); the reference peaks below 4 rad/s.
    pub joint_speed: f64,
    /// Smallest |sin(phi_i - q_i)| of every chain. Default 0.2 (crank and coupler at least
    /// ~11.5 degrees from aligned); the reference stays above 0.75.
    pub min_transmission: f64,
    /// Smallest singular value of Jm diag(1, 1, 1/l) [rad/m]. Default 1.0; about 5 at home.
    pub min_singular_value: f64,
    /// Sampling step [s]. Default 1e-4 s, the control period.
    pub step: f64,
}

impl Limits {
    /// The defaults for a model (its torque limit).
    pub fn for_model(model: &Model) -> Self {
        Limits {
            torque: model.drive.torque_limit,
            joint_speed: 20.0,
            min_transmission: 0.2,
            min_singular_value: 1.0,
            step: 1e-4,
        }
    }
}

/// Which limit a sample violates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Limit {
    /// The model refuses the pose (out of reach, singular); the model's error says which
    /// chain.
    Model(dualv_model::Error),
    /// A chain's transmission is below the threshold.
    Transmission {
        /// Chain index (0-based, printed 1-based).
        chain: usize,
        /// |sin(phi_i - q_i)|.
        value: f64,
        /// The threshold.
        min: f64,
    },
    /// The homogenised Jm is too close to singular.
    SingularValue {
        /// Its smallest singular value [rad/m].
        value: f64,
        /// The threshold [rad/m].
        min: f64,
    },
    /// A joint is too fast.
    JointSpeed {
        /// Joint index (0-based, printed 1-based).
        joint: usize,
        /// qdot_i [rad/s].
        value: f64,
        /// The limit [rad/s].
        max: f64,
    },
    /// A motor would need more torque than it has.
    Torque {
        /// Joint index (0-based, printed 1-based).
        joint: usize,
        /// tau_i [N m].
        value: f64,
        /// The limit [N m].
        max: f64,
    },
    /// A limit parameter itself is invalid (not finite, or not > 0 for the step).
    InvalidLimits,
}

impl fmt::Display for Limit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Limit::Model(e) => write!(f, "{e}"),
            Limit::Transmission { chain, value, min } => {
                write!(f, "chain {} transmission {value:.4} below {min}", chain + 1)
            }
            Limit::SingularValue { value, min } => write!(
                f,
                "smallest singular value of the homogenised Jm {value:.4} rad/m below {min} rad/m"
            ),
            Limit::JointSpeed { joint, value, max } => write!(
                f,
                "joint {} speed {value:.4} rad/s beyond {max} rad/s",
                joint + 1
            ),
            Limit::Torque { joint, value, max } => write!(
                f,
                "joint {} minimum-norm torque {value:.3} N m beyond {max} N m",
                joint + 1
            ),
            Limit::InvalidLimits => {
                write!(f, "the feasibility limits must be finite, and the step > 0")
            }
        }
    }
}

/// A sample that breaks a limit: where and which.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// Segment index.
    pub segment: usize,
    /// Its label.
    pub label: String,
    /// Program time [s].
    pub time: f64,
    /// Desired pose there [m, m, rad].
    pub pose: Pose,
    /// The limit broken.
    pub limit: Limit,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "segment[{}] \"{}\" at t = {:.4} s, pose (x {:.5} m, y {:.5} m, theta {:.5} rad): {}",
            self.segment, self.label, self.time, self.pose.x, self.pose.y, self.pose.z, self.limit
        )
    }
}

impl std::error::Error for Violation {}

/// Peaks and worst margins of one segment over its samples.
#[derive(Clone, Debug, PartialEq)]
pub struct SegmentSummary {
    /// Segment index.
    pub segment: usize,
    /// Its label.
    pub label: String,
    /// `rest`, `move` or `shape`.
    pub kind: &'static str,
    /// Start time [s].
    pub start: f64,
    /// Duration [s].
    pub duration: f64,
    /// Peak plate speed |(xdot, ydot)| [m/s].
    pub peak_speed: f64,
    /// Peak plate acceleration |(xddot, yddot)| [m/s^2].
    pub peak_acceleration: f64,
    /// Peak |qdot_i| [rad/s].
    pub peak_joint_speed: f64,
    /// Peak |qddot_i| [rad/s^2].
    pub peak_joint_acceleration: f64,
    /// Peak |tau_i| of the minimum-norm torque [N m].
    pub peak_torque: f64,
    /// Time of the peak torque [s].
    pub peak_torque_time: f64,
    /// Smallest transmission of the four chains.
    pub worst_transmission: f64,
    /// Smallest singular value of the homogenised Jm [rad/m].
    pub worst_singular_value: f64,
    /// Instants covered: the start, every `Limits::step` after it and the end. A segment
    /// whose state is constant by definition (a rest, a move to where it starts) is
    /// evaluated once for all of them, so this is the number of instants vouched for, not
    /// the number of model evaluations.
    pub samples: usize,
}

/// The result of sampling a whole program: one summary per segment, and every violation
/// (the first of each kind of limit in each segment).
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// The limits used.
    pub limits: Limits,
    /// Per segment, in order.
    pub summaries: Vec<SegmentSummary>,
    /// Violations in time order within each segment; empty when feasible.
    pub violations: Vec<Violation>,
}

impl Report {
    /// Whether no limit is broken.
    pub fn is_feasible(&self) -> bool {
        self.violations.is_empty()
    }

    /// The report if feasible, else the first violation.
    pub fn into_result(self) -> Result<Report, Violation> {
        match self.violations.first() {
            Some(v) => Err(v.clone()),
            None => Ok(self),
        }
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:>3} {:<18} {:<5} {:>7} {:>7} {:>8} {:>9} {:>8} {:>9} {:>8} {:>7} {:>7}",
            "seg",
            "label",
            "kind",
            "t0 [s]",
            "T [s]",
            "v [m/s]",
            "a [m/s2]",
            "qd [r/s]",
            "qdd[r/s2]",
            "tau[Nm]",
            "transm",
            "sv[r/m]"
        )?;
        for s in &self.summaries {
            writeln!(
                f,
                "{:>3} {:<18} {:<5} {:>7.3} {:>7.3} {:>8.4} {:>9.3} {:>8.3} {:>9.2} {:>8.3} {:>7.4} {:>7.3}",
                s.segment,
                s.label,
                s.kind,
                s.start,
                s.duration,
                s.peak_speed,
                s.peak_acceleration,
                s.peak_joint_speed,
                s.peak_joint_acceleration,
                s.peak_torque,
                s.worst_transmission,
                s.worst_singular_value
            )?;
        }
        if self.violations.is_empty() {
            writeln!(f, "feasible within the limits")
        } else {
            for v in &self.violations {
                writeln!(f, "INFEASIBLE: {v}")?;
            }
            Ok(())
        }
    }
}

/// Samples `program` against `model` and reports every segment; never stops early.
///
/// The instants covered in a segment are its start, every multiple of `limits.step` after
/// it and its end (the controller's ticks, and both ends exactly). Shortcuts that do not
/// change the report (beyond rounding in the plate speed and acceleration peaks): a
/// segment whose state cannot change (a rest, a move to where it starts) is evaluated once
/// for all of its instants, and the joint angles, which no limit reads, are not computed.
/// `tests/feasibility_shortcuts.rs` compares this with a plain evaluation of every instant.
pub fn assess(program: &Program, model: &Model, limits: &Limits) -> Report {
    let mut report = Report {
        limits: *limits,
        summaries: Vec::with_capacity(program.segments().len()),
        violations: Vec::new(),
    };
    let finite = [
        limits.torque,
        limits.joint_speed,
        limits.min_transmission,
        limits.min_singular_value,
        limits.step,
    ]
    .iter()
    .all(|v| v.is_finite());
    if !finite || limits.step <= 0.0 {
        let s = program.sample(0.0);
        report.violations.push(Violation {
            segment: 0,
            label: program.segments()[0].label.clone(),
            time: 0.0,
            pose: s.pose,
            limit: Limit::InvalidLimits,
        });
        return report;
    }
    let mut data = Data::new();
    for (i, seg) in program.segments().iter().enumerate() {
        let mut check = SegmentCheck {
            segment: i,
            seg,
            summary: SegmentSummary {
                segment: i,
                label: seg.label.clone(),
                kind: seg.kind(),
                start: seg.start_time,
                duration: seg.duration,
                peak_speed: 0.0,
                peak_acceleration: 0.0,
                peak_joint_speed: 0.0,
                peak_joint_acceleration: 0.0,
                peak_torque: 0.0,
                peak_torque_time: seg.start_time,
                worst_transmission: f64::INFINITY,
                worst_singular_value: f64::INFINITY,
                samples: 0,
            },
            seen: [false; 6],
        };
        let steps = (seg.duration / limits.step).ceil().max(1.0) as usize;
        if state_is_constant(seg) {
            // Every instant has the same state, and an evaluation depends on the state
            // alone, so all would give the same values: the peaks and worst margins are
            // those of the first, the peak torque (a strict maximum) is first reached there,
            // and so is every violation (the first in time). One evaluation at the start
            // stands for all steps + 1 instants.
            check.check_instant(model, limits, &mut data, 0.0, &mut report);
            check.summary.samples = steps + 1;
        } else {
            for k in 0..=steps {
                let local = (k as f64 * limits.step).min(seg.duration);
                check.check_instant(model, limits, &mut data, local, &mut report);
                check.summary.samples += 1;
            }
        }
        report.summaries.push(check.summary);
    }
    report
}

/// Whether a segment's task state (pose, velocity, acceleration) is the same at every
/// instant, whatever the timing, decided from its definition rather than from samples:
/// a rest returns `TaskState::at_rest(pose)` for any time, and a move whose ends are equal
/// has X_1 - X_0 = 0 exactly, so its pose is X_0 + 0 s = X_0 and its velocity and
/// acceleration 0 * s' = 0 at every instant (its end returns `at_rest(to)`, the same
/// pose). Shapes are never taken as constant.
fn state_is_constant(seg: &Segment) -> bool {
    match &seg.motion {
        Motion::Rest { .. } => true,
        Motion::Move(ptp) => ptp.from == ptp.to,
        Motion::Shape { .. } => false,
    }
}

/// The running check of one segment: its summary and which kinds of limit it has already
/// reported (one violation per kind per segment: the first in time).
struct SegmentCheck<'a> {
    segment: usize,
    seg: &'a Segment,
    summary: SegmentSummary,
    seen: [bool; 6],
}

/// Where an instant is: what a violation found there records.
struct Instant {
    /// Program time [s].
    time: f64,
    /// Desired pose [m, m, rad].
    pose: Pose,
}

impl SegmentCheck<'_> {
    /// Checks the instant `local` [s] from the segment start and folds it into the summary
    /// (without counting it: the caller knows how many instants it stands for).
    fn check_instant(
        &mut self,
        model: &Model,
        limits: &Limits,
        data: &mut Data,
        local: f64,
        report: &mut Report,
    ) {
        let (state, _) = self.seg.state(local);
        let at = Instant {
            time: self.seg.start_time + local,
            pose: state.pose,
        };
        let summary = &mut self.summary;
        summary.peak_speed = summary
            .peak_speed
            .max(planar_norm(state.velocity.x, state.velocity.y));
        summary.peak_acceleration = summary
            .peak_acceleration
            .max(planar_norm(state.acceleration.x, state.acceleration.y));
        // Without the joint angles (four atan2, a tenth of the check): `update_motion` is
        // `update` with q left stale, and nothing here reads q. The margins read the
        // transmissions and Jm, the joint acceleration Jm and Jmdot Xdot, the inverse
        // dynamics the crank and coupler directions, rates, velocity products and Jm.
        if let Err(e) = data.update_motion(model, &state.pose, &state.velocity) {
            self.flag(0, Limit::Model(e), &at, report);
            return;
        }
        self.check_margins(model, limits, data, &at, report);
        self.check_joint_motion(limits, data, &state.acceleration, &at, report);
        self.check_torques(model, limits, data, &state.acceleration, &at, report);
    }

    /// Records `limit` broken at `at`, unless this segment already recorded a violation of
    /// the same `kind` (one per kind per segment: the first in time).
    fn flag(&mut self, kind: usize, limit: Limit, at: &Instant, report: &mut Report) {
        if !self.seen[kind] {
            self.seen[kind] = true;
            report.violations.push(Violation {
                segment: self.segment,
                label: self.seg.label.clone(),
                time: at.time,
                pose: at.pose,
                limit,
            });
        }
    }

    /// The transmission angles and the smallest singular value of Jm (kinds 1 and 2).
    fn check_margins(
        &mut self,
        model: &Model,
        limits: &Limits,
        data: &Data,
        at: &Instant,
        report: &mut Report,
    ) {
        let margins = singularity_margins(model, data);
        for c in 0..NUM_CHAINS {
            let t = margins.transmission[c];
            self.summary.worst_transmission = self.summary.worst_transmission.min(t);
            if !at_least(t, limits.min_transmission) {
                let limit = Limit::Transmission {
                    chain: c,
                    value: t,
                    min: limits.min_transmission,
                };
                self.flag(1, limit, at, report);
            }
        }
        let sv = margins.min_singular_value;
        self.summary.worst_singular_value = self.summary.worst_singular_value.min(sv);
        if !at_least(sv, limits.min_singular_value) {
            let limit = Limit::SingularValue {
                value: sv,
                min: limits.min_singular_value,
            };
            self.flag(2, limit, at, report);
        }
    }

    /// The joint speeds (kind 3), and the peaks of the joint speeds and accelerations for
    /// the plate acceleration `xddot` [m/s^2, m/s^2, rad/s^2].
    fn check_joint_motion(
        &mut self,
        limits: &Limits,
        data: &Data,
        xddot: &Pose,
        at: &Instant,
        report: &mut Report,
    ) {
        let qddot = data.joint_acceleration(xddot);
        for j in 0..NUM_CHAINS {
            let w = data.qdot[j];
            let summary = &mut self.summary;
            summary.peak_joint_speed = summary.peak_joint_speed.max(w.abs());
            summary.peak_joint_acceleration = summary.peak_joint_acceleration.max(qddot[j].abs());
            if !at_most(w.abs(), limits.joint_speed) {
                let limit = Limit::JointSpeed {
                    joint: j,
                    value: w,
                    max: limits.joint_speed,
                };
                self.flag(3, limit, at, report);
            }
        }
    }

    /// The inverse dynamics' torques for the plate acceleration `xddot` (kinds 4 and 5).
    fn check_torques(
        &mut self,
        model: &Model,
        limits: &Limits,
        data: &Data,
        xddot: &Pose,
        at: &Instant,
        report: &mut Report,
    ) {
        let tau = match dynamics::inverse_dynamics(model, data, xddot) {
            Ok(tau) => tau,
            Err(e) => return self.flag(4, Limit::Model(e), at, report),
        };
        for j in 0..NUM_CHAINS {
            if tau[j].abs() > self.summary.peak_torque {
                self.summary.peak_torque = tau[j].abs();
                self.summary.peak_torque_time = at.time;
            }
            if !at_most(tau[j].abs(), limits.torque) {
                let limit = Limit::Torque {
                    joint: j,
                    value: tau[j],
                    max: limits.torque,
                };
                self.flag(5, limit, at, report);
            }
        }
    }
}

/// Samples `program` against `model`: the report if every limit holds, else the first
/// violation (segment, time, pose, limit).
pub fn check(program: &Program, model: &Model, limits: &Limits) -> Result<Report, Violation> {
    assess(program, model, limits).into_result()
}

/// |(x, y)| as sqrt(x^2 + y^2), within an ulp or two of `hypot` and without its
/// overflow-avoiding scaling, which a plate speed or acceleration (< 1e150) never needs;
/// two `hypot` per instant were 3% of the check.
#[inline]
fn planar_norm(x: f64, y: f64) -> f64 {
    libm::sqrt(x * x + y * y)
}

/// `value <= max`, false for NaN (so that NaN counts as a violation).
fn at_most(value: f64, max: f64) -> bool {
    value <= max
}

/// `value >= min`, false for NaN.
fn at_least(value: f64, min: f64) -> bool {
    value >= min
}
