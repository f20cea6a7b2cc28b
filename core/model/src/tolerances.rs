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

/// Relative slack of [`crate::simulation::substeps`]: a duration up to this much longer than
/// a multiple of the largest step takes no extra step. A master steps by
/// h_n = t_(n+1) - t_n on the grid t_n = t_0 + n h, which differs from h by up to an ulp of t:
/// 2e-16 t / h relative, 3e-11 at t = 14.5 s for h = 100 us (a slack of 1e-12 split a fifth
/// of the reference experiment's steps in two). 1e-6 covers t up to about 4e5 s at that step;
/// a step 1 ppm longer than the largest changes nothing of the accuracy that one stands for.
pub const SUBSTEP_SLACK: f64 = 1e-6;

/// Default iteration cap of forward kinematics. Gauss-Newton from a warm start converges
/// quadratically in 3-5 iterations; 50 only matters for cold starts.
pub const FK_MAX_ITERATIONS: usize = 50;
