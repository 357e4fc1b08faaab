//! What a run achieved: error after settling, settling time, overshoot,
//! progress along the path.
//!
//! Definitions (the same for every backend and figure):
//! - the *final error* ē is the mean of e over the last quarter of the run;
//! - the run has *settled* at the earliest control step after which e stays
//!   within ±[`Metrics::BAND_MM`] of ē to the end; the settling time is that
//!   step's time (none if the last quarter itself is wider than the band:
//!   the robot oscillates or drifts);
//! - RMS |e| and max |e| are taken over the samples from settling on (over
//!   the last quarter when it did not settle); they include any standing
//!   error ē, since a path follower should drive e itself to zero;
//! - overshoot is how far the robot crossed to the other side of the path
//!   from the side it started on, mm (0 if it never crossed);
//! - progress is the distance travelled along the path, m: the angle swept
//!   around the centre times the mean radius for circles and ellipses, the
//!   arc length of the robot's projection for polylines.

use crate::closed_loop::Trace;
use fuzzy_runtime::path::PathSpec;

/// The metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Settling time, s; `None` when the run did not settle.
    pub settling_s: Option<f32>,
    /// RMS of e after settling, mm.
    pub rms_mm: f32,
    /// Max |e| after settling, mm.
    pub max_mm: f32,
    /// Mean e over the last quarter (the standing error), mm.
    pub final_mm: f32,
    /// Peak-to-peak of e over the last quarter, mm.
    pub final_spread_mm: f32,
    /// Crossing to the other side from the starting side, mm.
    pub overshoot_mm: f32,
    /// Distance along the path, m.
    pub progress_m: f32,
    /// Fraction of the path covered (laps for closed curves).
    pub progress_fraction: f32,
    /// Whether the end of an open path was reached.
    pub finished: bool,
    /// Length of the run, s.
    pub duration_s: f32,
}

impl Metrics {
    /// The settling band, mm.
    pub const BAND_MM: f32 = 25.0;

    /// The metrics of `trace`.
    pub fn of(trace: &Trace) -> Self {
        let s = &trace.samples;
        let n = s.len();
        if n == 0 {
            return Metrics {
                settling_s: None,
                rms_mm: 0.0,
                max_mm: 0.0,
                final_mm: 0.0,
                final_spread_mm: 0.0,
                overshoot_mm: 0.0,
                progress_m: 0.0,
                progress_fraction: 0.0,
                finished: false,
                duration_s: 0.0,
            };
        }
        let e: Vec<f32> = s.iter().map(|x| x.e_mm).collect();
        let tail = &e[n - (n / 4).max(1).min(n)..];
        let final_mm = mean(tail);
        let (lo, hi) = tail
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let final_spread_mm = if tail.is_empty() { 0.0 } else { hi - lo };
        // The first index from which every sample is within the band.
        let mut settle = n;
        for i in (0..n).rev() {
            if (e[i] - final_mm).abs() <= Self::BAND_MM {
                settle = i;
            } else {
                break;
            }
        }
        let settled = n > 0 && settle <= n - tail.len();
        let from = if settled { settle } else { n - tail.len() };
        let window = &e[from..];
        let rms_mm =
            (window.iter().map(|v| v * v).sum::<f32>() / window.len().max(1) as f32).sqrt();
        let max_mm = window.iter().fold(0.0f32, |m, v| m.max(v.abs()));
        let sign = e.first().copied().unwrap_or(0.0).signum();
        let overshoot_mm = if sign == 0.0 {
            0.0
        } else {
            e.iter().fold(0.0f32, |m, &v| m.max(-sign * v))
        };
        let (progress_m, progress_fraction) = progress(trace);
        Metrics {
            settling_s: settled.then(|| s[settle].t_s),
            rms_mm,
            max_mm,
            final_mm,
            final_spread_mm,
            overshoot_mm,
            progress_m,
            progress_fraction,
            finished: s.last().is_some_and(|x| x.finished),
            duration_s: s.last().map_or(0.0, |x| x.t_s),
        }
    }

    /// The settling time as text: `12.3 s` or `not settled`.
    pub fn settling_text(&self) -> String {
        match self.settling_s {
            Some(t) => format!("{t:.1} s"),
            None => "not settled".into(),
        }
    }

    /// A few lines for a terminal.
    pub fn summary(&self) -> String {
        format!(
            "settling time       {}\n\
             RMS |e| settled     {:.1} mm\n\
             max |e| settled     {:.1} mm\n\
             standing error      {:+.1} mm (spread {:.1} mm over the last quarter)\n\
             overshoot           {:.1} mm\n\
             progress            {:.2} m ({:.2} {})\n",
            self.settling_text(),
            self.rms_mm,
            self.max_mm,
            self.final_mm,
            self.final_spread_mm,
            self.overshoot_mm,
            self.progress_m,
            self.progress_fraction,
            if self.finished {
                "of the path, end reached"
            } else {
                "of the path / laps"
            },
        )
    }
}

fn mean(v: &[f32]) -> f32 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f32>() / v.len() as f32
    }
}

/// (metres along the path, fraction or laps).
fn progress(trace: &Trace) -> (f32, f32) {
    let pts = trace.points();
    match &trace.path {
        PathSpec::Circle { center, radius } => {
            let laps = swept(&pts, *center) / std::f32::consts::TAU;
            (laps * std::f32::consts::TAU * radius / 1000.0, laps)
        }
        PathSpec::Ellipse { focus1, focus2, k } => {
            let c = ((focus1.0 + focus2.0) / 2.0, (focus1.1 + focus2.1) / 2.0);
            let a = k / 2.0;
            let f = (focus2.0 - focus1.0).hypot(focus2.1 - focus1.1) / 2.0;
            let b = (a * a - f * f).max(0.0).sqrt();
            // Ramanujan's perimeter.
            let h = ((a - b) / (a + b)).powi(2);
            let perimeter =
                std::f32::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
            let laps = swept(&pts, c) / std::f32::consts::TAU;
            (laps * perimeter / 1000.0, laps)
        }
        PathSpec::Polyline { points, closed } | PathSpec::Arcs { points, closed } => {
            let mut segs: Vec<((f32, f32), (f32, f32))> =
                points.windows(2).map(|w| (w[0], w[1])).collect();
            if *closed && let (Some(&a), Some(&b)) = (points.last(), points.first()) {
                segs.push((a, b));
            }
            let total: f32 = segs.iter().map(|(a, b)| len(*a, *b)).sum();
            let Some(last) = trace.samples.last() else {
                return (0.0, 0.0);
            };
            let seg = last.segment.min(segs.len().saturating_sub(1));
            let before: f32 = segs[..seg].iter().map(|(a, b)| len(*a, *b)).sum();
            let (a, b) = segs[seg];
            let l = len(a, b);
            let t = if l > 0.0 {
                (((last.pose.x - a.0) * (b.0 - a.0) + (last.pose.y - a.1) * (b.1 - a.1)) / (l * l))
                    .clamp(0.0, 1.0)
            } else {
                0.0
            };
            let along = before + t * l;
            (
                along / 1000.0,
                if total > 0.0 { along / total } else { 0.0 },
            )
        }
    }
}

fn len(a: (f32, f32), b: (f32, f32)) -> f32 {
    (b.0 - a.0).hypot(b.1 - a.1)
}

/// The angle swept counter-clockwise around `c`, rad (unwrapped).
fn swept(pts: &[(f32, f32)], c: (f32, f32)) -> f32 {
    let ang = |p: &(f32, f32)| (p.1 - c.1).atan2(p.0 - c.0);
    pts.windows(2)
        .map(|w| {
            let d = ang(&w[1]) - ang(&w[0]);
            fuzzy_runtime::kinematics::wrap_angle(d)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::Sample;
    use crate::spec::OwnedPathSpec;
    use fuzzy_runtime::kinematics::{Pose, Wheels};

    fn trace(path: OwnedPathSpec, pts: &[(f32, f32, f32)]) -> Trace {
        let samples = pts
            .iter()
            .enumerate()
            .map(|(i, &(x, y, e))| Sample {
                t_s: i as f32,
                pose: Pose { x, y, phi: 0.0 },
                e_mm: e,
                de_mm_s: 0.0,
                raw: [0, 0],
                cmd: [0, 0],
                wheels: Wheels::default(),
                segment: 0,
                finished: false,
            })
            .collect();
        Trace {
            path,
            samples,
            period_s: 1.0,
        }
    }

    #[test]
    fn settling_rms_and_overshoot_by_hand() {
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        // e: 300, 200, 100, −40 (overshoot 40), then 10 ×8.
        let mut es = vec![300.0, 200.0, 100.0, -40.0];
        es.extend([10.0; 8]);
        let pts: Vec<_> = es.iter().map(|&e| (1000.0, 0.0, e)).collect();
        let m = Metrics::of(&trace(circle.clone(), &pts));
        // Last quarter: 3 samples of 10 → ē = 10; −40 is 50 away, so it
        // settles at index 4 (t = 4 s); RMS and max are 10.
        assert_eq!(m.settling_s, Some(4.0));
        assert!((m.rms_mm - 10.0).abs() < 1e-4 && (m.max_mm - 10.0).abs() < 1e-4);
        assert!((m.overshoot_mm - 40.0).abs() < 1e-4);
        assert!((m.final_mm - 10.0).abs() < 1e-4);
        // A limit cycle of ±60 never settles.
        let osc: Vec<_> = (0..40)
            .map(|i| (1000.0, 0.0, if i % 2 == 0 { 60.0 } else { -60.0 }))
            .collect();
        let m = Metrics::of(&trace(circle, &osc));
        assert_eq!(m.settling_s, None);
        assert!((m.rms_mm - 60.0).abs() < 1e-3);
        assert!((m.final_spread_mm - 120.0).abs() < 1e-3);
    }

    #[test]
    fn progress_by_hand() {
        // A quarter of a 1 m circle: π/2 · 1 m.
        let circle = PathSpec::Circle {
            center: (0.0, 0.0),
            radius: 1000.0,
        };
        let pts: Vec<_> = (0..=10)
            .map(|i| {
                let a = i as f32 / 10.0 * std::f32::consts::FRAC_PI_2;
                (1000.0 * a.cos(), 1000.0 * a.sin(), 0.0)
            })
            .collect();
        let m = Metrics::of(&trace(circle, &pts));
        assert!((m.progress_m - std::f32::consts::FRAC_PI_2).abs() < 1e-3);
        assert!((m.progress_fraction - 0.25).abs() < 1e-4);
        // Half-way along an open 2 m polyline.
        let line = PathSpec::Polyline {
            points: vec![(0.0, 0.0), (2000.0, 0.0)],
            closed: false,
        };
        let m = Metrics::of(&trace(line, &[(0.0, 0.0, 0.0), (1000.0, 30.0, -30.0)]));
        assert!((m.progress_m - 1.0).abs() < 1e-4 && (m.progress_fraction - 0.5).abs() < 1e-4);
    }
}
