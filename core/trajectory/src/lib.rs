//! Closed-shape trajectories re-timed to C2, point-to-point moves, programs and feasibility (paper Section III).
#![deny(missing_docs)]
