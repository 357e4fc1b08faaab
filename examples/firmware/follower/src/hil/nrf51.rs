//! The Nordic nRF51822 (Cortex-M0) of the BBC micro:bit as qemu's
//! `microbit` models it: UART0 at 0x40002000 (IRQ 2) on the micro:bit's
//! pins P0.24 (TX) and P0.25 (RX), and the 16 MHz core clock that SysTick
//! counts in qemu. (A real nRF51 has no SysTick; there the 1 ms tick would
//! come from an RTC or TIMER instead.)

use super::mmio::{self, Block};

/// The chip's name, for the summary line.
pub const NAME: &str = "nRF51822";

/// The core clock SysTick counts, Hz.
pub const CORE_HZ: u32 = 16_000_000;

/// UART0's interrupt number.
pub const UART_IRQ: u16 = 2;

// SAFETY: in the nRF51822's memory map, 0x4000_2000..0x4000_3000 is UART0's
// register block (peripheral ID 2).
const UART0: Block = unsafe { Block::at(0x4000_2000, 0x1000) };

const TASKS_STARTRX: usize = 0x000;
const TASKS_STARTTX: usize = 0x008;
const EVENTS_RXDRDY: usize = 0x108;
const EVENTS_TXDRDY: usize = 0x11C;
const INTENSET: usize = 0x304;
const ENABLE: usize = 0x500;
const PSELTXD: usize = 0x50C;
const PSELRXD: usize = 0x514;
const RXD: usize = 0x518;
const TXD: usize = 0x51C;
const BAUDRATE: usize = 0x524;

/// 9600 baud 8N1 on the micro:bit's pins, receiver and transmitter
/// started, the RXDRDY interrupt enabled.
pub fn init_uart() {
    UART0.write(PSELTXD, 24);
    UART0.write(PSELRXD, 25);
    UART0.write(BAUDRATE, 0x0027_5000); // 9600
    UART0.write(ENABLE, 4);
    UART0.write(EVENTS_RXDRDY, 0);
    UART0.write(EVENTS_TXDRDY, 0);
    UART0.write(INTENSET, 1 << 2); // RXDRDY
    UART0.write(TASKS_STARTRX, 1);
    UART0.write(TASKS_STARTTX, 1);
    mmio::enable_irq(UART_IRQ);
}

/// The receive interrupt: every byte received goes to `push`. RXDRDY is
/// cleared before RXD is read, so a byte behind it raises it again.
pub fn on_uart_irq(mut push: impl FnMut(u8)) {
    while UART0.read(EVENTS_RXDRDY) != 0 {
        UART0.write(EVENTS_RXDRDY, 0);
        push(UART0.read(RXD) as u8);
    }
}

/// Sends `bytes`, one at a time, waiting for TXDRDY after each.
pub fn write(bytes: &[u8]) {
    for &b in bytes {
        UART0.write(EVENTS_TXDRDY, 0);
        UART0.write(TXD, u32::from(b));
        while UART0.read(EVENTS_TXDRDY) == 0 {}
    }
}

/// Every byte has left once [`write`] returns.
pub fn flush() {}
