//! The paper's path follower on an 8-bit AVR with two USARTs: an
//! ATmega1284P at 16 MHz (with the `atmega2560` feature and
//! `-C target-cpu=atmega2560`, the ATmega2560's interrupt vectors; README.md
//! says why that build computes wrong path errors).
//!
//! USART0 is the robot's serial port: its receive interrupt queues bytes
//! (`ring`), the main loop feeds them one at a time to the runtime's sans-IO
//! P2OS [`Link`] (SYNC0–2, OPEN, ENABLE, PULSE, watchdog) and to its one
//! control loop [`ControlLoop`] (SIP → odometry → path error e, e′ →
//! fuzzy controller → VEL2), and sends what they write. Timer0 ticks a
//! millisecond clock for the decoder's inter-byte timeout and the link's
//! timeouts.
//!
//! USART1 is the operator's radio link: its receive interrupt queues bytes
//! in a second ring; the main loop feeds them to the runtime's operator
//! [`Station`] (framed, CRC-16, SipHash-2-4 MAC under the key built in by
//! `build.rs` from `FUZZY_OPERATOR_KEY`) and applies its decisions before
//! the next step: the hold (STOP: the next SIP's step commands
//! VEL2(0, 0)), the speed scale, a new path. The station starts stopped:
//! the robot moves only after an authenticated START. Its ACK, NACK and
//! TELEMETRY frames (every 250 ms) leave a byte at a time as USART1's data
//! register frees, so a frame never holds up a step.
//!
//! Markers written to GPIOR1, which a simulator stamps with the cycle count
//! (`tests/avr/hil_harness.c`): 1 as each byte is fed, 2 and 3 around the
//! controller, 4 when the step's VEL2 is encoded, 5 when the link's VEL2 is
//! ready to send; with the `split` feature 6–8 around the SIP decode and
//! the path error, run once more on copies; 0 closes the step.
#![no_std]
#![no_main]
#![feature(abi_avr_interrupt, asm_experimental_arch)]

mod hw;
mod ring;

use core::cell::UnsafeCell;
use core::ptr::{read_volatile, write_volatile};
use core::sync::atomic::{Ordering, compiler_fence};

use fuzzy_runtime::Controller;
use fuzzy_runtime::control::{ControlLoop, Event, PathFollower, StepClock};
use fuzzy_runtime::operator::{FixedPath, Key, REPORT_BUFFER, Station, Telemetry};
use fuzzy_runtime::p2os::link::MIN_OUT_LEN;
use fuzzy_runtime::p2os::{Link, LinkConfig, Packet, Sip};
use fuzzy_runtime::path::PathTracker;

use hw::{USART0, USART1, mark};
use ring::Ring;

// The tuned follower: e, e′ and the path's curvature (three inputs, the
// inline strategy; no table, so nothing of it in RAM).
fuzzy_macros::fuzzy!(
    file = "../../p3dx-tuned.fz",
    strategy = inline,
    module = p3dx
);

// The path (a circle of radius 1500 mm centred at (0, 2000) mm in the
// odometry frame: the robot starts 500 mm outside it, heading along it
// counter-clockwise), the robot profile (a stock P3-DX) and the SIP period:
// the same as the Cortex-M follower's.
#[path = "../../../firmware/follower/src/params.rs"]
mod params;

use params::{PATH, PROFILE, SIP_PERIOD_MS};

// `KEY_BYTES`, written by build.rs.
include!(concat!(env!("OUT_DIR"), "/key.rs"));

/// The operator link's key.
const KEY: Key = Key::new(KEY_BYTES);

/// Bytes from USART0 (the robot), queued by its receive interrupt.
static RX: Ring = Ring::new();

/// Bytes from USART1 (the operator's radio), queued by its receive interrupt.
static RADIO: Ring = Ring::new();

/// Milliseconds since the clock started, advanced by Timer0.
struct Millis(UnsafeCell<u32>);

// SAFETY: written only by the Timer0 interrupt; the main loop reads it with
// interrupts disabled (`now_ms`), so no read sees a half-written value.
unsafe impl Sync for Millis {}

static MILLIS: Millis = Millis(UnsafeCell::new(0));

/// USART0 receive complete (vector 20 on the ATmega1284P, 25 on the
/// ATmega2560).
#[cfg_attr(not(feature = "atmega2560"), unsafe(export_name = "__vector_20"))]
#[cfg_attr(feature = "atmega2560", unsafe(export_name = "__vector_25"))]
extern "avr-interrupt" fn usart0_rx() {
    RX.push(USART0.data());
}

/// USART1 receive complete (vector 28 on the ATmega1284P, 36 on the
/// ATmega2560).
#[cfg_attr(not(feature = "atmega2560"), unsafe(export_name = "__vector_28"))]
#[cfg_attr(feature = "atmega2560", unsafe(export_name = "__vector_36"))]
extern "avr-interrupt" fn usart1_rx() {
    RADIO.push(USART1.data());
}

/// Timer0 compare match A (vector 16 on the ATmega1284P, 21 on the
/// ATmega2560): one millisecond.
#[cfg_attr(not(feature = "atmega2560"), unsafe(export_name = "__vector_16"))]
#[cfg_attr(feature = "atmega2560", unsafe(export_name = "__vector_21"))]
extern "avr-interrupt" fn timer0_compa() {
    // SAFETY: the interrupt is the only writer (see `Millis`); interrupts
    // are off inside it.
    unsafe {
        let t = read_volatile(MILLIS.0.get());
        write_volatile(MILLIS.0.get(), t.wrapping_add(1));
    }
}

/// The millisecond clock.
fn now_ms() -> u32 {
    // SAFETY: read with interrupts off, so the four bytes are one value.
    hw::without_interrupts(|| unsafe { read_volatile(MILLIS.0.get()) })
}

/// The controller with markers 2 and 3 around its evaluation.
struct Marked<C>(C);

impl<C: Controller<N, 2>, const N: usize> Controller<N, 2> for Marked<C> {
    fn eval(&mut self, inputs: [i32; N]) -> [i32; 2] {
        // Volatile stores alone do not order other code: the inputs are
        // computed before marker 2 (the first black box), the evaluation
        // starts after it (the second) and ends before marker 3 (the third).
        use core::hint::black_box;
        let inputs = black_box(inputs);
        mark(2);
        let inputs = black_box(inputs);
        let out = black_box(self.0.eval(inputs));
        mark(3);
        out
    }
}

#[unsafe(no_mangle)]
extern "C" fn main() -> ! {
    hw::init_millis_timer();
    USART0.init(true);
    USART1.init(true);
    hw::enable_interrupts();

    let mut station = Station::new(KEY);
    let follower = PathFollower::with_signals(Marked(p3dx::Fixed), p3dx::SIGNALS, PATH, PROFILE);
    let mut control = ControlLoop::new(follower, StepClock::Period(SIP_PERIOD_MS));
    // The path the operator uploaded, borrowed by the loop once it has one.
    let mut uploaded: FixedPath;
    let mut link = Link::new(LinkConfig::default());
    let mut out = [0u8; MIN_OUT_LEN];
    // The station's frame on its way out of USART1, and the last step's
    // telemetry.
    let mut radio_out = [0u8; REPORT_BUFFER];
    let (mut radio_at, mut radio_len) = (0usize, 0usize);
    let mut telemetry = Telemetry::default();

    let now = now_ms();
    if let Ok(o) = link.start(now, &mut out) {
        USART0.write_all(&out[..o.len]);
    }
    loop {
        let now = now_ms();
        if let Ok(o) = link.poll(now, &mut out) {
            USART0.write_all(&out[..o.len]);
        }
        // The operator first: a STOP that has arrived holds the next step.
        let mut heard = false;
        while let Some(b) = RADIO.pop() {
            station.feed(&[b], now);
            heard = true;
        }
        if !heard {
            let _ = station.poll(now);
        }
        if let Some(p) = station.take_path() {
            let detached = control.with_path(PATH); // lets go of `uploaded`
            uploaded = p;
            control = detached.with_path(uploaded.as_slice());
        }
        station.apply(&mut control);
        while let Some(b) = RX.pop() {
            let mut stepped = None;
            mark(1);
            let _ = control.feed(&[b], now, |event| {
                if let Ok(o) = link.on_packet(event.packet(), now, &mut out) {
                    USART0.write_all(&out[..o.len]);
                }
                if let Event::Step { packet, step, .. } = event {
                    mark(4);
                    let sent = link.command(&step.command(), now, &mut out);
                    mark(5);
                    if let Ok(n) = sent {
                        USART0.write_all(&out[..n]);
                    }
                    if cfg!(feature = "split") {
                        split(packet, step.pose.point());
                    }
                    mark(0);
                    stepped = Some(Telemetry::from_step(step, now));
                }
                Ok::<(), ()>(())
            });
            if let Some(t) = stepped {
                telemetry = t;
                // SIPs lost: those the decoder dropped for a bad checksum.
                let lost = control.counters().decoder.bad_checksum;
                telemetry.sips_lost = lost.min(u32::from(u16::MAX)) as u16;
            }
        }
        // The station's next frame (ACK and NACK first, telemetry when
        // due), a byte whenever USART1 can take one.
        if radio_at == radio_len
            && let Ok(Some(n)) = station.transmit(now, &telemetry, &mut radio_out)
        {
            (radio_at, radio_len) = (0, n);
        }
        if radio_at < radio_len && USART1.try_write(radio_out[radio_at]) {
            radio_at += 1;
        }
    }
}

/// Times, between markers 6, 7 and 8, the SIP's decode and the path error
/// at the step's point on a fresh tracker of [`PATH`]: the two parts of
/// the time from the SIP's last byte to the controller that can be run
/// alone.
#[inline(never)]
fn split(packet: &Packet<'_>, p: (f32, f32)) {
    use core::hint::black_box;
    mark(6);
    compiler_fence(Ordering::SeqCst);
    let sip = black_box(Sip::decode(black_box(*packet)).is_ok());
    compiler_fence(Ordering::SeqCst);
    mark(7);
    compiler_fence(Ordering::SeqCst);
    let mut t = PathTracker::new(black_box(PATH));
    let e = black_box(t.error(black_box(p)).e_mm);
    compiler_fence(Ordering::SeqCst);
    mark(8);
    black_box((sip, e));
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    hw::write(hw::GPIOR2, hw::PANIC_CODE);
    loop {
        core::hint::spin_loop();
    }
}
