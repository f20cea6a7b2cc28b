//! ethercrab's MainDevice over a real raw socket (feature `ethercat`): its std TX/RX task
//! (`ethercrab::std::tx_rx_task`, an AF_PACKET socket) on one end of a veth pair, the
//! emulated ESC line served on the other, inside a network namespace the test makes and
//! deletes. Skipped with the reason where namespaces cannot be made (not root).
#![cfg(feature = "ethercat")]

mod emulator;
mod veth;

use std::sync::mpsc;
use std::time::Duration;

use dualv_runtime::ethercat::{crab, Direction};
use emulator::esc::{AlState, Line, STATION_ADDRESS};
use ethercrab::error::Error;
use ethercrab::subdevice_group::DcConfiguration;
use ethercrab::{
    Command, DcSync, MainDevice, MainDeviceConfig, PduStorage, SubDeviceState, Timeouts,
};
use futures_lite::future::block_on;
use veth::drive_line::{drive_line, image, startup_plan};
use veth::frame_server::FrameServer;
use veth::namespace::{Namespace, Unavailable, MAINDEVICE_END};

const FRAMES: usize = 16;
const FRAME_DATA: usize = PduStorage::element_size(1100);
const MAX_SUBDEVICES: usize = 8;
const MAX_PDI: usize = 256;

/// The namespace, or `None` after printing why the test is skipped.
fn namespace_or_skip() -> Option<Namespace> {
    match Namespace::create() {
        Ok(namespace) => Some(namespace),
        Err(Unavailable(reason)) => {
            veth::skip(&reason);
            None
        }
    }
}

/// Releases the MainDevice's PDU loop when the test ends (also by panic), which ends the
/// TX/RX task, so the scope joining it does not wait forever.
struct Release<'sto>(Option<MainDevice<'sto>>);

impl Drop for Release<'_> {
    fn drop(&mut self) {
        if let Some(maindevice) = self.0.take() {
            // SAFETY: no SubDevice group of this MainDevice exists or is used afterwards
            // (the tests here make none), and the storage is not reused.
            let _ = unsafe { maindevice.release_all() };
        }
    }
}

/// `test` against a MainDevice whose frames go out through ethercrab's raw socket on
/// `MAINDEVICE_END`, entered into `namespace` on the TX/RX thread.
fn with_maindevice_over_veth<T>(
    namespace: &Namespace,
    test: impl FnOnce(&MainDevice<'_>) -> T,
) -> T {
    let storage = PduStorage::<FRAMES, FRAME_DATA>::new();
    let (tx, rx, pdu_loop) = storage.try_split().expect("split once");
    // Generous: they only bound a hang. On the loaded 2-core machine an answer took
    // longer than ethercrab's 10 ms for an SII read, and once longer than 200 ms while
    // another test ran the DC synchronisation.
    let timeouts = Timeouts {
        pdu: Duration::from_secs(2),
        eeprom: Duration::from_secs(2),
        ..Timeouts::default()
    };
    // The emulated clocks do not drift: 1000 static synchronisation rounds rather than
    // 10 000 keep the DC test's traffic small on the shared machine.
    let config = MainDeviceConfig {
        dc_static_sync_iterations: 1000,
        ..MainDeviceConfig::default()
    };
    let release = Release(Some(MainDevice::new(pdu_loop, timeouts, config)));
    let name = namespace.name();
    std::thread::scope(|s| {
        let (ready_tx, ready_rx) = mpsc::channel();
        let io = s.spawn(move || -> Result<(), String> {
            Namespace::enter_named(name).map_err(|e| format!("entering {name}: {e}"))?;
            let task = ethercrab::std::tx_rx_task(MAINDEVICE_END, tx, rx)
                .map_err(|e| format!("ethercrab raw socket on {MAINDEVICE_END}: {e}"))?;
            let _ = ready_tx.send(());
            block_on(task)
                .map(drop)
                .map_err(|e| format!("ethercrab TX/RX task: {e}"))
        });
        if ready_rx.recv().is_err() {
            drop(release);
            panic!("{}", io.join().expect("TX/RX thread").unwrap_err());
        }
        let result = test(release.0.as_ref().expect("not yet released"));
        drop(release);
        io.join().expect("TX/RX thread").expect("TX/RX task");
        result
    })
}

#[test]
fn ethercrab_counts_four_subdevices_over_veth() {
    let Some(namespace) = namespace_or_skip() else {
        return;
    };
    let server = FrameServer::start(&namespace, Line::new(4)).expect("frame server");
    with_maindevice_over_veth(&namespace, |maindevice| {
        let esc_type = block_on(Command::brd(0x0000).with_wkc(4).receive::<u8>(maindevice));
        assert_eq!(esc_type.expect("BRD over veth"), 0x11);
        let wrong = block_on(Command::brd(0x0000).with_wkc(3).receive::<u8>(maindevice));
        assert!(
            matches!(
                wrong,
                Err(Error::WorkingCounter {
                    expected: 3,
                    received: 4
                })
            ),
            "{wrong:?}"
        );
    });
    // Both answers came through the socket of the line's end, not a shortcut.
    assert_eq!(server.served(), 2);
    server.finish().expect("frame server");
}

#[test]
fn ethercrab_sets_station_addresses_over_veth_and_the_line_holds_them() {
    let Some(namespace) = namespace_or_skip() else {
        return;
    };
    let server = FrameServer::start(&namespace, Line::new(4)).expect("frame server");
    let register = STATION_ADDRESS as u16;
    with_maindevice_over_veth(&namespace, |maindevice| {
        for position in 0..4u16 {
            let write = Command::apwr(position, register).send(maindevice, 0x1000 + position);
            block_on(write).expect("APWR");
        }
        for position in 0..4u16 {
            let read = Command::fprd(0x1000 + position, register).receive::<u16>(maindevice);
            assert_eq!(block_on(read).expect("FPRD"), 0x1000 + position);
        }
        // No SubDevice answers a fifth position: the frame comes back with working
        // counter 0.
        let missing = Command::aprd(4, register).receive::<u16>(maindevice);
        assert!(block_on(missing).is_err());
    });
    // What the frames wrote is in the emulated registers, read without the bus.
    for (position, esc) in server.line().escs.iter().enumerate() {
        let address = &esc.registers[STATION_ADDRESS..STATION_ADDRESS + 2];
        assert_eq!(
            u16::from_le_bytes([address[0], address[1]]),
            0x1000 + position as u16
        );
    }
    server.finish().expect("frame server");
}

#[test]
fn ethercrab_takes_the_emulated_drives_to_op_over_veth_and_exchanges_process_data() {
    let Some(namespace) = namespace_or_skip() else {
        return;
    };
    let (line, descriptions) = drive_line(4);
    let server = FrameServer::start(&namespace, line).expect("frame server");
    let inputs: Vec<Vec<u8>> = (0..4)
        .map(|p| image(p, Direction::Tx, descriptions[p].pdo_bytes(Direction::Tx)))
        .collect();
    let outputs: Vec<Vec<u8>> = (0..4)
        .map(|p| image(p, Direction::Rx, descriptions[p].pdo_bytes(Direction::Rx)))
        .collect();
    const CYCLES: u64 = 10;
    with_maindevice_over_veth(&namespace, |maindevice| {
        let group = block_on(
            maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercrab::std::ethercat_now),
        )
        .expect("init_single_group over veth");
        for (subdevice, d) in group.iter(maindevice).zip(&descriptions) {
            let identity = subdevice.identity();
            assert_eq!(
                (identity.vendor_id, identity.product_id, identity.serial),
                (d.identity.vendor_id, d.identity.product_code, d.serial)
            );
            assert_eq!(subdevice.name(), d.name);
        }
        // The runtime's PRE-OP SDOs (PDO assignment and mapping, mode, torque limit), by
        // CoE through the raw socket: the drives have no PDO assigned.
        let plan = startup_plan(&descriptions);
        for (subdevice, drive_plan) in group.iter(maindevice).zip(&plan.drives) {
            block_on(crab::download(&subdevice, drive_plan)).expect("PRE-OP SDOs over veth");
        }
        let group = block_on(group.into_op(maindevice)).unwrap_or_else(|e| {
            let line = server.line();
            let refused: Vec<String> = (0..4)
                .map(|p| format!("{p}: {:?} {:?}", line.al_state(p), line.escs[p].al_error()))
                .collect();
            panic!("OP over veth: {e}; AL state and error by position: {refused:?}")
        });
        for (position, subdevice) in group.iter(maindevice).enumerate() {
            subdevice
                .io_raw_mut()
                .outputs()
                .copy_from_slice(&outputs[position]);
            server.line().set_inputs(position, &inputs[position]);
        }
        for _ in 0..CYCLES {
            let response = block_on(group.tx_rx(maindevice)).expect("tx_rx over veth");
            assert_eq!(response.working_counter, plan.expected_working_counter);
            assert!(response
                .subdevice_states
                .iter()
                .all(|s| *s == SubDeviceState::Op));
        }
        for (position, subdevice) in group.iter(maindevice).enumerate() {
            assert_eq!(*subdevice.inputs_raw(), *inputs[position]);
        }
    });
    let line = server.line();
    for (position, expected) in outputs.iter().enumerate() {
        assert_eq!(line.al_state(position), AlState::Op);
        assert_eq!(line.outputs(position), expected.as_slice());
        assert_eq!(line.output_writes(position), CYCLES);
    }
    drop(line);
    server.finish().expect("frame server");
}

#[test]
fn ethercrab_configures_dc_over_veth_and_tx_rx_dc_wakes_on_the_sync0_grid() {
    const CYCLE_NS: u64 = 1_000_000;
    const CYCLES: usize = 10;
    let Some(namespace) = namespace_or_skip() else {
        return;
    };
    let (line, descriptions) = drive_line(4);
    let server = FrameServer::start(&namespace, line).expect("frame server");
    with_maindevice_over_veth(&namespace, |maindevice| {
        let mut group = block_on(
            maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(ethercrab::std::ethercat_now),
        )
        .expect("init_single_group over veth");
        let plan = startup_plan(&descriptions);
        for (subdevice, drive_plan) in group.iter(maindevice).zip(&plan.drives) {
            block_on(crab::download(&subdevice, drive_plan)).expect("PRE-OP SDOs over veth");
        }
        for mut subdevice in group.iter_mut(maindevice) {
            subdevice.set_dc_sync(DcSync::Sync0);
        }
        let dc = DcConfiguration {
            start_delay: Duration::from_millis(10),
            sync0_period: Duration::from_nanos(CYCLE_NS),
            sync0_shift: Duration::ZERO,
        };
        let group = block_on(group.into_pre_op_pdi(maindevice)).expect("PDI");
        let group = block_on(group.configure_dc_sync(maindevice, dc)).expect("DC over veth");
        let group = block_on(group.into_op(maindevice)).expect("OP over veth");
        let sync0 = {
            let line = server.line();
            let sync0 = line.sync0(0).expect("SYNC0 active");
            assert!((1..4).all(|i| line.sync0(i) == Some(sync0)));
            sync0
        };
        assert_eq!(sync0.cycle as u64, CYCLE_NS);
        let (mut first_time, mut last_time) = (None, 0);
        let (mut wait, mut slept) = (Duration::ZERO, Duration::ZERO);
        for _ in 0..CYCLES {
            // Sleeps between two readings only, so all of them count below.
            std::thread::sleep(wait);
            slept += wait;
            let response = block_on(group.tx_rx_dc(maindevice)).expect("tx_rx_dc over veth");
            assert_eq!(response.working_counter, plan.expected_working_counter);
            let cycle = response.extra;
            assert!(cycle.dc_system_time > last_time);
            first_time.get_or_insert(cycle.dc_system_time);
            last_time = cycle.dc_system_time;
            let wake = cycle.dc_system_time + cycle.next_cycle_wait.as_nanos() as u64;
            assert_eq!(
                wake % CYCLE_NS,
                sync0.start % CYCLE_NS,
                "wakes on the SYNC0 grid"
            );
            wait = cycle.next_cycle_wait;
        }
        // The reference's system time ran with the real clock while the MainDevice slept
        // (the frames' own wire time alone gives tens of microseconds).
        let ran = Duration::from_nanos(last_time - first_time.expect("cycles"));
        assert!(
            ran >= slept,
            "system time ran {ran:?} while {slept:?} were slept"
        );
    });
    server.finish().expect("frame server");
}

#[test]
fn the_namespace_is_deleted_after_the_test_also_when_it_panics() {
    let Some(namespace) = namespace_or_skip() else {
        return;
    };
    let name = namespace.name().to_owned();
    assert!(Namespace::exists(&name), "{name} not made");
    drop(namespace);
    assert!(!Namespace::exists(&name), "{name} left behind");

    let mut name = String::new();
    let failed = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let namespace = Namespace::create().expect("made above, so here too");
        name = namespace.name().to_owned();
        panic!("a failing test");
    }));
    assert!(failed.is_err());
    assert!(
        !name.is_empty() && !Namespace::exists(&name),
        "{name} left behind"
    );
}
