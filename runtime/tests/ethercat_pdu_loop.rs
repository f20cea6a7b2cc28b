//! ethercrab's MainDevice against the emulated ESC line, in-process through its `PduTx` /
//! `PduRx` (feature `ethercat`): deterministic, no network. The bus scan's physical and
//! broadcast datagrams, `init_single_group` reading identities and names from the SII
//! generated from the drives' descriptions and reaching PRE-OP, mailboxes through SM0/SM1,
//! SAFE-OP and OP with process data exchanged by LRW, and the DC registers.
#![cfg(feature = "ethercat")]

mod emulator;

use std::sync::{Arc, Mutex};

use dualv_runtime::ethercat::startup::Identity;
use emulator::description::DriveDescription;
use emulator::esc::{AlState, Esc, Line, STATION_ADDRESS};
use emulator::mailbox::MailboxHandler;
use emulator::pdu_loop::{block_on, with_line};
use ethercrab::error::Error;
use std::time::Duration;

use ethercrab::subdevice_group::DcConfiguration;
use ethercrab::{Command, DcSync, SubDeviceState};

const MAX_SUBDEVICES: usize = 8;
const MAX_PDI: usize = 256;

/// Every mailbox seen, answered with itself.
#[derive(Clone, Default)]
struct Echo(Arc<Mutex<Vec<Vec<u8>>>>);

impl MailboxHandler for Echo {
    fn handle(&mut self, request: &[u8]) -> Option<Vec<u8>> {
        self.0.lock().unwrap().push(request.to_vec());
        Some(request.to_vec())
    }
}

fn identity(position: u32) -> Identity {
    Identity {
        vendor_id: 0x0000_0A5D,
        product_code: 0x0001_0400 + position,
    }
}

/// Drives at positions 0..n, without CoE (PDOs from the SII), each with its own identity,
/// serial and name and a local clock started at a different time.
fn drives(n: u32, mailbox: &Echo) -> Line {
    Line::of(
        (0..n)
            .map(|i| {
                let mut d = DriveDescription::cia402(identity(i), &format!("Servo q{}", i + 1));
                d.serial = 1000 + i;
                d.coe = false;
                Esc::drive(d, Box::new(mailbox.clone()), 1_000_000 * u64::from(i + 1))
            })
            .collect(),
    )
}

#[test]
fn ethercrab_counts_four_subdevices_by_broadcast_read() {
    with_line(Line::new(4), |maindevice, _| {
        let esc_type = block_on(Command::brd(0x0000).with_wkc(4).receive::<u8>(maindevice));
        assert_eq!(esc_type.unwrap(), 0x11);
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
}

#[test]
fn ethercrab_sets_station_addresses_by_position_and_reads_them_back() {
    let register = STATION_ADDRESS as u16;
    with_line(Line::new(4), |maindevice, _| {
        for position in 0..4u16 {
            let write = Command::apwr(position, register).send(maindevice, 0x1000 + position);
            block_on(write).expect("APWR");
        }
        for position in 0..4u16 {
            let read = Command::fprd(0x1000 + position, register).receive::<u16>(maindevice);
            assert_eq!(block_on(read).expect("FPRD"), 0x1000 + position);
        }
        // No SubDevice answers a fifth position.
        let missing = Command::aprd(4, register).receive::<u16>(maindevice);
        assert!(block_on(missing).is_err());
    });
}

#[test]
fn init_single_group_reads_each_sii_and_reaches_pre_op() {
    let echo = Echo::default();
    with_line(drives(4, &echo), |maindevice, line| {
        let group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        assert_eq!(group.len(), 4);
        for (i, subdevice) in group.iter(maindevice).enumerate() {
            let id = subdevice.identity();
            assert_eq!(id.vendor_id, 0x0000_0A5D);
            assert_eq!(id.product_id, 0x0001_0400 + i as u32);
            assert_eq!(id.revision, 0x0001_0000);
            assert_eq!(id.serial, 1000 + i as u32);
            assert_eq!(subdevice.name(), format!("Servo q{}", i + 1));
            assert_eq!(subdevice.configured_address(), 0x1000 + i as u16);
            let state = block_on(subdevice.status()).expect("status");
            assert_eq!(state.0, SubDeviceState::PreOp);
        }
        let line = line.lock().unwrap();
        assert!((0..4).all(|i| line.al_state(i) == AlState::PreOp));
    });
    // ethercrab's scan sends no mailbox of its own to a SubDevice without CoE.
    assert!(echo.0.lock().unwrap().is_empty());
}

#[test]
fn a_mailbox_written_into_sm0_reaches_the_handler_and_its_reply_comes_back_in_sm1() {
    let echo = Echo::default();
    with_line(drives(2, &echo), |maindevice, _| {
        block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        // A CoE mailbox of 10 bytes after the header, padded to the SM's 128 bytes, to the
        // drive at 0x1001.
        let mut request = [0u8; 128];
        request[..8].copy_from_slice(&[10, 0, 0, 0, 0, 0x13, 0x00, 0x20]);
        request[8..16].copy_from_slice(&[0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0]);
        block_on(Command::fpwr(0x1001, 0x1000).send(maindevice, request)).expect("SM0");
        // SM1's status (0x080D) shows the reply; reading the whole mailbox empties it.
        let status = block_on(Command::fprd(0x1001, 0x080D).receive::<u8>(maindevice));
        assert_eq!(status.expect("SM1 status") & 0x08, 0x08);
        let reply = block_on(Command::fprd(0x1001, 0x1080).receive::<[u8; 128]>(maindevice));
        assert_eq!(reply.expect("SM1"), request);
        let empty = block_on(Command::fprd(0x1001, 0x1080).receive::<[u8; 128]>(maindevice));
        assert!(
            matches!(
                empty,
                Err(Error::WorkingCounter {
                    expected: 1,
                    received: 0
                })
            ),
            "{empty:?}"
        );
    });
    // The handler got the mailbox cut to its header's length; the other drive got none.
    let seen = echo.0.lock().unwrap();
    assert_eq!(seen.len(), 1);
    assert_eq!(seen[0].len(), 16);
}

#[test]
fn the_group_reaches_op_and_lrw_exchanges_each_drives_process_data() {
    let echo = Echo::default();
    with_line(drives(4, &echo), |maindevice, line| {
        let group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        let group = block_on(group.into_op(maindevice)).expect("OP");
        // RxPDO 5 bytes (controlword, mode, torque), TxPDO 14 bytes per drive.
        for (i, subdevice) in group.iter(maindevice).enumerate() {
            assert_eq!(subdevice.inputs_raw().len(), 14);
            let mut io = subdevice.io_raw_mut();
            assert_eq!(io.outputs().len(), 5);
            io.outputs()
                .copy_from_slice(&[0x0F, 0x00, 10, i as u8, 0x01]);
        }
        {
            let mut line = line.lock().unwrap();
            for i in 0..4 {
                assert_eq!(line.al_state(i), AlState::Op);
                line.set_inputs(
                    i,
                    &[0x37, 0x02, i as u8, 0, 0, 0, 1, 2, 3, 4, 0xF4, 0x01, 0, 0],
                );
            }
        }
        for cycle in 1..=3u64 {
            let response = block_on(group.tx_rx(maindevice)).expect("tx_rx");
            // Each drive: +1 for its inputs read, +2 for its outputs written.
            assert_eq!(response.working_counter, 12);
            assert!(response
                .subdevice_states
                .iter()
                .all(|s| *s == SubDeviceState::Op));
            let line = line.lock().unwrap();
            for i in 0..4 {
                assert_eq!(line.outputs(i), [0x0F, 0x00, 10, i as u8, 0x01]);
                assert_eq!(line.output_writes(i), cycle);
            }
        }
        for (i, subdevice) in group.iter(maindevice).enumerate() {
            let inputs = subdevice.inputs_raw();
            assert_eq!(
                *inputs,
                [0x37, 0x02, i as u8, 0, 0, 0, 1, 2, 3, 4, 0xF4, 0x01, 0, 0]
            );
        }
    });
}

#[test]
fn dc_aligns_the_system_times_activates_sync0_and_tx_rx_dc_waits_for_the_next_pulse() {
    const CYCLE_NS: u64 = 1_000_000;
    let echo = Echo::default();
    with_line(drives(4, &echo), |maindevice, line| {
        let now = || line.lock().unwrap().now();
        let mut group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(now)).expect("init");
        {
            // The local clocks started 1 ms apart; after the scan's delay measurement and
            // static synchronisation every ESC's system time is the reference's.
            let line = line.lock().unwrap();
            let reference = line.system_time(0);
            for i in 1..4 {
                assert_eq!(line.system_time(i), reference, "drive {i}");
            }
        }
        for mut subdevice in group.iter_mut(maindevice) {
            subdevice.set_dc_sync(DcSync::Sync0);
        }
        let dc = DcConfiguration {
            start_delay: Duration::from_millis(10),
            sync0_period: Duration::from_nanos(CYCLE_NS),
            sync0_shift: Duration::ZERO,
        };
        // configure_dc_sync keeps the PDI it is given: the FMMUs first, or SAFE-OP is
        // refused with 0x001D (SM2 not configured).
        let group = block_on(group.into_pre_op_pdi(maindevice)).expect("PDI");
        let group = block_on(group.configure_dc_sync(maindevice, dc)).expect("DC");
        let group = block_on(group.into_op(maindevice)).expect("OP");
        let start = {
            let line = line.lock().unwrap();
            let sync0 = line.sync0(0).expect("SYNC0 active");
            assert_eq!(sync0.cycle as u64, CYCLE_NS);
            assert_eq!(sync0.start % CYCLE_NS, 0);
            assert!((1..4).all(|i| line.sync0(i) == Some(sync0)));
            sync0.start
        };
        for _ in 0..3 {
            let expected_time = line.lock().unwrap().system_time(0);
            let response = block_on(group.tx_rx_dc(maindevice)).expect("tx_rx_dc");
            assert_eq!(response.working_counter, 12);
            let cycle = response.extra;
            // The FRMW read the reference's system time as the frame passed it.
            assert_eq!(cycle.dc_system_time, expected_time);
            let wake = cycle.dc_system_time + cycle.next_cycle_wait.as_nanos() as u64;
            assert!(wake > cycle.dc_system_time);
            assert_eq!(wake % CYCLE_NS, start % CYCLE_NS, "wakes on the SYNC0 grid");
            line.lock()
                .unwrap()
                .advance(cycle.next_cycle_wait.as_nanos() as u64);
        }
    });
}
