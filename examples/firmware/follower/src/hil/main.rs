//! The paper's embedded controller in a closed loop with a robot over a
//! real UART, on an emulated LM3S6965 (Cortex-M3, `thumbv7m-none-eabi`)
//! or the micro:bit's nRF51822 (Cortex-M0, `thumbv6m-none-eabi`); the
//! target picks the chip.
//!
//! Two interrupt tasks, as in the paper: the UART's receive interrupt puts
//! every byte into a ring ([`fuzzy_follower::ring`]), and SysTick counts
//! milliseconds. The main loop drains the ring into the session
//! ([`fuzzy_follower::session::Session`]: the runtime's P2OS link, then one
//! control step and one VEL2 per SIP), lets the link's time pass (PULSE,
//! watchdog) and sleeps until the next interrupt.
//!
//! At boot it reads its run from `hil.cfg` in the emulator's working
//! directory over semihosting ([`fuzzy_follower::config`]: the path in the
//! odometry frame, how many SIPs to answer); after the last, it sends
//! ENABLE 0 and CLOSE, prints a summary line over semihosting and exits
//! with code 0 (1 if the configuration is bad, the robot never opened or
//! stopped sending SIPs for 5 s).
//! `fuzzyc hil` writes the file, serves the robot and runs the emulator.
//!
//! On the LM3S6965, with `operator on` in `hil.cfg`, UART1 is the
//! operator's radio: its receive interrupt fills a second ring, whose bytes
//! go to the runtime's [`Station`] on the SysTick clock before each pass
//! over the robot's bytes; the station holds the robot (VEL2(0, 0) from the
//! next SIP's step), scales its speed and hands over a new path, and its
//! ACK, NACK and TELEMETRY frames go out on UART1 after each step. The key
//! is built in (`build.rs`, `FUZZY_OPERATOR_KEY`). The micro:bit's nRF51
//! has a single UART, so it runs without an operator.
#![no_std]
#![no_main]

use core::convert::Infallible;
use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hprintln, nr};
use fuzzy_follower::Firmware;
use fuzzy_follower::config;
use fuzzy_follower::ring::Ring;
use fuzzy_follower::session::Session;
use fuzzy_runtime::operator::{self, Key, REPORT_BUFFER, Station, Telemetry};
use fuzzy_runtime::p2os::{LinkConfig, LinkEvent, LinkState};
use fuzzy_runtime::path::Point;
use panic_semihosting as _;

#[path = "../host_file.rs"]
mod host_file;
mod mmio;

#[cfg(chip = "lm3s6965")]
#[path = "lm3s6965.rs"]
mod chip;
#[cfg(chip = "nrf51822")]
#[path = "nrf51.rs"]
mod chip;
#[cfg(not(any(chip = "lm3s6965", chip = "nrf51822")))]
compile_error!(
    "no chip: memory/build.rs names it from the target (thumbv7m-none-eabi: LM3S6965, \
     thumbv6m-none-eabi: micro:bit); with one of those, a stale build script output is \
     left: `cargo clean -p fuzzy-follower`"
);

// The tuned follower: e, e′ and the path's curvature (three inputs, so
// the inline strategy).
fuzzy_macros::fuzzy!(
    file = "../../p3dx-tuned.fz",
    strategy = inline,
    module = p3dx
);

/// The configuration file, in the emulator's working directory.
const CONFIG_FILE: &str = "hil.cfg\0";

/// The most points a polyline may have.
const MAX_POINTS: usize = 64;

/// No SIP for this long once open ends the run, ms.
const LOST_MS: u32 = 5000;

/// Bytes from the UART interrupt to the main loop: ten SIPs' worth.
static RX: Ring<1024> = Ring::new();

/// Bytes from the operator's UART interrupt to the main loop: two of the
/// longest frames.
static OP_RX: Ring<320> = Ring::new();

mod key {
    include!(concat!(env!("OUT_DIR"), "/operator_key.rs"));
}

/// The operator link's key, set at build time.
const KEY: Key = Key::new(key::OPERATOR_KEY);

/// What the operator link did, for the summary line.
#[derive(Default)]
struct OperatorStats {
    /// Telemetry frames sent.
    telemetry: u32,
    /// ACK and NACK frames sent.
    replies: u32,
    /// When the pending STOP reached the station, ms.
    stop_at: Option<u32>,
    /// The longest from a STOP reaching the station to a VEL2(0, 0), ms.
    stop_latency_ms: u32,
    /// Steps that commanded motion while the station held the robot.
    moved_while_stopped: u32,
}

/// Milliseconds since SysTick started; written only by its handler.
static MILLIS: AtomicU32 = AtomicU32::new(0);

fn now_ms() -> u32 {
    MILLIS.load(Ordering::Relaxed)
}

#[exception]
fn SysTick() {
    // A load and a store: this handler is the only writer, and the
    // Cortex-M0 has no atomic read-modify-write.
    MILLIS.store(now_ms().wrapping_add(1), Ordering::Relaxed);
}

// Every device interrupt lands here (no device crate fills the vector
// table); only the UART's is enabled.
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    // SAFETY (of defining this handler, which also catches NMI): it shares
    // no data guarded by a critical section; it touches only the UART's
    // registers and the ring, whose producer side it alone uses.
    if irqn == chip::UART_IRQ as i16 {
        chip::on_uart_irq(|b| {
            RX.push(b);
        });
    } else if !operator_irq(irqn) {
        panic!("unexpected exception {irqn}");
    }
}

/// The operator UART's interrupt, if `irqn` is it.
#[cfg(chip = "lm3s6965")]
fn operator_irq(irqn: i16) -> bool {
    if irqn != chip::operator::IRQ as i16 {
        return false;
    }
    chip::operator::on_irq(|b| {
        OP_RX.push(b);
    });
    true
}

/// The nRF51 has no second UART.
#[cfg(not(chip = "lm3s6965"))]
fn operator_irq(_irqn: i16) -> bool {
    false
}

/// Starts the operator's UART; `false` if the chip has none.
fn init_operator() -> bool {
    #[cfg(chip = "lm3s6965")]
    {
        chip::operator::init();
        true
    }
    #[cfg(not(chip = "lm3s6965"))]
    false
}

/// Sends a frame to the operator.
fn write_operator(_bytes: &[u8]) {
    #[cfg(chip = "lm3s6965")]
    chip::operator::write(_bytes);
}

/// The UART's transmit side, for the session.
struct Uart;

impl embedded_io::ErrorType for Uart {
    type Error = Infallible;
}

impl embedded_io::Write for Uart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        chip::write(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> Result<(), Infallible> {
        chip::flush();
        Ok(())
    }
}

/// Reads the configuration file into `buf`: the bytes read.
fn read_config(buf: &mut [u8]) -> Result<usize, host_file::HostIoError> {
    use embedded_io::Read;
    let mut f = host_file::HostFile::open(CONFIG_FILE, nr::open::R_BINARY)?;
    let mut n = 0;
    while n < buf.len() {
        let got = f.read(&mut buf[n..])?;
        if got == 0 {
            break;
        }
        n += got;
    }
    Ok(n)
}

fn fail(why: core::fmt::Arguments<'_>) -> ! {
    hprintln!("hil: {}", why);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[entry]
fn main() -> ! {
    let mut text = [0u8; 2048];
    let n = match read_config(&mut text) {
        Ok(n) => n,
        Err(_) => fail(format_args!(
            "cannot read {} in the emulator's working directory",
            CONFIG_FILE.trim_end_matches('\0')
        )),
    };
    let mut points: [Point; MAX_POINTS] = [(0.0, 0.0); MAX_POINTS];
    let run = match config::parse(&text[..n], &mut points) {
        Ok(run) => run,
        Err(e) => fail(format_args!("{}: {e}", CONFIG_FILE.trim_end_matches('\0'))),
    };
    let Some(mut core) = cortex_m::Peripherals::take() else {
        fail(format_args!("the core peripherals were taken"))
    };
    core.SYST.set_clock_source(SystClkSource::Core);
    core.SYST.set_reload(chip::CORE_HZ / 1000 - 1);
    core.SYST.clear_current();
    core.SYST.enable_interrupt();
    core.SYST.enable_counter();
    chip::init_uart();
    if run.operator && !init_operator() {
        fail(format_args!(
            "{}: `operator on`, but the chip has no second UART",
            chip::NAME
        ));
    }

    let mut uart = Uart;
    let firmware = Firmware::with_signals(p3dx::Fixed, p3dx::SIGNALS, run.path);
    let mut session = Session::new(firmware, LinkConfig::default());
    let Ok(()) = session.start(now_ms(), &mut uart);
    let mut buf = [0u8; 64];
    let mut station = Station::new(KEY);
    let mut op = OperatorStats::default();
    let mut uploaded;
    let mut op_buf = [0u8; 64];
    let mut frame = [0u8; REPORT_BUFFER];
    // When the robot last gave a step: a robot gone for good (its host
    // stopped) ends the run rather than leaving the emulator spinning.
    let (mut steps_seen, mut stepped_ms) = (0, now_ms());
    loop {
        if run.operator {
            let n = OP_RX.drain(&mut op_buf);
            let now = now_ms();
            let mut rest = &op_buf[..n];
            while let Some(ev) = station.decode(&mut rest, now) {
                on_operator_event(&ev, now, &mut op);
            }
            if let Some(ev) = station.poll(now) {
                on_operator_event(&ev, now, &mut op);
            }
            if let Some(p) = station.take_path() {
                let detached = session.with_path(run.path); // lets go of `uploaded`
                uploaded = p;
                session = detached.with_path(uploaded.as_slice());
                hprintln!("hil: operator path at {} ms", now);
            }
            station.apply(session.control_mut());
        }
        let n = RX.drain(&mut buf);
        let now = now_ms();
        let steps_before = session.counters().control.steps;
        let Ok(fed) = session.feed(&buf[..n], now, &mut uart);
        if run.operator {
            if session.counters().control.steps != steps_before
                && let Some(step) = session.last_step()
            {
                let still = step.wheels == [0, 0];
                if station.stopped() && !still {
                    op.moved_while_stopped += 1;
                }
                if let (Some(t), true) = (op.stop_at, still) {
                    op.stop_latency_ms = op.stop_latency_ms.max(now.wrapping_sub(t));
                    op.stop_at = None;
                }
            }
            let base = session
                .last_step()
                .map(|s| Telemetry::from_step(s, now))
                .unwrap_or(Telemetry {
                    time_ms: now,
                    ..Telemetry::default()
                });
            while let Ok(Some(len)) = station.transmit(now, &base, &mut frame) {
                write_operator(&frame[..len]);
                if frame[3] == operator::message::TELEMETRY {
                    op.telemetry += 1;
                } else {
                    op.replies += 1;
                }
            }
        }
        let Ok(polled) = session.poll(now, &mut uart);
        if fed == Some(LinkEvent::Opened) || polled == Some(LinkEvent::Opened) {
            hprintln!("hil: {} open at {} ms", chip::NAME, now);
        }
        if session.link().state() == LinkState::Failed {
            fail(format_args!(
                "{}: the robot did not answer the handshake ({} tries)",
                chip::NAME,
                session.link().tries()
            ));
        }
        let steps = session.counters().control.steps;
        if steps != steps_seen || !session.link().is_open() {
            (steps_seen, stepped_ms) = (steps, now);
        } else if now.wrapping_sub(stepped_ms) > LOST_MS {
            fail(format_args!(
                "{}: no SIP for {} s after {steps} steps: the robot is gone",
                chip::NAME,
                LOST_MS / 1000
            ));
        }
        if run.steps.is_some_and(|want| steps >= want) {
            break;
        }
        if RX.is_empty() && OP_RX.is_empty() {
            // An interrupt between the test and the WFI is at most a
            // SysTick (1 ms) late: WFI wakes on the next one.
            cortex_m::asm::wfi();
        }
    }
    let Ok(()) = session.leave(now_ms(), &mut uart);
    let c = session.counters();
    // One line of `key=value` words, for the host to read.
    hprintln!(
        "hil: {} done: sips={} vel2={} refused={} held={} bad_sips={} bad_checksums={} \
         skipped_bytes={} rx_overruns={} ms={}",
        chip::NAME,
        c.control.steps,
        c.vel2_sent,
        c.vel2_refused,
        c.control.held_sips,
        c.control.bad_sips,
        c.control.decoder.bad_checksum + c.handshake_bad_checksum,
        c.control.decoder.skipped_bytes,
        RX.overruns(),
        now_ms()
    );
    if run.operator {
        let s = station.counters();
        hprintln!(
            "hil: {} operator: good={} stops={} bad_crc={} bad_mac={} replayed={} \
             telemetry={} replies={} stop_latency_ms={} moved_while_stopped={} stopped={} \
             op_overruns={}",
            chip::NAME,
            s.good,
            s.stops,
            s.bad_checksum,
            s.bad_mac,
            s.replayed,
            op.telemetry,
            op.replies,
            op.stop_latency_ms,
            op.moved_while_stopped,
            u8::from(station.stopped()),
            OP_RX.overruns()
        );
    }
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

/// Notes what one operator frame did: a STOP starts the latency clock
/// (unless one is already pending); every frame acted on or refused is
/// one line over semihosting.
fn on_operator_event(ev: &operator::Event, now: u32, op: &mut OperatorStats) {
    if let operator::Event::Stop { .. } = ev
        && op.stop_at.is_none()
    {
        op.stop_at = Some(now);
    }
    hprintln!("hil: operator {:?} at {} ms", ev, now);
}
