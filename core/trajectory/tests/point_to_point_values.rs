//! Issue 15 (mutation testing of point_to_point.rs): the rest-to-rest quintic against its
//! closed form s(u) = 10 u^3 - 15 u^4 + 6 u^5 at chosen instants, its derivatives against
//! central differences (jerk included), and its exact ends.

use dualv_model::Pose;
use dualv_trajectory::strategies::config;
use dualv_trajectory::{PointToPoint, TaskState};
use proptest::prelude::*;

fn pose() -> impl Strategy<Value = Pose> {
    (-0.1..0.1f64, -0.1..0.1f64, -0.5..0.5f64).prop_map(|(x, y, z)| Pose::new(x, y, z))
}

fn close(a: Pose, b: Pose, tol: f64) -> bool {
    (a - b).amax() <= tol
}

/// By hand, with d = to - from: at u = 1/2, s = 1/2, s' = 15/8, s'' = 0, s''' = -30; at
/// u = 1/4, s = 0.103515625 (53/512), s' = 30 u^2 (1 - u)^2 = 135/128, s'' = 60 u (1 - u)(1 - 2
/// u) = 45/8, s''' = 60 (1 - 6 u + 6 u^2) = -7.5; at u = 0 the jerk is 60 d / T^3, as at
/// u = 1 (the value the end keeps).
#[test]
fn issue_15_quintic_matches_its_closed_form() {
    let from = Pose::new(0.01, -0.02, 0.1);
    let to = Pose::new(0.05, 0.03, -0.2);
    let d = to - from;
    for big_t in [0.3, 0.6, 1.7] {
        let m = PointToPoint {
            from,
            to,
            duration: big_t,
        };
        let (t1, t2, t3) = (big_t, big_t * big_t, big_t * big_t * big_t);
        let mid = m.eval(big_t / 2.0);
        assert!(close(mid.pose, from + d * 0.5, 1e-15), "{mid:?}");
        assert!(close(mid.velocity, d * (15.0 / 8.0 / t1), 1e-13), "{mid:?}");
        assert!(mid.acceleration.amax() < 1e-12, "{mid:?}");
        assert!(close(mid.jerk, d * (-30.0 / t3), 1e-11), "{mid:?}");
        assert_eq!(m.progress(big_t / 2.0), 0.5);

        let quarter = m.eval(big_t / 4.0);
        assert!(close(quarter.pose, from + d * (53.0 / 512.0), 1e-15));
        assert!(close(quarter.velocity, d * (135.0 / 128.0 / t1), 1e-13));
        assert!(close(quarter.acceleration, d * (45.0 / 8.0 / t2), 1e-12));
        assert!(close(quarter.jerk, d * (-7.5 / t3), 1e-11));
        assert!((m.progress(big_t / 4.0) - 53.0 / 512.0).abs() < 1e-16);

        let start = m.eval(0.0);
        assert_eq!(start.pose, from);
        assert_eq!(
            (start.velocity, start.acceleration),
            (Pose::zeros(), Pose::zeros())
        );
        assert!(close(start.jerk, d * (60.0 / t3), 1e-11));
        let end = m.eval(big_t);
        assert!(close(end.jerk, d * (60.0 / t3), 1e-11), "{end:?}");
        assert_eq!(m.progress(big_t), 1.0);
        assert_eq!(m.progress(0.0), 0.0);
        // Clamped outside [0, T].
        assert_eq!(m.eval(-1.0), start);
        assert_eq!(m.eval(big_t + 1.0), end);
        assert_eq!((m.progress(-1.0), m.progress(big_t + 1.0)), (0.0, 1.0));
    }
}

/// At rest: the pose held, velocity, acceleration and jerk zero.
#[test]
fn issue_15_at_rest_is_at_rest() {
    let p = Pose::new(0.02, -0.01, 0.3);
    let s = TaskState::at_rest(p);
    assert_eq!(s.pose, p);
    for v in [s.velocity, s.acceleration, s.jerk] {
        assert_eq!(v, Pose::zeros());
    }
}

proptest! {
    #![proptest_config(config(256))]

    /// Velocity, acceleration and jerk are the derivatives of the pose, velocity and
    /// acceleration (central differences, h = 1e-6 T), and the end is exactly `to` at rest.
    #[test]
    fn issue_15_move_derivatives_match_finite_differences(
        from in pose(), to in pose(), big_t in 0.2..3.0f64, u in 0.01..0.99f64,
    ) {
        let m = PointToPoint { from, to, duration: big_t };
        let t = u * big_t;
        let h = 1e-6 * big_t;
        let (a, b, s) = (m.eval(t - h), m.eval(t + h), m.eval(t));
        let d = (to - from).amax().max(1e-3);
        prop_assert!(close((b.pose - a.pose) / (2.0 * h), s.velocity, 1e-7 * d / big_t));
        prop_assert!(close((b.velocity - a.velocity) / (2.0 * h), s.acceleration, 1e-6 * d / big_t.powi(2)));
        prop_assert!(close((b.acceleration - a.acceleration) / (2.0 * h), s.jerk, 1e-5 * d / big_t.powi(3)));
        let end = m.eval(big_t);
        prop_assert_eq!(end.pose, to);
        prop_assert_eq!((end.velocity, end.acceleration), (Pose::zeros(), Pose::zeros()));
    }
}
