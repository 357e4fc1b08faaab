//! Membership functions of fuzzylite 6's terms, and the Tsukamoto inverses
//! of its monotonic ones.

use crate::engine::norms::{is_eq, is_ge, is_gt, is_le, is_lt, scale};
use crate::engine::{Term, TermKind};

/// The values a `Linear` or `Function` term reads: the engine's inputs and
/// outputs as they stand.
#[derive(Debug, Clone, Copy)]
pub struct Values<'a> {
    /// Each input's value, in declaration order.
    pub inputs: &'a [f64],
    /// Each output's value, in declaration order.
    pub outputs: &'a [f64],
}

impl Values<'_> {
    /// No variables: `Linear` and `Function` terms read NaN.
    pub const NONE: Values<'static> = Values {
        inputs: &[],
        outputs: &[],
    };
}

fn sigmoid(x: f64, inflection: f64, slope: f64) -> f64 {
    1.0 / (1.0 + (-slope * (x - inflection)).exp())
}

impl Term {
    /// Its membership at `x`, as fuzzylite 6's `membership(x)`: NaN at NaN
    /// (except Constant and Linear), scaled by the height. `Linear` and
    /// `Function` terms read no variables here (see [`Term::membership_in`]).
    pub fn membership(&self, x: f64) -> f64 {
        self.membership_in(x, Values::NONE)
    }

    /// Its membership at `x`, a `Linear` or `Function` term reading
    /// `values` (a variable it names beyond them reads NaN).
    pub fn membership_in(&self, x: f64, values: Values<'_>) -> f64 {
        let h = self.height;
        match &self.kind {
            TermKind::Constant { value } => *value,
            TermKind::Linear { coefficients } => linear(coefficients, values),
            TermKind::Function(f) => super::eval::function_value(f, x, values),
            kind => {
                if x.is_nan() {
                    f64::NAN
                } else {
                    h * shape(kind, x)
                }
            }
        }
    }

    /// The value `z` this term has degree `w` at, for a Tsukamoto weighted
    /// defuzzifier over `[min, max]` (fuzzylite 6's `tsukamoto`): the
    /// inverse of Ramp, Sigmoid, SShape, ZShape and Concave; any other term
    /// gives its membership at `w`.
    pub fn tsukamoto(&self, w: f64, min: f64, max: f64, values: Values<'_>) -> f64 {
        match self.kind {
            TermKind::Ramp { start, end } => scale(w, 0.0, 1.0, start, end),
            TermKind::Sigmoid { inflection, slope } => {
                if is_eq(w, 1.0) {
                    if is_ge(slope, 0.0) { max } else { min }
                } else if is_eq(w, 0.0) {
                    if is_ge(slope, 0.0) { min } else { max }
                } else {
                    inflection + (1.0 / w - 1.0).ln() / -slope
                }
            }
            TermKind::SShape { start, end } => {
                let d = end - start;
                let a = start + (w * d * d / 2.0).sqrt();
                let b = end + (d * d * (w - 1.0) / -2.0).sqrt();
                if (w - self.membership(a)).abs() < (w - self.membership(b)).abs() {
                    a
                } else {
                    b
                }
            }
            TermKind::ZShape { start, end } => {
                let d = end - start;
                let a = start + (d * d * (w - 1.0) / -2.0).sqrt();
                let b = end + (w * d * d / 2.0).sqrt();
                if (w - self.membership(a)).abs() < (w - self.membership(b)).abs() {
                    a
                } else {
                    b
                }
            }
            TermKind::Concave { inflection, end } => {
                (inflection - end) / self.membership(w) + 2.0 * end - inflection
            }
            _ => self.membership_in(w, values),
        }
    }
}

/// `c₀·x₀ + c₁·x₁ + …` over the inputs, plus the last coefficient when
/// there are more coefficients than inputs (fuzzylite 6's Linear).
fn linear(coefficients: &[f64], values: Values<'_>) -> f64 {
    let mut sum: f64 = coefficients
        .iter()
        .zip(values.inputs)
        .map(|(c, x)| c * x)
        .sum();
    if coefficients.len() > values.inputs.len() {
        sum += coefficients.last().copied().unwrap_or(0.0);
    }
    sum
}

/// The membership of a shape at `x` (not NaN), before the height.
fn shape(kind: &TermKind, x: f64) -> f64 {
    match *kind {
        TermKind::Triangle { a, b, c } => {
            if is_lt(x, a) || is_gt(x, c) {
                0.0
            } else if is_eq(x, b) {
                1.0
            } else if is_lt(x, b) {
                if a == f64::NEG_INFINITY {
                    1.0
                } else {
                    (x - a) / (b - a)
                }
            } else if c == f64::INFINITY {
                1.0
            } else {
                (c - x) / (c - b)
            }
        }
        TermKind::Trapezoid { a, b, c, d } => {
            if is_lt(x, a) || is_gt(x, d) {
                0.0
            } else if is_lt(x, b) {
                if a == f64::NEG_INFINITY {
                    1.0
                } else {
                    super::norms::min(1.0, (x - a) / (b - a))
                }
            } else if is_le(x, c) {
                1.0
            } else if is_lt(x, d) {
                if d == f64::INFINITY {
                    1.0
                } else {
                    (d - x) / (d - c)
                }
            } else if d == f64::INFINITY {
                1.0
            } else {
                0.0
            }
        }
        TermKind::Rectangle { start, end } => {
            if is_ge(x, start) && is_le(x, end) {
                1.0
            } else {
                0.0
            }
        }
        TermKind::Ramp { start, end } => {
            if is_eq(start, end) {
                0.0
            } else if is_lt(start, end) {
                if is_le(x, start) {
                    0.0
                } else if is_ge(x, end) {
                    1.0
                } else {
                    (x - start) / (end - start)
                }
            } else if is_ge(x, start) {
                0.0
            } else if is_le(x, end) {
                1.0
            } else {
                (start - x) / (start - end)
            }
        }
        TermKind::Discrete { ref points } => discrete(points, x),
        TermKind::Gaussian { mean, sd } => (-(x - mean) * (x - mean) / (2.0 * sd * sd)).exp(),
        TermKind::GaussianProduct {
            mean_a,
            sd_a,
            mean_b,
            sd_b,
        } => {
            let a = if is_le(x, mean_a) {
                (-(x - mean_a) * (x - mean_a) / (2.0 * sd_a * sd_a)).exp()
            } else {
                1.0
            };
            let b = if is_ge(x, mean_b) {
                (-(x - mean_b) * (x - mean_b) / (2.0 * sd_b * sd_b)).exp()
            } else {
                1.0
            };
            a * b
        }
        TermKind::Bell {
            center,
            width,
            slope,
        } => 1.0 / (1.0 + ((x - center) / width).abs().powf(2.0 * slope)),
        TermKind::PiShape {
            bottom_left,
            top_left,
            top_right,
            bottom_right,
        } => {
            let s = if is_le(x, bottom_left) {
                0.0
            } else if is_le(x, 0.5 * (bottom_left + top_left)) {
                2.0 * ((x - bottom_left) / (top_left - bottom_left)).powi(2)
            } else if is_lt(x, top_left) {
                1.0 - 2.0 * ((x - top_left) / (top_left - bottom_left)).powi(2)
            } else {
                1.0
            };
            let z = if is_le(x, top_right) {
                1.0
            } else if is_le(x, 0.5 * (top_right + bottom_right)) {
                1.0 - 2.0 * ((x - top_right) / (bottom_right - top_right)).powi(2)
            } else if is_lt(x, bottom_right) {
                2.0 * ((x - bottom_right) / (bottom_right - top_right)).powi(2)
            } else {
                0.0
            };
            s * z
        }
        TermKind::SShape { start, end } => {
            if is_le(x, start) {
                0.0
            } else if is_le(x, 0.5 * (start + end)) {
                2.0 * ((x - start) / (end - start)).powi(2)
            } else if is_lt(x, end) {
                1.0 - 2.0 * ((x - end) / (end - start)).powi(2)
            } else {
                1.0
            }
        }
        TermKind::ZShape { start, end } => {
            if is_le(x, start) {
                1.0
            } else if is_le(x, 0.5 * (start + end)) {
                1.0 - 2.0 * ((x - start) / (end - start)).powi(2)
            } else if is_lt(x, end) {
                2.0 * ((x - end) / (end - start)).powi(2)
            } else {
                0.0
            }
        }
        TermKind::Sigmoid { inflection, slope } => sigmoid(x, inflection, slope),
        TermKind::SigmoidDifference {
            left,
            rising,
            falling,
            right,
        } => (sigmoid(x, left, rising) - sigmoid(x, right, falling)).abs(),
        TermKind::SigmoidProduct {
            left,
            rising,
            falling,
            right,
        } => sigmoid(x, left, rising) * sigmoid(x, right, falling),
        TermKind::Cosine { center, width } => {
            if is_lt(x, center - 0.5 * width) || is_gt(x, center + 0.5 * width) {
                0.0
            } else {
                0.5 * (1.0 + (2.0 / width * std::f64::consts::PI * (x - center)).cos())
            }
        }
        TermKind::Concave { inflection, end } => {
            if is_le(inflection, end) {
                if is_lt(x, end) {
                    return (end - inflection) / (2.0 * end - inflection - x);
                }
            } else if is_gt(x, end) {
                return (inflection - end) / (inflection - 2.0 * end + x);
            }
            1.0
        }
        TermKind::Spike { center, width } => (-(10.0 / width * (x - center)).abs()).exp(),
        TermKind::Binary { start, direction } => {
            if (direction > start && is_ge(x, start)) || (direction < start && is_le(x, start)) {
                1.0
            } else {
                0.0
            }
        }
        TermKind::Constant { .. } | TermKind::Linear { .. } | TermKind::Function(_) => f64::NAN,
    }
}

/// fuzzylite 6's Discrete: flat beyond the ends, linear between points.
fn discrete(points: &[(f64, f64)], x: f64) -> f64 {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return f64::NAN;
    };
    if is_le(x, first.0) {
        return first.1;
    }
    if is_ge(x, last.0) || points.len() < 2 {
        return last.1;
    }
    // The first point beyond x (as std::upper_bound); x is inside, so
    // 0 < upper < len.
    let upper = points
        .partition_point(|p| p.0 <= x)
        .clamp(1, points.len() - 1);
    let (ux, uy) = points[upper];
    if is_eq(x, ux) {
        return uy;
    }
    let (lx, ly) = points[upper - 1];
    scale(x, lx, ux, ly, uy)
}
