//! The config file: defaults, the example config, and errors that name the field.

use std::path::Path;

use dualv_runtime::config::{Config, Direction};

const DRIVES: &str = r#"
[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0

[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
direction = "negative"

[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0

[[drive]]
counts_per_rev = 1048576
rated_torque = 127.0
torque_limit = 127.0
"#;

fn parse(text: &str) -> Result<Config, String> {
    Config::from_toml_str(text, Path::new(".")).map_err(|e| {
        let shown = e.to_string();
        assert!(shown.contains(&e.field), "{shown}");
        e.field
    })
}

#[test]
fn minimal_config_takes_the_documented_defaults() {
    let c = parse(DRIVES).unwrap();
    assert_eq!(c.backend, "sim");
    assert_eq!(c.cycle.period_us, 100.0);
    assert_eq!(c.drive[1].direction, Direction::Negative);
    assert_eq!(c.drive[2].name, "q3");
    assert_eq!(c.drive[0].gear_ratio, 1.0);
    assert_eq!(c.sim.delay_cycles, 1);
    assert!(c.sim.encoder_quantisation && c.sim.torque_quantisation);
}

#[test]
fn the_example_config_of_the_dual_v_is_valid() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("config/dual-v.toml");
    let c = Config::load(&path).unwrap();
    assert_eq!(c.drive.len(), 4);
}

/// A malformed config: each error names the field, 1-based drive index included.
#[test]
fn malformed_config_errors_name_the_field() {
    let third = |from: &str, to: &str| {
        let mut parts: Vec<String> = DRIVES.split("[[drive]]").map(str::to_string).collect();
        parts[3] = parts[3].replacen(from, to, 1);
        parts.join("[[drive]]")
    };
    let cases = [
        (
            third("counts_per_rev = 1048576", "counts_per_rev = -5"),
            "drive[3].counts_per_rev",
        ),
        (
            third("counts_per_rev = 1048576", "counts_per_rev = \"many\""),
            "drive[3].counts_per_rev",
        ),
        (third("rated_torque = 127.0\n", ""), "drive[3].rated_torque"),
        (
            third(
                "torque_limit = 127.0",
                "torque_limit = 127.0\ndirection = \"backwards\"",
            ),
            "drive[3].direction",
        ),
        (
            third("torque_limit = 127.0", "torque_limit = 127.0\ngear = 2"),
            "drive[3].gear",
        ),
        (
            third("torque_limit = 127.0", "torque_limit = 0.0"),
            "drive[3].torque_limit",
        ),
        (
            format!("[cycle]\npriority = 120\n{DRIVES}"),
            "cycle.priority",
        ),
        (
            format!("[cycle]\nperiod_us = \"fast\"\n{DRIVES}"),
            "cycle.period_us",
        ),
        (format!("backend = \"ethercat\"\n{DRIVES}"), "backend"),
        // Issue 12 item 14: counts that come from the config are bounded.
        (
            format!("[cycle]\nperiod_us = 1e-14\n{DRIVES}"),
            "cycle.period_us",
        ),
        (
            format!("[sim]\nplant_step = 1e-20\n{DRIVES}"),
            "sim.plant_step",
        ),
        (
            format!("[sim]\ndelay_cycles = 1000000000000\n{DRIVES}"),
            "sim.delay_cycles",
        ),
        (
            format!("[safety]\nfollowing_error = -1\n{DRIVES}"),
            "safety.following_error",
        ),
        (
            format!("[sim.inject]\nnever_enable = 7\n{DRIVES}"),
            "sim.inject.never_enable",
        ),
        (
            DRIVES.rsplit_once("[[drive]]").unwrap().0.to_string(),
            "drive",
        ),
    ];
    for (text, field) in cases {
        match parse(&text) {
            Ok(_) => panic!("accepted a config with a bad {field}"),
            Err(named) => assert_eq!(named, field, "for\n{text}"),
        }
    }
}

/// `backend = "ethercat"`: refused by a runtime built without the feature, saying so;
/// with it, refused without an `[ethercat]` section and accepted with one.
#[test]
fn the_ethercat_backend_needs_the_feature_and_its_section() {
    let message =
        |text: &str| Config::from_toml_str(text, Path::new(".")).map_err(|e| e.to_string());
    let bare = format!("backend = \"ethercat\"\n{DRIVES}");
    let mut section = String::from("\n[ethercat]\ninterface = \"eth1\"\n");
    for position in 0..4 {
        section += &format!(
            "[[ethercat.drive]]\nposition = {position}\nvendor_id = 1\nproduct_code = 2\n"
        );
    }
    let with_section =
        format!("backend = \"ethercat\"\n[cycle]\nperiod_us = 250.0\n{DRIVES}{section}");
    if cfg!(feature = "ethercat") {
        let refused = message(&bare).unwrap_err();
        assert!(refused.contains("needs an [ethercat] section"), "{refused}");
        assert_eq!(message(&with_section).unwrap().backend, "ethercat");
    } else {
        for text in [&bare, &with_section] {
            let refused = message(text).unwrap_err();
            assert!(refused.contains("built without it"), "{refused}");
        }
    }
}
