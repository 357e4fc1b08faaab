//! The one control loop body, sans-IO: bytes from the robot in, VEL2
//! bytes out.
//!
//! ```text
//! bytes ──► Decoder ──► packet ──► SIP? ──► PathFollower::step_sip ──► VEL2 bytes
//!                          │         (odometry → pose → e, e′ → controller → wheel limits)
//!                          └──► every packet is also handed to the caller (for a P2OS Link)
//! ```
//!
//! The firmware feeds it what its UART interrupt received, `fuzzyc drive`
//! what its socket or serial port read, the tests a recorded stream; each
//! sends the VEL2 bytes it is given. The closed-loop simulator, which has
//! true poses rather than SIPs, enters one stage later with
//! [`ControlLoop::step_pose`]. Nothing here reads a clock or a port: the
//! caller passes the arrival time in milliseconds.

use crate::controller::Controller;
use crate::kinematics::Pose;
use crate::p2os::sip::is_sip;
use crate::p2os::{Decoder, DecoderStats, EncodeError, Packet, Sip};
use crate::path::{PathSpec, Point};

use super::{PathFollower, Step};

/// Bytes of the buffer a VEL2 packet is encoded into (a VEL2 packet is 9).
pub const VEL2_BUFFER: usize = 16;

/// How the loop takes the time between two SIPs for e′ (8).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepClock {
    /// Always this period, ms: for a recorded stream, which has no clock,
    /// or a robot whose SIPs are known to come every period.
    Period(u32),
    /// The difference of the arrival times given to [`ControlLoop::feed`],
    /// kept within 1..=1000 ms; the first step takes `nominal_ms`.
    Arrival {
        /// The period assumed for the first SIP, ms.
        nominal_ms: u32,
    },
}

/// What the loop has done so far. Every counter wraps (no overflow panic
/// in a debug build of long-running firmware).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Bytes fed in.
    pub bytes_in: u32,
    /// Control steps taken (SIPs used).
    pub steps: u32,
    /// SIPs whose payload did not decode.
    pub bad_sips: u32,
    /// SIPs decoded but not used, because they came before
    /// [`ControlLoop::hold_until`]'s time.
    pub held_sips: u32,
    /// VEL2 bytes produced.
    pub bytes_out: u32,
    /// The stream decoder's counters.
    pub decoder: DecoderStats,
}

/// One thing the loop hands its caller.
#[derive(Debug)]
pub enum Event<'e, 'p> {
    /// A packet on which no step was taken: a reply, a held or bad SIP.
    Packet(&'e Packet<'p>),
    /// A SIP and the step taken on it; `vel2` is the packet to send.
    Step {
        /// The packet.
        packet: &'e Packet<'p>,
        /// Its decoded contents.
        sip: &'e Sip<'p>,
        /// What the step computed.
        step: &'e Step,
        /// The VEL2 packet's bytes.
        vel2: &'e [u8],
    },
}

impl<'p> Event<'_, 'p> {
    /// The packet behind the event.
    pub fn packet(&self) -> &Packet<'p> {
        match self {
            Event::Packet(p) | Event::Step { packet: p, .. } => p,
        }
    }
}

/// The control loop: decoder, path follower, counters.
#[derive(Debug, Clone)]
pub struct ControlLoop<'a, C, const N: usize = 2> {
    follower: PathFollower<'a, C, N>,
    decoder: Decoder,
    clock: StepClock,
    last_step_ms: Option<u32>,
    hold_until_ms: Option<u32>,
    counters: Counters,
}

impl<'a, C: Controller<N, 2>, const N: usize> ControlLoop<'a, C, N> {
    /// A loop around `follower`, taking e′'s time step from `clock`.
    pub fn new(follower: PathFollower<'a, C, N>, clock: StepClock) -> Self {
        Self {
            follower,
            decoder: Decoder::new(),
            clock,
            last_step_ms: None,
            hold_until_ms: None,
            counters: Counters::default(),
        }
    }

    /// The follower (path, controller, profile).
    pub fn follower(&self) -> &PathFollower<'a, C, N> {
        &self.follower
    }

    /// The follower, mutably.
    pub fn follower_mut(&mut self) -> &mut PathFollower<'a, C, N> {
        &mut self.follower
    }

    /// The same loop (decoder, counters, clock, follower's controller,
    /// odometry, hold and speed scale) on another path, from its start:
    /// [`PathFollower::with_path`].
    pub fn with_path<'b>(self, path: PathSpec<&'b [Point]>) -> ControlLoop<'b, C, N> {
        ControlLoop {
            follower: self.follower.with_path(path),
            decoder: self.decoder,
            clock: self.clock,
            last_step_ms: self.last_step_ms,
            hold_until_ms: self.hold_until_ms,
            counters: self.counters,
        }
    }

    /// Holds the robot or releases it: [`PathFollower::set_stopped`].
    /// While held every SIP still gives a step, commanding VEL2(0, 0).
    pub fn set_stopped(&mut self, stopped: bool) {
        self.follower.set_stopped(stopped);
    }

    /// The counters.
    pub fn counters(&self) -> Counters {
        Counters {
            decoder: self.decoder.stats(),
            ..self.counters
        }
    }

    /// SIPs arriving before `now_ms` are passed on as packets but not
    /// stepped on (after SETO, say, until the robot has seen it).
    pub fn hold_until(&mut self, now_ms: u32) {
        self.hold_until_ms = Some(now_ms);
    }

    /// Takes bytes that arrived at `now_ms` (the decoder's clock for its
    /// inter-byte timeout, and e′'s with [`StepClock::Arrival`]); hands
    /// `on` every packet among them, with the step taken and its VEL2
    /// bytes for every SIP. Stops at the first error `on` returns.
    pub fn feed<E>(
        &mut self,
        bytes: &[u8],
        now_ms: u32,
        mut on: impl FnMut(Event<'_, '_>) -> Result<(), E>,
    ) -> Result<(), E> {
        self.counters.bytes_in = self.counters.bytes_in.wrapping_add(bytes.len() as u32);
        let mut rest = bytes;
        while let Some(r) = self.decoder.decode(&mut rest, now_ms) {
            let Ok(packet) = r else { continue };
            if !is_sip(packet.kind()) {
                on(Event::Packet(&packet))?;
                continue;
            }
            let Ok(sip) = Sip::decode(packet) else {
                self.counters.bad_sips = self.counters.bad_sips.wrapping_add(1);
                on(Event::Packet(&packet))?;
                continue;
            };
            if self
                .hold_until_ms
                .is_some_and(|t| now_ms.wrapping_sub(t) > u32::MAX / 2)
            {
                self.counters.held_sips = self.counters.held_sips.wrapping_add(1);
                on(Event::Packet(&packet))?;
                continue;
            }
            let dt = match self.clock {
                StepClock::Period(ms) => ms,
                StepClock::Arrival { nominal_ms } => self
                    .last_step_ms
                    .map_or(nominal_ms, |t| now_ms.wrapping_sub(t).clamp(1, 1000)),
            };
            let mut out = [0u8; VEL2_BUFFER];
            // The buffer is larger than any VEL2 packet, so encoding cannot fail.
            let Ok(step) = self.follower.step_sip(&sip, dt, &mut out) else {
                continue;
            };
            self.last_step_ms = Some(now_ms);
            self.counters.steps = self.counters.steps.wrapping_add(1);
            self.counters.bytes_out = self.counters.bytes_out.wrapping_add(step.len as u32);
            on(Event::Step {
                packet: &packet,
                sip: &sip,
                step: &step,
                vel2: &out[..step.len],
            })?;
        }
        Ok(())
    }

    /// One step from a true pose, `dt_ms` after the previous one, for a
    /// caller without SIPs (the closed-loop simulator): the same follower,
    /// counted as a step. The VEL2 packet is written to `out`.
    pub fn step_pose(
        &mut self,
        pose: Pose,
        dt_ms: u32,
        out: &mut [u8],
    ) -> Result<Step, EncodeError> {
        let step = self.follower.step_pose(pose, dt_ms, out)?;
        self.counters.steps = self.counters.steps.wrapping_add(1);
        self.counters.bytes_out = self.counters.bytes_out.wrapping_add(step.len as u32);
        Ok(step)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::p2os::{Command, P3DX};

    /// v_L = 100 + e, v_R = 100 − e: whatever it is given shows in VEL2.
    struct Echo;

    impl Controller<2, 2> for Echo {
        fn eval(&mut self, [e, _]: [i32; 2]) -> [i32; 2] {
            [100 + e, 100 - e]
        }
    }

    fn sip_bytes(x: u16, y: u16) -> ([u8; 64], usize) {
        let sip = Sip {
            x,
            y,
            ..Sip::default()
        };
        let mut buf = [0u8; 64];
        let n = sip.encode(&mut buf).unwrap();
        (buf, n)
    }

    fn follower() -> PathFollower<'static, Echo> {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        PathFollower::new(Echo, circle, P3DX.with_dist_conv(1.0))
    }

    #[test]
    fn each_sip_gives_one_vel2_and_other_packets_pass() {
        let mut lp = ControlLoop::new(follower(), StepClock::Period(100));
        let (a, na) = sip_bytes(1100, 0);
        let mut sync = [0u8; 8];
        let ns = Command::Sync1.encode(&mut sync).unwrap();
        let mut stream = std::vec::Vec::new();
        stream.extend_from_slice(&[0x00, 0x13]); // garbage
        stream.extend_from_slice(&a[..na]);
        stream.extend_from_slice(&sync[..ns]);
        stream.extend_from_slice(&a[..na]);
        let (mut steps, mut others, mut out) = (0, 0, std::vec::Vec::new());
        // Fed one byte at a time, as an interrupt would.
        for b in &stream {
            lp.feed(core::slice::from_ref(b), 0, |ev| {
                match ev {
                    Event::Step { step, vel2, .. } => {
                        steps += 1;
                        // e = 1100 − 1000 = 100 mm: v_L = 200, v_R = 0.
                        assert_eq!(step.inputs[0], 100);
                        assert_eq!(step.wheels, [200, 0]);
                        out.extend_from_slice(vel2);
                    }
                    Event::Packet(_) => others += 1,
                }
                Ok::<(), ()>(())
            })
            .unwrap();
        }
        assert_eq!((steps, others), (2, 1));
        let c = lp.counters();
        assert_eq!(c.steps, 2);
        assert_eq!(c.bytes_in as usize, stream.len());
        assert_eq!(c.bytes_out as usize, out.len());
        assert_eq!(c.decoder.skipped_bytes, 2);
        let mut want = [0u8; 16];
        let n = Command::Vel2(crate::p2os::Vel2::from_mm_s(200, 0, 20))
            .encode(&mut want)
            .unwrap();
        assert_eq!(&out[..n], &want[..n]);
    }

    #[test]
    fn held_sips_are_not_stepped_on_and_errors_stop_the_feed() {
        let mut lp = ControlLoop::new(follower(), StepClock::Arrival { nominal_ms: 100 });
        lp.hold_until(500);
        let (a, na) = sip_bytes(1000, 0);
        let mut steps = 0;
        for t in [100, 200, 499, 500, 600] {
            lp.feed(&a[..na], t, |ev| {
                if matches!(ev, Event::Step { .. }) {
                    steps += 1;
                }
                Ok::<(), ()>(())
            })
            .unwrap();
        }
        assert_eq!((steps, lp.counters().held_sips), (2, 3));
        let r = lp.feed(&a[..na], 700, |_| Err("stop"));
        assert_eq!(r, Err("stop"));
    }
}
