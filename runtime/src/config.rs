//! The runtime's configuration file (TOML): the cycle, the controller, the safety limits,
//! the four drives, the backend. Parsed at the edge, validated once, with errors that name
//! the field; nothing here runs in the cycle. `[cycle]` and the drive tables, which the
//! backends' own sections build on, are [`crate::sections`]' (re-exported here).

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::pdo::DRIVES;
use crate::sections::{at_least, error, positive};
pub use crate::sections::{ConfigError, CycleConfig, Direction, DriveConfig, MIN_PERIOD_US};

/// `[controller]`: the program and the tracker's options.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSection {
    /// Program file (TOML or JSON), relative to the config file. Default the built-in
    /// reference experiment.
    pub program: Option<PathBuf>,
    /// Mechanism parameter file. Default the built-in Dual-V.
    pub model: Option<PathBuf>,
    /// `trapezoid` (the paper's proposed timing), `trapezoid_c3` or `classical`.
    pub timing: String,
    /// Blend time of the trapezoidal timing [s]. Default 0.1.
    pub blend_time: f64,
    /// kp [N m/rad], all joints. Default from the model (20 Hz bandwidth).
    pub kp: Option<f64>,
    /// kd [N m s/rad], all joints. Default critical damping.
    pub kd: Option<f64>,
    /// Velocity filter cutoff [Hz]. Default 400.
    pub velocity_cutoff: f64,
    /// `paper`, `paper_no_tau3`, `exact` or `none`.
    pub feedforward: String,
    /// Project torques onto the range of Jm^T. Default true.
    pub projection: bool,
}

impl Default for ControllerSection {
    fn default() -> Self {
        ControllerSection {
            program: None,
            model: None,
            timing: "trapezoid".into(),
            blend_time: 0.1,
            kp: None,
            kd: None,
            velocity_cutoff: 400.0,
            feedforward: "paper".into(),
            projection: true,
        }
    }
}

/// `[safety]`: what stops the robot.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SafetyConfig {
    /// Joint following error that stops the robot [rad]. Default 0.1.
    pub following_error: f64,
    /// Lowest joint angle per joint [rad]. Default -pi.
    pub joint_min: [f64; DRIVES],
    /// Highest joint angle per joint [rad]. Default pi.
    pub joint_max: [f64; DRIVES],
    /// Consecutive cycles without fresh feedback that stop the robot. Default 3.
    pub max_stale_cycles: u32,
    /// How far above its torque limit a drive's torque actual value may be, as a fraction of
    /// the limit, before it counts as a fault. Default 0.05.
    pub torque_tolerance: f64,
}

impl Default for SafetyConfig {
    fn default() -> Self {
        let pi = core::f64::consts::PI;
        SafetyConfig {
            following_error: 0.1,
            joint_min: [-pi; DRIVES],
            joint_max: [pi; DRIVES],
            max_stale_cycles: 3,
            torque_tolerance: 0.05,
        }
    }
}

/// A fault injected into the `sim` backend at a time [s] after the program's start.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimedFault {
    /// Drive, 1..=4.
    pub drive: usize,
    /// When [s] after the program's start.
    pub at: f64,
}

/// `[sim.inject]`: faults for rehearsals and tests. Default none.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct InjectConfig {
    /// A drive that faults (error code 0x2310, overcurrent).
    pub drive_fault: Option<TimedFault>,
    /// A drive (1..=4) that never leaves "switch on disabled".
    pub never_enable: Option<usize>,
    /// A drive whose position reads NaN from then on.
    pub nan_position: Option<TimedFault>,
    /// A torque disturbance on the plant: `[drive, from s, to s, N m]`.
    pub disturbance: Option<[f64; 4]>,
    /// An overrun streak: `[from s, cycles, extra latency us]`.
    pub overruns: Option<[f64; 3]>,
}

/// `[sim]`: the simulated drives and plant.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimConfig {
    /// Round positions to whole counts. Default true.
    pub encoder_quantisation: bool,
    /// Round target torques to whole per mille. Default true.
    pub torque_quantisation: bool,
    /// Cycles between a target torque's write and its effect, at most [`MAX_DELAY_CYCLES`]. Default 1.
    pub delay_cycles: usize,
    /// Amplitude of uniform position noise [counts]. Default 0.
    pub noise_counts: f64,
    /// Seed of the noise. Default 1.
    pub seed: u64,
    /// Largest RK4 step of the plant [s], at least [`MIN_PLANT_STEP`]. Default one step per cycle.
    pub plant_step: Option<f64>,
    /// Mechanism of the simulated robot. Default the controller's.
    pub plant_model: Option<PathBuf>,
    /// Injected faults.
    pub inject: InjectConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            encoder_quantisation: true,
            torque_quantisation: true,
            delay_cycles: 1,
            noise_counts: 0.0,
            seed: 1,
            plant_step: None,
            plant_model: None,
            inject: InjectConfig::default(),
        }
    }
}

/// `[telemetry]`: where the records go.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TelemetryConfig {
    /// CSV log of every cycle. Default none.
    pub csv: Option<PathBuf>,
    /// Timing statistics (JSON). Default none.
    pub stats: Option<PathBuf>,
    /// Records the ring holds (the logger's slack). Default 65536 (6.5 s at 10 kHz).
    pub ring: usize,
}

impl Default for TelemetryConfig {
    fn default() -> Self {
        TelemetryConfig {
            csv: None,
            stats: None,
            ring: 65536,
        }
    }
}

/// `[host]`: the control socket.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct HostConfig {
    /// Unix-domain socket path. Default none (no host interface).
    pub socket: Option<PathBuf>,
}

/// `[fmu]`: the plant FMU the four simulated drives act on. The names default to
/// DualVPlant's.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FmuConfig {
    /// The `.fmu` file (or an extracted FMU folder), relative to the config file.
    pub path: PathBuf,
    /// The joint torque inputs [N m].
    pub torque: [String; DRIVES],
    /// The joint angle outputs [rad].
    pub position: [String; DRIVES],
    /// The joint rate outputs [rad/s].
    pub velocity: [String; DRIVES],
    /// The start-pose parameters (x [m], y [m], theta [rad]), set to the program's first
    /// pose; empty for an FMU that has none.
    pub start_pose: Vec<String>,
    /// Other Real start values (name = value).
    pub parameters: std::collections::BTreeMap<String, f64>,
}

impl Default for FmuConfig {
    fn default() -> Self {
        let names =
            |base: &str, n: usize| (1..=n).map(|i| format!("{base}[{i}]")).collect::<Vec<_>>();
        let four = |base: &str| -> [String; DRIVES] {
            let v = names(base, DRIVES);
            core::array::from_fn(|i| v[i].clone())
        };
        FmuConfig {
            path: PathBuf::new(),
            torque: four("tau"),
            position: four("q"),
            velocity: four("qdot"),
            start_pose: names("X0", 3),
            parameters: Default::default(),
        }
    }
}

/// The whole file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// `sim`, `fmu` or `ethercat` (feature `ethercat`). Default `sim`.
    #[serde(default = "default_backend")]
    pub backend: String,
    /// The cycle.
    #[serde(default)]
    pub cycle: CycleConfig,
    /// The controller.
    #[serde(default)]
    pub controller: ControllerSection,
    /// Safety limits.
    #[serde(default)]
    pub safety: SafetyConfig,
    /// The four drives.
    pub drive: Vec<DriveConfig>,
    /// The `sim` backend.
    #[serde(default)]
    pub sim: SimConfig,
    /// The `fmu` backend.
    #[serde(default)]
    pub fmu: FmuConfig,
    /// Telemetry.
    #[serde(default)]
    pub telemetry: TelemetryConfig,
    /// Host interface.
    #[serde(default)]
    pub host: HostConfig,
    /// The EtherCAT bus (`[ethercat]`), checked whenever present. Default none.
    #[serde(default)]
    pub ethercat: Option<crate::ethercat::EthercatConfig>,
    /// Folder of the config file: relative paths start there.
    #[serde(skip)]
    pub base: PathBuf,
}

fn default_backend() -> String {
    "sim".into()
}

/// Smallest RK4 step of the simulated plant [s] (the plant FMU's `MIN_MAX_STEP`): a cycle
/// takes period / plant_step sub-steps.
pub const MIN_PLANT_STEP: f64 = 1e-7;

/// Longest transport delay [cycles] (1 s at 10 kHz): the delay line holds this many.
pub const MAX_DELAY_CYCLES: usize = 10_000;

impl Config {
    /// Parses and validates TOML text; relative paths are taken from `base`.
    pub fn from_toml_str(text: &str, base: &Path) -> Result<Config, ConfigError> {
        let mut config: Config = toml::from_str(text).map_err(|e| toml_error(e, text))?;
        config.base = base.to_path_buf();
        for (i, d) in config.drive.iter_mut().enumerate() {
            if d.name.is_empty() {
                d.name = format!("q{}", i + 1);
            }
        }
        config.validate()?;
        Ok(config)
    }

    /// Reads and validates a config file.
    pub fn load(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| error(path.display().to_string(), format!("cannot read: {e}")))?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Config::from_toml_str(&text, &base)
    }

    /// A path from the file, relative to the file's folder.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        if path.is_relative() {
            self.base.join(path)
        } else {
            path.to_path_buf()
        }
    }

    /// What the EtherCAT bus starts from, if the file has an `[ethercat]` section.
    pub fn bus_setup(&self) -> Option<crate::ethercat::BusSetup<'_>> {
        let section = self.ethercat.as_ref()?;
        Some(crate::ethercat::BusSetup {
            section,
            cycle: &self.cycle,
            drives: &self.drive,
        })
    }

    /// Cycle period [s].
    pub fn period(&self) -> f64 {
        self.cycle.period()
    }

    /// Checks every value the types do not.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_backend()?;
        self.cycle.validate()?;
        if self.drive.len() != DRIVES {
            return Err(error(
                "drive",
                format!(
                    "expected {DRIVES} [[drive]] tables but found {}",
                    self.drive.len()
                ),
            ));
        }
        for (i, d) in self.drive.iter().enumerate() {
            d.validate(i + 1)?;
        }
        self.validate_safety()?;
        if let Some(bus) = &self.ethercat {
            bus.validate(&self.cycle, &self.drive)?;
        }
        self.validate_sim()
    }

    /// `sim`, `fmu`, or `ethercat` in a runtime built with the `ethercat` feature and a
    /// config with an `[ethercat]` section.
    fn validate_backend(&self) -> Result<(), ConfigError> {
        match self.backend.as_str() {
            "sim" | "fmu" => Ok(()),
            "ethercat" if !cfg!(feature = "ethercat") => Err(error(
                "backend",
                "\"ethercat\" needs a runtime built with the ethercat feature \
                 (cargo build -p dualv-runtime --features ethercat); this one was built without it",
            )),
            "ethercat" if self.ethercat.is_none() => Err(error(
                "backend",
                "\"ethercat\" needs an [ethercat] section (the interface and the four drives)",
            )),
            "ethercat" => Ok(()),
            other => Err(error(
                "backend",
                format!("expected \"sim\", \"fmu\" or \"ethercat\" but was \"{other}\""),
            )),
        }
    }

    fn validate_safety(&self) -> Result<(), ConfigError> {
        let s = &self.safety;
        positive("safety.following_error", s.following_error)?;
        if !(s.torque_tolerance.is_finite() && s.torque_tolerance >= 0.0) {
            return Err(error(
                "safety.torque_tolerance",
                format!("expected finite and >= 0 but was {}", s.torque_tolerance),
            ));
        }
        for j in 0..DRIVES {
            let (lo, hi) = (s.joint_min[j], s.joint_max[j]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(error(
                    format!("safety.joint_min[{0}] / safety.joint_max[{0}]", j + 1),
                    format!("expected finite with min < max but were {lo} and {hi}"),
                ));
            }
        }
        Ok(())
    }

    fn validate_sim(&self) -> Result<(), ConfigError> {
        let s = &self.sim;
        if !(s.noise_counts.is_finite() && s.noise_counts >= 0.0) {
            return Err(error(
                "sim.noise_counts",
                format!("expected finite and >= 0 but was {}", s.noise_counts),
            ));
        }
        if let Some(step) = s.plant_step {
            at_least("sim.plant_step", step, MIN_PLANT_STEP)?;
        }
        if s.delay_cycles > MAX_DELAY_CYCLES {
            return Err(error(
                "sim.delay_cycles",
                format!(
                    "expected at most {MAX_DELAY_CYCLES} but was {}",
                    s.delay_cycles
                ),
            ));
        }
        let drive_index = |field: &str, d: usize| {
            if (1..=DRIVES).contains(&d) {
                Ok(())
            } else {
                Err(error(
                    field,
                    format!("expected a drive 1..={DRIVES} but was {d}"),
                ))
            }
        };
        let i = &s.inject;
        if let Some(f) = &i.drive_fault {
            drive_index("sim.inject.drive_fault.drive", f.drive)?;
        }
        if let Some(f) = &i.nan_position {
            drive_index("sim.inject.nan_position.drive", f.drive)?;
        }
        if let Some(d) = i.never_enable {
            drive_index("sim.inject.never_enable", d)?;
        }
        if let Some([d, ..]) = i.disturbance {
            if !(d >= 1.0 && d <= DRIVES as f64 && d.fract() == 0.0) {
                return Err(error(
                    "sim.inject.disturbance[1]",
                    format!("expected a drive 1..={DRIVES} but was {d}"),
                ));
            }
        }
        Ok(())
    }
}

/// A TOML error as a [`ConfigError`] naming the field: the key on the line the error points
/// at, inside the table that line belongs to (`drive[2].counts_per_rev`, 1-based), or the
/// key toml's message quotes (a missing field).
fn toml_error(e: toml::de::Error, text: &str) -> ConfigError {
    let message = e.message().trim().to_string();
    let quoted = message.split('`').nth(1).map(str::to_string);
    let (table, line_key) = e
        .span()
        .map_or((String::new(), None), |span| field_at(text, span.start));
    let join = |key: String| {
        if table.is_empty() {
            key
        } else {
            format!("{table}.{key}")
        }
    };
    let field = match (line_key, quoted) {
        (Some(key), _) | (None, Some(key)) => join(key),
        (None, None) if !table.is_empty() => table.clone(),
        (None, None) => "file".into(),
    };
    ConfigError { field, message }
}

/// The table at byte `offset` (with the 1-based index of an array of tables) and, when the
/// offset is on a `key = value` line, that key.
fn field_at(text: &str, offset: usize) -> (String, Option<String>) {
    let before = &text[..offset.min(text.len())];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("").trim();
    let mut table = String::new();
    let mut counts: Vec<(String, usize)> = Vec::new();
    for l in text[..line_start].lines().map(str::trim).chain([line]) {
        if let Some(name) = l.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let name = name.trim().to_string();
            let n = match counts.iter_mut().find(|(k, _)| *k == name) {
                Some((_, n)) => {
                    *n += 1;
                    *n
                }
                None => {
                    counts.push((name.clone(), 1));
                    1
                }
            };
            table = format!("{name}[{n}]");
        } else if let Some(name) = l.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            table = name.trim().to_string();
        }
    }
    let key = match line.split_once('=') {
        Some((key, _)) if !line.starts_with('[') => Some(key.trim().to_string()),
        _ => None,
    };
    (table, key)
}
