//! Command-line values shared by several commands, each parsed by clap
//! (`value_parser`), so a bad value shows clap's usage with the reason.

use clap::ValueEnum;
use clap::builder::PossibleValue;
use fuzzy_runtime::kinematics::Pose;
use fuzzy_sim::spec::{self, SpecError};
use fuzzy_targets::lower::Strategy;

/// A fixed-point strategy on the command line, by the compiler's own names
/// ([`Strategy::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StrategyArg(pub Strategy);

const STRATEGIES: [StrategyArg; Strategy::CHOICES.len()] = {
    let mut v = [StrategyArg(Strategy::CHOICES[0]); Strategy::CHOICES.len()];
    let mut k = 0;
    while k < v.len() {
        v[k] = StrategyArg(Strategy::CHOICES[k]);
        k += 1;
    }
    v
};

impl ValueEnum for StrategyArg {
    fn value_variants<'a>() -> &'a [Self] {
        &STRATEGIES
    }

    fn to_possible_value(&self) -> Option<PossibleValue> {
        Some(PossibleValue::new(self.0.name()).help(self.0.about()))
    }
}

/// The strategy asked for, if any.
pub fn strategy(s: Option<StrategyArg>) -> Option<Strategy> {
    s.map(|s| s.0)
}

/// `--motion`: how a simulated robot's wheels follow VEL2
/// ([`fuzzy_sim::Motion`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MotionArg {
    /// The MobileRobots simulator's model: VEL2 becomes a translational
    /// and a rotational velocity (whole °/s), ramped separately at
    /// 300 mm/s² and 100 °/s², limited to 3000 mm/s and 150 °/s.
    Simulator,
    /// Each wheel ramped on its own at 300 mm/s² (the model of the
    /// paper's figures in docs/paper.md).
    Wheels,
}

impl MotionArg {
    /// The model.
    pub const fn motion(self) -> fuzzy_sim::Motion {
        match self {
            MotionArg::Simulator => fuzzy_sim::Motion::Simulator,
            MotionArg::Wheels => fuzzy_sim::Motion::Wheels,
        }
    }
}

/// `--motion` as `fuzzyc sim` and `fuzzyc robot` take it, the simulator's
/// model by default (`#[command(flatten)]`).
#[derive(Debug, Clone, clap::Args)]
pub struct MotionOpt {
    /// How the wheels follow VEL2: `simulator` (the default: the closer to
    /// a real P3-DX, see --help) or `wheels`.
    #[arg(
        long,
        value_enum,
        default_value_t = MotionArg::Simulator,
        value_name = "MODEL",
        long_help = MOTION_HELP
    )]
    pub motion: MotionArg,
}

impl MotionOpt {
    /// The model.
    pub const fn model(&self) -> fuzzy_sim::Motion {
        self.motion.motion()
    }
}

/// Why `simulator` is the default `--motion` of `fuzzyc sim` and
/// `fuzzyc robot` (their help text).
pub const MOTION_HELP: &str = "How the wheels follow VEL2: `simulator` (the \
default) is the MobileRobots simulator's model, translation and rotation \
ramped separately (300 mm/s², 100 °/s², rotation in whole °/s, at most \
3000 mm/s and 150 °/s); `wheels` ramps each wheel at 300 mm/s². The default \
is the simulator's because it is the closer to a real P3-DX: the robot's \
firmware, like the simulator, limits translation and rotation separately \
(its CONFIG reply has a translational and a rotational acceleration, \
deceleration and velocity limit; SETA/SETRA and SETV/SETRV set them, RVEL \
commands whole °/s), not each wheel.";

/// `--default [OUTPUT=]VALUE`: the value of an output (or of every output)
/// where no rule fires, for fixed-point code of an engine whose default is
/// NaN.
#[derive(Debug, Clone, PartialEq)]
pub struct DefaultArg {
    /// The output, or every output.
    pub output: Option<String>,
    /// The value, finite.
    pub value: f64,
}

impl std::fmt::Display for DefaultArg {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.output {
            Some(o) => write!(f, "{o}={}", fuzzy_dsl::Num(self.value)),
            None => write!(f, "{}", fuzzy_dsl::Num(self.value)),
        }
    }
}

/// Parses `--default [OUTPUT=]VALUE`.
pub fn default_arg(text: &str) -> Result<DefaultArg, String> {
    let (output, v) = match text.split_once('=') {
        Some((o, v)) => (Some(o.trim().to_string()), v),
        None => (None, text),
    };
    if output.as_deref() == Some("") {
        return Err("expected OUTPUT=VALUE, with an output name before `=`".into());
    }
    let value: f64 = v
        .trim()
        .parse()
        .map_err(|_| format!("expected a number, got `{}`", v.trim()))?;
    if !value.is_finite() {
        return Err(format!(
            "expected a finite number (a code stands for it), got `{}`",
            v.trim()
        ));
    }
    Ok(DefaultArg { output, value })
}

/// `--path`: a path in mm (see [`spec::parse_path`]).
pub fn path(text: &str) -> Result<spec::OwnedPathSpec, SpecError> {
    spec::parse_path(text)
}

/// `--start x,y,heading`: mm, mm, degrees from the x-axis.
pub fn start(text: &str) -> Result<Pose, SpecError> {
    spec::parse_start(text)
}

/// One number for an option: finite in `f32` and within `lo..=hi`;
/// `what` names it in the error ("a duration in seconds").
pub fn bounded(text: &str, lo: f32, hi: f32, what: &str) -> Result<f32, String> {
    let v = spec::parse_f32(text).map_err(|p| format!("`{}` {p}", text.trim()))?;
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(format!(
            "expected {what} from {} to {}, got {}",
            spec::show(lo),
            spec::show(hi),
            text.trim()
        ))
    }
}

/// A room `WIDTH,HEIGHT`, mm, both above zero and at most
/// [`spec::MAX_MM`] (1 km).
pub fn room(text: &str) -> Result<(f32, f32), String> {
    let v = spec::numbers(text, 2, "WIDTH,HEIGHT (mm)").map_err(|e| e.to_string())?;
    if v.iter().any(|&v| v <= 0.0) {
        return Err("width and height must be above zero".into());
    }
    if v.iter().any(|&v| v > spec::MAX_MM) {
        return Err(format!(
            "width and height are at most {} mm (1 km), got {text}",
            spec::show(spec::MAX_MM)
        ));
    }
    Ok((v[0], v[1]))
}

/// A duration in seconds, above 0 and at most a day.
pub fn seconds(text: &str) -> Result<f32, String> {
    let s = bounded(text, 0.0, 86_400.0, "a duration above 0 s")?;
    if s > 0.0 {
        Ok(s)
    } else {
        Err(format!(
            "expected a duration above 0 and at most 86400 s, got {}",
            text.trim()
        ))
    }
}

/// A probability, 0 to 1.
pub fn probability(text: &str) -> Result<f32, String> {
    bounded(text, 0.0, 1.0, "a probability")
}

/// A time constant in seconds, 0 (none) to an hour.
pub fn time_constant(text: &str) -> Result<f32, String> {
    bounded(text, 0.0, 3600.0, "a time constant in seconds")
}

/// A command latency, whole ms: 0 to 10 s.
pub fn latency_ms(text: &str) -> Result<u32, String> {
    match text.trim().parse::<u32>() {
        Ok(ms) if ms <= 10_000 => Ok(ms),
        _ => Err(format!(
            "expected a latency in whole ms, 0 to 10000, got {}",
            text.trim()
        )),
    }
}

/// The standard deviation of position noise, mm: 0 to 10 m (beyond that the
/// pose the controller sees has nothing to do with the robot's).
pub fn noise_mm(text: &str) -> Result<f32, String> {
    bounded(text, 0.0, 10_000.0, "a standard deviation in mm")
}

/// The standard deviation of heading noise, degrees: 0 to 180.
pub fn noise_deg(text: &str) -> Result<f32, String> {
    bounded(text, 0.0, 180.0, "a standard deviation in degrees")
}

/// The standard deviation of wheel-speed noise, mm/s: 0 to 3000 (the
/// virtual robot's speed limit).
pub fn noise_mm_s(text: &str) -> Result<f32, String> {
    bounded(text, 0.0, 3000.0, "a standard deviation in mm/s")
}

/// Wheel slip `LEFT,RIGHT`: the fraction of each wheel's speed lost, each
/// from 0 to 0.5 (beyond half, the wheel hardly drives).
pub fn slip(text: &str) -> Result<[f32; 2], String> {
    let v = spec::numbers(text, 2, "LEFT,RIGHT (fractions)").map_err(|e| e.to_string())?;
    if v.iter().any(|v| !(0.0..=0.5).contains(v)) {
        return Err(format!(
            "each wheel's slip is a fraction from 0 to 0.5, got {}",
            text.trim()
        ));
    }
    Ok([v[0], v[1]])
}

/// DistConvFactor, mm per position unit: above 0 and at most 10 (Pioneers
/// use 0.485 to 1.0).
pub fn dist_conv(text: &str) -> Result<f32, String> {
    let f = bounded(text, 0.0, 10.0, "a factor above 0")?;
    if f > 0.0 {
        Ok(f)
    } else {
        Err(format!(
            "expected a factor above 0 and at most 10, got {}",
            text.trim()
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_strategy_is_offered_by_its_one_name() {
        let names: Vec<String> = StrategyArg::value_variants()
            .iter()
            .map(|v| v.to_possible_value().unwrap().get_name().to_string())
            .collect();
        assert_eq!(names, ["inline", "table", "auto"]);
        assert_eq!(
            StrategyArg::from_str("table", false).unwrap(),
            StrategyArg(Strategy::Table)
        );
        assert_eq!(
            StrategyArg::from_str("auto", false).unwrap(),
            StrategyArg(Strategy::Auto)
        );
    }

    #[test]
    fn values_say_what_is_wrong() {
        assert!(room("0,5").unwrap_err().contains("above zero"));
        assert!(seconds("-1").unwrap_err().contains("above 0"));
        assert!(probability("1.5").unwrap_err().contains("probability"));
        assert!(
            time_constant("nan")
                .unwrap_err()
                .contains("`nan` is not a finite number")
        );
        assert_eq!(room("4000,3000").unwrap(), (4000.0, 3000.0));
    }

    #[test]
    fn every_number_is_finite_and_bounded() {
        // NaN and infinite settings were taken before; they are refused.
        for f in [
            noise_mm,
            noise_deg,
            noise_mm_s,
            probability,
            time_constant,
            seconds,
        ] {
            for bad in ["nan", "NaN", "inf", "-inf", "1e300", "-1"] {
                assert!(f(bad).is_err(), "{bad}");
            }
        }
        assert!(
            noise_mm("1e20")
                .unwrap_err()
                .contains("from 0 to 10000, got 1e20")
        );
        assert!(
            noise_mm("1e300")
                .unwrap_err()
                .contains("`1e300` is out of range for f32: its magnitude must be below 3.4e38")
        );
        assert!(
            room("1e20,1000")
                .unwrap_err()
                .contains("at most 1000000 mm")
        );
        assert!(room("nan,1000").is_err());
        assert!(dist_conv("0").unwrap_err().contains("above 0"));
        assert!(dist_conv("nan").is_err());
        assert_eq!(dist_conv("0.485").unwrap(), 0.485);
        assert_eq!(noise_mm("0").unwrap(), 0.0);
        assert_eq!(noise_deg("0.5").unwrap(), 0.5);
        assert!(seconds("0").unwrap_err().contains("above 0"));
        assert!(seconds("1e-300").unwrap_err().contains("too small for f32"));
    }
}
