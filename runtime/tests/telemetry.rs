//! Telemetry through the ring and the logger thread: every record reaches the CSV (in the
//! harness's layout), the last one is the stop, the statistics file says so.

mod common;

use std::sync::atomic::AtomicBool;

use dualv_runtime::config::Config;
use dualv_runtime::session::{run_session, ClockKind, Options};
use dualv_runtime::telemetry::csv::COLUMNS;

fn session(dir: &std::path::Path, extra: &str) -> (dualv_runtime::session::Report, String, String) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("short.toml"), common::SHORT_PROGRAM).unwrap();
    let text = format!(
        "[controller]\nprogram = \"short.toml\"\n[telemetry]\ncsv = \"run.csv\"\nstats = \"stats.json\"\n{extra}\n{}",
        common::DRIVES
    );
    let config = Config::from_toml_str(&text, dir).unwrap();
    let options = Options {
        clock: ClockKind::Virtual,
        program: None,
        require_rt: false,
    };
    let report = run_session(&config, &options, &AtomicBool::new(false)).unwrap();
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let stats = std::fs::read_to_string(dir.join("stats.json")).unwrap();
    (report, csv, stats)
}

#[test]
fn every_record_reaches_the_log_and_the_last_is_the_stop() {
    let dir = std::env::temp_dir().join(format!("dualv-drive-telemetry-{}", std::process::id()));
    // A ring of 8 records: the virtual-time cycle outruns the logger, and must wait for
    // it rather than lose records.
    let (report, csv, stats) = session(
        &dir,
        "ring = 8\n[sim.inject]\nnan_position = { drive = 1, at = 0.2 }",
    );
    assert_eq!(report.outcome.stop.kind(), "non_finite_position");
    assert_eq!(report.outcome.dropped, 0);
    assert_eq!(report.logged, report.outcome.cycles);
    assert!(report.last_record_is_stop);
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    let names: Vec<&str> = header.split(',').collect();
    assert_eq!(names[0], "\"time\"");
    assert_eq!(names.len(), COLUMNS.len() + 1);
    assert_eq!(
        names[1..]
            .iter()
            .map(|n| n.trim_matches('"'))
            .collect::<Vec<_>>(),
        COLUMNS
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len() as u64, report.outcome.cycles);
    for (k, row) in rows.iter().enumerate() {
        let fields: Vec<&str> = row.split(',').collect();
        assert_eq!(fields.len(), names.len(), "row {k}");
        assert_eq!(fields[1], k.to_string(), "cycle column of row {k}");
        let stop = fields[names.len() - 1];
        assert_eq!(stop != "0", k == rows.len() - 1, "stop column of row {k}");
    }
    // Code 5: non_finite_position in StopReason::KINDS.
    assert!(rows.last().unwrap().ends_with(",5"));
    assert!(
        stats.contains("\"stop\": \"non_finite_position\""),
        "{stats}"
    );
    assert!(stats.contains("\"p999\""), "{stats}");
    let parsed: serde_json::Value = serde_json::from_str(&stats).unwrap();
    assert_eq!(parsed["cycles"], report.outcome.cycles);
    assert_eq!(parsed["latency_ns"]["count"], report.outcome.cycles);
    std::fs::remove_dir_all(&dir).ok();
}
