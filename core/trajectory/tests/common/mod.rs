//! Numerical continuity checks shared by the integration tests.
#![allow(dead_code)] // each test file uses a part

use dualv_model::{wrap_angle, Data, Model};
use dualv_trajectory::Program;

/// A component that changes across an instant by more than its neighbourhood explains.
#[derive(Debug)]
pub struct Discontinuity {
    /// The instant [s].
    pub time: f64,
    /// Index of the component.
    pub component: usize,
    /// |f(t + h/2) - f(t - h/2)|.
    pub change: f64,
    /// What the slopes around t allow over h.
    pub allowed: f64,
}

/// Checks that every component of `f` is continuous at `t0` "within what the sample
/// spacing explains": the change over a fine step h across t0 must not exceed 4 h D, with
/// D the largest slope of that component over coarse steps H on each side of t0 (not
/// across it). A jump J shows as a change ~J over any h, far above 4 h D once h << H;
/// a continuous component with bounded slope changes by at most ~h |f'(t0)| <= h D.
/// `wrapped[i]` marks angles compared modulo 2 pi.
pub fn continuous_at(
    f: &dyn Fn(f64) -> Vec<f64>,
    wrapped: &dyn Fn(usize) -> bool,
    t0: f64,
) -> Result<(), Discontinuity> {
    const SMALL: f64 = 1e-7;
    const COARSE: f64 = 1e-4;
    let diff = |i: usize, a: f64, b: f64| {
        if wrapped(i) {
            wrap_angle(a - b)
        } else {
            a - b
        }
    };
    let left = f(t0 - SMALL / 2.0);
    let right = f(t0 + SMALL / 2.0);
    let n = left.len();
    let mut slope = vec![0.0f64; n];
    for side in [-1.0, 1.0] {
        let pts: Vec<Vec<f64>> = (1..=4).map(|k| f(t0 + side * k as f64 * COARSE)).collect();
        for w in pts.windows(2) {
            for i in 0..n {
                slope[i] = slope[i].max(diff(i, w[1][i], w[0][i]).abs() / COARSE);
            }
        }
        // The nearest coarse interval that does not contain t0.
        let near = f(t0 + side * SMALL);
        for i in 0..n {
            let d = diff(i, pts[0][i], near[i]).abs() / (COARSE - SMALL);
            slope[i] = slope[i].max(d);
        }
    }
    for i in 0..n {
        let change = diff(i, right[i], left[i]).abs();
        let allowed = 4.0 * SMALL * slope[i] + 1e-10;
        if change.is_nan() || change > allowed {
            return Err(Discontinuity {
                time: t0,
                component: i,
                change,
                allowed,
            });
        }
    }
    Ok(())
}

/// Task-space components: pose, velocity, acceleration (9 values).
pub fn task(program: &Program) -> impl Fn(f64) -> Vec<f64> + '_ {
    move |t| {
        let s = program.sample(t);
        s.pose
            .iter()
            .chain(s.velocity.iter())
            .chain(s.acceleration.iter())
            .copied()
            .collect()
    }
}

/// Joint-space components: q, qdot, qddot (12 values; the first 4 are angles).
pub fn joints<'a>(program: &'a Program, model: &'a Model) -> impl Fn(f64) -> Vec<f64> + 'a {
    move |t| {
        let mut data = Data::new();
        let s = program.sample(t);
        match s.joint_space(model, &mut data) {
            Ok(j) => {
                j.q.iter()
                    .chain(j.qdot.iter())
                    .chain(j.qddot.iter())
                    .copied()
                    .collect()
            }
            // An unreachable pose shows as NaN, which fails every comparison.
            Err(_) => vec![f64::NAN; 12],
        }
    }
}

/// The instants to check in a program: every join, every blend end inside a shape, and a
/// uniform grid of spacing `grid` [s].
pub fn check_points(program: &Program, grid: f64) -> Vec<f64> {
    let mut t: Vec<f64> = program.joins().iter().map(|j| j.time).collect();
    for s in program.segments() {
        if let Some(b) = s.breakpoints() {
            t.extend(b);
        }
    }
    let n = (program.duration() / grid) as usize;
    t.extend((1..n).map(|k| k as f64 * grid));
    t
}

/// Checks task- and joint-space continuity (C2: position, velocity, acceleration) at
/// every check point of the program.
pub fn assert_c2(program: &Program, model: &Model, grid: f64) {
    let task = task(program);
    let joints = joints(program, model);
    for t in check_points(program, grid) {
        if let Err(d) = continuous_at(&task, &|_| false, t) {
            panic!("task space not C2: {d:?}\n{program}");
        }
        if let Err(d) = continuous_at(&joints, &|i| i < 4, t) {
            panic!("joint space not C2: {d:?}\n{program}");
        }
    }
}
