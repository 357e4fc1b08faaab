//! The engine model: fuzzylite 6's, in full.
//!
//! Every reader (`.fz`, FLL, FIS) produces an [`Engine`]; the reference
//! interpreter ([`Engine::eval`]) computes what fuzzylite 6 computes for it.
//! The fixed-point back ends compile the class an [`Engine::to_controller`]
//! projection accepts (see [`crate::ir::Controller`]).
//!
//! ```text
//!  .fz ─┐
//!  FLL ─┼─► Engine ──► eval (f64, fuzzylite 6's definitions)
//!  FIS ─┘      └─────► to_controller ──► fixed-point and C back ends
//! ```

mod eval;
pub mod function;
mod interval;
mod norms;
mod project;
mod terms;
mod validate;

pub use eval::{Activated, Explanation, State};
pub use function::{Function, FunctionError};
pub use interval::{Enclosure, Interval, IntervalError};
pub use project::Unsupported;
pub use terms::Values;

use crate::Span;
use crate::ir::{Carrier, Strategy};

/// A fuzzy engine: inputs, outputs and rule blocks.
#[derive(Debug, Clone, PartialEq)]
pub struct Engine {
    /// Its name.
    pub name: String,
    /// What it is for (FLL's `description:`), possibly empty.
    pub description: String,
    /// Its input variables, in declaration order.
    pub inputs: Vec<InputVariable>,
    /// Its output variables, in declaration order; they are defuzzified in
    /// this order, so a `Function` term may read the outputs before it.
    pub outputs: Vec<OutputVariable>,
    /// Its rule blocks, activated in order.
    pub blocks: Vec<RuleBlock>,
    /// The fixed-point strategy a `.fz` asks for, if any.
    pub strategy: Option<Strategy>,
}

/// A variable an expression or a proposition names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarRef {
    /// The input at this index.
    Input(usize),
    /// The output at this index.
    Output(usize),
}

/// An input variable.
#[derive(Debug, Clone, PartialEq)]
pub struct InputVariable {
    /// Its name.
    pub name: String,
    /// What it is (FLL's `description:`), possibly empty.
    pub description: String,
    /// A disabled input's propositions have degree 0.
    pub enabled: bool,
    /// Its range `(minimum, maximum)`; either end may be infinite.
    pub range: (f64, f64),
    /// Whether a value is clamped to the range before use.
    pub lock_range: bool,
    /// Its terms.
    pub terms: Vec<Term>,
    /// The integer type carrying it in fixed-point code, if declared.
    pub carrier: Option<Carrier>,
    /// The carrier's integer codes standing for the range's ends
    /// (`.fz`: `in 0.0 ..= 1.0 as 0 ..= 255`), linearly between; `None`:
    /// the codes are the values themselves (or, for an engine outside the
    /// fixed-point class, chosen when it is compiled).
    pub codes: Option<(i64, i64)>,
    /// Its unit, e.g. `mm`, if declared.
    pub unit: Option<String>,
    /// Where it was declared.
    pub span: Span,
}

/// An output variable.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputVariable {
    /// Its name.
    pub name: String,
    /// What it is (FLL's `description:`), possibly empty.
    pub description: String,
    /// A disabled output is not computed: its value stays as it was.
    pub enabled: bool,
    /// Its range `(minimum, maximum)`: the defuzzifiers integrate over it.
    pub range: (f64, f64),
    /// Whether the defuzzified value is clamped to the range.
    pub lock_range: bool,
    /// How the activated terms are combined into one fuzzy set (`None`:
    /// fuzzylite's `none`, a sum where a degree is asked for).
    pub aggregation: Option<SNorm>,
    /// How the fuzzy output becomes a number; `None` leaves the value NaN.
    pub defuzzifier: Option<Defuzzifier>,
    /// The value when the defuzzified value is NaN (no rule fired); may be
    /// NaN itself.
    pub default: f64,
    /// Whether a NaN value keeps the last value that was not NaN instead of
    /// taking the default.
    pub lock_previous: bool,
    /// Its terms.
    pub terms: Vec<Term>,
    /// The integer type carrying it in fixed-point code, if declared.
    pub carrier: Option<Carrier>,
    /// The carrier's integer codes standing for the range's ends, as for
    /// an input.
    pub codes: Option<(i64, i64)>,
    /// Its unit, e.g. `mm/s`, if declared.
    pub unit: Option<String>,
    /// The largest error allowed in generated code, in output units, if
    /// declared.
    pub tolerance: Option<f64>,
    /// Where it was declared.
    pub span: Span,
}

/// A named term of a variable.
#[derive(Debug, Clone, PartialEq)]
pub struct Term {
    /// Its name, unique within its variable.
    pub name: String,
    /// What it computes.
    pub kind: TermKind,
    /// The height its membership is scaled by (1 unless written).
    pub height: f64,
    /// Where it was defined.
    pub span: Span,
}

/// What a term computes: fuzzylite 6's terms, with its parameter names
/// (each variant's doc says what the parameters mean).
#[allow(missing_docs)]
#[derive(Debug, Clone, PartialEq)]
pub enum TermKind {
    /// Rises from `a` to 1 at `b`, falls to 0 at `c`.
    Triangle { a: f64, b: f64, c: f64 },
    /// Rises from `a` to 1 at `b`, 1 to `c`, falls to 0 at `d`.
    Trapezoid { a: f64, b: f64, c: f64, d: f64 },
    /// 1 on `start..=end`, 0 elsewhere.
    Rectangle { start: f64, end: f64 },
    /// 0 at `start`, 1 at `end` and beyond.
    Ramp { start: f64, end: f64 },
    /// Linear interpolation between `(x, y)` points (x increasing), flat
    /// beyond the ends.
    Discrete { points: Vec<(f64, f64)> },
    /// `exp(-(x - mean)² / (2 sd²))`.
    Gaussian { mean: f64, sd: f64 },
    /// A Gaussian left of `mean_a`, 1 between the means, a Gaussian right
    /// of `mean_b`.
    GaussianProduct {
        mean_a: f64,
        sd_a: f64,
        mean_b: f64,
        sd_b: f64,
    },
    /// `1 / (1 + |(x - center) / width|^(2 slope))`.
    Bell { center: f64, width: f64, slope: f64 },
    /// An S-shape up from `bottom_left` to `top_left`, times a Z-shape down
    /// from `top_right` to `bottom_right`.
    PiShape {
        bottom_left: f64,
        top_left: f64,
        top_right: f64,
        bottom_right: f64,
    },
    /// Smooth rise from 0 at `start` to 1 at `end`.
    SShape { start: f64, end: f64 },
    /// Smooth fall from 1 at `start` to 0 at `end`.
    ZShape { start: f64, end: f64 },
    /// `1 / (1 + exp(-slope (x - inflection)))`.
    Sigmoid { inflection: f64, slope: f64 },
    /// `|s(left, rising) - s(right, falling)|` of two sigmoids.
    SigmoidDifference {
        left: f64,
        rising: f64,
        falling: f64,
        right: f64,
    },
    /// `s(left, rising) · s(right, falling)` of two sigmoids.
    SigmoidProduct {
        left: f64,
        rising: f64,
        falling: f64,
        right: f64,
    },
    /// A raised cosine of `width` centred on `center`, 0 outside.
    Cosine { center: f64, width: f64 },
    /// Concave towards 1 at `end` through 0.5 at `inflection`.
    Concave { inflection: f64, end: f64 },
    /// `exp(-|10 (x - center) / width|)`.
    Spike { center: f64, width: f64 },
    /// 1 from `start` towards `direction` (`start < direction`: x ≥ start;
    /// otherwise x ≤ start), 0 elsewhere.
    Binary { start: f64, direction: f64 },
    /// An output's constant value (zero-order Takagi–Sugeno, a singleton).
    Constant { value: f64 },
    /// `c₀·x₀ + c₁·x₁ + … (+ c_n)` over the inputs in declaration order
    /// (first-order Takagi–Sugeno); a coefficient past the last input is
    /// the constant term.
    Linear { coefficients: Vec<f64> },
    /// An expression over the inputs and outputs.
    Function(Function),
}

/// A hedge, applied to a degree.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Hedge {
    /// `1 - x`.
    Not,
    /// `x²`.
    Very,
    /// `√x`.
    Somewhat,
    /// `√(x/2)` up to 0.5, `1 - √((1-x)/2)` above.
    Seldom,
    /// `2x²` up to 0.5, `1 - 2(1-x)²` above.
    Extremely,
    /// 1, whatever the term (a proposition `x is any` names no term).
    Any,
}

/// A conjunction (T-norm), fuzzylite's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TNorm {
    /// `min(a, b)`.
    Minimum,
    /// `a · b`.
    AlgebraicProduct,
    /// `max(0, a + b - 1)`.
    BoundedDifference,
    /// `min(a, b)` where `max(a, b) = 1`, else 0.
    DrasticProduct,
    /// `ab / (2 - (a + b - ab))`.
    EinsteinProduct,
    /// `ab / (a + b - ab)` (0 where both are 0).
    HamacherProduct,
    /// `min(a, b)` where `a + b > 1`, else 0.
    NilpotentMinimum,
}

/// A disjunction (S-norm), fuzzylite's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SNorm {
    /// `max(a, b)`.
    Maximum,
    /// `a + b - ab`.
    AlgebraicSum,
    /// `min(1, a + b)`.
    BoundedSum,
    /// `max(a, b)` where `min(a, b) = 0`, else 1.
    DrasticSum,
    /// `(a + b) / (1 + ab)`.
    EinsteinSum,
    /// `(a + b - 2ab) / (1 - ab)`.
    HamacherSum,
    /// `max(a, b)` where `a + b < 1`, else 1.
    NilpotentMaximum,
    /// `(a + b) / max(1, a + b)`.
    NormalizedSum,
    /// `a + b`.
    UnboundedSum,
}

/// How a rule block activates its rules. fuzzylite 6 has others (First,
/// Last, Highest, Lowest, Proportional, Threshold); readers refuse them by
/// name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Activation {
    /// Every rule, in order.
    General,
}

/// How a weighted defuzzifier reads its terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WeightedKind {
    /// Takagi–Sugeno when the first activated term is Constant, Linear or
    /// Function, else Tsukamoto.
    Automatic,
    /// Each term's value at its degree.
    TakagiSugeno,
    /// Each monotonic term inverted at its degree.
    Tsukamoto,
}

/// How an output's fuzzy set becomes a number (`resolution`: the number of
/// cells the output's range is divided into).
#[allow(missing_docs)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Defuzzifier {
    /// The centre of gravity, by the midpoint rule over `resolution` cells.
    Centroid { resolution: u32 },
    /// Where the area splits in half, at `resolution` cells.
    Bisector { resolution: u32 },
    /// The mean of the points of largest membership.
    MeanOfMaximum { resolution: u32 },
    /// The smallest point of largest membership.
    SmallestOfMaximum { resolution: u32 },
    /// The largest point of largest membership.
    LargestOfMaximum { resolution: u32 },
    /// `Σ w·z / Σ w` over the activated terms.
    WeightedAverage { kind: WeightedKind },
    /// `Σ w·z` over the activated terms.
    WeightedSum { kind: WeightedKind },
}

/// A block of rules with its operators.
#[derive(Debug, Clone, PartialEq)]
pub struct RuleBlock {
    /// Its name, possibly empty.
    pub name: String,
    /// What it is (FLL's `description:`), possibly empty.
    pub description: String,
    /// A disabled block fires no rule.
    pub enabled: bool,
    /// `and`; `None` refuses a rule that uses it.
    pub conjunction: Option<TNorm>,
    /// `or`; `None` refuses a rule that uses it.
    pub disjunction: Option<SNorm>,
    /// How a rule's degree cuts a Mamdani output term (`None`: the
    /// weighted defuzzifiers, which need none).
    pub implication: Option<TNorm>,
    /// How the rules are activated.
    pub activation: Activation,
    /// Its rules, in order.
    pub rules: Vec<Rule>,
    /// Where it was declared.
    pub span: Span,
}

/// `if ANTECEDENT then CONSEQUENT with WEIGHT`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rule {
    /// The condition.
    pub antecedent: Antecedent,
    /// The conclusions, each on one output.
    pub consequent: Vec<Conclusion>,
    /// Its weight, multiplied into its degree (1 unless written).
    pub weight: f64,
    /// Where it was written.
    pub span: Span,
}

/// A rule's condition.
#[derive(Debug, Clone, PartialEq)]
pub enum Antecedent {
    /// `variable is [hedges] term`.
    Is(Proposition),
    /// `a and b`, by the block's conjunction.
    And(Box<Antecedent>, Box<Antecedent>),
    /// `a or b`, by the block's disjunction.
    Or(Box<Antecedent>, Box<Antecedent>),
}

/// `variable is [hedges] term` in an antecedent.
#[derive(Debug, Clone, PartialEq)]
pub struct Proposition {
    /// The input, or an output (its fuzzy set's degree for the term, as
    /// activated so far in this evaluation).
    pub variable: VarRef,
    /// Hedges as written, left to right (applied right to left).
    pub hedges: Vec<Hedge>,
    /// The term's index in the variable; `None` exactly when the last hedge
    /// is [`Hedge::Any`].
    pub term: Option<usize>,
    /// Where it was written.
    pub span: Span,
}

/// `output is [hedges] term` in a consequent.
#[derive(Debug, Clone, PartialEq)]
pub struct Conclusion {
    /// The output's index.
    pub output: usize,
    /// Hedges as written, left to right (applied right to left).
    pub hedges: Vec<Hedge>,
    /// The term's index in the output.
    pub term: usize,
    /// Where it was written.
    pub span: Span,
}

impl Engine {
    /// The index of the input called `name`.
    pub fn input_index(&self, name: &str) -> Option<usize> {
        self.inputs.iter().position(|i| i.name == name)
    }

    /// The index of the output called `name`.
    pub fn output_index(&self, name: &str) -> Option<usize> {
        self.outputs.iter().position(|o| o.name == name)
    }

    /// The variable called `name`, inputs first.
    pub fn variable(&self, name: &str) -> Option<VarRef> {
        self.input_index(name)
            .map(VarRef::Input)
            .or_else(|| self.output_index(name).map(VarRef::Output))
    }

    /// The number of rules in every block.
    pub fn rule_count(&self) -> usize {
        self.blocks.iter().map(|b| b.rules.len()).sum()
    }
}

impl InputVariable {
    /// An input as fuzzylite constructs one: enabled, range −∞..∞, not
    /// locked, no terms.
    pub fn fuzzylite(name: String, span: Span) -> InputVariable {
        InputVariable {
            name,
            description: String::new(),
            enabled: true,
            range: (f64::NEG_INFINITY, f64::INFINITY),
            lock_range: false,
            terms: Vec::new(),
            carrier: None,
            codes: None,
            unit: None,
            span,
        }
    }
}

impl OutputVariable {
    /// An output as fuzzylite constructs one: enabled, range −∞..∞, not
    /// locked, no aggregation or defuzzifier, default NaN, no terms.
    pub fn fuzzylite(name: String, span: Span) -> OutputVariable {
        OutputVariable {
            name,
            description: String::new(),
            enabled: true,
            range: (f64::NEG_INFINITY, f64::INFINITY),
            lock_range: false,
            aggregation: None,
            defuzzifier: None,
            default: f64::NAN,
            lock_previous: false,
            terms: Vec::new(),
            carrier: None,
            codes: None,
            unit: None,
            tolerance: None,
            span,
        }
    }
}

impl Hedge {
    /// Every hedge.
    pub const ALL: [Hedge; 6] = [
        Hedge::Not,
        Hedge::Very,
        Hedge::Somewhat,
        Hedge::Seldom,
        Hedge::Extremely,
        Hedge::Any,
    ];

    /// Its keyword, as FLL and `.fz` write it: `very`.
    pub fn name(self) -> &'static str {
        match self {
            Hedge::Not => "not",
            Hedge::Very => "very",
            Hedge::Somewhat => "somewhat",
            Hedge::Seldom => "seldom",
            Hedge::Extremely => "extremely",
            Hedge::Any => "any",
        }
    }

    /// The hedge called `name`.
    pub fn from_name(name: &str) -> Option<Hedge> {
        Hedge::ALL.into_iter().find(|h| h.name() == name)
    }
}

impl TNorm {
    /// Every T-norm.
    pub const ALL: [TNorm; 7] = [
        TNorm::Minimum,
        TNorm::AlgebraicProduct,
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ];

    /// fuzzylite's class name: `AlgebraicProduct`.
    pub fn name(self) -> &'static str {
        match self {
            TNorm::Minimum => "Minimum",
            TNorm::AlgebraicProduct => "AlgebraicProduct",
            TNorm::BoundedDifference => "BoundedDifference",
            TNorm::DrasticProduct => "DrasticProduct",
            TNorm::EinsteinProduct => "EinsteinProduct",
            TNorm::HamacherProduct => "HamacherProduct",
            TNorm::NilpotentMinimum => "NilpotentMinimum",
        }
    }

    /// The T-norm of fuzzylite's class name `name`.
    pub fn from_name(name: &str) -> Option<TNorm> {
        TNorm::ALL.into_iter().find(|t| t.name() == name)
    }
}

impl SNorm {
    /// Every S-norm.
    pub const ALL: [SNorm; 9] = [
        SNorm::Maximum,
        SNorm::AlgebraicSum,
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ];

    /// fuzzylite's class name: `AlgebraicSum`.
    pub fn name(self) -> &'static str {
        match self {
            SNorm::Maximum => "Maximum",
            SNorm::AlgebraicSum => "AlgebraicSum",
            SNorm::BoundedSum => "BoundedSum",
            SNorm::DrasticSum => "DrasticSum",
            SNorm::EinsteinSum => "EinsteinSum",
            SNorm::HamacherSum => "HamacherSum",
            SNorm::NilpotentMaximum => "NilpotentMaximum",
            SNorm::NormalizedSum => "NormalizedSum",
            SNorm::UnboundedSum => "UnboundedSum",
        }
    }

    /// The S-norm of fuzzylite's class name `name`.
    pub fn from_name(name: &str) -> Option<SNorm> {
        SNorm::ALL.into_iter().find(|s| s.name() == name)
    }
}

impl WeightedKind {
    /// fuzzylite's name: `TakagiSugeno`.
    pub fn name(self) -> &'static str {
        match self {
            WeightedKind::Automatic => "Automatic",
            WeightedKind::TakagiSugeno => "TakagiSugeno",
            WeightedKind::Tsukamoto => "Tsukamoto",
        }
    }

    /// The kind called `name` by fuzzylite.
    pub fn from_name(name: &str) -> Option<WeightedKind> {
        [
            WeightedKind::Automatic,
            WeightedKind::TakagiSugeno,
            WeightedKind::Tsukamoto,
        ]
        .into_iter()
        .find(|k| k.name() == name)
    }
}

impl Defuzzifier {
    /// fuzzylite's class name: `Centroid`.
    pub fn name(self) -> &'static str {
        match self {
            Defuzzifier::Centroid { .. } => "Centroid",
            Defuzzifier::Bisector { .. } => "Bisector",
            Defuzzifier::MeanOfMaximum { .. } => "MeanOfMaximum",
            Defuzzifier::SmallestOfMaximum { .. } => "SmallestOfMaximum",
            Defuzzifier::LargestOfMaximum { .. } => "LargestOfMaximum",
            Defuzzifier::WeightedAverage { .. } => "WeightedAverage",
            Defuzzifier::WeightedSum { .. } => "WeightedSum",
        }
    }

    /// The resolution of an integral defuzzifier.
    pub fn resolution(self) -> Option<u32> {
        match self {
            Defuzzifier::Centroid { resolution }
            | Defuzzifier::Bisector { resolution }
            | Defuzzifier::MeanOfMaximum { resolution }
            | Defuzzifier::SmallestOfMaximum { resolution }
            | Defuzzifier::LargestOfMaximum { resolution } => Some(resolution),
            Defuzzifier::WeightedAverage { .. } | Defuzzifier::WeightedSum { .. } => None,
        }
    }

    /// The integral defuzzifier of fuzzylite's class name `name`.
    pub fn integral(name: &str, resolution: u32) -> Option<Defuzzifier> {
        Some(match name {
            "Centroid" => Defuzzifier::Centroid { resolution },
            "Bisector" => Defuzzifier::Bisector { resolution },
            "MeanOfMaximum" => Defuzzifier::MeanOfMaximum { resolution },
            "SmallestOfMaximum" => Defuzzifier::SmallestOfMaximum { resolution },
            "LargestOfMaximum" => Defuzzifier::LargestOfMaximum { resolution },
            _ => return None,
        })
    }

    /// fuzzylite's default resolution of an integral defuzzifier.
    pub const DEFAULT_RESOLUTION: u32 = 100;
}

impl TermKind {
    /// fuzzylite's class name: `Triangle`.
    pub fn name(&self) -> &'static str {
        match self {
            TermKind::Triangle { .. } => "Triangle",
            TermKind::Trapezoid { .. } => "Trapezoid",
            TermKind::Rectangle { .. } => "Rectangle",
            TermKind::Ramp { .. } => "Ramp",
            TermKind::Discrete { .. } => "Discrete",
            TermKind::Gaussian { .. } => "Gaussian",
            TermKind::GaussianProduct { .. } => "GaussianProduct",
            TermKind::Bell { .. } => "Bell",
            TermKind::PiShape { .. } => "PiShape",
            TermKind::SShape { .. } => "SShape",
            TermKind::ZShape { .. } => "ZShape",
            TermKind::Sigmoid { .. } => "Sigmoid",
            TermKind::SigmoidDifference { .. } => "SigmoidDifference",
            TermKind::SigmoidProduct { .. } => "SigmoidProduct",
            TermKind::Cosine { .. } => "Cosine",
            TermKind::Concave { .. } => "Concave",
            TermKind::Spike { .. } => "Spike",
            TermKind::Binary { .. } => "Binary",
            TermKind::Constant { .. } => "Constant",
            TermKind::Linear { .. } => "Linear",
            TermKind::Function(_) => "Function",
        }
    }

    /// Whether its value depends on the engine's variables rather than on
    /// one `x` (Linear, Function), or is a number (Constant): the terms of
    /// Takagi–Sugeno outputs.
    pub fn is_value(&self) -> bool {
        matches!(
            self,
            TermKind::Constant { .. } | TermKind::Linear { .. } | TermKind::Function(_)
        )
    }
}
