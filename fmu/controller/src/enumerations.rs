//! DualVController's Enumeration types: the items of Timing and Feedforward (also the
//! values of timing_code) and their declarations for the XML.

use dualv_fmi2::Enumeration;

/// Items of the Timing enumeration (and values of timing_code).
pub mod timing {
    /// lambda affine in t (the paper's eq. 9-11).
    pub const CLASSICAL: i32 = 1;
    /// The paper's trapezoidal velocity profile (eq. 16).
    pub const TRAPEZOID: i32 = 2;
    /// The jerk-continuous (C3) trapezoid.
    pub const TRAPEZOID_C3: i32 = 3;
}

/// Items of the Feedforward enumeration.
pub mod feedforward {
    /// PD only.
    pub const NONE: i32 = 1;
    /// The paper's model tau_1 + tau_2 + tau_3 (eq. 3).
    pub const PAPER: i32 = 2;
    /// The paper's model without tau_3.
    pub const PAPER_NO_TAU3: i32 = 3;
    /// The exact rigid-body model.
    pub const EXACT: i32 = 4;
}

/// The Enumeration types of the variable table.
pub const ENUMERATIONS: &[Enumeration] = &[
    Enumeration {
        name: "Timing",
        description: "Time law lambda(t) of the closed shapes",
        items: &[
            ("classical", timing::CLASSICAL, "lambda affine in t (eq. 9-11): jumps in velocity and acceleration at the shape ends"),
            ("trapezoid", timing::TRAPEZOID, "Trapezoidal velocity profile of lambda (eq. 16): C2"),
            ("trapezoid_c3", timing::TRAPEZOID_C3, "Jerk-continuous trapezoid: C3"),
        ],
    },
    Enumeration {
        name: "Feedforward",
        description: "Model of the feedforward torque",
        items: &[
            ("none", feedforward::NONE, "PD only"),
            ("paper", feedforward::PAPER, "The paper's model tau_1 + tau_2 + tau_3 (eq. 3)"),
            ("paper_no_tau3", feedforward::PAPER_NO_TAU3, "The paper's model without tau_3 (two-mass couplers)"),
            ("exact", feedforward::EXACT, "The exact rigid-body model, minimum-norm distribution"),
        ],
    },
];
