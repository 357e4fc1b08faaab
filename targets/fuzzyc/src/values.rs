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

const STRATEGIES: [StrategyArg; Strategy::ALL.len()] = {
    let mut v = [StrategyArg(Strategy::ALL[0]); Strategy::ALL.len()];
    let mut k = 0;
    while k < v.len() {
        v[k] = StrategyArg(Strategy::ALL[k]);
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

/// `--path`: a path in mm (see [`spec::parse_path`]).
pub fn path(text: &str) -> Result<spec::OwnedPathSpec, SpecError> {
    spec::parse_path(text)
}

/// `--start x,y,heading`: mm, mm, degrees from the x-axis.
pub fn start(text: &str) -> Result<Pose, SpecError> {
    spec::parse_start(text)
}

/// A room `WIDTH,HEIGHT`, mm, both above zero.
pub fn room(text: &str) -> Result<(f32, f32), String> {
    let v = spec::numbers(text, 2, "WIDTH,HEIGHT (mm)").map_err(|e| e.to_string())?;
    if v[0] <= 0.0 || v[1] <= 0.0 {
        return Err("width and height must be above zero".into());
    }
    Ok((v[0], v[1]))
}

/// A duration in seconds, above 0 and at most a day.
pub fn seconds(text: &str) -> Result<f32, String> {
    let s: f32 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if s.is_finite() && s > 0.0 && s <= 86_400.0 {
        Ok(s)
    } else {
        Err(format!(
            "expected a duration above 0 and at most 86400 s, got {s}"
        ))
    }
}

/// A probability, 0 to 1.
pub fn probability(text: &str) -> Result<f32, String> {
    let p: f32 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number"))?;
    if (0.0..=1.0).contains(&p) {
        Ok(p)
    } else {
        Err(format!("{p} is not a probability (0 to 1)"))
    }
}

/// A time constant in seconds, 0 or more.
pub fn time_constant(text: &str) -> Result<f32, String> {
    let s: f32 = text
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if s.is_finite() && s >= 0.0 {
        Ok(s)
    } else {
        Err(format!("expected a time constant of 0 s or more, got {s}"))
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
        assert_eq!(names, ["inline", "table"]);
        assert_eq!(
            StrategyArg::from_str("table", false).unwrap(),
            StrategyArg(Strategy::Table)
        );
    }

    #[test]
    fn values_say_what_is_wrong() {
        assert!(room("0,5").unwrap_err().contains("above zero"));
        assert!(seconds("-1").unwrap_err().contains("above 0"));
        assert!(probability("1.5").unwrap_err().contains("probability"));
        assert!(time_constant("nan").unwrap_err().contains("0 s or more"));
        assert_eq!(room("4000,3000").unwrap(), (4000.0, 3000.0));
    }
}
