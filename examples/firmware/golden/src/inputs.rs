//! The golden input list, shared by the firmware (which evaluates it) and the
//! host tests (which check the firmware's answers): every pair of a grid of
//! corners, breakpoints ±1 and clamped values, then seeded random pairs over
//! a little more than the declared ranges.
//!
//! `no_std`, no allocation: [`Golden`] is an iterator.

/// Values of `e` (mm): the carrier's ends, the declared range ±1, the
/// breakpoints −150, 0, 150 ±1, and points between.
pub const E_AXIS: [i16; 17] = [
    i16::MIN,
    -1001,
    -1000,
    -151,
    -150,
    -149,
    -75,
    -1,
    0,
    1,
    75,
    149,
    150,
    151,
    1000,
    1001,
    i16::MAX,
];

/// Values of `de` (mm/s), chosen the same way around −100, 0, 100 and ±500.
pub const DE_AXIS: [i16; 17] = [
    i16::MIN,
    -501,
    -500,
    -101,
    -100,
    -99,
    -50,
    -1,
    0,
    1,
    50,
    99,
    100,
    101,
    500,
    501,
    i16::MAX,
];

/// Random pairs after the grid.
pub const RANDOM: usize = 240;

/// Seed of the xorshift32 generator of the random pairs.
pub const SEED: u32 = 0x2545_F491;

/// Number of pairs [`Golden`] yields.
pub const COUNT: usize = E_AXIS.len() * DE_AXIS.len() + RANDOM;

/// The input list: the grid `E_AXIS × DE_AXIS` (e outer), then [`RANDOM`]
/// pairs with e in −1200..=1199 and de in −600..=599.
#[derive(Debug, Clone)]
pub struct Golden {
    k: usize,
    state: u32,
}

impl Golden {
    /// The list from its start.
    pub const fn new() -> Self {
        Self { k: 0, state: SEED }
    }

    fn next_u32(&mut self) -> u32 {
        let mut x = self.state;
        x ^= x << 13;
        x ^= x >> 17;
        x ^= x << 5;
        self.state = x;
        x
    }
}

impl Default for Golden {
    fn default() -> Self {
        Self::new()
    }
}

impl Iterator for Golden {
    type Item = (i16, i16);

    fn next(&mut self) -> Option<(i16, i16)> {
        let grid = E_AXIS.len() * DE_AXIS.len();
        let k = self.k;
        if k >= COUNT {
            return None;
        }
        self.k += 1;
        if k < grid {
            return Some((E_AXIS[k / DE_AXIS.len()], DE_AXIS[k % DE_AXIS.len()]));
        }
        let r = self.next_u32();
        let e = (r % 2400) as i16 - 1200;
        let de = ((r >> 16) % 1200) as i16 - 600;
        Some((e, de))
    }
}
