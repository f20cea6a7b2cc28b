//! Named tolerances of the trajectory generator, published in the README.

/// Largest distance between the end of one segment and the start of the next that still
/// counts as "meeting" [m for x and y, rad for theta]. Program files give poses to a few
/// decimals, and the shapes' start points are sums of cosines evaluated in floating point
/// (error ~1e-17 m), so 1e-9 m (a nanometre, far below any encoder) separates typos from
/// rounding.
pub const JOIN_POSITION: f64 = 1e-9;

/// A velocity [m/s, rad/s] or acceleration [m/s^2, rad/s^2] change across a join larger
/// than this is reported as a jump. Rounding in the analytic derivatives is ~1e-15; 1e-9
/// keeps every physically meaningful jump (the classical timing's are ~0.1-10) and no
/// round-off.
pub const JOIN_JUMP: f64 = 1e-9;

/// Largest |X(2 pi) - X(0)| of a closed shape [m, rad]. Integer and half-integer
/// frequencies close to ~1e-16 m; 1e-9 m refuses open curves and accepts round-off.
pub const SHAPE_CLOSURE: f64 = 1e-9;
