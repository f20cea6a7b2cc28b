//! What the emulated ESC's mailbox sync managers carry (SM0: MainDevice -> SubDevice, SM1:
//! SubDevice -> MainDevice) and who answers it. The ESC only moves whole mailboxes; a
//! protocol handler (CoE, `coe.rs`) reads the request and writes the reply, so each can be
//! tested alone: the ESC with any handler, the protocol with mailboxes written by hand.

/// Size of the mailbox header (ETG.1000.4, 5.6): length (u16, bytes after the header),
/// address (u16), channel and priority (u8), type (low nibble) and counter (bits 4..6) (u8).
pub const MAILBOX_HEADER: usize = 6;

/// Mailbox type of CoE (CANopen over EtherCAT) in the header's low nibble.
pub const TYPE_COE: u8 = 3;

/// Answers the mailboxes a MainDevice writes.
pub trait MailboxHandler {
    /// `request` is one whole mailbox as the MainDevice wrote it into SM0, header included,
    /// cut to the length its header gives (not the sync manager's whole size). Returns the
    /// whole reply mailbox, header included (the handler sets its type and counter), to be
    /// presented in SM1, or `None` when the request needs no answer.
    fn handle(&mut self, request: &[u8]) -> Option<Vec<u8>>;
}
