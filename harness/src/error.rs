//! The harness' error type: one enum, structured fields, messages that say what was wrong
//! and where.
use std::fmt;
use std::path::PathBuf;

use crate::status::Status;

/// Everything that can go wrong while importing, connecting or running FMUs.
#[derive(Debug)]
#[non_exhaustive]
pub enum Error {
    /// A file or folder could not be read or written.
    Io {
        /// What the harness was doing, e.g. "reading".
        action: &'static str,
        /// The file or folder.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A zip archive (`.fmu`, `.ssp`) could not be opened or extracted.
    Archive {
        /// The archive.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A `modelDescription.xml`, or the XML of an SSP file, could not be read: the shared
    /// reader's error (not well-formed, with line, column and open element; malformed or
    /// inconsistent, with the element at fault; or unreadable).
    Description(dualv_fmi2_description::Error),
    /// An SSP system structure description (`.ssd`, `.ssv`) is malformed or inconsistent,
    /// or does not fit the FMUs it references.
    SystemDescription {
        /// The file.
        path: PathBuf,
        /// The element at fault, e.g. `Connection controller.tau[1] -> plant.tau[9]`.
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// The FMU has no binary for this platform.
    MissingBinary {
        /// Where the binary was expected.
        expected: PathBuf,
        /// Platforms the FMU does ship binaries for.
        available: Vec<String>,
    },
    /// The shared library exists but could not be loaded.
    LoadLibrary {
        /// The shared library.
        path: PathBuf,
        /// The dynamic loader's message.
        message: String,
    },
    /// The shared library lacks an FMI function every CS FMU must export.
    MissingFunction {
        /// The shared library.
        path: PathBuf,
        /// The missing function, e.g. `fmi2DoStep`.
        function: &'static str,
    },
    /// `fmi2Instantiate` returned NULL.
    InstantiateFailed {
        /// The instance name.
        instance: String,
        /// What the FMU logged before failing.
        log: Vec<String>,
    },
    /// An FMI function returned `fmi2Error` or `fmi2Fatal` (or an unknown status).
    FmiCall {
        /// The instance name.
        instance: String,
        /// The function, e.g. `fmi2DoStep`.
        function: &'static str,
        /// The status it returned.
        status: Status,
        /// What the FMU logged since the previous call.
        log: Vec<String>,
    },
    /// The harness refused a call that the FMI state machine (or its own rule "no Get after
    /// a Set before the next step") forbids.
    CallSequence {
        /// The instance name.
        instance: String,
        /// The refused function.
        function: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// A variable name that the FMU or system does not have.
    UnknownVariable {
        /// Where the name was used, e.g. "--set" or "output".
        context: String,
        /// The name as given.
        name: String,
    },
    /// A value that cannot be given to a variable.
    InvalidValue {
        /// The variable.
        name: String,
        /// The value as given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The connections form an algebraic loop: a cycle through direct feedthrough.
    AlgebraicLoop {
        /// The variables on the cycle, `component.variable`, in order.
        cycle: Vec<String>,
    },
    /// The experiment (start, stop, step) is not usable.
    InvalidExperiment {
        /// What is wrong.
        message: String,
    },
    /// The command-line arguments are inconsistent.
    Usage {
        /// What is wrong.
        message: String,
    },
}

impl Error {
    pub(crate) fn io(
        action: &'static str,
        path: impl Into<PathBuf>,
        source: std::io::Error,
    ) -> Self {
        Error::Io {
            action,
            path: path.into(),
            source,
        }
    }
}

fn write_log(f: &mut fmt::Formatter<'_>, log: &[String]) -> fmt::Result {
    if !log.is_empty() {
        write!(f, "; the FMU logged:")?;
        for line in log {
            write!(f, "\n  {line}")?;
        }
    }
    Ok(())
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Io {
                action,
                path,
                source,
            } => write!(f, "{action} {}: {source}", path.display()),
            Error::Archive { path, message } => {
                write!(f, "archive {}: {message}", path.display())
            }
            Error::Description(e) => e.fmt(f),
            Error::SystemDescription {
                path,
                element,
                message,
            } => write!(f, "{}: {element}: {message}", path.display()),
            Error::MissingBinary {
                expected,
                available,
            } => {
                write!(f, "the FMU has no binary {}", expected.display())?;
                if available.is_empty() {
                    write!(f, " (it ships no binaries at all)")
                } else {
                    write!(f, " (it ships binaries for: {})", available.join(", "))
                }
            }
            Error::LoadLibrary { path, message } => {
                write!(f, "cannot load {}: {message}", path.display())
            }
            Error::MissingFunction { path, function } => write!(
                f,
                "{} does not export {function}, which every FMI 2.0 CS FMU must",
                path.display()
            ),
            Error::InstantiateFailed { instance, log } => {
                write!(f, "fmi2Instantiate returned NULL for instance {instance:?}")?;
                write_log(f, log)
            }
            Error::FmiCall {
                instance,
                function,
                status,
                log,
            } => {
                write!(f, "{instance}: {function} returned {status}")?;
                write_log(f, log)
            }
            Error::CallSequence {
                instance,
                function,
                reason,
            } => write!(f, "{instance}: refused to call {function}: {reason}"),
            Error::UnknownVariable { context, name } => {
                write!(f, "{context}: no variable named {name:?}")
            }
            Error::InvalidValue {
                name,
                value,
                expected,
            } => write!(f, "{name}: expected {expected} but was {value:?}"),
            Error::AlgebraicLoop { cycle } => write!(
                f,
                "algebraic loop through direct feedthrough: {} -> {}; the harness does not break \
                 loops silently: remove a feedthrough or insert a delay in the model",
                cycle.join(" -> "),
                cycle.first().map(String::as_str).unwrap_or("")
            ),
            Error::InvalidExperiment { message } => write!(f, "invalid experiment: {message}"),
            Error::Usage { message } => write!(f, "{message}"),
        }
    }
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Io { source, .. } => Some(source),
            // Its message is shown by Display; what lies under it is the reader's source.
            Error::Description(e) => e.source(),
            _ => None,
        }
    }
}

/// The harness' result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;
