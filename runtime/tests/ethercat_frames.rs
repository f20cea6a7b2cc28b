//! The emulated ESC line against frames written out by hand from ETG.1000.4 / ETG.1000.6 /
//! ETG.2010: broadcast read, auto-increment write, configured-address read, working
//! counters and addresses as they come back; AL state transitions and status codes, the SII
//! interface and image, mailbox sync managers, FMMUs with LRD/LWR/LRW, DC port times.

mod emulator;

use dualv_runtime::ethercat::startup::Identity;
use dualv_runtime::ethercat::ProcessObject;
use emulator::description::DriveDescription;
use emulator::esc::{Esc, FrameError, Line};
use emulator::mailbox::MailboxHandler;
use emulator::sii;

/// Ethernet header from 10:10:10:10:10:10 to broadcast, EtherType 0x88A4.
const ETHERNET: [u8; 14] = [
    0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x88, 0xA4,
];

fn frame(datagrams: &[u8]) -> Vec<u8> {
    let mut f = ETHERNET.to_vec();
    // EtherCAT header: length in bits 0..=10, type 1 (PDU) in bits 12..=15.
    f.extend((0x1000 | datagrams.len() as u16).to_le_bytes());
    f.extend(datagrams);
    f
}

#[test]
fn a_broadcast_read_counts_every_subdevice() {
    // BRD, index 1, ADP 0, ADO 0x0000 (type), 2 bytes, irq 0, data 0, wkc 0.
    let brd = [7, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0];
    let reply = Line::new(4).process(&frame(&brd)).unwrap();
    let expected = [7, 1, 4, 0, 0, 0, 2, 0, 0, 0, 0x11, 0, 4, 0];
    assert_eq!(&reply[16..], expected);
    // The first SubDevice set the U/L bit of the source MAC.
    assert_eq!(reply[6], 0x12);
    assert_eq!(&reply[..6], &ETHERNET[..6]);
}

#[test]
fn an_auto_increment_write_reaches_its_position_and_a_configured_read_finds_it() {
    // APWR to position 2 (ADP = -2 = 0xFFFE), ADO 0x0010, data 0x1234, more follows (bit 15).
    let mut datagrams = vec![
        2, 1, 0xFE, 0xFF, 0x10, 0x00, 2, 0x80, 0, 0, 0x34, 0x12, 0, 0,
    ];
    // FPRD station 0x1234, ADO 0x0010, 2 bytes.
    datagrams.extend([4, 2, 0x34, 0x12, 0x10, 0x00, 2, 0, 0, 0, 0, 0, 0, 0]);
    let mut line = Line::new(4);
    let reply = line.process(&frame(&datagrams)).unwrap();
    // APWR: the address counted up through four SubDevices, one wrote: wkc 1.
    assert_eq!(
        &reply[16..30],
        [2, 1, 0x02, 0x00, 0x10, 0x00, 2, 0x80, 0, 0, 0x34, 0x12, 1, 0]
    );
    // FPRD: read back, wkc 1.
    assert_eq!(
        &reply[30..],
        [4, 2, 0x34, 0x12, 0x10, 0x00, 2, 0, 0, 0, 0x34, 0x12, 1, 0]
    );
    assert_eq!(&line.escs[2].registers[0x10..0x12], [0x34, 0x12]);
    assert_eq!(&line.escs[1].registers[0x10..0x12], [0, 0]);
}

#[test]
fn a_datagram_for_no_subdevice_comes_back_with_wkc_zero() {
    // FPRD station 0x0999 (nobody), APRD position 5 of 4.
    let mut datagrams = vec![4, 1, 0x99, 0x09, 0x00, 0x00, 1, 0x80, 0, 0, 0, 0, 0];
    datagrams.extend([1, 2, 0xFB, 0xFF, 0x00, 0x00, 1, 0, 0, 0, 0, 0, 0]);
    let reply = Line::new(4).process(&frame(&datagrams)).unwrap();
    assert_eq!(
        &reply[16..29],
        [4, 1, 0x99, 0x09, 0, 0, 1, 0x80, 0, 0, 0, 0, 0]
    );
    assert_eq!(&reply[29..], [1, 2, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0, 0, 0, 0]);
}

#[test]
fn frames_that_are_not_ethercat_or_too_short_are_lost() {
    let mut ip = frame(&[7, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0, 0]);
    ip[12..14].copy_from_slice(&[0x08, 0x00]);
    assert_eq!(Line::new(1).process(&ip), Err(FrameError::NotEthercat));
    let cut = frame(&[7, 1, 0, 0, 0, 0, 2, 0, 0, 0, 0, 0]);
    assert_eq!(Line::new(1).process(&cut), Err(FrameError::Truncated));
}

// --- The ESC behind the datagrams: AL state machine, SII, mailboxes, FMMUs, DC. ---

/// One datagram (ETG.1000.4 Table 12): command, index, address (ADP, ADO or a logical
/// address), length with the "more datagrams follow" bit 15, IRQ 0, data, working counter 0.
fn datagram(cmd: u8, address: [u8; 4], data: &[u8], more: bool) -> Vec<u8> {
    let mut d = vec![cmd, 0];
    d.extend(address);
    d.extend((data.len() as u16 | if more { 0x8000 } else { 0 }).to_le_bytes());
    d.extend([0, 0]);
    d.extend(data);
    d.extend([0, 0]);
    d
}

/// ADP and ADO of a configured-address datagram.
fn station(adp: u16, ado: u16) -> [u8; 4] {
    let [a, b] = adp.to_le_bytes();
    let [c, d] = ado.to_le_bytes();
    [a, b, c, d]
}

/// Sends one datagram; its data and working counter as they come back.
fn exchange(line: &mut Line, cmd: u8, address: [u8; 4], data: &[u8]) -> (Vec<u8>, u16) {
    let reply = line
        .process(&frame(&datagram(cmd, address, data, false)))
        .unwrap();
    let body = &reply[16 + 10..];
    let (data, wkc) = body.split_at(data.len());
    (data.to_vec(), u16::from_le_bytes([wkc[0], wkc[1]]))
}

const FPRD: u8 = 4;
const FPWR: u8 = 5;
const BWR: u8 = 8;
const LRD: u8 = 10;
const LWR: u8 = 11;
const LRW: u8 = 12;

/// Mailbox handler answering each mailbox with itself.
struct Echo;

impl MailboxHandler for Echo {
    fn handle(&mut self, request: &[u8]) -> Option<Vec<u8>> {
        Some(request.to_vec())
    }
}

/// A drive with a 2-byte RxPDO (controlword) and a 2-byte TxPDO (statusword), its local
/// clock `local_at_zero` ns ahead of the bus clock.
fn small_drive(product: u32, local_at_zero: u64) -> Esc {
    let identity = Identity {
        vendor_id: 0x0000_0A5D,
        product_code: product,
    };
    let mut d = DriveDescription::cia402(identity, "Small");
    d.rx_mapping = vec![ProcessObject::Controlword.entry()];
    d.tx_mapping = vec![ProcessObject::Statusword.entry()];
    Esc::drive(d, Box::new(Echo), local_at_zero)
}

/// Two small drives at station addresses 0x1000 and 0x1001.
fn two_drives() -> Line {
    let mut line = Line::of(vec![small_drive(1, 5_000), small_drive(2, 9_000)]);
    for (position, esc) in line.escs.iter_mut().enumerate() {
        esc.registers[0x10..0x12].copy_from_slice(&(0x1000 + position as u16).to_le_bytes());
    }
    line
}

fn al_status(line: &mut Line, adp: u16) -> (u16, u16) {
    let (data, wkc) = exchange(line, FPRD, station(adp, 0x0130), &[0; 6]);
    assert_eq!(wkc, 1);
    (
        u16::from_le_bytes([data[0], data[1]]),
        u16::from_le_bytes([data[4], data[5]]),
    )
}

fn request_state(line: &mut Line, adp: u16, control: u16) {
    let (_, wkc) = exchange(line, FPWR, station(adp, 0x0120), &control.to_le_bytes());
    assert_eq!(wkc, 1);
}

/// SM0 at 0x1000 (128 bytes, mailbox, MainDevice writes: control 0x26) and SM1 at 0x1080
/// (mailbox, MainDevice reads: 0x22), both enabled (ETG.1000.4 Table 59).
const MAILBOX_SMS: [u8; 16] = [
    0x00, 0x10, 0x80, 0x00, 0x26, 0x00, 0x01, 0x00, //
    0x80, 0x10, 0x80, 0x00, 0x22, 0x00, 0x01, 0x00,
];

/// SM2 at 0x1100 (2 bytes, buffered, MainDevice writes: 0x64), SM3 at 0x1180 (0x20).
const PROCESS_DATA_SMS: [u8; 16] = [
    0x00, 0x11, 0x02, 0x00, 0x64, 0x00, 0x01, 0x00, //
    0x80, 0x11, 0x02, 0x00, 0x20, 0x00, 0x01, 0x00,
];

#[test]
fn init_to_op_is_refused_with_0x0011_until_acknowledged() {
    let mut line = two_drives();
    assert_eq!(al_status(&mut line, 0x1000), (0x0001, 0x0000));
    request_state(&mut line, 0x1000, 0x0008);
    // INIT with the error bit, "invalid requested state change".
    assert_eq!(al_status(&mut line, 0x1000), (0x0011, 0x0011));
    // A higher state is not taken while the error is pending.
    line.escs[0].registers[0x0800..0x0810].copy_from_slice(&MAILBOX_SMS);
    request_state(&mut line, 0x1000, 0x0002);
    assert_eq!(al_status(&mut line, 0x1000), (0x0011, 0x0011));
    // Acknowledged with the request: the error clears, the request is carried out.
    request_state(&mut line, 0x1000, 0x0012);
    assert_eq!(al_status(&mut line, 0x1000), (0x0002, 0x0000));
    // The other drive saw none of it.
    assert_eq!(al_status(&mut line, 0x1001), (0x0001, 0x0000));
}

#[test]
fn boot_unknown_states_and_a_missing_mailbox_are_refused_with_their_codes() {
    let mut line = two_drives();
    for (request, code) in [(0x0003, 0x0013), (0x0005, 0x0012), (0x0002, 0x0016)] {
        request_state(&mut line, 0x1000, request | 0x0010);
        assert_eq!(
            al_status(&mut line, 0x1000),
            (0x0011, code),
            "request {request:#06x}"
        );
    }
    // SM1 at the wrong address: still an invalid mailbox configuration.
    let mut sms = MAILBOX_SMS;
    sms[8] = 0x00;
    let (_, wkc) = exchange(&mut line, FPWR, station(0x1000, 0x0800), &sms);
    assert_eq!(wkc, 1);
    request_state(&mut line, 0x1000, 0x0012);
    assert_eq!(al_status(&mut line, 0x1000), (0x0011, 0x0016));
}

#[test]
fn safe_op_needs_sm2_and_sm3_as_the_pdos_else_0x001d_or_0x001e() {
    let mut line = two_drives();
    exchange(&mut line, FPWR, station(0x1000, 0x0800), &MAILBOX_SMS);
    request_state(&mut line, 0x1000, 0x0002);
    request_state(&mut line, 0x1000, 0x0004);
    assert_eq!(al_status(&mut line, 0x1000), (0x0012, 0x001D), "no SM2");
    // SM2 right, SM3 one byte short: invalid input configuration.
    let mut sms = PROCESS_DATA_SMS;
    sms[10] = 1;
    exchange(&mut line, FPWR, station(0x1000, 0x0810), &sms);
    request_state(&mut line, 0x1000, 0x0014);
    assert_eq!(al_status(&mut line, 0x1000), (0x0012, 0x001E));
    exchange(&mut line, FPWR, station(0x1000, 0x0810), &PROCESS_DATA_SMS);
    request_state(&mut line, 0x1000, 0x0014);
    assert_eq!(al_status(&mut line, 0x1000), (0x0004, 0x0000));
    request_state(&mut line, 0x1000, 0x0008);
    assert_eq!(al_status(&mut line, 0x1000), (0x0008, 0x0000));
    // OP to PRE-OP directly is allowed, PRE-OP to OP is not.
    request_state(&mut line, 0x1000, 0x0002);
    assert_eq!(al_status(&mut line, 0x1000), (0x0002, 0x0000));
    request_state(&mut line, 0x1000, 0x0008);
    assert_eq!(al_status(&mut line, 0x1000), (0x0012, 0x0011));
}

#[test]
fn the_sii_interface_reads_8_bytes_from_the_word_address_written() {
    let mut line = two_drives();
    // Control 0x0502: byte 1 bit 0 read; address 0x0504: word 0x0008 (vendor ID).
    let (_, wkc) = exchange(
        &mut line,
        FPWR,
        station(0x1001, 0x0502),
        &[0, 0x01, 8, 0, 0, 0],
    );
    assert_eq!(wkc, 1);
    let (status, _) = exchange(&mut line, FPRD, station(0x1001, 0x0502), &[0, 0]);
    // Not busy, no error, reads give 8 bytes (byte 0 bit 6).
    assert_eq!(status, [0x40, 0x00]);
    let (data, _) = exchange(&mut line, FPRD, station(0x1001, 0x0508), &[0; 8]);
    // Vendor 0x00000A5D, product 0x00000002, little-endian words.
    assert_eq!(data, [0x5D, 0x0A, 0, 0, 0x02, 0, 0, 0]);
    // Word 0x0018: mailbox offsets and sizes, then protocols (CoE, bit 2) at 0x001C.
    exchange(
        &mut line,
        FPWR,
        station(0x1001, 0x0502),
        &[0, 0x01, 0x18, 0, 0, 0],
    );
    let (data, _) = exchange(&mut line, FPRD, station(0x1001, 0x0508), &[0; 8]);
    assert_eq!(data, [0x00, 0x10, 0x80, 0x00, 0x80, 0x10, 0x80, 0x00]);
    exchange(
        &mut line,
        FPWR,
        station(0x1001, 0x0502),
        &[0, 0x01, 0x1C, 0, 0, 0],
    );
    let (data, _) = exchange(&mut line, FPRD, station(0x1001, 0x0508), &[0; 2]);
    assert_eq!(data, [0x04, 0x00]);
    // The first category at word 0x0040: strings (10).
    exchange(
        &mut line,
        FPWR,
        station(0x1001, 0x0502),
        &[0, 0x01, 0x40, 0, 0, 0],
    );
    let (data, _) = exchange(&mut line, FPRD, station(0x1001, 0x0508), &[0; 2]);
    assert_eq!(data, [10, 0]);
}

#[test]
fn the_sii_header_checksum_is_the_crc8_of_words_0_to_6() {
    let image = sii::image(&DriveDescription::cia402(
        Identity {
            vendor_id: 1,
            product_code: 2,
        },
        "x",
    ));
    // CRC-8, polynomial x^8 + x^2 + x + 1, initial 0xFF, bit by bit (ETG.2010 2.1).
    let mut crc = 0xFFu8;
    for &byte in &image[..14] {
        crc ^= byte;
        for _ in 0..8 {
            crc = if crc & 0x80 != 0 {
                (crc << 1) ^ 0x07
            } else {
                crc << 1
            };
        }
    }
    assert_eq!(image[14], crc);
    assert_eq!(image[15], 0);
}

/// Both drives to SAFE-OP with FMMU0 writing logical 4n..4n+2 to SM2 and FMMU1 reading
/// logical 4n+2..4n+4 from SM3.
fn two_drives_in_safe_op() -> Line {
    let mut line = two_drives();
    for (n, adp) in [0x1000u16, 0x1001].into_iter().enumerate() {
        exchange(&mut line, FPWR, station(adp, 0x0800), &MAILBOX_SMS);
        request_state(&mut line, adp, 0x0002);
        exchange(&mut line, FPWR, station(adp, 0x0810), &PROCESS_DATA_SMS);
        let logical = 4 * n as u8;
        // FMMU (ETG.1000.4 Table 56): logical start, length, start/end bit, physical start,
        // physical bit, type (1 read, 2 write), activate.
        let fmmus = [
            logical,
            0,
            0,
            0,
            2,
            0,
            0,
            7,
            0x00,
            0x11,
            0,
            0x02,
            0x01,
            0,
            0,
            0, //
            logical + 2,
            0,
            0,
            0,
            2,
            0,
            0,
            7,
            0x80,
            0x11,
            0,
            0x01,
            0x01,
            0,
            0,
            0,
        ];
        exchange(&mut line, FPWR, station(adp, 0x0600), &fmmus);
        request_state(&mut line, adp, 0x0004);
        assert_eq!(al_status(&mut line, adp), (0x0004, 0));
    }
    line
}

#[test]
fn lrw_counts_one_per_read_and_two_per_write_of_each_subdevice() {
    let mut line = two_drives_in_safe_op();
    line.set_inputs(0, &[0x37, 0x02]);
    line.set_inputs(1, &[0x33, 0x06]);
    let outputs = [0x0F, 0x00, 0xEE, 0xEE, 0x06, 0x00, 0xEE, 0xEE];
    let (data, wkc) = exchange(&mut line, LRW, [0, 0, 0, 0], &outputs);
    assert_eq!(wkc, 2 * (1 + 2));
    // The inputs replace the frame's bytes where the read FMMUs map; the outputs stay.
    assert_eq!(data, [0x0F, 0x00, 0x37, 0x02, 0x06, 0x00, 0x33, 0x06]);
    assert_eq!(line.outputs(0), [0x0F, 0x00]);
    assert_eq!(line.outputs(1), [0x06, 0x00]);
    assert_eq!((line.output_writes(0), line.output_writes(1)), (1, 1));
    // LRD: +1 each; LWR: +1 each; an LRW that reaches only drive 1's inputs: +1.
    assert_eq!(exchange(&mut line, LRD, [0, 0, 0, 0], &[0; 8]).1, 2);
    assert_eq!(exchange(&mut line, LWR, [0, 0, 0, 0], &outputs).1, 2);
    assert_eq!(exchange(&mut line, LRW, [6, 0, 0, 0], &[0; 2]).1, 1);
    assert_eq!((line.output_writes(0), line.output_writes(1)), (2, 2));
}

#[test]
fn before_safe_op_the_process_data_sync_managers_refuse_logical_access() {
    let mut line = two_drives_in_safe_op();
    request_state(&mut line, 0x1001, 0x0002);
    let (_, wkc) = exchange(&mut line, LRW, [0, 0, 0, 0], &[0; 8]);
    assert_eq!(wkc, 3, "only the drive in SAFE-OP counts");
    assert_eq!(line.output_writes(1), 0);
}

#[test]
fn the_read_mailbox_is_refused_while_empty_and_gives_each_reply_once() {
    let mut line = two_drives();
    exchange(&mut line, FPWR, station(0x1000, 0x0800), &MAILBOX_SMS);
    request_state(&mut line, 0x1000, 0x0002);
    assert_eq!(
        exchange(&mut line, FPRD, station(0x1000, 0x1080), &[0; 128]).1,
        0
    );
    // Two mailboxes (header: length 2, address 0, channel 0, type CoE 3 with counter 1/2).
    for (counter, payload) in [(0x13u8, [0xAA, 0x01]), (0x23, [0xBB, 0x02])] {
        let mut mailbox = [0u8; 128];
        mailbox[..8].copy_from_slice(&[2, 0, 0, 0, 0, counter, payload[0], payload[1]]);
        assert_eq!(
            exchange(&mut line, FPWR, station(0x1000, 0x1000), &mailbox).1,
            1
        );
    }
    // SM1 status (0x080D) shows "mailbox full" (bit 3).
    assert_eq!(
        exchange(&mut line, FPRD, station(0x1000, 0x080D), &[0]).0,
        [0x08]
    );
    for expected in [
        [2, 0, 0, 0, 0, 0x13, 0xAA, 0x01],
        [2, 0, 0, 0, 0, 0x23, 0xBB, 0x02],
    ] {
        let (data, wkc) = exchange(&mut line, FPRD, station(0x1000, 0x1080), &[0; 128]);
        assert_eq!(wkc, 1);
        assert_eq!(data[..8], expected);
        assert!(data[8..].iter().all(|&b| b == 0));
    }
    assert_eq!(
        exchange(&mut line, FPRD, station(0x1000, 0x1080), &[0; 128]).1,
        0
    );
    // In INIT the mailbox is off: writes to SM0 are refused.
    request_state(&mut line, 0x1000, 0x0001);
    assert_eq!(
        exchange(&mut line, FPWR, station(0x1000, 0x1000), &[0; 128]).1,
        0
    );
}

#[test]
fn a_write_to_0x0900_latches_each_ports_receive_time_in_local_time() {
    let mut line = two_drives();
    line.advance(1_000);
    let (_, wkc) = exchange(&mut line, BWR, [0, 0, 0x00, 0x09], &[0; 4]);
    assert_eq!(wkc, 2);
    // The frame entered at bus time 1000 ns and takes 300 ns through each ESC each way:
    // drive 0 sees it at port 0 at 1000, back at port 1 at 1000 + 2 * 300; drive 1 (end
    // of the line, port 1 closed) at 1300. Local clocks are 5000 and 9000 ns ahead.
    let port_times = |line: &mut Line, adp| {
        let (data, _) = exchange(line, FPRD, station(adp, 0x0900), &[0; 8]);
        let p0 = u32::from_le_bytes(data[..4].try_into().unwrap());
        let p1 = u32::from_le_bytes(data[4..].try_into().unwrap());
        (p0, p1)
    };
    assert_eq!(port_times(&mut line, 0x1000), (6_000, 6_600));
    assert_eq!(port_times(&mut line, 0x1001), (10_300, 0));
    let (data, _) = exchange(&mut line, FPRD, station(0x1001, 0x0918), &[0; 8]);
    assert_eq!(u64::from_le_bytes(data.try_into().unwrap()), 10_300);
}

#[test]
fn frmw_spreads_the_reference_system_time_and_each_esc_adds_its_delay() {
    let mut line = two_drives();
    // Drive 1 is one hop (300 ns) behind drive 0: its system time delay 0x0928.
    exchange(
        &mut line,
        FPWR,
        station(0x1001, 0x0928),
        &300u32.to_le_bytes(),
    );
    line.advance(2_000);
    // FRMW (14): drive 0 (0x1000) reads its system time into the datagram, drive 1 writes
    // it: +1 each.
    let (data, wkc) = exchange(&mut line, 14, station(0x1000, 0x0910), &[0; 8]);
    assert_eq!(wkc, 2);
    let reference = u64::from_le_bytes(data.try_into().unwrap());
    // Drive 0's local clock is 5000 ns ahead; offset 0; the frame entered at bus time
    // 2000 + the first frame's time on the wire (26 bytes + 2 hops each way).
    let entered = 2_000 + (16 + 10 + 4 + 2) as u64 * 80 + 2 * 2 * 300;
    assert_eq!(reference, 5_000 + entered);
    // Drive 1 took it, plus its delay, as its system time when the datagram passed it.
    assert_eq!(line.escs[1].system_time(entered + 300), reference + 300);
    // Its difference register (0x092C): its own time as the datagram passed (9000 +
    // entered + 300) was 4000 ns ahead of the received time plus delay (5000 + entered +
    // 300); bit 31 clear: its own was not the smaller.
    let (diff, _) = exchange(&mut line, FPRD, station(0x1001, 0x092C), &[0; 4]);
    assert_eq!(u32::from_le_bytes(diff.try_into().unwrap()), 4_000);
}
