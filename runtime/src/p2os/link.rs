//! The connection state machine: handshake, open, keep-alive, watchdog,
//! leaving. Driven by received packets and the caller's clock; it returns
//! the bytes to send and never sleeps or reads.

use core::fmt;

use super::EncodeError;
use super::command::Command;
use super::frame::Packet;
use super::reply::{CONFIG_REPLY, Sync2Reply};
use super::sip::is_sip;

/// A buffer this large always holds what one call writes.
pub const MIN_OUT_LEN: usize = 32;

/// Timing and behaviour of a [`Link`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LinkConfig {
    /// How long each handshake step (and OPEN) waits for its reply, ms.
    pub step_timeout_ms: u32,
    /// SYNC0 attempts before giving up.
    pub max_tries: u8,
    /// After a CLOSE sent to a robot found open: how long to ignore its
    /// last packets before SYNC0, ms.
    pub settle_ms: u32,
    /// PULSE after this long without sending, ms.
    pub pulse_interval_ms: u32,
    /// STOP after this long without a SIP, ms.
    pub sip_watchdog_ms: u32,
    /// Ask for the CONFIG reply after OPEN.
    pub request_config: bool,
    /// How long to wait for the CONFIG reply, ms.
    pub config_timeout_ms: u32,
    /// Send ENABLE 1 once open.
    pub enable_motors: bool,
}

impl Default for LinkConfig {
    fn default() -> Self {
        Self {
            step_timeout_ms: 1000,
            max_tries: 10,
            settle_ms: 200,
            pulse_interval_ms: 500,
            sip_watchdog_ms: 500,
            request_config: false,
            config_timeout_ms: 1000,
            enable_motors: true,
        }
    }
}

/// A handshake step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SyncStep {
    /// SYNC0 sent, waiting for its echo.
    Sync0,
    /// SYNC1 sent, waiting for its echo.
    Sync1,
    /// SYNC2 sent, waiting for the robot's three strings.
    Sync2,
}

/// Where the link is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkState {
    /// Not started.
    Idle,
    /// In the handshake.
    Syncing(SyncStep),
    /// CLOSE sent to a robot that was already open; waiting before SYNC0.
    Settling,
    /// OPEN sent, waiting for the first SIP.
    Opening,
    /// CONFIG sent, waiting for its reply.
    Configuring,
    /// Open: SIPs arrive, commands may be sent.
    Open,
    /// Left with ENABLE 0 and CLOSE (or stopped before opening).
    Closed,
    /// Gave up after the configured number of tries.
    Failed,
}

/// Something the caller may want to know about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkEvent {
    /// The SYNC2 reply arrived; OPEN was sent. Decode the packet with
    /// [`Sync2Reply::decode`] for the robot's name.
    Synced,
    /// The robot answered the handshake with SIPs: CLOSE was sent and the
    /// handshake will start over.
    AlreadyOpen,
    /// A wrong reply or a timeout restarted the handshake at SYNC0.
    Restarted,
    /// The link is open (motors enabled if configured). If CONFIG was
    /// asked for, the packet that triggered this may be its reply.
    Opened,
    /// No SIP for the watchdog time: STOP was sent.
    WatchdogStop,
    /// SIPs arrive again after a watchdog stop.
    SipsResumed,
    /// The handshake failed too often.
    GaveUp,
    /// ENABLE 0 and CLOSE were sent.
    Closed,
}

/// What one call produced: `len` bytes at the start of the caller's buffer
/// to send now, and maybe an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Output {
    /// Bytes written to the output buffer.
    pub len: usize,
    /// What happened.
    pub event: Option<LinkEvent>,
}

/// Why the link refused a call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkError {
    /// The output buffer is too small (see [`MIN_OUT_LEN`]).
    Encode(EncodeError),
    /// Commands can only be sent while open.
    NotOpen,
    /// A motion command while no SIP arrived for the watchdog time.
    Stale,
}

impl From<EncodeError> for LinkError {
    fn from(e: EncodeError) -> Self {
        Self::Encode(e)
    }
}

impl fmt::Display for LinkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Encode(e) => write!(f, "cannot encode: {e}"),
            Self::NotOpen => f.write_str("link is not open"),
            Self::Stale => f.write_str("no recent SIP: motion commands refused"),
        }
    }
}

impl core::error::Error for LinkError {}

/// The client side of a P2OS connection, sans-IO.
///
/// Feed it every received packet ([`Link::on_packet`]) and call
/// [`Link::poll`] regularly (every few ms, or at least every SIP period);
/// send whatever bytes they write. Application commands go through
/// [`Link::command`] so the keep-alive knows when the line was last used.
#[derive(Debug, Clone)]
pub struct Link {
    config: LinkConfig,
    state: LinkState,
    tries: u8,
    step_started_ms: u32,
    last_sent_ms: u32,
    last_sip_ms: u32,
    stale: bool,
}

struct Out<'b> {
    buf: &'b mut [u8],
    len: usize,
}

impl Out<'_> {
    fn push(&mut self, cmd: Command<'_>) -> Result<(), EncodeError> {
        let rest = self.buf.get_mut(self.len..).unwrap_or_default();
        self.len += cmd.encode(rest)?;
        Ok(())
    }
}

impl Link {
    /// A link that has not started.
    pub const fn new(config: LinkConfig) -> Self {
        Self {
            config,
            state: LinkState::Idle,
            tries: 0,
            step_started_ms: 0,
            last_sent_ms: 0,
            last_sip_ms: 0,
            stale: false,
        }
    }

    /// The current state.
    pub const fn state(&self) -> LinkState {
        self.state
    }

    /// SYNC0 attempts so far.
    pub const fn tries(&self) -> u8 {
        self.tries
    }

    /// Whether the link is open.
    pub const fn is_open(&self) -> bool {
        matches!(self.state, LinkState::Open)
    }

    /// Whether the watchdog stopped the robot and no SIP arrived since.
    pub const fn is_stale(&self) -> bool {
        self.stale
    }

    /// The configuration.
    pub const fn config(&self) -> &LinkConfig {
        &self.config
    }

    /// Starts (or restarts) the handshake: writes SYNC0.
    pub fn start(&mut self, now_ms: u32, out: &mut [u8]) -> Result<Output, LinkError> {
        let mut o = Out { buf: out, len: 0 };
        self.tries = 0;
        self.stale = false;
        let event = self.sync0(now_ms, &mut o)?;
        Ok(Output { len: o.len, event })
    }

    /// Handles one received packet.
    pub fn on_packet(
        &mut self,
        packet: &Packet<'_>,
        now_ms: u32,
        out: &mut [u8],
    ) -> Result<Output, LinkError> {
        let mut o = Out { buf: out, len: 0 };
        let kind = packet.kind();
        let sip = is_sip(kind);
        if sip {
            self.last_sip_ms = now_ms;
        }
        let event = match self.state {
            LinkState::Syncing(step) => {
                if sip {
                    self.send(Command::Close, now_ms, &mut o)?;
                    self.state = LinkState::Settling;
                    self.step_started_ms = now_ms;
                    Some(LinkEvent::AlreadyOpen)
                } else {
                    match step {
                        SyncStep::Sync0 if kind == 0 => {
                            self.next_step(SyncStep::Sync1, Command::Sync1, now_ms, &mut o)?;
                            None
                        }
                        SyncStep::Sync1 if kind == 1 => {
                            self.next_step(SyncStep::Sync2, Command::Sync2, now_ms, &mut o)?;
                            None
                        }
                        SyncStep::Sync2 if Sync2Reply::decode(*packet).is_ok() => {
                            self.send(Command::Open, now_ms, &mut o)?;
                            self.state = LinkState::Opening;
                            self.step_started_ms = now_ms;
                            Some(LinkEvent::Synced)
                        }
                        _ => self.restart(now_ms, &mut o)?,
                    }
                }
            }
            LinkState::Opening if sip => {
                if self.config.request_config {
                    self.send(Command::Config, now_ms, &mut o)?;
                    self.state = LinkState::Configuring;
                    self.step_started_ms = now_ms;
                    None
                } else {
                    Some(self.opened(now_ms, &mut o)?)
                }
            }
            LinkState::Configuring if kind == CONFIG_REPLY => Some(self.opened(now_ms, &mut o)?),
            LinkState::Open if sip && self.stale => {
                self.stale = false;
                Some(LinkEvent::SipsResumed)
            }
            _ => None,
        };
        Ok(Output { len: o.len, event })
    }

    /// Handles the passing of time: handshake timeouts, the SIP watchdog
    /// and PULSE.
    pub fn poll(&mut self, now_ms: u32, out: &mut [u8]) -> Result<Output, LinkError> {
        let mut o = Out { buf: out, len: 0 };
        let since_step = now_ms.wrapping_sub(self.step_started_ms);
        let event = match self.state {
            LinkState::Syncing(_) | LinkState::Opening
                if since_step >= self.config.step_timeout_ms =>
            {
                self.restart(now_ms, &mut o)?
            }
            LinkState::Settling if since_step >= self.config.settle_ms => {
                self.restart(now_ms, &mut o)?
            }
            LinkState::Configuring if since_step >= self.config.config_timeout_ms => {
                Some(self.opened(now_ms, &mut o)?)
            }
            LinkState::Open => {
                let mut event = None;
                if !self.stale
                    && now_ms.wrapping_sub(self.last_sip_ms) >= self.config.sip_watchdog_ms
                {
                    self.stale = true;
                    self.send(Command::Stop, now_ms, &mut o)?;
                    event = Some(LinkEvent::WatchdogStop);
                }
                if now_ms.wrapping_sub(self.last_sent_ms) >= self.config.pulse_interval_ms {
                    self.send(Command::Pulse, now_ms, &mut o)?;
                }
                event
            }
            _ => None,
        };
        Ok(Output { len: o.len, event })
    }

    /// Writes an application command (only while open). Motion commands
    /// are refused while the SIP watchdog has tripped.
    pub fn command(
        &mut self,
        cmd: &Command<'_>,
        now_ms: u32,
        out: &mut [u8],
    ) -> Result<usize, LinkError> {
        if !self.is_open() {
            return Err(LinkError::NotOpen);
        }
        if self.stale && cmd.is_motion() {
            return Err(LinkError::Stale);
        }
        let mut o = Out { buf: out, len: 0 };
        self.send(*cmd, now_ms, &mut o)?;
        Ok(o.len)
    }

    /// Leaves: ENABLE 0 then CLOSE if the robot was opened; the state
    /// becomes [`LinkState::Closed`].
    pub fn leave(&mut self, now_ms: u32, out: &mut [u8]) -> Result<Output, LinkError> {
        let mut o = Out { buf: out, len: 0 };
        let opened = matches!(
            self.state,
            LinkState::Opening | LinkState::Configuring | LinkState::Open
        );
        if opened {
            self.send(Command::Enable(false), now_ms, &mut o)?;
            self.send(Command::Close, now_ms, &mut o)?;
        }
        self.state = LinkState::Closed;
        Ok(Output {
            len: o.len,
            event: opened.then_some(LinkEvent::Closed),
        })
    }

    fn send(&mut self, cmd: Command<'_>, now_ms: u32, o: &mut Out<'_>) -> Result<(), EncodeError> {
        o.push(cmd)?;
        self.last_sent_ms = now_ms;
        Ok(())
    }

    fn sync0(&mut self, now_ms: u32, o: &mut Out<'_>) -> Result<Option<LinkEvent>, EncodeError> {
        self.tries = self.tries.saturating_add(1);
        if self.tries > self.config.max_tries {
            self.state = LinkState::Failed;
            return Ok(Some(LinkEvent::GaveUp));
        }
        self.next_step(SyncStep::Sync0, Command::SYNC0, now_ms, o)?;
        Ok(None)
    }

    fn next_step(
        &mut self,
        step: SyncStep,
        cmd: Command<'_>,
        now_ms: u32,
        o: &mut Out<'_>,
    ) -> Result<(), EncodeError> {
        self.send(cmd, now_ms, o)?;
        self.state = LinkState::Syncing(step);
        self.step_started_ms = now_ms;
        Ok(())
    }

    fn restart(&mut self, now_ms: u32, o: &mut Out<'_>) -> Result<Option<LinkEvent>, EncodeError> {
        Ok(Some(self.sync0(now_ms, o)?.unwrap_or(LinkEvent::Restarted)))
    }

    fn opened(&mut self, now_ms: u32, o: &mut Out<'_>) -> Result<LinkEvent, EncodeError> {
        if self.config.enable_motors {
            self.send(Command::Enable(true), now_ms, o)?;
        }
        self.state = LinkState::Open;
        self.last_sip_ms = now_ms;
        self.stale = false;
        Ok(LinkEvent::Opened)
    }
}
