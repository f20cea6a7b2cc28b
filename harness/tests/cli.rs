//! The command line as a new user meets it (issue 12, items 12 and 13): the exit status,
//! the FMUs' messages in the summary, `--log` levels, negative numbers, `--input`.
mod common;

use std::path::Path;
use std::process::{Command, Output};

fn harness(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dualv-harness"))
        .args(args)
        .current_dir(cwd)
        .output()
        .unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn issue_12_negative_numbers_are_values_not_flags() {
    let dir = tempfile::tempdir().unwrap();
    let lag = common::lag_folder(dir.path());
    let out = harness(
        &[
            "run",
            lag.to_str().unwrap(),
            "--step",
            "-0.001",
            "--no-progress",
        ],
        dir.path(),
    );
    let stderr = text(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("the step size must be positive but was -0.001"),
        "{stderr}"
    );
    // A negative start value through --set reaches the FMU.
    let out = harness(
        &[
            "run",
            lag.to_str().unwrap(),
            "--set",
            "u=-1",
            "--start-time",
            "-1",
            "--stop-time",
            "0",
            "--step",
            "0.5",
            "--no-progress",
            "--csv",
            "out.csv",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("-1,"), "{csv}");
}

#[test]
fn issue_12_an_early_end_fails_and_the_fmus_messages_are_shown() {
    let dir = tempfile::tempdir().unwrap();
    let lag = common::lag_folder(dir.path());
    let args = [
        "run",
        lag.to_str().unwrap(),
        "--set",
        "discard_at=0.5",
        "--stop-time",
        "1",
        "--step",
        "0.1",
        "--no-progress",
    ];
    let out = harness(&args, dir.path());
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(!out.status.success(), "{stdout}{stderr}");
    assert!(
        stdout.contains("[LinearLag] fmi2Warning logStatusWarning: discard_at reached"),
        "{stdout}"
    );
    assert!(
        stdout.contains("t = 0 .. 0.5 s (0.5 s simulated of 1 s)"),
        "{stdout}"
    );
    assert!(
        stderr.contains("terminated the simulation at t = 0.5 s, before the stop time 1 s"),
        "{stderr}"
    );
    // The same run to its end succeeds.
    let mut whole = args;
    whole[5] = "0.5";
    let out = harness(&whole, dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn issue_12_log_levels_filter_what_is_echoed() {
    let dir = tempfile::tempdir().unwrap();
    let lag = common::lag_folder(dir.path());
    let run = |level: &str| {
        // A bare --log before the path does not take the path as its level.
        let args = [
            "run",
            level,
            lag.to_str().unwrap(),
            "--set",
            "discard_at=0.5",
            "--no-progress",
        ];
        text(&harness(&args, dir.path()).stderr)
    };
    let warning = "[LinearLag] fmi2Warning logStatusWarning: discard_at reached";
    assert!(run("--log=warning").contains(warning));
    assert!(run("--log").contains(warning));
    assert!(!run("--log=error").contains(warning));
}

#[test]
fn issue_12_an_input_file_drives_the_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let gain = common::gain_folder(dir.path());
    std::fs::write(dir.path().join("in.csv"), "\"time\",\"u\"\n0,-1\n1,1\n").unwrap();
    let out = harness(
        &[
            "run",
            gain.to_str().unwrap(),
            "--input",
            "in.csv",
            "--stop-time",
            "1",
            "--step",
            "0.25",
            "-o",
            "y,positive",
            "--csv",
            "out.csv",
            "--no-progress",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 5);
    for row in rows {
        let t: f64 = row[0].parse().unwrap();
        let y: f64 = row[1].parse().unwrap();
        // y = d u with d = 2, u interpolated from -1 at 0 to 1 at 1, set before y is read.
        let u = -1.0 + 2.0 * t;
        assert!((y - 2.0 * u).abs() < 1e-12, "t = {t}: y = {y}");
        assert_eq!(row[2], if y > 0.0 { "True" } else { "False" }, "t = {t}");
    }
}

/// `run LAG --step 0.01 --no-progress` to `stop` [s] with `extra` arguments, in `dir`.
fn run_lag_to(dir: &Path, stop: &str, extra: &[&str]) -> Output {
    let lag = common::lag_folder(dir);
    let mut args = vec!["run", lag.to_str().unwrap(), "--stop-time", stop];
    args.extend_from_slice(&["--step", "0.01", "--no-progress"]);
    args.extend_from_slice(extra);
    harness(&args, dir)
}

/// [`run_lag_to`] 1 s.
fn run_lag(dir: &Path, extra: &[&str]) -> Output {
    run_lag_to(dir, "1", extra)
}

/// Issue 15: a clean run prints its summary and nothing about FMU messages or errors; a
/// run whose FMU warns at each of its last steps lists them without an "and more"; one that
/// warns at more steps than the summary keeps (100 per FMU) counts the rest.
#[test]
fn issue_15_the_summary_shows_the_fmus_messages_only_when_there_are_some() {
    let dir = tempfile::tempdir().unwrap();
    let clean = run_lag(dir.path(), &[]);
    let (stdout, stderr) = (text(&clean.stdout), text(&clean.stderr));
    assert!(clean.status.success(), "{stdout}{stderr}");
    assert!(stdout.contains("100 steps of 0.01 s"), "{stdout}");
    assert!(!stdout.contains("the FMUs logged"), "{stdout}");
    assert!(!stderr.contains("error"), "{stderr}");

    let few = run_lag(dir.path(), &["--set", "warn_from=0.975"]);
    let stdout = text(&few.stdout);
    assert!(few.status.success(), "warnings do not fail a run: {stdout}");
    assert!(
        stdout.contains("the FMUs logged 3 warnings and 0 errors:"),
        "{stdout}"
    );
    assert!(!stdout.contains("... and"), "{stdout}");

    let many = run_lag_to(dir.path(), "1.5", &["--set", "warn_from=0"]);
    let stdout = text(&many.stdout);
    assert!(
        stdout.contains("the FMUs logged 150 warnings and 0 errors:"),
        "{stdout}"
    );
    let listed = stdout
        .lines()
        .filter(|l| l.starts_with("  [LinearLag]"))
        .count();
    assert!(listed > 0 && listed < 150, "{listed} listed:\n{stdout}");
    assert!(
        stdout.contains(&format!("  ... and {} more", 150 - listed)),
        "{stdout}"
    );
}

/// Issue 15: `-o` records the chosen outputs only; without it every output is recorded.
#[test]
fn issue_15_outputs_are_the_chosen_ones_or_all() {
    let dir = tempfile::tempdir().unwrap();
    let header = |extra: &[&str]| {
        let out = run_lag(dir.path(), &[&["--csv", "out.csv"], extra].concat());
        assert!(out.status.success(), "{}", text(&out.stderr));
        let csv = std::fs::read_to_string(dir.path().join("out.csv")).unwrap();
        csv.lines().next().unwrap().to_string()
    };
    assert_eq!(header(&["-o", "y"]), "\"time\",\"y\"");
    let all = header(&[]);
    assert!(all.starts_with("\"time\",\"y\","), "{all}");
    assert!(all.split(',').count() > 2, "{all}");
}

/// Issue 15: a setting without a name is refused as a usage error, naming the setting.
#[test]
fn issue_15_a_setting_without_a_name_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for setting in [" =1", "=1", "k"] {
        let out = run_lag(dir.path(), &["--set", setting]);
        let stderr = text(&out.stderr);
        assert!(!out.status.success(), "{setting:?} accepted");
        let expected = format!("--set {setting:?}: expected NAME=VALUE");
        assert!(stderr.contains(&expected), "{setting:?}: {stderr}");
    }
}

/// Issue 15: `info` lists a system's components, variables, connections and its
/// Gauss-Seidel order (a lone FMU has neither), and shows the model-structure problems
/// that Co-Simulation does not use as warnings, for `run` as well.
#[test]
fn issue_15_info_describes_the_system_and_warns_of_unused_structure() {
    let dir = tempfile::tempdir().unwrap();
    common::fixture_archives(dir.path());
    let src = common::fixtures().join("ssd");
    std::fs::copy(src.join("lag.ssv"), dir.path().join("lag.ssv")).unwrap();
    std::fs::copy(src.join("feedback.ssd"), dir.path().join("feedback.ssd")).unwrap();
    let out = harness(&["info", "feedback.ssd"], dir.path());
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.starts_with("system Feedback\n"), "{stdout}");
    assert!(stdout.contains("component lag = LinearLag"), "{stdout}");
    assert!(stdout.contains("connection lag.y -> gain.u"), "{stdout}");
    assert!(stdout.contains("Gauss-Seidel order: lag, gain"), "{stdout}");

    let lag = common::lag_folder(&dir.path().join("alone"));
    let out = harness(&["info", lag.to_str().unwrap()], dir.path());
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("component"), "{stdout}");
    assert!(!stdout.contains("Gauss-Seidel order"), "{stdout}");

    // An output left out of <InitialUnknowns>: a warning, not a refusal.
    let xml = common::lag_xml().replacen("      <Unknown index=\"9\"/>\n", "", 1);
    assert_ne!(xml, common::lag_xml());
    let odd = common::fmu_folder(dir.path(), "Odd", &xml, Some("linear_lag"), "LinearLag");
    for command in ["info", "run"] {
        let out = harness(
            &[command, odd.to_str().unwrap(), "--no-progress"]
                [..if command == "info" { 2 } else { 3 }],
            dir.path(),
        );
        let stderr = text(&out.stderr);
        assert!(out.status.success(), "{command}: {stderr}");
        assert!(
            stderr.contains("warning: LinearLag: ModelStructure/InitialUnknowns: variable 9"),
            "{command}: {stderr}"
        );
        assert!(
            stderr.contains("(not used in Co-Simulation; going on)"),
            "{command}: {stderr}"
        );
    }
}

/// Issue 15: an FMU that logs errors while its calls still return fmi2OK (the lag past
/// `error_from`) does not make a clean run: the run reaches its stop time, the summary
/// lists the errors, and the exit status says it failed, naming the count.
#[test]
fn issue_15_errors_an_fmu_logs_fail_a_run_that_reached_its_stop_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_lag(dir.path(), &["--set", "error_from=0.975"]);
    let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
    assert!(!out.status.success(), "{stdout}{stderr}");
    assert!(
        stdout.contains("t = 0 .. 1 s (1 s simulated of 1 s)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("the FMUs logged 0 warnings and 3 errors:"),
        "{stdout}"
    );
    assert!(stdout.contains("past error_from"), "{stdout}");
    assert!(
        stderr.contains("error: the FMUs reported 3 errors (listed above)"),
        "{stderr}"
    );
}
