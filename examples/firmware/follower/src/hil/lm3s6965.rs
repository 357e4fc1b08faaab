//! The Texas Instruments LM3S6965 (Cortex-M3) as qemu's `lm3s6965evb`
//! models it: UART0, a PL011 at 0x4000C000 (IRQ 5) on pins PA0/PA1, and a
//! 12.5 MHz system clock out of reset (qemu: the 200 MHz PLL input divided
//! by RCC's reset SYSDIV of 16). UART1, the same block at 0x4000D000 (IRQ 6)
//! on PD2/PD3, is the operator's radio: qemu connects it to its second
//! `-serial`.

use super::mmio::{self, Block};

/// The chip's name, for the summary line.
pub const NAME: &str = "LM3S6965";

/// The core clock SysTick counts, Hz.
pub const CORE_HZ: u32 = 12_500_000;

/// UART0's interrupt number.
pub const UART_IRQ: u16 = 5;

// SAFETY: in the LM3S6965's memory map, 0x4000_C000..0x4000_D000 is UART0's
// register block, 0x4000_4000..0x4000_5000 GPIO port A's (APB aperture),
// 0x400F_E000..0x400F_F000 the system control block's.
const UART0: Block = unsafe { Block::at(0x4000_C000, 0x1000) };
// SAFETY: 0x4000_D000..0x4000_E000 is UART1's register block,
// 0x4000_7000..0x4000_8000 GPIO port D's (APB aperture).
const UART1: Block = unsafe { Block::at(0x4000_D000, 0x1000) };
// SAFETY: see above.
const GPIOD: Block = unsafe { Block::at(0x4000_7000, 0x1000) };
// SAFETY: see above.
const GPIOA: Block = unsafe { Block::at(0x4000_4000, 0x1000) };
// SAFETY: see above.
const SYSCTL: Block = unsafe { Block::at(0x400F_E000, 0x1000) };

const DR: usize = 0x000;
const FR: usize = 0x018;
const IBRD: usize = 0x024;
const FBRD: usize = 0x028;
const LCRH: usize = 0x02C;
const CTL: usize = 0x030;
const IM: usize = 0x038;
const ICR: usize = 0x044;

const FR_RXFE: u32 = 1 << 4;
const FR_TXFF: u32 = 1 << 5;
const FR_BUSY: u32 = 1 << 3;
const INT_RX: u32 = 1 << 4;
const INT_RT: u32 = 1 << 6;

/// Clocks UART0 and port A, puts PA0/PA1 on the UART, 9600 baud 8N1 (the
/// P3-DX's default) without FIFOs, so that every byte interrupts, and
/// enables the receive interrupt.
pub fn init_uart() {
    SYSCTL.write(0x104, SYSCTL.read(0x104) | 1); // RCGC1: UART0
    SYSCTL.write(0x108, SYSCTL.read(0x108) | 1); // RCGC2: GPIOA
    GPIOA.write(0x420, GPIOA.read(0x420) | 0b11); // AFSEL: PA0, PA1
    GPIOA.write(0x51C, GPIOA.read(0x51C) | 0b11); // DEN
    UART0.write(CTL, 0);
    // 12.5 MHz / (16 × 9600) = 81.38: IBRD 81, FBRD 0.38 × 64 = 24.
    UART0.write(IBRD, 81);
    UART0.write(FBRD, 24);
    UART0.write(LCRH, 0b11 << 5); // 8 bits, no parity, one stop bit, FIFOs off
    UART0.write(ICR, 0x7FF);
    UART0.write(IM, INT_RX | INT_RT);
    UART0.write(CTL, 1 | 1 << 8 | 1 << 9); // UARTEN, TXE, RXE
    mmio::enable_irq(UART_IRQ);
}

/// The receive interrupt: every byte received goes to `push`.
pub fn on_uart_irq(push: impl FnMut(u8)) {
    drain(UART0, push);
}

fn drain(uart: Block, mut push: impl FnMut(u8)) {
    while uart.read(FR) & FR_RXFE == 0 {
        push(uart.read(DR) as u8);
    }
    uart.write(ICR, INT_RX | INT_RT);
}

/// Sends `bytes`, waiting for room in the transmitter.
pub fn write(bytes: &[u8]) {
    send(UART0, bytes);
}

fn send(uart: Block, bytes: &[u8]) {
    for &b in bytes {
        while uart.read(FR) & FR_TXFF != 0 {}
        uart.write(DR, u32::from(b));
    }
}

/// The operator's radio: UART1.
pub mod operator {
    use super::*;

    /// UART1's interrupt number.
    pub const IRQ: u16 = 6;

    /// Clocks UART1 and port D, puts PD2/PD3 on the UART, 9600 baud 8N1
    /// without FIFOs, and enables the receive interrupt.
    pub fn init() {
        SYSCTL.write(0x104, SYSCTL.read(0x104) | 1 << 1); // RCGC1: UART1
        SYSCTL.write(0x108, SYSCTL.read(0x108) | 1 << 3); // RCGC2: GPIOD
        GPIOD.write(0x420, GPIOD.read(0x420) | 0b1100); // AFSEL: PD2, PD3
        GPIOD.write(0x51C, GPIOD.read(0x51C) | 0b1100); // DEN
        UART1.write(CTL, 0);
        UART1.write(IBRD, 81);
        UART1.write(FBRD, 24);
        UART1.write(LCRH, 0b11 << 5);
        UART1.write(ICR, 0x7FF);
        UART1.write(IM, INT_RX | INT_RT);
        UART1.write(CTL, 1 | 1 << 8 | 1 << 9);
        mmio::enable_irq(IRQ);
    }

    /// UART1's receive interrupt: every byte received goes to `push`.
    pub fn on_irq(push: impl FnMut(u8)) {
        drain(UART1, push);
    }

    /// Sends `bytes` to the operator, waiting for room in the transmitter.
    pub fn write(bytes: &[u8]) {
        send(UART1, bytes);
    }
}

/// Waits until the last byte has left.
pub fn flush() {
    while UART0.read(FR) & FR_BUSY != 0 {}
}
