//! DualVPlant's trajectory, through its built binary, against a reference computed here by a
//! different integrator (issue 15: the plant was only ever compared with
//! `dualv_model::simulation::integrate`, which runs the same RK4 code). The reference is the
//! fifth-order Dormand-Prince formula at a step 64 times smaller than the FMU's, written out
//! below from its Butcher tableau; it shares with the FMU only the model's acceleration
//! Xddot = f(X, Xdot, tau). The FMU's classical RK4 must then converge to it at fourth order:
//! halving max_step divides the error by about 2^4 = 16.

use std::path::Path;

use dualv_fmi2::conformance::parse;
use dualv_fmi2::importer::{cdylib_path, Binary, Slave};
use dualv_model::dynamics::forward_dynamics;
use dualv_model::{Data, Joints, Model, Pose};

const OK: i32 = 0;
const TAU: [u32; 4] = [1, 2, 3, 4];
const X: [u32; 3] = [31, 32, 33];
const XDOT: [u32; 3] = [41, 42, 43];
const VISCOUS_FRICTION: u32 = 111;
const COULOMB_FRICTION: u32 = 112;
const COULOMB_SMOOTHING: u32 = 113;
const ROTOR_INERTIA: u32 = 114;
const MAX_STEP: u32 = 120;

/// Drive parameters set in the FMU and in the reference model alike: friction and a rotor
/// on, so that they are part of what is compared. The Coulomb smoothing is wide enough for
/// the dynamics to stay smooth at the FMU's coarse steps (a fourth-order rate needs it).
const VISCOUS: f64 = 0.3;
const COULOMB: f64 = 0.4;
const SMOOTHING: f64 = 2.0;
const ROTOR: f64 = 0.002;

/// Communication step [s] and number of steps: 0.2 s of motion.
const STEP: f64 = 4e-3;
const STEPS: usize = 50;

/// A torque that changes every communication step, as a controller's does.
fn torque(n: usize) -> [f64; 4] {
    let t = n as f64 * STEP;
    [
        3.0 * (9.0 * t).sin(),
        -1.5 + 2.0 * t,
        2.0 * (5.0 * t).cos(),
        1.0 - 2.5 * (7.0 * t).sin(),
    ]
}

/// (X, Xdot) after each communication step, from the FMU with internal step `max_step`.
fn fmu_trajectory(max_step: f64) -> Vec<[f64; 6]> {
    let bin = Binary::load(&cdylib_path("dualv_plant_fmu"))
        .unwrap_or_else(|e| panic!("{e} (build it with cargo build -p dualv-plant-fmu)"));
    let xml =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("modelDescription.xml"))
            .unwrap();
    let s: Slave<'_> = bin.instantiate("plant", &parse(&xml).unwrap().guid, None, false);
    assert!(!s.c.is_null());
    assert_eq!(s.setup(0.0, None), OK);
    assert_eq!(s.enter(), OK);
    let parameters = [
        (VISCOUS_FRICTION, VISCOUS),
        (COULOMB_FRICTION, COULOMB),
        (COULOMB_SMOOTHING, SMOOTHING),
        (ROTOR_INERTIA, ROTOR),
        (MAX_STEP, max_step),
    ];
    for (vr, value) in parameters {
        assert_eq!(s.set_real(&[vr], &[value]), OK, "{}", s.last_message());
    }
    assert_eq!(s.exit(), OK, "{}", s.last_message());
    let mut out = Vec::with_capacity(STEPS);
    for n in 0..STEPS {
        assert_eq!(s.set_real(&TAU, &torque(n)), OK);
        assert_eq!(s.step(n as f64 * STEP, STEP), OK, "{}", s.last_message());
        let (status, x) = s.get_real(&X);
        assert_eq!(status, OK);
        let (status, xdot) = s.get_real(&XDOT);
        assert_eq!(status, OK);
        out.push([x[0], x[1], x[2], xdot[0], xdot[1], xdot[2]]);
    }
    out
}

fn reference_model() -> Model {
    let mut model = Model::dual_v();
    model.drive.viscous_friction = VISCOUS;
    model.drive.coulomb_friction = COULOMB;
    model.drive.coulomb_smoothing = SMOOTHING;
    model.drive.rotor_inertia = ROTOR;
    model
}

/// d/dt (X, Xdot) = (Xdot, f(X, Xdot, tau)).
fn derivative(model: &Model, data: &mut Data, y: &[f64; 6], tau: &Joints) -> [f64; 6] {
    let (x, xdot) = (Pose::new(y[0], y[1], y[2]), Pose::new(y[3], y[4], y[5]));
    data.update_motion(model, &x, &xdot).unwrap();
    let a = forward_dynamics(model, data, tau).unwrap();
    [y[3], y[4], y[5], a[0], a[1], a[2]]
}

/// Dormand-Prince 5(4): the nodes' coefficients a_ij (rows 2 to 6) and the fifth-order
/// weights b_i (its seventh stage, only used for the error estimate, is not needed here).
const DP_A: [&[f64]; 5] = [
    &[1.0 / 5.0],
    &[3.0 / 40.0, 9.0 / 40.0],
    &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
    &[
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ],
    &[
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ],
];
const DP_B: [f64; 6] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
];

/// One fifth-order Dormand-Prince step of length h (the system is autonomous: the torque is
/// held over the step).
fn dormand_prince_step(
    model: &Model,
    data: &mut Data,
    y: &[f64; 6],
    tau: &Joints,
    h: f64,
) -> [f64; 6] {
    let mut k = [[0.0; 6]; 6];
    k[0] = derivative(model, data, y, tau);
    for (stage, row) in DP_A.iter().enumerate() {
        let mut node = *y;
        for (j, a) in row.iter().enumerate() {
            for (n, kj) in node.iter_mut().zip(k[j]) {
                *n += h * a * kj;
            }
        }
        k[stage + 1] = derivative(model, data, &node, tau);
    }
    let mut next = *y;
    for (b, ki) in DP_B.iter().zip(k) {
        for (n, kij) in next.iter_mut().zip(ki) {
            *n += h * b * kij;
        }
    }
    next
}

/// (X, Xdot) after each communication step, from rest at the home pose, with `per_step`
/// Dormand-Prince steps per communication step.
fn reference_trajectory(per_step: usize) -> Vec<[f64; 6]> {
    let model = reference_model();
    let mut data = Data::new();
    let mut y = [0.0; 6];
    let h = STEP / per_step as f64;
    let mut out = Vec::with_capacity(STEPS);
    for n in 0..STEPS {
        let tau = Joints::from(torque(n));
        for _ in 0..per_step {
            y = dormand_prince_step(&model, &mut data, &y, &tau, h);
        }
        out.push(y);
    }
    out
}

/// The largest difference over the run, in each of X and Xdot (max norm).
fn largest_error(a: &[[f64; 6]], b: &[[f64; 6]]) -> [f64; 2] {
    let mut e = [0.0f64; 2];
    for (sa, sb) in a.iter().zip(b) {
        for i in 0..6 {
            e[i / 3] = e[i / 3].max((sa[i] - sb[i]).abs());
        }
    }
    e
}

#[test]
fn issue_15_plant_converges_at_fourth_order_to_an_independent_reference() {
    let reference = reference_trajectory(64);
    // The reference itself is converged: at half its step it moves by far less than the
    // FMU's errors measured against it.
    let reference_check = largest_error(&reference, &reference_trajectory(32));
    let coarse = largest_error(&fmu_trajectory(STEP), &reference);
    let fine = largest_error(&fmu_trajectory(STEP / 2.0), &reference);
    let moved = reference.last().unwrap();
    assert!(
        moved[..3].iter().any(|x| x.abs() > 0.02),
        "the plate must move well away from home: {moved:?}"
    );
    for (i, what) in ["X", "Xdot"].iter().enumerate() {
        assert!(
            reference_check[i] < 1e-3 * fine[i],
            "{what}: reference not converged ({:e}) against the FMU's error {:e}",
            reference_check[i],
            fine[i]
        );
        let ratio = coarse[i] / fine[i];
        assert!(
            (12.0..21.0).contains(&ratio),
            "{what}: halving max_step divided the error by {ratio} (expected about 16 for \
             RK4): {:e} at {STEP} s, {:e} at {} s",
            coarse[i],
            fine[i],
            STEP / 2.0
        );
        // And the FMU at its coarse step is already close: the errors are the integrator's,
        // not a different plant's.
        assert!(
            coarse[i] < 1e-6,
            "{what}: error {:e} at max_step {STEP} s",
            coarse[i]
        );
    }
}
