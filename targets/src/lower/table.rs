//! The table strategy: the control surface sampled at build time on a grid
//! aligned with every breakpoint, read back by branch-free interpolation.
//!
//! - Each axis runs from the input's outermost breakpoint to the other
//!   (inputs beyond are clamped first: every shape is flat there); each cell
//!   between two breakpoints is split into `density` sub-cells. An input maps to a grid coordinate with `F` fraction bits by one
//!   multiply-shift (uniform cells) or a clamped sum of them (non-uniform).
//! - One input: linear interpolation between two entries.
//! - Two inputs: each sub-cell is split into two triangles along one of its
//!   diagonals, chosen at build time per sub-cell (one bit each) as the one
//!   that fits the surface better, so that the kinks of min AND along the
//!   diagonals of each breakpoint cell fall on triangle edges. With the split
//!   mirrored to the main diagonal, the value is
//!   `v00 + (vM − v00)·max(fx, fy) + (v11 − vM)·min(fx, fy)`: three reads.
//! - Entries are the narrowest type (`u8`, `i8`, `u16`, `i16`, `i32`) that
//!   holds `(value − offset)·2^shift`, with the most fraction bits that fit.

use fuzzy_dsl::ir::Controller;

use super::bound::{self, Tracker};
use super::ops::{Builder, Program, Table, Ty, Unprovable, V};
use super::{LowerError, LowerOptions, Plan, Strategy};

/// Fraction bits of the grid coordinate (interpolation weights).
pub const FRAC_BITS: u32 = 8;
/// Densities tried when choosing automatically.
pub const DENSITIES: [u32; 14] = [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 64];

/// How one output's table entries encode its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EntryFormat {
    /// The entry type.
    pub ty: Ty,
    /// Value = offset + entry · 2^−shift.
    pub offset: i64,
    /// Fraction bits of an entry.
    pub shift: u32,
}

/// One axis of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The breakpoints, from the first to the last: cell edges.
    pub breakpoints: Vec<f64>,
    /// Every node, in input units.
    pub nodes: Vec<f64>,
}

/// The grid of a table plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Sub-cells per breakpoint cell on every axis.
    pub density: u32,
    /// One per input.
    pub axes: Vec<Axis>,
    /// One per output.
    pub entries: Vec<EntryFormat>,
    /// Two inputs: sub-cells split along the anti-diagonal (of all).
    pub flipped: Option<(usize, usize)>,
}

impl Grid {
    /// Nodes of each table.
    pub fn nodes(&self) -> usize {
        self.axes.iter().map(|a| a.nodes.len()).product()
    }
}

fn axis(i: &fuzzy_dsl::ir::Input, density: u32) -> Result<Axis, LowerError> {
    let mut bp: Vec<f64> = i
        .terms
        .iter()
        .flat_map(|t| t.shape.breakpoints())
        .map(|b| b.clamp(i.lo, i.hi))
        .collect();
    bp.sort_by(f64::total_cmp);
    bp.dedup();
    if bp.len() < 2 {
        bp = vec![i.lo, i.hi];
    }
    if bp[0] >= bp[bp.len() - 1] {
        return Err(LowerError::Unsupported(format!(
            "input `{}` has an empty range",
            i.name
        )));
    }
    let mut nodes = vec![];
    for w in bp.windows(2) {
        for k in 0..density {
            nodes.push(w[0] + (w[1] - w[0]) * k as f64 / density as f64);
        }
    }
    nodes.push(bp[bp.len() - 1]);
    Ok(Axis {
        breakpoints: bp,
        nodes,
    })
}

/// Interpolation weights, as in the emitted code, for a reference split.
fn tri(v: [f64; 4], fx: f64, fy: f64, flip: bool) -> f64 {
    // v = [v00, v10, v01, v11]; mirror x when flipped.
    let (v00, v10, v01, v11, fx) = if flip {
        (v[1], v[0], v[3], v[2], 1.0 - fx)
    } else {
        (v[0], v[1], v[2], v[3], fx)
    };
    let m = if fx >= fy { v10 } else { v01 };
    v00 + (m - v00) * fx.max(fy) + (v11 - m) * fx.min(fy)
}

/// The chosen split of every sub-cell (true: anti-diagonal).
fn splits(c: &Controller, ax: &[Axis], vals: &[Vec<f64>]) -> Vec<bool> {
    let (nx, ny) = (ax[0].nodes.len(), ax[1].nodes.len());
    let mut out = Vec::with_capacity((nx - 1) * (ny - 1));
    let mut r = vec![0.0; c.outputs.len()];
    for iy in 0..ny - 1 {
        for ix in 0..nx - 1 {
            let mut err = [0.0f64; 2];
            for sy in 1..6 {
                for sx in 1..6 {
                    let (fx, fy) = (sx as f64 / 6.0, sy as f64 / 6.0);
                    let x = ax[0].nodes[ix] + fx * (ax[0].nodes[ix + 1] - ax[0].nodes[ix]);
                    let y = ax[1].nodes[iy] + fy * (ax[1].nodes[iy + 1] - ax[1].nodes[iy]);
                    c.eval_into(&[x, y], &mut r);
                    for (o, v) in vals.iter().enumerate() {
                        let q = [
                            v[iy * nx + ix],
                            v[iy * nx + ix + 1],
                            v[(iy + 1) * nx + ix],
                            v[(iy + 1) * nx + ix + 1],
                        ];
                        for (f, e) in err.iter_mut().enumerate() {
                            *e = e.max((tri(q, fx, fy, f == 1) - r[o]).abs());
                        }
                    }
                }
            }
            out.push(err[1] < err[0] - 1e-9);
        }
    }
    out
}

/// The entry formats that can hold `vals`, narrowest first, each with the
/// most fraction bits that fit.
fn formats(vals: &[f64]) -> Vec<EntryFormat> {
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut out = vec![];
    for ty in [Ty::U8, Ty::I8, Ty::U16, Ty::I16, Ty::I32] {
        let (tmin, tmax) = ty.range();
        let offset = if tmin == 0 {
            lo.floor() as i64
        } else {
            ((lo + hi) / 2.0).round() as i64
        };
        let fits = |s: u32| {
            let k = (1u64 << s) as f64;
            ((lo - offset as f64) * k).round() >= tmin as f64
                && ((hi - offset as f64) * k).round() <= tmax as f64
        };
        if let Some(shift) = (0..12).rev().find(|&s| fits(s))
            && out.iter().all(|f: &EntryFormat| f.ty.bytes() != ty.bytes())
        {
            out.push(EntryFormat { ty, offset, shift });
        }
    }
    out
}

/// Maps input `k` to its grid coordinate, with [`FRAC_BITS`] fraction bits.
fn coordinate(
    b: &mut Builder,
    k: usize,
    i: &fuzzy_dsl::ir::Input,
    a: &Axis,
    n: u32,
    dom: (i64, i64),
) -> V {
    let x = b.input(k, i.carrier.into());
    let first = a.breakpoints[0];
    let last = a.breakpoints[a.breakpoints.len() - 1];
    let lo = (first.floor() as i64).max(dom.0);
    let hi = (last.ceil() as i64).min(dom.1);
    let xc = b.clamp(x, lo, hi);
    let cell = (n as i64) << FRAC_BITS;
    let widths: Vec<f64> = a.breakpoints.windows(2).map(|w| w[1] - w[0]).collect();
    let uniform = widths
        .iter()
        .all(|w| (w - widths[0]).abs() < 1e-9 * widths[0].abs().max(1.0));
    let pieces: Vec<(f64, f64, i64)> = if uniform {
        vec![(first, widths[0], cell * widths.len() as i64)]
    } else {
        a.breakpoints
            .windows(2)
            .map(|w| (w[0], w[1] - w[0], cell))
            .collect()
    };
    let mut g: Option<V> = None;
    for (p0, w, top) in pieces {
        let per_unit = cell as f64 / w;
        let s = (14 - per_unit.log2().floor() as i32).clamp(1, 40) as u32;
        let scale = per_unit * (1u64 << s) as f64;
        let x0 = (p0.floor() as i64).max(lo);
        let k = scale.round() as i64;
        let c0 = ((x0 as f64 - p0) * scale + (1u64 << (s - 1)) as f64).round() as i64;
        let x0v = b.c(x0);
        let t = b.sub(xc, x0v);
        let t = b.mulc(t, k);
        let t = b.addc(t, c0);
        let t = b.shr(t, s);
        let t = b.clamp(t, 0, top);
        g = Some(match g {
            None => t,
            Some(g) => b.add(g, t),
        });
    }
    g.expect("an axis has a cell")
}

/// Builds the program for `density` with one entry format per output.
fn build(
    c: &Controller,
    dom: &[(i64, i64)],
    ax: &[Axis],
    n: u32,
    vals: &[Vec<f64>],
    fmts: &[EntryFormat],
    flips: &[bool],
) -> Result<Program, Unprovable> {
    let mut b = Builder::new();
    let one = 1i64 << FRAC_BITS;
    let mut idx = vec![];
    let mut frac = vec![];
    for (k, (i, a)) in c.inputs.iter().zip(ax).enumerate() {
        let g = coordinate(&mut b, k, i, a, n, dom[k]);
        let cells = a.nodes.len() as i64 - 1;
        let ii = b.shr(g, FRAC_BITS);
        let top = b.c(cells - 1);
        let ii = b.min(ii, top);
        let base = b.mulc(ii, one);
        let f = b.sub(g, base);
        idx.push(ii);
        frac.push(f);
    }
    let tables: Vec<usize> = c
        .outputs
        .iter()
        .zip(vals.iter().zip(fmts))
        .map(|(o, (v, f))| {
            let k = (1u64 << f.shift) as f64;
            b.table(Table {
                name: format!("{}_TABLE", o.name.to_uppercase()),
                ty: f.ty,
                data: v
                    .iter()
                    .map(|x| ((x - f.offset as f64) * k).round() as i64)
                    .collect(),
                doc: format!(
                    "`{}` at every grid node, as offset {} + entry / {}",
                    o.name,
                    f.offset,
                    1u64 << f.shift
                ),
            })
        })
        .collect();
    let mut outs = vec![];
    if c.inputs.len() == 1 {
        let i0 = idx[0];
        let i1 = b.addc(i0, 1);
        for (o, (&t, f)) in tables.iter().zip(fmts).enumerate() {
            let v0 = b.load(t, i0);
            let v1 = b.load(t, i1);
            let d = b.sub(v1, v0);
            let d = b.mul(d, frac[0]);
            let v = b.mulc(v0, one);
            let v = b.add(v, d);
            outs.push((finish(&mut b, v, f), c.outputs[o].carrier.into()));
        }
    } else {
        let nx = ax[0].nodes.len() as i64;
        let (ix, iy) = (idx[0], idx[1]);
        let fl = if flips.iter().all(|&x| x) {
            b.c(1)
        } else if flips.iter().all(|&x| !x) {
            b.c(0)
        } else {
            let mut bytes = vec![0i64; flips.len().div_ceil(8)];
            for (k, &x) in flips.iter().enumerate() {
                bytes[k / 8] |= (x as i64) << (k % 8);
            }
            let t = b.table(Table {
                name: "SPLITS".into(),
                ty: Ty::U8,
                data: bytes,
                doc: "one bit per sub-cell, row by row: 1 where it is split along \
                      its anti-diagonal"
                    .into(),
            });
            let cell = b.mulc(iy, nx - 1);
            let cell = b.add(cell, ix);
            let byte = b.shr(cell, 3);
            let bits = b.load(t, byte);
            let bit = b.andc(cell, 7);
            let s = b.shrv(bits, bit);
            b.andc(s, 1)
        };
        let (fx, fy) = (frac[0], frac[1]);
        let onev = b.c(one);
        let mirrored = b.sub(onev, fx);
        let fx = b.select(fl, mirrored, fx);
        let c0 = b.add(ix, fl);
        let c1 = b.addc(ix, 1);
        let c1 = b.sub(c1, fl);
        let t = b.ge(fx, fy);
        let row0 = b.mulc(iy, nx);
        let row1 = b.addc(row0, nx);
        let i00 = b.add(row0, c0);
        let i11 = b.add(row1, c1);
        let mc = b.select(t, c1, c0);
        let tn = b.mulc(t, nx);
        let mr = b.sub(row1, tn);
        let im = b.add(mr, mc);
        let w1 = b.max(fx, fy);
        let w2 = b.min(fx, fy);
        for (o, (&tb, f)) in tables.iter().zip(fmts).enumerate() {
            let v00 = b.load(tb, i00);
            let v11 = b.load(tb, i11);
            let vm = b.load(tb, im);
            let d1 = b.sub(vm, v00);
            let d1 = b.mul(d1, w1);
            let d2 = b.sub(v11, vm);
            let d2 = b.mul(d2, w2);
            let v = b.mulc(v00, one);
            let v = b.add(v, d1);
            let v = b.add(v, d2);
            outs.push((finish(&mut b, v, f), c.outputs[o].carrier.into()));
        }
    }
    b.finish(outs)
}

/// Rounds an interpolated entry value (with [`FRAC_BITS`] fraction bits) to
/// output units.
fn finish(b: &mut Builder, v: V, f: &EntryFormat) -> V {
    let s = FRAC_BITS + f.shift;
    let v = b.addc(v, 1 << (s - 1));
    let v = b.shr(v, s);
    b.addc(v, f.offset)
}

/// Everything for one density but the entry formats.
struct Surface {
    axes: Vec<Axis>,
    vals: Vec<Vec<f64>>,
    flips: Vec<bool>,
}

fn surface(c: &Controller, n: u32) -> Result<Surface, LowerError> {
    let axes: Vec<Axis> = c
        .inputs
        .iter()
        .map(|i| axis(i, n))
        .collect::<Result<_, _>>()?;
    let total: usize = axes.iter().map(|a| a.nodes.len()).product();
    if total > 1 << 16 {
        return Err(LowerError::Unsupported(format!("{total} nodes per table")));
    }
    let mut vals = vec![Vec::with_capacity(total); c.outputs.len()];
    let mut r = vec![0.0; c.outputs.len()];
    let idx: Vec<(i64, i64)> = axes.iter().map(|a| (0, a.nodes.len() as i64 - 1)).collect();
    let mut rev = idx.clone();
    rev.reverse();
    // Row-major: the last input varies slowest.
    let mut x = vec![0.0; axes.len()];
    bound::for_each_point(&idx, |p| {
        for (k, a) in axes.iter().enumerate() {
            x[k] = a.nodes[p[k] as usize];
        }
        c.eval_into(&x, &mut r);
        for (o, v) in vals.iter_mut().enumerate() {
            v.push(r[o]);
        }
    });
    let flips = if axes.len() == 2 {
        splits(c, &axes, &vals)
    } else {
        vec![]
    };
    Ok(Surface { axes, vals, flips })
}

fn plan_of(
    c: &Controller,
    opts: &LowerOptions,
    s: &Surface,
    n: u32,
    fmts: &[EntryFormat],
) -> Result<Plan, LowerError> {
    let dom = super::domain(c)?;
    let program = build(c, &dom, &s.axes, n, &s.vals, fmts, &s.flips)
        .map_err(|Unprovable(w)| LowerError::Overflow(w))?;
    let flipped =
        (s.axes.len() == 2).then(|| (s.flips.iter().filter(|&&f| f).count(), s.flips.len()));
    let grid = Grid {
        density: n,
        axes: s.axes.clone(),
        entries: fmts.to_vec(),
        flipped,
    };
    let shape: Vec<String> = s.axes.iter().map(|a| a.nodes.len().to_string()).collect();
    let interp = if s.axes.len() == 1 {
        "linear"
    } else {
        "two triangles per sub-cell, split chosen per sub-cell"
    };
    let ent: Vec<String> = fmts
        .iter()
        .map(|f| {
            format!(
                "{} (offset {}, /{})",
                f.ty.name(),
                f.offset,
                1u64 << f.shift
            )
        })
        .collect();
    let summary = format!(
        "table: {} nodes ({n} sub-cells per breakpoint cell), {interp}, entries {}",
        shape.join("×"),
        ent.join(", ")
    );
    super::skeleton(c, opts, Strategy::Table, program, Some(grid), summary)
}

/// The extra special values of the sampled method: nodes and sub-cell centres.
fn extra(g: &Grid) -> Vec<Vec<f64>> {
    g.axes
        .iter()
        .map(|a| {
            let mut v = a.nodes.clone();
            v.extend(a.nodes.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            v
        })
        .collect()
}

/// The reference values over the whole domain, if it is small enough.
fn reference(c: &Controller, dom: &[(i64, i64)], opts: &LowerOptions) -> Option<Vec<f64>> {
    let pts: u128 = dom.iter().map(|d| (d.1 - d.0) as u128 + 1).product();
    if pts > opts.max_exhaustive as u128 || pts * c.outputs.len() as u128 > 1 << 23 {
        return None;
    }
    let mut v = Vec::with_capacity(pts as usize * c.outputs.len());
    let mut xf = vec![0.0; dom.len()];
    let mut r = vec![0.0; c.outputs.len()];
    bound::for_each_point(dom, |x| {
        for (f, &i) in xf.iter_mut().zip(x) {
            *f = i as f64;
        }
        c.eval_into(&xf, &mut r);
        v.extend_from_slice(&r);
    });
    Some(v)
}

fn measure(c: &Controller, plan: &mut Plan, cache: Option<&[f64]>, opts: &LowerOptions) {
    let extra = extra(plan.grid.as_ref().expect("a table plan has a grid"));
    match cache {
        Some(r) => {
            let dom: Vec<(i64, i64)> = plan.inputs.iter().map(|i| (i.lo, i.hi)).collect();
            let p = plan.clone();
            let mut t = Tracker::new(c, &p);
            let n = p.outputs.len();
            let mut k = 0;
            bound::for_each_point(&dom, |x| {
                t.point(x, Some(&r[k..k + n]));
                k += n;
            });
            plan.bound = bound::Bound {
                errors: t.errors,
                method: bound::Method::Exhaustive,
                points: t.points,
            };
        }
        None => plan.bound = bound::measure(c, plan, &extra, opts),
    }
}

fn check_inputs(c: &Controller) -> Result<(), LowerError> {
    if c.inputs.is_empty() || c.inputs.len() > 2 {
        return Err(LowerError::Unsupported(format!(
            "the table strategy takes 1 or 2 inputs, not {}",
            c.inputs.len()
        )));
    }
    Ok(())
}

/// The table strategy: the given density, or the one of fewest bytes that
/// meets every output's tolerance.
pub(super) fn lower(c: &Controller, opts: &LowerOptions) -> Result<Plan, LowerError> {
    check_inputs(c)?;
    let dom = super::domain(c)?;
    let cache = reference(c, &dom, opts);
    let densities: Vec<u32> = match opts.density {
        Some(n) if n.is_power_of_two() => vec![n],
        Some(n) => {
            return Err(LowerError::Unsupported(format!(
                "density {n} is not a power of two"
            )));
        }
        None => DENSITIES.to_vec(),
    };
    let mut cands: Vec<(usize, usize, Vec<EntryFormat>)> = vec![];
    let mut surfaces = vec![];
    for &n in &densities {
        let Ok(s) = surface(c, n) else { continue };
        let per: Vec<Vec<EntryFormat>> = s.vals.iter().map(|v| formats(v)).collect();
        let widest = per.iter().map(Vec::len).max().unwrap_or(0);
        for w in 0..widest {
            let f: Vec<EntryFormat> = per.iter().map(|p| p[w.min(p.len() - 1)]).collect();
            let nodes = s.vals[0].len();
            let bytes =
                f.iter().map(|f| f.ty.bytes() * nodes).sum::<usize>() + s.flips.len().div_ceil(8);
            cands.push((bytes, surfaces.len(), f));
        }
        surfaces.push((n, s));
    }
    cands.sort_by_key(|c| c.0);
    let mut last = None;
    for (_, si, f) in cands {
        let (n, s) = &surfaces[si];
        let mut plan = match plan_of(c, opts, s, *n, &f) {
            Ok(p) => p,
            Err(e) => {
                last = Some(Err(e));
                continue;
            }
        };
        measure(c, &mut plan, cache.as_deref(), opts);
        let ok = super::check_tolerance(&plan);
        if ok.is_ok() || opts.density.is_some() {
            return Ok(plan);
        }
        last = Some(Ok(plan));
    }
    match last {
        Some(Ok(p)) => Ok(p),
        Some(Err(e)) => Err(e),
        None => Err(LowerError::Unsupported("no table grid fits".into())),
    }
}

/// `(density, table bytes, max error over all outputs)` for each of
/// `densities` with the narrowest entries, measured as [`super::lower`] does.
pub fn table_tradeoff(
    c: &Controller,
    densities: &[u32],
) -> Result<Vec<(u32, usize, f64)>, LowerError> {
    check_inputs(c)?;
    let opts = LowerOptions::default();
    let dom = super::domain(c)?;
    let cache = reference(c, &dom, &opts);
    let mut out = vec![];
    for &n in densities {
        let s = surface(c, n)?;
        let f: Vec<EntryFormat> = s.vals.iter().map(|v| formats(v)[0]).collect();
        let mut plan = plan_of(c, &opts, &s, n, &f)?;
        measure(c, &mut plan, cache.as_deref(), &opts);
        out.push((n, plan.table_bytes(), plan.bound.max()));
    }
    Ok(out)
}
