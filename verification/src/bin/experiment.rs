//! The paper's experiment (Section V) in closed loop against the simulated Dual-V, in both
//! timings: writes one CSV per run and prints a side-by-side summary.
//!
//! `cargo run --release -p dualv-verification --bin dualv-experiment -- --out out`

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

use clap::Parser;
use dualv_control::{ControllerConfig, Feedforward};
use dualv_model::Model;
use dualv_trajectory::{Program, Timing};
use dualv_verification::{simulate, summarize, Record, RunOptions, Summary};

#[derive(Parser)]
#[command(about = "Closed-loop reference experiment of the Dual-V, classical vs proposed timing")]
struct Args {
    /// Folder for the CSV files.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Blend time of the proposed timing [s].
    #[arg(long, default_value_t = 0.1)]
    blend_time: f64,
    /// Feedforward: none, paper, paper_no_tau3 or exact.
    #[arg(long, default_value = "paper")]
    feedforward: String,
    /// Turn the internal-force projection off.
    #[arg(long)]
    no_projection: bool,
}

fn feedforward(name: &str) -> Result<Feedforward, String> {
    match name {
        "none" => Ok(Feedforward::None),
        "paper" => Ok(Feedforward::Paper),
        "paper_no_tau3" => Ok(Feedforward::PaperNoTau3),
        "exact" => Ok(Feedforward::Exact),
        other => Err(format!(
            "--feedforward: expected none, paper, paper_no_tau3 or exact but was {other}"
        )),
    }
}

fn write_csv(path: &PathBuf, records: &[Record]) -> std::io::Result<()> {
    let mut w = BufWriter::new(File::create(path)?);
    writeln!(
        w,
        "time,segment,lambda,X_d[1],X_d[2],X_d[3],X[1],X[2],X[3],tau[1],tau[2],tau[3],tau[4],tau_internal_before,tau_internal_sent"
    )?;
    for r in records {
        write!(w, "{},{},{}", r.time, r.segment, r.lambda)?;
        for v in r.desired.iter().chain(r.actual.iter()).chain(r.torque.iter()) {
            write!(w, ",{v}")?;
        }
        writeln!(w, ",{},{}", r.internal_before, r.internal_sent)?;
    }
    w.flush()
}

fn print_summary(classical: &Summary, proposed: &Summary) {
    let row = |name: &str, c: String, p: String| println!("{name:<42} {c:>14} {p:>14}");
    row("", "classical".into(), "proposed".into());
    row(
        "Cartesian RMS error [um]",
        format!("{:.3}", classical.rms_error * 1e6),
        format!("{:.3}", proposed.rms_error * 1e6),
    );
    row(
        "Cartesian peak error [um]",
        format!("{:.3}", classical.peak_error * 1e6),
        format!("{:.3}", proposed.peak_error * 1e6),
    );
    row(
        "peak rotation error [mrad]",
        format!("{:.4}", classical.peak_rotation_error * 1e3),
        format!("{:.4}", proposed.peak_rotation_error * 1e3),
    );
    for ((name, t, c), (_, _, p)) in classical
        .start_torque_peaks
        .iter()
        .zip(&proposed.start_torque_peaks)
    {
        row(
            &format!("peak |tau| at {name} start (t = {t} s) [N m]"),
            format!("{c:.2}"),
            format!("{p:.2}"),
        );
    }
    row(
        "peak |tau| over the run [N m]",
        format!("{:.2}", classical.peak_torque),
        format!("{:.2}", proposed.peak_torque),
    );
    row(
        "peak internal torque before projection [N m]",
        format!("{:.3e}", classical.peak_internal_before),
        format!("{:.3e}", proposed.peak_internal_before),
    );
    row(
        "peak internal torque sent [N m]",
        format!("{:.3e}", classical.peak_internal_sent),
        format!("{:.3e}", proposed.peak_internal_sent),
    );
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let model = Model::dual_v();
    let mut config = ControllerConfig::for_model(&model)?;
    config.feedforward = feedforward(&args.feedforward)?;
    config.projection = !args.no_projection;
    std::fs::create_dir_all(&args.out)?;
    let mut summaries = Vec::new();
    for (name, timing) in [
        ("classical", Timing::Classical),
        (
            "proposed",
            Timing::Trapezoid {
                blend: args.blend_time,
            },
        ),
    ] {
        let program = Program::reference(timing)?;
        let started = std::time::Instant::now();
        let records = simulate(
            program.clone(),
            model.clone(),
            config,
            &RunOptions::new(model.clone()),
        )?;
        let path = args.out.join(format!("closed_loop_{name}.csv"));
        write_csv(&path, &records)?;
        println!(
            "{name}: {} ticks of {} s simulated in {:.2} s -> {}",
            records.len(),
            config.period,
            started.elapsed().as_secs_f64(),
            path.display()
        );
        summaries.push(summarize(&program, &records));
    }
    println!();
    print_summary(&summaries[0], &summaries[1]);
    Ok(())
}
