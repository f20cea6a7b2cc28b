//! Programs: a sequence of segments (rest, point-to-point move, shape) built once from a
//! [`ProgramSpec`] and a [`Timing`], then sampled at any time without allocation.
//!
//! Building checks that consecutive segments meet in position (a gap is an error) and
//! records every join with its velocity and acceleration change ([`Join`]): the classical
//! timing has jumps by design, and they are reported, not hidden.

use core::fmt;

use dualv_model::{Data, Joints, Model, Pose};

use crate::error::ProgramError;
use crate::point_to_point::{PointToPoint, TaskState};
use crate::shape::{Shape, LAMBDA_SPAN};
use crate::spec::{ProgramSpec, SegmentSpec};
use crate::time_law::{TimeLaw, Timing};
use crate::tolerances::{JOIN_JUMP, JOIN_POSITION};

/// What a segment does.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// Hold `pose` [m, m, rad].
    Rest {
        /// The pose held.
        pose: Pose,
    },
    /// Rest-to-rest quintic move.
    Move(PointToPoint),
    /// A closed shape run once with a time law.
    Shape {
        /// X(lambda).
        shape: Shape,
        /// lambda(t).
        law: TimeLaw,
    },
}

/// One segment of a built program.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    /// Name in reports.
    pub label: String,
    /// Program time at which it starts [s].
    pub start_time: f64,
    /// Its duration [s].
    pub duration: f64,
    /// What it does.
    pub motion: Motion,
}

impl Segment {
    /// `rest`, `move` or `shape`.
    pub fn kind(&self) -> &'static str {
        match self.motion {
            Motion::Rest { .. } => "rest",
            Motion::Move(_) => "move",
            Motion::Shape { .. } => "shape",
        }
    }

    /// Program time at which it ends [s].
    pub fn end_time(&self) -> f64 {
        self.start_time + self.duration
    }

    /// The task-space state and the path parameter (see [`Sample::lambda`]) at local time
    /// `t` [s] from the segment start, clamped to [0, duration].
    #[inline]
    pub fn state(&self, t: f64) -> (TaskState, f64) {
        match &self.motion {
            Motion::Rest { pose } => (TaskState::at_rest(*pose), 0.0),
            Motion::Move(ptp) => (ptp.eval(t), ptp.progress(t)),
            Motion::Shape { shape, law } => {
                let l = law.eval(t);
                let p = shape.eval(l.lambda);
                // Chain rule, eq. (13)-(14), and one more derivative for the jerk.
                let (r, a, j) = (l.rate, l.accel, l.jerk);
                (
                    TaskState {
                        pose: p.pose,
                        velocity: p.d1 * r,
                        acceleration: p.d2 * (r * r) + p.d1 * a,
                        jerk: p.d3 * (r * r * r) + p.d2 * (3.0 * r * a) + p.d1 * j,
                    },
                    l.lambda,
                )
            }
        }
    }

    /// Program times inside the segment where its time law changes piece (blend ends).
    pub fn breakpoints(&self) -> Option<[f64; 2]> {
        match &self.motion {
            Motion::Shape { law, .. } => law
                .breakpoints()
                .map(|[a, b]| [self.start_time + a, self.start_time + b]),
            _ => None,
        }
    }
}

/// The desired task-space motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Program time of the sample, after clamping to [0, duration] [s].
    pub time: f64,
    /// Index of the segment that owns the instant (at a join: the later segment).
    pub segment: usize,
    /// Path parameter: lambda in [0, 2 pi] [rad] on a shape, the quintic's normalised
    /// progress s in [0, 1] on a move, 0 on a rest.
    pub lambda: f64,
    /// X_d [m, m, rad].
    pub pose: Pose,
    /// Xdot_d [m/s, m/s, rad/s].
    pub velocity: Pose,
    /// Xddot_d [m/s^2, m/s^2, rad/s^2].
    pub acceleration: Pose,
    /// Task jerk X'''_d [m/s^3, m/s^3, rad/s^3] (one-sided where it jumps).
    pub jerk: Pose,
}

/// The desired joint-space motion at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSample {
    /// q_d = IK(X_d) [rad].
    pub q: Joints,
    /// qdot_d = Jm Xdot_d [rad/s].
    pub qdot: Joints,
    /// qddot_d = Jm Xddot_d + Jmdot Xdot_d [rad/s^2].
    pub qddot: Joints,
}

impl Sample {
    /// q_d, qdot_d, qddot_d through the model, using `data` as workspace (updated at X_d,
    /// Xdot_d). Fails if the pose is out of reach or singular. Does not allocate.
    #[inline]
    pub fn joint_space(
        &self,
        model: &Model,
        data: &mut Data,
    ) -> Result<JointSample, dualv_model::Error> {
        data.update(model, &self.pose, &self.velocity)?;
        Ok(JointSample {
            q: data.q,
            qdot: data.qdot,
            qddot: data.joint_acceleration(&self.acceleration),
        })
    }
}

/// A join between segment `segment - 1` and segment `segment`, with the change of the
/// motion across it (after minus before).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Join {
    /// Index of the later segment (>= 1).
    pub segment: usize,
    /// Program time of the join [s].
    pub time: f64,
    /// Position change [m, m, rad], at most [`JOIN_POSITION`] in each coordinate.
    pub position_gap: Pose,
    /// Velocity change [m/s, m/s, rad/s].
    pub velocity_jump: Pose,
    /// Acceleration change [m/s^2, m/s^2, rad/s^2].
    pub acceleration_jump: Pose,
}

impl Join {
    /// Whether the velocity jumps by more than [`JOIN_JUMP`] in some coordinate.
    pub fn velocity_jumps(&self) -> bool {
        self.velocity_jump.amax() > JOIN_JUMP
    }

    /// Whether the acceleration jumps by more than [`JOIN_JUMP`] in some coordinate.
    pub fn acceleration_jumps(&self) -> bool {
        self.acceleration_jump.amax() > JOIN_JUMP
    }

    /// Whether the join is not C2.
    pub fn has_jump(&self) -> bool {
        self.velocity_jumps() || self.acceleration_jumps()
    }
}

impl fmt::Display for Join {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.velocity_jump;
        let a = self.acceleration_jump;
        write!(
            f,
            "join segment[{}] -> segment[{}] at t = {:.4} s: velocity jump {:.4} m/s \
             (x {:.4}, y {:.4}, theta {:.4} rad/s), acceleration jump {:.4} m/s^2 \
             (x {:.4}, y {:.4}, theta {:.4} rad/s^2)",
            self.segment - 1,
            self.segment,
            self.time,
            libm::hypot(v.x, v.y),
            v.x,
            v.y,
            v.z,
            libm::hypot(a.x, a.y),
            a.x,
            a.y,
            a.z
        )
    }
}

/// A built, validated program. Build it once (allocation happens here), then
/// [`Program::sample`] it at any time: sampling does not allocate and finds the segment
/// by binary search over the start times.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    name: String,
    spec: ProgramSpec,
    timing: Timing,
    segments: Vec<Segment>,
    /// Start time of each segment, for the binary search.
    starts: Vec<f64>,
    duration: f64,
    joins: Vec<Join>,
}

impl Program {
    /// Builds a program from its description and the timing of its shapes.
    pub fn build(spec: &ProgramSpec, timing: Timing) -> Result<Self, ProgramError> {
        if spec.segments.is_empty() {
            return Err(ProgramError::Empty);
        }
        if !spec.start.iter().all(|v| v.is_finite()) {
            return Err(ProgramError::NonFiniteStart { start: spec.start });
        }
        // Durations and shapes first: a move without `to` needs the next shape's start.
        let shapes = build_shapes(spec)?;
        let (segments, starts, duration) = build_segments(spec, shapes, timing)?;
        let joins = check_joins(&segments)?;
        Ok(Program {
            name: spec.name.clone().unwrap_or_else(|| "program".to_string()),
            spec: spec.clone(),
            timing,
            segments,
            starts,
            duration,
            joins,
        })
    }

    /// The reference experiment of GEOMETRY.md (`programs/reference.toml`) with `timing`:
    /// [`Timing::Classical`] or [`Timing::PROPOSED`] for the paper's two runs.
    pub fn reference(timing: Timing) -> Result<Self, ProgramError> {
        Self::build(&ProgramSpec::reference(), timing)
    }

    /// The same program with another timing.
    pub fn retimed(&self, timing: Timing) -> Result<Self, ProgramError> {
        Self::build(&self.spec, timing)
    }

    /// Its name (the file's `name`, or `program`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The description it was built from.
    pub fn spec(&self) -> &ProgramSpec {
        &self.spec
    }

    /// The timing of its shapes.
    pub fn timing(&self) -> Timing {
        self.timing
    }

    /// Total duration [s].
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Every join, in order, with its velocity and acceleration changes.
    pub fn joins(&self) -> &[Join] {
        &self.joins
    }

    /// The joins where velocity or acceleration jump (the program is not C2 there).
    pub fn jumps(&self) -> impl Iterator<Item = &Join> {
        self.joins.iter().filter(|j| j.has_jump())
    }

    /// The pose at t = 0 [m, m, rad].
    pub fn start_pose(&self) -> Pose {
        self.sample(0.0).pose
    }

    /// The pose at the end [m, m, rad].
    pub fn end_pose(&self) -> Pose {
        self.sample(self.duration).pose
    }

    /// `t` clamped to [0, duration]; NaN maps to 0.
    #[inline]
    fn clamp_time(&self, t: f64) -> f64 {
        if t.is_nan() {
            0.0
        } else {
            t.clamp(0.0, self.duration)
        }
    }

    /// Index of the segment that owns time `t` [s] (clamped to [0, duration], NaN as 0);
    /// at a join, the later segment.
    #[inline]
    pub fn segment_index(&self, t: f64) -> usize {
        let t = self.clamp_time(t);
        self.starts.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// The path parameter at time `t` (see [`Sample::lambda`]).
    #[inline]
    pub fn lambda(&self, t: f64) -> f64 {
        self.sample(t).lambda
    }

    /// The desired task-space motion at program time `t` [s]. Times before 0 or after the
    /// end are clamped (the robot holds the first or last state), NaN is read as 0. Does
    /// not allocate.
    #[inline]
    pub fn sample(&self, t: f64) -> Sample {
        let t = self.clamp_time(t);
        let i = self.segment_index(t);
        let segment = &self.segments[i];
        let (state, lambda) = segment.state(t - segment.start_time);
        Sample {
            time: t,
            segment: i,
            lambda,
            pose: state.pose,
            velocity: state.velocity,
            acceleration: state.acceleration,
            jerk: state.jerk,
        }
    }

    /// The task sample at `t` and its joint-space counterpart through the model, with
    /// `data` as workspace. Does not allocate.
    #[inline]
    pub fn sample_joints(
        &self,
        t: f64,
        model: &Model,
        data: &mut Data,
    ) -> Result<(Sample, JointSample), dualv_model::Error> {
        let s = self.sample(t);
        let j = s.joint_space(model, data)?;
        Ok((s, j))
    }
}

impl fmt::Display for Program {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "program \"{}\", timing {}, {} segments, {:.3} s",
            self.name,
            self.timing,
            self.segments.len(),
            self.duration
        )?;
        for (i, s) in self.segments.iter().enumerate() {
            writeln!(
                f,
                "  {:<12} {:<5} {:<18} t = {:7.3} .. {:7.3} s",
                format!("segment[{i}]"),
                s.kind(),
                format!("\"{}\"", s.label),
                s.start_time,
                s.end_time()
            )?;
        }
        for j in self.jumps() {
            writeln!(f, "  {j}")?;
        }
        Ok(())
    }
}

fn segment_label(spec: &ProgramSpec, i: usize) -> String {
    spec.segments[i].label().to_string()
}

/// Each segment's duration checked, and its shape built (None for rests and moves).
fn build_shapes(spec: &ProgramSpec) -> Result<Vec<Option<Shape>>, ProgramError> {
    let mut shapes = Vec::with_capacity(spec.segments.len());
    for (i, s) in spec.segments.iter().enumerate() {
        let d = s.duration();
        if !(d.is_finite() && d > 0.0) {
            return Err(ProgramError::Duration {
                segment: i,
                label: segment_label(spec, i),
                value: d,
            });
        }
        shapes.push(match s {
            SegmentSpec::Shape { shape, .. } => {
                Some(shape.build().map_err(|source| ProgramError::Shape {
                    segment: i,
                    label: segment_label(spec, i),
                    source,
                })?)
            }
            _ => None,
        });
    }
    Ok(shapes)
}

/// Where the move of segment `i` goes: its `to`, else the start of the shape after it.
fn move_target(
    spec: &ProgramSpec,
    shapes: &[Option<Shape>],
    i: usize,
    to: &Option<[f64; 3]>,
) -> Result<Pose, ProgramError> {
    match to {
        Some(to) if to.iter().all(|v| v.is_finite()) => Ok(Pose::new(to[0], to[1], to[2])),
        Some(to) => Err(ProgramError::NonFiniteTarget {
            segment: i,
            label: segment_label(spec, i),
            to: *to,
        }),
        None => match shapes.get(i + 1) {
            Some(Some(next)) => Ok(next.start()),
            _ => Err(ProgramError::NoMoveTarget {
                segment: i,
                label: segment_label(spec, i),
            }),
        },
    }
}

/// The segments laid end to end from the start pose: each with its start time; and the
/// program's duration.
fn build_segments(
    spec: &ProgramSpec,
    mut shapes: Vec<Option<Shape>>,
    timing: Timing,
) -> Result<(Vec<Segment>, Vec<f64>, f64), ProgramError> {
    let mut segments = Vec::with_capacity(spec.segments.len());
    let mut starts = Vec::with_capacity(spec.segments.len());
    let mut cursor = Pose::new(spec.start[0], spec.start[1], spec.start[2]);
    let mut time = 0.0;
    for (i, s) in spec.segments.iter().enumerate() {
        let duration = s.duration();
        let motion = match s {
            SegmentSpec::Rest { .. } => Motion::Rest { pose: cursor },
            SegmentSpec::Move { to, .. } => Motion::Move(PointToPoint {
                from: cursor,
                to: move_target(spec, &shapes, i, to)?,
                duration,
            }),
            SegmentSpec::Shape { .. } => {
                let shape = shapes[i].take().ok_or(ProgramError::Empty)?;
                let law =
                    timing
                        .law(duration, LAMBDA_SPAN)
                        .map_err(|source| ProgramError::Timing {
                            segment: i,
                            label: segment_label(spec, i),
                            source,
                        })?;
                Motion::Shape { shape, law }
            }
        };
        let segment = Segment {
            label: segment_label(spec, i),
            start_time: time,
            duration,
            motion,
        };
        cursor = segment.state(duration).0.pose;
        starts.push(time);
        segments.push(segment);
        time += duration;
    }
    Ok((segments, starts, time))
}

/// The joins between consecutive segments; a position gap above [`JOIN_POSITION`] is an
/// error naming the segment after it.
fn check_joins(segments: &[Segment]) -> Result<Vec<Join>, ProgramError> {
    let mut joins = Vec::with_capacity(segments.len().saturating_sub(1));
    for i in 1..segments.len() {
        let before = segments[i - 1].state(segments[i - 1].duration).0;
        let after = segments[i].state(0.0).0;
        let gap = after.pose - before.pose;
        if gap.amax().is_nan() || gap.amax() > JOIN_POSITION {
            return Err(ProgramError::Gap {
                segment: i,
                label: segments[i].label.clone(),
                time: segments[i].start_time,
                end_of_previous: before.pose,
                start: after.pose,
                distance: gap.amax(),
            });
        }
        joins.push(Join {
            segment: i,
            time: segments[i].start_time,
            position_gap: gap,
            velocity_jump: after.velocity - before.velocity,
            acceleration_jump: after.acceleration - before.acceleration,
        });
    }
    Ok(joins)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn join(velocity: f64, acceleration: f64) -> Join {
        Join {
            segment: 1,
            time: 0.0,
            position_gap: Pose::zeros(),
            velocity_jump: Pose::new(0.0, -velocity, 0.0),
            acceleration_jump: Pose::new(0.0, 0.0, -acceleration),
        }
    }

    /// A jump is a change of more than JOIN_JUMP, in any coordinate and either sign: a
    /// change of exactly JOIN_JUMP (the tolerance published in the README) is still C2.
    #[test]
    fn issue_15_a_join_jumps_only_beyond_the_tolerance() {
        let above = JOIN_JUMP * (1.0 + f64::EPSILON);
        assert!(!join(JOIN_JUMP, JOIN_JUMP).has_jump());
        assert!(join(above, 0.0).velocity_jumps() && !join(above, 0.0).acceleration_jumps());
        assert!(join(0.0, above).acceleration_jumps() && !join(0.0, above).velocity_jumps());
        assert!(join(above, 0.0).has_jump() && join(0.0, above).has_jump());
    }
}
