//! A single-producer, single-consumer byte queue between a receive
//! interrupt (producer) and the main loop (consumer), one per USART.
//! Indices are bytes, so each is read and written in one instruction; each
//! side writes only its own index.

use core::cell::UnsafeCell;
use core::ptr::{read_volatile, write_volatile};

/// Bytes of the queue (a power of two, at most 256).
pub const LEN: usize = 128;

/// The queue.
pub struct Ring {
    buf: UnsafeCell<[u8; LEN]>,
    head: UnsafeCell<u8>,
    tail: UnsafeCell<u8>,
}

// SAFETY: one producer (the interrupt) writes `buf[head]` and `head`; one
// consumer (the main loop) reads `buf[tail]` and writes `tail`. Each index
// is one byte, so its loads and stores are atomic on the AVR, and a slot is
// published (head advanced) only after it is written.
unsafe impl Sync for Ring {}

impl Ring {
    /// An empty queue.
    pub const fn new() -> Self {
        Self {
            buf: UnsafeCell::new([0; LEN]),
            head: UnsafeCell::new(0),
            tail: UnsafeCell::new(0),
        }
    }

    /// Producer side: appends `b`, or drops it when full (a byte dropped
    /// from a P2OS packet or an operator frame breaks its checksum, which
    /// the decoders count).
    #[inline(always)]
    pub fn push(&self, b: u8) {
        // SAFETY: called from the receive interrupt only (one producer);
        // see the `Sync` impl.
        unsafe {
            let head = read_volatile(self.head.get());
            let tail = read_volatile(self.tail.get());
            let next = head.wrapping_add(1) & (LEN as u8 - 1);
            if next == tail {
                return;
            }
            write_volatile((self.buf.get() as *mut u8).add(head as usize), b);
            write_volatile(self.head.get(), next);
        }
    }

    /// Consumer side: the oldest byte, if any.
    #[inline(always)]
    pub fn pop(&self) -> Option<u8> {
        // SAFETY: called from the main loop only (one consumer); see the
        // `Sync` impl.
        unsafe {
            let head = read_volatile(self.head.get());
            let tail = read_volatile(self.tail.get());
            if head == tail {
                return None;
            }
            let b = read_volatile((self.buf.get() as *const u8).add(tail as usize));
            write_volatile(self.tail.get(), tail.wrapping_add(1) & (LEN as u8 - 1));
            Some(b)
        }
    }
}
