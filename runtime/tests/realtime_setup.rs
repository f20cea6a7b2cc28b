//! Real-time set-up: every step is applied or reported with its reason, and
//! `--require-rt` turns a step that was not applied into an error that names it.

use dualv_runtime::config::CycleConfig;
use dualv_runtime::rt::prepare;

#[test]
fn each_step_is_reported_and_a_failed_one_is_fatal_when_required() {
    // A CPU that does not exist: the affinity step must fail, with its reason.
    let config = CycleConfig {
        cpu: Some(100_000),
        priority: 10,
        ..CycleConfig::default()
    };
    let report = std::thread::spawn(move || prepare(&config)).join().unwrap();
    let names: Vec<&str> = report.steps.iter().map(|s| s.name.as_str()).collect();
    assert!(names[0].starts_with("mlockall"), "{names:?}");
    assert!(names[1].starts_with("stack prefault"));
    assert_eq!(names[2], "SCHED_FIFO priority 10");
    assert_eq!(names[3], "CPU affinity to CPU 100000");
    assert!(
        names[4].starts_with("/dev/cpu_dma_latency = 0 us"),
        "{names:?}"
    );
    let affinity = report.steps[3].result.as_ref().unwrap_err();
    assert!(affinity.contains("100000"), "{affinity}");
    let required = report.require().unwrap_err();
    assert!(
        required.contains("CPU affinity to CPU 100000"),
        "{required}"
    );
    // Whatever this machine permits, a step that failed says why.
    for s in &report.steps {
        if let Err(reason) = &s.result {
            assert!(!reason.is_empty());
        }
    }
    print!("{report}");
}

#[test]
fn a_helper_thread_started_from_the_cycle_thread_returns_to_the_normal_scheduler() {
    let policy = || {
        // SAFETY: the calling thread; sched_getscheduler(0) only reads its policy.
        unsafe { libc::sched_getscheduler(0) }
    };
    let (fifo, helper) = std::thread::spawn(move || {
        let report = prepare(&CycleConfig {
            priority: 5,
            ..CycleConfig::default()
        });
        let fifo = report.steps[2].result.is_ok();
        let helper = std::thread::spawn(move || {
            dualv_runtime::rt::normal_priority();
            policy()
        })
        .join()
        .unwrap();
        (fifo, helper)
    })
    .join()
    .unwrap();
    if !fifo {
        eprintln!("skipped: SCHED_FIFO not permitted here");
        return;
    }
    assert_eq!(helper, libc::SCHED_OTHER);
}

#[test]
fn the_idle_latency_request_holds_zero_while_the_process_runs() {
    let report = prepare(&CycleConfig::default());
    let step = report
        .steps
        .iter()
        .find(|s| s.name.starts_with(dualv_runtime::rt::CPU_DMA_LATENCY))
        .expect("the PM QoS step is reported");
    if let Err(reason) = &step.result {
        eprintln!("skipped: {reason}");
        return;
    }
    // Reading the device gives the bound in force [us, s32], the smallest of all requests.
    use std::io::Read;
    let mut value = [0u8; 4];
    std::fs::File::open(dualv_runtime::rt::CPU_DMA_LATENCY)
        .and_then(|mut f| f.read_exact(&mut value))
        .expect("read the PM QoS target");
    assert_eq!(i32::from_ne_bytes(value), 0);
}

#[test]
fn a_helper_thread_stays_off_the_cycles_cpu() {
    use nix::sched::{sched_getaffinity, CpuSet};
    use nix::unistd::Pid;
    let allowed = |set: &CpuSet| {
        (0..CpuSet::count())
            .filter(|&c| set.is_set(c).unwrap_or(false))
            .collect::<Vec<usize>>()
    };
    let before = allowed(&sched_getaffinity(Pid::from_raw(0)).unwrap());
    if before.len() < 2 {
        eprintln!("skipped: this process may use only {before:?}");
        return;
    }
    let cycle_cpu = before[0];
    let after = std::thread::spawn(move || {
        dualv_runtime::rt::housekeeping(Some(cycle_cpu));
        allowed(&sched_getaffinity(Pid::from_raw(0)).unwrap())
    })
    .join()
    .unwrap();
    assert_eq!(after, before[1..].to_vec());
    // Without a CPU for the cycle, a helper may go anywhere it could before.
    let free = std::thread::spawn(move || {
        dualv_runtime::rt::housekeeping(None);
        allowed(&sched_getaffinity(Pid::from_raw(0)).unwrap())
    })
    .join()
    .unwrap();
    assert_eq!(free, before);
}
