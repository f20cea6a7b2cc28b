//! A capture of the bus traffic of one test, for reading what a MainDevice and the emulated
//! line said to each other: with `DUALV_ECAT_CAPTURE=FILE.pcapng` set, tshark records the
//! EtherCAT frames on the MainDevice's veth end (`-f 'ether proto 0x88a4'`, as on a real
//! bus) until the namespace is deleted. Open it with `tshark -r FILE.pcapng -V` or Wireshark.

use std::io::{BufRead, BufReader};
use std::process::{Child, ChildStderr, Command, Stdio};

/// The environment variable naming the capture file.
pub const CAPTURE_VARIABLE: &str = "DUALV_ECAT_CAPTURE";

/// A running tshark; stopped (and its file complete) when dropped.
#[derive(Debug)]
pub struct Capture {
    tshark: Child,
    /// Kept open: tshark writes to it until it stops (a closed pipe would kill it by
    /// SIGPIPE before it flushes the file).
    stderr: BufReader<ChildStderr>,
}

impl Capture {
    /// Starts tshark in `namespace` on `interface` if `DUALV_ECAT_CAPTURE` is set; returns
    /// once it captures (tshark says "Capture started" on stderr), so no frame is missed.
    pub fn start_if_asked(namespace: &str, interface: &str) -> Result<Option<Capture>, String> {
        let Some(file) = std::env::var_os(CAPTURE_VARIABLE) else {
            return Ok(None);
        };
        let mut tshark = Command::new("ip")
            .args(["netns", "exec", namespace, "tshark", "-i", interface])
            .args(["-f", "ether proto 0x88a4", "-w"])
            .arg(&file)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| format!("{CAPTURE_VARIABLE} is set but tshark cannot run: {e}"))?;
        let stderr = tshark.stderr.take().expect("piped");
        let mut stderr = BufReader::new(stderr);
        let mut said = Vec::new();
        let mut line = String::new();
        while stderr.read_line(&mut line).is_ok_and(|n| n > 0) {
            if line.contains("Capture started") {
                return Ok(Some(Capture { tshark, stderr }));
            }
            said.push(std::mem::take(&mut line).trim_end().to_owned());
        }
        let _ = tshark.wait();
        Err(format!(
            "tshark did not start capturing: {}",
            said.join("; ")
        ))
    }
}

impl Drop for Capture {
    fn drop(&mut self) {
        // Frames of the last moment reach the file only after libpcap's buffer timeout:
        // stopped at once, a capture of this test's 18 frames had none; 1 s was enough.
        std::thread::sleep(std::time::Duration::from_millis(1000));
        // SIGINT lets tshark flush and close the file (SIGKILL would cut it).
        let pid = nix::unistd::Pid::from_raw(self.tshark.id() as i32);
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT);
        let _ = self.tshark.wait();
        // tshark's last words: how many frames it captured.
        let mut rest = String::new();
        let _ = std::io::Read::read_to_string(&mut self.stderr, &mut rest);
        eprintln!("tshark: {}", rest.trim().replace('\n', "; "));
    }
}
