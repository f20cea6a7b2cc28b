//! The transmission measure of `singularity_margins` against the geometry: for each chain,
//! |sin(phi_i - q_i)| from the crank angle of `inverse_kinematics` and the direction from the
//! elbow to the plate tip, computed here from the model's points.
mod common;

use dualv_model::{inverse_kinematics, singularity_margins, Data, Model, Pose};

/// |sin| of the angle between the crank and the coupler of each chain at pose `x`.
fn transmissions_from_geometry(model: &Model, x: &Pose) -> Vec<f64> {
    let q = inverse_kinematics(model, x).unwrap();
    model
        .chains
        .iter()
        .zip(q.iter())
        .map(|(chain, &qi)| {
            let (tip, elbow) = common::tip_and_elbow(chain, x, qi);
            let phi = (tip[1] - elbow[1]).atan2(tip[0] - elbow[0]);
            (phi - qi).sin().abs()
        })
        .collect()
}

/// Issue 15 (`worst_transmission` -> 1.0 survived): off home the four chains transmit
/// differently, and the worst is the smallest of the geometric values.
#[test]
fn issue_15_worst_transmission_is_the_smallest_chain_transmission() {
    let model = Model::dual_v();
    let x = Pose::new(0.03, -0.02, 0.15);
    let mut data = Data::new();
    data.update(&model, &x, &Pose::zeros()).unwrap();
    let margins = singularity_margins(&model, &data);
    let expected = transmissions_from_geometry(&model, &x);
    for (i, (got, want)) in margins.transmission.iter().zip(&expected).enumerate() {
        assert!((got - want).abs() < 1e-12, "chain {i}: {got} vs {want}");
    }
    let smallest = expected.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(
        smallest < 0.99,
        "the pose should not be a best case: {smallest}"
    );
    assert!((margins.worst_transmission() - smallest).abs() < 1e-12);
}
