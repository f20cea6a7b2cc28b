//! Opening an FMU: a `.fmu` zip archive (extracted to a private temporary folder) or an
//! already extracted folder.
use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::model_description::ModelDescription;
use crate::{Error, Result};

/// The platform folder under `binaries/` for the running host.
pub fn platform_folder() -> &'static str {
    platform_folder_of(std::env::consts::OS, std::env::consts::ARCH)
}

/// The FMI 2.0 platform folder (standard, section 2.3) of Rust's `os` and `arch` names.
fn platform_folder_of(os: &str, arch: &str) -> &'static str {
    match (os, arch) {
        ("linux", "x86_64") => "linux64",
        ("linux", "x86") => "linux32",
        ("windows", "x86_64") => "win64",
        ("windows", "x86") => "win32",
        ("macos", _) => "darwin64",
        _ => "unsupported-platform",
    }
}

/// The shared-library suffix for the running host.
pub fn library_suffix() -> &'static str {
    std::env::consts::DLL_SUFFIX
}

/// Extracts the zip archive at `archive` into `destination`, refusing entries that would
/// leave it (absolute paths, `..`) and symbolic links.
pub fn extract_zip(archive: &Path, destination: &Path) -> Result<()> {
    let file = File::open(archive).map_err(|e| Error::io("opening", archive, e))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| Error::Archive {
        path: archive.to_path_buf(),
        message: format!("not a readable zip archive: {e}"),
    })?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| Error::Archive {
            path: archive.to_path_buf(),
            message: format!("entry {i}: {e}"),
        })?;
        let raw_name = entry
            .name()
            .map(|n| n.into_owned())
            .unwrap_or_else(|_| format!("#{i}"));
        if entry.is_symlink() {
            return Err(Error::Archive {
                path: archive.to_path_buf(),
                message: format!("entry {raw_name:?} is a symbolic link, which FMI forbids"),
            });
        }
        let Some(relative) = entry.enclosed_name() else {
            return Err(Error::Archive {
                path: archive.to_path_buf(),
                message: format!("entry {raw_name:?} points outside the archive"),
            });
        };
        let target = destination.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| Error::io("creating", &target, e))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| Error::io("creating", parent, e))?;
        }
        let mut out = File::create(&target).map_err(|e| Error::io("creating", &target, e))?;
        std::io::copy(&mut entry, &mut out).map_err(|e| Error::Archive {
            path: archive.to_path_buf(),
            message: format!("extracting {raw_name:?}: {e}"),
        })?;
    }
    Ok(())
}

/// A temporary folder removed when the last [`Fmu`] using it is dropped.
#[derive(Debug)]
pub(crate) struct Extracted(#[allow(dead_code)] tempfile::TempDir);

/// An opened FMU: its checked model description and the folder it lives in.
#[derive(Debug, Clone)]
pub struct Fmu {
    /// The checked `modelDescription.xml`.
    pub model_description: ModelDescription,
    /// The folder holding `modelDescription.xml`, `binaries/`, `resources/`.
    pub root: PathBuf,
    /// Where the FMU was opened from (the `.fmu` file or the folder).
    pub origin: PathBuf,
    _extracted: Option<Arc<Extracted>>,
}

impl Fmu {
    /// Opens a `.fmu` archive (extracted to a temporary folder that lives as long as the
    /// returned value and its clones) or an extracted FMU folder, and checks its model
    /// description.
    pub fn open(path: &Path) -> Result<Self> {
        let metadata = std::fs::metadata(path).map_err(|e| Error::io("opening", path, e))?;
        let (root, extracted) = if metadata.is_dir() {
            (path.to_path_buf(), None)
        } else {
            let temp = tempfile::Builder::new()
                .prefix("dualv-harness-fmu-")
                .tempdir()
                .map_err(|e| Error::io("creating a temporary folder for", path, e))?;
            extract_zip(path, temp.path())?;
            (temp.path().to_path_buf(), Some(Arc::new(Extracted(temp))))
        };
        let md_path = root.join("modelDescription.xml");
        if !md_path.is_file() {
            return Err(Error::Archive {
                path: path.to_path_buf(),
                message: "no modelDescription.xml at the root".to_string(),
            });
        }
        let text =
            std::fs::read_to_string(&md_path).map_err(|e| Error::io("reading", &md_path, e))?;
        // Name the file as the user knows it: inside the archive when there is one.
        let shown = if extracted.is_some() {
            path.join("modelDescription.xml")
        } else {
            md_path.clone()
        };
        let model_description = ModelDescription::parse(&text, &shown)?;
        Ok(Fmu {
            model_description,
            root,
            origin: path.to_path_buf(),
            _extracted: extracted,
        })
    }

    /// `binaries/<platform>/<modelIdentifier><suffix>` for the running host.
    pub fn binary_path(&self) -> PathBuf {
        self.root
            .join("binaries")
            .join(platform_folder())
            .join(format!(
                "{}{}",
                self.model_description.co_simulation.model_identifier,
                library_suffix()
            ))
    }

    /// Platforms the FMU ships binaries for (the folders under `binaries/`).
    pub fn available_platforms(&self) -> Vec<String> {
        let mut platforms: Vec<String> = std::fs::read_dir(self.root.join("binaries"))
            .into_iter()
            .flatten()
            .flatten()
            .filter(|e| e.path().is_dir())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        platforms.sort();
        platforms
    }

    /// The resource location passed to `fmi2Instantiate`: a `file:///` URI of the
    /// `resources` folder (percent-encoded, no trailing slash, as fmpy sends it).
    pub fn resource_uri(&self) -> String {
        let resources = self.root.join("resources");
        let absolute = std::path::absolute(&resources).unwrap_or(resources);
        file_uri(&absolute)
    }
}

/// A `file:///` URI for an absolute path, percent-encoding everything but unreserved
/// characters and `/`.
pub fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy();
    let mut uri = String::from("file://");
    if !text.starts_with('/') {
        uri.push('/');
    }
    for byte in text.as_bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                uri.push(*byte as char)
            }
            b'\\' => uri.push('/'),
            other => uri.push_str(&format!("%{other:02X}")),
        }
    }
    uri
}

// The SSD reader names the decoder through this module.
pub(crate) use crate::text::percent_decode;

#[cfg(test)]
mod tests {
    /// Each platform the standard names, from Rust's names for it (issue 15: only the
    /// host's arm was ever taken).
    #[test]
    fn issue_15_platform_folders_follow_the_standard() {
        let cases = [
            (("linux", "x86_64"), "linux64"),
            (("linux", "x86"), "linux32"),
            (("windows", "x86_64"), "win64"),
            (("windows", "x86"), "win32"),
            (("macos", "aarch64"), "darwin64"),
            (("macos", "x86_64"), "darwin64"),
            (("freebsd", "x86_64"), "unsupported-platform"),
            (("linux", "aarch64"), "unsupported-platform"),
        ];
        for ((os, arch), folder) in cases {
            assert_eq!(super::platform_folder_of(os, arch), folder, "{os} {arch}");
        }
    }

    use super::*;

    #[test]
    fn file_uri_encodes_spaces_and_keeps_slashes() {
        assert_eq!(
            file_uri(Path::new("/tmp/my fmu/resources")),
            "file:///tmp/my%20fmu/resources"
        );
    }
}
