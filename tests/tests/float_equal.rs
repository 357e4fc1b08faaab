//! The `f32` code the `fuzzy!` macro generates (`NAME::float::eval`) and
//! [`FloatProgram::eval`] are two readings of one float program: they must
//! agree bit for bit (`to_bits`), for every controller under `examples/`, on
//! a dense grid, every breakpoint and its neighbours (±1, ±1 ulp), points
//! outside the ranges, signed zeros, infinities, NaN, and seeded random
//! points. A second test changes one constant of the program by one ulp and
//! checks the comparison catches it.

use fuzzy_dsl::ir::Controller;
use fuzzy_targets::float::{BinOp, Expr, FloatProgram, Role};

fuzzy_macros::fuzzy!(file = "../examples/p3dx.fz", module = p3dx);
fuzzy_macros::fuzzy!(file = "../examples/p3dx-5x5.fz", module = fine);
fuzzy_macros::fuzzy!(file = "../examples/p3dx-corrected.fz", module = corrected);
fuzzy_macros::fuzzy!(file = "../examples/avoid.fz", module = avoid);

fn controller(file: &str) -> Controller {
    let path = format!("{}/../examples/{file}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let checked = fuzzy_dsl::compile(&src);
    match checked.controller {
        Some(c) => c,
        None => panic!("{file}: {:?}", checked.diagnostics),
    }
}

/// A generated evaluator over a slice, in the controller's input order.
type Generated = fn(&[f32]) -> Vec<f32>;

fn p3dx_gen(x: &[f32]) -> Vec<f32> {
    let o = p3dx::float::eval(p3dx::float::Inputs { e: x[0], de: x[1] });
    vec![o.v_l, o.v_r]
}

fn fine_gen(x: &[f32]) -> Vec<f32> {
    let o = fine::float::eval(fine::float::Inputs { e: x[0], de: x[1] });
    vec![o.v_l, o.v_r]
}

fn corrected_gen(x: &[f32]) -> Vec<f32> {
    let o = corrected::float::eval(corrected::float::Inputs { e: x[0], de: x[1] });
    vec![o.v_l, o.v_r]
}

fn avoid_gen(x: &[f32]) -> Vec<f32> {
    let o = avoid::float::eval(avoid::float::Inputs {
        front: x[0],
        side: x[1],
    });
    vec![o.speed, o.turn]
}

const CONTROLLERS: [(&str, Generated); 4] = [
    ("p3dx.fz", p3dx_gen),
    ("p3dx-5x5.fz", fine_gen),
    ("p3dx-corrected.fz", corrected_gen),
    ("avoid.fz", avoid_gen),
];

/// A small seeded generator (xorshift64*), so failures reproduce.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in `[lo, hi)`.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The values tried for one input: the range's ends and every breakpoint of
/// every term, each ±1 and ±1 ulp; a grid over the range widened by a fifth
/// each side; and values no range holds.
fn values(c: &Controller, k: usize) -> Vec<f32> {
    let input = &c.inputs[k];
    let mut bps: Vec<f64> = vec![input.lo, input.hi];
    for t in &input.terms {
        bps.extend(t.shape.breakpoints());
    }
    let mut v = vec![];
    for b in bps {
        let b = b as f32;
        v.extend([b, b - 1.0, b + 1.0, b.next_down(), b.next_up()]);
    }
    let w = input.hi - input.lo;
    for i in 0..=140 {
        v.push((input.lo - 0.2 * w + 1.4 * w * f64::from(i) / 140.0) as f32);
    }
    v.extend([
        0.0,
        -0.0,
        f32::from_bits(1),
        -f32::from_bits(1),
        1e6,
        -1e6,
        f32::MAX,
        f32::MIN,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
    ]);
    v.sort_by(f32::total_cmp);
    v.dedup_by(|a, b| a.to_bits() == b.to_bits());
    v
}

/// Every combination of [`values`], then `random` seeded points over the
/// widened ranges.
fn points(c: &Controller, random: usize) -> Vec<Vec<f32>> {
    let mut pts: Vec<Vec<f32>> = vec![vec![]];
    for k in 0..c.inputs.len() {
        let vs = values(c, k);
        pts = pts
            .iter()
            .flat_map(|p| {
                vs.iter().map(move |&x| {
                    let mut q = p.clone();
                    q.push(x);
                    q
                })
            })
            .collect();
    }
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for _ in 0..random {
        pts.push(
            c.inputs
                .iter()
                .map(|i| {
                    let w = i.hi - i.lo;
                    rng.uniform(i.lo - 0.2 * w, i.hi + 0.2 * w) as f32
                })
                .collect(),
        );
    }
    pts
}

/// The points where `program` and `generated` differ in any bit of any
/// output, with both results.
fn mismatches(
    program: &FloatProgram,
    generated: Generated,
    pts: &[Vec<f32>],
) -> Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> {
    let mut vars = vec![0.0_f32; program.lets.len()];
    let mut ours = vec![0.0_f32; program.outputs.len()];
    let mut bad = vec![];
    for p in pts {
        program.eval_into(p, &mut vars, &mut ours);
        let theirs = generated(p);
        let same = theirs.len() == ours.len()
            && theirs
                .iter()
                .zip(&ours)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if !same {
            bad.push((p.clone(), ours.clone(), theirs));
        }
    }
    bad
}

#[test]
fn the_generated_float_code_equals_the_float_program_bit_for_bit() {
    for (file, generated) in CONTROLLERS {
        let c = controller(file);
        let program = FloatProgram::new(&c);
        let pts = points(&c, 10_000);
        assert!(pts.len() >= 20_000, "{file}: only {} points", pts.len());
        let bad = mismatches(&program, generated, &pts);
        assert!(
            bad.is_empty(),
            "{file}: {} of {} points differ; first (inputs, program, generated): {:?}",
            bad.len(),
            pts.len(),
            &bad[..bad.len().min(5)]
        );
        // The allocating form is the same evaluation.
        for p in pts.iter().step_by(97) {
            let a = program.eval(p);
            let b = generated(p);
            assert_eq!(
                a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                "{file} at {p:?}"
            );
        }
    }
}

/// The first slope `(x − a)·r` or `(b − x)·r` in a degree binding: its `r`.
fn first_slope(program: &mut FloatProgram) -> Option<&mut f64> {
    fn find(e: &mut Expr) -> Option<&mut f64> {
        let slope = matches!(e, Expr::Bin(BinOp::Mul, a, b)
            if matches!(**a, Expr::Bin(BinOp::Sub, ..)) && matches!(**b, Expr::Const(_)));
        if slope {
            return match e {
                Expr::Bin(_, _, b) => match &mut **b {
                    Expr::Const(r) => Some(r),
                    _ => None,
                },
                _ => None,
            };
        }
        match e {
            Expr::Bin(_, a, b) | Expr::Select(_, a, b) => find(a).or_else(|| find(b)),
            _ => None,
        }
    }
    program
        .lets
        .iter_mut()
        .filter(|l| matches!(l.role, Role::Degree { .. }))
        .find_map(|l| find(&mut l.expr))
}

#[test]
fn one_constant_one_ulp_off_is_caught() {
    for (file, generated) in CONTROLLERS {
        let c = controller(file);
        let mut program = FloatProgram::new(&c);
        let r = first_slope(&mut program).expect("every example has a sloped side");
        *r = f64::from((*r as f32).next_up());
        let pts = points(&c, 10_000);
        let bad = mismatches(&program, generated, &pts);
        assert!(
            !bad.is_empty(),
            "{file}: a slope one ulp off went unnoticed at {} points",
            pts.len()
        );
    }
}

/// The simulator's `float` backend (`fuzzyc sim --backend float`, the
/// "float" rows of docs/paper.md) is the generated code, bit for bit.
#[test]
fn the_simulators_float_evaluator_is_the_generated_code() {
    for (file, generated) in [
        ("p3dx.fz", p3dx_gen as Generated),
        ("p3dx-corrected.fz", corrected_gen),
    ] {
        let c = controller(file);
        let mut sim = fuzzyc::evaluators::FloatEval::new(&c);
        let pts = points(&c, 10_000);
        assert!(pts.len() >= 10_000, "{file}: {} points", pts.len());
        for x in &pts {
            let want = generated(x);
            let got = sim.eval(&[x[0], x[1]]);
            for k in 0..2 {
                assert_eq!(
                    got[k].to_bits(),
                    want[k].to_bits(),
                    "{file} at {x:?}: output {k}: {} vs {}",
                    got[k],
                    want[k]
                );
            }
        }
    }
}
