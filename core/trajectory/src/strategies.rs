//! Shared proptest strategies: shapes with random parameters inside the Dual-V's
//! workspace, shape durations with valid blend times, and timings. Used by this crate's
//! tests and available to the workspace `tests` crate (feature `proptest`).

use proptest::prelude::*;

use crate::spec::ShapeSpec;
use crate::time_law::Timing;

/// Half-width of the square of centres [m]. With the sizes below every point of a shape
/// stays within 0.09 m of home, where the default Dual-V keeps transmissions above ~0.7.
pub const CENTRE_RANGE: f64 = 0.04;

/// A built-in shape (circle, ellipse, tear, deltoid) with random centre and size, inside
/// the workspace.
pub fn shape_spec() -> impl Strategy<Value = ShapeSpec> {
    let centre = || [-CENTRE_RANGE..CENTRE_RANGE, -CENTRE_RANGE..CENTRE_RANGE];
    prop_oneof![
        (centre(), 0.005..0.05f64)
            .prop_map(|(centre, radius)| ShapeSpec::Circle { centre, radius }),
        (centre(), 0.005..0.05f64, 0.005..0.05f64).prop_map(|(centre, a, b)| ShapeSpec::Ellipse {
            centre,
            semi_axes: [a, b]
        }),
        (centre(), 0.005..0.05f64, 0.005..0.025f64).prop_map(|(centre, width, height)| {
            ShapeSpec::Tear {
                centre,
                width,
                height,
            }
        }),
        (centre(), 0.002..0.016f64).prop_map(|(centre, rolling_radius)| ShapeSpec::Deltoid {
            centre,
            rolling_radius
        }),
    ]
}

/// A shape duration T [s] in [0.3, 2] and a blend tau in (0, T/2].
pub fn duration_and_blend() -> impl Strategy<Value = (f64, f64)> {
    (0.3..2.0f64, 0.01..=1.0f64).prop_map(|(t, frac)| (t, frac * t / 2.0))
}

/// A timing whose blend suits every shape duration of at least `min_duration` [s].
pub fn timing(min_duration: f64) -> impl Strategy<Value = Timing> {
    let max_blend = min_duration / 2.0;
    prop_oneof![
        Just(Timing::Classical),
        (0.01..=1.0f64).prop_map(move |f| Timing::Trapezoid {
            blend: f * max_blend
        }),
        (0.01..=1.0f64).prop_map(move |f| Timing::TrapezoidC3 {
            blend: f * max_blend
        }),
    ]
}

/// A C2 timing (trapezoid or C3 trapezoid) whose blend suits shapes of at least
/// `min_duration` [s].
pub fn c2_timing(min_duration: f64) -> impl Strategy<Value = Timing> {
    let max_blend = min_duration / 2.0;
    prop_oneof![
        (0.01..=1.0f64).prop_map(move |f| Timing::Trapezoid {
            blend: f * max_blend
        }),
        (0.01..=1.0f64).prop_map(move |f| Timing::TrapezoidC3 {
            blend: f * max_blend
        }),
    ]
}

/// A proptest configuration with `cases` cases and a fixed seed (independent of
/// PROPTEST_RNG_SEED), without failure-persistence files, so that CI runs are
/// reproducible.
pub fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_d0a1_0003),
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}
