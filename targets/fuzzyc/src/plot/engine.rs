//! Pictures of an engine outside the fixed-point class: each variable's
//! terms, and each output's surface over two inputs from the reference
//! interpreter.

use fuzzy_dsl::engine::{Engine, Term, VarRef};
use plotters::prelude::*;

use super::surface::{color, colour_bar};
use super::{PALETTE, PlotError, err};

/// Points drawn per term.
const SAMPLES: u32 = 400;

/// The membership functions of `var`'s terms over its range, as SVG; `None`
/// for an output whose terms are values (Constant, Linear, Function) or a
/// variable with an infinite range.
pub fn terms(e: &Engine, var: VarRef) -> Result<Option<String>, PlotError> {
    let (kind, name, range, terms): (&str, &str, (f64, f64), &[Term]) = match var {
        VarRef::Input(i) => {
            let v = &e.inputs[i];
            ("input", &v.name, v.range, &v.terms)
        }
        VarRef::Output(o) => {
            let v = &e.outputs[o];
            ("output", &v.name, v.range, &v.terms)
        }
    };
    if terms.is_empty()
        || terms.iter().any(|t| t.kind.is_value())
        || !(range.0.is_finite() && range.1.is_finite())
    {
        return Ok(None);
    }
    let (lo, hi) = range;
    let ys: Vec<Vec<(f64, f64)>> = terms
        .iter()
        .map(|t| {
            (0..=SAMPLES)
                .map(|k| {
                    let x = lo + (hi - lo) * f64::from(k) / f64::from(SAMPLES);
                    (x, t.membership(x))
                })
                .collect()
        })
        .collect();
    let top = ys
        .iter()
        .flatten()
        .map(|p| p.1)
        .filter(|y| y.is_finite())
        .fold(1.0f64, f64::max);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: membership of {kind} `{name}`", e.name),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(45)
            .build_cartesian_2d(super::axis(name, lo, hi)?, -0.02..top * 1.08)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(name)
            .y_desc("degree")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        for (k, (t, points)) in terms.iter().zip(ys).enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    points.into_iter().filter(|p| p.1.is_finite()),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(t.name.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(Some(svg))
}

/// Output `o` of a two-input engine on an `n` × `n` grid over the inputs'
/// ranges (each point from a fresh state), as an SVG heat map; NaN (no
/// rule fired, default NaN) is grey.
pub fn surface(e: &Engine, o: usize, n: usize) -> Result<String, PlotError> {
    let axis = |k: usize| -> Vec<f64> {
        let (lo, hi) = e.inputs[k].range;
        (0..n)
            .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
            .collect()
    };
    let (xs, ys) = (axis(0), axis(1));
    let values: Vec<Vec<f64>> = ys
        .iter()
        .map(|&y| {
            xs.iter()
                .map(|&x| e.eval(&mut e.state(), &[x, y])[o])
                .collect()
        })
        .collect();
    let (vmin, vmax) = values
        .iter()
        .flatten()
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(p, q), &v| (p.min(v), q.max(v)));
    let (vmin, vmax) = if vmin <= vmax {
        (vmin, vmax)
    } else {
        (0.0, 1.0)
    };
    let span = (vmax - vmin).max(1e-12);
    let (xd, yd) = (&e.inputs[0].name, &e.inputs[1].name);
    let cell = |v: &[f64], i: usize| -> (f64, f64) {
        let half = if v.len() > 1 {
            (v[1] - v[0]) / 2.0
        } else {
            0.5
        };
        (v[i] - half, v[i] + half)
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (620, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (upper, bar) = root.split_vertically(500);
        let (x0, x1) = (cell(&xs, 0).0, cell(&xs, n - 1).1);
        let (y0, y1) = (cell(&ys, 0).0, cell(&ys, n - 1).1);
        let mut chart = ChartBuilder::on(&upper)
            .caption(
                format!("{}: output `{}`", e.name, e.outputs[o].name),
                ("sans-serif", 18),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(super::axis(xd, x0, x1)?, super::axis(yd, y0, y1)?)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(xd.as_str())
            .y_desc(yd.as_str())
            .draw()
            .map_err(err)?;
        chart
            .draw_series(values.iter().enumerate().flat_map(|(j, row)| {
                let (xs, ys) = (&xs, &ys);
                row.iter().enumerate().map(move |(i, &v)| {
                    let (xa, xb) = cell(xs, i);
                    let (ya, yb) = cell(ys, j);
                    let fill = if v.is_finite() {
                        color((v - vmin) / span)
                    } else {
                        RGBColor(190, 190, 190)
                    };
                    Rectangle::new([(xa, ya), (xb, yb)], fill.filled())
                })
            }))
            .map_err(err)?;
        colour_bar(&bar, 60, vmin, span)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}
