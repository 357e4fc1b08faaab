//! The firmware's whole conversation with a robot: the runtime's sans-IO
//! P2OS link ([`Link`]: SYNC0, SYNC1, SYNC2, OPEN, ENABLE 1, PULSE when the
//! line is quiet, STOP when SIPs stop) around the control loop
//! ([`Firmware`]), as `fuzzyc drive` runs them on a host.
//!
//! Until the link is open, the bytes go to a decoder of their own and every
//! packet to the link. Once open, SETO is sent (odometry to (0, 0), facing
//! +x: the frame the path is given in), the SIPs of the next
//! [`SETO_HOLD_MS`] are held so that none from before SETO reaches the
//! follower, and from then on the bytes go through the control loop: every
//! packet to the link too, and every step's VEL2 out through the link (which
//! refuses it while its SIP watchdog has tripped).

use embedded_io::Write;
use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{ControlLoop, Counters, Event, Step};
use fuzzy_runtime::p2os::link::MIN_OUT_LEN;
use fuzzy_runtime::p2os::{Command, Decoder, Link, LinkConfig, LinkEvent, Packet};
use fuzzy_runtime::path::{PathSpec, Point};

use crate::Firmware;

/// How long after SETO the SIPs are held, ms (three SIP periods).
pub const SETO_HOLD_MS: u32 = 300;

/// What the session has done, beyond the control loop's [`Counters`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SessionCounters {
    /// The control loop's counters (steps, bytes, the decoder's drops).
    pub control: Counters,
    /// VEL2 packets sent.
    pub vel2_sent: u32,
    /// Steps whose VEL2 the link refused (SIP watchdog tripped).
    pub vel2_refused: u32,
    /// The handshake decoder's packets with a bad checksum.
    pub handshake_bad_checksum: u32,
}

/// A [`Firmware`] behind a P2OS [`Link`].
#[derive(Debug, Clone)]
pub struct Session<'a, C, const N: usize = 2> {
    firmware: Firmware<'a, C, N>,
    link: Link,
    handshake: Decoder,
    vel2_sent: u32,
    vel2_refused: u32,
    last_step: Option<Step>,
}

impl<'a, C: Controller<N, 2>, const N: usize> Session<'a, C, N> {
    /// A session that has not started.
    pub fn new(firmware: Firmware<'a, C, N>, config: LinkConfig) -> Self {
        Self {
            firmware,
            link: Link::new(config),
            handshake: Decoder::new(),
            vel2_sent: 0,
            vel2_refused: 0,
            last_step: None,
        }
    }

    /// The control loop, for the operator link's station.
    pub fn control_mut(&mut self) -> &mut ControlLoop<'a, C, N> {
        self.firmware.control_mut()
    }

    /// The same session on another path, from its start
    /// ([`Firmware::with_path`]): the link stays as it is.
    pub fn with_path<'b>(self, path: PathSpec<&'b [Point]>) -> Session<'b, C, N> {
        Session {
            firmware: self.firmware.with_path(path),
            link: self.link,
            handshake: self.handshake,
            vel2_sent: self.vel2_sent,
            vel2_refused: self.vel2_refused,
            last_step: self.last_step,
        }
    }

    /// The last control step taken, if any (for telemetry).
    pub fn last_step(&self) -> Option<&Step> {
        self.last_step.as_ref()
    }

    /// The link (its state, its tries).
    pub fn link(&self) -> &Link {
        &self.link
    }

    /// The counters.
    pub fn counters(&self) -> SessionCounters {
        SessionCounters {
            control: self.firmware.summary(),
            vel2_sent: self.vel2_sent,
            vel2_refused: self.vel2_refused,
            handshake_bad_checksum: self.handshake.stats().bad_checksum,
        }
    }

    /// Starts the handshake: SYNC0.
    pub fn start<W: Write>(&mut self, now_ms: u32, tx: &mut W) -> Result<(), W::Error> {
        let mut out = [0u8; MIN_OUT_LEN];
        let n = self.link.start(now_ms, &mut out).map_or(0, |o| o.len);
        tx.write_all(&out[..n])
    }

    /// Takes bytes from the robot that arrived at `now_ms`; writes whatever
    /// the link and the control loop send in answer. Returns the last link
    /// event, if any.
    pub fn feed<W: Write>(
        &mut self,
        bytes: &[u8],
        now_ms: u32,
        tx: &mut W,
    ) -> Result<Option<LinkEvent>, W::Error> {
        let mut rest = bytes;
        let mut last = None;
        while !self.link.is_open() && !rest.is_empty() {
            let Some(r) = self.handshake.decode(&mut rest, now_ms) else {
                break;
            };
            let Ok(packet) = r else { continue };
            let event = on_packet(&mut self.link, &packet, now_ms, tx)?;
            last = event.or(last);
            if event == Some(LinkEvent::Opened) {
                self.opened(now_ms, tx)?;
            }
        }
        if !self.link.is_open() || rest.is_empty() {
            return Ok(last);
        }
        let (link, sent, refused, last_step) = (
            &mut self.link,
            &mut self.vel2_sent,
            &mut self.vel2_refused,
            &mut self.last_step,
        );
        self.firmware.feed_events(rest, now_ms, |event| {
            last = on_packet(link, event.packet(), now_ms, tx)?.or(last);
            if let Event::Step { step, .. } = event {
                *last_step = Some(*step);
                let mut out = [0u8; MIN_OUT_LEN];
                match link.command(&step.command(), now_ms, &mut out) {
                    Ok(n) => {
                        tx.write_all(&out[..n])?;
                        *sent = sent.wrapping_add(1);
                    }
                    Err(_) => *refused = refused.wrapping_add(1),
                }
            }
            Ok(())
        })?;
        Ok(last)
    }

    /// Lets the link's time pass (handshake timeouts, PULSE, the SIP
    /// watchdog): call it every few milliseconds.
    pub fn poll<W: Write>(
        &mut self,
        now_ms: u32,
        tx: &mut W,
    ) -> Result<Option<LinkEvent>, W::Error> {
        let mut out = [0u8; MIN_OUT_LEN];
        let Ok(o) = self.link.poll(now_ms, &mut out) else {
            return Ok(None);
        };
        tx.write_all(&out[..o.len])?;
        if o.event == Some(LinkEvent::Opened) {
            // CONFIG asked for and not answered in time: open all the same.
            self.opened(now_ms, tx)?;
        }
        Ok(o.event)
    }

    /// Leaves: ENABLE 0 and CLOSE (if the robot was opened); then flushes.
    pub fn leave<W: Write>(&mut self, now_ms: u32, tx: &mut W) -> Result<(), W::Error> {
        let mut out = [0u8; MIN_OUT_LEN];
        let n = self.link.leave(now_ms, &mut out).map_or(0, |o| o.len);
        tx.write_all(&out[..n])?;
        tx.flush()
    }

    fn opened<W: Write>(&mut self, now_ms: u32, tx: &mut W) -> Result<(), W::Error> {
        let mut out = [0u8; MIN_OUT_LEN];
        if let Ok(n) = self.link.command(&Command::SetO, now_ms, &mut out) {
            tx.write_all(&out[..n])?;
        }
        self.firmware.hold_until(now_ms.wrapping_add(SETO_HOLD_MS));
        Ok(())
    }
}

/// Hands one packet to the link and writes what it answers.
fn on_packet<W: Write>(
    link: &mut Link,
    packet: &Packet<'_>,
    now_ms: u32,
    tx: &mut W,
) -> Result<Option<LinkEvent>, W::Error> {
    let mut out = [0u8; MIN_OUT_LEN];
    // The buffer holds whatever one call writes (MIN_OUT_LEN).
    let Ok(o) = link.on_packet(packet, now_ms, &mut out) else {
        return Ok(None);
    };
    tx.write_all(&out[..o.len])?;
    Ok(o.event)
}
