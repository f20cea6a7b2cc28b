//! SIGTERM mid-shape: the binary finishes the shape under way, then stops (torque zero,
//! drives disabled), exits 0, and its log's last record is the stop.

mod common;

use std::process::Command;
use std::time::{Duration, Instant};

use common::{DRIVES, SHORT_PROGRAM};

#[test]
fn sigterm_mid_shape_finishes_the_shape_then_stops() {
    let dir = std::env::temp_dir().join(format!("dualv-drive-sigterm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("short.toml"), SHORT_PROGRAM).unwrap();
    // A shared test machine misses deadlines: the watchdog is relaxed here, as it is not
    // what this test checks.
    let config = format!(
        "[cycle]\nmax_overruns = 1000000\nhard_limit_us = 1000000\n\
         [controller]\nprogram = \"short.toml\"\n\
         [telemetry]\ncsv = \"run.csv\"\nstats = \"stats.json\"\n{DRIVES}"
    );
    std::fs::write(dir.join("drive.toml"), config).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_dualv-drive"))
        .args(["run", "--clock", "real", "--config"])
        .arg(dir.join("drive.toml"))
        .spawn()
        .unwrap();
    // The shape runs from 0.35 s to 0.85 s of program time: signal once the log shows
    // the shape under way (past 0.45 s), however fast or slow the machine runs.
    let started = Instant::now();
    let csv_path = dir.join("run.csv");
    loop {
        let text = std::fs::read_to_string(&csv_path).unwrap_or_default();
        let last_full = text.lines().rev().nth(1).unwrap_or("");
        let fields: Vec<f64> = last_full
            .split(',')
            .filter_map(|v| v.parse().ok())
            .collect();
        if fields.len() == 27 && fields[3] == 2.0 && fields[0] > 0.45 {
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the shape never started"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(child.id() as i32),
        nix::sys::signal::Signal::SIGTERM,
    )
    .unwrap();
    let status = child.wait().unwrap();
    let elapsed = started.elapsed();
    assert!(status.success(), "{status}");
    let stats = std::fs::read_to_string(dir.join("stats.json")).unwrap();
    assert!(stats.contains("\"stop\": \"requested\""), "{stats}");
    assert!(stats.contains("\"last_record_is_stop\": true"), "{stats}");
    assert!(stats.contains("\"dropped_records\": 0"), "{stats}");
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let (last, before) = (&rows[rows.len() - 1], &rows[rows.len() - 2]);
    // Columns: time 0, segment 3, tau 8..12, stop 26.
    assert_eq!(last[26], 2.0, "the last record is not the requested stop");
    assert!(rows[..rows.len() - 1].iter().all(|r| r[26] == 0.0));
    assert_eq!(before[3], 2.0, "the stop came during segment {}", before[3]);
    assert_eq!(last[3], 3.0, "it stopped at the rest after the shape");
    assert!((last[0] - 0.85).abs() < 1e-9, "stopped at {} s", last[0]);
    assert_eq!(&last[8..12], &[0.0; 4]);
    assert!(elapsed < Duration::from_secs(60));
    std::fs::remove_dir_all(&dir).ok();
}
