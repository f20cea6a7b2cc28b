//! Kinematics of the 4-RRR mechanism: inverse kinematics with Jm and Jmdot Xdot
//! ([`inverse`]), forward kinematics from the four measured angles ([`forward`]) and the
//! distance to singularities ([`singularity`]).

pub mod forward;
pub mod inverse;
pub mod singularity;

pub use forward::{forward_kinematics, FkOptions, FkSolution};
pub use inverse::{chain_position, inverse_kinematics, ChainPosition};
pub use singularity::{singularity_margins, SingularityMargins};

use crate::error::Error;
use crate::tolerances::SERIAL_SINGULARITY;
use crate::types::Planar;

/// The transmission sin(phi_i - q_i) of chain `chain`, returned as it is, or the refusal of
/// a serial singularity when its magnitude is below [`SERIAL_SINGULARITY`] (a NaN passes:
/// the callers' inputs were checked finite). One rule for inverse and forward kinematics.
#[inline]
pub(crate) fn check_transmission(chain: usize, transmission: f64) -> Result<f64, Error> {
    if transmission.abs() < SERIAL_SINGULARITY {
        return Err(Error::SerialSingularity {
            chain,
            transmission: transmission.abs(),
        });
    }
    Ok(transmission)
}

/// u(a) = (cos a, sin a).
pub(crate) fn unit(angle: f64) -> Planar {
    // One range reduction for both (bit-identical to separate cos and sin).
    let (sin, cos) = libm::sincos(angle);
    Planar::new(cos, sin)
}

/// The planar vector turned by +90 degrees (E v in the derivation).
pub(crate) fn perp(v: &Planar) -> Planar {
    Planar::new(-v.y, v.x)
}

/// Wraps an angle to (-pi, pi].
#[inline]
pub fn wrap_angle(angle: f64) -> f64 {
    use core::f64::consts::PI;
    // Most angles (joint angles, small differences) are already in range: skip the division
    // (and, inlined, the call).
    if angle > -PI && angle <= PI {
        return angle;
    }
    wrap_out_of_range(angle)
}

/// [`wrap_angle`] of an angle outside (-pi, pi].
#[inline(never)]
fn wrap_out_of_range(angle: f64) -> f64 {
    use core::f64::consts::PI;
    let mut a = libm::remainder(angle, 2.0 * PI);
    if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::{check_transmission, wrap_angle};
    use crate::error::Error;
    use crate::tolerances::SERIAL_SINGULARITY;
    use core::f64::consts::PI;

    /// Issue 15 (the guards' `<` -> `<=` survived in forward.rs and inverse.rs: no pose
    /// gives a transmission of exactly 1e-6): a transmission of magnitude
    /// SERIAL_SINGULARITY passes with its sign, the next float below it is refused with
    /// its chain and magnitude.
    #[test]
    fn issue_15_a_transmission_below_the_serial_singularity_is_refused_and_at_it_passes() {
        let below = SERIAL_SINGULARITY.next_down();
        for sign in [1.0, -1.0] {
            let at = sign * SERIAL_SINGULARITY;
            assert_eq!(check_transmission(2, at), Ok(at));
            assert_eq!(
                check_transmission(2, sign * below),
                Err(Error::SerialSingularity {
                    chain: 2,
                    transmission: below
                })
            );
        }
        assert_eq!(check_transmission(1, 0.5), Ok(0.5));
    }

    /// The range is (-pi, pi]: -pi itself wraps to +pi, +pi stays, and the values next to
    /// them are left as they are.
    #[test]
    fn issue_15_wrap_angle_maps_minus_pi_to_pi() {
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(PI), PI);
        let inside = -PI + 1e-12;
        assert_eq!(wrap_angle(inside), inside);
        assert_eq!(wrap_angle(3.0 * PI), PI);
    }
}
