//! Real-time set-up of the cycle thread: memory locked, stack prefaulted, SCHED_FIFO at the
//! configured priority, pinned to the configured CPU, and the CPUs kept out of deep idle
//! states (a PM QoS request of zero latency, as cyclictest makes). Each step is applied or
//! reported with its reason; `--require-rt` makes a failed step fatal.

use nix::sched::{sched_setaffinity, CpuSet};
use nix::sys::mman::{mlockall, MlockAllFlags};
use nix::unistd::Pid;

use crate::sections::CycleConfig;

/// Bytes of stack touched before the first cycle, so that the cycle never faults a stack
/// page in (with memory locked, the pages then stay).
pub const STACK_PREFAULT: usize = 256 * 1024;

/// One set-up step and what became of it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RtStep {
    /// What was attempted.
    pub name: String,
    /// `Ok` when applied; the reason (errno and the remedy) when not.
    pub result: Result<(), String>,
}

/// All steps.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RtReport {
    /// In order.
    pub steps: Vec<RtStep>,
}

impl RtReport {
    /// `Err` naming every step that was not applied.
    pub fn require(&self) -> Result<(), String> {
        let failed: Vec<String> = self
            .steps
            .iter()
            .filter_map(|s| s.result.as_ref().err().map(|e| format!("{}: {e}", s.name)))
            .collect();
        if failed.is_empty() {
            Ok(())
        } else {
            Err(format!("--require-rt: {}", failed.join("; ")))
        }
    }
}

impl core::fmt::Display for RtReport {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        for s in &self.steps {
            match &s.result {
                Ok(()) => writeln!(f, "real-time: {}: applied", s.name)?,
                Err(e) => writeln!(f, "real-time: {}: NOT applied: {e}", s.name)?,
            }
        }
        Ok(())
    }
}

fn step(name: String, result: Result<(), String>) -> RtStep {
    RtStep { name, result }
}

/// Applies the set-up to the calling thread (the one that will run the cycle).
pub fn prepare(config: &CycleConfig) -> RtReport {
    let mut steps = Vec::new();
    steps.push(step(
        "mlockall(MCL_CURRENT | MCL_FUTURE)".into(),
        mlockall(MlockAllFlags::MCL_CURRENT | MlockAllFlags::MCL_FUTURE).map_err(|e| {
            format!("{e} (raise the memlock limit: LimitMEMLOCK=infinity or limits.conf)")
        }),
    ));
    prefault_stack();
    steps.push(step(
        format!("stack prefault ({} KiB)", STACK_PREFAULT / 1024),
        Ok(()),
    ));
    steps.push(step(
        format!("SCHED_FIFO priority {}", config.priority),
        set_fifo(config.priority),
    ));
    if let Some(cpu) = config.cpu {
        steps.push(step(format!("CPU affinity to CPU {cpu}"), pin(cpu)));
    }
    steps.push(step(
        format!("{CPU_DMA_LATENCY} = 0 us (no deep idle states)"),
        request_zero_wakeup_latency(),
    ));
    RtReport { steps }
}

/// The PM QoS device through which a process asks for a bound on the CPUs' wake-up latency
/// from idle; the request holds while the file stays open.
pub const CPU_DMA_LATENCY: &str = "/dev/cpu_dma_latency";

/// The open request, held until the process exits (a second run in the same process finds
/// it in place). Without it a CPU that idles between two cycles may enter a C-state whose
/// exit alone costs tens of microseconds on a PC; cyclictest makes the same request unless
/// told not to (`--laptop`), so without it the two would not be compared on equal terms.
static LATENCY_REQUEST: std::sync::OnceLock<std::fs::File> = std::sync::OnceLock::new();

fn request_zero_wakeup_latency() -> Result<(), String> {
    use std::io::Write;
    if LATENCY_REQUEST.get().is_some() {
        return Ok(());
    }
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .open(CPU_DMA_LATENCY)
        .map_err(|e| {
            format!("{e} (needs write access to {CPU_DMA_LATENCY}: root or a udev rule)")
        })?;
    // The kernel reads a binary s32 [us]; 0 asks for the shallowest idle state only.
    file.write_all(&0i32.to_ne_bytes())
        .map_err(|e| format!("{e} (writing the request to {CPU_DMA_LATENCY})"))?;
    let _ = LATENCY_REQUEST.set(file);
    Ok(())
}

#[inline(never)]
fn prefault_stack() {
    let mut block = [0u8; STACK_PREFAULT];
    // Writes every page; black_box keeps the compiler from removing them.
    for i in (0..STACK_PREFAULT).step_by(4096) {
        block[i] = 1;
    }
    std::hint::black_box(&mut block);
}

/// SCHED_FIFO at `priority` for the calling thread, or why not.
pub(crate) fn set_fifo(priority: i32) -> Result<(), String> {
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self() is the calling thread, always valid; `param` is a valid
    // sched_param that outlives the call, which only reads it.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(format!(
            "{} (needs CAP_SYS_NICE or an rtprio limit >= {priority}: LimitRTPRIO in the unit)",
            nix::errno::Errno::from_raw(rc)
        ))
    }
}

/// Puts the calling thread back to the normal scheduler (SCHED_OTHER): threads inherit the
/// policy of the thread that starts them, and a helper thread (the logger of a second run,
/// started from the cycle's thread) must never compete with the cycle. Best effort: a
/// thread that cannot lower its own priority keeps it.
pub fn normal_priority() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: as in `set_fifo`: the calling thread and a valid, outliving sched_param.
    let _ = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_OTHER, &param) };
}

/// What a helper thread (the logger, the host interface) does first: the normal scheduler,
/// and, when the cycle has a CPU of its own (`cycle.cpu`), every other CPU the process may
/// use. On a kernel without full preemption (PREEMPT_NONE, the stock server kernels) a
/// helper's system call on the cycle's CPU (the logger writing its CSV) delays the cycle's
/// wake-up until it returns, whatever the priorities. Best effort: with no other CPU
/// allowed, the helper stays where it is.
pub fn housekeeping(cycle_cpu: Option<usize>) {
    normal_priority();
    let Some(cpu) = cycle_cpu else {
        return;
    };
    let Ok(mut allowed) = nix::sched::sched_getaffinity(Pid::from_raw(0)) else {
        return;
    };
    let others = (0..CpuSet::count()).any(|c| c != cpu && allowed.is_set(c).unwrap_or(false));
    if others && allowed.unset(cpu).is_ok() {
        let _ = sched_setaffinity(Pid::from_raw(0), &allowed);
    }
}

fn pin(cpu: usize) -> Result<(), String> {
    let mut set = CpuSet::new();
    set.set(cpu).map_err(|e| format!("CPU {cpu}: {e}"))?;
    sched_setaffinity(Pid::from_raw(0), &set)
        .map_err(|e| format!("{e} (is CPU {cpu} online and allowed for this process?)"))
}
