//! Host adapters (`std`): a [`Driver`] runs the sans-IO [`Decoder`] and
//! [`Link`] over any byte stream with a read timeout — a TCP socket
//! ([`connect_tcp`], default 127.0.0.1:8101) or a serial port
//! ([`open_serial`], 9600 or 38400 baud).

mod transport;

use std::fmt;
use std::io::{self, ErrorKind, Read, Write};
use std::time::{Duration, Instant};
use std::vec::Vec;

pub use transport::{DEFAULT_TCP_ADDR, READ_TIMEOUT, SERIAL_BAUDS, connect_tcp, open_serial};

use crate::p2os::{Command, Decoder, Link, LinkConfig, LinkError, LinkEvent, LinkState, Packet};

/// Why the driver stopped.
#[derive(Debug)]
pub enum HostError {
    /// Reading or writing the transport failed.
    Io(io::Error),
    /// The link refused a command.
    Link(LinkError),
    /// The handshake failed too often.
    GaveUp,
    /// The link did not open in time.
    Timeout,
    /// The transport closed.
    Disconnected,
}

impl fmt::Display for HostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Io(e) => write!(f, "I/O error: {e}"),
            Self::Link(e) => write!(f, "link: {e}"),
            Self::GaveUp => f.write_str("the robot did not complete the handshake"),
            Self::Timeout => f.write_str("timed out waiting for the robot"),
            Self::Disconnected => f.write_str("the robot closed the connection"),
        }
    }
}

impl std::error::Error for HostError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(e) => Some(e),
            Self::Link(e) => Some(e),
            _ => None,
        }
    }
}

impl From<io::Error> for HostError {
    fn from(e: io::Error) -> Self {
        Self::Io(e)
    }
}

impl From<LinkError> for HostError {
    fn from(e: LinkError) -> Self {
        Self::Link(e)
    }
}

/// Drives a P2OS [`Link`] over a transport: reads bytes into the
/// [`Decoder`], hands packets to the link (and to the caller), writes what
/// the link asks for. The clock is milliseconds since the driver was made.
#[derive(Debug)]
pub struct Driver<T> {
    io: T,
    decoder: Decoder,
    link: Link,
    epoch: Instant,
    out: [u8; 64],
}

impl<T: Read + Write> Driver<T> {
    /// A driver over `io`, which should have a short read timeout
    /// ([`READ_TIMEOUT`]) so [`Driver::pump`] returns regularly.
    pub fn new(io: T, config: LinkConfig) -> Self {
        Self {
            io,
            decoder: Decoder::new(),
            link: Link::new(config),
            epoch: Instant::now(),
            out: [0; 64],
        }
    }

    /// Milliseconds since the driver was made.
    pub fn now_ms(&self) -> u32 {
        self.epoch.elapsed().as_millis() as u32
    }

    /// The link state machine.
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The decoder (for its counters).
    pub fn decoder(&self) -> &Decoder {
        &self.decoder
    }

    /// The transport.
    pub fn transport(&mut self) -> &mut T {
        &mut self.io
    }

    /// Starts the handshake and pumps until the link is open.
    pub fn connect(&mut self, timeout: Duration) -> Result<(), HostError> {
        self.connect_while(timeout, || true).map(|_| ())
    }

    /// [`Driver::connect`], asking `go_on` between reads (every
    /// [`READ_TIMEOUT`] or so): `Ok(false)` when it said no before the link
    /// opened (a stop request, such as Ctrl-C, during the handshake).
    pub fn connect_while(
        &mut self,
        timeout: Duration,
        mut go_on: impl FnMut() -> bool,
    ) -> Result<bool, HostError> {
        let now = self.now_ms();
        let o = self.link.start(now, &mut self.out)?;
        self.io.write_all(&self.out[..o.len])?;
        let deadline = Instant::now() + timeout;
        loop {
            if !go_on() {
                return Ok(false);
            }
            self.pump(|_| {})?;
            match self.link.state() {
                LinkState::Open => return Ok(true),
                LinkState::Failed => return Err(HostError::GaveUp),
                _ if Instant::now() >= deadline => return Err(HostError::Timeout),
                _ => {}
            }
        }
    }

    /// Reads what arrived into `buf`, waiting at most the transport's
    /// read timeout: the number of bytes (0 when none came in time, or
    /// when a signal interrupted the wait: the caller's loop looks at its
    /// stop flag and reads again, so EINTR is never a lost link).
    pub fn read(&mut self, buf: &mut [u8]) -> Result<usize, HostError> {
        match self.io.read(buf) {
            Ok(0) => Err(HostError::Disconnected),
            Ok(n) => Ok(n),
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) =>
            {
                Ok(0)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// Hands a packet decoded elsewhere (by a control loop) to the link and
    /// writes what it answers; returns the link's event.
    pub fn on_packet(&mut self, packet: &Packet<'_>) -> Result<Option<LinkEvent>, HostError> {
        let now = self.now_ms();
        let o = self.link.on_packet(packet, now, &mut self.out)?;
        self.io.write_all(&self.out[..o.len])?;
        Ok(o.event)
    }

    /// Lets the link keep time (PULSE, watchdog) and writes its bytes.
    pub fn poll(&mut self) -> Result<Option<LinkEvent>, HostError> {
        let now = self.now_ms();
        let o = self.link.poll(now, &mut self.out)?;
        self.io.write_all(&self.out[..o.len])?;
        Ok(o.event)
    }

    /// Reads what arrived (waiting at most the transport's read timeout),
    /// decodes it with the driver's own decoder, hands every packet to the
    /// link and then to `on_packet`, lets the link keep time (PULSE,
    /// watchdog) and writes its bytes. Returns the link's events.
    pub fn pump(
        &mut self,
        mut on_packet: impl FnMut(Packet<'_>),
    ) -> Result<Vec<LinkEvent>, HostError> {
        let mut events = Vec::new();
        let mut buf = [0u8; 512];
        let n = self.read(&mut buf)?;
        let now = self.now_ms();
        let mut rest = &buf[..n];
        while let Some(r) = self.decoder.decode(&mut rest, now) {
            let Ok(packet) = r else { continue };
            let o = self.link.on_packet(&packet, now, &mut self.out)?;
            self.io.write_all(&self.out[..o.len])?;
            events.extend(o.event);
            on_packet(packet);
        }
        events.extend(self.poll()?);
        Ok(events)
    }

    /// Sends a command through the link (so PULSE timing and the watchdog
    /// see it).
    pub fn send(&mut self, cmd: &Command<'_>) -> Result<(), HostError> {
        let now = self.now_ms();
        let n = self.link.command(cmd, now, &mut self.out)?;
        self.io.write_all(&self.out[..n])?;
        Ok(())
    }

    /// Leaves: ENABLE 0, CLOSE.
    pub fn close(&mut self) -> Result<(), HostError> {
        let now = self.now_ms();
        let o = self.link.leave(now, &mut self.out)?;
        self.io.write_all(&self.out[..o.len])?;
        self.io.flush()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;

    /// A transport whose reads play a script; writes are kept.
    struct Script {
        reads: VecDeque<io::Result<Vec<u8>>>,
        written: Vec<u8>,
    }

    impl Read for Script {
        fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
            match self.reads.pop_front() {
                Some(Ok(b)) => {
                    buf[..b.len()].copy_from_slice(&b);
                    Ok(b.len())
                }
                Some(Err(e)) => Err(e),
                None => Err(ErrorKind::WouldBlock.into()),
            }
        }
    }

    impl Write for Script {
        fn write(&mut self, b: &[u8]) -> io::Result<usize> {
            self.written.extend_from_slice(b);
            Ok(b.len())
        }

        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    fn script(reads: Vec<io::Result<Vec<u8>>>) -> Driver<Script> {
        let io = Script {
            reads: reads.into(),
            written: Vec::new(),
        };
        Driver::new(io, LinkConfig::default())
    }

    #[test]
    fn a_signal_during_a_read_is_not_a_lost_link() {
        // Before: EINTR (a Ctrl-C arriving while the socket waited for its
        // read timeout) came back as an I/O error, and `drive` reported
        // "lost the link … Interrupted system call" instead of stopping.
        let mut d = script(vec![
            Err(ErrorKind::Interrupted.into()),
            Ok(vec![0xFA, 0xFB]),
            Err(io::Error::other("gone")),
            Ok(vec![]),
        ]);
        let mut buf = [0u8; 16];
        assert_eq!(d.read(&mut buf).unwrap(), 0);
        assert_eq!(d.read(&mut buf).unwrap(), 2);
        assert!(matches!(d.read(&mut buf), Err(HostError::Io(_))));
        assert!(matches!(d.read(&mut buf), Err(HostError::Disconnected)));
    }

    #[test]
    fn a_handshake_can_be_stopped() {
        let mut d = script(vec![]);
        let mut asked = 0;
        let opened = d
            .connect_while(Duration::from_secs(5), || {
                asked += 1;
                asked < 3
            })
            .unwrap();
        assert!(!opened);
        assert_eq!(asked, 3);
        // SYNC0 went out first.
        assert_eq!(
            d.transport().written[..6],
            [0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00]
        );
    }
}
