//! The table strategy: the control surface sampled at build time on a grid,
//! read back by branch-free interpolation, with every step sized for 8-bit
//! MCUs: indices, fractions and weights are bytes, products are 8×8 bits.
//!
//! - Each axis runs from the input's outermost breakpoint to the other
//!   (inputs beyond are clamped first: every shape is flat there); each cell
//!   between two breakpoints is split into `density` sub-cells, or into one
//!   where the surface is affine along the axis ([`affine_cells`]: the
//!   plateaus of trapezoids, most often), if that meets the tolerance.
//! - Equal sub-cells ([`AxisMap`]): the input maps to its grid coordinate
//!   (an index byte and a fraction byte) by one 16-bit multiply and a shift,
//!   `((clamp(x) − lo)·k) >> shift`. The scale is rounded down, so nodes sit
//!   where that map puts them (within 1 % of the breakpoints'
//!   subdivision), the last a little beyond the range: its entries are
//!   extended from the range's end so the interpolation is exact there.
//! - Unequal sub-cells whose breakpoints lie on a lattice of equal cells
//!   ([`Lattice`]): the same map onto the lattice, then a base and a slope
//!   read per lattice cell and one multiply; nodes on the breakpoints.
//!   Others: a clamped multiply-shift per breakpoint cell.
//! - One input: linear interpolation between two entries.
//! - Two inputs: each sub-cell is split into two triangles along one of its
//!   diagonals: the same diagonal everywhere (no table, no read) where that
//!   meets the tolerance, else chosen at build time per sub-cell as the one
//!   that fits the surface better, so that the kinks of min AND along the
//!   diagonals of each breakpoint cell fall on triangle edges; one mask byte
//!   per sub-cell (bits beyond [`MASK_SPLITS_UP_TO`] sub-cells). With the
//!   split mirrored to the
//!   main diagonal (`fx ^ mask`), the value is the convex combination
//!   `v00·(1 − max) + vM·(max − min) + v11·min` of three entries, with
//!   `max`, `min` of `(fx, fy)` ([`super::ops::Op::Tri`]): three reads.
//! - Entries are the narrowest type (`u8`, `i8`, `u16`, `i16`, `i32`) that
//!   holds `(value − offset)·2^shift`, with the most fraction bits that fit.

use fuzzy_dsl::ir::Controller;

use super::model::{Model, ModelInput};

use super::bound::{self, Tracker};
use super::ops::{Builder, Failed, Program, Table, Ty, V};
use super::{Budget, LowerError, LowerOptions, Plan, Strategy, Task, Unsupported};

/// Fraction bits of the grid coordinate (interpolation weights).
pub const FRAC_BITS: u32 = 8;
/// Densities tried when choosing automatically.
pub const DENSITIES: [u32; 14] = [1, 2, 3, 4, 5, 6, 7, 8, 10, 12, 16, 24, 32, 64];
/// The largest density taken: a table has at most [`MAX_NODES`] nodes, so
/// one breakpoint cell split further could not be addressed anyway.
pub const MAX_DENSITY: u32 = 1 << 12;
/// The most nodes a table may have (its index is 16 bits).
pub const MAX_NODES: usize = 1 << 16;

/// Refuses a density the table strategy cannot take: 0, above
/// [`MAX_DENSITY`], or neither a power of two nor one of [`DENSITIES`].
pub fn check_density(n: u32) -> Result<(), LowerError> {
    if n == 0 || n > MAX_DENSITY {
        return Err(LowerError::Unsupported(Unsupported::DensityRange {
            density: n,
            max: MAX_DENSITY,
        }));
    }
    if !(n.is_power_of_two() || DENSITIES.contains(&n)) {
        return Err(LowerError::Unsupported(Unsupported::Density { density: n }));
    }
    Ok(())
}

/// Nodes per table at density `n`, counted before anything is allocated
/// (saturating: a count that does not fit is above [`MAX_NODES`] anyway).
pub fn table_nodes(c: &Controller, n: u32) -> usize {
    Model::classic(c).map_or(usize::MAX, |m| nodes(&m, n))
}

/// Nodes per table of `c` at density `n` (saturating).
fn nodes(c: &Model, n: u32) -> usize {
    nodes_within(c, n, None)
}

/// Nodes per table of `c` at density `n`, the cells of `affine` taking one
/// sub-cell each (saturating).
fn nodes_within(c: &Model, n: u32, affine: Option<&[Vec<bool>]>) -> usize {
    c.inputs
        .iter()
        .enumerate()
        .map(|(k, i)| {
            let cells = i.axis.len() - 1;
            let flat = affine.map_or(0, |a| a[k].iter().filter(|&&f| f).count());
            (cells - flat)
                .saturating_mul(n as usize)
                .saturating_add(flat + 1)
        })
        .fold(1usize, usize::saturating_mul)
}

/// How one output's table entries encode its values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EntryFormat {
    /// The entry type.
    pub ty: Ty,
    /// Value = offset + entry · 2^−shift.
    pub offset: i64,
    /// Fraction bits of an entry, [`MIN_SHIFT`] ..= [`MAX_SHIFT`]: negative
    /// for entries coarser than the output's units (value = offset + entry
    /// · 2^|shift|), which let a narrow entry type span a wide output.
    pub shift: i32,
}

/// The most fraction bits of an entry.
pub const MAX_SHIFT: i32 = 11;
/// The coarsest entry: one unit of it is 2^−MIN_SHIFT (65536) output units.
pub const MIN_SHIFT: i32 = -2 * FRAC_BITS as i32;

impl EntryFormat {
    /// What one unit of an entry is worth, in output units.
    pub fn step(&self) -> f64 {
        2f64.powi(-self.shift)
    }

    /// `offset N + entry / 2^shift` (or `· 2^−shift`), for docs.
    fn describe(&self) -> String {
        if self.shift >= 0 {
            format!("offset {} + entry / {}", self.offset, 1u64 << self.shift)
        } else {
            format!("offset {} + entry · {}", self.offset, 1u64 << -self.shift)
        }
    }
}

/// One axis of the grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The breakpoints, from the first to the last: cell edges.
    pub breakpoints: Vec<f64>,
    /// Sub-cells of each breakpoint cell: the density, or 1 where the
    /// surface is affine along the axis ([`affine_cells`]).
    pub cells: Vec<u32>,
    /// Every node, in input units.
    pub nodes: Vec<f64>,
    /// Equal sub-cells: the input's map to its grid coordinate.
    pub map: Option<AxisMap>,
    /// Unequal sub-cells whose breakpoints lie on a lattice of equal cells:
    /// the map through it.
    pub lattice: Option<Lattice>,
}

/// The grid coordinate of an axis of unequal sub-cells, through a lattice
/// of equal cells with every breakpoint on a lattice edge: `map` takes the
/// input to its lattice coordinate `q` (one multiply, as for equal cells),
/// with `b = FRAC_BITS + extra` fraction bits; lattice cell `l = q >> b`
/// starts at grid coordinate `base[l]` and rises by `slope[l] · 2^unit`
/// across it, so the grid coordinate is `base[l] + (f · slope[l] +
/// 2^(b − unit − 1)) >> (b − unit)` for the fraction `f = q mod 2^b`. That
/// is two reads and one 8 × 8-bit multiply (for byte fractions and slopes)
/// more than equal cells take, where a sum of clamped pieces would take one
/// wider multiply per breakpoint cell.
#[derive(Debug, Clone, PartialEq)]
pub struct Lattice {
    /// Input to lattice coordinate (lattice edges at multiples of
    /// `2^(FRAC_BITS + extra)`).
    pub map: LatticeMap,
    /// The grid coordinate at each lattice edge but the last.
    pub base: Vec<i64>,
    /// The grid coordinates each lattice cell spans.
    pub slope: Vec<i64>,
    /// Lattice cells (the tables hold one entry more where the map reaches
    /// the end of the last at the top of the range).
    pub cells: i64,
    /// Fraction bits of the lattice coordinate beyond [`FRAC_BITS`].
    pub extra: u32,
    /// The slopes are in units of `2^unit` grid coordinates.
    pub unit: u32,
}

/// Lattices of at most this many cells are taken.
pub const MAX_LATTICE: i64 = 64;
/// Lattices are taken for axes of at most this many integer inputs (each is
/// fitted to them).
pub const MAX_LATTICE_CODES: i64 = 1 << 17;

/// The map of an input `x` to its grid coordinate `g` (nodes at multiples
/// of `2^FRAC_BITS`) for an axis of equal cells, one multiply and one shift:
/// `g = ((clamp(x, lo, hi) − lo) · k) >> shift`, with `g` below
/// `cells · 2^FRAC_BITS` for every `x`, so no clamp of `g` is needed.
/// Node `j` sits where `g` reaches `j · 2^FRAC_BITS`. `lo` may lie a few
/// units before the first breakpoint (every shape is flat there), chosen so
/// that the rounding of `k` moves the inner breakpoints least from their
/// nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct AxisMap {
    /// Smallest integer mapped (smaller inputs are clamped to it).
    pub lo: i64,
    /// Largest integer mapped.
    pub hi: i64,
    /// The multiplier.
    pub k: i64,
    /// The shift.
    pub shift: u32,
}

impl AxisMap {
    /// `(shift, k)` for `cells` equal cells over a width `w`: in 16 bits
    /// when that keeps the scale within 1 % and the last node within half a
    /// cell of the end, else in 32; none if even 32 bits take no `k >= 1`
    /// (an axis wider than 2^30 units: it takes the per-cell map instead).
    fn scale(w: i64, cells: i64) -> Option<(u32, i64)> {
        let narrow = Self::scale_within(w, cells, 1 << 16)
            .filter(|&(s, k)| k >= 100 && Self::covers(w, cells, (s, k)));
        narrow.or_else(|| Self::scale_within(w, cells, 1 << 30))
    }

    /// The finest `(shift, k)` for `cells` equal cells over a width `w`
    /// whose grid coordinate at the top stays within `limit`.
    fn scale_within(w: i64, cells: i64, limit: i64) -> Option<(u32, i64)> {
        let w = w.max(1);
        let top = cells << FRAC_BITS;
        (0..=40u32)
            .rev()
            .filter(|&s| top.checked_mul(1 << s).is_some_and(|t| t <= limit))
            .map(|s| (s, ((top << s) - 1) / w))
            .find(|&(_, k)| k >= 1)
    }

    /// Whether the last node lies within half a cell of the end.
    fn covers(w: i64, cells: i64, (s, k): (u32, i64)) -> bool {
        let top = cells << FRAC_BITS;
        (w.max(1) * k) >> s >= top - (1 << (FRAC_BITS - 1))
    }

    /// The map for `cells` equal cells from the first breakpoint `first`
    /// (clamped inputs from `lo`) to `hi`, whose inner cell edges (input
    /// units, node numbers) are `inner`; `floor` is the smallest integer the
    /// map may start at. None if no scale fits ([`AxisMap::scale`]).
    fn new(
        first: f64,
        lo: i64,
        hi: i64,
        cells: i64,
        inner: &[(f64, i64)],
        floor: i64,
    ) -> Option<AxisMap> {
        Self::best(first, (lo, hi), cells, inner, floor, Self::scale)
    }

    /// Of the maps from `lo` or up to a cell before it (not below `floor`)
    /// to `hi`, with the scale `scale` gives, the one whose nodes lie
    /// closest to the inner cell edges.
    fn best(
        first: f64,
        (lo, hi): (i64, i64),
        cells: i64,
        inner: &[(f64, i64)],
        floor: i64,
        scale: impl Fn(i64, i64) -> Option<(u32, i64)>,
    ) -> Option<AxisMap> {
        let cell = (hi as f64 - first) / cells as f64;
        let reach = (cell.ceil() as i64).clamp(0, 64);
        let mut best: Option<(f64, AxisMap)> = None;
        for start in ((lo - reach).max(floor)..=lo).rev() {
            let (shift, k) = scale(hi - start, cells)?;
            let m = AxisMap {
                lo: start,
                hi,
                k,
                shift,
            };
            let err = inner
                .iter()
                .map(|&(x, j)| (m.node(j) - x).abs())
                .fold(0.0, f64::max);
            if best.as_ref().is_none_or(|(e, _)| err < *e - 1e-9) {
                best = Some((err, m));
            }
        }
        best.map(|(_, m)| m)
    }

    /// The input value where the coordinate reaches node `j`.
    fn node(&self, j: i64) -> f64 {
        self.lo as f64 + ((j << FRAC_BITS) << self.shift) as f64 / self.k as f64
    }
}

/// How sub-cells are split into triangles (two inputs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Split {
    /// Along the diagonal that fits the surface better, per sub-cell (a
    /// table of the choices).
    Chosen,
    /// Along the main diagonal, everywhere.
    Main,
    /// Along the anti-diagonal, everywhere.
    Anti,
}

/// The shape of a table's grid besides its density.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct GridChoice {
    /// Whether the cells the surface is affine along take one sub-cell
    /// ([`affine_cells`]).
    pub affine: bool,
    /// How sub-cells are split.
    pub split: Split,
}

impl GridChoice {
    /// As plan files write it: `affine chosen`, `full main`, ….
    pub fn text(&self) -> String {
        let split = match self.split {
            Split::Chosen => "chosen",
            Split::Main => "main",
            Split::Anti => "anti",
        };
        format!("{} {split}", if self.affine { "affine" } else { "full" })
    }

    /// Reads [`GridChoice::text`].
    pub fn parse(s: &str) -> Option<GridChoice> {
        let mut w = s.split_whitespace();
        let affine = match w.next()? {
            "affine" => true,
            "full" => false,
            _ => return None,
        };
        let split = match w.next()? {
            "chosen" => Split::Chosen,
            "main" => Split::Main,
            "anti" => Split::Anti,
            _ => return None,
        };
        w.next().is_none().then_some(GridChoice { affine, split })
    }
}

/// The grid of a table plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Sub-cells per breakpoint cell on every axis.
    pub density: u32,
    /// Its shape besides the density.
    pub choice: GridChoice,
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

/// The axis of input `i` at `density`, each breakpoint cell marked in
/// `affine` taking one sub-cell.
fn axis(
    i: &ModelInput,
    density: u32,
    dom: (i64, i64),
    affine: &[bool],
) -> Result<Axis, LowerError> {
    let bp = i.axis.clone();
    let (first, last) = (bp[0], bp[bp.len() - 1]);
    if first >= last {
        return Err(LowerError::Unsupported(Unsupported::EmptyAxis {
            input: i.name.clone(),
        }));
    }
    let cells: Vec<u32> = (0..bp.len() - 1)
        .map(|c| {
            if affine.get(c).copied().unwrap_or(false) {
                1
            } else {
                density
            }
        })
        .collect();
    let widths: Vec<f64> = bp.windows(2).map(|w| w[1] - w[0]).collect();
    let even = |w: &[f64]| {
        w.iter()
            .all(|x| (x - w[0]).abs() < 1e-9 * w[0].abs().max(1.0))
    };
    let lo = (first.floor() as i64).max(dom.0);
    let hi = (last.ceil() as i64).min(dom.1);
    let subs: Vec<f64> = widths
        .iter()
        .zip(&cells)
        .map(|(w, &d)| w / d as f64)
        .collect();
    let total: i64 = cells.iter().map(|&d| d as i64).sum();
    if even(&subs) && hi > lo {
        let mut inner = vec![];
        let mut j = 0i64;
        for (c, &x) in bp[1..bp.len() - 1].iter().enumerate() {
            j += cells[c] as i64;
            inner.push((x, j));
        }
        if let Some(map) = AxisMap::new(first, lo, hi, total, &inner, i.carrier.min()) {
            return Ok(Axis {
                breakpoints: bp,
                cells,
                nodes: (0..=total).map(|j| map.node(j)).collect(),
                map: Some(map),
                lattice: None,
            });
        }
    }
    let mut nodes = vec![];
    for (w, &d) in bp.windows(2).zip(&cells) {
        for k in 0..d {
            nodes.push(w[0] + (w[1] - w[0]) * k as f64 / d as f64);
        }
    }
    nodes.push(last);
    let lattice = if hi > lo {
        Lattice::new(&bp, &cells, lo, hi)
    } else {
        None
    };
    Ok(Axis {
        breakpoints: bp,
        cells,
        nodes,
        map: None,
        lattice,
    })
}

impl Lattice {
    /// The lattice of fewest cells (at most [`MAX_LATTICE`]) with every
    /// breakpoint of `bp` on an edge, over the clamped inputs `lo ..= hi`
    /// (at most [`MAX_LATTICE_CODES`] of them), in the narrowest arithmetic
    /// whose map puts every integer input on the side of each breakpoint
    /// it lies on; none if there is none.
    fn new(bp: &[f64], cells: &[u32], lo: i64, hi: i64) -> Option<Lattice> {
        let (first, last) = (bp[0], bp[bp.len() - 1]);
        let span = last - first;
        if hi - lo > MAX_LATTICE_CODES {
            return None;
        }
        let n = (1..=MAX_LATTICE).find(|&n| {
            bp.iter().all(|&x| {
                let t = (x - first) / span * n as f64;
                (t - t.round()).abs() < 1e-6
            })
        })?;
        // The lattice fraction has FRAC_BITS bits and `extra` more, so that
        // it resolves a 32nd of a sub-cell in the densest cell.
        let most = bp
            .windows(2)
            .zip(cells)
            .map(|(w, &d)| d as f64 * span / (n as f64 * (w[1] - w[0])))
            .fold(1.0, f64::max);
        let extra = (most.log2().ceil() - 3.0).max(0.0);
        // Beyond 2^16 sub-cells to a lattice cell, the per-cell map is the
        // better one (and no arithmetic here could hold it).
        if extra.is_nan() || extra > 16.0 {
            return None;
        }
        let extra = extra as u32;
        let bits = FRAC_BITS + extra;
        let top = n << bits;
        let edges: Vec<(f64, i64)> = bp[1..bp.len() - 1]
            .iter()
            .map(|&x| (x, (((x - first) / span * n as f64).round() as i64) << bits))
            .collect();
        let w = (hi - lo).max(1);
        let map = [16u32, 20, 24, 30].into_iter().find_map(|limit| {
            let s = (0..=40u32)
                .rev()
                .find(|&s| top.checked_mul(1 << s).is_some_and(|t| t <= 1 << limit))?;
            let ideal = (top << s) as f64 / (last - lo as f64);
            if !(1.0..=(1u64 << 40) as f64).contains(&ideal) {
                return None;
            }
            let ks = [ideal.floor() as i64, ideal.ceil() as i64];
            // The ideal offset first, then others up to a whole input (in
            // at most 256 steps each way).
            let c0 = ((lo as f64 - first) * ideal).round() as i64;
            let step = (ks[1] / 256).max(1);
            ks.into_iter()
                .filter(|&k| k >= 1)
                .flat_map(move |k| {
                    (0..=256i64)
                        .map(move |i| i * step)
                        .flat_map(move |d| [c0 + d, c0 - d])
                        .filter(|&c| c >= 0)
                        .map(move |add| LatticeMap {
                            lo,
                            hi,
                            k,
                            add,
                            shift: s,
                        })
                })
                .find(|m| {
                    w * m.k + m.add < 1 << limit && edges.iter().all(|&(x, e)| m.separates(x, e))
                })
        })?;
        Some(Self::fit(bp, cells, map, n, extra))
    }

    /// The bases and slopes of `map`'s lattice cells, each fitted to the
    /// grid coordinates of the integer inputs it holds (on one breakpoint
    /// cell each, as `map` separates them), slopes rounded to a multiple of
    /// a power of two that keeps them in a byte where that costs at most 8
    /// 256ths of a sub-cell.
    fn fit(bp: &[f64], cells: &[u32], map: LatticeMap, n: i64, extra: u32) -> Lattice {
        let bits = FRAC_BITS + extra;
        let one = (1i64 << FRAC_BITS) as f64;
        // The grid coordinate along breakpoint cell `c`'s line at `x`.
        let mut starts = vec![0i64];
        for &d in cells {
            starts.push(starts[starts.len() - 1] + d as i64);
        }
        let line = |c: usize, x: f64| {
            let (p0, p1) = (bp[c], bp[c + 1]);
            (starts[c] as f64 + cells[c] as f64 * (x - p0) / (p1 - p0)) * one
        };
        let cell_of = |x: f64| {
            (0..cells.len())
                .find(|&c| x <= bp[c + 1])
                .unwrap_or(cells.len() - 1)
        };
        let q = |x: i64| map.coordinate(x);
        let last_cell = q(map.hi) >> bits;
        let count = (last_cell + 1).max(n) as usize;
        // Lattice cell `l`'s inputs and the slope of its line per lattice
        // cell, in grid coordinates.
        let mut spans: Vec<Option<(i64, i64)>> = vec![None; count];
        for x in map.lo..=map.hi {
            let l = (q(x) >> bits) as usize;
            let s = spans[l].get_or_insert((x, x));
            s.1 = x;
        }
        let per_cell = |l: usize| -> (usize, f64) {
            let c = match spans[l] {
                Some((a, b)) => cell_of((a + b) as f64 / 2.0),
                None => cell_of(map.node((l as i64) << extra) + 1e-9),
            };
            // Grid coordinates per lattice coordinate, times a lattice cell.
            let (p0, p1) = (bp[c], bp[c + 1]);
            let dg = cells[c] as f64 * one / (p1 - p0);
            let dx = ((1i64 << bits) << map.shift) as f64 / map.k as f64;
            (c, dg * dx)
        };
        let most = (0..count).map(|l| per_cell(l).1).fold(0.0, f64::max);
        let unit = (0..=4u32)
            .find(|&u| (most / (1u64 << u) as f64).round() <= 255.0)
            .unwrap_or(4);
        let t = bits - unit;
        let (mut base, mut slope) = (vec![], vec![]);
        for (l, span) in spans.iter().enumerate() {
            let (c, full) = per_cell(l);
            let s = (full / (1u64 << unit) as f64).round().max(0.0) as i64;
            let partial = |x: i64| ((q(x) - ((l as i64) << bits)) * s + (1 << (t - 1))) >> t;
            let b = match *span {
                Some((a, z)) => {
                    let (lo, hi) = (a..=z)
                        .map(|x| line(c, x as f64) - partial(x) as f64)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                            (lo.min(r), hi.max(r))
                        });
                    ((lo + hi) / 2.0).round()
                }
                None => line(c, map.node((l as i64) << extra)).round(),
            };
            base.push(b.max(0.0) as i64);
            slope.push(s);
        }
        Lattice {
            map,
            cells: n,
            extra,
            unit,
            base,
            slope,
        }
    }
}

/// The map of an input `x` to its lattice coordinate: `(u · k + add) >>
/// shift` for `u = clamp(x, lo, hi) − lo`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LatticeMap {
    /// Smallest integer mapped (smaller inputs are clamped to it).
    pub lo: i64,
    /// Largest integer mapped.
    pub hi: i64,
    /// The multiplier.
    pub k: i64,
    /// Added before the shift.
    pub add: i64,
    /// The shift.
    pub shift: u32,
}

impl LatticeMap {
    /// The coordinate of input `x`, as the code computes it.
    fn coordinate(&self, x: i64) -> i64 {
        ((x.clamp(self.lo, self.hi) - self.lo) * self.k + self.add) >> self.shift
    }

    /// The input where the coordinate reaches `q` (a real number).
    fn node(&self, q: i64) -> f64 {
        self.lo as f64 + ((q << self.shift) - self.add) as f64 / self.k as f64
    }

    /// Whether every integer input below `x` has a coordinate below `e`
    /// and every one above it at least `e` (an integer `x` may go either
    /// way: both cells meet there).
    fn separates(&self, x: f64, e: i64) -> bool {
        let below = if x.fract() == 0.0 { x - 1.0 } else { x.floor() } as i64;
        let above = if x.fract() == 0.0 { x + 1.0 } else { x.ceil() } as i64;
        (below < self.lo || self.coordinate(below) < e)
            && (above > self.hi || self.coordinate(above) >= e)
    }
}

/// Which breakpoint cells of each input the surface is affine along: at
/// sampled values of the other inputs (their breakpoints and four points
/// inside each of their cells), every output at seven points inside the
/// cell lies on the line through its values at the cell's ends, to 10⁻⁹ of
/// their size. Such a cell (a plateau of every term, most often) needs one
/// sub-cell at any density; the bound is measured as for any other table,
/// so a cell wrongly taken as affine costs accuracy, never a false bound.
pub fn affine_cells(c: &Model) -> Vec<Vec<bool>> {
    let samples = |k: usize| -> Vec<f64> {
        let a = &c.inputs[k].axis;
        let mut v = a.clone();
        for w in a.windows(2) {
            v.extend((1..5).map(|t| w[0] + (w[1] - w[0]) * t as f64 / 5.0));
        }
        v
    };
    let n = c.inputs.len();
    let mut r = vec![0.0; c.outputs.len()];
    let (mut r0, mut r1) = (r.clone(), r.clone());
    (0..n)
        .map(|k| {
            let others: Vec<Vec<f64>> = (0..n)
                .map(|j| if j == k { vec![0.0] } else { samples(j) })
                .collect();
            let idx: Vec<(i64, i64)> = others.iter().map(|o| (0, o.len() as i64 - 1)).collect();
            c.inputs[k]
                .axis
                .windows(2)
                .map(|w| {
                    let mut flat = true;
                    let mut x = vec![0.0; n];
                    bound::for_each_point(&idx, |p| {
                        if !flat {
                            return;
                        }
                        for (j, &q) in p.iter().enumerate() {
                            x[j] = others[j][q as usize];
                        }
                        x[k] = w[0];
                        c.eval_into(&x, &mut r0);
                        x[k] = w[1];
                        c.eval_into(&x, &mut r1);
                        for t in 1..8 {
                            let f = t as f64 / 8.0;
                            x[k] = w[0] + (w[1] - w[0]) * f;
                            c.eval_into(&x, &mut r);
                            for o in 0..r.len() {
                                let line = r0[o] + (r1[o] - r0[o]) * f;
                                let size = 1.0 + r0[o].abs() + r1[o].abs();
                                let off = (r[o] - line).abs();
                                if off.is_nan() || off > 1e-9 * size {
                                    flat = false;
                                }
                            }
                        }
                    });
                    flat
                })
                .collect()
        })
        .collect()
}

/// Steps of [`affine_cells`].
fn affine_steps(c: &Model) -> u128 {
    let n = c.inputs.len();
    let samples: Vec<u128> = c
        .inputs
        .iter()
        .map(|i| (i.axis.len() + 4 * (i.axis.len() - 1)) as u128)
        .collect();
    (0..n)
        .map(|k| {
            let others: u128 = (0..n).filter(|&j| j != k).map(|j| samples[j]).product();
            (c.inputs[k].axis.len() - 1) as u128 * others * 9
        })
        .sum::<u128>()
        * c.steps as u128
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
fn splits(c: &Model, ax: &[Axis], vals: &[Vec<f64>]) -> Vec<bool> {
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
        // The offsets that put `lo..=hi` within the type at shift 0 are
        // `hi − tmax ..= lo − tmin`; the centre (signed types) or `lo`
        // (unsigned) is taken within them, so that a range as wide as the
        // type (a full-range `i32` output) still fits.
        let (least, most) = ((hi - tmax as f64).ceil(), (lo - tmin as f64).floor());
        let want = if tmin == 0 {
            lo.floor()
        } else {
            ((lo + hi) / 2.0).round()
        };
        let offset = if least <= most {
            want.clamp(least, most) as i64
        } else {
            want as i64
        };
        let fits = |s: i32| {
            let k = 2f64.powi(s);
            ((lo - offset as f64) * k).round() >= tmin as f64
                && ((hi - offset as f64) * k).round() <= tmax as f64
        };
        if let Some(shift) = (MIN_SHIFT..=MAX_SHIFT).rev().find(|&s| fits(s))
            && out.iter().all(|f: &EntryFormat| f.ty.bytes() != ty.bytes())
        {
            out.push(EntryFormat { ty, offset, shift });
        }
    }
    out
}

/// The entry formats of every output's table, narrowest first; refused if
/// an output's values fit no entry type.
fn all_formats(c: &Model, s: &Surface) -> Result<Vec<Vec<EntryFormat>>, LowerError> {
    s.vals
        .iter()
        .zip(&c.outputs)
        .map(|(v, o)| {
            let f = formats(v);
            if f.is_empty() {
                let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                Err(LowerError::Unsupported(Unsupported::TableEntries {
                    output: o.name.clone(),
                    lo,
                    hi,
                }))
            } else {
                Ok(f)
            }
        })
        .collect()
}

/// Maps input `k` to its grid coordinate, with [`FRAC_BITS`] fraction bits.
/// `prefix` names the input's tables.
fn coordinate(
    b: &mut Builder,
    k: usize,
    (i, prefix): (&ModelInput, &str),
    a: &Axis,
    dom: (i64, i64),
) -> V {
    let x = b.input(k, i.carrier.into());
    let uniform = |b: &mut Builder, m: &AxisMap| {
        // max(min(x, hi) − lo, 0)·k, then the shift: each step fits the
        // input's own width.
        let hi = b.c(m.hi);
        let x = b.min(x, hi);
        let lo = b.c(m.lo);
        let u = b.sub(x, lo);
        let zero = b.c(0);
        let u = b.max(u, zero);
        let p = b.mulc(u, m.k);
        b.shr(p, m.shift)
    };
    if let Some(m) = a.map {
        return uniform(b, &m);
    }
    if let Some(l) = &a.lattice {
        let m = l.map;
        let hi = b.c(m.hi);
        let x = b.min(x, hi);
        let lo = b.c(m.lo);
        let u = b.sub(x, lo);
        let zero = b.c(0);
        let u = b.max(u, zero);
        let p = b.mulc(u, m.k);
        let p = if m.add > 0 { b.addc(p, m.add) } else { p };
        let q = b.shr(p, m.shift);
        let bits = FRAC_BITS + l.extra;
        let cell = b.shr(q, bits);
        let f = b.andc(q, (1 << bits) - 1);
        let base = b.table(Table {
            name: format!("{prefix}_BASE"),
            ty: entry_ty(&l.base),
            data: l.base.clone(),
            doc: format!(
                "the grid coordinate of `{}` at each of {} lattice edges",
                i.name,
                l.base.len()
            ),
        });
        let slope = b.table(Table {
            name: format!("{prefix}_SLOPE"),
            ty: entry_ty(&l.slope),
            data: l.slope.clone(),
            doc: format!(
                "the grid coordinates each lattice cell of `{}` spans",
                i.name
            ),
        });
        let g0 = b.load(base, cell);
        let s = b.load(slope, cell);
        let t = b.mul(f, s);
        let sh = bits - l.unit;
        let t = b.addc(t, 1 << (sh - 1));
        let t = b.shr(t, sh);
        return b.add(g0, t);
    }
    let first = a.breakpoints[0];
    let last = a.breakpoints[a.breakpoints.len() - 1];
    let lo = (first.floor() as i64).max(dom.0);
    let hi = (last.ceil() as i64).min(dom.1);
    let xc = b.clamp(x, lo, hi);
    let mut g: Option<V> = None;
    for (w, &d) in a.breakpoints.windows(2).zip(&a.cells) {
        let cell = (d as i64) << FRAC_BITS;
        let (p0, width) = (w[0], w[1] - w[0]);
        let per_unit = cell as f64 / width;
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
        let t = b.clamp(t, 0, cell);
        g = Some(match g {
            None => t,
            Some(g) => b.add(g, t),
        });
    }
    g.expect("an axis has a cell")
}

/// The narrowest unsigned entry type of non-negative `data`.
fn entry_ty(data: &[i64]) -> Ty {
    let hi = data.iter().copied().max().unwrap_or(0);
    [Ty::U8, Ty::U16]
        .into_iter()
        .find(|t| hi <= t.range().1)
        .unwrap_or(Ty::I32)
}

/// Splits of sub-cells are read as one mask byte per sub-cell (0 or 255)
/// up to this many sub-cells, as bits above.
pub const MASK_SPLITS_UP_TO: usize = 256;

/// Bytes of the split table for `flips`.
fn split_bytes(flips: &[bool]) -> usize {
    if flips.iter().all(|&f| f) || flips.iter().all(|&f| !f) {
        0
    } else if flips.len() <= MASK_SPLITS_UP_TO {
        flips.len()
    } else {
        flips.len().div_ceil(8)
    }
}

/// `f` mirrored (`one − f`, or `255 − f` by a mask when `f` is a byte)
/// where `s` is 1; `mask` is `255·s` when it is at hand.
fn mirror(b: &mut Builder, f: V, s: V, mask: Option<V>, one: i64) -> V {
    let r = b.range(f);
    if r.0 >= 0 && r.1 <= 255 {
        let m = match mask {
            Some(m) => m,
            None => b.mulc(s, 255),
        };
        b.xor(f, m)
    } else {
        let onev = b.c(one);
        let m = b.sub(onev, f);
        b.select(s, m, f)
    }
}

/// Builds the program for `density` with one entry format per output.
fn build(
    c: &Model,
    dom: &[(i64, i64)],
    ax: &[Axis],
    vals: &[Vec<f64>],
    fmts: &[EntryFormat],
    flips: &[bool],
) -> Result<Program, Box<Failed>> {
    let mut b = Builder::new();
    let one = 1i64 << FRAC_BITS;
    let mut idx = vec![];
    let mut frac = vec![];
    let upper: Vec<String> = c.inputs.iter().map(|i| i.name.to_uppercase()).collect();
    for (k, (i, a)) in c.inputs.iter().zip(ax).enumerate() {
        // Inputs whose names differ in case only get their number.
        let prefix = if upper.iter().filter(|u| **u == upper[k]).count() > 1 {
            format!("{}_{k}", upper[k])
        } else {
            upper[k].clone()
        };
        b.during(format!(
            "the grid coordinate of input `{}` ({}..={}, {} nodes)",
            i.name,
            dom[k].0,
            dom[k].1,
            a.nodes.len()
        ));
        let g = coordinate(&mut b, k, (i, &prefix), a, dom[k]);
        // The coordinate within the last cell at most: an index and a
        // byte of fraction (at the very end, 255/256 of the last cell for
        // all of it; the error bound counts it).
        let cells = a.nodes.len() as i64 - 1;
        let last = b.c((cells << FRAC_BITS) - 1);
        let g = b.min(g, last);
        let ii = b.shr(g, FRAC_BITS);
        let f = b.andc(g, one - 1);
        idx.push(ii);
        frac.push(f);
    }
    let tables: Vec<usize> = c
        .outputs
        .iter()
        .zip(vals.iter().zip(fmts))
        .map(|(o, (v, f))| {
            let k = 1.0 / f.step();
            // An entry rounded beyond the output's carrier is taken a step
            // back, so that every interpolated value decodes within it.
            let (cmin, cmax) = (o.carrier.min() as f64, o.carrier.max() as f64);
            let least = ((cmin - f.offset as f64) * k).ceil() as i64;
            let most = ((cmax - f.offset as f64) * k).floor() as i64;
            b.table(Table {
                name: format!("{}_TABLE", o.name.to_uppercase()),
                ty: f.ty,
                data: v
                    .iter()
                    .map(|x| (((x - f.offset as f64) * k).round() as i64).clamp(least, most))
                    .collect(),
                doc: format!("`{}` at every grid node, as {}", o.name, f.describe()),
            })
        })
        .collect();
    let mut outs = vec![];
    b.during(format!(
        "the table interpolation of {}",
        c.outputs
            .iter()
            .map(|o| format!("`{}`", o.name))
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if c.inputs.len() == 1 {
        let i0 = idx[0];
        let i1 = b.addc(i0, 1);
        for (o, (&t, f)) in tables.iter().zip(fmts).enumerate() {
            let v0 = b.load(t, i0);
            let v1 = b.load(t, i1);
            let v = b.tri([v0, v1, v1], frac[0], frac[0], one);
            outs.push((finish(&mut b, v, f), c.outputs[o].carrier.into()));
        }
    } else {
        let nx = ax[0].nodes.len() as i64;
        let (ix, iy) = (idx[0], idx[1]);
        let row = b.mulc(iy, nx - 1);
        let cell = b.add(row, ix);
        let base = b.add(cell, iy);
        let (fl, mask) = if flips.iter().all(|&x| x) {
            (b.c(1), Some(b.c(255)))
        } else if flips.iter().all(|&x| !x) {
            (b.c(0), Some(b.c(0)))
        } else if flips.len() <= MASK_SPLITS_UP_TO {
            let t = b.table(Table {
                name: "SPLITS".into(),
                ty: Ty::U8,
                data: flips.iter().map(|&x| if x { 255 } else { 0 }).collect(),
                doc: "one byte per sub-cell, row by row: 255 where it is split along \
                      its anti-diagonal, else 0"
                    .into(),
            });
            let m = b.load(t, cell);
            (b.andc(m, 1), Some(m))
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
            let byte = b.shr(cell, 3);
            let bits = b.load(t, byte);
            let bit = b.andc(cell, 7);
            let s = b.shrv(bits, bit);
            (b.andc(s, 1), None)
        };
        let fy = frac[1];
        let fx = mirror(&mut b, frac[0], fl, mask, one);
        // Corners of the triangle holding (fx, fy) after the mirror: (0, 0),
        // then (1, 0) where fx >= fy else (0, 1), then (1, 1); in table
        // indices with the mirror undone.
        let t = b.ge(fx, fy);
        let i00 = b.add(base, fl);
        let b11 = b.addc(base, nx + 1);
        let i11 = b.sub(b11, fl);
        let b10 = b.addc(base, 1);
        let i10 = b.sub(b10, fl);
        let b01 = b.addc(base, nx);
        let i01 = b.add(b01, fl);
        let im = b.select(t, i10, i01);
        let w1 = b.max(fx, fy);
        let w2 = b.min(fx, fy);
        for (o, (&tb, f)) in tables.iter().zip(fmts).enumerate() {
            let v00 = b.load(tb, i00);
            let vm = b.load(tb, im);
            let v11 = b.load(tb, i11);
            let v = b.tri([v00, vm, v11], w1, w2, one);
            outs.push((finish(&mut b, v, f), c.outputs[o].carrier.into()));
        }
    }
    b.finish_in_context(outs)
}

/// Rounds an interpolated entry value (with [`FRAC_BITS`] fraction bits) to
/// output units.
///
/// The value is `offset + v · 2^−(FRAC_BITS + shift)`: rounded by a shift
/// where that exponent is negative, exact where it is 0, and a multiply by
/// a power of two for entries coarser still.
fn finish(b: &mut Builder, v: V, f: &EntryFormat) -> V {
    let s = FRAC_BITS as i32 + f.shift.clamp(MIN_SHIFT, MAX_SHIFT);
    let v = match s {
        1.. => {
            let v = b.addc(v, 1 << (s - 1));
            b.shr(v, s as u32)
        }
        0 => v,
        _ => b.mulc(v, 1 << -s),
    };
    b.addc(v, f.offset)
}

/// Everything for one density but the entry formats.
struct Surface {
    axes: Vec<Axis>,
    vals: Vec<Vec<f64>>,
    flips: Vec<bool>,
    choice: GridChoice,
}

/// The grids tried at density `n`: with the cells of `affine` at one
/// sub-cell (where there are such cells), then every cell at `n`; only the
/// one `want` names, if given (a model without affine cells has only the
/// second, whatever `want` says of them).
fn variants(affine: &[Vec<bool>], want: Option<GridChoice>) -> Vec<Option<&[Vec<bool>]>> {
    if !affine.iter().flatten().any(|&f| f) {
        return vec![None];
    }
    match want {
        Some(g) if g.affine => vec![Some(affine)],
        Some(_) => vec![None],
        None => vec![Some(affine), None],
    }
}

/// `s` with each sub-cell split along its main diagonal, then along its
/// anti-diagonal, then as chosen per sub-cell: a fixed split needs no table
/// and no read, and is taken where it keeps the tolerances. One input: `s`.
/// Only the split `want` names, if given.
fn splits_of(s: Surface, want: Option<GridChoice>) -> Vec<Surface> {
    let named = |s: Surface, split: Split| Surface {
        choice: GridChoice { split, ..s.choice },
        ..s
    };
    let all: Vec<Surface> = if s.axes.len() != 2 {
        vec![s]
    } else if s.flips.iter().all(|&f| !f) {
        vec![named(s, Split::Main)]
    } else if s.flips.iter().all(|&f| f) {
        vec![named(s, Split::Anti)]
    } else {
        let fixed = |f: bool, split: Split| Surface {
            axes: s.axes.clone(),
            vals: s.vals.clone(),
            flips: vec![f; s.flips.len()],
            choice: GridChoice { split, ..s.choice },
        };
        vec![fixed(false, Split::Main), fixed(true, Split::Anti), s]
    };
    match want {
        Some(g) => all
            .into_iter()
            .filter(|s| s.choice.split == g.split)
            .collect(),
        None => all,
    }
}

fn surface(c: &Model, n: u32, affine: Option<&[Vec<bool>]>) -> Result<Surface, LowerError> {
    check_density(n)?;
    let nodes = nodes_within(c, n, affine);
    if nodes > MAX_NODES {
        return Err(LowerError::Unsupported(Unsupported::TableNodes {
            nodes,
            max: MAX_NODES,
        }));
    }
    let dom = c.domain();
    let axes: Vec<Axis> = c
        .inputs
        .iter()
        .zip(&dom)
        .enumerate()
        .map(|(k, (i, &d))| axis(i, n, d, affine.map_or(&[][..], |a| &a[k])))
        .collect::<Result<_, _>>()?;
    let total: usize = axes.iter().map(|a| a.nodes.len()).product();
    if total > MAX_NODES {
        return Err(LowerError::Unsupported(Unsupported::TableNodes {
            nodes: total,
            max: MAX_NODES,
        }));
    }
    let mut vals = vec![Vec::with_capacity(total); c.outputs.len()];
    let mut r = vec![0.0; c.outputs.len()];
    let idx: Vec<(i64, i64)> = axes.iter().map(|a| (0, a.nodes.len() as i64 - 1)).collect();
    // Row-major: the last input varies slowest.
    let mut x = vec![0.0; axes.len()];
    // A uniform axis's last node lies a little beyond the last input the
    // code maps (node 0 is the map's start, but the scale is rounded down):
    // sample there at the range's end, then extend the line to the node, so
    // that the interpolation is exact at the end of the range, where the
    // shapes usually have a kink.
    let ends: Vec<Option<(f64, f64)>> = axes
        .iter()
        .map(|a| {
            let m = a.map?;
            let n = a.nodes.len();
            let (prev, last, hi) = (a.nodes[n - 2], a.nodes[n - 1], m.hi as f64);
            (last > hi && hi > prev).then_some((hi, (last - prev) / (hi - prev)))
        })
        .collect();
    bound::for_each_point(&idx, |p| {
        for (k, a) in axes.iter().enumerate() {
            let j = p[k] as usize;
            x[k] = match ends[k] {
                Some((hi, _)) if j == a.nodes.len() - 1 => hi,
                _ => a.nodes[j],
            };
        }
        c.eval_into(&x, &mut r);
        for (o, v) in vals.iter_mut().enumerate() {
            v.push(r[o]);
        }
    });
    let mut stride = 1;
    for (a, end) in axes.iter().zip(&ends) {
        let n = a.nodes.len();
        if let Some((_, ratio)) = *end {
            for v in vals.iter_mut() {
                for k in (0..total).filter(|k| (k / stride) % n == n - 1) {
                    let prev = v[k - stride];
                    v[k] = prev + (v[k] - prev) * ratio;
                }
            }
        }
        stride *= n;
    }
    // An extended entry may lie beyond the output's carrier (a full-range
    // `i32` output): no code could return it, and no entry type might hold it.
    for (v, o) in vals.iter_mut().zip(&c.outputs) {
        for x in v.iter_mut() {
            *x = x.clamp(o.carrier.min() as f64, o.carrier.max() as f64);
        }
    }
    let flips = if axes.len() == 2 {
        splits(c, &axes, &vals)
    } else {
        vec![]
    };
    let choice = GridChoice {
        affine: affine.is_some(),
        split: Split::Chosen,
    };
    Ok(Surface {
        axes,
        vals,
        flips,
        choice,
    })
}

/// Table bytes of `s` with entries `f` (its lattices' included).
fn bytes(s: &Surface, f: &[EntryFormat]) -> usize {
    let nodes = s.vals[0].len();
    let lattices: usize = s
        .axes
        .iter()
        .filter_map(|a| a.lattice.as_ref())
        .map(|l| {
            entry_ty(&l.base).bytes() * l.base.len() + entry_ty(&l.slope).bytes() * l.slope.len()
        })
        .sum();
    f.iter().map(|f| f.ty.bytes() * nodes).sum::<usize>() + split_bytes(&s.flips) + lattices
}

fn plan_of(
    c: &Model,
    opts: &LowerOptions,
    s: &Surface,
    n: u32,
    fmts: &[EntryFormat],
) -> Result<Plan, LowerError> {
    let dom = c.domain();
    let program = build(c, &dom, &s.axes, &s.vals, fmts, &s.flips)
        .map_err(|u| LowerError::unprovable(&c.output_names(), *u))?;
    let flipped =
        (s.axes.len() == 2).then(|| (s.flips.iter().filter(|&&f| f).count(), s.flips.len()));
    let grid = Grid {
        density: n,
        choice: s.choice,
        axes: s.axes.clone(),
        entries: fmts.to_vec(),
        flipped,
    };
    let shape: Vec<String> = s.axes.iter().map(|a| a.nodes.len().to_string()).collect();
    let interp = if s.axes.len() == 1 {
        "linear"
    } else if s.flips.iter().all(|&f| !f) {
        "two triangles per sub-cell, split along its main diagonal"
    } else if s.flips.iter().all(|&f| f) {
        "two triangles per sub-cell, split along its anti-diagonal"
    } else {
        "two triangles per sub-cell, split chosen per sub-cell"
    };
    let ent: Vec<String> = fmts
        .iter()
        .map(|f| format!("{} ({})", f.ty.name(), f.describe()))
        .collect();
    let affine: usize = s
        .axes
        .iter()
        .map(|a| a.cells.iter().filter(|&&d| d < n).count())
        .sum();
    let per = if n == 1 { "sub-cell" } else { "sub-cells" };
    let cells = match affine {
        0 => format!("{n} {per} per breakpoint cell"),
        k => format!(
            "{n} {per} per breakpoint cell, 1 in the {k} where the surface is affine along \
             its axis"
        ),
    };
    let lattices: Vec<String> = c
        .inputs
        .iter()
        .zip(&s.axes)
        .filter_map(|(i, a)| {
            let l = a.lattice.as_ref()?;
            Some(format!(
                "`{}` through a lattice of {} cells",
                i.name, l.cells
            ))
        })
        .collect();
    let lattices = if lattices.is_empty() {
        String::new()
    } else {
        format!(", {}", lattices.join(", "))
    };
    let summary = format!(
        "table: {} nodes ({cells}{lattices}), {interp}, entries {}",
        shape.join("×"),
        ent.join(", ")
    );
    Ok(super::skeleton(
        c,
        opts,
        Strategy::Table,
        program,
        Some(grid),
        summary,
    ))
}

/// The extra special values of the sampled method: nodes and sub-cell centres.
pub(super) fn extra(g: &Grid) -> Vec<Vec<f64>> {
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
fn reference(c: &Model, dom: &[(i64, i64)], opts: &LowerOptions) -> Option<Vec<f64>> {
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

/// Special and random points at most of the sampled screening of a table
/// candidate.
const SCREEN: u128 = 1 << 16;

fn measure(
    c: &Model,
    plan: &mut Plan,
    cache: Option<&[f64]>,
    opts: &LowerOptions,
    budget: &mut Budget,
    measured: usize,
    special: u128,
) -> Result<(), LowerError> {
    let extra = extra(plan.grid.as_ref().expect("a table plan has a grid"));
    let refused = |e: LowerError| match e {
        LowerError::Cost(mut cost) => {
            cost.task = Task::TableCandidates { measured };
            LowerError::Cost(cost)
        }
        e => e,
    };
    match cache {
        Some(r) => {
            let dom: Vec<(i64, i64)> = plan.inputs.iter().map(|i| (i.lo, i.hi)).collect();
            let steps = bound::domain_points(plan) * plan.program.ops.len() as u128;
            budget
                .charge(Task::TableCandidates { measured }, steps)
                .map_err(refused)?;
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
                rounding: None,
            };
        }
        None => {
            // A screening (fewer special points) samples only.
            let prove = special == bound::SPECIAL;
            plan.bound = bound::measure_within(c, plan, &extra, opts, budget, special, prove)
                .map_err(refused)?
        }
    }
    Ok(())
}

/// Steps of sampling the surface at density `n` (nodes, and the splits of
/// two inputs: 25 points per sub-cell).
fn surface_steps(c: &Model, n: u32) -> u128 {
    let nodes = nodes(c, n) as u128;
    let interp = c.steps as u128;
    let splits = if c.inputs.len() == 2 {
        25 * nodes * (interp + 8 * c.outputs.len() as u128)
    } else {
        0
    };
    nodes * interp + splits
}

/// What a search starts from: the reference values over the domain, if
/// kept, and the cells the surface is affine along ([`affine_cells`]).
struct Start {
    cache: Option<Vec<f64>>,
    affine: Vec<Vec<bool>>,
}

/// Charges the surfaces of `densities` (those that can give a table), then
/// finds the affine cells if that and the surfaces of their grids fit too,
/// and computes the reference values over the domain if they and one
/// exhaustive measurement fit as well.
fn start(
    c: &Model,
    dom: &[(i64, i64)],
    densities: &[u32],
    opts: &LowerOptions,
    budget: &mut Budget,
) -> Result<Start, LowerError> {
    let steps: u128 = densities
        .iter()
        .filter(|&&n| check_density(n).is_ok() && nodes(c, n) <= MAX_NODES)
        .map(|&n| surface_steps(c, n))
        .sum::<u128>();
    let pts: u128 = dom.iter().map(|d| (d.1 - d.0) as u128 + 1).product();
    // A table program has some 30 operations per output.
    let per_point = c.steps as u128 + 40 * c.outputs.len() as u128;
    // The surfaces and at least one measurement, the cheaper of exhaustive
    // (with the reference values) and sampled, must fit before any starts.
    let first = if opts.measure {
        let sampled = ((1u128 << 20) + opts.samples as u128) * per_point;
        if pts <= opts.max_exhaustive as u128 {
            sampled.min(pts * per_point)
        } else {
            sampled
        }
    } else {
        0
    };
    let task = Task::TableSearch {
        densities: densities.to_vec(),
    };
    if !budget.fits(steps + first) {
        return Err(budget.refusal(task, steps + first));
    }
    budget.charge(task, steps)?;
    // The search for affine cells, and the surfaces of the grids with them
    // (as many again, at most), only where they fit besides: without them,
    // every cell takes the density.
    let more = affine_steps(c) + steps;
    let affine = if budget.fits(first + more) {
        budget.charge(
            Task::TableSearch {
                densities: densities.to_vec(),
            },
            more,
        )?;
        affine_cells(c)
    } else {
        vec![]
    };
    if !opts.measure || !budget.fits(pts * per_point) {
        return Ok(Start {
            cache: None,
            affine,
        });
    }
    let cache = reference(c, dom, opts);
    if cache.is_some() {
        budget.charge(
            Task::TableSearch {
                densities: densities.to_vec(),
            },
            pts * c.steps as u128,
        )?;
    }
    Ok(Start { cache, affine })
}

fn check_inputs(c: &Model) -> Result<(), LowerError> {
    if c.inputs.is_empty() || c.inputs.len() > 2 {
        return Err(LowerError::Unsupported(Unsupported::TableInputs {
            inputs: c.inputs.len(),
        }));
    }
    Ok(())
}

/// The table strategy: the given density, or the one of fewest bytes that
/// meets every output's tolerance.
pub(super) fn lower(c: &Model, opts: &LowerOptions) -> Result<Plan, LowerError> {
    if c.is_engine() {
        return lower_lazily(c, opts);
    }
    check_inputs(c)?;
    let dom = c.domain();
    let densities: Vec<u32> = match opts.density {
        Some(n) => {
            check_density(n)?;
            vec![n]
        }
        None => c.densities(),
    };
    let mut budget = Budget::new(opts);
    let Start { cache, affine } = start(c, &dom, &densities, opts, &mut budget)?;
    let mut measured = 0;
    let mut cands: Vec<(usize, usize, Vec<EntryFormat>)> = vec![];
    let mut surfaces = vec![];
    let mut refused = None;
    for &n in &densities {
        for v in variants(&affine, opts.grid) {
            let s = match surface(c, n, v) {
                Ok(s) => s,
                Err(e) => {
                    refused.get_or_insert(e);
                    continue;
                }
            };
            let per = match all_formats(c, &s) {
                Ok(p) => p,
                Err(e) => {
                    refused.get_or_insert(e);
                    continue;
                }
            };
            let widest = per.iter().map(Vec::len).max().unwrap_or(0);
            for s in splits_of(s, opts.grid) {
                for w in 0..widest {
                    let f: Vec<EntryFormat> = per.iter().map(|p| p[w.min(p.len() - 1)]).collect();
                    cands.push((bytes(&s, &f), surfaces.len(), f));
                }
                surfaces.push((n, s));
            }
        }
    }
    // Fewest bytes first; on a tie, the lower density, and at one density
    // the grid with its affine cells at one sub-cell.
    cands.sort_by_key(|c| c.0);
    if let Some(want) = &opts.entries {
        cands.retain(|c| &c.2 == want);
    }
    if opts.density.is_some() {
        // The given density: the narrowest entries of each grid, the
        // first within the tolerances, else those of every cell at it.
        let mut seen = vec![false; surfaces.len()];
        cands.retain(|c| !std::mem::replace(&mut seen[c.1], true));
    }
    let mut last = None;
    let pts: u128 = dom.iter().map(|d| (d.1 - d.0) as u128 + 1).product();
    let prescreen = opts.measure && cache.is_none() && pts > 8 * SCREEN;
    let sampled = LowerOptions {
        max_exhaustive: 0,
        samples: opts.samples.min(SCREEN as u64),
        ..opts.clone()
    };
    for (_, si, f) in cands {
        let (n, s) = &surfaces[si];
        let mut plan = match plan_of(c, opts, s, *n, &f) {
            Ok(p) => p,
            Err(e) => {
                last = Some(Err(e));
                continue;
            }
        };
        // On a domain too large for the reference values to be kept, a
        // candidate is first measured at sampled points, a subset of the
        // domain: one over the tolerance there is over it in truth (its
        // worst point is a witness), so it is refused for a fraction of the
        // work: exhaustively measured, it would be too; measured by
        // sampling, the larger sample would at best miss that point.
        if prescreen && opts.density.is_none() {
            measure(c, &mut plan, None, &sampled, &mut budget, measured, SCREEN)?;
            if super::check_tolerance(&plan).is_err() {
                measured += 1;
                last = Some(Ok(plan));
                continue;
            }
        }
        measure(
            c,
            &mut plan,
            cache.as_deref(),
            opts,
            &mut budget,
            measured,
            bound::SPECIAL,
        )?;
        measured += 1;
        if super::check_tolerance(&plan).is_ok() {
            return Ok(plan);
        }
        last = Some(Ok(plan));
    }
    match last {
        Some(Ok(p)) => Ok(p),
        Some(Err(e)) => Err(e),
        // Why the first density had no grid (every density, then), else
        // that none was tried.
        None => Err(refused.unwrap_or(LowerError::Unsupported(Unsupported::NoGrid { densities }))),
    }
}

/// The table strategy for an engine, whose reference costs far more per
/// point than the fixed-point class's: the same choice as [`lower`] (the
/// fewest bytes within the tolerances, the lower density on a tie), but
/// each density's surface is sampled only when a table of it could still
/// have fewer bytes than the best found (at least a byte per node and
/// output), and charged to the budget just before.
fn lower_lazily(c: &Model, opts: &LowerOptions) -> Result<Plan, LowerError> {
    check_inputs(c)?;
    let dom = c.domain();
    let densities: Vec<u32> = match opts.density {
        Some(n) => {
            check_density(n)?;
            vec![n]
        }
        None => c.densities(),
    };
    let mut budget = Budget::new(opts);
    let Start { cache, affine } = start(c, &dom, &densities[..1], opts, &mut budget)?;
    let mut best: Option<(usize, Plan)> = None;
    let mut last: Option<Result<Plan, LowerError>> = None;
    let mut refused = None;
    let mut measured = 0;
    'densities: for (k, &n) in densities.iter().enumerate() {
        for (j, v) in variants(&affine, opts.grid).into_iter().enumerate() {
            let count = nodes_within(c, n, v);
            let least = count.saturating_mul(c.outputs.len());
            if best.as_ref().is_some_and(|(b, _)| least >= *b) {
                // The first variant has the fewest nodes, and a higher
                // density has more.
                if j == 0 {
                    break 'densities;
                }
                continue;
            }
            if count > MAX_NODES {
                refused.get_or_insert(LowerError::Unsupported(Unsupported::TableNodes {
                    nodes: count,
                    max: MAX_NODES,
                }));
                break 'densities;
            }
            // The first density's grids are charged by `start`.
            if k > 0 {
                budget.charge(
                    Task::TableSearch { densities: vec![n] },
                    surface_steps(c, n),
                )?;
            }
            let (s, per) = match surface(c, n, v).and_then(|s| all_formats(c, &s).map(|f| (s, f))) {
                Ok(s) => s,
                Err(e) => {
                    refused.get_or_insert(e);
                    continue;
                }
            };
            let widest = per.iter().map(Vec::len).max().unwrap_or(0);
            for s in splits_of(s, opts.grid) {
                for w in 0..widest {
                    let f: Vec<EntryFormat> = per.iter().map(|p| p[w.min(p.len() - 1)]).collect();
                    if opts.entries.as_ref().is_some_and(|want| *want != f) {
                        continue;
                    }
                    let bytes = bytes(&s, &f);
                    if best.as_ref().is_some_and(|(b, _)| bytes >= *b) {
                        continue;
                    }
                    let mut plan = match plan_of(c, opts, &s, n, &f) {
                        Ok(p) => p,
                        Err(e) => {
                            last = Some(Err(e));
                            continue;
                        }
                    };
                    measure(
                        c,
                        &mut plan,
                        cache.as_deref(),
                        opts,
                        &mut budget,
                        measured,
                        bound::SPECIAL,
                    )?;
                    measured += 1;
                    if super::check_tolerance(&plan).is_ok() {
                        // Wider entries of this grid have more bytes.
                        best = Some((bytes, plan));
                        break;
                    }
                    last = Some(Ok(plan));
                    if opts.density.is_some() {
                        // The given density: the narrowest entries of each
                        // grid.
                        break;
                    }
                }
            }
        }
    }
    match (best, last) {
        (Some((_, p)), _) | (None, Some(Ok(p))) => Ok(p),
        (None, Some(Err(e))) => Err(e),
        (None, None) => {
            Err(refused.unwrap_or(LowerError::Unsupported(Unsupported::NoGrid { densities })))
        }
    }
}

/// `(density, table bytes, max error over all outputs, how it was
/// measured)` for each of `densities` with the narrowest entries, measured
/// as [`super::lower`] does; on a domain too large for its reference values
/// to be kept (over 2²³ values), by the sampled method, which the rows say.
pub fn table_tradeoff(
    c: &Controller,
    densities: &[u32],
) -> Result<Vec<(u32, usize, f64, bound::Method)>, LowerError> {
    tradeoff(&Model::classic(c)?, densities)
}

/// [`table_tradeoff`] of a model.
pub fn tradeoff(
    c: &Model,
    densities: &[u32],
) -> Result<Vec<(u32, usize, f64, bound::Method)>, LowerError> {
    check_inputs(c)?;
    let opts = LowerOptions::default();
    let dom = c.domain();
    for &n in densities {
        check_density(n)?;
    }
    let mut budget = Budget::new(&opts);
    let Start { cache, affine } = start(c, &dom, densities, &opts, &mut budget)?;
    let opts = match cache {
        Some(_) => opts,
        None => LowerOptions {
            max_exhaustive: 0,
            ..opts
        },
    };
    let mut out = vec![];
    for (k, &n) in densities.iter().enumerate() {
        let s = surface(c, n, variants(&affine, None)[0])?;
        let f: Vec<EntryFormat> = all_formats(c, &s)?.iter().map(|p| p[0]).collect();
        let mut plan = plan_of(c, &opts, &s, n, &f)?;
        measure(
            c,
            &mut plan,
            cache.as_deref(),
            &opts,
            &mut budget,
            k,
            bound::SPECIAL,
        )?;
        out.push((n, plan.table_bytes(), plan.bound.max(), plan.bound.method));
    }
    Ok(out)
}

#[cfg(test)]
#[path = "table_tests.rs"]
mod tests;
