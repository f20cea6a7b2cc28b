//! Conversions between the drives' units (encoder counts and per mille of the rated
//! torque, motor side) and the controller's (rad and N m at the joint).

use crate::sections::DriveConfig;

impl DriveConfig {
    /// Joint angle [rad] of a position actual value [counts]:
    /// q = direction (counts - offset) 2 pi / (counts_per_rev gear_ratio).
    pub fn counts_to_rad(&self, counts: f64) -> f64 {
        self.direction.sign() * (counts - self.offset) * core::f64::consts::TAU
            / (self.counts_per_rev * self.gear_ratio)
    }

    /// Position actual value [counts] of a joint angle [rad] (the inverse, unrounded).
    pub fn rad_to_counts(&self, q: f64) -> f64 {
        self.direction.sign() * q * self.counts_per_rev * self.gear_ratio / core::f64::consts::TAU
            + self.offset
    }

    /// Velocity actual value [counts/s] of a joint speed [rad/s].
    pub fn rad_per_s_to_counts(&self, qdot: f64) -> f64 {
        self.direction.sign() * qdot * self.counts_per_rev * self.gear_ratio
            / core::f64::consts::TAU
    }

    /// Target torque [per mille of the rated motor torque] of a joint torque [N m]:
    /// the motor gives tau / gear_ratio.
    pub fn nm_to_per_mille(&self, tau: f64) -> f64 {
        self.direction.sign() * tau / self.gear_ratio / self.rated_torque * 1000.0
    }

    /// Joint torque [N m] of a torque value [per mille of the rated motor torque].
    pub fn per_mille_to_nm(&self, per_mille: f64) -> f64 {
        self.direction.sign() * per_mille * 1e-3 * self.rated_torque * self.gear_ratio
    }
}
