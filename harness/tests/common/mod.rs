//! Shared helpers: assemble the test-fixture FMUs (XML from tests/fixtures, binary from
//! the build script) as folders or `.fmu` archives in a temporary directory.
#![allow(dead_code)]
use std::io::Write;
use std::path::{Path, PathBuf};

pub const LAG_GUID: &str = "{8c4e810f-3df3-4a00-8276-176fa3c9f000}";

pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

pub fn fixture_binary(stem: &str) -> PathBuf {
    Path::new(env!("DUALV_HARNESS_FIXTURE_BIN_DIR")).join(format!("{stem}.so"))
}

/// `dir/<name>/` holding `xml` as modelDescription.xml and `binary` (a fixture binary
/// stem, or None for no binary) as binaries/linux64/<identifier>.so.
pub fn fmu_folder(
    dir: &Path,
    name: &str,
    xml: &str,
    binary: Option<&str>,
    identifier: &str,
) -> PathBuf {
    let root = dir.join(name);
    std::fs::create_dir_all(&root).unwrap();
    std::fs::write(root.join("modelDescription.xml"), xml).unwrap();
    if let Some(stem) = binary {
        let bin = root.join("binaries/linux64");
        std::fs::create_dir_all(&bin).unwrap();
        std::fs::copy(fixture_binary(stem), bin.join(format!("{identifier}.so"))).unwrap();
    }
    std::fs::create_dir_all(root.join("resources")).unwrap();
    root
}

pub fn lag_xml() -> String {
    std::fs::read_to_string(fixtures().join("linear_lag/modelDescription.xml")).unwrap()
}

pub fn gain_xml() -> String {
    std::fs::read_to_string(fixtures().join("linear_gain/modelDescription.xml")).unwrap()
}

pub fn lag_folder(dir: &Path) -> PathBuf {
    fmu_folder(
        dir,
        "LinearLag",
        &lag_xml(),
        Some("linear_lag"),
        "LinearLag",
    )
}

pub fn gain_folder(dir: &Path) -> PathBuf {
    fmu_folder(
        dir,
        "LinearGain",
        &gain_xml(),
        Some("linear_gain"),
        "LinearGain",
    )
}

/// Zips a folder (files with forward-slash names, deflated) into `out`.
pub fn zip_folder(folder: &Path, out: &Path) -> PathBuf {
    let file = std::fs::File::create(out).unwrap();
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let mut stack = vec![folder.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p
                    .strip_prefix(folder)
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                zip.start_file(name, options).unwrap();
                zip.write_all(&std::fs::read(&p).unwrap()).unwrap();
            }
        }
    }
    zip.finish().unwrap();
    out.to_path_buf()
}

/// Both fixture FMUs as `.fmu` archives in `dir` (LinearLag.fmu, LinearGain.fmu).
pub fn fixture_archives(dir: &Path) -> (PathBuf, PathBuf) {
    let lag = lag_folder(&dir.join("src"));
    let gain = gain_folder(&dir.join("src"));
    (
        zip_folder(&lag, &dir.join("LinearLag.fmu")),
        zip_folder(&gain, &dir.join("LinearGain.fmu")),
    )
}
