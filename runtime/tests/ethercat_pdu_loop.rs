//! ethercrab's MainDevice against the emulated ESC line, in-process through its `PduTx` /
//! `PduRx` (feature `ethercat`): deterministic, no network. The bus scan's physical and
//! broadcast datagrams, `init_single_group` reading identities and names from the SII
//! generated from the drives' descriptions and reaching PRE-OP, mailboxes through SM0/SM1,
//! SAFE-OP and OP with process data exchanged by LRW, and the DC registers.
#![cfg(feature = "ethercat")]

mod emulator;

use std::sync::{Arc, Mutex};

use dualv_runtime::ethercat::objects::default_mapping;
use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::Direction;
use emulator::coe::CoeServer;
use emulator::description::DriveDescription;
use emulator::dictionary::{abort, Dictionary, DEVICE_NAME};
use emulator::esc::{AlState, AlStatusCode, Esc, Line, STATION_ADDRESS};
use emulator::mailbox::MailboxHandler;
use emulator::pdu_loop::{block_on, with_line};
use ethercrab::error::Error;
use std::time::Duration;

use ethercrab::subdevice_group::DcConfiguration;
use ethercrab::{Command, DcSync, MainDevice, SubDeviceGroup, SubDeviceState};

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

/// CoE drives (the CoE server over each drive's dictionary) in their factory state.
fn coe_drives(n: u32) -> Line {
    coe_drives_of(n, |dictionary| dictionary)
}

/// CoE drives, each dictionary from the factory's through `prepare`.
fn coe_drives_of(n: u32, prepare: fn(Dictionary) -> Dictionary) -> Line {
    Line::of(
        (0..n)
            .map(|i| {
                let d = DriveDescription::cia402(identity(i), &format!("Servo q{}", i + 1));
                let server = CoeServer::new(prepare(Dictionary::new(d.identity)), 128);
                Esc::drive(d, Box::new(server), 0)
            })
            .collect(),
    )
}

#[test]
fn sdo_uploads_and_downloads_pass_through_the_mailbox_to_the_coe_server() {
    with_line(coe_drives(2), |maindevice, _| {
        let group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        let drive = group.subdevice(maindevice, 1).expect("position 1");
        let vendor: u32 = block_on(drive.sdo_read(0x1018, 1)).expect("0x1018:1");
        let product: u32 = block_on(drive.sdo_read(0x1018, 2)).expect("0x1018:2");
        assert_eq!((vendor, product), (0x0000_0A5D, 0x0001_0401));
        // Longer than a mailbox: a segmented upload. ethercrab 0.7.1 decodes every SDO
        // reply's command as an initiate's (codes 1, 2, 3, 4) and so cannot decode the
        // upload segment response (code 0, CiA 301): it fails after the first segment.
        // This documents the limitation; it fails when a fixed ethercrab reads the name.
        let name = block_on(drive.sdo_read::<heapless::String<256>>(0x1008, 0));
        assert!(
            matches!(name, Err(Error::Wire(_))) && format!("{name:?}").contains("InvalidValue"),
            "{name:?} (the name is {DEVICE_NAME:?})"
        );
        block_on(drive.sdo_write(0x6060, 0, 10i8)).expect("mode CST");
        let mode: i8 = block_on(drive.sdo_read(0x6060, 0)).expect("0x6060");
        assert_eq!(mode, 10);
        // The drive's refusal comes back as ethercrab's abort.
        let refused = block_on(drive.sdo_write(0x6060, 0, 99i8));
        assert!(
            matches!(refused, Err(Error::Mailbox(ethercrab::error::MailboxError::Aborted { code, .. })) if u32::from(code) == abort::BAD_VALUE),
            "{refused:?}"
        );
    });
}

#[test]
fn with_coe_ethercrab_sizes_the_process_data_from_the_pdo_assignment_it_reads_by_sdo() {
    with_line(coe_drives(4), |maindevice, line| {
        let group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        for subdevice in group.iter(maindevice) {
            for direction in [Direction::Rx, Direction::Tx] {
                assign(&subdevice, direction, &default_mapping(direction));
            }
        }
        assert_eq!(op_with_the_default_sizes(maindevice, group), 12);
        assert!((0..4).all(|i| line.lock().unwrap().output_writes(i) == 1));
    });
}

/// The group in OP, each drive's process data of the default mapping's sizes (14 bytes
/// in, 5 out); the working counter of one exchange.
fn op_with_the_default_sizes(
    maindevice: &MainDevice<'_>,
    group: SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI>,
) -> u16 {
    let group = block_on(group.into_op(maindevice)).expect("OP");
    for subdevice in group.iter(maindevice) {
        assert_eq!(subdevice.inputs_raw().len(), 14);
        assert_eq!(subdevice.outputs_raw().len(), 5);
    }
    block_on(group.tx_rx(maindevice))
        .expect("tx_rx")
        .working_counter
}

/// Factory drives ship with the default assignment (0x1C12:01 = 0x1600, 0x1C13:01 =
/// 0x1A00) as real drives do: ethercrab, which sizes the process data only from the
/// assignment it reads by SDO, reaches OP on them without a single download.
#[test]
fn ethercrab_reaches_op_on_factory_drives_from_their_default_assignment() {
    with_line(coe_drives(4), |maindevice, line| {
        let group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        assert_eq!(op_with_the_default_sizes(maindevice, group), 12);
        assert!((0..4).all(|i| line.lock().unwrap().al_state(i) == AlState::Op));
    });
}

/// PRE-OP SDOs: `entries` into the first mapping object of `direction`, assigned alone.
fn assign<S: std::ops::Deref<Target = ethercrab::SubDevice>>(
    subdevice: &ethercrab::SubDeviceRef<'_, S>,
    direction: Direction,
    entries: &[dualv_runtime::ethercat::MappedObject],
) {
    let (assign, pdo) = match direction {
        Direction::Rx => (0x1C12u16, 0x1600u16),
        Direction::Tx => (0x1C13, 0x1A00),
    };
    block_on(subdevice.sdo_write(assign, 0, 0u8)).expect("clear assignment");
    block_on(subdevice.sdo_write(pdo, 0, 0u8)).expect("clear mapping");
    for (sub, entry) in entries.iter().enumerate() {
        let value = entry.mapping_value();
        block_on(subdevice.sdo_write(pdo, sub as u8 + 1, value)).expect("entry");
    }
    block_on(subdevice.sdo_write(pdo, 0, entries.len() as u8)).expect("count");
    block_on(subdevice.sdo_write(assign, 1, pdo)).expect("assign");
    block_on(subdevice.sdo_write(assign, 0, 1u8)).expect("assign count");
}

/// One CoE drive in PRE-OP with the default RxPDO and a TxPDO of statusword and position
/// only (6 bytes instead of 14).
fn pre_op_with_short_tx(maindevice: &MainDevice<'_>) -> SubDeviceGroup<MAX_SUBDEVICES, MAX_PDI> {
    let group =
        block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
    let drive = group.subdevice(maindevice, 0).expect("position 0");
    assign(&drive, Direction::Rx, &default_mapping(Direction::Rx));
    assign(&drive, Direction::Tx, &default_mapping(Direction::Tx)[..2]);
    group
}

#[test]
fn a_shorter_mapping_needs_the_drive_told_its_pdo_sizes_or_safe_op_is_refused_with_0x001e() {
    with_line(coe_drives(1), |maindevice, line| {
        let refused = block_on(pre_op_with_short_tx(maindevice).into_safe_op(maindevice));
        assert!(refused.is_err());
        assert_eq!(
            line.lock().unwrap().al_error(0),
            Some(AlStatusCode::InvalidInputConfiguration)
        );
    });
    with_line(coe_drives(1), |maindevice, line| {
        let group = pre_op_with_short_tx(maindevice);
        line.lock().unwrap().set_pdo_sizes(0, 5, 6);
        let group = block_on(group.into_op(maindevice)).expect("OP");
        let drive = group.subdevice(maindevice, 0).expect("position 0");
        assert_eq!(drive.inputs_raw().len(), 6);
        line.lock()
            .unwrap()
            .set_inputs(0, &[0x37, 0x02, 0x10, 0x20, 0x30, 0x40]);
        let response = block_on(group.tx_rx(maindevice)).expect("tx_rx");
        assert_eq!(response.working_counter, 3);
        assert_eq!(*drive.inputs_raw(), [0x37, 0x02, 0x10, 0x20, 0x30, 0x40]);
    });
}

#[test]
fn safe_op_is_refused_with_0x001d_when_the_pdo_assignment_is_empty() {
    // A drive whose assignment was cleared: nothing assigned, so ethercrab configures SM2
    // with 0 bytes and the drive (expecting its 5-byte RxPDO) refuses SAFE-OP.
    with_line(
        coe_drives_of(1, Dictionary::without_pdo_assignment),
        |maindevice, line| {
            let group = block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0))
                .expect("init");
            let refused = block_on(group.into_safe_op(maindevice));
            assert!(refused.is_err());
            let line = line.lock().unwrap();
            assert_eq!(line.al_state(0), AlState::PreOp);
            assert_eq!(
                line.escs[0].al_error(),
                Some(AlStatusCode::InvalidOutputConfiguration)
            );
        },
    );
}

#[test]
fn ethercrab_writes_the_station_alias_into_the_sii_with_the_checksum_the_image_has() {
    let echo = Echo::default();
    with_line(drives(2, &echo), |maindevice, line| {
        let mut group =
            block_on(maindevice.init_single_group::<MAX_SUBDEVICES, MAX_PDI>(|| 0)).expect("init");
        let generated = line.lock().unwrap().escs[1].sii.clone();
        let mut drive = group.iter_mut(maindevice).nth(1).expect("position 1");
        // Rewriting the alias it has (0): ethercrab's own CRC-8 over the header words 0..=6
        // gives the checksum the image was generated with.
        block_on(drive.set_alias_address(0)).expect("alias 0");
        assert_eq!(line.lock().unwrap().escs[1].sii, generated);
        block_on(drive.set_alias_address(0x4321)).expect("alias 0x4321");
        let alias = block_on(drive.read_alias_address_from_eeprom(maindevice)).expect("read");
        assert_eq!(alias, 0x4321);
        let line = line.lock().unwrap();
        assert_eq!(line.escs[1].sii[8..10], [0x21, 0x43]);
        assert_ne!(line.escs[1].sii[14], generated[14]);
    });
}
