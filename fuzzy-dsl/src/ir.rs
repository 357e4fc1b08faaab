//! The checked intermediate representation.
//!
//! Only [`crate::check()`] builds these values (the structs are
//! `#[non_exhaustive]`), so a back end that takes a [`Controller`] knows every
//! name is resolved, every number finite and every shape well formed.

use crate::Span;

/// An integer type that carries a variable in MCU code.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Carrier {
    /// `i8`
    I8,
    /// `i16`
    I16,
    /// `i32`
    I32,
    /// `u8`
    U8,
    /// `u16`
    U16,
    /// `u32`
    U32,
}

impl Carrier {
    /// Every carrier, in order of size.
    pub const ALL: [Carrier; 6] = [
        Carrier::I8,
        Carrier::U8,
        Carrier::I16,
        Carrier::U16,
        Carrier::I32,
        Carrier::U32,
    ];

    /// Parses a type name such as `i16`.
    pub fn from_name(name: &str) -> Option<Carrier> {
        Carrier::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The Rust (and `<stdint.h>` stem) name: `i16`.
    pub fn name(self) -> &'static str {
        match self {
            Carrier::I8 => "i8",
            Carrier::I16 => "i16",
            Carrier::I32 => "i32",
            Carrier::U8 => "u8",
            Carrier::U16 => "u16",
            Carrier::U32 => "u32",
        }
    }

    /// The smallest value it holds.
    pub fn min(self) -> i64 {
        match self {
            Carrier::I8 => i8::MIN as i64,
            Carrier::I16 => i16::MIN as i64,
            Carrier::I32 => i32::MIN as i64,
            Carrier::U8 | Carrier::U16 | Carrier::U32 => 0,
        }
    }

    /// The largest value it holds.
    pub fn max(self) -> i64 {
        match self {
            Carrier::I8 => i8::MAX as i64,
            Carrier::I16 => i16::MAX as i64,
            Carrier::I32 => i32::MAX as i64,
            Carrier::U8 => u8::MAX as i64,
            Carrier::U16 => u16::MAX as i64,
            Carrier::U32 => u32::MAX as i64,
        }
    }

    /// Bits of storage.
    pub fn bits(self) -> u32 {
        match self {
            Carrier::I8 | Carrier::U8 => 8,
            Carrier::I16 | Carrier::U16 => 16,
            Carrier::I32 | Carrier::U32 => 32,
        }
    }

    /// Whether it is signed.
    pub fn signed(self) -> bool {
        matches!(self, Carrier::I8 | Carrier::I16 | Carrier::I32)
    }
}

/// A piecewise-linear membership function. Degrees are in [0, 1]; each shape
/// matches fuzzylite's term of the same name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// `tri(a, b, c)`: 0 up to `a`, rising to 1 at `b`, falling to 0 at `c`.
    Triangle {
        /// Left foot.
        a: f64,
        /// Peak.
        b: f64,
        /// Right foot.
        c: f64,
    },
    /// `trap(a, b, c, d)`: 0 up to `a`, 1 on `b..=c`, 0 from `d`.
    Trapezoid {
        /// Left foot.
        a: f64,
        /// Left shoulder.
        b: f64,
        /// Right shoulder.
        c: f64,
        /// Right foot.
        d: f64,
    },
    /// `ramp(from, to)`: 0 at `from`, 1 at `to` and beyond (a shoulder).
    Ramp {
        /// Where the degree is 0.
        from: f64,
        /// Where it reaches 1.
        to: f64,
    },
    /// `rect(a, b)`: 1 on `a..=b`, 0 elsewhere.
    Rectangle {
        /// Left edge.
        a: f64,
        /// Right edge.
        b: f64,
    },
}

impl Shape {
    /// The degree of membership of `x`, in [0, 1].
    pub fn degree(&self, x: f64) -> f64 {
        match *self {
            Shape::Triangle { a, b, c } => {
                if x < a || x > c {
                    0.0
                } else if x == b {
                    1.0
                } else if x < b {
                    (x - a) / (b - a)
                } else {
                    (c - x) / (c - b)
                }
            }
            Shape::Trapezoid { a, b, c, d } => {
                if x < a || x > d {
                    0.0
                } else if x < b {
                    (x - a) / (b - a)
                } else if x <= c {
                    1.0
                } else {
                    (d - x) / (d - c)
                }
            }
            Shape::Ramp { from, to } => {
                if from < to {
                    if x <= from {
                        0.0
                    } else if x >= to {
                        1.0
                    } else {
                        (x - from) / (to - from)
                    }
                } else if x >= from {
                    0.0
                } else if x <= to {
                    1.0
                } else {
                    (from - x) / (from - to)
                }
            }
            Shape::Rectangle { a, b } => {
                if x >= a && x <= b {
                    1.0
                } else {
                    0.0
                }
            }
        }
    }

    /// Its breakpoints, in increasing order: where the slope changes.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut v = match *self {
            Shape::Triangle { a, b, c } => vec![a, b, c],
            Shape::Trapezoid { a, b, c, d } => vec![a, b, c, d],
            Shape::Ramp { from, to } => vec![from, to],
            Shape::Rectangle { a, b } => vec![a, b],
        };
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }

    /// Whether the shape jumps (a rectangle's edges, a vertical triangle
    /// side): fixed-point code is exact only away from such points.
    pub fn is_discontinuous(&self) -> bool {
        match *self {
            Shape::Triangle { a, b, c } => a == b || b == c,
            Shape::Trapezoid { a, b, c, d } => a == b || c == d,
            Shape::Ramp { .. } => false,
            Shape::Rectangle { .. } => true,
        }
    }

    /// The shape as `.fz` writes it, e.g. `tri(-150, 0, 150)`.
    pub fn to_fz(&self) -> String {
        let n = crate::Num;
        match *self {
            Shape::Triangle { a, b, c } => format!("tri({}, {}, {})", n(a), n(b), n(c)),
            Shape::Trapezoid { a, b, c, d } => {
                format!("trap({}, {}, {}, {})", n(a), n(b), n(c), n(d))
            }
            Shape::Ramp { from, to } => format!("ramp({}, {})", n(from), n(to)),
            Shape::Rectangle { a, b } => format!("rect({}, {})", n(a), n(b)),
        }
    }
}

/// A named membership function of an input.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Term {
    /// Its name, unique within its input.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Where it was defined.
    pub span: Span,
}

/// An input variable.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Input {
    /// Its name.
    pub name: String,
    /// The integer type that carries it in MCU code.
    pub carrier: Carrier,
    /// Its unit, e.g. `mm`.
    pub unit: Option<String>,
    /// Lower end of its range: smaller values are clamped to it.
    pub lo: f64,
    /// Upper end of its range: larger values are clamped to it.
    pub hi: f64,
    /// The path follower's signal that feeds it (`from curvature`): one
    /// of [`SIGNALS`], checked.
    pub signal: Option<String>,
    /// Its terms.
    pub terms: Vec<Term>,
    /// Where it was declared.
    pub span: Span,
}

/// The signals a path follower offers its controller, as a `.fz` names
/// them after `from`, with their units: the path error e, e′, the path's
/// signed curvature at the robot (mrad/m, i.e. 1/km) and the integral of
/// e. The runtime's `control::Signal` is the same list.
pub const SIGNALS: [(&str, &str); 4] = [
    ("e", "mm"),
    ("de", "mm/s"),
    ("curvature", "mrad/m"),
    ("integral", "mm*s"),
];

impl Input {
    /// Clamps `x` to the range.
    pub fn clamp(&self, x: f64) -> f64 {
        x.clamp(self.lo, self.hi)
    }

    /// Every breakpoint of every term inside the range, and the range's ends,
    /// in increasing order.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut v: Vec<f64> = vec![self.lo, self.hi];
        for t in &self.terms {
            v.extend(
                t.shape
                    .breakpoints()
                    .into_iter()
                    .filter(|&x| x > self.lo && x < self.hi),
            );
        }
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    }
}

/// A singleton term of an output.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Singleton {
    /// Its name, unique within its output.
    pub name: String,
    /// Its value, in the output's unit.
    pub value: f64,
    /// Where it was defined.
    pub span: Span,
}

/// An output variable.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Output {
    /// Its name.
    pub name: String,
    /// The integer type that carries it in MCU code.
    pub carrier: Carrier,
    /// Its unit, e.g. `mm/s`.
    pub unit: Option<String>,
    /// Its declared range, if any.
    pub range: Option<(f64, f64)>,
    /// Its singletons.
    pub terms: Vec<Singleton>,
    /// The value when no rule that names it fires.
    pub default: f64,
    /// The largest error allowed in generated code, in output units.
    pub tolerance: f64,
    /// Where it was declared.
    pub span: Span,
}

/// How rule antecedents are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum And {
    /// `min`, as the paper's (11).
    Min,
    /// `product`.
    Product,
}

/// How the fixed-point back end should evaluate, when the `.fz` says.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Strategy {
    /// Membership, rule strengths and one division per output.
    Inline,
    /// A precomputed control surface, interpolated.
    Table,
    /// The cheaper of the two that meets the tolerance, by the back end's
    /// cost model (a plan is never of this strategy: it says which it took).
    Auto,
}

impl Strategy {
    /// Every strategy a plan can have, in the order they are listed to users.
    pub const ALL: [Strategy; 2] = [Strategy::Inline, Strategy::Table];

    /// Every strategy that may be asked for: [`Strategy::ALL`] and `auto`.
    pub const CHOICES: [Strategy; 3] = [Strategy::Inline, Strategy::Table, Strategy::Auto];

    /// The strategy's one name, as `.fz`, `fuzzy!` and `fuzzyc` spell it.
    pub const fn name(self) -> &'static str {
        match self {
            Strategy::Inline => "inline",
            Strategy::Table => "table",
            Strategy::Auto => "auto",
        }
    }

    /// What the strategy does, in a line.
    pub const fn about(self) -> &'static str {
        match self {
            Strategy::Inline => "membership, rule strengths and one division per output",
            Strategy::Table => "an interpolated control surface computed at build time",
            Strategy::Auto => "the cheaper strategy within the tolerance, by a cost model",
        }
    }

    /// "expected `inline`, `table` or `auto`", from [`Strategy::CHOICES`].
    pub fn expected() -> String {
        let mut s = String::from("expected ");
        for (k, x) in Strategy::CHOICES.iter().enumerate() {
            let sep = match k {
                0 => "",
                k if k + 1 == Strategy::CHOICES.len() => " or ",
                _ => ", ",
            };
            s.push_str(&format!("{sep}`{x}`"));
        }
        s
    }

    /// The strategy called `name`.
    pub fn from_name(name: &str) -> Option<Strategy> {
        Strategy::CHOICES.into_iter().find(|s| s.name() == name)
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// An unknown strategy name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownStrategy(pub String);

impl std::fmt::Display for UnknownStrategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "unknown strategy `{}`: {}", self.0, Strategy::expected())
    }
}

impl std::error::Error for UnknownStrategy {}

impl std::str::FromStr for Strategy {
    type Err = UnknownStrategy;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Strategy::from_name(s).ok_or_else(|| UnknownStrategy(s.to_string()))
    }
}

/// One rule: IF all antecedent clauses THEN each consequent clause.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Rule {
    /// `(input index, term index)` pairs, joined by AND; one input at most once.
    pub antecedent: Vec<(usize, usize)>,
    /// `(output index, singleton index)` pairs; one output at most once.
    pub consequent: Vec<(usize, usize)>,
    /// Where the rule (or table cell) was written.
    pub span: Span,
}

/// A checked controller.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Controller {
    /// Its name.
    pub name: String,
    /// Its inputs, in declaration order.
    pub inputs: Vec<Input>,
    /// Its outputs, in declaration order.
    pub outputs: Vec<Output>,
    /// Its rules, tables first expanded cell by cell, in source order.
    pub rules: Vec<Rule>,
    /// The AND operator.
    pub and: And,
    /// The strategy the `.fz` asks for, if any.
    pub strategy: Option<Strategy>,
}

impl Controller {
    /// The index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|i| i.name == name)
    }

    /// The index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o.name == name)
    }
}
