//! Issue 15: `Ldlt3` refuses every matrix with a pivot that is not strictly positive,
//! including an exactly zero last pivot (a singular matrix whose first two leading minors are
//! fine), where 1 / 0 = inf would otherwise pass for a factor and the solve return inf/NaN.

use dualv_model::spd::Ldlt3;
use dualv_model::TaskMatrix;

#[test]
fn issue_15_a_zero_pivot_anywhere_is_refused() {
    let singular = [
        TaskMatrix::from_diagonal(&nalgebra::Vector3::new(0.0, 1.0, 1.0)),
        TaskMatrix::from_diagonal(&nalgebra::Vector3::new(1.0, 0.0, 1.0)),
        TaskMatrix::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 0.0)),
        // Rank 2 with the null vector (1, 1, -1): pivots 2, 1.5, 0 exactly.
        TaskMatrix::new(2.0, 1.0, 3.0, 1.0, 2.0, 3.0, 3.0, 3.0, 6.0),
    ];
    for a in &singular {
        assert!(Ldlt3::new(a).is_none(), "{a}");
        assert!(a.cholesky().is_none(), "{a}");
    }
}
