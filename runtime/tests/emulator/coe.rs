//! The CoE server of an emulated drive (ETG.1000.6, 5.6.2; CiA 301, 7.2.4.3): SDO download
//! and upload over the mailbox, expedited (up to 4 bytes in the initiate service), normal
//! (the whole value in the initiate service) and segmented, with the toggle bit checked,
//! abort transfer in both directions with the dictionary's codes, and the mailbox counter
//! (a repeated request is answered again, not executed twice). Complete access is refused
//! with an abort.
//!
//! Answers what ethercrab 0.7.1 and SOEM send. A segmented upload starts with an initiate
//! response that gives the complete size and carries no data, so the value is all in the
//! segments: SOEM takes what that response carries, ethercrab 0.7.1 ignores it (and cannot
//! decode an upload segment response at all, command specifier 0 not being one of its
//! `CoeCommand`s, so through it only values that fit one mailbox can be read).

use super::description::DriveDescription;
use super::dictionary::{abort, Access, Dictionary};
use super::mailbox::{MailboxHandler, MAILBOX_HEADER, TYPE_COE};

/// CoE services (ETG.1000.6, Table 29): the top nibble of the 2-byte CoE header.
pub mod service {
    /// SDO request (also the service of an abort, in both directions).
    pub const SDO_REQUEST: u8 = 2;
    /// SDO response.
    pub const SDO_RESPONSE: u8 = 3;
}

/// Mailbox type of a mailbox error reply (ETG.1000.4, 5.6).
pub const TYPE_ERROR: u8 = 0;

/// Mailbox error codes (ETG.1000.4, Table 30), in a reply of type [`TYPE_ERROR`].
pub mod mailbox_error {
    /// The mailbox type is not supported.
    pub const UNSUPPORTED_PROTOCOL: u16 = 0x0002;
    /// The service in the mailbox protocol is not supported.
    pub const SERVICE_NOT_SUPPORTED: u16 = 0x0004;
    /// The mailbox is shorter than its service needs.
    pub const SIZE_TOO_SHORT: u16 = 0x0006;
}

/// Client command specifiers of the requests (bits 5..7 of the command byte).
mod request {
    pub const DOWNLOAD_SEGMENT: u8 = 0;
    pub const INITIATE_DOWNLOAD: u8 = 1;
    pub const INITIATE_UPLOAD: u8 = 2;
    pub const UPLOAD_SEGMENT: u8 = 3;
    pub const ABORT: u8 = 4;
}

/// Server command specifiers of the responses, in place in the command byte.
mod response {
    pub const UPLOAD_SEGMENT: u8 = 0x00;
    pub const DOWNLOAD_SEGMENT: u8 = 0x20;
    pub const INITIATE_UPLOAD: u8 = 0x40;
    pub const INITIATE_DOWNLOAD: u8 = 0x60;
    pub const ABORT: u8 = 0x80;
}

/// Command byte bits of the initiate services.
const SIZE_INDICATED: u8 = 0x01;
const EXPEDITED: u8 = 0x02;
const COMPLETE_ACCESS: u8 = 0x10;
/// Command byte bits of the segment services.
const LAST_SEGMENT: u8 = 0x01;
const TOGGLE: u8 = 0x10;

/// CoE header (2), command (1), index (2), sub-index (1), data or complete size (4): the
/// shortest SDO service (ETG.1000.6, 5.6.2).
const SDO_MIN: usize = 10;
/// CoE header and command of a segment service, before its data.
const SEGMENT_HEADER: usize = 3;
/// Data bytes in the shortest segment.
const SEGMENT_MIN_DATA: usize = 7;

/// A transfer spanning several mailboxes.
#[derive(Clone, Debug)]
enum Transfer {
    Upload {
        index: u16,
        sub: u8,
        data: Vec<u8>,
        sent: usize,
        toggle: bool,
    },
    Download {
        index: u16,
        sub: u8,
        size: usize,
        data: Vec<u8>,
        toggle: bool,
    },
}

impl Transfer {
    fn object(&self) -> (u16, u8) {
        match *self {
            Transfer::Upload { index, sub, .. } | Transfer::Download { index, sub, .. } => {
                (index, sub)
            }
        }
    }
}

/// An SDO server over one drive's dictionary.
#[derive(Clone, Debug)]
pub struct CoeServer {
    /// What the SDOs read and write.
    pub dictionary: Dictionary,
    /// Size of the reply mailbox (SM1) [bytes], header included: bounds every reply.
    mailbox_size: usize,
    /// Counter of the last reply (1..=7 after the first).
    reply_counter: u8,
    /// The last request and its reply, to recognise and answer a repetition.
    last: Option<(Vec<u8>, Option<Vec<u8>>)>,
    transfer: Option<Transfer>,
}

/// Mailbox counters run 1..=7, then 1 again (0 only before the first).
fn next_counter(counter: u8) -> u8 {
    if counter >= 7 {
        1
    } else {
        counter + 1
    }
}

fn le_u16(bytes: &[u8]) -> u16 {
    u16::from_le_bytes([bytes[0], bytes[1]])
}

fn le_u32(bytes: &[u8]) -> u32 {
    u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])
}

/// The 8 bytes after the CoE header of an initiate service: command, index, sub-index and
/// 4 bytes of data or complete size.
fn initiate(command: u8, index: u16, sub: u8, data: [u8; 4]) -> Vec<u8> {
    let [lo, hi] = index.to_le_bytes();
    let mut body = vec![command, lo, hi, sub];
    body.extend_from_slice(&data);
    body
}

impl CoeServer {
    /// A server whose reply mailbox (SM1) holds `mailbox_size` bytes, header included.
    pub fn new(dictionary: Dictionary, mailbox_size: usize) -> CoeServer {
        assert!(
            mailbox_size >= MAILBOX_HEADER + SDO_MIN,
            "a mailbox of {mailbox_size} bytes holds no SDO service"
        );
        CoeServer {
            dictionary,
            mailbox_size,
            reply_counter: 0,
            last: None,
            transfer: None,
        }
    }

    /// The server of a described drive: its dictionary ([`Dictionary::of`]), its replies
    /// bounded by the mailbox the MainDevice reads (SM1).
    pub fn of(drive: &DriveDescription) -> CoeServer {
        CoeServer::new(Dictionary::of(drive), usize::from(drive.mailbox_in.size))
    }

    /// One reply mailbox: header (its length, address 0, type, the next counter) and
    /// `payload`.
    fn reply(&mut self, mailbox_type: u8, payload: &[u8]) -> Vec<u8> {
        self.reply_counter = next_counter(self.reply_counter);
        let length = u16::try_from(payload.len()).expect("a reply within a mailbox");
        let mut mailbox = length.to_le_bytes().to_vec();
        mailbox.extend_from_slice(&[0, 0, 0, mailbox_type | self.reply_counter << 4]);
        mailbox.extend_from_slice(payload);
        debug_assert!(mailbox.len() <= self.mailbox_size);
        mailbox
    }

    fn mailbox_error(&mut self, code: u16) -> Vec<u8> {
        let [lo, hi] = code.to_le_bytes();
        // Service 0x0001 (mailbox error), then the detail code.
        self.reply(TYPE_ERROR, &[0x01, 0x00, lo, hi])
    }

    /// A CoE reply of `service` with `body` after the CoE header (number 0).
    fn coe(&mut self, service: u8, body: &[u8]) -> Vec<u8> {
        let mut payload = vec![0x00, service << 4];
        payload.extend_from_slice(body);
        self.reply(TYPE_COE, &payload)
    }

    /// Abort transfer of `index`:`sub` with `code`; ends any transfer in progress.
    fn abort(&mut self, index: u16, sub: u8, code: u32) -> Vec<u8> {
        self.transfer = None;
        let body = initiate(response::ABORT, index, sub, code.to_le_bytes());
        self.coe(service::SDO_REQUEST, &body)
    }

    /// The SDO service in `sdo` (the bytes after the CoE header, cut to the mailbox's
    /// length).
    fn sdo(&mut self, sdo: &[u8]) -> Option<Vec<u8>> {
        let command = sdo[0];
        let (index, sub) = (le_u16(&sdo[1..3]), sdo[3]);
        let initiating = matches!(
            command >> 5,
            request::INITIATE_DOWNLOAD | request::INITIATE_UPLOAD
        );
        if initiating {
            // A new transfer ends the one in progress, if any.
            self.transfer = None;
            if command & COMPLETE_ACCESS != 0 {
                return Some(self.abort(index, sub, abort::UNSUPPORTED_ACCESS));
            }
        }
        match command >> 5 {
            request::INITIATE_DOWNLOAD => Some(self.initiate_download(command, index, sub, sdo)),
            request::DOWNLOAD_SEGMENT => Some(self.download_segment(command, sdo)),
            request::INITIATE_UPLOAD => Some(self.initiate_upload(index, sub)),
            request::UPLOAD_SEGMENT => Some(self.upload_segment(command)),
            request::ABORT => {
                // The MainDevice gives up: no answer (CiA 301, abort is unconfirmed).
                self.transfer = None;
                None
            }
            _ => Some(self.abort(index, sub, abort::INVALID_COMMAND)),
        }
    }

    fn initiate_download(&mut self, command: u8, index: u16, sub: u8, sdo: &[u8]) -> Vec<u8> {
        let done = initiate(response::INITIATE_DOWNLOAD, index, sub, [0; 4]);
        if command & EXPEDITED != 0 {
            // Without the size indicated, all 4 bytes are data (CiA 301: size unspecified).
            let unused = if command & SIZE_INDICATED != 0 {
                usize::from((command >> 2) & 0x03)
            } else {
                0
            };
            return match self
                .dictionary
                .download_bytes(index, sub, &sdo[4..8 - unused])
            {
                Ok(()) => self.coe(service::SDO_RESPONSE, &done),
                Err(code) => self.abort(index, sub, code),
            };
        }
        let size = le_u32(&sdo[4..8]) as usize;
        let data = &sdo[8..];
        if let Err(code) = self.writable(index, sub) {
            return self.abort(index, sub, code);
        }
        if size <= data.len() {
            return match self.dictionary.download_bytes(index, sub, &data[..size]) {
                Ok(()) => self.coe(service::SDO_RESPONSE, &done),
                Err(code) => self.abort(index, sub, code),
            };
        }
        self.transfer = Some(Transfer::Download {
            index,
            sub,
            size,
            data: data.to_vec(),
            toggle: false,
        });
        self.coe(service::SDO_RESPONSE, &done)
    }

    fn writable(&self, index: u16, sub: u8) -> Result<(), u32> {
        match self.dictionary.access(index, sub)? {
            Access::ReadOnly => Err(abort::READ_ONLY),
            Access::ReadWrite => Ok(()),
        }
    }

    /// The toggle bit the next segment of the transfer in progress must carry, if that
    /// transfer goes in the direction `upload`.
    fn expected_toggle(&self, upload: bool) -> Option<bool> {
        match (&self.transfer, upload) {
            (Some(Transfer::Upload { toggle, .. }), true)
            | (Some(Transfer::Download { toggle, .. }), false) => Some(*toggle),
            _ => None,
        }
    }

    /// Checks a segment request against the transfer in progress; the abort reply if it
    /// does not belong to it.
    fn check_segment(&mut self, command: u8, upload: bool) -> Result<(), Vec<u8>> {
        let (index, sub) = self.transfer.as_ref().map_or((0, 0), Transfer::object);
        match self.expected_toggle(upload) {
            None => Err(self.abort(index, sub, abort::INVALID_COMMAND)),
            Some(toggle) if toggle != (command & TOGGLE != 0) => {
                Err(self.abort(index, sub, abort::TOGGLE_BIT))
            }
            Some(_) => Ok(()),
        }
    }

    fn download_segment(&mut self, command: u8, sdo: &[u8]) -> Vec<u8> {
        if let Err(reply) = self.check_segment(command, false) {
            return reply;
        }
        // Data fill the segment; only the shortest (7 bytes) says how many of them are
        // unused, in bits 1..3.
        let mut count = sdo.len() - 1;
        if count == SEGMENT_MIN_DATA {
            count -= usize::from((command >> 1) & 0x07);
        }
        let Some(Transfer::Download {
            index,
            sub,
            size,
            data,
            toggle,
        }) = &mut self.transfer
        else {
            unreachable!("checked: a download in progress");
        };
        let (index, sub, size) = (*index, *sub, *size);
        data.extend_from_slice(&sdo[1..1 + count]);
        let ack = [
            response::DOWNLOAD_SEGMENT | command & TOGGLE,
            0,
            0,
            0,
            0,
            0,
            0,
            0,
        ];
        *toggle = !*toggle;
        if data.len() > size {
            return self.abort(index, sub, abort::WRONG_LENGTH);
        }
        if command & LAST_SEGMENT == 0 {
            return self.coe(service::SDO_RESPONSE, &ack);
        }
        let data = std::mem::take(data);
        self.transfer = None;
        if data.len() != size {
            return self.abort(index, sub, abort::WRONG_LENGTH);
        }
        match self.dictionary.download_bytes(index, sub, &data) {
            Ok(()) => self.coe(service::SDO_RESPONSE, &ack),
            Err(code) => self.abort(index, sub, code),
        }
    }

    fn initiate_upload(&mut self, index: u16, sub: u8) -> Vec<u8> {
        let value = match self.dictionary.upload(index, sub) {
            Ok(value) => value,
            Err(code) => return self.abort(index, sub, code),
        };
        if value.len() <= 4 {
            let unused = 4 - value.len() as u8;
            let mut data = [0; 4];
            data[..value.len()].copy_from_slice(&value);
            let command = response::INITIATE_UPLOAD | EXPEDITED | SIZE_INDICATED | unused << 2;
            return self.coe(service::SDO_RESPONSE, &initiate(command, index, sub, data));
        }
        let size = u32::try_from(value.len()).expect("an object under 4 GiB");
        let mut body = initiate(
            response::INITIATE_UPLOAD | SIZE_INDICATED,
            index,
            sub,
            size.to_le_bytes(),
        );
        if MAILBOX_HEADER + SDO_MIN + value.len() <= self.mailbox_size {
            body.extend_from_slice(&value);
        } else {
            self.transfer = Some(Transfer::Upload {
                index,
                sub,
                data: value,
                sent: 0,
                toggle: false,
            });
        }
        self.coe(service::SDO_RESPONSE, &body)
    }

    fn upload_segment(&mut self, command: u8) -> Vec<u8> {
        if let Err(reply) = self.check_segment(command, true) {
            return reply;
        }
        let room = self.mailbox_size - MAILBOX_HEADER - SEGMENT_HEADER;
        let Some(Transfer::Upload {
            data, sent, toggle, ..
        }) = &mut self.transfer
        else {
            unreachable!("checked: an upload in progress");
        };
        let count = room.min(data.len() - *sent);
        let mut body = vec![response::UPLOAD_SEGMENT | command & TOGGLE];
        body.extend_from_slice(&data[*sent..*sent + count]);
        *sent += count;
        *toggle = !*toggle;
        if *sent == data.len() {
            body[0] |= LAST_SEGMENT;
            self.transfer = None;
        }
        if count < SEGMENT_MIN_DATA {
            body[0] |= ((SEGMENT_MIN_DATA - count) as u8) << 1;
            body.resize(1 + SEGMENT_MIN_DATA, 0);
        }
        self.coe(service::SDO_RESPONSE, &body)
    }
}

impl CoeServer {
    /// The reply to one mailbox, executing its service.
    fn answer(&mut self, request: &[u8]) -> Option<Vec<u8>> {
        if request.len() < MAILBOX_HEADER {
            return Some(self.mailbox_error(mailbox_error::SIZE_TOO_SHORT));
        }
        let length = usize::from(le_u16(&request[0..2]));
        let payload = &request[MAILBOX_HEADER..request.len().min(MAILBOX_HEADER + length)];
        if request[5] & 0x0F != TYPE_COE {
            return Some(self.mailbox_error(mailbox_error::UNSUPPORTED_PROTOCOL));
        }
        if payload.len() < 2 {
            return Some(self.mailbox_error(mailbox_error::SIZE_TOO_SHORT));
        }
        if payload[1] >> 4 != service::SDO_REQUEST {
            return Some(self.mailbox_error(mailbox_error::SERVICE_NOT_SUPPORTED));
        }
        if payload.len() < SDO_MIN {
            return Some(self.mailbox_error(mailbox_error::SIZE_TOO_SHORT));
        }
        self.sdo(&payload[2..])
    }
}

impl MailboxHandler for CoeServer {
    fn handle(&mut self, request: &[u8]) -> Option<Vec<u8>> {
        // A repetition (ETG.1000.4: the counter detects duplicates) is the same mailbox with
        // the same non-zero counter: answered as before, not executed again. The same
        // counter with other content is a new request (a MainDevice that started counting
        // again, as ethercrab does at every init).
        let counter = request.get(5).map_or(0, |b| (b >> 4) & 0x07);
        if let Some((last, reply)) = &self.last {
            if counter != 0 && last == request {
                return reply.clone();
            }
        }
        let reply = self.answer(request);
        self.last = Some((request.to_vec(), reply.clone()));
        reply
    }
}
