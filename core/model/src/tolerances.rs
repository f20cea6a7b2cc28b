//! Named tolerances of the model, published in the README.

/// |sin(phi_i - q_i)| below which a chain counts as serially singular and Jm is refused.
/// At 1e-6 the Jm entries reach ~1/(L1 * 1e-6) = 3.6e6 rad/m: far past any usable pose, so
/// the threshold only keeps the arithmetic finite. Feasibility checks use far larger margins.
pub const SERIAL_SINGULARITY: f64 = 1e-6;

/// Forward kinematics stops when the Gauss-Newton step is below this [m] (theta scaled by
/// the characteristic length).
pub const FK_STEP_TOLERANCE: f64 = 1e-12;

/// Default limit on the RMS coupler-length residual of forward kinematics [m]: above it the
/// four encoder readings do not describe one pose. 10 um is ~40x the position error of a
/// 20-bit encoder on a 0.28 m crank.
pub const FK_RESIDUAL_LIMIT: f64 = 1e-5;

/// Default iteration cap of forward kinematics. Gauss-Newton from a warm start converges
/// quadratically in 3-5 iterations; 50 only matters for cold starts.
pub const FK_MAX_ITERATIONS: usize = 50;
