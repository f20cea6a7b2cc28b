//! Velocity estimation from sampled positions: a second-order low-pass filtered
//! differentiator.
//!
//! Continuous prototype: H(s) = s wc^2 / (s^2 + 2 zeta wc s + wc^2), a differentiator below
//! the cutoff wc = 2 pi f_c that rolls off as 1/s above it, with zeta = 1/sqrt(2)
//! (Butterworth: flattest magnitude, -3 dB at f_c). Discretised by the bilinear (Tustin)
//! transform with the frequency prewarped at f_c, so the cutoff is exact at any rate:
//! s = K (z - 1)/(z + 1), K = wc / tan(wc h / 2). This gives the biquad
//!
//!   y_k = b0 (x_k - x_{k-2}) - a1 y_{k-1} - a2 y_{k-2},
//!
//! with b0 = 2 wc^2 / (h a0), a1 = 2 (wc^2 - K^2) / a0, a2 = (K^2 - 2 zeta wc K + wc^2) / a0 and
//! a0 = K^2 + 2 zeta wc K + wc^2. (Tustin would give b0 = wc^2 K / a0; with prewarping that
//! scales a ramp's slope by (wc h/2) / tan(wc h/2), 0.995 at 400 Hz, so b0 is rescaled to make
//! the slope exact.) The gain is zero at Nyquist (quantisation noise of the
//! encoders is not amplified there) and its group delay at low frequency is
//! 2 zeta / wc (0.56 ms at 400 Hz). The input difference x_k - x_{k-2} is wrapped to
//! (-pi, pi] so that an angle crossing +-pi does not kick the estimate.

use dualv_model::{wrap_angle, Joints};

use crate::state::FilterHistory;

/// Damping of the filter's prototype (Butterworth).
pub const FILTER_DAMPING: f64 = core::f64::consts::FRAC_1_SQRT_2;

/// Rate estimates smaller than this [rad/s] are set to exactly zero. Once the measured
/// angles stop changing, the filter's outputs decay geometrically (by about 0.84 per tick
/// at 400 Hz and 10 kHz) and, without this floor, become subnormal floats within ~4,000
/// ticks, whose arithmetic takes microcode assists on x86: over the last 4 s of the
/// reference co-simulation (the robot holding still) they cost a quarter of its time,
/// and on the drive they would be a latency hazard. 1e-200 rad/s is zero for any purpose.
pub const RATE_FLOOR: f64 = 1e-200;

/// The coefficients of the filter (from its cutoff and the sample period): what advances a
/// [`FilterHistory`] by one sample. The controller keeps them apart from the histories, so
/// that a tick reads the state before it and writes the state after it (see
/// [`crate::Controller::undo_tick`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RateFilter {
    b0: f64,
    a1: f64,
    a2: f64,
}

impl RateFilter {
    /// The coefficients for cutoff `cutoff_hz` [Hz] and samples `period` [s] apart. The
    /// caller validates 0 < cutoff < 1/(2 period) (see [`crate::ControllerConfig::validate`]).
    pub(crate) fn new(cutoff_hz: f64, period: f64) -> Self {
        let wc = 2.0 * core::f64::consts::PI * cutoff_hz;
        let k = wc / libm::tan(wc * period / 2.0);
        let zeta = FILTER_DAMPING;
        let a0 = k * k + 2.0 * zeta * wc * k + wc * wc;
        RateFilter {
            // wc^2 K / a0 rescaled by 2 / (h K) so that a ramp's slope is exact.
            b0: 2.0 * wc * wc / (period * a0),
            a1: 2.0 * (wc * wc - k * k) / a0,
            a2: (k * k - 2.0 * zeta * wc * k + wc * wc) / a0,
        }
    }

    /// Feeds the sample `x` [rad] to the filter whose history is `before` and returns the
    /// rate estimate [rad/s], with the history after that sample written to `after`. An
    /// unprimed history starts the filter at rest at `x`.
    #[inline]
    pub(crate) fn advance(
        &self,
        before: &FilterHistory,
        x: &Joints,
        after: &mut FilterHistory,
    ) -> Joints {
        if before.primed {
            self.advance_primed(before, x, after)
        } else {
            let at_rest = FilterHistory {
                inputs: [*x, *x],
                outputs: [Joints::zeros(); 2],
                primed: true,
            };
            self.advance_primed(&at_rest, x, after)
        }
    }

    /// [`RateFilter::advance`] from a primed history, read in place.
    #[inline]
    fn advance_primed(
        &self,
        before: &FilterHistory,
        x: &Joints,
        after: &mut FilterHistory,
    ) -> Joints {
        let (inputs, outputs) = (&before.inputs, &before.outputs);
        let mut y = Joints::zeros();
        for j in 0..4 {
            let dx = wrap_angle(x[j] - inputs[1][j]);
            let v = self.b0 * dx - self.a1 * outputs[0][j] - self.a2 * outputs[1][j];
            y[j] = if v.abs() < RATE_FLOOR { 0.0 } else { v };
        }
        after.inputs = [*x, inputs[0]];
        after.outputs = [y, outputs[0]];
        after.primed = true;
        y
    }
}

impl FilterHistory {
    /// No sample yet: the first one starts the filter at rest at that sample.
    pub const UNPRIMED: FilterHistory = FilterHistory {
        inputs: [Joints::new(0.0, 0.0, 0.0, 0.0); 2],
        outputs: [Joints::new(0.0, 0.0, 0.0, 0.0); 2],
        primed: false,
    };

    /// The history of a filter in the steady state of a ramp through position `x` [rad] at
    /// `rate` [rad/s], samples `period` [s] apart: a controller that starts on a moving
    /// reference then sees no transient.
    pub fn primed_on_ramp(x: &Joints, rate: &Joints, period: f64) -> Self {
        FilterHistory {
            inputs: [*x - *rate * period, *x - *rate * (2.0 * period)],
            outputs: [*rate, *rate],
            primed: true,
        }
    }
}

/// A bank of four filtered differentiators, one per joint: the coefficients with one
/// history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilteredDifferentiator {
    filter: RateFilter,
    history: FilterHistory,
}

impl FilteredDifferentiator {
    /// A filter with cutoff `cutoff_hz` [Hz] for samples `period` [s] apart. The caller
    /// validates 0 < cutoff < 1/(2 period) (see [`crate::ControllerConfig::validate`]).
    pub fn new(cutoff_hz: f64, period: f64) -> Self {
        FilteredDifferentiator {
            filter: RateFilter::new(cutoff_hz, period),
            history: FilterHistory::UNPRIMED,
        }
    }

    /// Forgets the history: the next sample starts the filter at rest at that sample.
    pub fn reset(&mut self) {
        self.history.primed = false;
    }

    /// Starts the filter at position `x` [rad] moving at `rate` [rad/s] (steady state of a
    /// ramp), so that a controller that starts on a moving reference sees no transient.
    pub fn prime(&mut self, x: &Joints, rate: &Joints, period: f64) {
        self.history = FilterHistory::primed_on_ramp(x, rate, period);
    }

    /// Feeds the sample `x` [rad] and returns the rate estimate [rad/s].
    pub fn update(&mut self, x: &Joints) -> Joints {
        let before = self.history;
        self.filter.advance(&before, x, &mut self.history)
    }

    /// The latest estimate [rad/s].
    pub fn rate(&self) -> Joints {
        self.history.outputs[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DC gain of the derivative is exact: a ramp's slope is recovered.
    #[test]
    fn recovers_the_slope_of_a_ramp() {
        let h = 1e-4;
        let mut f = FilteredDifferentiator::new(400.0, h);
        let slope = Joints::new(1.0, -2.0, 0.5, 3.0);
        let mut y = Joints::zeros();
        for k in 0..2000 {
            y = f.update(&(slope * (k as f64 * h)));
        }
        assert!((y - slope).amax() < 1e-9, "{y:?}");
    }

    /// At the cutoff the magnitude is -3 dB of the ideal differentiator (Butterworth,
    /// prewarped), measured on a simulated sine.
    #[test]
    fn is_three_db_down_at_the_cutoff() {
        let (h, fc) = (1e-4, 400.0);
        let w = 2.0 * core::f64::consts::PI * fc;
        let mut f = FilteredDifferentiator::new(fc, h);
        let mut peak: f64 = 0.0;
        for k in 0..20_000 {
            let t = k as f64 * h;
            let y = f.update(&Joints::repeat(libm::sin(w * t) * 1e-3));
            if k > 10_000 {
                peak = peak.max(y[0].abs());
            }
        }
        let ratio = peak / (w * 1e-3);
        assert!(
            (ratio - core::f64::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "ratio {ratio}"
        );
    }

    /// Issue 6 (co-simulation speed): once the input holds still, the decaying outputs reach
    /// exactly zero without passing through subnormal floats (which stalled the closed loop
    /// at rest).
    #[test]
    fn regression_issue_6_outputs_at_rest_never_turn_subnormal() {
        let h = 1e-4;
        let mut f = FilteredDifferentiator::new(400.0, h);
        let slope = Joints::new(1.0, -2.0, 0.5, 3.0);
        for k in 0..1000 {
            f.update(&(slope * (k as f64 * h)));
        }
        let held = slope * (1000.0 * h);
        let mut zero_from = None;
        // Without the floor the outputs pass 1e-308 after ~4,000 ticks of rest.
        for k in 0..8000 {
            let y = f.update(&held);
            assert!(!y.iter().any(|v| v.is_subnormal()), "tick {k}: {y:?}");
            if zero_from.is_none() && y == Joints::zeros() {
                zero_from = Some(k);
            }
        }
        assert!(zero_from.is_some_and(|k| k < 8000), "{:?}", f.rate());
        assert_eq!(f.rate(), Joints::zeros());
    }

    /// An angle crossing +-pi does not produce a spike.
    #[test]
    fn wraps_angle_differences() {
        let h = 1e-4;
        let mut f = FilteredDifferentiator::new(400.0, h);
        let rate = 2.0;
        let mut max_err: f64 = 0.0;
        for k in 0..4000 {
            let angle = wrap_angle(3.0 + rate * k as f64 * h);
            let y = f.update(&Joints::repeat(angle));
            if k > 500 {
                max_err = max_err.max((y[0] - rate).abs());
            }
        }
        assert!(max_err < 1e-6, "{max_err}");
    }
}
