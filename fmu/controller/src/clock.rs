//! Which controller ticks a communication point makes due: the rule that makes the FMU give
//! the same result whether a master computes t_n = t0 + n h or adds h up.
//!
//! Tick k is at t0 + k period. A master that adds h up reaches t_n with an error of a few
//! ulp per step (about 2e-11 s after 145,000 steps of 1e-4 s), so a point is matched to the
//! tick grid with a tolerance that is a fixed fraction of the period, not of an ulp: tick k
//! counts as reached at t when k period <= (t - t0) + TICK_TOLERANCE period. A master's
//! points that are not on the grid (h a fraction or a multiple of the period that is not a
//! whole divisor) are matched the same way, so the count depends on t alone.

/// Fraction of the period within which a communication point counts as at a tick
/// (1e-3: 100 ns at the default 100 us, about 1e6 times the drift of a time-adding master
/// over the reference experiment).
pub const TICK_TOLERANCE: f64 = 1e-3;

/// The tick grid t0 + k period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TickClock {
    /// t0 [s].
    pub start_time: f64,
    /// period [s], positive.
    pub period: f64,
}

impl TickClock {
    /// Position of `t` [s] on the grid, in periods.
    fn periods(&self, t: f64) -> f64 {
        (t - self.start_time) / self.period
    }

    /// Number of ticks reached at `t` (ticks 0..n have their time at or before `t`, to
    /// the tolerance): the tick n - 1, if not yet run, is the one due at `t`.
    pub fn reached(&self, t: f64) -> u64 {
        let x = (self.periods(t) + TICK_TOLERANCE).floor();
        if x < 0.0 {
            0
        } else {
            x as u64 + 1
        }
    }

    /// Whether tick `tick` is reached at `t`: `tick < reached(t)`, decided without
    /// rounding (for an integer k, k < floor(x) + 1 exactly when k <= x).
    #[inline]
    pub fn is_reached(&self, t: f64, tick: u64) -> bool {
        tick as f64 <= self.periods(t) + TICK_TOLERANCE
    }

    /// The bound of the ticks strictly before `t`: tick k is before `t` exactly when
    /// k < cutoff(t) (for an integer k, k < ceil(y) exactly when k < y), that is
    /// `k < before(t)`, without rounding.
    #[inline]
    pub fn cutoff(&self, t: f64) -> f64 {
        self.periods(t) - TICK_TOLERANCE
    }

    /// Number of ticks strictly before `t` (to the tolerance): those a step that ends at
    /// `t` runs with the inputs held; the tick at `t` itself waits for the inputs set there.
    pub fn before(&self, t: f64) -> u64 {
        // The cast saturates: a point before t0 (a negative count) has no tick before it.
        (self.periods(t) - TICK_TOLERANCE).ceil() as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CLOCK: TickClock = TickClock {
        start_time: 0.0,
        period: 1e-4,
    };

    /// Issue 12 item 1: over the reference experiment, a time-adding master's points reach
    /// exactly the ticks of the t0 + n h points, for h equal to the period, a multiple and
    /// a fraction of it, and from a start time that is not zero.
    #[test]
    fn issue_12_time_adding_points_reach_the_same_ticks_as_multiplied_ones() {
        for start_time in [0.0, 0.37] {
            let clock = TickClock {
                start_time,
                ..CLOCK
            };
            for h in [1e-4f64, 1e-3, 2.5e-4, 1e-4 / 3.0, 1e-5] {
                let steps = (14.5 / h).round() as u64;
                let mut added = start_time;
                for n in 0..=steps {
                    let exact = start_time + n as f64 * h;
                    assert_eq!(clock.reached(added), clock.reached(exact), "h {h}, n {n}");
                    assert_eq!(clock.before(added), clock.before(exact), "h {h}, n {n}");
                    added += h;
                }
            }
        }
    }

    #[test]
    fn a_point_on_a_tick_reaches_it_and_a_step_ending_there_stops_before_it() {
        assert_eq!(CLOCK.reached(0.0), 1);
        assert_eq!(CLOCK.before(0.0), 0);
        assert_eq!(CLOCK.reached(-1e-3), 0);
        assert_eq!(CLOCK.reached(3e-4), 4);
        assert_eq!(CLOCK.before(3e-4), 3);
        // Between ticks: the ticks at or before the point, and the same count before it.
        assert_eq!(CLOCK.reached(2.5e-4), 3);
        assert_eq!(CLOCK.before(2.5e-4), 3);
        // Just short of a tick by more than the tolerance: not yet reached.
        assert_eq!(CLOCK.reached(3e-4 - 2.0 * TICK_TOLERANCE * 1e-4), 3);
        // Short of it within the tolerance (a time-adding master's drift): reached.
        assert_eq!(CLOCK.reached(3e-4 - 1e-11), 4);
        assert_eq!(CLOCK.before(3e-4 - 1e-11), 3);
        assert_eq!(CLOCK.before(3e-4 + 1e-11), 3);
        assert_eq!(CLOCK.before(-1e-3), 0);
    }

    /// On a grid from t0 = 2 s with a 0.5 s period, tick k is at 2 + 0.5 k: every count and
    /// test is measured from t0 (a grid from 0 or from -2 s would give other answers).
    #[test]
    fn issue_15_ticks_are_counted_from_the_start_time() {
        let clock = TickClock {
            start_time: 2.0,
            period: 0.5,
        };
        assert_eq!(clock.reached(1.9), 0);
        assert_eq!(clock.reached(2.0), 1);
        assert_eq!(clock.reached(3.2), 3);
        assert_eq!(clock.before(2.0), 0);
        assert_eq!(clock.before(3.2), 3);
        assert!(clock.is_reached(3.0, 2));
        assert!(!clock.is_reached(2.9, 2));
        assert!(!clock.is_reached(1.9, 0));
        assert_eq!(clock.cutoff(3.0), 2.0 - TICK_TOLERANCE);
    }
}
