//! The few registers the follower uses, by their data-space addresses
//! (datasheets, "Register Summary": the same on the ATmega1284P and the
//! ATmega2560), and their set-up.

use core::ptr::{read_volatile, write_volatile};

/// The CPU clock, Hz.
pub const F_CPU: u32 = 16_000_000;

/// Both USARTs' baud rate (double speed, UBRR 16: 117 647 baud, +2.1 %).
pub const BAUD: u32 = 115_200;
const UBRR: u16 = (F_CPU / (8 * BAUD) - 1) as u16;

/// GPIOR1: step markers, stamped with the cycle count by the harness.
pub const GPIOR1: usize = 0x4A;
/// GPIOR2: written once, on a panic, with [`PANIC_CODE`].
pub const GPIOR2: usize = 0x4B;
/// The value written to GPIOR2 by the panic handler.
pub const PANIC_CODE: u8 = 0xEE;
/// The status register.
const SREG: usize = 0x5F;

const TCCR0A: usize = 0x44;
const TCCR0B: usize = 0x45;
const OCR0A: usize = 0x47;
const TIMSK0: usize = 0x6E;

/// One USART's registers.
#[derive(Debug, Clone, Copy)]
pub struct Usart {
    ucsra: usize,
    ucsrb: usize,
    ucsrc: usize,
    ubrrl: usize,
    ubrrh: usize,
    udr: usize,
}

/// USART0: the robot.
pub const USART0: Usart = Usart {
    ucsra: 0xC0,
    ucsrb: 0xC1,
    ucsrc: 0xC2,
    ubrrl: 0xC4,
    ubrrh: 0xC5,
    udr: 0xC6,
};

/// USART1: the operator's radio link.
pub const USART1: Usart = Usart {
    ucsra: 0xC8,
    ucsrb: 0xC9,
    ucsrc: 0xCA,
    ubrrl: 0xCC,
    ubrrh: 0xCD,
    udr: 0xCE,
};

const U2X: u8 = 1 << 1;
const UDRE: u8 = 1 << 5;
const RXCIE: u8 = 1 << 7;
const RXEN: u8 = 1 << 4;
const TXEN: u8 = 1 << 3;
const UCSZ_8BIT: u8 = 0b11 << 1;

/// Reads the I/O register at data-space address `addr`.
#[inline(always)]
pub fn read(addr: usize) -> u8 {
    // SAFETY: every address passed is one of this module's I/O registers,
    // which are always mapped and have no side effects on read except
    // UDRn, read only by the receive interrupt.
    unsafe { read_volatile(addr as *const u8) }
}

/// Writes the I/O register at data-space address `addr`.
#[inline(always)]
pub fn write(addr: usize, v: u8) {
    // SAFETY: as in `read`: one of this module's I/O registers.
    unsafe { write_volatile(addr as *mut u8, v) }
}

/// Writes a step marker: the harness stamps it with the cycle count.
#[inline(always)]
pub fn mark(m: u8) {
    write(GPIOR1, m);
}

impl Usart {
    /// 8N1 at [`BAUD`], transmitter on; the receiver and its interrupt
    /// on if `rx_interrupt`.
    pub fn init(&self, rx_interrupt: bool) {
        // U2X before the baud register: the hardware does not mind the
        // order, simavr takes U2X into the byte time when UBRR is written.
        write(self.ucsra, U2X);
        write(self.ubrrh, (UBRR >> 8) as u8);
        write(self.ubrrl, UBRR as u8);
        write(self.ucsrc, UCSZ_8BIT);
        let rx = if rx_interrupt { RXCIE | RXEN } else { 0 };
        write(self.ucsrb, rx | TXEN);
    }

    /// The received byte (from the receive interrupt).
    #[inline(always)]
    pub fn data(&self) -> u8 {
        read(self.udr)
    }

    /// Sends `b` if the data register is free, without waiting; whether
    /// it was sent.
    #[inline(always)]
    pub fn try_write(&self, b: u8) -> bool {
        if read(self.ucsra) & UDRE == 0 {
            return false;
        }
        write(self.udr, b);
        true
    }

    /// Sends `bytes`, waiting for the data register each time.
    pub fn write_all(&self, bytes: &[u8]) {
        for &b in bytes {
            while read(self.ucsra) & UDRE == 0 {}
            write(self.udr, b);
        }
    }
}

/// Timer0 in CTC mode, prescaler 64, compare at 250: an interrupt every
/// millisecond.
pub fn init_millis_timer() {
    write(TCCR0A, 1 << 1); // WGM01: CTC
    write(OCR0A, 249);
    write(TCCR0B, 0b011); // clk/64
    write(TIMSK0, 1 << 1); // OCIE0A
}

/// Enables interrupts.
pub fn enable_interrupts() {
    // SAFETY: called once, after the ring buffer, the clock and the
    // USARTs are set up, so every enabled interrupt finds its state ready.
    unsafe { core::arch::asm!("sei") };
}

/// Runs `f` with interrupts disabled, then restores the interrupt flag.
#[inline(always)]
pub fn without_interrupts<T>(f: impl FnOnce() -> T) -> T {
    let sreg = read(SREG);
    // SAFETY: `cli` only masks interrupts; SREG is restored below.
    unsafe { core::arch::asm!("cli") };
    let r = f();
    write(SREG, sreg);
    r
}
