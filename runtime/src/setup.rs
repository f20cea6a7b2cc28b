//! From the config to the objects the cycle runs: the mechanism, the program and the
//! tracker (the same `Tracker` the controller FMU builds). All reading of files and all
//! allocation happen here, before the first cycle.

use dualv_control::{Controller, ControllerConfig, Feedforward, Tracker};
use dualv_formats::{ModelFiles, ProgramFiles};
use dualv_model::Model;
use dualv_trajectory::{Program, Timing};

use crate::config::Config;
use crate::sections::ConfigError;

fn field(field: &str, message: impl core::fmt::Display) -> ConfigError {
    ConfigError {
        field: field.into(),
        message: message.to_string(),
    }
}

/// The controller's mechanism.
pub fn model(config: &Config) -> Result<Model, ConfigError> {
    match &config.controller.model {
        None => Ok(Model::dual_v()),
        Some(p) => Model::load(config.resolve(p)).map_err(|e| field("controller.model", e)),
    }
}

/// The simulated robot's mechanism (the controller's unless `sim.plant_model` is set).
pub fn plant_model(config: &Config) -> Result<Model, ConfigError> {
    match &config.sim.plant_model {
        None => model(config),
        Some(p) => Model::load(config.resolve(p)).map_err(|e| field("sim.plant_model", e)),
    }
}

/// The timing of the shapes.
pub fn timing(config: &Config) -> Result<Timing, ConfigError> {
    let blend = config.controller.blend_time;
    match config.controller.timing.as_str() {
        "trapezoid" => Ok(Timing::Trapezoid { blend }),
        "trapezoid_c3" => Ok(Timing::TrapezoidC3 { blend }),
        "classical" => Ok(Timing::Classical),
        other => Err(field(
            "controller.timing",
            format!(
                "expected \"trapezoid\", \"trapezoid_c3\" or \"classical\" but was \"{other}\""
            ),
        )),
    }
}

/// The program: the file named in the config, or `program` when given (the command line's
/// or the host's), or the built-in reference experiment.
pub fn program(config: &Config, program: Option<&std::path::Path>) -> Result<Program, ConfigError> {
    let timing = timing(config)?;
    match program.map(|p| p.to_path_buf()).or_else(|| {
        config
            .controller
            .program
            .as_ref()
            .map(|p| config.resolve(p))
    }) {
        Some(path) => Program::load(&path, timing)
            .map_err(|e| field("controller.program", format!("{}: {e}", path.display()))),
        None => Program::reference(timing).map_err(|e| field("controller.program", e)),
    }
}

/// The controller's options from the config.
pub fn controller_config(config: &Config, model: &Model) -> Result<ControllerConfig, ConfigError> {
    let c = &config.controller;
    let mut out = ControllerConfig::for_model(model).map_err(|e| field("controller.model", e))?;
    out.period = config.period();
    if let Some(kp) = c.kp {
        out.kp = dualv_model::Joints::repeat(kp);
    }
    if let Some(kd) = c.kd {
        out.kd = dualv_model::Joints::repeat(kd);
    }
    out.velocity_cutoff = c.velocity_cutoff;
    out.feedforward = match c.feedforward.as_str() {
        "paper" => Feedforward::Paper,
        "paper_no_tau3" => Feedforward::PaperNoTau3,
        "exact" => Feedforward::Exact,
        "none" => Feedforward::None,
        other => {
            return Err(field(
                "controller.feedforward",
                format!(
                "expected \"paper\", \"paper_no_tau3\", \"exact\" or \"none\" but was \"{other}\""
            ),
            ))
        }
    };
    out.projection = c.projection;
    out.torque_limit = config
        .drive
        .iter()
        .map(|d| d.torque_limit)
        .fold(f64::INFINITY, f64::min);
    out.max_joint_error = config.safety.following_error;
    out.validate().map_err(|e| field("controller", e))?;
    Ok(out)
}

/// The tracker, idle, for `program`.
pub fn tracker(
    program: Program,
    model: Model,
    config: ControllerConfig,
) -> Result<Tracker, ConfigError> {
    let controller = Controller::new(model, config).map_err(|e| field("controller", e))?;
    Ok(Tracker::new(program, controller))
}
