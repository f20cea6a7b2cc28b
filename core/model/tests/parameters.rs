//! Parameter sets: the shipped file is the default Dual-V, loading round-trips, and every
//! non-physical value is refused with the field's name.

use dualv_formats::ModelFiles;
use dualv_model::{Error, Model, ParamField};

const SHIPPED: &str = include_str!("../params/dual_v.toml");

/// A way to spoil a valid value, and the message that must say what is wrong.
type Spoiler = (fn(&mut Model), &'static str);

#[test]
fn shipped_parameter_file_is_the_default_dual_v() {
    assert_eq!(Model::from_toml_str(SHIPPED).unwrap(), Model::dual_v());
}

#[test]
fn toml_and_json_round_trip() {
    let model = Model::dual_v();
    assert_eq!(
        Model::from_toml_str(&model.to_toml_string()).unwrap(),
        model
    );
    let json = serde_json::to_string(&model).unwrap();
    assert_eq!(Model::from_json_str(&json).unwrap(), model);
}

#[test]
fn non_physical_values_name_their_field() {
    let cases: [Spoiler; 6] = [
        (
            |m| m.chains[2].crank.length = -0.1,
            "chains[2].crank.length: expected finite and > 0 but was -0.1",
        ),
        (
            |m| m.chains[0].coupler.mass = 0.0,
            "chains[0].coupler.mass: expected finite and > 0 but was 0",
        ),
        (
            |m| m.chains[3].coupler.inertia = -1e-3,
            "chains[3].coupler.inertia: expected finite and >= 0 but was -0.001",
        ),
        (
            |m| m.plate.mass = f64::NAN,
            "plate.mass: expected finite and > 0 but was NaN",
        ),
        (
            |m| m.drive.torque_limit = 0.0,
            "drive.torque_limit: expected finite and > 0 but was 0",
        ),
        (
            |m| m.home = [0.5, 0.0, 0.0],
            "home: the home pose is out of reach of chain 1",
        ),
    ];
    for (spoil, message) in cases {
        let mut model = Model::dual_v();
        spoil(&mut model);
        let err = model.validate().unwrap_err();
        assert_eq!(err.to_string(), message);
        // The same refusal through the loader.
        let loaded = Model::from_toml_str(&model.to_toml_string()).unwrap_err();
        assert!(loaded.to_string().contains(message), "{loaded}");
    }
}

#[test]
fn structured_error_fields_are_available_to_callers() {
    let mut model = Model::dual_v();
    model.chains[1].crank.inertia = -2.0;
    assert!(matches!(
        model.validate(),
        Err(Error::InvalidParameter {
            field: ParamField::CrankInertia,
            chain: Some(1),
            ..
        })
    ));
}

#[test]
fn syntax_errors_and_unknown_fields_say_where() {
    let typo = SHIPPED.replacen("torque_limit", "torque_limt", 1);
    let err = Model::from_toml_str(&typo).unwrap_err().to_string();
    assert!(err.contains("torque_limt") && err.contains("line"), "{err}");
    let err = Model::from_json_str("{\"chains\": 3}")
        .unwrap_err()
        .to_string();
    assert!(err.contains("json") && err.contains("line 1"), "{err}");
    let err = Model::load("/nonexistent/dual_v.toml")
        .unwrap_err()
        .to_string();
    assert!(err.contains("/nonexistent/dual_v.toml"), "{err}");
}

/// Issue 15: the coupler's centre of mass may lie anywhere on the coupler, its tip included
/// (a mass concentrated at the plate joint), and not beyond it: the bound is inclusive, and
/// the error names the chain, the value and the requirement.
#[test]
fn issue_15_coupler_com_may_reach_the_tip_but_not_beyond() {
    let mut model = Model::dual_v();
    model.chains[1].coupler.com = model.chains[1].coupler.length;
    assert_eq!(model.validate(), Ok(()));
    let beyond = model.chains[1].coupler.length * 1.001;
    model.chains[1].coupler.com = beyond;
    assert_eq!(
        model.validate(),
        Err(Error::InvalidParameter {
            field: ParamField::CouplerCom,
            chain: Some(1),
            value: beyond,
            requirement: dualv_model::Requirement::AtMostCouplerLength,
        })
    );
}

/// Issue 15: a non-finite base, attachment, gravity or home is refused as not finite, with
/// its field and chain named, before anything is computed from it (gravity is used by no
/// other check, so only this one can refuse it).
/// A way to make a vector entry non-finite, and the field and chain the refusal must name.
type NonFinite = (fn(&mut Model), ParamField, Option<usize>);

#[test]
fn issue_15_non_finite_vectors_are_refused_by_name() {
    let cases: [NonFinite; 5] = [
        (
            |m| m.chains[2].base[1] = f64::NAN,
            ParamField::Base,
            Some(2),
        ),
        (
            |m| m.chains[0].attachment[0] = f64::INFINITY,
            ParamField::Attachment,
            Some(0),
        ),
        (|m| m.gravity[0] = f64::NAN, ParamField::Gravity, None),
        (
            |m| m.gravity[1] = f64::NEG_INFINITY,
            ParamField::Gravity,
            None,
        ),
        (|m| m.home[2] = f64::NAN, ParamField::Home, None),
    ];
    for (spoil, expected_field, expected_chain) in cases {
        let mut model = Model::dual_v();
        spoil(&mut model);
        match model.validate() {
            Err(Error::InvalidParameter {
                field,
                chain,
                value,
                requirement: dualv_model::Requirement::Finite,
            }) => {
                assert_eq!((field, chain), (expected_field, expected_chain));
                assert!(!value.is_finite());
            }
            other => panic!("{expected_field:?}: expected a Finite refusal, got {other:?}"),
        }
    }
}
