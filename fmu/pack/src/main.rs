//! Builds DualVController.fmu and DualVPlant.fmu: compiles the two cdylibs (release), then
//! zips each with its modelDescription.xml, documentation/index.html and resources/ (all
//! generated from the variable tables and checked by the FMU crates' tests).
//!
//! `cargo run -p dualv-fmu-pack --release -- <outdir>`
#![deny(missing_docs)]

use std::fmt;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

use clap::Parser;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

/// Command line.
#[derive(Parser, Debug)]
#[command(about = "Builds the Dual-V .fmu archives")]
struct Args {
    /// Folder for the .fmu files (created if missing).
    outdir: PathBuf,
    /// Use the binaries already built instead of running cargo build.
    #[arg(long)]
    no_build: bool,
}

/// One FMU of the workspace.
struct Fmu {
    /// Crate folder, relative to the workspace root.
    dir: &'static str,
    /// Cargo package name.
    package: &'static str,
}

const FMUS: [Fmu; 2] = [
    Fmu {
        dir: "fmu/controller",
        package: "dualv-controller-fmu",
    },
    Fmu {
        dir: "fmu/plant",
        package: "dualv-plant-fmu",
    },
];

/// What can go wrong.
#[derive(Debug)]
enum PackError {
    /// A file could not be read or written.
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    /// cargo failed.
    Cargo { what: String },
    /// The XML has no modelIdentifier.
    NoIdentifier { path: PathBuf },
    /// Writing the archive failed.
    Zip {
        path: PathBuf,
        source: zip::result::ZipError,
    },
}

impl fmt::Display for PackError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PackError::Io { path, source } => write!(f, "{}: {source}", path.display()),
            PackError::Cargo { what } => write!(f, "cargo: {what}"),
            PackError::NoIdentifier { path } => {
                write!(f, "{}: no modelIdentifier attribute", path.display())
            }
            PackError::Zip { path, source } => write!(f, "{}: {source}", path.display()),
        }
    }
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> PackError + '_ {
    move |source| PackError::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn cargo() -> Command {
    Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()))
}

fn target_dir(root: &Path) -> Result<PathBuf, PackError> {
    let out = cargo()
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .current_dir(root)
        .output()
        .map_err(|e| PackError::Cargo {
            what: e.to_string(),
        })?;
    if !out.status.success() {
        return Err(PackError::Cargo {
            what: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| PackError::Cargo {
            what: format!("metadata: {e}"),
        })?;
    meta["target_directory"]
        .as_str()
        .map(PathBuf::from)
        .ok_or(PackError::Cargo {
            what: "metadata has no target_directory".into(),
        })
}

fn model_identifier(xml_path: &Path) -> Result<String, PackError> {
    let xml = std::fs::read_to_string(xml_path).map_err(io(xml_path))?;
    let key = "modelIdentifier=\"";
    let start = xml.find(key).ok_or(PackError::NoIdentifier {
        path: xml_path.to_path_buf(),
    })? + key.len();
    let end = xml[start..].find('"').ok_or(PackError::NoIdentifier {
        path: xml_path.to_path_buf(),
    })?;
    Ok(xml[start..start + end].to_owned())
}

fn add_file(
    zip: &mut ZipWriter<File>,
    name: &str,
    source: &Path,
    archive: &Path,
) -> Result<(), PackError> {
    let mut bytes = Vec::new();
    File::open(source)
        .and_then(|mut f| f.read_to_end(&mut bytes))
        .map_err(io(source))?;
    let options = SimpleFileOptions::default().compression_method(CompressionMethod::Deflated);
    zip.start_file(name, options)
        .map_err(|source| PackError::Zip {
            path: archive.to_path_buf(),
            source,
        })?;
    zip.write_all(&bytes).map_err(io(archive))
}

fn add_tree(
    zip: &mut ZipWriter<File>,
    prefix: &str,
    dir: &Path,
    archive: &Path,
) -> Result<(), PackError> {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .map_err(io(dir))?
        .collect::<Result<_, _>>()
        .map_err(io(dir))?;
    entries.sort_by_key(|e| e.file_name());
    for e in entries {
        let path = e.path();
        let name = format!("{prefix}/{}", e.file_name().to_string_lossy());
        if path.is_dir() {
            add_tree(zip, &name, &path, archive)?;
        } else {
            add_file(zip, &name, &path, archive)?;
        }
    }
    Ok(())
}

fn pack(root: &Path, target: &Path, fmu: &Fmu, outdir: &Path) -> Result<PathBuf, PackError> {
    let dir = root.join(fmu.dir);
    let xml = dir.join("modelDescription.xml");
    let id = model_identifier(&xml)?;
    let so = target
        .join("release")
        .join(format!("lib{}.so", fmu.package.replace('-', "_")));
    let archive = outdir.join(format!("{id}.fmu"));
    let file = File::create(&archive).map_err(io(&archive))?;
    let mut zip = ZipWriter::new(file);
    add_file(&mut zip, "modelDescription.xml", &xml, &archive)?;
    add_file(
        &mut zip,
        &format!("binaries/linux64/{id}.so"),
        &so,
        &archive,
    )?;
    add_file(
        &mut zip,
        "documentation/index.html",
        &dir.join("documentation/index.html"),
        &archive,
    )?;
    let resources = dir.join("resources");
    if resources.is_dir() {
        add_tree(&mut zip, "resources", &resources, &archive)?;
    }
    zip.finish().map_err(|source| PackError::Zip {
        path: archive.clone(),
        source,
    })?;
    Ok(archive)
}

fn run(args: &Args) -> Result<(), PackError> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let root = root.canonicalize().map_err(io(&root))?;
    if !args.no_build {
        let mut build = cargo();
        build.args(["build", "--release"]).current_dir(&root);
        for f in &FMUS {
            build.args(["-p", f.package]);
        }
        let status = build.status().map_err(|e| PackError::Cargo {
            what: e.to_string(),
        })?;
        if !status.success() {
            return Err(PackError::Cargo {
                what: format!("build failed ({status})"),
            });
        }
    }
    let target = target_dir(&root)?;
    std::fs::create_dir_all(&args.outdir).map_err(io(&args.outdir))?;
    for f in &FMUS {
        let archive = pack(&root, &target, f, &args.outdir)?;
        println!("{}", archive.display());
    }
    Ok(())
}

fn main() {
    let args = Args::parse();
    if let Err(e) = run(&args) {
        eprintln!("dualv-fmu-pack: {e}");
        std::process::exit(1);
    }
}
