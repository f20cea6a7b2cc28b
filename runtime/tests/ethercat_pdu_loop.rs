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
use ethercrab::{Command, SubDeviceState};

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
