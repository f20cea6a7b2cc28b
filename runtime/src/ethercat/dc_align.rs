//! The cycle's wake-up aligned to the DC time: a small controller that, from the offset of
//! each exchange's frame within the DC cycle (the reference clock's time at the frame,
//! modulo the SYNC0 period), computes a correction of the cycle's next deadline, so that
//! the host's clock keeps the frame at a fixed place in the DC cycle (where the frame
//! reaches the drives `ethercat.dc.sync0_shift_us` before their SYNC0) whatever the drift
//! between the host's oscillator and the reference clock.
//!
//! Two phases. Locking (the first cycles, and again after a run of outliers): each
//! measurement's whole phase error is corrected, at most [`DcAlign::max_step_ns`] (1/16 of
//! the period) per cycle, so a phase error of half a period takes 8 cycles; locked once
//! [`LOCK_CONFIRM`] errors in a row are within the lock window (1/64 of the period).
//! Tracking: a PI law, `-(e/4 + sum(e)/64)`, whose integral takes up a constant drift (no
//! steady-state error for it); its poles are 0.909 and 0.825 (real, no overshoot). A
//! measurement with an error beyond the step bound while tracking is an outlier: it
//! moves nothing but the drift estimate's share; [`RELOCK_AFTER`] in a row mean the phase
//! did jump (the reference clock was reset), and the controller locks again.
//!
//! Steady state: with measurement noise of amplitude `J` the phase error stays within
//! [`NOISE_GAIN`]`·J` plus the integer rounding ([`ROUNDING_NS`]): the l1 norm of the
//! tracking loop's response from measurement noise to phase error is 1.284.
//!
//! Integer arithmetic only, no allocation, no system call: it runs in the cycle.

/// Consecutive errors within the lock window before tracking starts.
pub const LOCK_CONFIRM: u32 = 8;
/// Consecutive outliers while tracking before locking again.
pub const RELOCK_AFTER: u32 = 16;
/// Bound of the tracking loop's gain from measurement noise to phase error (the l1 norm of
/// its impulse response, 1.284, rounded up).
pub const NOISE_GAIN: f64 = 1.3;
/// The phase error the truncating divisions may leave [ns].
pub const ROUNDING_NS: i64 = 8;

/// The proportional gain, 1/4 (a truncating division: symmetric about 0).
const P_GAIN_DIVISOR: i64 = 4;
/// The integral gain, 1/64.
const I_GAIN_DIVISOR: i64 = 64;

/// What the controller is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Correcting the whole error, bounded; `.0` errors in a row within the lock window.
    Locking(u32),
    /// The PI law; `.0` outliers in a row.
    Tracking(u32),
}

/// The controller of one bus: its period, target and state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DcAlign {
    period_ns: i64,
    target_ns: i64,
    phase: Phase,
    /// Sum of the tracked errors [ns], bounded so its share never exceeds the step bound.
    integral_ns: i64,
}

impl DcAlign {
    /// For a DC cycle of `period_ns` (> 0), driving the frame's offset within the cycle to
    /// `target_ns` (taken modulo the period).
    pub fn new(period_ns: u64, target_ns: u64) -> DcAlign {
        let period_ns = i64::try_from(period_ns.max(1)).unwrap_or(i64::MAX);
        DcAlign {
            period_ns,
            target_ns: (target_ns % period_ns as u64) as i64,
            phase: Phase::Locking(0),
            integral_ns: 0,
        }
    }

    /// The DC cycle [ns].
    pub fn period_ns(&self) -> u64 {
        self.period_ns as u64
    }

    /// The largest correction of one cycle [ns]: 1/16 of the period.
    pub fn max_step_ns(&self) -> i64 {
        self.period_ns / 16
    }

    /// Errors within it count toward the lock [ns]: 1/64 of the period.
    pub fn lock_window_ns(&self) -> i64 {
        self.period_ns / 64
    }

    /// Where the controller is.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The phase error of a frame at `offset_ns` in the DC cycle [ns], in
    /// `-period/2..period/2`: positive when the frame came late.
    pub fn error_ns(&self, offset_ns: u64) -> i64 {
        let offset = (offset_ns % self.period_ns as u64) as i64;
        let error = (offset - self.target_ns).rem_euclid(self.period_ns);
        if error >= self.period_ns - self.period_ns / 2 {
            error - self.period_ns
        } else {
            error
        }
    }

    /// One exchange's measured offset [ns]; the correction of the next deadline [ns]
    /// (negative: wake earlier), within `±max_step_ns`.
    pub fn correction_ns(&mut self, offset_ns: u64) -> i64 {
        let error = self.error_ns(offset_ns);
        let step = self.max_step_ns();
        let correction = match self.phase {
            Phase::Locking(within) => {
                let within = if error.abs() <= self.lock_window_ns() {
                    within + 1
                } else {
                    0
                };
                self.phase = if within >= LOCK_CONFIRM {
                    Phase::Tracking(0)
                } else {
                    Phase::Locking(within)
                };
                self.integral_ns = 0;
                -error
            }
            Phase::Tracking(outliers) if error.abs() > step => {
                self.phase = if outliers + 1 >= RELOCK_AFTER {
                    Phase::Locking(0)
                } else {
                    Phase::Tracking(outliers + 1)
                };
                -(self.integral_ns / I_GAIN_DIVISOR)
            }
            Phase::Tracking(_) => {
                self.phase = Phase::Tracking(0);
                let bound = step * I_GAIN_DIVISOR;
                self.integral_ns = (self.integral_ns + error).clamp(-bound, bound);
                -(error / P_GAIN_DIVISOR + self.integral_ns / I_GAIN_DIVISOR)
            }
        };
        correction.clamp(-step, step)
    }
}
