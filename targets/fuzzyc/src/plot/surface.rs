//! Membership functions and control surfaces.
//!
//! [`membership`] draws an input's terms over the part of its range where
//! they change; [`surfaces`] draws, for each output of a two-input
//! controller, three heat maps side by side: the interpreter's surface,
//! the fixed-point plan's (bit-exact with the generated code) and the
//! error between them, all evaluated at the same integer input points.

use fuzzy_dsl::ir::{Controller, Input};
use plotters::prelude::*;

use super::{PALETTE, PlotError, err};
use fuzzy_targets::lower::Plan;

/// The part of an input's range worth drawing: its breakpoints, widened
/// by half their span on each side (so the flat shoulders show), within
/// the declared range.
pub fn domain(input: &Input) -> (f64, f64) {
    let bp: Vec<f64> = input
        .terms
        .iter()
        .flat_map(|t| t.shape.breakpoints())
        .collect();
    let (lo, hi) = bp
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    if lo > hi {
        return (input.lo, input.hi);
    }
    let margin = ((hi - lo) / 2.0).max((input.hi - input.lo) / 100.0);
    ((lo - margin).max(input.lo), (hi + margin).min(input.hi))
}

/// The membership functions of input `k` of `c` as SVG.
pub fn membership(c: &Controller, k: usize) -> Result<String, PlotError> {
    let input = &c.inputs[k];
    let (lo, hi) = domain(input);
    let unit = input.unit.as_deref().unwrap_or("");
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (720, 320)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{}: membership of input `{}`", c.name, input.name),
                ("sans-serif", 18),
            )
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(45)
            .build_cartesian_2d(super::axis(&input.name, lo, hi)?, -0.02..1.08)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(format!("{} ({unit})", input.name))
            .y_desc("degree")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let n = 400;
        for (t, term) in input.terms.iter().enumerate() {
            let color = PALETTE[t % PALETTE.len()];
            let mut xs: Vec<f64> = (0..=n)
                .map(|i| lo + (hi - lo) * f64::from(i) / f64::from(n))
                .collect();
            xs.extend(
                term.shape
                    .breakpoints()
                    .into_iter()
                    .filter(|x| (lo..=hi).contains(x)),
            );
            xs.sort_by(f64::total_cmp);
            chart
                .draw_series(LineSeries::new(
                    xs.into_iter()
                        .map(|x| (x, term.shape.degree(input.clamp(x)))),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(term.name.as_str())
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
    Ok(svg)
}

/// A value on a colour scale from dark blue through green to yellow.
pub fn color(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Values of one output on a grid: `values[j][i]` at `(xs[i], ys[j])`.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid2 {
    /// First input's points.
    pub xs: Vec<i64>,
    /// Second input's points.
    pub ys: Vec<i64>,
    /// Interpreter, per output.
    pub interp: Vec<Vec<Vec<f64>>>,
    /// Fixed point, per output.
    pub fixed: Vec<Vec<Vec<f64>>>,
}

impl Grid2 {
    /// Evaluates `c` and `plan` on `n` × `n` integer points over the
    /// [`domain`] of the first two inputs.
    pub fn evaluate(c: &Controller, plan: &Plan, n: usize) -> Self {
        let n = n.clamp(2, 401);
        let axis = |k: usize| {
            let (lo, hi) = domain(&c.inputs[k]);
            let mut v: Vec<i64> = (0..n)
                .map(|i| (lo + (hi - lo) * i as f64 / (n - 1) as f64).round() as i64)
                .collect();
            v.dedup();
            v
        };
        let (xs, ys) = (axis(0), axis(1));
        let outs = c.outputs.len();
        let mut interp = vec![vec![vec![0.0; xs.len()]; ys.len()]; outs];
        let mut fixed = interp.clone();
        for (j, &y) in ys.iter().enumerate() {
            for (i, &x) in xs.iter().enumerate() {
                let a = c.eval(&[x as f64, y as f64]);
                let b = plan.eval(&[x, y]);
                for o in 0..outs {
                    interp[o][j][i] = a[o];
                    fixed[o][j][i] = b[o] as f64;
                }
            }
        }
        Grid2 {
            xs,
            ys,
            interp,
            fixed,
        }
    }

    /// The largest |fixed − interp| of output `o`.
    pub fn max_error(&self, o: usize) -> f64 {
        self.interp[o]
            .iter()
            .flatten()
            .zip(self.fixed[o].iter().flatten())
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    }
}

fn heat(
    area: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    title: &str,
    g: &Grid2,
    values: &[Vec<f64>],
    (vmin, vmax): (f64, f64),
    (xd, yd): (&str, &str),
) -> Result<(), PlotError> {
    let (x0, x1) = (g.xs[0] as f64, *g.xs.last().unwrap_or(&1) as f64);
    let (y0, y1) = (g.ys[0] as f64, *g.ys.last().unwrap_or(&1) as f64);
    let (upper, bar) = area.split_vertically(area.dim_in_pixel().1 - 50);
    let mut chart = ChartBuilder::on(&upper)
        .caption(title, ("sans-serif", 15))
        .margin(8)
        .x_label_area_size(35)
        .y_label_area_size(45)
        .build_cartesian_2d(super::axis(xd, x0, x1)?, super::axis(yd, y0, y1)?)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(xd)
        .y_desc(yd)
        .draw()
        .map_err(err)?;
    let span = (vmax - vmin).max(1e-12);
    let half = |v: &[i64], i: usize| -> (f64, f64) {
        let here = v[i] as f64;
        let left = if i > 0 {
            (v[i - 1] as f64 + here) / 2.0
        } else {
            here
        };
        let right = if i + 1 < v.len() {
            (v[i + 1] as f64 + here) / 2.0
        } else {
            here
        };
        (left, right)
    };
    chart
        .draw_series(values.iter().enumerate().flat_map(|(j, row)| {
            row.iter().enumerate().map(move |(i, &v)| {
                let (xa, xb) = half(&g.xs, i);
                let (ya, yb) = half(&g.ys, j);
                Rectangle::new([(xa, ya), (xb, yb)], color((v - vmin) / span).filled())
            })
        }))
        .map_err(err)?;
    colour_bar(&bar, 55, vmin, span)
}

/// A horizontal colour bar for the scale `vmin ..= vmin + span`, its left
/// margin `left` pixels.
pub fn colour_bar(
    bar: &DrawingArea<SVGBackend<'_>, plotters::coord::Shift>,
    left: u32,
    vmin: f64,
    span: f64,
) -> Result<(), PlotError> {
    let mut cb = ChartBuilder::on(bar)
        .margin_left(left)
        .margin_right(10)
        .x_label_area_size(20)
        .build_cartesian_2d(super::axis("colour", vmin, vmin + span)?, 0.0..1.0)
        .map_err(err)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_y_axis()
        .x_labels(5)
        .x_label_style(("sans-serif", 12))
        .draw()
        .map_err(err)?;
    cb.draw_series((0..100).map(|k| {
        let a = vmin + span * f64::from(k) / 100.0;
        let b = vmin + span * f64::from(k + 1) / 100.0;
        Rectangle::new([(a, 0.0), (b, 1.0)], color(f64::from(k) / 99.0).filled())
    }))
    .map_err(err)?;
    Ok(())
}

/// For output `o`: the interpreter's surface, the fixed-point one and the
/// error map, side by side, as SVG.
pub fn surfaces(c: &Controller, g: &Grid2, o: usize, strategy: &str) -> Result<String, PlotError> {
    let out = &c.outputs[o];
    let unit = out.unit.as_deref().unwrap_or("");
    let (a, b) = (&g.interp[o], &g.fixed[o]);
    let (lo, hi) = a
        .iter()
        .chain(b.iter())
        .flatten()
        .fold((f64::MAX, f64::MIN), |(p, q), &v| (p.min(v), q.max(v)));
    let errors: Vec<Vec<f64>> = a
        .iter()
        .zip(b)
        .map(|(ra, rb)| ra.iter().zip(rb).map(|(x, y)| y - x).collect())
        .collect();
    let emax = g.max_error(o).max(1e-9);
    let xd = format!(
        "{} ({})",
        c.inputs[0].name,
        c.inputs[0].unit.as_deref().unwrap_or("")
    );
    let yd = format!(
        "{} ({})",
        c.inputs[1].name,
        c.inputs[1].unit.as_deref().unwrap_or("")
    );
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1260, 470)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let root = root
            .titled(
                &format!(
                    "{}: output `{}` ({unit}); worst fixed-point error {:.3} {unit}",
                    c.name,
                    out.name,
                    g.max_error(o)
                ),
                ("sans-serif", 18),
            )
            .map_err(err)?;
        let panels = root.split_evenly((1, 3));
        heat(&panels[0], "interpreter (f64)", g, a, (lo, hi), (&xd, &yd))?;
        heat(
            &panels[1],
            &format!("fixed point ({strategy}), as generated"),
            g,
            b,
            (lo, hi),
            (&xd, &yd),
        )?;
        heat(
            &panels[2],
            &format!("error: fixed − interpreter ({unit})"),
            g,
            &errors,
            (-emax, emax),
            (&xd, &yd),
        )?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;
    use fuzzy_targets::lower::{LowerOptions, Strategy, lower};

    fn paper() -> Controller {
        fuzzy_dsl::compile(include_str!("../../../../examples/p3dx.fz"))
            .controller
            .unwrap()
    }

    #[test]
    fn domain_frames_the_breakpoints() {
        let c = paper();
        // e's breakpoints are −150, 0, 150: widened by 150 each side.
        assert_eq!(domain(&c.inputs[0]), (-300.0, 300.0));
        assert_eq!(domain(&c.inputs[1]), (-200.0, 200.0));
    }

    #[test]
    fn colours_run_from_dark_to_bright() {
        assert_eq!(color(0.0), RGBColor(68, 1, 84));
        assert_eq!(color(1.0), RGBColor(253, 231, 37));
        assert_eq!(color(f64::NAN), color(0.0));
    }

    #[test]
    fn surfaces_and_their_error_map() {
        let c = paper();
        let opts = LowerOptions {
            strategy: Some(Strategy::Table),
            ..LowerOptions::default()
        };
        let plan = lower(&c, &opts).unwrap();
        let g = Grid2::evaluate(&c, &plan, 21);
        assert_eq!((g.xs.len(), g.ys.len()), (21, 21));
        // At e = 0, e′ = 0 only Z/Z fires: MM, 200 mm/s for both wheels.
        assert_eq!(g.interp[0][10][10], 200.0);
        // The measured grid error stays within the plan's proven bound.
        for o in 0..2 {
            assert!(g.max_error(o) <= plan.bound.errors[o].max + 1e-9);
        }
        let svg = surfaces(&c, &g, 0, "table").unwrap();
        for text in [
            "interpreter (f64)",
            "fixed point (table)",
            "error: fixed",
            "v_l",
        ] {
            assert!(svg.contains(text), "{text}");
        }
        let m = membership(&c, 0).unwrap();
        assert!(m.contains("membership of input `e`") && m.contains("degree"));
    }
}
