//! The bus's raw socket: an AF_PACKET socket bound to one interface that sends and
//! receives whole Ethernet frames of EtherType 0x88A4 (EtherCAT), and an eventfd that
//! wakes the thread waiting on it when ethercrab has a frame to send.

use std::ffi::CString;
use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};

/// EtherCAT's EtherType, in the byte order `socket(2)` and `sockaddr_ll` want.
const ETHERCAT: u16 = 0x88A4u16.to_be();

/// A bound, non-blocking AF_PACKET socket.
#[derive(Debug)]
pub struct PacketSocket {
    fd: OwnedFd,
}

/// A non-blocking eventfd: written by a waker, polled by the TX/RX thread.
#[derive(Debug)]
pub struct Event {
    fd: OwnedFd,
}

fn check(result: libc::c_int) -> io::Result<libc::c_int> {
    if result < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(result)
    }
}

impl PacketSocket {
    /// Opens the socket on `interface` (in the calling thread's network namespace). Needs
    /// CAP_NET_RAW.
    pub fn open(interface: &str) -> io::Result<PacketSocket> {
        let name = CString::new(interface)
            .map_err(|_| io::Error::new(io::ErrorKind::InvalidInput, "NUL in interface name"))?;
        // SAFETY: `name` is a valid NUL-terminated string for the duration of the call.
        let index = unsafe { libc::if_nametoindex(name.as_ptr()) };
        if index == 0 {
            return Err(io::Error::last_os_error());
        }
        // SAFETY: plain system call with constant arguments; the result is checked.
        let raw = check(unsafe {
            libc::socket(
                libc::AF_PACKET,
                libc::SOCK_RAW | libc::SOCK_CLOEXEC | libc::SOCK_NONBLOCK,
                i32::from(ETHERCAT),
            )
        })?;
        // SAFETY: `raw` is a fresh descriptor owned by nothing else.
        let fd = unsafe { OwnedFd::from_raw_fd(raw) };
        // SAFETY: sockaddr_ll is plain old data; all-zero is valid before the fields below.
        let mut address: libc::sockaddr_ll = unsafe { std::mem::zeroed() };
        address.sll_family = libc::AF_PACKET as u16;
        address.sll_protocol = ETHERCAT;
        address.sll_ifindex = index as i32;
        // SAFETY: `address` is a valid sockaddr_ll of the size given.
        check(unsafe {
            libc::bind(
                fd.as_raw_fd(),
                std::ptr::addr_of!(address).cast(),
                std::mem::size_of::<libc::sockaddr_ll>() as libc::socklen_t,
            )
        })?;
        Ok(PacketSocket { fd })
    }

    /// Sends one whole Ethernet frame; the bytes sent.
    pub fn send(&self, frame: &[u8]) -> io::Result<usize> {
        // SAFETY: `frame` is valid for reads of its length.
        let n = unsafe { libc::send(self.fd.as_raw_fd(), frame.as_ptr().cast(), frame.len(), 0) };
        usize::try_from(n).map_err(|_| io::Error::last_os_error())
    }

    /// The next frame received, if one is waiting (never blocks).
    pub fn receive(&self, buffer: &mut [u8]) -> io::Result<Option<usize>> {
        // SAFETY: `buffer` is valid for writes of its length.
        let n = unsafe {
            libc::recv(
                self.fd.as_raw_fd(),
                buffer.as_mut_ptr().cast(),
                buffer.len(),
                libc::MSG_DONTWAIT,
            )
        };
        match usize::try_from(n) {
            Ok(n) => Ok(Some(n)),
            Err(_) => match io::Error::last_os_error() {
                e if e.kind() == io::ErrorKind::WouldBlock => Ok(None),
                e if e.kind() == io::ErrorKind::Interrupted => Ok(None),
                e => Err(e),
            },
        }
    }

    /// Waits until a frame arrived or `event` was signalled, at most `timeout_ms`.
    pub fn wait(&self, event: &Event, timeout_ms: i32) {
        let mut fds = [
            libc::pollfd {
                fd: self.fd.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            },
            libc::pollfd {
                fd: event.fd.as_raw_fd(),
                events: libc::POLLIN,
                revents: 0,
            },
        ];
        // SAFETY: `fds` is a valid array of two pollfd for the duration of the call.
        // An error (EINTR) only ends the wait early: the caller loops.
        let _ = unsafe { libc::poll(fds.as_mut_ptr(), 2, timeout_ms) };
    }
}

impl Event {
    /// A fresh, unsignalled event.
    pub fn new() -> io::Result<Event> {
        // SAFETY: plain system call; the result is checked.
        let raw = check(unsafe { libc::eventfd(0, libc::EFD_NONBLOCK | libc::EFD_CLOEXEC) })?;
        // SAFETY: `raw` is a fresh descriptor owned by nothing else.
        Ok(Event {
            fd: unsafe { OwnedFd::from_raw_fd(raw) },
        })
    }

    /// Signals it (from any thread).
    pub fn signal(&self) {
        let one = 1u64;
        // SAFETY: `one` is valid for reads of 8 bytes. A full counter (EAGAIN) is still
        // signalled.
        let _ = unsafe { libc::write(self.fd.as_raw_fd(), std::ptr::addr_of!(one).cast(), 8) };
    }

    /// Clears it.
    pub fn clear(&self) {
        let mut count = 0u64;
        // SAFETY: `count` is valid for writes of 8 bytes; EAGAIN (not signalled) is fine.
        let _ = unsafe { libc::read(self.fd.as_raw_fd(), std::ptr::addr_of_mut!(count).cast(), 8) };
    }
}
