//! fuzzylite engines outside the fixed-point class, lowered by the table
//! strategy over integer codes, on an emulated ATmega328P: the generated C
//! of three of fuzzylite's examples (one input; two inputs and two outputs;
//! Takagi-Sugeno), built by `avr-gcc -Os -mmcu=atmega328p` with a driver
//! this test writes, and run in simavr through the harness
//! `tests/avr/harness.c` on a list of input codes (the corners and edges of
//! the code domain, the codes around every table node, seeded random
//! vectors). Every output must equal `Plan::eval` bit for bit, and every
//! evaluation must take the same number of cycles (the table strategy does
//! not branch on data). The same program linked with `tests/avr/ct_mul.S`
//! (constant-time versions of libgcc's signed 16 × 16 → 32-bit multiplies,
//! which finish early on a non-negative operand) measures the generated
//! code's own cycles apart from libgcc's. `cargo test -p fuzzy-tests --test
//! avr_engines -- --nocapture` prints the cycles, flash and RAM of each: the
//! section "fuzzylite engines on the ATmega328P" of docs/benchmarks.md
//! (scripts/bench.sh writes it from this test with `FUZZY_BENCH_OUT` set).

mod emu;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use emu::Spread;
use fuzzy_dsl::Format;
use fuzzy_dsl::ir::Carrier;
use fuzzy_targets::lower::{self, LowerOptions, Model, Plan, Rounding, Strategy};
use fuzzy_targets::names::c_snake;

const EXAMPLES: &str = "/usr/share/doc/fuzzylite/examples";

/// An engine of the examples and the options it is lowered with.
struct Case {
    /// Its path under the examples.
    path: &'static str,
    /// The default of every output (the examples' default is NaN).
    default: f64,
    /// The largest error allowed, else a hundredth of each output's range.
    tolerance: Option<f64>,
}

const CASES: [Case; 4] = [
    // No rule fires at either end of the range, and Power jumps there to
    // the default from about 0.75 (at 0) and about 0.25 (at 1): 0.5 halves
    // both jumps, which a table over codes cannot follow closer than about
    // half their size (0.75 leaves a jump of 0.5 and an error of 0.47 at
    // code 65534, above 0.3).
    Case {
        path: "mamdani/SimpleDimmer.fll",
        default: 0.5,
        tolerance: Some(0.3),
    },
    Case {
        path: "hybrid/tipper.fll",
        default: 0.0,
        tolerance: None,
    },
    Case {
        path: "takagi-sugeno/octave/heart_disease_risk.fll",
        default: 0.0,
        tolerance: None,
    },
    // Its byte input codes alone move the interpreter by up to 0.253 within
    // one code (the rounding term), so a table within 0.2 rather than 0.1
    // (a fiftieth of the output's range) adds less to the end-to-end bound
    // than the codes do.
    Case {
        path: "takagi-sugeno/octave/heart_disease_risk.fll",
        default: 0.0,
        tolerance: Some(0.2),
    },
];

/// The pseudo-random input vectors per engine.
const RANDOM: usize = 300;

/// The engine's plan by the table strategy.
fn plan(case: &Case) -> Plan {
    let file = Path::new(EXAMPLES).join(case.path);
    let source = std::fs::read_to_string(&file).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (install the Debian package `fuzzylite`)",
            file.display()
        )
    });
    let checked = Format::Fll.read(&source);
    let engine = checked.engine.unwrap_or_else(|| {
        panic!(
            "{}",
            checked
                .diagnostics
                .render(&file.display().to_string(), &source, false)
        )
    });
    let defaults = vec![Some(case.default); engine.outputs.len()];
    let m = Model::engine(&engine, &defaults)
        .unwrap_or_else(|e| panic!("{}: no model: {e}", case.path));
    let plan = lower::lower_model(
        &m,
        &LowerOptions {
            tolerance: case.tolerance,
            ..LowerOptions::default()
        },
    )
    .unwrap_or_else(|e| panic!("{}: not lowered: {e}", case.path));
    assert_eq!(plan.strategy, Strategy::Table, "{}", case.path);
    plan
}

/// splitmix64: a seeded, reproducible sequence.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `lo ..= hi`.
    fn in_range(&mut self, lo: i64, hi: i64) -> i64 {
        lo + (self.next() % (hi - lo + 1) as u64) as i64
    }
}

/// The input list of `plan`, in carrier units: every combination of the
/// interesting codes of each input (the carrier's ends, the domain's ends
/// and their neighbours, its middle), the codes around every table node
/// with the other inputs at their ends, then [`RANDOM`] vectors over the
/// carriers' whole ranges. Deterministic.
fn input_list(plan: &Plan) -> Vec<Vec<i64>> {
    let n = plan.inputs.len();
    let clamp = |k: usize, v: i64| {
        let c = plan.inputs[k].carrier;
        v.clamp(c.min(), c.max())
    };
    let edges: Vec<Vec<i64>> = (0..n)
        .map(|k| {
            let i = &plan.inputs[k];
            let mut v: Vec<i64> = [
                i.carrier.min(),
                i.lo - 1,
                i.lo,
                i.lo + 1,
                i.lo + (i.hi - i.lo) / 2,
                i.hi - 1,
                i.hi,
                i.hi + 1,
                i.carrier.max(),
            ]
            .into_iter()
            .map(|v| clamp(k, v))
            .collect();
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let nodes: Vec<Vec<i64>> = (0..n)
        .map(|k| {
            let axis = &plan.grid.as_ref().expect("a table plan has a grid").axes[k];
            let mut v: Vec<i64> = axis
                .nodes
                .iter()
                .flat_map(|&x| {
                    let c = x.round() as i64;
                    [c - 1, c, c + 1]
                })
                .map(|v| clamp(k, v))
                .collect();
            v.sort_unstable();
            v.dedup();
            v
        })
        .collect();
    let mut list: Vec<Vec<i64>> = vec![vec![]];
    for e in &edges {
        list = list
            .iter()
            .flat_map(|p| {
                e.iter().map(move |&v| {
                    let mut q = p.clone();
                    q.push(v);
                    q
                })
            })
            .collect();
    }
    for k in 0..n {
        for &v in &nodes[k] {
            let ends = [plan.inputs.iter().map(|i| i.lo).collect::<Vec<_>>(), {
                plan.inputs.iter().map(|i| i.hi).collect()
            }];
            for mut p in ends {
                p[k] = v;
                list.push(p);
            }
        }
    }
    let mut rng = Rng(0x005e_ed0f_a7e1);
    for _ in 0..RANDOM {
        list.push(
            plan.inputs
                .iter()
                .map(|i| rng.in_range(i.carrier.min(), i.carrier.max()))
                .collect(),
        );
    }
    list
}

/// The C type of a carrier.
fn cty(c: Carrier) -> String {
    let sign = if c.min() < 0 { "" } else { "u" };
    format!("{sign}int{}_t", c.bits())
}

/// A C literal of `v` in carrier `c`, valid on AVR (16-bit `int`).
fn lit(v: i64, c: Carrier) -> String {
    match (c.min() < 0, c.bits()) {
        (true, bits) if v == c.min() => format!("INT{bits}_MIN"),
        (true, 32) => format!("{v}L"),
        (true, _) => v.to_string(),
        (false, 32) => format!("{v}UL"),
        (false, _) => format!("{v}u"),
    }
}

/// The program-memory read of an element of a table of carrier `c`.
fn pgm_read(c: Carrier) -> &'static str {
    match c.bits() {
        8 => "pgm_read_byte",
        16 => "pgm_read_word",
        _ => "pgm_read_dword",
    }
}

/// The driver: evaluates every vector of `list` with `NAME_eval`, each
/// evaluation between two markers, and sends every output as
/// little-endian bytes of its carrier. The first interval has the same
/// volatile reads and writes and no evaluation: the markers' and the
/// copies' own cost.
fn driver(plan: &Plan, list: &[Vec<i64>]) -> String {
    let base = c_snake(&plan.name);
    let mut s = format!(
        "/* The AVR run of `{}` over {} input vectors (tests/tests/avr_engines.rs). */\n\
         #include <stdint.h>\n#include <avr/io.h>\n#include <avr/pgmspace.h>\n\n\
         #include \"{base}.h\"\n\n#define COUNT {}\n\n",
        plan.name,
        list.len(),
        list.len()
    );
    for (k, i) in plan.inputs.iter().enumerate() {
        s += &format!(
            "static const {} IN_{k}[COUNT] PROGMEM = {{\n",
            cty(i.carrier)
        );
        for chunk in list.chunks(12) {
            let row: Vec<String> = chunk.iter().map(|p| lit(p[k], i.carrier)).collect();
            s += &format!("    {},\n", row.join(", "));
        }
        s += "};\n";
        s += &format!("static volatile {} vin_{k};\n", cty(i.carrier));
    }
    for (o, out) in plan.outputs.iter().enumerate() {
        s += &format!("static volatile {} vout_{o};\n", cty(out.carrier));
    }
    s += "\nstatic void put(uint32_t v, uint8_t bytes)\n{\n    \
          for (uint8_t b = 0; b < bytes; b++) {\n        \
          GPIOR0 = (uint8_t)(v >> (8 * b));\n    }\n}\n\n";
    s += "int main(void)\n{\n";
    for k in 0..plan.inputs.len() {
        s += &format!("    vin_{k} = 0;\n");
    }
    s += "    GPIOR1 = 1;\n    {\n";
    for (k, i) in plan.inputs.iter().enumerate() {
        s += &format!("        {} a_{k} = vin_{k};\n", cty(i.carrier));
    }
    for (o, out) in plan.outputs.iter().enumerate() {
        s += &format!(
            "        vout_{o} = ({})a_{};\n",
            cty(out.carrier),
            o % plan.inputs.len()
        );
    }
    for k in plan.outputs.len()..plan.inputs.len() {
        s += &format!("        (void)a_{k};\n");
    }
    s += "    }\n    GPIOR1 = 2;\n    for (uint16_t k = 0; k < COUNT; k++) {\n";
    for (k, i) in plan.inputs.iter().enumerate() {
        s += &format!(
            "        vin_{k} = ({}){}(&IN_{k}[k]);\n",
            cty(i.carrier),
            pgm_read(i.carrier)
        );
    }
    s += &format!("        GPIOR1 = 1;\n        {base}_inputs x;\n");
    for (k, i) in plan.inputs.iter().enumerate() {
        s += &format!("        x.{} = vin_{k};\n", c_snake(&i.name));
    }
    s += &format!("        {base}_outputs y = {base}_eval(x);\n");
    for (o, out) in plan.outputs.iter().enumerate() {
        s += &format!("        vout_{o} = y.{};\n", c_snake(&out.name));
    }
    s += "        GPIOR1 = 2;\n";
    for (o, out) in plan.outputs.iter().enumerate() {
        s += &format!(
            "        put((uint32_t)vout_{o}, {});\n",
            out.carrier.bits() / 8
        );
    }
    s + "    }\n    GPIOR2 = 0;\n    for (;;) {\n    }\n}\n"
}

/// The compiler's flags for every AVR build here.
const AVR_FLAGS: [&str; 8] = [
    "-mmcu=atmega328p",
    "-Os",
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Werror",
    "-pedantic",
    "-I",
];

fn avr_gcc(dir: &Path, args: &[&Path]) {
    let avr = emu::tool("avr-gcc", "gcc-avr avr-libc");
    let out = Command::new(avr)
        .args(AVR_FLAGS)
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "avr-gcc {args:?} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Builds the controller's object and the program into `dir`: the object
/// file (measured), the ELF, and the ELF with `tests/avr/ct_mul.S` linked
/// in place of libgcc's signed multiplies.
fn build(
    plan: &Plan,
    list: &[Vec<i64>],
    dir: &Path,
    source_file: &str,
) -> (PathBuf, PathBuf, PathBuf) {
    let files = fuzzy_targets::c::emit(plan, source_file);
    std::fs::write(dir.join(&files.header_name), &files.header).unwrap();
    let source = dir.join(&files.source_name);
    std::fs::write(&source, &files.source).unwrap();
    let main = dir.join("engine_main.c");
    std::fs::write(&main, driver(plan, list)).unwrap();
    let object = source.with_extension("o");
    avr_gcc(dir, &[Path::new("-c"), Path::new("-o"), &object, &source]);
    let elf = dir.join("engine.elf");
    avr_gcc(dir, &[Path::new("-o"), &elf, &main, &object]);
    let elf_ct = dir.join("engine-ct.elf");
    let ct = emu::root().join("tests/avr/ct_mul.S");
    avr_gcc(dir, &[Path::new("-o"), &elf_ct, &main, &object, &ct]);
    (object, elf, elf_ct)
}

/// Per vector, the outputs and the cycles (the empty interval subtracted).
fn parse(plan: &Plan, text: &str, count: usize) -> Vec<(Vec<i64>, u64)> {
    let mut cycles = Vec::new();
    let mut bytes = Vec::new();
    for l in text.lines() {
        if let Some(c) = l.strip_prefix("cycles ") {
            cycles.push(c.parse::<u64>().unwrap());
        } else if let Some(b) = l.strip_prefix("out ") {
            bytes.push(b.parse::<u8>().unwrap());
        }
    }
    assert_eq!(cycles.len(), count + 1, "intervals in:\n{text}");
    let per: usize = plan
        .outputs
        .iter()
        .map(|o| o.carrier.bits() as usize / 8)
        .sum();
    assert_eq!(bytes.len(), count * per, "output bytes");
    let empty = cycles[0];
    bytes
        .chunks(per)
        .zip(&cycles[1..])
        .map(|(b, &c)| {
            let mut at = 0;
            let outs = plan
                .outputs
                .iter()
                .map(|o| {
                    let n = o.carrier.bits() as usize / 8;
                    let mut raw = [0u8; 8];
                    raw[..n].copy_from_slice(&b[at..at + n]);
                    at += n;
                    let u = u64::from_le_bytes(raw) as i64;
                    let bits = o.carrier.bits();
                    if o.carrier.min() < 0 {
                        (u << (64 - bits)) >> (64 - bits)
                    } else {
                        u
                    }
                })
                .collect();
            (outs, c - empty)
        })
        .collect()
}

/// The routines `object` calls (its `R_AVR_CALL` relocations), one per
/// call site, sorted.
fn libgcc_calls(object: &Path) -> Vec<String> {
    let objdump = emu::tool("avr-objdump", "binutils-avr");
    let out = Command::new(objdump)
        .arg("-dr")
        .arg(object)
        .output()
        .unwrap();
    assert!(out.status.success(), "avr-objdump {}", object.display());
    let mut calls: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.contains("R_AVR_CALL"))
        .filter_map(|l| l.split_whitespace().last().map(str::to_string))
        .collect();
    calls.sort();
    calls
}

/// `calls` (sorted) as `name ×count, …`.
fn counted(calls: &[String]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut k = 0;
    while k < calls.len() {
        let n = calls[k..].iter().take_while(|c| **c == calls[k]).count();
        out.push(format!("`{}` ×{n}", calls[k]));
        k += n;
    }
    if out.is_empty() {
        "nothing".to_string()
    } else {
        out.join(", ")
    }
}

/// What one engine measured.
struct Row {
    name: String,
    inputs: usize,
    outputs: usize,
    vectors: usize,
    cycles: Spread,
    flash: u64,
    ram: u64,
    table_bytes: usize,
    /// The entry types of its tables, e.g. "u8 and u16".
    entry_types: String,
    bounds: Vec<f64>,
    /// The proven rounding term per output: how far the interpreter moves
    /// within one input code.
    rounding: Vec<f64>,
    /// The vectors where the AVR and `Plan::eval` differ, one line each.
    mismatches: Vec<String>,
    /// Why the cycles are not constant, if they are not.
    not_constant: Option<String>,
    /// The routines the controller's object calls, one per call site.
    calls: Vec<String>,
    /// Cycles per evaluation with `tests/avr/ct_mul.S` linked in.
    ct_cycles: Spread,
}

fn measure(k: usize, case: &Case, harness: &Path, dir: &Path) -> Row {
    let plan = plan(case);
    let list = input_list(&plan);
    let sub = dir.join(format!("{}-{k}", c_snake(&plan.name)));
    std::fs::create_dir_all(&sub).unwrap();
    let file = Path::new(case.path).file_name().unwrap().to_str().unwrap();
    let (object, elf, elf_ct) = build(&plan, &list, &sub, file);
    let mut mismatches = Vec::new();
    let mut spreads = Vec::new();
    for (elf, what) in [(&elf, "AVR"), (&elf_ct, "AVR with tests/avr/ct_mul.S")] {
        let (code, text) = emu::avr::run(harness, elf);
        assert_eq!(code, 0, "{}: harness exit code; output:\n{text}", case.path);
        let runs = parse(&plan, &text, list.len());
        for (p, (got, _)) in list.iter().zip(&runs) {
            let want = plan.eval(p);
            if *got != want {
                mismatches.push(format!("  codes {p:?}: {what} {got:?}, plan {want:?}"));
            }
        }
        let counts: Vec<u64> = runs.iter().map(|&(_, c)| c).collect();
        spreads.push(Spread::of(&counts));
    }
    let (cycles, ct_cycles) = (spreads[0], spreads[1]);
    let calls = libgcc_calls(&object);
    let mut not_constant = None;
    if !cycles.is_constant() {
        not_constant = Some(format!(
            "{}: cycles per evaluation are not constant: {cycles}; {} at codes {:?}, {} at \
             codes {:?} (the object calls {}; libgcc's `__usmulhisi3` and `__mulhisi3` finish \
             3 cycles earlier when their signed operand is not negative)",
            case.path,
            cycles.min,
            list[cycles.min_at],
            cycles.max,
            list[cycles.max_at],
            counted(&calls)
        ));
    }
    let size = emu::avr::size(&object);
    Row {
        name: match case.tolerance {
            Some(t) => format!("{} at tolerance {t}", plan.name),
            None => format!("{} at its default tolerance", plan.name),
        },
        inputs: plan.inputs.len(),
        outputs: plan.outputs.len(),
        vectors: list.len(),
        cycles,
        flash: size.flash(),
        ram: size.ram(),
        table_bytes: plan.table_bytes(),
        entry_types: {
            let mut tys: Vec<&str> = plan.program.tables.iter().map(|t| t.ty.name()).collect();
            tys.sort_unstable();
            tys.dedup();
            tys.join(" and ")
        },
        bounds: plan.bound.errors.iter().map(|e| e.max).collect(),
        rounding: match &plan.bound.rounding {
            Some(Rounding::Proven { max, .. }) => max.clone(),
            other => panic!("{}: no proven rounding term: {other:?}", case.path),
        },
        mismatches,
        not_constant,
        calls,
        ct_cycles,
    }
}

/// Every engine measured, once per test process.
fn rows() -> &'static [Row] {
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("fuzzy-avr-engines-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let harness = emu::avr::harness(&dir);
        let rows: Vec<Row> = std::thread::scope(|s| {
            let handles: Vec<_> = CASES
                .iter()
                .enumerate()
                .map(|(k, case)| {
                    let (harness, dir) = (&harness, &dir);
                    s.spawn(move || measure(k, case, harness, dir))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        });
        let _ = std::fs::remove_dir_all(&dir);
        rows
    })
}

/// SimpleDimmer with the default 0.75 cannot meet the tolerance 0.3: the
/// jump to the default at the top of the range is 0.5 (why its case takes
/// 0.5).
#[test]
fn simple_dimmer_with_the_default_0_75_misses_the_tolerance_0_3() {
    let case = Case {
        default: 0.75,
        ..CASES[0]
    };
    let file = Path::new(EXAMPLES).join(case.path);
    let source = std::fs::read_to_string(&file).unwrap();
    let engine = Format::Fll.read(&source).engine.unwrap();
    let m = Model::engine(&engine, &[Some(case.default)]).unwrap();
    let err = lower::lower_model(
        &m,
        &LowerOptions {
            tolerance: case.tolerance,
            ..LowerOptions::default()
        },
    )
    .expect_err("SimpleDimmer with the default 0.75 met the tolerance 0.3: take 0.75 in CASES");
    let text = err.to_string();
    assert!(
        text.contains("above its tolerance 0.3") && text.contains("[65534]"),
        "{text}"
    );
}

/// The options of `case`, as `fuzzyc build` takes them.
fn options(case: &Case) -> String {
    let mut o = format!("`--default {}`", case.default);
    if let Some(t) = case.tolerance {
        o += &format!(" `--tolerance {t}`");
    }
    o
}

/// The section of docs/benchmarks.md on these engines.
fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "### fuzzylite engines on the ATmega328P (table strategy)\n\n\
         Three of fuzzylite's examples (one at two tolerances), outside the fixed-point class, \
         lowered by the table \
         strategy over integer codes (`Model::engine`, `lower::lower_model`), the generated C \
         built with `avr-gcc -mmcu=atmega328p -Os -std=c99 -Wall -Wextra -Werror -pedantic` and \
         run in simavr as above, the call and return included, an empty interval subtracted. \
         Measured by `cargo test -p fuzzy-tests --test avr_engines -- --nocapture` \
         (`tests/tests/avr_engines.rs`). Every output equals `Plan::eval` bit for bit on every \
         vector: every combination of the carriers' and the domain's ends, their neighbours and \
         the middle, the codes around every table node, and ",
    );
    s += &format!("{RANDOM} seeded random vectors.\n\n");
    s += &format!(
        "| engine | options | inputs | outputs | vectors | cycles min | cycles max | \
         flash: code + tables (bytes) | RAM: data + bss (bytes) | table bytes | stated bound \
         per output: at the codes + rounding a real input | ≤ {GOAL_CYCLES} cycles, constant \
         time, ≤ 1 KiB |\n"
    );
    s += "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n";
    for (r, case) in rows.iter().zip(&CASES) {
        let bounds: Vec<String> = r
            .bounds
            .iter()
            .zip(&r.rounding)
            .map(|(b, q)| format!("{b:.4} + {q:.4}"))
            .collect();
        let missed = missed(r);
        s += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            case.path,
            options(case),
            r.inputs,
            r.outputs,
            r.vectors,
            r.cycles.min,
            r.cycles.max,
            r.flash,
            r.ram,
            r.table_bytes,
            bounds.join(", "),
            if missed.is_empty() {
                "yes".to_string()
            } else {
                format!("**no** ({})", missed.join(", "))
            }
        );
    }
    s += "\nSimpleDimmer's default is 0.5, not 0.75: no rule fires at either end of its range, \
          where Power jumps to the default from about 0.75 (at 0) and about 0.25 (at 1); with \
          `--default 0.75` the compiler refuses `--tolerance 0.3` (an error of 0.4667 at code \
          65534), and 0.5 halves both jumps. ";
    s += "The stated bound is the compiler's worst case over every integer input, in the \
          output's units, plus its proven term for rounding a real input to its code. \
          heart_disease_risk is shown at its default tolerance (a hundredth of its output's \
          range, 0.1) and at 0.2: its byte codes alone cost the rounding term shown, so the \
          coarser table adds less to the end-to-end bound than the codes do. ";
    let (met, not): (Vec<&Row>, Vec<&Row>) = rows.iter().partition(|r| missed(r).is_empty());
    let names = |v: &[&Row]| -> String {
        v.iter()
            .map(|r| r.name.clone())
            .collect::<Vec<_>>()
            .join(", ")
    };
    s += &format!(
        "The goal \"≤ {GOAL_CYCLES} cycles, constant time, ≤ 1 KiB\" is met by {}; not by {}.",
        if met.is_empty() {
            "none".to_string()
        } else {
            names(&met)
        },
        if not.is_empty() {
            "none".to_string()
        } else {
            names(&not)
        }
    );
    for r in &not {
        s += &format!(" {}: {}", r.name, missed(r).join(", "));
        if r.table_bytes as u64 > GOAL_FLASH {
            s += &format!(
                " (its tables alone are {} bytes of {} entries)",
                r.table_bytes, r.entry_types
            );
        }
        if !r.cycles.is_constant() {
            s += &format!(
                "; its cycles vary by {} because the object calls {}, and libgcc's \
                 `__usmulhisi3` and `__mulhisi3` (16 × 16 → 32-bit multiplies with a signed \
                 operand) finish 3 cycles earlier when that operand is not negative; with \
                 constant-time replacements of both linked in (`tests/avr/ct_mul.S`, the same \
                 outputs) it takes {}",
                r.cycles.max - r.cycles.min,
                counted(&r.calls),
                if r.ct_cycles.is_constant() {
                    format!("{} cycles on every vector", r.ct_cycles.min)
                } else {
                    format!("{} cycles", r.ct_cycles)
                }
            );
        }
        s += ".";
    }
    s += "\n\nFor scale, quoted in the issue and not measured here: eFLL 1.5.1 (the Arduino \
          fuzzy library) needs 25,928–132,402 cycles, 10,176 B of flash and 1,161 B of heap for \
          the paper's 3×3 Mamdani-equivalent controller on the same chip.\n";
    s
}

/// The parts of the goal `r` misses.
fn missed(r: &Row) -> Vec<&'static str> {
    let mut m = Vec::new();
    if r.cycles.max > GOAL_CYCLES {
        m.push("cycles");
    }
    if !r.cycles.is_constant() {
        m.push("not constant time");
    }
    if r.flash > GOAL_FLASH {
        m.push("flash");
    }
    m
}

/// The goal for a deployed engine on the ATmega328P.
const GOAL_CYCLES: u64 = 300;
/// The goal's flash for the controller, code and tables.
const GOAL_FLASH: u64 = 1024;

#[test]
fn fuzzylite_engines_on_the_atmega328p_equal_the_plan() {
    let rows = rows();
    let md = markdown(rows);
    println!("{md}");
    // scripts/bench.sh puts this section into docs/benchmarks.md.
    if let Some(out) = std::env::var_os("FUZZY_BENCH_OUT") {
        std::fs::write(Path::new(&out).join("avr-engines.md"), &md).unwrap();
    }
    for r in rows {
        assert!(
            r.mismatches.is_empty(),
            "{}: the AVR differs from Plan::eval on {} of {} vectors:\n{}",
            r.name,
            r.mismatches.len(),
            r.vectors,
            r.mismatches.join("\n")
        );
    }
}

/// The generated code's own cycles do not depend on the data: with libgcc's
/// signed multiplies replaced by constant-time ones, every engine takes the
/// same cycles on every vector.
#[test]
fn the_generated_code_has_no_data_dependent_cycles_of_its_own() {
    for r in rows() {
        assert!(
            r.ct_cycles.is_constant(),
            "{}: with tests/avr/ct_mul.S, cycles per evaluation {}",
            r.name,
            r.ct_cycles
        );
    }
}

/// The deployed program (libgcc as it is) takes the same cycles on every
/// vector.
#[test]
fn fuzzylite_engines_on_the_atmega328p_take_constant_time() {
    let rows = rows();
    let why: Vec<&str> = rows
        .iter()
        .filter_map(|r| r.not_constant.as_deref())
        .collect();
    assert!(why.is_empty(), "{}", why.join("\n"));
}
