//! Memory-mapped registers: the firmware's only raw pointers, behind one
//! `unsafe` constructor per peripheral.

use core::ptr;

/// A peripheral's register block: `len` bytes of 32-bit registers at `base`.
#[derive(Debug, Clone, Copy)]
pub struct Block {
    base: usize,
    len: usize,
}

impl Block {
    /// The block at `base`.
    ///
    /// # Safety
    ///
    /// `base..base + len` must be a block of 32-bit device registers of the
    /// chip the firmware runs on, valid for volatile reads and writes at any
    /// time, whose accesses have no effect on memory Rust knows about.
    pub const unsafe fn at(base: usize, len: usize) -> Self {
        Self { base, len }
    }

    /// Reads the register at `offset` (a multiple of 4 within the block).
    pub fn read(self, offset: usize) -> u32 {
        let addr = self.addr(offset);
        // SAFETY: `addr` is a register of the block `Block::at` vouched for.
        unsafe { ptr::read_volatile(addr as *const u32) }
    }

    /// Writes `value` to the register at `offset`.
    pub fn write(self, offset: usize, value: u32) {
        let addr = self.addr(offset);
        // SAFETY: as in `read`.
        unsafe { ptr::write_volatile(addr as *mut u32, value) }
    }

    fn addr(self, offset: usize) -> usize {
        assert!(
            offset.is_multiple_of(4) && offset + 4 <= self.len,
            "register offset outside the block"
        );
        self.base + offset
    }
}

/// The NVIC's interrupt set-enable registers (ISER0..), on every Cortex-M.
// SAFETY: 0xE000_E100..0xE000_E120 are the NVIC's ISER registers, part of
// the System Control Space of every Cortex-M; writing 1 bits only enables
// interrupts.
const NVIC_ISER: Block = unsafe { Block::at(0xE000_E100, 0x20) };

/// Enables the device interrupt `irq` in the NVIC.
pub fn enable_irq(irq: u16) {
    let irq = usize::from(irq);
    NVIC_ISER.write(irq / 32 * 4, 1 << (irq % 32));
}
