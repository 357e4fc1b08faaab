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

pub mod surface;

use std::fmt;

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
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(err)?;
        let m = |&(x, y): &(f32, f32)| (f64::from(x) / 1e3, f64::from(y) / 1e3);
        chart
            .draw_series(LineSeries::new(path.iter().map(m), BLACK.stroke_width(2)))
            .map_err(err)?
            .label("target path")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        for (i, run) in runs.iter().enumerate() {
            let color = PALETTE[i % PALETTE.len()];
            chart
                .draw_series(DashedLineSeries::new(
                    run.points.iter().map(m),
                    6,
                    4,
                    color.stroke_width(2),
                ))
                .map_err(err)?
                .label(run.label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 8, y)], color.stroke_width(2))
                });
            if let Some(s) = run.points.first() {
                chart
                    .draw_series(std::iter::once(Circle::new(m(s), 6, color.filled())))
                    .map_err(err)?;
            }
        }
        if let Some(s) = runs.first().and_then(|r| r.points.first()) {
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
            t1 = t1.max(f64::from(t));
            y0 = y0.min(f64::from(v));
            y1 = y1.max(f64::from(v));
        }
    }
    let pad = 0.05 * (y1 - y0).max(10.0);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t1, (y0 - pad)..(y1 + pad))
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
                    pts.iter().map(|&(t, v)| (f64::from(t), f64::from(v))),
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
