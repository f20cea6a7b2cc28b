//! `dualv-drive`: the drive runtime's command line.
//!
//! - `dualv-drive run --config FILE [--clock real|virtual] [--program FILE] [--require-rt]`
//! - `dualv-drive check --config FILE`: validates the config and builds the run, no cycle.
//! - `dualv-drive baseline --config FILE --median-ns NS --cycles N --csv FILE`: the cycle
//!   running a fixed workload of that median instead of the controller (the machine's part
//!   of the execution time, as cyclictest gives the OS's part of the wake-up).
//! - `dualv-drive ctl --socket PATH status|stats|stop|start FILE|set kp=V kd=V`.
//!
//! Exit status: 0 after a normal stop (program complete, stop requested), 2 after a fault
//! stop (`ctl`: an error reply), 1 when the run could not start.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand, ValueEnum};
use dualv_runtime::baseline::session;
use dualv_runtime::config::Config;
use dualv_runtime::session::{run_session, ClockKind, Options};
use nix::sys::signal::{sigaction, SaFlags, SigAction, SigHandler, SigSet, Signal};

/// Set by SIGINT/SIGTERM: a controlled stop.
static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(_: libc::c_int) {
    // An atomic store: async-signal-safe.
    STOP.store(true, Ordering::Relaxed);
}

#[derive(Parser)]
#[command(name = "dualv-drive", about = "The Dual-V drive runtime", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum ClockArg {
    /// CLOCK_MONOTONIC, absolute deadlines: the robot's clock.
    Real,
    /// Virtual time, as fast as possible (tests, rehearsals).
    Virtual,
}

#[derive(Subcommand)]
enum Command {
    /// Runs the program on the configured backend until it stops.
    Run {
        /// The config file (TOML).
        #[arg(long)]
        config: PathBuf,
        /// The clock.
        #[arg(long, value_enum, default_value = "real")]
        clock: ClockArg,
        /// A program file instead of the config's.
        #[arg(long)]
        program: Option<PathBuf>,
        /// Make any real-time set-up step that fails fatal.
        #[arg(long)]
        require_rt: bool,
    },
    /// Sends one command to a running runtime's host socket and prints the reply:
    /// `status`, `stats`, `stop`, `start FILE`, `set kp=V [kd=V]`.
    Ctl {
        /// The runtime's socket (`[host] socket` of its config).
        #[arg(long)]
        socket: PathBuf,
        /// The command and its arguments.
        #[arg(required = true, trailing_var_arg = true)]
        words: Vec<String>,
    },
    /// The cycle of the config (period, priority, CPU, real-time set-up) running a fixed
    /// workload calibrated to a median instead of the controller, to read the runtime's
    /// execution time against: what the baseline shows beyond its median is the machine's.
    Baseline {
        /// The config file (TOML); only its `[cycle]` is used.
        #[arg(long)]
        config: PathBuf,
        /// The workload's median execution time [ns] (the runtime's median, to compare).
        #[arg(long)]
        median_ns: u64,
        /// Cycles to run after the calibration.
        #[arg(long)]
        cycles: usize,
        /// Where to write each cycle's latency and execution time (CSV).
        #[arg(long)]
        csv: PathBuf,
        /// Make any real-time set-up step that fails fatal.
        #[arg(long)]
        require_rt: bool,
    },
    /// Validates the config and everything it names, without running.
    Check {
        /// The config file (TOML).
        #[arg(long)]
        config: PathBuf,
    },
}

fn install_signal_handlers() -> Result<(), String> {
    let action = SigAction::new(
        SigHandler::Handler(on_signal),
        SaFlags::empty(),
        SigSet::empty(),
    );
    for signal in [Signal::SIGINT, Signal::SIGTERM] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe, and
        // replaces no handler anything else relies on.
        unsafe { sigaction(signal, &action) }
            .map_err(|e| format!("cannot install the {signal} handler: {e}"))?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Ctl { socket, words } => match dualv_runtime::host::client::ctl(&socket, &words) {
            Ok((reply, ok)) => {
                println!("{reply}");
                if ok {
                    ExitCode::SUCCESS
                } else {
                    ExitCode::from(2)
                }
            }
            Err(e) => {
                eprintln!("dualv-drive: {e}");
                ExitCode::from(1)
            }
        },
        Command::Baseline {
            config,
            median_ns,
            cycles,
            csv,
            require_rt,
        } => {
            let measured = Config::load(&config)
                .map_err(|e| e.to_string())
                .and_then(|c| session(&c, median_ns, cycles, &csv, require_rt));
            match measured {
                Ok(report) => {
                    print!("{report}");
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("dualv-drive: {e}");
                    ExitCode::from(1)
                }
            }
        }
        Command::Check { config } => match check(&config) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("dualv-drive: {e}");
                ExitCode::from(1)
            }
        },
        Command::Run {
            config,
            clock,
            program,
            require_rt,
        } => {
            let options = Options {
                clock: match clock {
                    ClockArg::Real => ClockKind::Real,
                    ClockArg::Virtual => ClockKind::Virtual,
                },
                program,
                require_rt,
            };
            run(&config, &options)
        }
    }
}

fn check(path: &std::path::Path) -> Result<(), String> {
    let config = Config::load(path).map_err(|e| e.to_string())?;
    let model = dualv_runtime::setup::model(&config).map_err(|e| e.to_string())?;
    dualv_runtime::setup::program(&config, None).map_err(|e| e.to_string())?;
    dualv_runtime::setup::controller_config(&config, &model).map_err(|e| e.to_string())?;
    println!("{}: valid", path.display());
    Ok(())
}

fn run(path: &std::path::Path, options: &Options) -> ExitCode {
    let started = Config::load(path)
        .map_err(|e| e.to_string())
        .and_then(|config| {
            install_signal_handlers()?;
            run_session(&config, options, &STOP)
        });
    match started {
        Err(e) => {
            eprintln!("dualv-drive: {e}");
            ExitCode::from(1)
        }
        Ok(report) => {
            print!("{report}");
            if let Some(e) = &report.log_error {
                eprintln!("dualv-drive: {e}");
            }
            if report.outcome.stop.is_normal() {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(2)
            }
        }
    }
}
