//! Plan files: what lowering found by search and measurement, recorded next
//! to the `.fz` so that `fuzzy!` need not redo it on every build.
//!
//! Lowering a controller is cheap; two parts of it are not: the table
//! strategy's search for the density of fewest bytes that meets the
//! tolerance, and the measurement of the worst-case error against the
//! reference interpreter (for the paper's controller, 2,003,001 integer
//! inputs, for every candidate). A proc macro runs unoptimised inside rustc
//! on every rebuild of the calling crate, so `fuzzy!` reads those results
//! from a plan file when it holds a matching entry: `p3dx.fz` →
//! `p3dx.plan` ([`path_for`]), written by [`prepare`] and [`PlanFile::render`].
//!
//! An entry is used only if
//! 1. its **key** — a hash of the source text, the effective
//!    [`LowerOptions`] and this crate's version ([`key`]) — equals the one of
//!    the build, and
//! 2. the program lowered with the entry's recorded choices (the table
//!    density and entry formats) has the entry's **program fingerprint** ([`fingerprint`], a
//!    hash of the exact [`crate::lower::Program`] and the input domain the
//!    bound was measured over).
//!
//! Only then is the recorded bound stated for that program; otherwise
//! [`lower()`] falls back to the full search and measurement (correct, just
//! slow), so a bound is never stated for a program other than the one
//! measured. Hashes are FNV-1a 128 ([`fnv1a128`]), written out here, stable
//! across Rust releases.
//!
//! The file is plain text, one entry per strategy and options, in a fixed
//! order and with one fact per line so that a change shows as a small diff:
//!
//! ```text
//! [p3dx table]
//! options = strategy table, density search, entries search, tolerance declared, …
//! key = 0x…
//! program = 0x…
//! density = 6
//! entries = u8 offset 99 shift 0, u8 offset 100 shift 0
//! summary = table: …
//! method = exhaustive
//! points = 2003001
//! error v_l = 4.9 at 120 -30
//! error v_r = 4.9 at -120 30
//! ```

use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use fuzzy_dsl::ir::{Controller, Strategy};

use crate::lower::table::{GridChoice, MAX_SHIFT, MIN_SHIFT};
use crate::lower::{
    self, Bound, EntryFormat, LowerError, LowerOptions, Method, OutputError, Plan, Ty,
};

/// The extension of plan files.
pub const EXTENSION: &str = "plan";

/// The plan file of a `.fz` file: the same path with [`EXTENSION`].
pub fn path_for(fz: &Path) -> PathBuf {
    fz.with_extension(EXTENSION)
}

/// FNV-1a with 128-bit state over `bytes`.
pub fn fnv1a128(bytes: &[u8]) -> u128 {
    const OFFSET: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    const PRIME: u128 = 0x0000_0000_0100_0000_0000_0000_0000_013b;
    bytes
        .iter()
        .fold(OFFSET, |h, &b| (h ^ b as u128).wrapping_mul(PRIME))
}

/// The options as a plan file writes them, with the strategy resolved
/// against the controller's own.
fn options_line(c: &Controller, opts: &LowerOptions) -> String {
    // Every field, so that a new one must be added here (and to the key).
    let LowerOptions {
        strategy,
        density,
        entries,
        grid,
        tolerance,
        max_exhaustive,
        samples,
        seed,
        max_work,
        measure: _,
        // Classic controllers only here, whose inputs are integers.
        rounding: _,
        prove,
        progress: _,
    } = opts;
    let strategy = strategy.or(c.strategy).unwrap_or(Strategy::Inline);
    let density = density.map_or("search".to_string(), |n| n.to_string());
    let entries = entries
        .as_deref()
        .map_or("search".to_string(), entries_text);
    let tolerance = tolerance.map_or("declared".to_string(), |t| format!("{t:?}"));
    // A grid given to the search; written only when given, like the work.
    let grid = grid.map_or(String::new(), |g| format!(", grid {}", g.text()));
    // The work limit decides between the exhaustive and the sampled bound;
    // written only when it is not the default, so that the keys of files
    // written before it existed still hold.
    let work = if *max_work == crate::lower::DEFAULT_MAX_WORK {
        String::new()
    } else {
        format!(", work up to {max_work}")
    };
    // Likewise a bound left sampled beyond the exhaustive limit.
    let sampled = if *prove { "" } else { ", sampled beyond" };
    format!(
        "strategy {}, density {density}, entries {entries}, tolerance {tolerance}, \
         exhaustive up to {max_exhaustive}, samples {samples}, seed {seed:#x}{grid}{work}{sampled}",
        strategy.name()
    )
}

/// The key of an entry: a hash of the source text, the effective options
/// and the version of this crate.
pub fn key(source: &str, c: &Controller, opts: &LowerOptions) -> u128 {
    let mut text = format!(
        "fuzzy-targets {}\n{}\n",
        env!("CARGO_PKG_VERSION"),
        options_line(c, opts)
    );
    text.push_str(source);
    fnv1a128(text.as_bytes())
}

/// The fingerprint of what a bound is measured on: the exact program and
/// the integer input domain.
pub fn fingerprint(plan: &Plan) -> u128 {
    let mut text = String::new();
    for i in &plan.inputs {
        let _ = writeln!(text, "input {:?} {} {}", i.carrier, i.lo, i.hi);
    }
    let _ = write!(text, "{:?}", plan.program);
    fnv1a128(text.as_bytes())
}

/// Entry formats as `u8 offset 99 shift 0, …`.
fn entries_text(e: &[EntryFormat]) -> String {
    let v: Vec<String> = e
        .iter()
        .map(|f| format!("{} offset {} shift {}", f.ty.name(), f.offset, f.shift))
        .collect();
    v.join(", ")
}

fn parse_entries(s: &str) -> Result<Vec<EntryFormat>, String> {
    const TYS: [Ty; 7] = [Ty::U8, Ty::I8, Ty::U16, Ty::I16, Ty::U32, Ty::I32, Ty::I64];
    s.split(',')
        .map(|f| {
            let bad = || format!("expected `TYPE offset N shift N`, found `{}`", f.trim());
            match f.split_whitespace().collect::<Vec<_>>()[..] {
                [ty, "offset", offset, "shift", shift] => Ok(EntryFormat {
                    ty: *TYS
                        .iter()
                        .find(|t| t.name() == ty)
                        .ok_or_else(|| format!("unknown entry type `{ty}`"))?,
                    offset: offset.parse().map_err(|_| bad())?,
                    shift: shift
                        .parse()
                        .ok()
                        .filter(|s| (MIN_SHIFT..=MAX_SHIFT).contains(s))
                        .ok_or_else(|| {
                            format!(
                                "expected a shift in {MIN_SHIFT} ..= {MAX_SHIFT}, found `{shift}`"
                            )
                        })?,
                }),
                _ => Err(bad()),
            }
        })
        .collect()
}

/// One recorded lowering: its choices and its measured bound.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The controller's name.
    pub controller: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The options, as [`key`] hashes them (for the reader).
    pub options: String,
    /// [`key`] of the source and options.
    pub key: u128,
    /// [`fingerprint`] of the measured plan.
    pub program: u128,
    /// The table density chosen (table strategy).
    pub density: Option<u32>,
    /// The entry format of each output's table (table strategy).
    pub entries: Option<Vec<EntryFormat>>,
    /// The grid's shape besides its density (table strategy; a file
    /// without it leaves it to the search, whose first candidate must then
    /// have the fingerprint).
    pub grid: Option<GridChoice>,
    /// The plan's one-line summary (for the reader).
    pub summary: String,
    /// The measured bound.
    pub bound: Bound,
    /// The output names, in order, for the bound's lines.
    pub outputs: Vec<String>,
}

impl Entry {
    /// The entry for `plan`, lowered from `source` with `opts`.
    pub fn of(source: &str, c: &Controller, opts: &LowerOptions, plan: &Plan) -> Entry {
        Entry {
            controller: c.name.clone(),
            strategy: plan.strategy,
            options: options_line(c, opts),
            key: key(source, c, opts),
            program: fingerprint(plan),
            density: plan.grid.as_ref().map(|g| g.density),
            entries: plan.grid.as_ref().map(|g| g.entries.clone()),
            grid: plan.grid.as_ref().map(|g| g.choice),
            summary: plan.summary.clone(),
            bound: plan.bound.clone(),
            outputs: plan.outputs.iter().map(|o| o.name.clone()).collect(),
        }
    }
}

/// The entries of a plan file.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanFile {
    /// In file order.
    pub entries: Vec<Entry>,
}

/// Why a plan file could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    /// The line (from 1).
    pub line: usize,
    /// What is wrong there.
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.message)
    }
}

impl std::error::Error for ParseError {}

/// The header every written plan file starts with.
const HEADER: &str = "\
# Plan file: the table density and the error bound found by lowering the
# controller of the .fz beside it, so that `fuzzy!` need not search and
# measure again. An entry is used only if its key (source text, options,
# compiler version) matches and the program lowered with its choices has
# its fingerprint; otherwise the macro computes everything itself.
";

impl PlanFile {
    /// The entry for `key` and `strategy`, if any.
    pub fn find(&self, key: u128, strategy: Strategy) -> Option<&Entry> {
        self.entries
            .iter()
            .find(|e| e.key == key && e.strategy == strategy)
    }

    /// The text of the file; [`PlanFile::parse`] reads it back.
    pub fn render(&self) -> String {
        let mut s = String::from(HEADER);
        for e in &self.entries {
            let _ = write!(
                s,
                "\n[{} {}]\noptions = {}\nkey = {:#034x}\nprogram = {:#034x}\ndensity = {}\n\
                 entries = {}\n",
                e.controller,
                e.strategy.name(),
                e.options,
                e.key,
                e.program,
                e.density.map_or("none".to_string(), |n| n.to_string()),
                e.entries
                    .as_deref()
                    .map_or("none".to_string(), entries_text),
            );
            if let Some(g) = e.grid {
                let _ = writeln!(s, "grid = {}", g.text());
            }
            let _ = writeln!(s, "summary = {}", e.summary);
            match e.bound.method {
                Method::None => s.push_str("method = none\n"),
                Method::Exhaustive => s.push_str("method = exhaustive\n"),
                Method::Proven {
                    boxes,
                    ref seen,
                    complete,
                } => {
                    let seen: Vec<String> = seen.iter().map(|e| format!("{e:?}")).collect();
                    let _ = writeln!(
                        s,
                        "method = proven, boxes {boxes}, complete {complete}, seen {}",
                        seen.join(" ")
                    );
                }
                Method::Sampled {
                    special,
                    random,
                    seed,
                } => {
                    let _ = writeln!(
                        s,
                        "method = sampled, special {special}, random {random}, seed {seed:#x}"
                    );
                }
            }
            let _ = writeln!(s, "points = {}", e.bound.points);
            for (name, err) in e.outputs.iter().zip(&e.bound.errors) {
                let at: Vec<String> = err.at.iter().map(i64::to_string).collect();
                let _ = writeln!(s, "error {name} = {:?} at {}", err.max, at.join(" "));
            }
        }
        s
    }

    /// Reads a plan file.
    pub fn parse(text: &str) -> Result<PlanFile, ParseError> {
        let mut entries: Vec<Entry> = vec![];
        // Which fields the current entry has had.
        let mut seen: Vec<&str> = vec![];
        let mut start = 0;
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let err = |m: String| ParseError { line, message: m };
            let l = raw.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            if let Some(head) = l.strip_prefix('[') {
                if let Some(e) = entries.last() {
                    complete(e, &seen, start)?;
                }
                let head = head
                    .strip_suffix(']')
                    .ok_or_else(|| err("an entry starts with `[controller strategy]`".into()))?;
                let (name, strategy) = head
                    .split_once(' ')
                    .ok_or_else(|| err("an entry starts with `[controller strategy]`".into()))?;
                entries.push(Entry {
                    controller: name.to_string(),
                    strategy: parse_strategy(strategy.trim()).map_err(err)?,
                    options: String::new(),
                    key: 0,
                    program: 0,
                    density: None,
                    entries: None,
                    grid: None,
                    summary: String::new(),
                    bound: Bound::default(),
                    outputs: vec![],
                });
                seen.clear();
                start = line;
                continue;
            }
            let e = entries
                .last_mut()
                .ok_or_else(|| err("a field before the first `[controller strategy]`".into()))?;
            let (field, value) = l
                .split_once('=')
                .ok_or_else(|| err(format!("expected `field = value`, found `{l}`")))?;
            let (field, value) = (field.trim(), value.trim());
            if let Some(name) = field.strip_prefix("error ") {
                let (max, at) = value
                    .split_once(" at")
                    .ok_or_else(|| err("expected `error NAME = MAX at X Y …`".into()))?;
                let max: f64 = max
                    .trim()
                    .parse()
                    .map_err(|_| err(format!("`{}` is not a number", max.trim())))?;
                if !max.is_finite() || max < 0.0 {
                    return Err(err(format!("the error {max} is not a finite magnitude")));
                }
                let at = at
                    .split_whitespace()
                    .map(|x| {
                        x.parse::<i64>()
                            .map_err(|_| err(format!("`{x}` is not an integer")))
                    })
                    .collect::<Result<Vec<_>, _>>()?;
                e.outputs.push(name.trim().to_string());
                e.bound.errors.push(OutputError { max, at });
                continue;
            }
            let known = [
                "options", "key", "program", "density", "entries", "grid", "summary", "method",
                "points",
            ];
            let Some(&f) = known.iter().find(|&&f| f == field) else {
                return Err(err(format!("unknown field `{field}`")));
            };
            if seen.contains(&f) {
                return Err(err(format!("`{f}` given twice")));
            }
            seen.push(f);
            match f {
                "options" => e.options = value.to_string(),
                "key" => e.key = parse_hash(value).map_err(err)?,
                "program" => e.program = parse_hash(value).map_err(err)?,
                "density" => {
                    e.density = match value {
                        "none" => None,
                        v => Some(
                            v.parse()
                                .map_err(|_| err(format!("`{v}` is not a density")))?,
                        ),
                    }
                }
                "entries" => {
                    e.entries = match value {
                        "none" => None,
                        v => Some(parse_entries(v).map_err(err)?),
                    }
                }
                "grid" => {
                    e.grid = Some(
                        GridChoice::parse(value)
                            .ok_or_else(|| err(format!("`{value}` is not a grid")))?,
                    )
                }
                "summary" => e.summary = value.to_string(),
                "method" => e.bound.method = parse_method(value).map_err(err)?,
                _ => {
                    e.bound.points = value
                        .parse()
                        .map_err(|_| err(format!("`{value}` is not a count")))?
                }
            }
        }
        if let Some(e) = entries.last() {
            complete(e, &seen, start)?;
        }
        Ok(PlanFile { entries })
    }
}

/// Fails unless the entry starting at `line` had every field.
fn complete(e: &Entry, seen: &[&str], line: usize) -> Result<(), ParseError> {
    for f in [
        "options", "key", "program", "density", "entries", "method", "points",
    ] {
        if !seen.contains(&f) {
            return Err(ParseError {
                line,
                message: format!(
                    "the entry `{} {}` has no `{f}`",
                    e.controller,
                    e.strategy.name()
                ),
            });
        }
    }
    Ok(())
}

fn parse_strategy(s: &str) -> Result<Strategy, String> {
    s.parse()
        .map_err(|e: fuzzy_dsl::ir::UnknownStrategy| e.to_string())
}

fn parse_hash(s: &str) -> Result<u128, String> {
    s.strip_prefix("0x")
        .and_then(|h| u128::from_str_radix(h, 16).ok())
        .ok_or_else(|| format!("`{s}` is not a hash (0x and 32 hex digits)"))
}

fn parse_u64(s: &str) -> Result<u64, String> {
    match s.strip_prefix("0x") {
        Some(h) => u64::from_str_radix(h, 16),
        None => s.parse(),
    }
    .map_err(|_| format!("`{s}` is not a count"))
}

fn parse_method(s: &str) -> Result<Method, String> {
    match s {
        "none" => Ok(Method::None),
        "exhaustive" => Ok(Method::Exhaustive),
        _ if s.starts_with("proven, boxes ") => {
            let bad = || {
                format!("expected `proven, boxes N, complete true|false, seen E …`, found `{s}`")
            };
            let rest = &s["proven, boxes ".len()..];
            let (boxes, rest) = rest.split_once(", complete ").ok_or_else(bad)?;
            let (complete, seen) = rest.split_once(", seen").ok_or_else(bad)?;
            let complete = match complete {
                "true" => true,
                "false" => false,
                _ => return Err(bad()),
            };
            let seen = seen
                .split_whitespace()
                .map(|e| e.parse::<f64>().map_err(|_| bad()))
                .collect::<Result<Vec<f64>, String>>()?;
            Ok(Method::Proven {
                boxes: parse_u64(boxes)?,
                seen,
                complete,
            })
        }
        _ => {
            let rest = s
                .strip_prefix("sampled, special ")
                .ok_or_else(|| format!("unknown method `{s}`"))?;
            let bad = || format!("expected `sampled, special N, random N, seed 0x…`, found `{s}`");
            let (special, rest) = rest.split_once(", random ").ok_or_else(bad)?;
            let (random, seed) = rest.split_once(", seed ").ok_or_else(bad)?;
            Ok(Method::Sampled {
                special: parse_u64(special)?,
                random: parse_u64(random)?,
                seed: parse_u64(seed)?,
            })
        }
    }
}

/// Where a plan's bound comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// From the plan file's matching entry, for the very program it measured.
    Recorded,
    /// Computed here: there was no plan file.
    NoFile,
    /// Computed here: no entry has this key (source, options or version changed).
    NoEntry,
    /// Computed here: the entry's program fingerprint differs from the
    /// program its choices lower to now.
    ProgramChanged,
    /// Computed here: lowering with the entry's choices failed.
    ChoicesFailed(String),
}

/// Lowers `c` (checked from `source`) with `opts`, taking the search's
/// result and the measured bound from `file`'s matching entry when there is
/// one and it lowers to the very program it measured; else as
/// [`lower::lower`].
pub fn lower(
    source: &str,
    c: &Controller,
    opts: &LowerOptions,
    file: Option<&PlanFile>,
) -> Result<(Plan, Source), LowerError> {
    let strategy = opts.strategy.or(c.strategy).unwrap_or(Strategy::Inline);
    if strategy == Strategy::Auto {
        // Each strategy from its own entry, then the cheaper.
        let mut whys = vec![];
        let plan = lower::auto(|s| {
            let (p, w) = lower(
                source,
                c,
                &LowerOptions {
                    strategy: Some(s),
                    ..opts.clone()
                },
                file,
            )?;
            whys.push((s, w));
            Ok(p)
        })?;
        let why = whys
            .into_iter()
            .find(|(s, _)| *s == plan.strategy)
            .map_or(Source::NoFile, |(_, w)| w);
        return Ok((plan, why));
    }
    let why = match file.map(|f| f.find(key(source, c, opts), strategy)) {
        None => Source::NoFile,
        Some(None) => Source::NoEntry,
        Some(Some(e)) => {
            let quick = LowerOptions {
                strategy: Some(strategy),
                density: opts.density.or(e.density),
                entries: opts.entries.clone().or_else(|| e.entries.clone()),
                grid: opts.grid.or(e.grid),
                measure: false,
                ..opts.clone()
            };
            match lower::lower(c, &quick) {
                Ok(mut plan)
                    if fingerprint(&plan) == e.program
                        && plan.outputs.iter().map(|o| &o.name).eq(&e.outputs) =>
                {
                    plan.bound = e.bound.clone();
                    lower::check_tolerance(&plan)?;
                    return Ok((plan, Source::Recorded));
                }
                Ok(_) => Source::ProgramChanged,
                Err(err) => Source::ChoicesFailed(err.to_string()),
            }
        }
    };
    Ok((lower::lower(c, opts)?, why))
}

/// The plan file of `c` (checked from `source`): one entry per strategy it
/// can be lowered with, for the default options, fully searched and
/// measured. Fails only if neither strategy lowers.
pub fn prepare(source: &str, c: &Controller) -> Result<PlanFile, LowerError> {
    let mut entries = vec![];
    let mut first_err = None;
    for strategy in Strategy::ALL {
        let opts = LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        };
        match lower::lower(c, &opts) {
            Ok(plan) => entries.push(Entry::of(source, c, &opts, &plan)),
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    match (entries.is_empty(), first_err) {
        (true, Some(e)) => Err(e),
        _ => Ok(PlanFile { entries }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lower::table::Split;

    /// A small controller (one input, both strategies lower quickly).
    const STEER: &str = "controller steer {
        input x: i8 in -100 ..= 100 { Left = ramp(0, -100) Mid = tri(-100, 0, 100) Right = ramp(0, 100) }
        output turn: i16 deg/s { Hard = -60 Zero = 0 Soft = 60 }
        default turn = 0;
        tolerance = 2.0;
        rules turn by x { Left: Soft  Mid: Zero  Right: Hard }
    }";

    fn check(source: &str) -> Controller {
        fuzzy_dsl::compile(source)
            .controller
            .expect("a valid controller")
    }

    fn with(strategy: Strategy) -> LowerOptions {
        LowerOptions {
            strategy: Some(strategy),
            ..LowerOptions::default()
        }
    }

    #[test]
    fn fnv1a128_known_values() {
        // The FNV reference vectors: the offset basis for no bytes, and "a".
        assert_eq!(fnv1a128(b""), 0x6c62272e07bb014262b821756295c58d);
        assert_eq!(fnv1a128(b"a"), 0xd228cb696f1a8caf78912b704e4a8964);
    }

    #[test]
    fn written_file_parses_back() {
        let c = check(STEER);
        let mut file = prepare(STEER, &c).unwrap();
        assert_eq!(file.entries.len(), 2);
        assert_eq!(PlanFile::parse(&file.render()).unwrap(), file);
        // A sampled bound too.
        file.entries[0].bound.method = Method::Sampled {
            special: 123,
            random: 1 << 20,
            seed: 0x5eed_f00d,
        };
        file.entries[0].bound.errors[0].max = 0.1 + 0.2;
        assert_eq!(PlanFile::parse(&file.render()).unwrap(), file);
        // And a proven one, with the errors seen.
        file.entries[0].bound.method = Method::Proven {
            boxes: 4096,
            seen: vec![0.1 + 0.2],
            complete: false,
        };
        let text = file.render();
        assert!(
            text.contains("method = proven, boxes 4096, complete false, seen 0.30000000000000004")
        );
        assert_eq!(PlanFile::parse(&text).unwrap(), file);
    }

    #[test]
    fn matching_entry_is_used() {
        let c = check(STEER);
        let mut file = prepare(STEER, &c).unwrap();
        for s in [Strategy::Inline, Strategy::Table] {
            let full = lower::lower(&c, &with(s)).unwrap();
            let (plan, source) = lower(STEER, &c, &with(s), Some(&file)).unwrap();
            assert_eq!(source, Source::Recorded, "{s:?}");
            assert_eq!(plan, full, "{s:?}: the recorded plan is the measured one");
        }
        // The stated bound is the recorded one, not measured again.
        let e = file
            .entries
            .iter_mut()
            .find(|e| e.strategy == Strategy::Table)
            .unwrap();
        e.bound.errors[0].max = 0.125;
        let (plan, source) = lower(STEER, &c, &with(Strategy::Table), Some(&file)).unwrap();
        assert_eq!(source, Source::Recorded);
        assert_eq!(plan.bound.errors[0].max, 0.125);
    }

    #[test]
    fn stale_entries_are_ignored() {
        let c = check(STEER);
        let file = prepare(STEER, &c).unwrap();
        let s = Strategy::Table;
        let full = lower::lower(&c, &with(s)).unwrap();

        // The source edited (even where it changes nothing).
        let edited = STEER.replace("tolerance = 2.0;", "tolerance = 2.0; ");
        let (plan, source) = lower(&edited, &c, &with(s), Some(&file)).unwrap();
        assert_eq!(source, Source::NoEntry);
        assert_eq!(plan, full);

        // The options changed.
        let opts = LowerOptions {
            tolerance: Some(3.0),
            ..with(s)
        };
        let (plan, source) = lower(STEER, &c, &opts, Some(&file)).unwrap();
        assert_eq!(source, Source::NoEntry);
        assert_eq!(plan, lower::lower(&c, &opts).unwrap());

        // The program changed: another fingerprint, or another density.
        let mut other = file.clone();
        other.entries.iter_mut().for_each(|e| e.program ^= 1);
        let (plan, source) = lower(STEER, &c, &with(s), Some(&other)).unwrap();
        assert_eq!(source, Source::ProgramChanged);
        assert_eq!(plan, full);
        // (Every cell of STEER's surface is affine, so a density alone
        // changes nothing: every cell at the doubled density does.)
        let mut other = file.clone();
        for e in other.entries.iter_mut().filter(|e| e.strategy == s) {
            e.density = Some(e.density.unwrap() * 2);
            e.grid = Some(GridChoice {
                affine: false,
                split: Split::Chosen,
            });
        }
        let (plan, source) = lower(STEER, &c, &with(s), Some(&other)).unwrap();
        assert_eq!(source, Source::ProgramChanged);
        assert_eq!(plan, full);

        // Other entry formats.
        let mut other = file.clone();
        for e in other.entries.iter_mut().filter(|e| e.strategy == s) {
            e.entries.as_mut().unwrap()[0].ty = Ty::I64;
        }
        let (plan, source) = lower(STEER, &c, &with(s), Some(&other)).unwrap();
        assert!(matches!(source, Source::ChoicesFailed(_)), "{source:?}");
        assert_eq!(plan, full);

        // A recorded choice that no longer lowers.
        let mut other = file.clone();
        for e in other.entries.iter_mut().filter(|e| e.strategy == s) {
            e.density = Some(9);
        }
        let (plan, source) = lower(STEER, &c, &with(s), Some(&other)).unwrap();
        assert!(matches!(source, Source::ChoicesFailed(_)), "{source:?}");
        assert_eq!(plan, full);

        // No file at all.
        let (plan, source) = lower(STEER, &c, &with(s), None).unwrap();
        assert_eq!(source, Source::NoFile);
        assert_eq!(plan, full);
    }

    #[test]
    fn another_version_changes_the_key() {
        let c = check(STEER);
        let k = key(STEER, &c, &with(Strategy::Inline));
        assert_ne!(k, key(STEER, &c, &with(Strategy::Table)));
        // The version is part of the hashed text.
        let text = format!(
            "fuzzy-targets {}\n{}\n{STEER}",
            env!("CARGO_PKG_VERSION"),
            options_line(&c, &with(Strategy::Inline))
        );
        assert_eq!(k, fnv1a128(text.as_bytes()));
        assert_ne!(
            k,
            fnv1a128(
                text.replacen("fuzzy-targets ", "fuzzy-targets 9", 1)
                    .as_bytes()
            )
        );
    }

    #[test]
    fn bad_files_are_errors_with_a_line() {
        let cases = [
            ("key = 0x1\n", 1, "before the first"),
            ("[steer]\n", 1, "[controller strategy]"),
            ("[steer fast]\n", 1, "unknown strategy"),
            ("[steer inline]\nkey 0x1\n", 2, "field = value"),
            ("[steer inline]\nkey = 12\n", 2, "not a hash"),
            ("[steer inline]\nspeed = 1\n", 2, "unknown field"),
            ("[steer inline]\npoints = 1\npoints = 2\n", 3, "twice"),
            ("[steer inline]\nerror v = x at 1\n", 2, "not a number"),
            ("[steer inline]\nerror v = NaN at 1\n", 2, "finite"),
            (
                "[steer inline]\nerror v = 1.0 at 1 y\n",
                2,
                "not an integer",
            ),
            ("[steer inline]\nmethod = guessed\n", 2, "unknown method"),
            (
                "[steer inline]\nentries = u7 offset 1 shift 0\n",
                2,
                "unknown entry type",
            ),
            (
                "[steer inline]\nentries = u8 offset 1\n",
                2,
                "TYPE offset N shift N",
            ),
            (
                "[steer inline]\nmethod = sampled, special 1\n",
                2,
                "expected",
            ),
            ("[steer inline]\npoints = 3\n", 1, "has no `options`"),
        ];
        for (text, line, message) in cases {
            let e = PlanFile::parse(text).unwrap_err();
            assert_eq!(e.line, line, "{text:?}: {e}");
            assert!(e.message.contains(message), "{text:?}: {e}");
        }
    }

    #[test]
    fn damaged_files_never_panic() {
        let c = check(STEER);
        let text = prepare(STEER, &c).unwrap().render();
        // Every prefix, and every line dropped or doubled.
        let mut n = 0;
        for end in (0..=text.len()).filter(|&k| text.is_char_boundary(k)) {
            let _ = PlanFile::parse(&text[..end]);
            n += 1;
        }
        let lines: Vec<&str> = text.lines().collect();
        for k in 0..lines.len() {
            let mut l = lines.clone();
            l.remove(k);
            let _ = PlanFile::parse(&l.join("\n"));
            l.insert(k, lines[k]);
            l.insert(k, lines[k]);
            let _ = PlanFile::parse(&l.join("\n"));
            n += 2;
        }
        assert!(n > text.len());
    }

    #[test]
    fn plan_path_is_beside_the_source() {
        assert_eq!(
            path_for(Path::new("examples/p3dx.fz")),
            Path::new("examples/p3dx.plan")
        );
    }
}
