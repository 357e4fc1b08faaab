//! A single-producer, single-consumer byte ring for an interrupt handler
//! and the main loop, built from atomic loads and stores only (the
//! Cortex-M0 has no compare-and-swap), so it needs no `unsafe` and no
//! critical section.
//!
//! The receive interrupt is the only producer ([`Ring::push`]), the main
//! loop the only consumer ([`Ring::pop`]). One slot is kept free to tell a
//! full ring from an empty one: a ring of `N` bytes holds `N - 1`.

use core::sync::atomic::{AtomicU8, AtomicU32, AtomicUsize, Ordering};

/// A ring of `N - 1` bytes.
#[derive(Debug)]
pub struct Ring<const N: usize> {
    buf: [AtomicU8; N],
    /// Next slot the producer writes.
    head: AtomicUsize,
    /// Next slot the consumer reads.
    tail: AtomicUsize,
    /// Bytes the producer dropped because the ring was full.
    overruns: AtomicU32,
}

impl<const N: usize> Default for Ring<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Ring<N> {
    /// An empty ring, for a `static`.
    pub const fn new() -> Self {
        Self {
            buf: [const { AtomicU8::new(0) }; N],
            head: AtomicUsize::new(0),
            tail: AtomicUsize::new(0),
            overruns: AtomicU32::new(0),
        }
    }

    /// Producer side: appends `byte`, or counts an overrun and drops it when
    /// the ring is full. Only one context may push.
    pub fn push(&self, byte: u8) -> bool {
        let head = self.head.load(Ordering::Relaxed);
        let next = (head + 1) % N;
        if next == self.tail.load(Ordering::Acquire) {
            // A load and a store, not fetch_add: one producer, and the
            // Cortex-M0 has no atomic read-modify-write.
            let n = self.overruns.load(Ordering::Relaxed);
            self.overruns.store(n.wrapping_add(1), Ordering::Relaxed);
            return false;
        }
        self.buf[head].store(byte, Ordering::Relaxed);
        self.head.store(next, Ordering::Release);
        true
    }

    /// Consumer side: the oldest byte, if any. Only one context may pop.
    pub fn pop(&self) -> Option<u8> {
        let tail = self.tail.load(Ordering::Relaxed);
        if tail == self.head.load(Ordering::Acquire) {
            return None;
        }
        let byte = self.buf[tail].load(Ordering::Relaxed);
        self.tail.store((tail + 1) % N, Ordering::Release);
        Some(byte)
    }

    /// Consumer side: moves what is there, up to `out.len()` bytes, into
    /// `out`; the number moved.
    pub fn drain(&self, out: &mut [u8]) -> usize {
        let mut n = 0;
        while n < out.len() {
            let Some(b) = self.pop() else { break };
            out[n] = b;
            n += 1;
        }
        n
    }

    /// Whether the ring is empty (as the consumer sees it).
    pub fn is_empty(&self) -> bool {
        self.tail.load(Ordering::Relaxed) == self.head.load(Ordering::Acquire)
    }

    /// Bytes dropped so far because the ring was full.
    pub fn overruns(&self) -> u32 {
        self.overruns.load(Ordering::Relaxed)
    }
}
