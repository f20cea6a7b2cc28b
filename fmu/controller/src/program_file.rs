//! Where the `program_file` parameter's path leads: an absolute path as it is; a relative
//! one from the working directory of the process that loaded the FMU (where a user's
//! `./myprog.toml` is), else from the FMU's resources folder (where the shipped programs
//! are). The error says which places were tried.

use std::path::{Path, PathBuf};

use dualv_formats::ProgramFiles;
use dualv_trajectory::{Program, Timing};

use crate::limits::quoted;

/// Longest path accepted [bytes] (Linux's PATH_MAX): a longer text is not a path.
pub const MAX_PATH_BYTES: usize = 4096;

/// The candidate files for `file`, in the order they are tried.
pub fn candidates(file: &str, resources: Option<&Path>) -> Vec<PathBuf> {
    let path = Path::new(file);
    let mut out = vec![path.to_path_buf()];
    if let (true, Some(dir)) = (path.is_relative(), resources) {
        out.push(dir.join(path));
    }
    out
}

/// Loads the program in `file` with `timing`.
pub fn load(file: &str, resources: Option<&Path>, timing: Timing) -> Result<Program, String> {
    if file.len() > MAX_PATH_BYTES {
        return Err(format!(
            "program_file: expected a path of at most {MAX_PATH_BYTES} bytes but was {} (put a program's text in the program parameter): {}",
            file.len(),
            quoted(file)
        ));
    }
    let tried = candidates(file, resources);
    let Some(found) = tried.iter().find(|p| p.is_file()) else {
        let cwd = std::env::current_dir()
            .map(|d| d.display().to_string())
            .unwrap_or_else(|_| "unknown".to_owned());
        let places: Vec<String> = tried
            .iter()
            .map(|p| format!("{:?}", p.display().to_string()))
            .collect();
        return Err(format!(
            "program_file {}: no such file; tried {} (the working directory is {cwd:?})",
            quoted(file),
            places.join(", then ")
        ));
    };
    Program::load(found, timing)
        .map_err(|e| format!("program_file {:?}: {e}", found.display().to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path of exactly MAX_PATH_BYTES is looked for (and not found here); one byte more
    /// is refused for its length.
    #[test]
    fn issue_15_the_path_length_bound_is_inclusive() {
        let timing = Timing::Classical;
        let at = load(&"a".repeat(MAX_PATH_BYTES), None, timing).unwrap_err();
        assert!(!at.contains("expected a path of at most"), "{at}");
        let over = load(&"a".repeat(MAX_PATH_BYTES + 1), None, timing).unwrap_err();
        assert!(
            over.contains("expected a path of at most 4096 bytes but was 4097"),
            "{over}"
        );
    }

    #[test]
    fn a_relative_path_is_tried_in_the_working_directory_then_in_the_resources() {
        let res = Path::new("/fmu/resources");
        assert_eq!(
            candidates("p.toml", Some(res)),
            vec![
                PathBuf::from("p.toml"),
                PathBuf::from("/fmu/resources/p.toml")
            ]
        );
        assert_eq!(
            candidates("/abs/p.toml", Some(res)),
            vec![PathBuf::from("/abs/p.toml")]
        );
        assert_eq!(candidates("p.toml", None), vec![PathBuf::from("p.toml")]);
    }

    /// Issue 12 item 4: a missing file names every place tried; issue 12 item 15: a 10 MB
    /// "path" is refused in a short message.
    #[test]
    fn issue_12_program_file_errors_say_what_was_tried_and_stay_short() {
        let e = load(
            "nope/p.toml",
            Some(Path::new("/fmu/resources")),
            Timing::Classical,
        )
        .unwrap_err();
        assert!(
            e.contains("\"nope/p.toml\", then \"/fmu/resources/nope/p.toml\"")
                && e.contains("working directory"),
            "{e}"
        );
        let e = load(&"x".repeat(10_000_000), None, Timing::Classical).unwrap_err();
        assert!(e.len() < 600 && e.contains("10000000"), "{}", e.len());
    }
}
