//! A network namespace holding one veth pair, made with `ip` (iproute2) for one test and
//! deleted when dropped, also when the test panics. Where namespaces cannot be made (not
//! root, no iproute2, a container without CAP_SYS_ADMIN) the reason is returned for the
//! test to print as its skip.

use std::fs::File;
use std::process::Command;
use std::sync::atomic::{AtomicU32, Ordering};

use nix::sched::{setns, CloneFlags};

use super::capture::Capture;

/// The veth end the MainDevice (ethercrab, pysoem) opens.
pub const MAINDEVICE_END: &str = "ecat-main";
/// The veth end the emulated line is served on.
pub const LINE_END: &str = "ecat-line";

/// One namespace per call, unique across test runs running at the same time (pid) and the
/// tests of one run (counter).
static NEXT: AtomicU32 = AtomicU32::new(0);

/// A network namespace with the veth pair `MAINDEVICE_END` <-> `LINE_END`, both up.
#[derive(Debug)]
pub struct Namespace {
    name: String,
    /// Dropped before the namespace is deleted.
    capture: Option<Capture>,
}

/// Why the namespace could not be made: the test is skipped with this reason.
#[derive(Debug)]
pub struct Unavailable(pub String);

impl Namespace {
    /// Creates the namespace and its veth pair, or says why not.
    pub fn create() -> Result<Namespace, Unavailable> {
        // SAFETY: geteuid has no preconditions and cannot fail.
        if unsafe { libc::geteuid() } != 0 {
            return Err(Unavailable(
                "not root: `ip netns add` needs CAP_SYS_ADMIN".into(),
            ));
        }
        let name = format!(
            "dualv-ecat-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        );
        ip(&["netns", "add", &name]).map_err(Unavailable)?;
        // From here on, dropping deletes the namespace (and the veth pair in it).
        let mut namespace = Namespace {
            name,
            capture: None,
        };
        let n = namespace.name.as_str();
        let steps: [&[&str]; 3] = [
            &[
                "-n",
                n,
                "link",
                "add",
                MAINDEVICE_END,
                "type",
                "veth",
                "peer",
                "name",
                LINE_END,
            ],
            &["-n", n, "link", "set", MAINDEVICE_END, "up"],
            &["-n", n, "link", "set", LINE_END, "up"],
        ];
        for step in steps {
            ip(step).map_err(Unavailable)?;
        }
        // Asked for and failing is the test's failure, not a skip.
        namespace.capture = Capture::start_if_asked(&namespace.name, MAINDEVICE_END)
            .unwrap_or_else(|message| panic!("{message}"));
        Ok(namespace)
    }

    /// The namespace's name (for `ip netns exec NAME ...`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Moves the calling thread into the namespace (network namespaces are per thread):
    /// sockets it opens from then on are on the veth pair.
    pub fn enter(&self) -> std::io::Result<()> {
        Namespace::enter_named(&self.name)
    }

    /// `enter` by name, for a thread that holds no reference to the `Namespace`.
    pub fn enter_named(name: &str) -> std::io::Result<()> {
        let file = File::open(format!("/run/netns/{name}"))?;
        setns(&file, CloneFlags::CLONE_NEWNET).map_err(std::io::Error::from)
    }

    /// Whether `ip netns list` shows a namespace of this name.
    pub fn exists(name: &str) -> bool {
        Command::new("ip")
            .args(["netns", "list"])
            .output()
            .map(|out| {
                String::from_utf8_lossy(&out.stdout)
                    .lines()
                    .any(|line| line.split_whitespace().next() == Some(name))
            })
            .unwrap_or(false)
    }
}

impl Drop for Namespace {
    fn drop(&mut self) {
        drop(self.capture.take());
        if let Err(message) = ip(&["netns", "del", &self.name]) {
            eprintln!(
                "could not delete network namespace {}: {message}",
                self.name
            );
        }
    }
}

/// Runs `ip ARGS`; its stderr as the error.
fn ip(args: &[&str]) -> Result<(), String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("cannot run `ip` (iproute2): {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "`ip {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}
