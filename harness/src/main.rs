//! `dualv-harness`: run an FMI 2.0 CS FMU or an SSP system of them on a fixed grid, write
//! the results as CSV (fmpy's layout) and print a summary.
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use dualv_harness::model_description::Causality;
use dualv_harness::{
    simulate, Algorithm, Error, SimulationOptions, SimulationResult, Status, StopReason, System,
};

#[derive(Parser)]
#[command(
    name = "dualv-harness",
    version,
    about = "A co-simulation master for FMI 2.0 CS FMUs and SSP systems"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    /// Sequential, in the order the direct feedthrough requires.
    GaussSeidel,
    /// Parallel: every component from the outputs at t_n.
    Jacobi,
}

#[derive(Clone, Copy, ValueEnum)]
enum LogLevel {
    /// Every message, with the FMUs' debug logging on.
    All,
    /// fmi2Warning and worse.
    Warning,
    /// fmi2Error and worse.
    Error,
}

#[derive(Subcommand)]
enum Command {
    /// Simulate an FMU (.fmu or folder) or a system (.ssd or .ssp).
    // Negative numbers are values (`--step -0.001` is refused as a step, not as a flag).
    #[command(allow_negative_numbers = true)]
    Run {
        /// The .fmu, extracted FMU folder, .ssd or .ssp.
        path: PathBuf,
        /// Start time [s] (default: the default experiment's, else 0).
        #[arg(long)]
        start_time: Option<f64>,
        /// Stop time [s] (default: the default experiment's, else start + 1).
        #[arg(long)]
        stop_time: Option<f64>,
        /// Communication step [s] (default: the system's, else (stop - start) / 500).
        #[arg(long)]
        step: Option<f64>,
        /// A parameter or start value, NAME=VALUE (component.NAME in a system); repeatable.
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Variables to record (comma-separated or repeated); default: every output.
        #[arg(long = "output", short = 'o', value_delimiter = ',')]
        output: Vec<String>,
        /// Input signals: a CSV in the layout the harness writes ("time", then one column
        /// per unconnected input; Reals interpolated linearly, other types held).
        #[arg(long)]
        input: Option<PathBuf>,
        /// Where to write the CSV (default: <name>_out.csv in the current folder).
        #[arg(long)]
        csv: Option<PathBuf>,
        /// Master algorithm.
        #[arg(long, value_enum, default_value = "gauss-seidel")]
        algorithm: AlgorithmArg,
        /// Look up component FMUs of an .ssd by file name in this folder.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
        /// Print the messages the FMUs log as they come: `--log` (or `--log=all`) every
        /// message with the FMUs' debug logging on, `--log=warning` or `--log=error` only
        /// those. Warnings and errors are listed in the summary either way.
        // `=` required: a bare `--log` never takes the next argument (the PATH) as a level.
        #[arg(
            long,
            value_enum,
            num_args = 0..=1,
            require_equals = true,
            default_missing_value = "all"
        )]
        log: Option<LogLevel>,
        /// No progress bar.
        #[arg(long)]
        no_progress: bool,
    },
    /// Print the components, variables and connections of an FMU or system.
    Info {
        /// The .fmu, extracted FMU folder, .ssd or .ssp.
        path: PathBuf,
        /// Look up component FMUs of an .ssd by file name in this folder.
        #[arg(long)]
        fmu_dir: Option<PathBuf>,
    },
    /// Pack an .ssd and its FMUs into an .ssp archive (FMUs under resources/).
    PackSsp {
        /// The .ssd (its component sources should read resources/<file>.fmu).
        ssd: PathBuf,
        /// Files to store under resources/ (the FMUs, .ssv files); repeatable.
        #[arg(long = "resource", required = true)]
        resources: Vec<PathBuf>,
        /// The .ssp to write.
        #[arg(long, short = 'o')]
        out: PathBuf,
    },
}

/// Prints a line to standard output, ignoring a closed pipe (`| head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

fn split_setting(s: &str) -> Result<(String, String), Error> {
    match s.split_once('=') {
        Some((n, v)) if !n.trim().is_empty() => Ok((n.trim().to_string(), v.to_string())),
        _ => Err(Error::Usage {
            message: format!("--set {s:?}: expected NAME=VALUE"),
        }),
    }
}

/// The options of `run`, apart from the system and the CSV.
struct RunArgs {
    start_time: Option<f64>,
    stop_time: Option<f64>,
    step: Option<f64>,
    output: Vec<String>,
    input: Option<PathBuf>,
    algorithm: AlgorithmArg,
    log: Option<LogLevel>,
    no_progress: bool,
}

impl RunArgs {
    fn options(self) -> SimulationOptions {
        SimulationOptions {
            start_time: self.start_time,
            stop_time: self.stop_time,
            step_size: self.step,
            algorithm: match self.algorithm {
                AlgorithmArg::GaussSeidel => Algorithm::GaussSeidel,
                AlgorithmArg::Jacobi => Algorithm::Jacobi,
            },
            outputs: (!self.output.is_empty()).then_some(self.output),
            input_file: self.input,
            debug_logging: matches!(self.log, Some(LogLevel::All)),
            echo_log: self.log.is_some(),
            echo_level: self.log.map(|l| match l {
                LogLevel::All => Status::Ok,
                LogLevel::Warning => Status::Warning,
                LogLevel::Error => Status::Error,
            }),
            progress: !self.no_progress,
        }
    }
}

/// Prints the summary of a run; true if it reached its stop time and no FMU reported an
/// error (the exit status).
fn summarize(
    system: &System,
    result: &SimulationResult,
    csv: &std::path::Path,
    step_origin: &dualv_harness::ssp::StepOrigin,
) -> bool {
    let grid = &result.grid;
    say!(
        "{}: {} steps of {} s (step from {step_origin}), t = {} .. {} s ({} s simulated of {} s) \
         in {:.3} s wall time: real-time factor {:.1}",
        system.name,
        result.steps,
        grid.step_size,
        grid.start_time,
        result.end_time(),
        result.end_time() - grid.start_time,
        grid.stop_time - grid.start_time,
        result.wall_time.as_secs_f64(),
        result.real_time_factor()
    );
    say!(
        "wrote {} ({} rows, {} variables)",
        csv.display(),
        result.rows(),
        result.names().len()
    );
    if result.warnings + result.errors > 0 {
        say!(
            "the FMUs logged {} warnings and {} errors:",
            result.warnings,
            result.errors
        );
        for m in &result.messages {
            say!("  {m}");
        }
        if result.messages_left_off > 0 {
            say!("  ... and {} more", result.messages_left_off);
        }
    }
    let reached = match &result.stop {
        StopReason::StopTime => true,
        StopReason::Terminated { component, time } => {
            eprintln!(
                "error: {component} terminated the simulation at t = {time} s, before the stop \
                 time {} s; results up to there are in the CSV",
                grid.stop_time
            );
            false
        }
        StopReason::Discarded {
            component, time, ..
        } => {
            eprintln!(
                "error: {component} discarded the step from t = {time} s; results up to \
                 there are in the CSV"
            );
            false
        }
        StopReason::Error(e) => {
            eprintln!("error: {e}\nresults up to the failing step are in the CSV");
            false
        }
    };
    if reached && result.errors > 0 {
        eprintln!(
            "error: the FMUs reported {} errors (listed above)",
            result.errors
        );
    }
    reached && result.errors == 0
}

fn run_command(
    path: PathBuf,
    fmu_dir: Option<PathBuf>,
    set: Vec<String>,
    csv: Option<PathBuf>,
    args: RunArgs,
) -> Result<bool, Error> {
    let mut system = System::open(&path, fmu_dir.as_deref())?;
    warn_structure(&system);
    let settings = set
        .iter()
        .map(|s| split_setting(s))
        .collect::<Result<Vec<_>, _>>()?;
    system.apply_settings(&settings)?;
    let step_origin =
        dualv_harness::ssp::StepOrigin::of_run(args.step, system.default_step_origin.as_ref());
    let result = simulate(&system, &args.options())?;
    let csv = csv.unwrap_or_else(|| PathBuf::from(format!("{}_out.csv", system.name)));
    result.write_csv(&csv)?;
    Ok(summarize(&system, &result, &csv, &step_origin))
}

/// Structure that Co-Simulation does not use never stops a run or `info`: it is shown.
fn warn_structure(system: &System) {
    for w in system.structure_warnings() {
        eprintln!("warning: {w} (not used in Co-Simulation; going on)");
    }
}

fn info_command(path: PathBuf, fmu_dir: Option<PathBuf>) -> Result<bool, Error> {
    let system = System::open(&path, fmu_dir.as_deref())?;
    warn_structure(&system);
    say!("system {}", system.name);
    for c in &system.components {
        let md = &c.fmu.model_description;
        say!(
            "component {} = {} ({}), guid {}",
            c.name,
            md.model_name,
            c.fmu.origin.display(),
            md.guid
        );
        for (i, v) in md.model_variables.iter().enumerate() {
            if matches!(v.causality, Causality::Local | Causality::Independent) {
                continue;
            }
            let feedthrough: Vec<String> = md
                .output_input_dependencies(i)
                .iter()
                .map(|&d| md.model_variables[d].name.clone())
                .collect();
            say!(
                "  {:<20} {:<11} {:?}/{:?}{}{}{}",
                v.name,
                v.base_type().to_string(),
                v.causality,
                v.variability,
                v.unit().map(|u| format!(" [{u}]")).unwrap_or_default(),
                v.start
                    .as_ref()
                    .map(|s| format!(" start={s}"))
                    .unwrap_or_default(),
                if feedthrough.is_empty() {
                    String::new()
                } else {
                    format!(" <- {}", feedthrough.join(" "))
                }
            );
        }
    }
    for c in &system.connections {
        say!(
            "connection {} -> {}",
            system.qualified_name(c.from),
            system.qualified_name(c.to)
        );
    }
    if !system.connections.is_empty() {
        match dualv_harness::order::gauss_seidel_order(&system) {
            Ok(order) => say!(
                "Gauss-Seidel order: {}",
                order
                    .iter()
                    .map(|&k| system.components[k].name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Err(e) => say!("{e}"),
        }
    }
    Ok(true)
}

fn run(cli: Cli) -> Result<bool, Error> {
    match cli.command {
        Command::Run {
            path,
            start_time,
            stop_time,
            step,
            set,
            output,
            input,
            csv,
            algorithm,
            fmu_dir,
            log,
            no_progress,
        } => {
            let args = RunArgs {
                start_time,
                stop_time,
                step,
                output,
                input,
                algorithm,
                log,
                no_progress,
            };
            run_command(path, fmu_dir, set, csv, args)
        }
        Command::Info { path, fmu_dir } => info_command(path, fmu_dir),
        Command::PackSsp {
            ssd,
            resources,
            out,
        } => {
            dualv_harness::ssp::write_archive(&ssd, &resources, &out)?;
            say!("wrote {}", out.display());
            Ok(true)
        }
    }
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_args(no_progress: bool) -> RunArgs {
        RunArgs {
            start_time: None,
            stop_time: None,
            step: None,
            output: Vec::new(),
            input: None,
            algorithm: AlgorithmArg::GaussSeidel,
            log: None,
            no_progress,
        }
    }

    /// The bar is drawn only on a terminal, where no test runs; what the flag decides is
    /// the option the master reads.
    #[test]
    fn issue_15_no_progress_turns_the_bar_off_and_its_absence_on() {
        assert!(!run_args(true).options().progress);
        assert!(run_args(false).options().progress);
    }
}
