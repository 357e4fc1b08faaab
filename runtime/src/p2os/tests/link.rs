//! The connection state machine against scripted robot replies.

use crate::p2os::*;

const SYNC0: &[u8] = &[0xFA, 0xFB, 0x03, 0x00, 0x00, 0x00];
const SYNC1: &[u8] = &[0xFA, 0xFB, 0x03, 0x01, 0x00, 0x01];
const SYNC2: &[u8] = &[0xFA, 0xFB, 0x03, 0x02, 0x00, 0x02];
const OPEN: &[u8] = &[0xFA, 0xFB, 0x06, 0x01, 0x3B, 0x01, 0x00, 0x02, 0x3B];
const CLOSE: &[u8] = &[0xFA, 0xFB, 0x06, 0x02, 0x3B, 0x01, 0x00, 0x03, 0x3B];
const ENABLE0: &[u8] = &[0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x00, 0x00, 0x04, 0x3B];
// ENABLE 1: 0x043B + 0x0100 = 0x053B.
const ENABLE1: &[u8] = &[0xFA, 0xFB, 0x06, 0x04, 0x3B, 0x01, 0x00, 0x05, 0x3B];
const STOP: &[u8] = &[0xFA, 0xFB, 0x03, 0x1D, 0x00, 0x1D];
// CONFIG 1: 0x123B + 0x0100 = 0x133B.
const CONFIG: &[u8] = &[0xFA, 0xFB, 0x06, 0x12, 0x3B, 0x01, 0x00, 0x13, 0x3B];

const SYNC2_REPLY: &[u8] = b"fuzzy-robot\0Pioneer\0p3dx\0";
const SIP_PAYLOAD: [u8; 19] = [0; 19];

fn echo(n: u8) -> Packet<'static> {
    Packet::new(n, &[])
}

fn sip() -> Packet<'static> {
    Packet::new(0x32, &SIP_PAYLOAD)
}

struct Harness {
    link: Link,
    buf: [u8; MIN_OUT_LEN_],
}

const MIN_OUT_LEN_: usize = link::MIN_OUT_LEN;

impl Harness {
    fn new(config: LinkConfig) -> Self {
        Self {
            link: Link::new(config),
            buf: [0; MIN_OUT_LEN_],
        }
    }
    fn start(&mut self, now: u32) -> (Vec<u8>, Option<LinkEvent>) {
        let o = self.link.start(now, &mut self.buf).unwrap();
        (self.buf[..o.len].to_vec(), o.event)
    }
    fn packet(&mut self, p: Packet<'_>, now: u32) -> (Vec<u8>, Option<LinkEvent>) {
        let o = self.link.on_packet(&p, now, &mut self.buf).unwrap();
        (self.buf[..o.len].to_vec(), o.event)
    }
    fn poll(&mut self, now: u32) -> (Vec<u8>, Option<LinkEvent>) {
        let o = self.link.poll(now, &mut self.buf).unwrap();
        (self.buf[..o.len].to_vec(), o.event)
    }
    fn open(&mut self) {
        assert_eq!(self.start(0), (SYNC0.to_vec(), None));
        assert_eq!(self.packet(echo(0), 10), (SYNC1.to_vec(), None));
        assert_eq!(self.packet(echo(1), 20), (SYNC2.to_vec(), None));
        assert_eq!(
            self.packet(Packet::new(2, SYNC2_REPLY), 30),
            (OPEN.to_vec(), Some(LinkEvent::Synced))
        );
        assert_eq!(self.link.state(), LinkState::Opening);
        assert_eq!(
            self.packet(sip(), 130),
            (ENABLE1.to_vec(), Some(LinkEvent::Opened))
        );
        assert!(self.link.is_open());
    }
}

fn cat(parts: &[&[u8]]) -> Vec<u8> {
    parts.concat()
}

#[test]
fn whole_sequence_open_pulse_watchdog_leave() {
    let mut h = Harness::new(LinkConfig::default());
    h.open();
    // Last send at 130 (ENABLE). SIPs keep arriving every 100 ms.
    assert_eq!(h.packet(sip(), 230), (vec![], None));
    assert_eq!(h.poll(629), (vec![], None));
    assert_eq!(h.poll(630), (SYNC0.to_vec(), None), "PULSE after 500 ms");
    // A VEL2 through the link pushes the next PULSE back.
    let mut buf = [0; 16];
    let n = h
        .link
        .command(
            &Command::Vel2(Vel2 {
                left: 10,
                right: 15,
            }),
            700,
            &mut buf,
        )
        .unwrap();
    assert_eq!(
        &buf[..n],
        &[0xFA, 0xFB, 0x06, 0x20, 0x3B, 0x0F, 0x0A, 0x2F, 0x45]
    );
    assert_eq!(h.packet(sip(), 730), (vec![], None));
    assert_eq!(h.poll(1199), (vec![], None));
    assert_eq!(
        h.poll(1200),
        (SYNC0.to_vec(), None),
        "500 ms after the VEL2"
    );
    assert!(!h.link.is_stale());
}

#[test]
fn watchdog_stops_once_and_refuses_motion_until_sips_resume() {
    let mut h = Harness::new(LinkConfig::default());
    h.open();
    assert_eq!(h.packet(sip(), 200), (vec![], None));
    assert_eq!(h.poll(630), (SYNC0.to_vec(), None), "PULSE");
    assert_eq!(h.poll(699), (vec![], None));
    assert_eq!(h.poll(700), (STOP.to_vec(), Some(LinkEvent::WatchdogStop)));
    assert!(h.link.is_stale());
    assert_eq!(h.poll(800), (vec![], None), "STOP is sent once");
    let mut buf = [0; 16];
    assert_eq!(
        h.link.command(&Command::Vel(100), 850, &mut buf),
        Err(LinkError::Stale)
    );
    // Non-motion commands still go out.
    assert_eq!(h.link.command(&Command::Stop, 860, &mut buf), Ok(6));
    assert_eq!(h.packet(sip(), 900), (vec![], Some(LinkEvent::SipsResumed)));
    assert!(h.link.command(&Command::Vel(100), 910, &mut buf).is_ok());
    // Leaving: ENABLE 0 then CLOSE.
    let o = h.link.leave(950, &mut h.buf).unwrap();
    assert_eq!(h.buf[..o.len].to_vec(), cat(&[ENABLE0, CLOSE]));
    assert_eq!(o.event, Some(LinkEvent::Closed));
    assert_eq!(h.link.state(), LinkState::Closed);
    assert_eq!(
        h.link.command(&Command::Vel(100), 960, &mut buf),
        Err(LinkError::NotOpen)
    );
}

#[test]
fn silence_retries_every_second_and_gives_up_after_ten_tries() {
    let mut h = Harness::new(LinkConfig::default());
    assert_eq!(h.start(0), (SYNC0.to_vec(), None));
    assert_eq!(h.link.tries(), 1);
    assert_eq!(h.poll(999), (vec![], None));
    for t in 2..=10u32 {
        let now = (t - 1) * 1000;
        assert_eq!(h.poll(now), (SYNC0.to_vec(), Some(LinkEvent::Restarted)));
        assert_eq!(u32::from(h.link.tries()), t);
    }
    assert_eq!(h.poll(10_000), (vec![], Some(LinkEvent::GaveUp)));
    assert_eq!(h.link.state(), LinkState::Failed);
    assert_eq!(h.poll(20_000), (vec![], None));
}

#[test]
fn a_step_that_times_out_later_in_the_handshake_restarts_at_sync0() {
    let mut h = Harness::new(LinkConfig::default());
    h.start(0);
    assert_eq!(h.packet(echo(0), 100), (SYNC1.to_vec(), None));
    assert_eq!(h.packet(echo(1), 200), (SYNC2.to_vec(), None));
    // The step timer restarted at 200: nothing at 1100, SYNC0 at 1200.
    assert_eq!(h.poll(1199), (vec![], None));
    assert_eq!(h.poll(1200), (SYNC0.to_vec(), Some(LinkEvent::Restarted)));
    assert_eq!(h.link.state(), LinkState::Syncing(link::SyncStep::Sync0));
}

#[test]
fn wrong_replies_restart_the_handshake() {
    let mut h = Harness::new(LinkConfig::default());
    h.start(0);
    assert_eq!(h.packet(echo(0), 10), (SYNC1.to_vec(), None));
    // SYNC0's echo again instead of SYNC1's.
    assert_eq!(
        h.packet(echo(0), 20),
        (SYNC0.to_vec(), Some(LinkEvent::Restarted))
    );
    assert_eq!(h.link.tries(), 2);
    assert_eq!(h.packet(echo(0), 30), (SYNC1.to_vec(), None));
    assert_eq!(h.packet(echo(1), 40), (SYNC2.to_vec(), None));
    // A SYNC2 reply without its strings.
    assert_eq!(
        h.packet(Packet::new(2, b"x"), 50),
        (SYNC0.to_vec(), Some(LinkEvent::Restarted))
    );
    assert_eq!(h.link.tries(), 3);
}

#[test]
fn a_robot_already_open_is_closed_and_the_handshake_starts_over() {
    let mut h = Harness::new(LinkConfig::default());
    h.start(0);
    assert_eq!(
        h.packet(sip(), 50),
        (CLOSE.to_vec(), Some(LinkEvent::AlreadyOpen))
    );
    assert_eq!(h.link.state(), LinkState::Settling);
    // Its last SIPs are ignored while it settles.
    assert_eq!(h.packet(sip(), 150), (vec![], None));
    assert_eq!(h.poll(249), (vec![], None));
    assert_eq!(h.poll(250), (SYNC0.to_vec(), Some(LinkEvent::Restarted)));
    assert_eq!(h.link.tries(), 2);
    assert_eq!(h.packet(echo(0), 260), (SYNC1.to_vec(), None));
}

#[test]
fn opening_without_sips_restarts() {
    let mut h = Harness::new(LinkConfig::default());
    h.start(0);
    h.packet(echo(0), 10);
    h.packet(echo(1), 20);
    h.packet(Packet::new(2, SYNC2_REPLY), 30);
    // A late echo is ignored while opening.
    assert_eq!(h.packet(echo(1), 40), (vec![], None));
    assert_eq!(h.poll(1030), (SYNC0.to_vec(), Some(LinkEvent::Restarted)));
}

#[test]
fn config_is_asked_for_when_configured() {
    let config = LinkConfig {
        request_config: true,
        ..LinkConfig::default()
    };
    let mut h = Harness::new(config);
    h.start(0);
    h.packet(echo(0), 10);
    h.packet(echo(1), 20);
    h.packet(Packet::new(2, SYNC2_REPLY), 30);
    assert_eq!(h.packet(sip(), 130), (CONFIG.to_vec(), None));
    assert_eq!(h.link.state(), LinkState::Configuring);
    assert_eq!(h.packet(sip(), 230), (vec![], None));
    assert_eq!(
        h.packet(Packet::new(0x20, b"Pioneer\0p3dx\0SN\0"), 240),
        (ENABLE1.to_vec(), Some(LinkEvent::Opened))
    );

    // Without a reply, it opens anyway after the timeout.
    let mut h = Harness::new(config);
    h.start(0);
    h.packet(echo(0), 10);
    h.packet(echo(1), 20);
    h.packet(Packet::new(2, SYNC2_REPLY), 30);
    h.packet(sip(), 130);
    assert_eq!(h.poll(1129), (vec![], None));
    assert_eq!(h.poll(1130), (ENABLE1.to_vec(), Some(LinkEvent::Opened)));
}

#[test]
fn small_output_buffer_is_an_error() {
    let mut link = Link::new(LinkConfig::default());
    let mut buf = [0; 4];
    assert_eq!(
        link.start(0, &mut buf),
        Err(LinkError::Encode(EncodeError::BufferTooSmall { needed: 6 }))
    );
}
