//! Rest-to-rest point-to-point moves in task space: the 5th-order polynomial
//! X(t) = X_0 + (X_1 - X_0) s(t / T), s(u) = 10 u^3 - 15 u^4 + 6 u^5, the unique quintic
//! with zero velocity and acceleration at both ends. Its jerk is 60 (X_1 - X_0) / T^3 at
//! both ends (C2, not C3, at the joins).

use dualv_model::Pose;

/// A task-space state: pose and its first three time derivatives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskState {
    /// X [m, m, rad].
    pub pose: Pose,
    /// Xdot [m/s, m/s, rad/s].
    pub velocity: Pose,
    /// Xddot [m/s^2, m/s^2, rad/s^2].
    pub acceleration: Pose,
    /// X''' [m/s^3, m/s^3, rad/s^3].
    pub jerk: Pose,
}

impl TaskState {
    /// At rest at `pose`.
    pub fn at_rest(pose: Pose) -> Self {
        TaskState {
            pose,
            velocity: Pose::zeros(),
            acceleration: Pose::zeros(),
            jerk: Pose::zeros(),
        }
    }
}

/// A rest-to-rest quintic move from `from` to `to` in `duration` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointToPoint {
    /// Start pose [m, m, rad].
    pub from: Pose,
    /// End pose [m, m, rad].
    pub to: Pose,
    /// T [s], > 0 (checked by the program builder).
    pub duration: f64,
}

/// Normalised progress s(u) of the quintic and its derivatives with respect to u.
#[inline]
pub fn quintic(u: f64) -> [f64; 4] {
    let u2 = u * u;
    let u3 = u2 * u;
    [
        u3 * (10.0 - 15.0 * u + 6.0 * u2),
        30.0 * u2 * (1.0 - 2.0 * u + u2),
        60.0 * u * (1.0 - 3.0 * u + 2.0 * u2),
        60.0 * (1.0 - 6.0 * u + 6.0 * u2),
    ]
}

impl PointToPoint {
    /// The normalised progress s in [0, 1] at time `t` [s] from the start (clamped to
    /// [0, T]).
    #[inline]
    pub fn progress(&self, t: f64) -> f64 {
        quintic((t / self.duration).clamp(0.0, 1.0))[0]
    }

    /// The state at time `t` [s] from the start, clamped to [0, T]. At t = T the pose is
    /// exactly `to`.
    #[inline]
    pub fn eval(&self, t: f64) -> TaskState {
        let big_t = self.duration;
        let u = (t / big_t).clamp(0.0, 1.0);
        if u >= 1.0 {
            // Exact end, so that the next segment meets it without round-off.
            let mut end = TaskState::at_rest(self.to);
            end.jerk = (self.to - self.from) * (60.0 / (big_t * big_t * big_t));
            return end;
        }
        let [s, ds, dds, ddds] = quintic(u);
        let d = self.to - self.from;
        TaskState {
            pose: self.from + d * s,
            velocity: d * (ds / big_t),
            acceleration: d * (dds / (big_t * big_t)),
            jerk: d * (ddds / (big_t * big_t * big_t)),
        }
    }
}
