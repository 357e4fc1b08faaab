//! SVG figures, drawn with plotters' SVG backend and its built-in text
//! layout (no system fonts: the text is written as SVG `<text>` in a
//! generic `sans-serif` family, which every viewer has).
//!
//! - [`trajectory`]: paths and trajectories in the plane, axes in metres,
//!   equal scales, the target solid and each run dashed, starts marked —
//!   as the paper draws Figs. 7–10.
//! - [`time_series`]: e(t) or any other signal against time.
//! - [`surface`]: membership functions, control surfaces as heat maps and
//!   the fixed-point code's error against the interpreter.

pub mod engine;
pub mod surface;

use std::fmt;
use std::ops::Range;

use plotters::prelude::*;

/// Why a figure could not be drawn.
#[derive(Debug)]
pub struct PlotError(Box<dyn std::error::Error + Send + Sync>);

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "cannot draw the figure: {}", self.0)
    }
}

impl std::error::Error for PlotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&*self.0)
    }
}

/// The drawing backend's error, kept as it is.
pub(crate) fn err<E: std::error::Error + Send + Sync + 'static>(e: E) -> PlotError {
    PlotError(Box::new(e))
}

/// The largest magnitude an axis may reach, in the figure's units (m for
/// the plane, mm or s for signals, the inputs' and outputs' own units for
/// surfaces). A figure whose data go beyond it, or are not finite, is
/// refused with a [`PlotError`] rather than drawn.
pub const MAX_EXTENT: f64 = 1e12;

/// The narrowest an axis may be against its magnitude. Plotters looks for
/// tick marks by shrinking a step until enough fit; when the span vanishes
/// against the values' own rounding (a span of 0.1 at 3·10¹⁶) no step ever
/// fits and the search never ends, so every axis is widened to at least
/// this fraction of its magnitude first.
pub const MIN_RELATIVE_SPAN: f64 = 1e-6;

/// An axis from `lo` to `hi` for plotters: refused if an end is not finite
/// or beyond ±[`MAX_EXTENT`] (`what` names the axis), widened about its
/// middle to at least [`MIN_RELATIVE_SPAN`] of its magnitude (and never
/// narrower than 10⁻²⁹⁰, clear of subnormal numbers).
pub fn axis(what: &str, lo: f64, hi: f64) -> Result<Range<f64>, PlotError> {
    if !(lo.is_finite() && hi.is_finite()) || lo.abs().max(hi.abs()) > MAX_EXTENT {
        return Err(PlotError(
            format!(
                "the {what} axis would run from {lo:e} to {hi:e}: figures are drawn within ±{MAX_EXTENT:e}"
            )
            .into(),
        ));
    }
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let min_span = (lo.abs().max(hi.abs()) * MIN_RELATIVE_SPAN).max(1e-290);
    if hi - lo >= min_span {
        return Ok(lo..hi);
    }
    let mid = lo / 2.0 + hi / 2.0;
    Ok(mid - min_span / 2.0..mid + min_span / 2.0)
}

/// The colours runs are drawn in, in order.
pub const PALETTE: [RGBColor; 5] = [
    RGBColor(200, 30, 30),
    RGBColor(20, 90, 200),
    RGBColor(20, 140, 60),
    RGBColor(200, 120, 0),
    RGBColor(120, 40, 160),
];

/// One trajectory on a [`trajectory`] figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// Legend text.
    pub label: String,
    /// Points, mm.
    pub points: Vec<(f32, f32)>,
}

/// The plane figure: `path` (mm) solid black, each run dashed in the
/// [`PALETTE`], each run's start marked with a circle; axes in metres with
/// equal scales. Returns the SVG text.
pub fn trajectory(title: &str, path: &[(f32, f32)], runs: &[Run]) -> Result<String, PlotError> {
    let (w, h) = (720u32, 640u32);
    let all = path.iter().chain(runs.iter().flat_map(|r| r.points.iter()));
    let (mut x0, mut x1, mut y0, mut y1) = (f32::MAX, f32::MIN, f32::MAX, f32::MIN);
    for &(x, y) in all {
        if x.is_finite() && y.is_finite() {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (-1000.0, 1000.0, -1000.0, 1000.0);
    }
    // To metres, padded, with equal scales for the plot area.
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::from(x0) / 1e3,
        f64::from(x1) / 1e3,
        f64::from(y0) / 1e3,
        f64::from(y1) / 1e3,
    );
    let pad = 0.08 * (x1 - x0).max(y1 - y0).max(0.5);
    (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let (area_w, area_h) = (f64::from(w - 90), f64::from(h - 110));
    let (sx, sy) = ((x1 - x0) / area_w, (y1 - y0) / area_h);
    if sx > sy {
        let grow = (sx * area_h - (y1 - y0)) / 2.0;
        (y0, y1) = (y0 - grow, y1 + grow);
    } else {
        let grow = (sy * area_w - (x1 - x0)) / 2.0;
        (x0, x1) = (x0 - grow, x1 + grow);
    }
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(axis("x", x0, x1)?, axis("y", y0, y1)?)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let m = |&(x, y): &(f32, f32)| (f64::from(x) / 1e3, f64::from(y) / 1e3);
        let finite = |p: &&(f32, f32)| p.0.is_finite() && p.1.is_finite();
        chart
            .draw_series(LineSeries::new(
                path.iter().filter(finite).map(m),
                BLACK.stroke_width(2),
            ))
            .map_err(err)?
            .label("target path")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        for (i, run) in runs.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(DashedLineSeries::new(
                    run.points.iter().filter(finite).map(m),
                    6,
                    4,
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(run.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2))
                });
            if let Some(s) = run.points.iter().find(finite) {
                chart
                    .draw_series(std::iter::once(Circle::new(m(s), 6, color.filled())))
                    .map_err(err)?;
            }
        }
        if let Some(s) = runs.first().and_then(|r| r.points.iter().find(finite)) {
            let (x, y) = m(s);
            chart
                .draw_series(std::iter::once(Text::new(
                    "start",
                    (x + pad * 0.15, y + pad * 0.15),
                    ("sans-serif", 14),
                )))
                .map_err(err)?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .label_font(("sans-serif", 13))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    Ok(svg)
}

/// A signal against time: each series `(label, [(t s, value)])` in the
/// [`PALETTE`], with a zero line. Returns the SVG text.
pub fn time_series(
    title: &str,
    y_desc: &str,
    series: &[(String, Vec<(f32, f32)>)],
) -> Result<String, PlotError> {
    let (w, h) = (760u32, 360u32);
    let (mut t1, mut y0, mut y1) = (1.0f64, 0.0f64, 0.0f64);
    for (_, pts) in series {
        for &(t, v) in pts {
            // Points that are not finite are not drawn (nor framed).
            if t.is_finite() && v.is_finite() {
                t1 = t1.max(f64::from(t));
                y0 = y0.min(f64::from(v));
                y1 = y1.max(f64::from(v));
            }
        }
    }
    let pad = 0.05 * (y1 - y0).max(10.0);
    let (t_axis, y_axis) = (axis("t", 0.0, t1)?, axis(y_desc, y0 - pad, y1 + pad)?);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(t_axis, y_axis)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("t (s)")
            .y_desc(y_desc)
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(LineSeries::new([(0.0, 0.0), (t1, 0.0)], BLACK.mix(0.6)))
            .map_err(err)?;
        for (i, (label, pts)) in series.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(LineSeries::new(
                    pts.iter()
                        .filter(|(t, v)| t.is_finite() && v.is_finite())
                        .map(|&(t, v)| (f64::from(t), f64::from(v))),
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(label.as_str())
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trajectory_figure_has_its_text_and_lines() {
        let path: Vec<(f32, f32)> = (0..=32)
            .map(|i| {
                let a = i as f32 / 32.0 * std::f32::consts::TAU;
                (1000.0 * a.cos(), 1000.0 * a.sin())
            })
            .collect();
        let run = Run {
            label: "robot".into(),
            points: vec![(1500.0, 0.0), (1400.0, 300.0), (1100.0, 500.0)],
        };
        let svg = trajectory("Fig. X", &path, &[run]).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        for text in ["Fig. X", "x (m)", "y (m)", "target path", "robot", "start"] {
            assert!(svg.contains(text), "missing {text}");
        }
        // The dashed run is many short segments; the start is a filled circle.
        assert!(svg.matches("<polyline").count() > 5 || svg.matches("<line").count() > 5);
        assert!(svg.contains("<circle"));
    }

    /// Runs `f` on a thread and fails the test if it takes over 20 s (a
    /// hang, before the fix) instead of hanging the test run.
    fn bounded<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let _ = tx.send(f());
        });
        rx.recv_timeout(std::time::Duration::from_secs(20))
            .expect("drawing the figure did not finish within 20 s")
    }

    #[test]
    fn huge_or_vanishing_extents_are_refused_or_widened_never_a_hang() {
        // Before: a run at x = 1e20 mm (1e17 m, where a span of a few m is
        // below f64's rounding) sent plotters' tick search into a loop.
        let run = |x: f32| Run {
            label: "far".into(),
            points: vec![(x, 0.0), (x, 10.0)],
        };
        let r = bounded(move || trajectory("far", &[(0.0, 0.0)], &[run(1e20)]).map(|_| ()));
        let err = r.unwrap_err().to_string();
        assert!(err.contains("figures are drawn within ±1e12"), "{err}");
        // Far but within the limit: drawn.
        let svg = bounded(move || trajectory("far", &[], &[run(1e14)]).unwrap());
        assert!(svg.contains("</svg>"));
        // A signal stuck at a huge value: refused, or drawn when it fits.
        for (v, ok) in [(1e20f32, false), (3e10, true), (-4e11, true)] {
            let s = vec![("e".to_string(), vec![(0.0, v), (1.0, v)])];
            let r = bounded(move || time_series("e", "e (mm)", &s).is_ok());
            assert_eq!(r, ok, "{v}");
        }
        // Not finite: not drawn, and no hang.
        let s = vec![(
            "e".to_string(),
            vec![(0.0, f32::NAN), (1.0, f32::INFINITY), (2.0, 3.0)],
        )];
        assert!(bounded(move || time_series("e", "e (mm)", &s).is_ok()));
        // A span below the values' rounding is widened; then it draws.
        let a = axis("x", 1e11, 1e11 + 1e-5).unwrap();
        assert!(a.end - a.start >= 1e5 * 0.999, "{a:?}");
        assert_eq!(axis("x", 5.0, 5.0).unwrap(), 5.0 - 2.5e-6..5.0 + 2.5e-6);
        assert_eq!(axis("x", 2.0, -1.0).unwrap(), -1.0..2.0);
        assert!(axis("x", f64::NAN, 1.0).is_err());
        assert!(axis("x", 0.0, f64::INFINITY).is_err());
    }

    #[test]
    fn a_time_series_has_labels() {
        let s = vec![(
            "signal e".to_string(),
            vec![(0.0, 100.0), (1.0, -50.0), (2.0, 0.0)],
        )];
        let svg = time_series("error", "e (mm)", &s).unwrap();
        assert!(svg.contains("t (s)") && svg.contains("e (mm)") && svg.contains("signal e"));
    }
}
