//! The emulated drive's CoE server against mailboxes written out by hand from ETG.1000.4
//! (mailbox header), ETG.1000.6 (CoE header, SDO services) and CiA 301 (command specifiers,
//! abort codes): expedited, normal and segmented uploads and downloads, the toggle bit,
//! aborts both ways, complete access refused, the mailbox counter, and the request forms
//! ethercrab 0.7.1 and SOEM send.

mod emulator;

use dualv_runtime::ethercat::startup::Identity;
use emulator::coe::CoeServer;
use emulator::dictionary::{Dictionary, DEVICE_NAME};
use emulator::mailbox::MailboxHandler;

const IDENTITY: Identity = Identity {
    vendor_id: 0x0000_0A5D,
    product_code: 0x0001_0402,
};
/// The mailbox size of the emulated ESC's SM0/SM1.
const MAILBOX: usize = 128;
/// CoE header: number 0, service 2 (SDO request) in the top nibble, little-endian.
const SDO_REQUEST: [u8; 2] = [0x00, 0x20];
/// CoE header: service 3 (SDO response).
const SDO_RESPONSE: [u8; 2] = [0x00, 0x30];

fn server(mailbox: usize) -> CoeServer {
    CoeServer::new(Dictionary::new(IDENTITY).without_pdo_assignment(), mailbox)
}

/// A CoE mailbox as a MainDevice writes it: length, address 0, channel and priority 0,
/// type 3 (CoE) with `counter` in bits 4..6; then `coe` (CoE header onwards).
fn mailbox(counter: u8, coe: &[u8]) -> Vec<u8> {
    let [lo, hi] = (coe.len() as u16).to_le_bytes();
    let mut m = vec![lo, hi, 0x00, 0x00, 0x00, 0x03 | counter << 4];
    m.extend_from_slice(coe);
    m
}

/// An SDO request mailbox: CoE header of an SDO request, then `sdo`.
fn sdo(counter: u8, sdo: &[u8]) -> Vec<u8> {
    mailbox(counter, &[&SDO_REQUEST[..], sdo].concat())
}

/// The reply's header checked (its length the bytes that follow, address 0, the type),
/// and what follows it.
fn payload(reply: &[u8], mailbox_type: u8) -> &[u8] {
    assert!(reply.len() >= 6, "no mailbox header: {reply:02X?}");
    assert_eq!(
        usize::from(reply[0]) | usize::from(reply[1]) << 8,
        reply.len() - 6
    );
    assert_eq!(&reply[2..5], &[0, 0, 0], "address, channel, priority");
    assert_eq!(
        reply[5] & 0x0F,
        mailbox_type,
        "mailbox type of {reply:02X?}"
    );
    &reply[6..]
}

/// The SDO response's bytes after the CoE header.
fn response(server: &mut CoeServer, request: &[u8]) -> Vec<u8> {
    let reply = server.handle(request).expect("an answer");
    let coe = payload(&reply, 3);
    assert_eq!(
        &coe[..2],
        &SDO_RESPONSE,
        "not an SDO response: {reply:02X?}"
    );
    coe[2..].to_vec()
}

/// The abort code the server answers `request` with, checking the abort's form: CoE
/// service SDO request, command 0x80, the object, the code little-endian.
fn aborted(server: &mut CoeServer, request: &[u8], index: u16, sub: u8) -> u32 {
    let reply = server.handle(request).expect("an answer");
    let coe = payload(&reply, 3);
    assert_eq!(coe.len(), 10, "abort of {reply:02X?}");
    assert_eq!(&coe[..2], &SDO_REQUEST, "an abort is an SDO request");
    assert_eq!(coe[2], 0x80, "command of {reply:02X?}");
    let [lo, hi] = index.to_le_bytes();
    assert_eq!(&coe[3..6], &[lo, hi, sub], "object of the abort");
    u32::from_le_bytes(coe[6..10].try_into().unwrap())
}

#[test]
fn an_expedited_upload_answers_with_the_size_bits_of_the_data_type() {
    let mut s = server(MAILBOX);
    // Upload 0x6072:00 (ethercrab's `SdoNormal::upload`, SOEM's ECT_SDO_UP_REQ): length 10,
    // counter 1, command 0x40, index 0x6072 little-endian, sub-index 0, 4 reserved bytes.
    let request = [
        0x0A, 0x00, 0x00, 0x00, 0x00, 0x13, 0x00, 0x20, 0x40, 0x72, 0x60, 0x00, 0, 0, 0, 0,
    ];
    let reply = s.handle(&request).expect("an answer");
    // Expedited (0x02), size indicated (0x01), 2 of 4 bytes unused (0x08): 0x4B; 3000 per
    // mille in a factory drive.
    let expected = [
        0x0A, 0x00, 0x00, 0x00, 0x00, 0x13, 0x00, 0x30, 0x4B, 0x72, 0x60, 0x00, 0xB8, 0x0B, 0, 0,
    ];
    assert_eq!(reply, expected);
    // UNSIGNED32 (all 4 bytes: 0x43): the vendor ID.
    assert_eq!(
        response(&mut s, &sdo(2, &[0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0])),
        [0x43, 0x18, 0x10, 0x01, 0x5D, 0x0A, 0x00, 0x00]
    );
    // UNSIGNED8 (3 bytes unused: 0x4F): 0x1018:00, the highest sub-index, 4.
    assert_eq!(
        response(&mut s, &sdo(3, &[0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0])),
        [0x4F, 0x18, 0x10, 0x00, 0x04, 0, 0, 0]
    );
    // 0x1000: the CiA 402 profile number 402 = 0x0192, servo drive 0x02.
    assert_eq!(
        response(&mut s, &sdo(4, &[0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0])),
        [0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00]
    );
    // 0x1C00:03: SM2 carries outputs (type 3).
    assert_eq!(
        response(&mut s, &sdo(5, &[0x40, 0x00, 0x1C, 0x03, 0, 0, 0, 0])),
        [0x4F, 0x00, 0x1C, 0x03, 0x03, 0, 0, 0]
    );
}

#[test]
fn expedited_downloads_of_each_size_change_the_dictionary_and_read_back() {
    let mut s = server(MAILBOX);
    // 0x2F: expedited, size indicated, 3 bytes unused: one byte, mode 10 (CST).
    let ack = response(&mut s, &sdo(1, &[0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0]));
    assert_eq!(ack, [0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0]);
    assert_eq!(s.dictionary.mode, 10);
    // The mode display follows.
    assert_eq!(
        response(&mut s, &sdo(2, &[0x40, 0x61, 0x60, 0x00, 0, 0, 0, 0])),
        [0x4F, 0x61, 0x60, 0x00, 0x0A, 0, 0, 0]
    );
    // 0x2B: two bytes, max torque 1000 per mille.
    let ack = response(&mut s, &sdo(3, &[0x2B, 0x72, 0x60, 0x00, 0xE8, 0x03, 0, 0]));
    assert_eq!(ack, [0x60, 0x72, 0x60, 0x00, 0, 0, 0, 0]);
    assert_eq!(s.dictionary.max_torque, 1000);
    // 0x23: four bytes, the first entry of 0x1600: 0x6040:00, 16 bits.
    let ack = response(
        &mut s,
        &sdo(4, &[0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60]),
    );
    assert_eq!(ack, [0x60, 0x00, 0x16, 0x01, 0, 0, 0, 0]);
    assert_eq!(
        response(&mut s, &sdo(5, &[0x40, 0x00, 0x16, 0x01, 0, 0, 0, 0])),
        [0x43, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60]
    );
    // Count 1, then assign 0x1600 to SM2 (UNSIGNED16 entry) and read the assignment.
    response(&mut s, &sdo(6, &[0x2F, 0x00, 0x16, 0x00, 0x01, 0, 0, 0]));
    response(&mut s, &sdo(7, &[0x2B, 0x12, 0x1C, 0x01, 0x00, 0x16, 0, 0]));
    response(&mut s, &sdo(1, &[0x2F, 0x12, 0x1C, 0x00, 0x01, 0, 0, 0]));
    assert_eq!(
        response(&mut s, &sdo(2, &[0x40, 0x12, 0x1C, 0x01, 0, 0, 0, 0])),
        [0x4B, 0x12, 0x1C, 0x01, 0x00, 0x16, 0, 0]
    );
    // Expedited without the size indicated (0x22): all 4 bytes are data, 0x6076 rated
    // torque 2 N m = 2000 mN m.
    response(&mut s, &sdo(3, &[0x22, 0x76, 0x60, 0x00, 0xD0, 0x07, 0, 0]));
    assert_eq!(s.dictionary.rated_torque, 2000);
}

#[test]
fn refusals_are_aborts_with_the_standard_codes() {
    let mut s = server(MAILBOX);
    let upload_2000 = sdo(1, &[0x40, 0x00, 0x20, 0x00, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &upload_2000, 0x2000, 0), 0x0602_0000);
    let upload_6072_1 = sdo(2, &[0x40, 0x72, 0x60, 0x01, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &upload_6072_1, 0x6072, 1), 0x0609_0011);
    let upload_1018_5 = sdo(3, &[0x40, 0x18, 0x10, 0x05, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &upload_1018_5, 0x1018, 5), 0x0609_0011);
    // Read only: the vendor ID, the device name.
    let vendor = sdo(4, &[0x23, 0x18, 0x10, 0x01, 0x01, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &vendor, 0x1018, 1), 0x0601_0002);
    let name = sdo(5, &[0x2F, 0x08, 0x10, 0x00, 0x41, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &name, 0x1008, 0), 0x0601_0002);
    // One byte where UNSIGNED16 is due.
    let short = sdo(6, &[0x2F, 0x72, 0x60, 0x00, 0xE8, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &short, 0x6072, 0), 0x0607_0010);
    // A mode the drive does not have (CSP, CSV, CST only): profile position 1.
    let mode = sdo(7, &[0x2F, 0x60, 0x60, 0x00, 0x01, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &mode, 0x6060, 0), 0x0609_0030);
    assert_eq!(s.dictionary.mode, 0, "a refused download leaves the value");
    // Three bytes: no data type of this drive.
    let three = sdo(1, &[0x27, 0x76, 0x60, 0x00, 1, 2, 3, 0]);
    assert_eq!(aborted(&mut s, &three, 0x6076, 0), 0x0607_0010);
    // Command specifier 5 (block upload, CiA 301 7.2.4.3.9): not served.
    let block = sdo(2, &[0xA0, 0x08, 0x10, 0x00, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &block, 0x1008, 0), 0x0504_0001);
}

#[test]
fn complete_access_is_refused_with_an_abort() {
    let mut s = server(MAILBOX);
    // ethercrab's `SubIndex::Complete` / SOEM's ECT_SDO_UP_REQ_CA: 0x50 at sub-index 1.
    let upload = sdo(1, &[0x50, 0x12, 0x1C, 0x01, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &upload, 0x1C12, 1), 0x0601_0000);
    // SOEM's ECT_SDO_DOWN_INIT_CA 0x31: normal download, complete access, 3 bytes (count 1,
    // one UNSIGNED16 entry).
    let download = sdo(2, &[0x31, 0x12, 0x1C, 0x00, 3, 0, 0, 0, 0x01, 0x00, 0x16]);
    assert_eq!(aborted(&mut s, &download, 0x1C12, 0), 0x0601_0000);
    assert_eq!(
        s.dictionary.upload(0x1C12, 0),
        Ok(vec![0]),
        "nothing assigned"
    );
}

#[test]
fn a_value_that_fits_one_mailbox_comes_in_a_normal_upload() {
    let mut s = server(256);
    let reply = response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    let name = DEVICE_NAME.as_bytes();
    // 0x41: not expedited, size indicated; the complete size, then all the data.
    assert_eq!(&reply[..4], &[0x41, 0x08, 0x10, 0x00]);
    assert_eq!(&reply[4..8], &(name.len() as u32).to_le_bytes());
    assert_eq!(&reply[8..], name);
}

/// The data of one upload segment response, checked: command 0x00 with `toggle`, the last
/// segment bit as `last`, the unused-bytes count of a short segment.
fn segment(reply: &[u8], toggle: bool, last: bool) -> Vec<u8> {
    let command = reply[0];
    assert_eq!(
        command & 0xE0,
        0x00,
        "an upload segment response: {reply:02X?}"
    );
    assert_eq!(command & 0x10 != 0, toggle, "toggle of {reply:02X?}");
    assert_eq!(
        command & 0x01 != 0,
        last,
        "last segment bit of {reply:02X?}"
    );
    let mut data = reply[1..].to_vec();
    if data.len() == 7 {
        data.truncate(7 - usize::from((command >> 1) & 0x07));
    } else {
        assert_eq!(command & 0x0E, 0, "unused bytes only in a 7-byte segment");
    }
    data
}

#[test]
fn a_long_value_comes_in_segments_with_alternating_toggle() {
    let mut s = server(MAILBOX);
    let reply = response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    let name = DEVICE_NAME.as_bytes();
    assert!(name.len() > MAILBOX - 16, "the name does not need segments");
    // The initiate response: complete size, no data (length 10).
    let mut expected = vec![0x41, 0x08, 0x10, 0x00];
    expected.extend_from_slice(&(name.len() as u32).to_le_bytes());
    assert_eq!(reply, expected);
    // ethercrab's `SdoSegmented::upload`: command 0x60 (toggle 0), 7 zero bytes.
    let first = response(&mut s, &sdo(2, &[0x60, 0, 0, 0, 0, 0, 0, 0]));
    // A segment fills the mailbox: 128 - 6 (header) - 2 (CoE) - 1 (command).
    assert_eq!(first.len(), 1 + 119);
    let mut got = segment(&first, false, false);
    // SOEM's segment request: 0x70 (toggle 1), index and sub-index in the reserved bytes.
    let second = response(&mut s, &sdo(3, &[0x70, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    got.extend(segment(&second, true, true));
    assert_eq!(got, name);
    // The transfer is over: another segment request has nothing to answer.
    let more = sdo(4, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &more, 0, 0), 0x0504_0001);
}

#[test]
fn a_short_last_segment_says_how_many_of_its_seven_bytes_are_unused() {
    // The smallest mailbox an SDO fits (16 bytes): segments of 7 bytes.
    let mut s = server(16);
    s.dictionary.device_name = "Dual-V q1".to_string();
    let reply = response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    assert_eq!(reply, [0x41, 0x08, 0x10, 0x00, 9, 0, 0, 0]);
    let first = response(&mut s, &sdo(2, &[0x60, 0, 0, 0, 0, 0, 0, 0]));
    assert_eq!(first, [0x00, b'D', b'u', b'a', b'l', b'-', b'V', b' ']);
    let last = response(&mut s, &sdo(3, &[0x70, 0, 0, 0, 0, 0, 0, 0]));
    // Toggle 1 (0x10), 5 bytes unused (0x0A), last (0x01): 0x1B; "q1" and padding.
    assert_eq!(last, [0x1B, b'q', b'1', 0, 0, 0, 0, 0]);
}

#[test]
fn a_segment_with_the_wrong_toggle_aborts_the_transfer() {
    let mut s = server(MAILBOX);
    response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    // The first segment must have toggle 0.
    let wrong = sdo(2, &[0x70, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &wrong, 0x1008, 0), 0x0503_0000);
    // The abort ended the transfer.
    let after = sdo(3, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &after, 0, 0), 0x0504_0001);
    // A repeated toggle (0, 0) is as wrong as a missing one.
    response(&mut s, &sdo(4, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    response(&mut s, &sdo(5, &[0x60, 0, 0, 0, 0, 0, 0, 0]));
    let repeated = sdo(6, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &repeated, 0x1008, 0), 0x0503_0000);
}

#[test]
fn a_normal_download_carries_its_data_after_the_complete_size() {
    let mut s = server(MAILBOX);
    // SOEM's ECT_SDO_DOWN_INIT 0x21 (size indicated, not expedited): size 2, 1000.
    let ack = response(
        &mut s,
        &sdo(1, &[0x21, 0x72, 0x60, 0x00, 2, 0, 0, 0, 0xE8, 0x03]),
    );
    assert_eq!(ack, [0x60, 0x72, 0x60, 0x00, 0, 0, 0, 0]);
    assert_eq!(s.dictionary.max_torque, 1000);
    // A normal download to an object that does not exist aborts at once.
    let missing = sdo(2, &[0x21, 0x00, 0x20, 0x00, 2, 0, 0, 0, 0xE8, 0x03]);
    assert_eq!(aborted(&mut s, &missing, 0x2000, 0), 0x0602_0000);
}

#[test]
fn a_segmented_download_is_applied_after_its_last_segment() {
    let mut s = server(MAILBOX);
    // Initiate: complete size 4, no data in it; 0x6076 rated torque.
    let ack = response(&mut s, &sdo(1, &[0x21, 0x76, 0x60, 0x00, 4, 0, 0, 0]));
    assert_eq!(ack, [0x60, 0x76, 0x60, 0x00, 0, 0, 0, 0]);
    // Segment 1: toggle 0, 5 of 7 bytes unused (0x0A), not last; 50 000 = 0x0000C350.
    let ack = response(&mut s, &sdo(2, &[0x0A, 0x50, 0xC3, 0, 0, 0, 0, 0]));
    assert_eq!(ack, [0x20, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(
        s.dictionary.rated_torque, 127_000,
        "not applied before the last"
    );
    // Segment 2: toggle 1, 5 unused, last (0x1B).
    let ack = response(&mut s, &sdo(3, &[0x1B, 0x00, 0x00, 0, 0, 0, 0, 0]));
    assert_eq!(ack, [0x30, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(s.dictionary.rated_torque, 50_000);
    // A segment with the toggle of the one before: abort, nothing applied.
    response(&mut s, &sdo(4, &[0x21, 0x76, 0x60, 0x00, 4, 0, 0, 0]));
    let wrong = sdo(5, &[0x17, 0x10, 0x27, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &wrong, 0x6076, 0), 0x0503_0000);
    // More data than the initiate announced.
    response(&mut s, &sdo(6, &[0x21, 0x72, 0x60, 0x00, 2, 0, 0, 0]));
    let long = sdo(7, &[0x07, 0x10, 0x27, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &long, 0x6072, 0), 0x0607_0010);
    assert_eq!(s.dictionary.rated_torque, 50_000);
    assert_eq!(s.dictionary.max_torque, 3000);
}

#[test]
fn an_abort_from_the_main_device_ends_the_transfer_without_an_answer() {
    let mut s = server(MAILBOX);
    response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    // Abort 0x1008:00 with "SDO protocol timed out" (0x05040000).
    let abort = sdo(2, &[0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05]);
    assert_eq!(s.handle(&abort), None);
    let segment = sdo(3, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &segment, 0, 0), 0x0504_0001);
}

#[test]
fn replies_count_one_to_seven_and_a_repeated_request_is_answered_but_not_executed_again() {
    let mut s = server(MAILBOX);
    let counters: Vec<u8> = (0..9)
        .map(|i| {
            let request = sdo(i % 7 + 1, &[0x40, 0x72, 0x60, 0x00, 0, 0, 0, 0]);
            s.handle(&request).expect("an answer")[5] >> 4
        })
        .collect();
    assert_eq!(counters, [1, 2, 3, 4, 5, 6, 7, 1, 2]);
    // A segmented upload whose segment request comes twice with the same counter: the
    // repetition gets the same answer and does not advance the transfer.
    let mut s = server(16);
    s.dictionary.device_name = "0123456789ABCDEFGHIJ".to_string();
    response(&mut s, &sdo(1, &[0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0]));
    let first = sdo(2, &[0x60, 0, 0, 0, 0, 0, 0, 0]);
    let answer = s.handle(&first).expect("an answer");
    assert_eq!(payload(&answer, 3)[3..], *b"0123456");
    assert_eq!(s.handle(&first), Some(answer), "the repetition's answer");
    let second = response(&mut s, &sdo(3, &[0x70, 0, 0, 0, 0, 0, 0, 0]));
    assert_eq!(second[1..], *b"789ABCD");
    // The same counter with another request: a MainDevice that counts from 1 again.
    let upload = sdo(3, &[0x40, 0x72, 0x60, 0x00, 0, 0, 0, 0]);
    assert_eq!(
        response(&mut s, &upload),
        [0x4B, 0x72, 0x60, 0x00, 0xB8, 0x0B, 0, 0]
    );
    // Counter 0 (a MainDevice that does not count) is never taken for a repetition.
    let zero = sdo(0, &[0x40, 0x72, 0x60, 0x00, 0, 0, 0, 0]);
    assert!(s.handle(&zero).is_some());
    assert!(s.handle(&zero).is_some());
}

#[test]
fn other_protocols_and_services_get_a_mailbox_error() {
    let mut s = server(MAILBOX);
    // EoE (type 2), 4 bytes.
    let eoe = [0x04, 0x00, 0x00, 0x00, 0x00, 0x12, 0, 0, 0, 0];
    let reply = s.handle(&eoe).expect("an answer");
    // Type 0 (error), service 0x0001, code 0x0002 (unsupported protocol).
    assert_eq!(payload(&reply, 0), [0x01, 0x00, 0x02, 0x00]);
    // CoE SDO information (service 8): not served here (the SII says so).
    let info = mailbox(2, &[0x00, 0x80, 0x01, 0x00, 0x00, 0x00, 0x01, 0x00]);
    let reply = s.handle(&info).expect("an answer");
    assert_eq!(payload(&reply, 0), [0x01, 0x00, 0x04, 0x00]);
    // An SDO request shorter than the 10 bytes of the shortest service.
    let short = mailbox(3, &[0x00, 0x20, 0x40, 0x72, 0x60]);
    let reply = s.handle(&short).expect("an answer");
    assert_eq!(payload(&reply, 0), [0x01, 0x00, 0x06, 0x00]);
}

#[test]
fn the_mapping_objects_read_back_what_was_written() {
    let mut s = server(MAILBOX);
    // 0x1A00: two entries (0x6041:00 16 bits, 0x6064:00 32 bits), then the count.
    for (sub, entry) in [(1u8, 0x6041_0010u32), (2, 0x6064_0020)] {
        let [a, b, c, d] = entry.to_le_bytes();
        response(&mut s, &sdo(sub, &[0x23, 0x00, 0x1A, sub, a, b, c, d]));
    }
    response(&mut s, &sdo(3, &[0x2F, 0x00, 0x1A, 0x00, 2, 0, 0, 0]));
    let read = |s: &mut CoeServer, counter, sub| {
        response(s, &sdo(counter, &[0x40, 0x00, 0x1A, sub, 0, 0, 0, 0]))
    };
    assert_eq!(read(&mut s, 4, 0), [0x4F, 0x00, 0x1A, 0x00, 2, 0, 0, 0]);
    assert_eq!(
        read(&mut s, 5, 1),
        [0x43, 0x00, 0x1A, 0x01, 0x10, 0x00, 0x41, 0x60]
    );
    assert_eq!(
        read(&mut s, 6, 2),
        [0x43, 0x00, 0x1A, 0x02, 0x20, 0x00, 0x64, 0x60]
    );
    // Entries past the count exist (sub-indices 1..=8), unused ones are 0.
    assert_eq!(read(&mut s, 7, 8), [0x43, 0x00, 0x1A, 0x08, 0, 0, 0, 0]);
    let past = sdo(1, &[0x40, 0x00, 0x1A, 0x09, 0, 0, 0, 0]);
    assert_eq!(aborted(&mut s, &past, 0x1A00, 9), 0x0609_0011);
}

/// The server behind the emulated ESC, driven by ethercrab's MainDevice in-process.
#[cfg(feature = "ethercat")]
mod through_ethercrab {
    use super::*;
    use emulator::description::{Area, DriveDescription};
    use emulator::esc::{Esc, Line};
    use emulator::pdu_loop::{block_on, with_line};
    use ethercrab::error::{Error, MailboxError};
    use ethercrab::{MainDevice, SubDeviceGroup, SubIndex};

    fn line(drive: DriveDescription) -> Line {
        let dictionary = Dictionary::of(&drive).without_pdo_assignment();
        let server = CoeServer::new(dictionary, usize::from(drive.mailbox_in.size));
        Line::of(vec![Esc::drive(drive, Box::new(server), 0)])
    }

    fn pre_op(maindevice: &MainDevice<'_>) -> SubDeviceGroup<2, 64> {
        block_on(maindevice.init_single_group::<2, 64>(|| 0)).expect("init")
    }

    #[test]
    fn the_identity_object_reads_what_ethercrab_scanned_from_the_sii() {
        let mut drive = DriveDescription::cia402(IDENTITY, "Servo q1");
        drive.serial = 4711;
        with_line(line(drive), |maindevice, _| {
            let group = pre_op(maindevice);
            let subdevice = group.subdevice(maindevice, 0).expect("position 0");
            let scanned = subdevice.identity();
            let read = |sub: u8| block_on(subdevice.sdo_read::<u32>(0x1018, sub)).expect("0x1018");
            assert_eq!(
                [read(1), read(2), read(3), read(4)],
                [
                    scanned.vendor_id,
                    scanned.product_id,
                    scanned.revision,
                    scanned.serial
                ]
            );
            assert_eq!(scanned.serial, 4711);
        });
    }

    #[test]
    fn with_mailboxes_that_hold_it_ethercrab_reads_the_device_name_in_one_normal_upload() {
        // 256-byte mailboxes: the 160-byte name fits one reply (ethercrab 0.7.1 cannot take
        // the segments of a longer one: it decodes no upload segment response).
        let mut drive = DriveDescription::cia402(IDENTITY, "Servo q1");
        drive.mailbox_out = Area {
            start: 0x1000,
            size: 256,
        };
        drive.mailbox_in = Area {
            start: 0x1100,
            size: 256,
        };
        (drive.outputs_start, drive.inputs_start) = (0x1200, 0x1280);
        with_line(line(drive), |maindevice, _| {
            let group = pre_op(maindevice);
            let subdevice = group.subdevice(maindevice, 0).expect("position 0");
            let name = block_on(subdevice.sdo_read::<heapless::String<256>>(0x1008, 0));
            assert_eq!(name.expect("0x1008").as_str(), DEVICE_NAME);
            // A download through the same mailboxes, read back.
            block_on(subdevice.sdo_write(0x6076, 0, 2000u32)).expect("0x6076");
            let rated: u32 = block_on(subdevice.sdo_read(0x6076, 0)).expect("0x6076");
            assert_eq!(rated, 2000);
        });
    }

    #[test]
    fn ethercrab_s_complete_access_read_comes_back_as_the_servers_abort() {
        let drive = DriveDescription::cia402(IDENTITY, "Servo q1");
        with_line(line(drive), |maindevice, _| {
            let group = pre_op(maindevice);
            let subdevice = group.subdevice(maindevice, 0).expect("position 0");
            let read = block_on(subdevice.sdo_read::<u16>(0x1C12, SubIndex::Complete));
            assert!(
                matches!(
                    read,
                    Err(Error::Mailbox(MailboxError::Aborted { code, address: 0x1C12, sub_index: 1 }))
                        if u32::from(code) == 0x0601_0000
                ),
                "{read:?}"
            );
            // The mailbox goes on working after the abort.
            let count: u8 = block_on(subdevice.sdo_read(0x1C12, 0)).expect("0x1C12:00");
            assert_eq!(count, 0);
        });
    }
}
