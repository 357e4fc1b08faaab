//! Tests of the lowering against the interpreter.

use super::table::{MAX_DENSITY, MAX_NODES};
use super::*;

pub(crate) fn p3dx() -> Controller {
    let src = include_str!("../../../examples/p3dx.fz");
    fuzzy_dsl::compile(src).controller.expect("p3dx checks")
}

pub(crate) fn compile(src: &str) -> Controller {
    let c = fuzzy_dsl::compile(src);
    c.controller.expect("test controller checks")
}

#[test]
fn inline_p3dx_exhaustive_within_half_unit() {
    let c = p3dx();
    let plan = lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Inline),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert_eq!(plan.bound.points, 2001 * 1001);
    println!(
        "inline p3dx: {:?} {} ops: {}",
        plan.bound,
        plan.summary,
        plan.ops()
    );
    assert!(plan.bound.max() <= 0.5 + TOLERANCE_SLACK);
    // Both weighted averages by 8 steps of restoring division: the
    // quotient, an offset in 0..=200 of the singletons, has 8 bits.
    assert_eq!(plan.ops().divs, 0);
    assert_eq!(plan.ops().div_steps, (2, 16));
    assert_eq!(plan.table_bytes(), 0);
}

#[test]
fn table_p3dx_meets_six_in_a_kib() {
    let c = p3dx();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        tolerance: Some(6.0),
        ..Default::default()
    };
    let plan = lower(&c, &opts).unwrap();
    println!(
        "table p3dx: {:?}\n{}\nops: {}\nbytes {}",
        plan.bound,
        plan.summary,
        plan.ops(),
        plan.table_bytes()
    );
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert!(plan.bound.max() <= 6.0);
    assert!(plan.table_bytes() <= 1024);
    assert_eq!(plan.ops().divs, 0);
    for (d, b, e, m) in table_tradeoff(&c, &[2, 4, 5, 6, 8, 16]).unwrap() {
        println!("density {d}: {b} bytes, max error {e:.3}");
        assert_eq!(m, Method::Exhaustive, "density {d}");
        assert!(e.is_finite() && b > 0, "density {d}");
    }
}

#[test]
fn sampled_method_finds_a_planted_worst_case() {
    let c = p3dx();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        density: Some(4),
        tolerance: Some(100.0),
        ..Default::default()
    };
    let mut plan = lower(&c, &opts).unwrap();
    // Plant a defect at one interior node of the first output's table.
    let t = plan
        .program
        .tables
        .iter()
        .position(|t| t.name == "V_L_TABLE")
        .unwrap();
    let mid = plan.program.tables[t].data.len() / 2 + 3;
    plan.program.tables[t].data[mid] += 60;
    let exhaustive = bound::measure(&Model::classic(&c).unwrap(), &plan, &[], &opts);
    assert_eq!(exhaustive.method, Method::Exhaustive);
    let grid = plan.grid.clone().unwrap();
    let extra: Vec<Vec<f64>> = grid.axes.iter().map(|a| a.nodes.clone()).collect();
    let sampled_opts = LowerOptions {
        max_exhaustive: 0,
        samples: 1000,
        prove: false,
        ..opts.clone()
    };
    let sampled = bound::measure(&Model::classic(&c).unwrap(), &plan, &extra, &sampled_opts);
    assert!(matches!(sampled.method, Method::Sampled { .. }));
    assert!(exhaustive.errors[0].max > 40.0, "{exhaustive:?}");
    assert!(
        (sampled.errors[0].max - exhaustive.errors[0].max).abs() < 1e-9,
        "{sampled:?} vs {exhaustive:?}"
    );
    assert!(sampled.points < exhaustive.points / 10);
}

const PRODUCT: &str = r#"
controller prod {
    input a: i16 in -300.0 ..= 300.0 { N = ramp(0.0, -120.0) Z = tri(-120.0, 0.0, 120.0) P = ramp(0.0, 120.0) }
    input b: i8 in -100.0 ..= 100.0 { N = ramp(10.0, -70.0) P = ramp(-70.0, 10.0) }
    output y: i16 { L = -40.0 M = 10.0 H = 75.0 }
    default y = 0.0;
    and = product;
    rules y by b, a {
           N  Z  P
        N: L  M  H
        P: M  H  L
    }
}
"#;

#[test]
fn product_over_strong_partitions_needs_no_division() {
    let c = compile(PRODUCT);
    assert!(c.inputs.iter().all(strong_partition));
    let plan = lower(&c, &LowerOptions::default()).unwrap();
    assert_eq!(plan.ops().divs, 0, "{}", plan.summary);
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert!(
        plan.bound.max() <= 0.5 + TOLERANCE_SLACK,
        "{:?}",
        plan.bound
    );
}

#[test]
fn default_where_no_rule_fires() {
    let c = compile(
        r#"
        controller gap {
            input x: i16 in -100.0 ..= 100.0 { L = tri(-90.0, -60.0, -30.0) H = tri(30.5, 60.0, 90.25) }
            output y: u8 { A = 20.0 B = 180.5 }
            default y = 7.0;
            tolerance = 0.6;
            rules y by x { L: A  H: B }
        }
    "#,
    );
    let plan = lower(&c, &LowerOptions::default()).unwrap();
    assert_eq!(plan.eval(&[0]), vec![7]);
    assert_eq!(plan.eval(&[-60]), vec![20]);
    assert_eq!(plan.eval(&[60]), vec![181]);
    assert!(plan.bound.max() <= 0.6, "{:?} {}", plan.bound, plan.summary);
    assert_eq!(plan.ops().divs, 0);
    assert_eq!(plan.ops().div_steps, (1, 8));
}

#[test]
fn one_input_table_and_too_many_inputs() {
    let c = compile(
        r#"
        controller one {
            input x: i16 in -500.0 ..= 500.0 { N = ramp(0.0, -200.0) Z = tri(-200.0, 0.0, 200.0) P = ramp(0.0, 200.0) }
            output y: i16 { L = -1000.0 H = 1000.0 M = 0.0 }
            default y = 0.0;
            tolerance = 2.0;
            rules y by x { N: L  Z: M  P: H }
        }
    "#,
    );
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        ..Default::default()
    };
    let plan = lower(&c, &opts).unwrap();
    assert!(plan.bound.max() <= 2.0);
    assert_eq!(plan.ops().reads, 2);
    let three = compile(
        r#"
        controller three {
            input a: i8 in 0.0 ..= 10.0 { L = ramp(10.0, 0.0) H = ramp(0.0, 10.0) }
            input b: i8 in 0.0 ..= 10.0 { L = ramp(10.0, 0.0) H = ramp(0.0, 10.0) }
            input c: i8 in 0.0 ..= 10.0 { L = ramp(10.0, 0.0) H = ramp(0.0, 10.0) }
            output y: i8 { L = 0.0 H = 10.0 }
            default y = 0.0;
            if a is L and b is L and c is L then y is L;
            if a is H then y is H;
        }
    "#,
    );
    let e = lower(&three, &opts).unwrap_err();
    assert_eq!(
        e,
        LowerError::Unsupported(Unsupported::TableInputs { inputs: 3 })
    );
    assert_eq!(
        e.to_string(),
        "unsupported: the table strategy takes 1 or 2 inputs, not 3"
    );
    assert!(lower(&three, &LowerOptions::default()).is_ok());
    // Auto takes the strategy that lowers: inline, saying why.
    let auto = LowerOptions {
        strategy: Some(Strategy::Auto),
        ..Default::default()
    };
    let plan = lower(&three, &auto).unwrap();
    assert_eq!(plan.strategy, Strategy::Inline);
    assert!(
        plan.summary.contains(
            "table: not available (unsupported: the table strategy takes 1 or 2 inputs, not 3)"
        ),
        "{}",
        plan.summary
    );
}

#[test]
fn auto_takes_the_table_of_the_paper_by_the_cost_model() {
    // Measured on the ATmega328P (docs/benchmarks.md): inline 1851-1875
    // cycles, table 249; the model ranks them alike.
    let c = p3dx();
    let with = |s| {
        lower(
            &c,
            &LowerOptions {
                strategy: Some(s),
                ..Default::default()
            },
        )
        .unwrap()
    };
    let (inline, table, auto) = (
        with(Strategy::Inline),
        with(Strategy::Table),
        with(Strategy::Auto),
    );
    assert!(table.program.cost() * 4 < inline.program.cost());
    assert_eq!(auto.strategy, Strategy::Table);
    assert_eq!(auto.program, table.program);
    assert_eq!(auto.bound, table.bound);
    assert!(
        auto.summary
            .starts_with("auto took table as the cheapest by the cost model"),
        "{}",
        auto.summary
    );
    assert!(
        auto.summary
            .contains(&format!("inline: ~{} cycles", inline.program.cost()))
    );
}

#[test]
fn a_coarse_table_fails_its_tolerance() {
    let c = p3dx();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        density: Some(2),
        tolerance: Some(6.0),
        ..Default::default()
    };
    match lower(&c, &opts) {
        Err(e) => {
            let LowerError::Tolerance {
                error,
                tolerance,
                at,
                method,
                ..
            } = &e
            else {
                panic!("expected a tolerance error, got {e:?}");
            };
            assert!(error > tolerance);
            assert_eq!(at.len(), 2);
            assert_eq!(*method, Method::Exhaustive);
            assert!(
                e.to_string()
                    .ends_with("above its tolerance 6 (exhaustive over every integer input)"),
                "{e}"
            );
        }
        Ok(p) => panic!("expected a tolerance error, got a plan: {}", p.summary),
    }
}

/// Every example under `examples/`, checked.
pub(crate) fn examples() -> Vec<(String, Controller)> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples");
    let mut out: Vec<(String, Controller)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "fz"))
        .map(|p| {
            let src = std::fs::read_to_string(&p).unwrap();
            (
                p.file_name().unwrap().to_string_lossy().into_owned(),
                compile(&src),
            )
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(out.len() >= 4);
    out
}

/// `op` with the operands of a commutative operation in order.
fn canonical(op: &Op) -> Op {
    let pair = |a: usize, b: usize| (a.min(b), a.max(b));
    match *op {
        Op::Add(a, b) => Op::Add(pair(a, b).0, pair(a, b).1),
        Op::Mul(a, b) => Op::Mul(pair(a, b).0, pair(a, b).1),
        Op::Min(a, b) => Op::Min(pair(a, b).0, pair(a, b).1),
        Op::Max(a, b) => Op::Max(pair(a, b).0, pair(a, b).1),
        Op::Xor(a, b) => Op::Xor(pair(a, b).0, pair(a, b).1),
        ref o => o.clone(),
    }
}

#[test]
fn no_value_is_computed_twice() {
    for (name, c) in examples() {
        // The table strategy takes one or two inputs.
        let strategies: &[Strategy] = if c.inputs.len() <= 2 {
            &[Strategy::Inline, Strategy::Table]
        } else {
            &[Strategy::Inline]
        };
        for &strategy in strategies {
            let opts = LowerOptions {
                strategy: Some(strategy),
                // Only the program matters here, not its bound.
                max_exhaustive: 0,
                samples: 0,
                tolerance: Some(1e9),
                ..Default::default()
            };
            let plan = lower(&c, &opts).unwrap();
            let mut seen = std::collections::HashMap::new();
            for (k, op) in plan.program.ops.iter().enumerate() {
                if let Some(j) = seen.insert(canonical(op), k) {
                    panic!("{name} {strategy:?}: v{k} = {op:?} is v{j} again");
                }
            }
            println!("{name} {strategy:?}: {}", plan.ops());
        }
    }
}

#[test]
fn the_builder_numbers_values() {
    let mut b = ops::Builder::new();
    let x = b.input(0, Ty::I16);
    let y = b.input(1, Ty::I16);
    assert_eq!(b.input(0, Ty::I16), x);
    let s = b.add(x, y);
    assert_eq!(b.add(x, y), s);
    assert_eq!(b.add(y, x), s, "addition commutes");
    let d = b.sub(x, y);
    assert_ne!(b.sub(y, x), d, "subtraction does not");
    assert_eq!(b.sub(x, y), d);
    let m = b.min(s, d);
    assert_eq!(b.min(d, s), m);
    assert_ne!(b.max(s, d), m);
    assert_eq!(b.c(7), b.c(7));
    let p = b.finish(vec![(m, Ty::I32)]).unwrap();
    // x, y, x + y, x - y, min: the repeated requests added nothing.
    assert_eq!(p.ops.len(), 5);
}

#[test]
fn errors_carry_what_failed() {
    let c = p3dx();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        density: Some(9),
        ..Default::default()
    };
    let e = lower(&c, &opts).unwrap_err();
    assert_eq!(
        e,
        LowerError::Unsupported(Unsupported::Density { density: 9 })
    );
    assert_eq!(
        e.to_string(),
        "unsupported: density 9 is neither a power of two nor one of \
         [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 64]"
    );

    // The builder names the value and its interval.
    let mut b = ops::Builder::new();
    let x = b.input(0, Ty::I16);
    let d = b.addc(x, 5);
    let q = b.div(x, d);
    assert_eq!(
        b.finish(vec![(q, Ty::I16)]),
        Err(Unprovable::Divisor {
            value: d,
            range: (-32763, 32772)
        })
    );
    let mut b = ops::Builder::new();
    let x = b.input(0, Ty::I16);
    let y = b.addc(x, 1);
    let err = b.finish(vec![(y, Ty::I16)]).unwrap_err();
    assert_eq!(
        err,
        Unprovable::Output {
            output: 0,
            range: (-32767, 32768),
            ty: Ty::I16
        }
    );
    let e = LowerError::unprovable(
        &c.outputs
            .iter()
            .map(|o| o.name.as_str())
            .collect::<Vec<_>>(),
        ops::Failed {
            why: err,
            during: None,
        },
    );
    assert_eq!(
        e.to_string(),
        "out of range: output `v_l` lies in -32767..=32768, beyond i16"
    );
    let mut b = ops::Builder::new();
    let x = b.input(0, Ty::I32);
    let big = b.c(i64::MAX / 4);
    let p = b.mul(x, big);
    match b.finish(vec![(p, Ty::I32)]) {
        Err(Unprovable::Wide { value, op, range }) => {
            assert_eq!(value, p);
            assert_eq!(op, Op::Mul(x, big));
            assert_eq!(range.1, i32::MAX as i128 * (i64::MAX / 4) as i128);
        }
        other => panic!("{other:?}"),
    }
}

/// One input `x` of `carrier` over `range` with terms `L`, `H`; one output
/// `y` of `out` over `orange` with singletons `A`, `B`.
fn two_terms(carrier: &str, range: &str, l: &str, h: &str, out: &str, orange: &str) -> String {
    let (a, b) = orange.split_once(" ..= ").expect("a range");
    format!(
        "controller t {{ input x: {carrier} in {range} {{ L = {l} H = {h} }} \
         output y: {out} in {orange} {{ A = {a} B = {b} }} default y = 0.0; \
         if x is L then y is A; if x is H then y is B; }}"
    )
}

#[test]
fn a_full_range_i32_output_gets_a_table() {
    let c = compile(&two_terms(
        "i16",
        "-100.0 ..= 100.0",
        "ramp(100.0, -100.0)",
        "ramp(-100.0, 100.0)",
        "i32",
        "-2147483648.0 ..= 2147483647.0",
    ));
    // It panicked indexing the (empty) entry formats.
    let rows = table_tradeoff(&c, &[2, 4, 8]).unwrap();
    assert_eq!(rows.len(), 3);
    let plan = lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Table),
            density: Some(4),
            // y is linear in x; the last node lies beyond the range's end,
            // where its entry is cut to i32::MAX, which costs a little there.
            tolerance: Some(1e-2 * 2f64.powi(32)),
            ..Default::default()
        },
    )
    .unwrap();
    let g = plan.grid.as_ref().unwrap();
    assert_eq!(g.entries[0].ty, Ty::I32);
    // The ends of the range, where the entries are the extremes of i32.
    let at = |x: i64| plan.eval(&[x])[0];
    assert_eq!(at(-100), i32::MIN as i64);
    assert!(at(100) <= i32::MAX as i64 && at(100) > i32::MAX as i64 / 100 * 99);
    assert!(at(0).abs() < 1 << 25, "{}", at(0));
}

#[test]
fn densities_outside_the_range_are_refused_before_any_work() {
    let c = p3dx();
    for n in [0, MAX_DENSITY + 1, u32::MAX] {
        let t = std::time::Instant::now();
        let opts = LowerOptions {
            strategy: Some(Strategy::Table),
            density: Some(n),
            ..Default::default()
        };
        let want = LowerError::Unsupported(Unsupported::DensityRange {
            density: n,
            max: MAX_DENSITY,
        });
        assert_eq!(lower(&c, &opts).unwrap_err(), want);
        assert_eq!(table_tradeoff(&c, &[n]).unwrap_err(), want);
        assert!(t.elapsed().as_secs() < 5, "{n}: {:?}", t.elapsed());
        assert!(want.to_string().contains("outside 1..=4096"), "{want}");
    }
    // A density within the range whose table has too many nodes: refused
    // by counting, not by laying out the grid.
    let err = table_tradeoff(&c, &[MAX_DENSITY]).unwrap_err();
    assert!(
        matches!(
            err,
            LowerError::Unsupported(Unsupported::TableNodes { max: MAX_NODES, .. })
        ),
        "{err}"
    );
}

#[test]
fn a_full_range_u32_input_maps_onto_its_table() {
    let c = compile(&two_terms(
        "u32",
        "0.0 ..= 4294967295.0",
        "ramp(4294967295.0, 0.0)",
        "ramp(0.0, 4294967295.0)",
        "i16",
        "0.0 ..= 100.0",
    ));
    let plan = lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Table),
            density: Some(2),
            tolerance: Some(1.0),
            ..Default::default()
        },
    )
    .unwrap();
    // It mapped every input to the first cell: 0 at the top end.
    let at = |x: i64| plan.eval(&[x])[0];
    assert_eq!(at(0), 0);
    assert_eq!(at(u32::MAX as i64), 100);
    assert_eq!(at(1 << 31), 50);
    assert!(plan.bound.max() <= 1.0, "{:?}", plan.bound);
}

/// One input of 32 triangles and 32 rules; with `second`, a second input
/// of 16 triangles and every pair of terms a rule.
fn many_terms(second: bool) -> Controller {
    let tri = |k: usize, w: f64| {
        let b = -1000.0 + k as f64 * w;
        format!("tri({:?}, {b:?}, {:?})", b - w, b + w)
    };
    let terms: Vec<String> = (0..32)
        .map(|k| format!("T{k} = {}", tri(k, 62.5)))
        .collect();
    let outs: Vec<String> = (0..32)
        .map(|k| format!("S{k} = {:?}", k as f64 * 3.0))
        .collect();
    let (z, rules) = if second {
        let u: Vec<String> = (0..16)
            .map(|k| format!("U{k} = {}", tri(k, 125.0)))
            .collect();
        let r: Vec<String> = (0..32)
            .flat_map(|k| {
                (0..16).map(move |j| {
                    format!("if x is T{k} and z is U{j} then y is S{};", (k + j) % 32)
                })
            })
            .collect();
        (
            format!("input z: i16 in -1000.0 ..= 1000.0 {{ {} }}", u.join(" ")),
            r,
        )
    } else {
        let r = (0..32)
            .map(|k| format!("if x is T{k} then y is S{k};"))
            .collect();
        (String::new(), r)
    };
    compile(&format!(
        "controller many {{ input x: i16 in -1000.0 ..= 1000.0 {{ {} }} {z} \
         output y: i16 in 0.0 ..= 100.0 {{ {} }} default y = 0.0; {} }}",
        terms.join(" "),
        outs.join(" "),
        rules.join(" ")
    ))
}

#[test]
fn a_table_search_beyond_the_work_limit_is_refused_before_it_starts() {
    // It took minutes: 14 densities of a 33×17-cell grid, 512 rules, and
    // the interpreter at 4·10⁶ points.
    let c = many_terms(true);
    let t = std::time::Instant::now();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        ..Default::default()
    };
    let err = lower(&c, &opts).unwrap_err();
    let LowerError::Cost(cost) = &err else {
        panic!("{err}")
    };
    assert!(matches!(cost.task, Task::TableSearch { .. }), "{err}");
    assert!(
        cost.steps > cost.limit && cost.limit == DEFAULT_MAX_WORK,
        "{err}"
    );
    assert!(t.elapsed().as_secs() < 2, "{:?}", t.elapsed());
    let msg = err.to_string();
    assert!(
        msg.contains("--density") && msg.contains("strategy = inline"),
        "{msg}"
    );
}

#[test]
fn the_work_limit_bounds_every_stage() {
    let c = many_terms(false);
    let tiny = |strategy| LowerOptions {
        strategy: Some(strategy),
        tolerance: Some(100.0),
        max_work: 3_000_000,
        ..Default::default()
    };
    // Inline: the exhaustive bound (2001 points, 661 steps each) fits; the sampled one
    // (over 10⁶ points) would not.
    let plan = lower(&c, &tiny(Strategy::Inline)).unwrap();
    assert_eq!(plan.bound.method, Method::Exhaustive);
    let sampled = LowerOptions {
        max_exhaustive: 0,
        ..tiny(Strategy::Inline)
    };
    let err = lower(&c, &sampled).unwrap_err();
    assert!(
        matches!(
            &err,
            LowerError::Cost(Cost {
                task: Task::SampledBound { .. },
                ..
            })
        ),
        "{err}"
    );
    // An exhaustive bound beyond the limit is measured by sampling instead
    // (its special points only, here), then proven with half of what is
    // left: the limit stops the refinement, and the bound says so.
    let exhaustive_too_dear = LowerOptions {
        max_work: 1_000_000,
        samples: 0,
        ..tiny(Strategy::Inline)
    };
    let plan = lower(&c, &exhaustive_too_dear).unwrap();
    assert!(
        matches!(
            plan.bound.method,
            Method::Proven {
                complete: false,
                ..
            }
        ),
        "{:?}",
        plan.bound
    );
    let unproven = LowerOptions {
        prove: false,
        ..exhaustive_too_dear
    };
    let plan = lower(&c, &unproven).unwrap();
    assert!(
        matches!(plan.bound.method, Method::Sampled { .. }),
        "{:?}",
        plan.bound
    );
    // The table search (14 densities, 6222 nodes of 98 steps): refused as a
    // whole before it starts.
    let table = LowerOptions {
        max_work: 300_000,
        ..tiny(Strategy::Table)
    };
    let err = lower(&c, &table).unwrap_err();
    assert!(
        matches!(
            &err,
            LowerError::Cost(Cost {
                task: Task::TableSearch { .. },
                ..
            })
        ),
        "{err}"
    );
}

#[test]
fn an_unprovable_intermediate_is_named_in_the_controller_s_words() {
    // What the builder was computing (the inline strategy names each term's
    // degree, rule's strength and output's sums as it builds them) goes into
    // the refusal; the op and its value numbers do not. It said
    // "Sub(1, 2) may exceed 64 bits".
    let c = compile(&two_terms(
        "i16",
        "-100.0 ..= 100.0",
        "ramp(100.0, -100.0)",
        "ramp(-100.0, 100.0)",
        "i16",
        "0.0 ..= 100.0",
    ));
    let mut b = ops::Builder::new();
    let x = b.input(0, Ty::I16);
    b.during("the degree of term `L` of input `x` (ramp(1e30, -1e30) over -100..=100)");
    let big = b.mulc(x, i64::MAX / 50);
    let sum = b.addc(big, i64::MAX / 2);
    let failed = b.finish_in_context(vec![(sum, Ty::I64)]).unwrap_err();
    let names: Vec<&str> = c.outputs.iter().map(|o| o.name.as_str()).collect();
    let err = LowerError::unprovable(&names, *failed);
    assert!(
        matches!(
            &err,
            LowerError::Overflow {
                during: Some(_),
                ..
            }
        ),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("in the degree of term `L` of input `x` (ramp(1e30, -1e30) over -100..=100)")
            && msg.contains("beyond 64 bits"),
        "{msg}"
    );
    assert!(!msg.contains("Add(") && !msg.contains(" v1"), "{msg}");
}

#[test]
fn a_full_range_i32_output_meets_half_a_unit_despite_f64_rounding() {
    // Exact rounding, but the interpreter's values near 2³¹ carry some 10⁻⁷
    // of f64 rounding: it was refused as "off by 0.5000, above 0.5".
    let c = compile(&two_terms(
        "i16",
        "-100.0 ..= 100.0",
        "ramp(100.0, -100.0)",
        "ramp(-100.0, 100.0)",
        "i32",
        "-2147483648.0 ..= 2147483647.0",
    ));
    let plan = lower(&c, &LowerOptions::default()).unwrap();
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert!(plan.bound.max() < 0.5 + 1e-6, "{:?}", plan.bound);
    assert_eq!(plan.eval(&[-100])[0], i32::MIN as i64);
    assert_eq!(plan.eval(&[100])[0], i32::MAX as i64);
}

#[test]
fn a_table_on_a_domain_of_2_24_points_is_chosen_and_traded_off_by_sampling_first() {
    // 4096 × 4096 integer inputs: too many reference values to keep, so
    // each candidate is screened at sampled points before any is measured
    // over every point, and the trade-off is sampled (and says so).
    let c = fuzzy_dsl::compile(
        "controller big {
            input a: u16 in 0.0 ..= 4095.0 { N = ramp(4095.0, 0.0) P = ramp(0.0, 4095.0) }
            input b: u16 in 0.0 ..= 4095.0 { N = ramp(4095.0, 0.0) P = ramp(0.0, 4095.0) }
            output y: i16 in -100.0 ..= 100.0 { L = -50.0 H = 50.0 }
            default y = 0.0;
            tolerance y = 0.5;
            rules y by a, b { N P N: L H P: H L }
        }",
    )
    .controller
    .expect("checks");
    let rows = table_tradeoff(&c, &[2, 4]).unwrap();
    assert_eq!(rows.len(), 2);
    for (d, _, e, m) in &rows {
        assert!(matches!(m, Method::Sampled { .. }), "density {d}: {m:?}");
        assert!(e.is_finite());
    }
    let plan = lower(
        &c,
        &LowerOptions {
            strategy: Some(Strategy::Table),
            tolerance: Some(40.0),
            ..Default::default()
        },
    )
    .unwrap();
    // The chosen candidate is the one measured over every point.
    assert_eq!(plan.bound.method, Method::Exhaustive);
    assert!(plan.bound.max() <= 40.0);
}

#[test]
fn sides_and_steps_far_beyond_the_domain_lower_inline() {
    // Breakpoints at ±1.8e19 and ±1e38 on an i16 input: the constants of the
    // sides once saturated i64 (refused as a 64-bit overflow, before that a
    // shift overflow panic), and a step's `t + 1` overflowed.
    for far in ["1e12", "1.8e19", "1e38"] {
        let src = format!(
            "controller w {{ input e: i16 in -100.0 ..= 100.0 {{ N = ramp(0.0, -{far}) \
             Z = tri(-{far}, 0.0, {far}) P = ramp(0.0, {far}) B = rect(-{far}, {far}) }} \
             output y: i16 in -100.0 ..= 100.0 {{ L = -50.0 M = 0.0 H = 50.0 }} default y = 0.0; \
             if e is N then y is L; if e is Z then y is M; if e is P then y is H; \
             if e is B then y is M; }}"
        );
        let c = fuzzy_dsl::compile(&src).controller.expect("checks");
        let plan = lower(
            &c,
            &LowerOptions {
                strategy: Some(Strategy::Inline),
                ..Default::default()
            },
        )
        .unwrap_or_else(|e| panic!("{far}: {e}"));
        assert_eq!(plan.bound.method, Method::Exhaustive);
        assert!(plan.bound.max() <= 0.5, "{far}: {}", plan.bound.max());
    }
}

#[test]
fn a_tiny_tolerance_prints_in_scientific_notation() {
    // It printed 0.000…0001 with some 300 zeros.
    let c = compile(&two_terms(
        "i16",
        "-100.0 ..= 100.0",
        "ramp(100.0, -100.0)",
        "ramp(-100.0, 100.0)",
        "i16",
        "0.0 ..= 100.0",
    ));
    let opts = LowerOptions {
        tolerance: Some(1e-300),
        ..Default::default()
    };
    let msg = lower(&c, &opts).unwrap_err().to_string();
    assert!(msg.contains("above its tolerance 1e-300 ("), "{msg}");
    assert!(msg.len() < 300, "{msg}");
}

#[test]
fn a_weighted_average_divides_in_steps_only_where_its_range_is_proven() {
    use super::ops::{Builder, Op, Ty};
    // Non-negative weights and offsets: the quotient lies in 0..=200, so
    // 8 steps; it equals the rounded average wherever some weight is not 0.
    let mut b = Builder::new();
    let x = b.input(0, Ty::U8);
    let y = b.input(1, Ty::U8);
    let (q, _) = b.weighted_average(&[(x, 0), (y, 200)], 1);
    assert!(matches!(b.op(q), Op::DivSteps(_, _, 8)), "{:?}", b.op(q));
    assert_eq!(b.range(q), (0, 200));
    let p = b.finish(vec![(q, Ty::I16)]).unwrap();
    for (x, y) in [(0, 0), (1, 0), (0, 1), (3, 1), (255, 255), (1, 254), (7, 9)] {
        let want = if x + y == 0 {
            0
        } else {
            ((200.0 * y as f64) / (x + y) as f64 + 0.5).floor() as i64
        };
        let mut vals = vec![];
        let mut out = [0];
        p.eval_into(&[x, y], &mut vals, &mut out);
        assert_eq!(out[0], want, "at {x}, {y}");
    }
    // A weight that may be negative: no proof, a library division.
    let mut b = Builder::new();
    let x = b.input(0, Ty::I8);
    let y = b.input(1, Ty::U8);
    let (q, _) = b.weighted_average(&[(x, 0), (y, 200)], 1);
    assert!(!matches!(b.op(q), Op::DivSteps(..)), "{:?}", b.op(q));
}
