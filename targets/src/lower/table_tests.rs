//! Tests of the table strategy's grids: affine cells, lattices, fixed
//! splits.

use fuzzy_dsl::Format;

use super::*;
use crate::lower::{self, LowerOptions, Model};

/// Two inputs over 0..10 as bytes: `x` with plateaus on [0, 2] and [6, 10]
/// (breakpoints 0, 2, 6, 10: unequal cells on a lattice of 2), `y` one
/// cell of two shoulders; a weighted average of two constants.
const PLATEAU: &str = "\
Engine: plateau
InputVariable: x
  enabled: true
  range: 0.000 10.000
  lock-range: true
  term: low Trapezoid 0.000 0.000 2.000 6.000
  term: high Trapezoid 2.000 6.000 10.000 10.000
InputVariable: y
  enabled: true
  range: 0.000 10.000
  lock-range: true
  term: low Triangle 0.000 0.000 10.000
  term: high Triangle 0.000 10.000 10.000
OutputVariable: z
  enabled: true
  range: 0.000 10.000
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage TakagiSugeno
  default: 0.000
  lock-previous: false
  term: a Constant 1.000
  term: b Constant 9.000
RuleBlock: rules
  enabled: true
  conjunction: Minimum
  disjunction: none
  implication: none
  activation: General
  rule: if x is low and y is low then z is a
  rule: if x is high and y is high then z is b
  rule: if x is low and y is high then z is b
  rule: if x is high and y is low then z is a
";

fn plateau() -> Model {
    let engine = Format::Fll.read(PLATEAU).engine.expect("PLATEAU reads");
    Model::engine(&engine, &[None]).expect("PLATEAU models")
}

#[test]
fn the_affine_cells_are_the_plateaus() {
    let m = plateau();
    // x: [0, 2] and [6, 10] are plateaus of both terms; on [2, 6] the
    // degrees meet y's in a min. y: no plateau (its one cell is affine
    // only where x is on a plateau).
    assert_eq!(affine_cells(&m), vec![vec![true, false, true], vec![false]]);
}

/// The grid coordinate of code `x` as the generated code computes it.
fn lattice_coordinate(l: &Lattice, x: i64) -> i64 {
    let bits = FRAC_BITS + l.extra;
    let q = l.map.coordinate(x);
    let (cell, f) = ((q >> bits) as usize, q & ((1 << bits) - 1));
    let sh = bits - l.unit;
    l.base[cell] + ((f * l.slope[cell] + (1 << (sh - 1))) >> sh)
}

#[test]
fn a_lattice_puts_every_code_on_its_own_side_of_each_breakpoint() {
    let m = plateau();
    let opts = LowerOptions {
        strategy: Some(Strategy::Table),
        tolerance: Some(0.5),
        ..LowerOptions::default()
    };
    let plan = lower::lower_model(&m, &opts).expect("PLATEAU lowers");
    let grid = plan.grid.as_ref().expect("a table plan has a grid");
    let a = &grid.axes[0];
    assert!(
        a.cells.contains(&1) && a.cells.iter().any(|&d| d > 1),
        "{a:?}"
    );
    let l = a
        .lattice
        .as_ref()
        .expect("x's breakpoints lie on a lattice");
    assert!(a.map.is_none());
    // Where each breakpoint cell starts in grid coordinates.
    let mut start = vec![0i64];
    for &d in &a.cells {
        start.push(start[start.len() - 1] + ((d as i64) << FRAC_BITS));
    }
    let (lo, hi) = (m.inputs[0].lo, m.inputs[0].hi);
    for x in lo..=hi {
        let g = lattice_coordinate(l, x);
        // The breakpoint cell holding x, and its coordinate there.
        let c = (0..a.cells.len())
            .find(|&c| (x as f64) <= a.breakpoints[c + 1])
            .unwrap();
        let (p0, p1) = (a.breakpoints[c], a.breakpoints[c + 1]);
        let ideal =
            start[c] as f64 + (start[c + 1] - start[c]) as f64 * (x as f64 - p0) / (p1 - p0);
        assert!(
            g >= start[c] - 8 && g <= start[c + 1] + 8,
            "code {x} in cell {c} maps to {g}, outside {}..{}",
            start[c],
            start[c + 1]
        );
        assert!(
            (g as f64 - ideal).abs() <= 8.0,
            "code {x}: {g} against {ideal:.1}"
        );
    }
}

#[test]
fn a_fixed_split_is_taken_where_it_meets_the_tolerance() {
    let m = plateau();
    let at = |split, tolerance| LowerOptions {
        strategy: Some(Strategy::Table),
        density: Some(4),
        grid: Some(GridChoice {
            affine: true,
            split,
        }),
        tolerance: Some(tolerance),
        ..LowerOptions::default()
    };
    // One diagonal everywhere: no split table; per sub-cell: a table.
    let main = lower::lower_model(&m, &at(Split::Main, 10.0)).unwrap();
    let chosen = lower::lower_model(&m, &at(Split::Chosen, 10.0)).unwrap();
    assert!(
        main.summary.contains("split along its main diagonal"),
        "{}",
        main.summary
    );
    assert!(main.program.tables.iter().all(|t| t.name != "SPLITS"));
    assert!(chosen.program.tables.iter().any(|t| t.name == "SPLITS"));
    assert!(main.table_bytes() < chosen.table_bytes());
    // At the main split's own bound, the search takes a plan of at most its
    // bytes: the fixed split is among the candidates.
    let e = main.bound.max();
    let searched = lower::lower_model(
        &m,
        &LowerOptions {
            strategy: Some(Strategy::Table),
            tolerance: Some(e + 1e-9),
            ..LowerOptions::default()
        },
    )
    .unwrap();
    assert!(
        searched.table_bytes() <= main.table_bytes(),
        "{}",
        searched.summary
    );
    assert!(searched.bound.max() <= e + 1e-9);
}

#[test]
fn every_cell_at_the_density_is_a_grid_of_its_own() {
    let m = plateau();
    let opts = |affine| LowerOptions {
        strategy: Some(Strategy::Table),
        density: Some(4),
        grid: Some(GridChoice {
            affine,
            split: Split::Chosen,
        }),
        tolerance: Some(10.0),
        ..LowerOptions::default()
    };
    let reduced = lower::lower_model(&m, &opts(true)).unwrap();
    let full = lower::lower_model(&m, &opts(false)).unwrap();
    let nodes = |p: &lower::Plan| p.grid.as_ref().unwrap().nodes();
    // x: 1 + 4 + 1 sub-cells against 12; y: 4 either way.
    assert_eq!(nodes(&reduced), 7 * 5);
    assert_eq!(nodes(&full), 13 * 5);
}

#[test]
fn grid_choices_read_back() {
    for affine in [true, false] {
        for split in [Split::Chosen, Split::Main, Split::Anti] {
            let g = GridChoice { affine, split };
            assert_eq!(GridChoice::parse(&g.text()), Some(g));
        }
    }
    for bad in [
        "",
        "affine",
        "full sideways",
        "flat chosen",
        "affine chosen more",
    ] {
        assert_eq!(GridChoice::parse(bad), None, "{bad:?}");
    }
}
