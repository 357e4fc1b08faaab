//! Host benchmarks of the paper's controller, every evaluator on the same
//! input sequence (the golden list of `examples/firmware/golden/src/inputs.rs`,
//! 529 pairs: corners, breakpoints, clamped values, random): the
//! interpreter, `rust_float`, `rust_fixed` inline and table; and the cost
//! of expanding `fuzzy!` for the paper's controller.
//!
//! Each benchmark evaluates the whole list once per iteration; divide by
//! the list's length for ns per evaluation (`scripts/bench.sh` does, and
//! puts these beside the C, fuzzylite and hand-written figures).

// criterion_group! defines an undocumented function.
#![allow(missing_docs)]

use std::hint::black_box;
use std::str::FromStr;

use criterion::{Criterion, criterion_group, criterion_main};

#[path = "../../../examples/firmware/golden/src/inputs.rs"]
mod inputs;

fuzzy_macros::fuzzy!(
    file = "../../examples/p3dx.fz",
    strategy = inline,
    module = p3dx_inline
);
fuzzy_macros::fuzzy!(
    file = "../../examples/p3dx.fz",
    strategy = table,
    module = p3dx_table
);

/// With `FUZZY_BENCH_OUT=DIR`: writes the input list (`inputs.txt`, "e de"
/// lines) and each evaluator's outputs on it (`NAME.out`, "v_l v_r" lines),
/// so the script can put each figure beside its measured error.
fn write_outputs(list: &[(i16, i16)], interp: &fuzzy_dsl::ir::Controller) {
    let Some(dir) = std::env::var_os("FUZZY_BENCH_OUT") else {
        return;
    };
    let dir = std::path::PathBuf::from(dir);
    std::fs::create_dir_all(&dir).unwrap();
    let lines = |f: &dyn Fn(i16, i16) -> String| -> String {
        list.iter().map(|&(e, de)| f(e, de) + "\n").collect()
    };
    let files: [(&str, String); 5] = [
        ("inputs.txt", lines(&|e, de| format!("{e} {de}"))),
        (
            "interpreter.out",
            lines(&|e, de| {
                let o = interp.eval(&[e as f64, de as f64]);
                format!("{:.12} {:.12}", o[0], o[1])
            }),
        ),
        (
            "rust_float.out",
            lines(&|e, de| {
                let o = p3dx_inline::float::eval(p3dx_inline::float::Inputs {
                    e: e as f32,
                    de: de as f32,
                });
                format!("{} {}", o.v_l, o.v_r)
            }),
        ),
        (
            "rust_fixed_inline.out",
            lines(&|e, de| {
                let o = p3dx_inline::eval(p3dx_inline::Inputs { e, de });
                format!("{} {}", o.v_l, o.v_r)
            }),
        ),
        (
            "rust_fixed_table.out",
            lines(&|e, de| {
                let o = p3dx_table::eval(p3dx_table::Inputs { e, de });
                format!("{} {}", o.v_l, o.v_r)
            }),
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
}

fn evaluators(c: &mut Criterion) {
    let list: Vec<(i16, i16)> = inputs::Golden::new().collect();
    let interp = fuzzy_dsl::compile(include_str!("../../../examples/p3dx.fz"))
        .controller
        .unwrap();
    write_outputs(&list, &interp);
    let mut g = c.benchmark_group("p3dx");
    g.bench_function("interpreter", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &(e, de) in &list {
                let o = interp.eval(black_box(&[e as f64, de as f64]));
                acc += o[0] + o[1];
            }
            acc
        })
    });
    g.bench_function("rust_float", |b| {
        b.iter(|| {
            let mut acc = 0.0f32;
            for &(e, de) in &list {
                let o = p3dx_inline::float::eval(black_box(p3dx_inline::float::Inputs {
                    e: e as f32,
                    de: de as f32,
                }));
                acc += o.v_l + o.v_r;
            }
            acc
        })
    });
    g.bench_function("rust_fixed_inline", |b| {
        b.iter(|| {
            let mut acc = 0i32;
            for &(e, de) in &list {
                let o = p3dx_inline::eval(black_box(p3dx_inline::Inputs { e, de }));
                acc += o.v_l as i32 + o.v_r as i32;
            }
            acc
        })
    });
    g.bench_function("rust_fixed_table", |b| {
        b.iter(|| {
            let mut acc = 0i32;
            for &(e, de) in &list {
                let o = p3dx_table::eval(black_box(p3dx_table::Inputs { e, de }));
                acc += o.v_l as i32 + o.v_r as i32;
            }
            acc
        })
    });
    g.finish();
}

fn expansion(c: &mut Criterion) {
    let mut g = c.benchmark_group("build");
    g.sample_size(10);
    for strategy in ["inline", "table"] {
        let tokens = format!("file = \"../../examples/p3dx.fz\", strategy = {strategy}");
        let ts = proc_macro2::TokenStream::from_str(&tokens).unwrap();
        g.bench_function(format!("expand_{strategy}"), |b| {
            b.iter(|| fuzzy_targets::expand::expand(black_box(ts.clone())))
        });
    }
    g.finish();
}

criterion_group!(benches, evaluators, expansion);
criterion_main!(benches);
