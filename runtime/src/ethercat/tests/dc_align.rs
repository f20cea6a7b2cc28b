//! The DC alignment controller alone, against a model of the bus: the frame's true phase
//! in the DC cycle moves by each correction of the host's deadline plus the drift between
//! the two clocks; the controller sees it through a noisy measurement.

use crate::ethercat::dc_align::{DcAlign, Phase, NOISE_GAIN, ROUNDING_NS};

/// 250 us, the tests' bus cycle.
const PERIOD: u64 = 250_000;
/// Where the frame should be in the DC cycle [ns] (not 0, so the wrap is exercised apart
/// from the cycle start).
const TARGET: u64 = 20_000;
/// 100 ppm of 250 us: the host's period is 25 ns longer than the DC cycle.
const DRIFT: i64 = 25;

/// The frame's true phase error [ns] and the deterministic noise of its measurement.
struct Model {
    phase_ns: i64,
    drift_ns: i64,
    noise_ns: i64,
    seed: u64,
}

impl Model {
    fn new(phase_ns: i64, drift_ns: i64, noise_ns: i64) -> Model {
        Model {
            phase_ns,
            drift_ns,
            noise_ns,
            seed: 0x2545_F491_4F6C_DD1D,
        }
    }

    /// Uniform in `-noise..=noise` (a linear congruential generator: reproducible).
    fn noise(&mut self) -> i64 {
        self.seed = self
            .seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        let span = 2 * self.noise_ns as u64 + 1;
        ((self.seed >> 33) % span) as i64 - self.noise_ns
    }

    /// The offset the reference clock reports for this frame [ns].
    fn measured(&mut self) -> u64 {
        let noise = self.noise();
        (TARGET as i64 + self.phase_ns + noise).rem_euclid(PERIOD as i64) as u64
    }

    /// The next deadline moved by `correction`; the clocks drift by one cycle's worth.
    fn apply(&mut self, correction: i64) {
        self.phase_ns += correction + self.drift_ns;
    }

    /// One cycle: measure, correct; the correction.
    fn cycle(&mut self, align: &mut DcAlign) -> i64 {
        let offset = self.measured();
        let correction = align.correction_ns(offset);
        self.apply(correction);
        correction
    }
}

/// The controller after 2,000 cycles of a bus starting at `phase_ns`: locked, its drift
/// estimate settled.
fn settled(phase_ns: i64, drift_ns: i64, noise_ns: i64) -> (DcAlign, Model) {
    let mut align = DcAlign::new(PERIOD, TARGET);
    let mut bus = Model::new(phase_ns, drift_ns, noise_ns);
    for _ in 0..2_000 {
        bus.cycle(&mut align);
    }
    (align, bus)
}

#[test]
fn the_error_is_signed_and_wraps_at_half_a_period() {
    let align = DcAlign::new(PERIOD, TARGET);
    assert_eq!(align.error_ns(TARGET), 0);
    assert_eq!(align.error_ns(TARGET + 1_000), 1_000);
    assert_eq!(align.error_ns(TARGET - 1_000), -1_000);
    // Just before the target, across the cycle start: early, not a period late.
    let early = DcAlign::new(PERIOD, 0);
    assert_eq!(early.error_ns(PERIOD - 500), -500);
    assert_eq!(early.error_ns(PERIOD / 2 - 1), 124_999);
    assert_eq!(early.error_ns(PERIOD / 2), -125_000);
}

#[test]
fn locks_from_half_a_period_out_of_phase_with_bounded_steps() {
    let mut align = DcAlign::new(PERIOD, TARGET);
    let mut bus = Model::new(-120_000, DRIFT, 0);
    let step = align.max_step_ns();
    assert_eq!(step, 15_625);
    let mut locked_at = None;
    for n in 0..40 {
        let correction = bus.cycle(&mut align);
        assert!(correction.abs() <= step, "cycle {n}: {correction}");
        if locked_at.is_none() && matches!(align.phase(), Phase::Tracking(_)) {
            locked_at = Some(n);
        }
    }
    // 120 us at 15.6 us a cycle: 8 cycles, then 8 within the window to confirm.
    let locked_at = locked_at.expect("locked");
    assert!(
        (14..=17).contains(&locked_at),
        "locked at cycle {locked_at}"
    );
    assert!(
        bus.phase_ns.abs() <= align.lock_window_ns(),
        "{}",
        bus.phase_ns
    );
}

#[test]
fn a_constant_drift_leaves_no_steady_state_error() {
    let (mut align, mut bus) = settled(40_000, DRIFT, 0);
    for n in 0..1_000 {
        bus.cycle(&mut align);
        assert!(
            bus.phase_ns.abs() <= ROUNDING_NS,
            "cycle {n}: {}",
            bus.phase_ns
        );
    }
}

#[test]
fn steady_state_under_noise_is_within_the_derived_bound() {
    let jitter = 2_000;
    let (mut align, mut bus) = settled(-70_000, -DRIFT, jitter);
    let bound = (NOISE_GAIN * jitter as f64) as i64 + ROUNDING_NS;
    let mut worst = 0;
    for _ in 0..20_000 {
        bus.cycle(&mut align);
        worst = worst.max(bus.phase_ns.abs());
    }
    assert!(matches!(align.phase(), Phase::Tracking(_)));
    assert!(worst <= bound, "worst {worst} ns, bound {bound} ns");
    // The bound is not loose by orders of magnitude: the noise does move the phase.
    assert!(worst >= jitter / 10, "worst {worst} ns");
}

#[test]
fn an_outlier_moves_the_deadline_by_the_drift_estimate_only() {
    let (mut align, mut bus) = settled(10_000, DRIFT, 0);
    let before = bus.phase_ns;
    // A frame reported a third of a period off (a bad read of the system time).
    let bad = (TARGET + PERIOD / 3) % PERIOD;
    let correction = align.correction_ns(bad);
    assert!(correction.abs() <= 2 * DRIFT, "{correction}");
    bus.apply(correction);
    assert!(matches!(align.phase(), Phase::Tracking(1)));
    for _ in 0..200 {
        bus.cycle(&mut align);
        assert!((bus.phase_ns - before).abs() <= 2 * DRIFT + ROUNDING_NS);
    }
}

#[test]
fn a_run_of_outliers_is_a_phase_jump_and_locks_again() {
    let mut align = DcAlign::new(PERIOD, TARGET);
    let mut bus = Model::new(0, DRIFT, 0);
    for _ in 0..500 {
        bus.cycle(&mut align);
    }
    // The reference clock jumps by 100 us.
    bus.phase_ns += 100_000;
    for _ in 0..100 {
        bus.cycle(&mut align);
    }
    assert!(matches!(align.phase(), Phase::Tracking(_)));
    assert!(
        bus.phase_ns.abs() <= align.lock_window_ns(),
        "{}",
        bus.phase_ns
    );
}
