//! T-norms, S-norms and hedges, as fuzzylite 6 computes them, and
//! fuzzylite's tolerant comparisons.

use crate::engine::{Hedge, SNorm, TNorm};

/// fuzzylite's comparison tolerance (`fuzzylite::macheps`).
pub const MACHEPS: f64 = 1e-6;

/// fuzzylite's `Op::isEq`: equal, within [`MACHEPS`], or both NaN.
pub(crate) fn is_eq(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() < MACHEPS || (a.is_nan() && b.is_nan())
}

/// fuzzylite's `Op::isLt`.
pub(crate) fn is_lt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a < b
}

/// fuzzylite's `Op::isLE`.
pub(crate) fn is_le(a: f64, b: f64) -> bool {
    is_eq(a, b) || a < b
}

/// fuzzylite's `Op::isGt`.
pub(crate) fn is_gt(a: f64, b: f64) -> bool {
    !is_eq(a, b) && a > b
}

/// fuzzylite's `Op::isGE`.
pub(crate) fn is_ge(a: f64, b: f64) -> bool {
    is_eq(a, b) || a > b
}

/// fuzzylite's `Op::min`: a NaN operand yields the other.
pub(crate) fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() || a < b {
        a
    } else {
        b
    }
}

/// fuzzylite's `Op::max`: a NaN operand yields the other.
pub(crate) fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() || a > b {
        a
    } else {
        b
    }
}

/// fuzzylite's `Op::scale`: `x` from `[from_min, from_max]` to
/// `[to_min, to_max]`.
pub(crate) fn scale(x: f64, from_min: f64, from_max: f64, to_min: f64, to_max: f64) -> f64 {
    (to_max - to_min) / (from_max - from_min) * (x - from_min) + to_min
}

/// fuzzylite's `Op::bound`, with its tolerant comparisons.
pub(crate) fn bound(x: f64, lo: f64, hi: f64) -> f64 {
    if is_gt(x, hi) {
        hi
    } else if is_lt(x, lo) {
        lo
    } else {
        x
    }
}

impl TNorm {
    /// The T-norm of `a` and `b`, as fuzzylite 6's `compute(a, b)`.
    pub fn compute(self, a: f64, b: f64) -> f64 {
        match self {
            TNorm::Minimum => min(a, b),
            TNorm::AlgebraicProduct => a * b,
            TNorm::BoundedDifference => max(0.0, a + b - 1.0),
            TNorm::DrasticProduct => {
                if is_eq(max(a, b), 1.0) {
                    min(a, b)
                } else {
                    0.0
                }
            }
            TNorm::EinsteinProduct => (a * b) / (2.0 - (a + b - a * b)),
            TNorm::HamacherProduct => {
                if a + b == 0.0 {
                    0.0
                } else {
                    (a * b) / (a + b - a * b)
                }
            }
            TNorm::NilpotentMinimum => {
                if is_gt(a + b, 1.0) {
                    min(a, b)
                } else {
                    0.0
                }
            }
        }
    }
}

impl SNorm {
    /// The S-norm of `a` and `b`, as fuzzylite 6's `compute(a, b)`.
    pub fn compute(self, a: f64, b: f64) -> f64 {
        match self {
            SNorm::Maximum => max(a, b),
            SNorm::AlgebraicSum => a + b - (a * b),
            SNorm::BoundedSum => min(1.0, a + b),
            SNorm::DrasticSum => {
                if is_eq(min(a, b), 0.0) {
                    max(a, b)
                } else {
                    1.0
                }
            }
            SNorm::EinsteinSum => (a + b) / (1.0 + a * b),
            SNorm::HamacherSum => {
                if a * b == 1.0 {
                    1.0
                } else {
                    (a + b - 2.0 * a * b) / (1.0 - a * b)
                }
            }
            SNorm::NilpotentMaximum => {
                if is_lt(a + b, 1.0) {
                    max(a, b)
                } else {
                    1.0
                }
            }
            SNorm::NormalizedSum => (a + b) / max(1.0, a + b),
            SNorm::UnboundedSum => a + b,
        }
    }
}

impl Hedge {
    /// The hedge of degree `x`, as fuzzylite 6's `hedge(x)` (`any` is 1).
    pub fn apply(self, x: f64) -> f64 {
        match self {
            Hedge::Not => 1.0 - x,
            Hedge::Very => x * x,
            Hedge::Somewhat => x.sqrt(),
            Hedge::Seldom => {
                if is_le(x, 0.5) {
                    (0.5 * x).sqrt()
                } else {
                    1.0 - (0.5 * (1.0 - x)).sqrt()
                }
            }
            Hedge::Extremely => {
                if is_le(x, 0.5) {
                    2.0 * x * x
                } else {
                    1.0 - 2.0 * (1.0 - x) * (1.0 - x)
                }
            }
            Hedge::Any => 1.0,
        }
    }

    /// `hedges` (as written, left to right) applied right to left to `x`.
    pub fn apply_all(hedges: &[Hedge], x: f64) -> f64 {
        hedges.iter().rev().fold(x, |d, h| h.apply(d))
    }
}
