//! What the table strategy and the error bound work on: integer-coded
//! inputs and outputs, and the reference the plan is measured against.
//!
//! A variable's *code* is the integer that carries it in generated code; its
//! [`Encoding`] maps the code to the value it stands for. A controller of
//! the fixed-point class counts its variables in their units (the code is
//! the value); an engine outside it declares codes for its ranges (`.fz`:
//! `in 0.0 ..= 1.0 as 0 ..= 255`), or gets [`auto_codes`]. Lowering works
//! in codes throughout: the reference is evaluated at decoded inputs and its
//! outputs encoded (unrounded), so a plan's error in codes times the
//! output's scale is its error in the output's units.

use fuzzy_dsl::engine::{Enclosure, Engine, TermKind};
use fuzzy_dsl::ir::{Carrier, Controller};

use super::bound::Rounding;
use super::{LowerError, RangeError};

/// How a code stands for a value: `value = offset + scale · code`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encoding {
    /// Units per code.
    pub scale: f64,
    /// The value of code 0.
    pub offset: f64,
}

impl Encoding {
    /// Codes that are the values themselves.
    pub const IDENTITY: Encoding = Encoding {
        scale: 1.0,
        offset: 0.0,
    };

    /// The encoding whose code `codes.0` stands for `range.0` and `codes.1`
    /// for `range.1`.
    pub fn spanning(range: (f64, f64), codes: (i64, i64)) -> Encoding {
        let scale = (range.1 - range.0) / (codes.1 - codes.0) as f64;
        Encoding {
            scale,
            offset: range.0 - codes.0 as f64 * scale,
        }
    }

    /// Whether the codes are the values.
    pub fn is_identity(&self) -> bool {
        *self == Encoding::IDENTITY
    }

    /// The value code `c` stands for.
    pub fn decode(&self, c: f64) -> f64 {
        self.offset + self.scale * c
    }

    /// The (unrounded) code of value `v`.
    pub fn encode(&self, v: f64) -> f64 {
        (v - self.offset) / self.scale
    }
}

/// An input of a [`Model`], in codes.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelInput {
    /// Its name.
    pub name: String,
    /// Its carrier type.
    pub carrier: Carrier,
    /// Its unit, if declared.
    pub unit: Option<String>,
    /// Smallest code of the range (smaller inputs are clamped).
    pub lo: i64,
    /// Largest code of the range.
    pub hi: i64,
    /// The table's cell edges, in codes, increasing: where the reference
    /// may change slope.
    pub axis: Vec<f64>,
    /// Codes near which the sampled bound looks hardest.
    pub special: Vec<f64>,
    /// What a code stands for.
    pub encoding: Encoding,
}

/// An output of a [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct ModelOutput {
    /// Its name.
    pub name: String,
    /// Its carrier type.
    pub carrier: Carrier,
    /// Its unit, if declared.
    pub unit: Option<String>,
    /// The largest error allowed, in the output's units.
    pub tolerance: f64,
    /// What a code stands for.
    pub encoding: Encoding,
    /// Its value where no rule fires.
    pub default: f64,
}

/// The reference a plan is measured against.
#[derive(Debug, Clone)]
enum Reference {
    /// The fixed-point class's interpreter, in units that are codes.
    Classic(Controller),
    /// The engine model's interpreter (fuzzylite's semantics), between
    /// decoded inputs and encoded outputs.
    Engine(Engine),
}

/// Integer-coded inputs and outputs with their reference.
#[derive(Debug, Clone)]
pub struct Model {
    /// The controller's name.
    pub name: String,
    /// Its inputs.
    pub inputs: Vec<ModelInput>,
    /// Its outputs.
    pub outputs: Vec<ModelOutput>,
    /// Steps of one reference evaluation (see [`super::Cost`]).
    pub steps: u64,
    /// The strategy the source asks for, if any.
    pub strategy: Option<super::Strategy>,
    reference: Reference,
}

impl Model {
    /// A controller of the fixed-point class: codes are its units.
    pub fn classic(c: &Controller) -> Result<Model, LowerError> {
        let dom = super::domain(c)?;
        let inputs = c
            .inputs
            .iter()
            .zip(&dom)
            .map(|(i, &(lo, hi))| {
                let mut axis: Vec<f64> = i
                    .terms
                    .iter()
                    .flat_map(|t| t.shape.breakpoints())
                    .map(|b| b.clamp(i.lo, i.hi))
                    .collect();
                axis.sort_by(f64::total_cmp);
                axis.dedup();
                if axis.len() < 2 {
                    axis = vec![i.lo, i.hi];
                }
                ModelInput {
                    name: i.name.clone(),
                    carrier: i.carrier,
                    unit: i.unit.clone(),
                    lo,
                    hi,
                    axis,
                    special: i.terms.iter().flat_map(|t| t.shape.breakpoints()).collect(),
                    encoding: Encoding::IDENTITY,
                }
            })
            .collect();
        let outputs = c
            .outputs
            .iter()
            .map(|o| ModelOutput {
                name: o.name.clone(),
                carrier: o.carrier,
                unit: o.unit.clone(),
                tolerance: o.tolerance,
                encoding: Encoding::IDENTITY,
                default: o.default,
            })
            .collect();
        Ok(Model {
            name: c.name.clone(),
            inputs,
            outputs,
            steps: super::interpreter_steps(c),
            strategy: c.strategy,
            reference: Reference::Classic(c.clone()),
        })
    }

    /// An engine, each variable carried by its declared codes or by
    /// [`auto_codes`]; `defaults` replaces output defaults (a NaN default
    /// has no code).
    pub fn engine(e: &Engine, defaults: &[Option<f64>]) -> Result<Model, ModelError> {
        if let Some(o) = e.outputs.iter().find(|o| o.lock_previous) {
            return Err(ModelError::LockPrevious {
                output: o.name.clone(),
            });
        }
        let mut e = e.clone();
        for (o, d) in e.outputs.iter_mut().zip(defaults) {
            if let Some(d) = d {
                o.default = *d;
            }
        }
        let n_in = e.inputs.len();
        let mut inputs = Vec::new();
        for i in &e.inputs {
            let (a, b) = i.range;
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(ModelError::Range {
                    variable: i.name.clone(),
                    range: i.range,
                });
            }
            let (carrier, codes) = coded(i.carrier, i.codes, i.range, auto_codes(n_in, true));
            let enc = Encoding::spanning(i.range, codes);
            let mut points: Vec<f64> = i.terms.iter().flat_map(|t| kinks(&t.kind)).collect();
            points.retain(|p| p.is_finite());
            let special: Vec<f64> = points.iter().map(|&p| enc.encode(p)).collect();
            let mut axis: Vec<f64> = points
                .iter()
                .filter(|&&p| p > a && p < b)
                .map(|&p| enc.encode(p))
                .chain([codes.0 as f64, codes.1 as f64])
                .collect();
            axis.sort_by(f64::total_cmp);
            axis.dedup();
            inputs.push(ModelInput {
                name: i.name.clone(),
                carrier,
                unit: i.unit.clone(),
                lo: codes.0,
                hi: codes.1,
                axis,
                special,
                encoding: enc,
            });
        }
        // Only outputs whose codes are chosen here need it.
        let reach = if e.outputs.iter().any(|o| o.carrier.is_none()) {
            reach(&e)
        } else {
            vec![(f64::INFINITY, f64::NEG_INFINITY); e.outputs.len()]
        };
        let mut outputs = Vec::new();
        for (k, o) in e.outputs.iter().enumerate() {
            let (a, b) = o.range;
            if !(a.is_finite() && b.is_finite() && a < b) {
                return Err(ModelError::Range {
                    variable: o.name.clone(),
                    range: o.range,
                });
            }
            if o.default.is_nan() {
                return Err(ModelError::NanDefault {
                    output: o.name.clone(),
                });
            }
            // Codes chosen here span the values the engine reaches too: an
            // output not locked to its range may leave it.
            let span = match (o.carrier, o.codes) {
                (None, _) => (a.min(reach[k].0), b.max(reach[k].1)),
                _ => (a, b),
            };
            let (carrier, codes) = coded(o.carrier, o.codes, span, auto_codes(n_in, false));
            outputs.push(ModelOutput {
                name: o.name.clone(),
                carrier,
                unit: o.unit.clone(),
                tolerance: o.tolerance.unwrap_or((b - a) / 100.0),
                encoding: Encoding::spanning(span, codes),
                default: o.default,
            });
        }
        let terms: usize = e.inputs.iter().map(|i| i.terms.len()).sum();
        let rules: usize = e.blocks.iter().map(|b| b.rules.len()).sum();
        // A Mamdani output integrates its fuzzy set at `resolution` points,
        // each over every rule's activated term.
        let integral: usize = e
            .outputs
            .iter()
            .map(|o| {
                o.defuzzifier
                    .map_or(0, |d| d.resolution().unwrap_or(0) as usize)
            })
            .map(|r| r * (rules + 1))
            .sum();
        Ok(Model {
            name: e.name.clone(),
            inputs,
            outputs,
            steps: (terms + 2 * rules + integral + e.inputs.len() + e.outputs.len()).max(1) as u64,
            strategy: e.strategy,
            reference: Reference::Engine(e),
        })
    }

    /// The densities the table search tries: [`super::table::DENSITIES`];
    /// for an engine, whose surface need not be flat between breakpoints,
    /// finer ones too (up to 1,024 sub-cells per cell on one input, 128 on
    /// two).
    pub fn densities(&self) -> Vec<u32> {
        let mut d = super::table::DENSITIES.to_vec();
        if matches!(self.reference, Reference::Engine(_)) {
            match self.inputs.len() {
                1 => d.extend([128, 256, 512, 1024]),
                _ => d.push(128),
            }
        }
        d
    }

    /// The engine the model was made from ([`Model::engine`], with the
    /// defaults it was given); `None` for the fixed-point class.
    pub fn source_engine(&self) -> Option<&Engine> {
        match &self.reference {
            Reference::Engine(e) => Some(e),
            Reference::Classic(_) => None,
        }
    }

    /// Whether the reference is the engine model's interpreter.
    pub fn is_engine(&self) -> bool {
        matches!(self.reference, Reference::Engine(_))
    }

    /// The code domain of each input.
    pub fn domain(&self) -> Vec<(i64, i64)> {
        self.inputs.iter().map(|i| (i.lo, i.hi)).collect()
    }

    /// The reference at `x` (input codes) into `out` (output codes,
    /// unrounded).
    pub fn eval_into(&self, x: &[f64], out: &mut [f64]) {
        match &self.reference {
            Reference::Classic(c) => c.eval_into(x, out),
            Reference::Engine(e) => {
                let v: Vec<f64> = x
                    .iter()
                    .zip(&self.inputs)
                    .map(|(&c, i)| i.encoding.decode(c))
                    .collect();
                let mut state = e.state();
                let mut y = Vec::with_capacity(out.len());
                e.eval_into(&mut state, &v, &mut y);
                for ((slot, y), o) in out.iter_mut().zip(y).zip(&self.outputs) {
                    *slot = o.encoding.encode(y);
                }
            }
        }
    }

    /// Per output, an interval of output codes (unrounded) holding every
    /// value of the reference for input codes `lo[k] ..= hi[k]` (the real
    /// box between them for an engine), or `None` for an output that may be
    /// NaN there; `Err` when the reference cannot be enclosed at all (a
    /// term or norm the interval evaluation does not take). The engine's
    /// interval evaluation ([`Engine::eval_box`]) or the fixed-point
    /// class's ([`Controller::eval_box`]).
    pub fn enclose(&self, lo: &[f64], hi: &[f64]) -> Result<Vec<Option<(f64, f64)>>, String> {
        match &self.reference {
            Reference::Classic(c) => Ok(c
                .eval_box(lo, hi)
                .iter()
                .map(|r| (r.lo.is_finite() && r.hi.is_finite()).then_some((r.lo, r.hi)))
                .collect()),
            Reference::Engine(e) => {
                let (a, b): (Vec<f64>, Vec<f64>) = self
                    .inputs
                    .iter()
                    .zip(lo.iter().zip(hi))
                    .map(|(i, (&l, &h))| {
                        let (x0, x1) = (i.encoding.decode(l), i.encoding.decode(h));
                        (x0.min(x1), x0.max(x1))
                    })
                    .unzip();
                let encl = e.eval_box(&a, &b).map_err(|err| err.to_string())?;
                Ok(encl
                    .iter()
                    .zip(&self.outputs)
                    .map(|(en, o)| match en {
                        Enclosure::Range(r) if r.lo.is_finite() && r.hi.is_finite() => {
                            let (c0, c1) = (o.encoding.encode(r.lo), o.encoding.encode(r.hi));
                            // Outward, for the rounding of the encoding.
                            let slack = 4.0 * f64::EPSILON * c0.abs().max(c1.abs()).max(1.0);
                            Some((c0.min(c1) - slack, c0.max(c1) + slack))
                        }
                        _ => None,
                    })
                    .collect())
            }
        }
    }

    /// The rounding part of the end-to-end bound ([`Rounding`]), for at
    /// most `max_cells` codes: the term
    /// of each code's cell (half a code either side, within the range) is
    /// how far the engine's interval enclosure over it reaches from the
    /// engine's value at the code. `None` for the fixed-point class, whose
    /// inputs are integers.
    ///
    /// Not every cell is enclosed alone: first every 16th code on each
    /// axis is, giving the largest terms so far; then the domain is tiled
    /// in blocks, and a block whose whole enclosure is no wider than those
    /// (for every output) holds no larger term, since each of its cells'
    /// terms is at most that width; any other block is halved, down to
    /// single cells. The result is the largest term of a cell enclosed
    /// alone, so it is proven for every cell. Blocks are shared by two
    /// threads.
    ///
    /// Beyond `max_cells` codes, [`Model::rounding_in_boxes`] within
    /// `max_work` steps.
    pub fn rounding(&self, max_cells: u64, max_work: u64) -> Option<Rounding> {
        let Reference::Engine(e) = &self.reference else {
            return None;
        };
        let dom = self.domain();
        let cells: u128 = dom.iter().map(|d| (d.1 - d.0) as u128 + 1).product();
        if cells > max_cells as u128 {
            // The stage's estimate (`Task::RoundingBound`) counts the same.
            let boxes = max_work / (9 * self.steps).max(1);
            return Some(self.rounding_in_boxes(e, boxes));
        }
        let mut first = Rounder::new(self, e);
        let samples: Vec<Vec<i64>> = dom
            .iter()
            .map(|&(lo, hi)| {
                let mut v: Vec<i64> = (lo..=hi).step_by(16).collect();
                v.push(hi);
                v.dedup();
                v
            })
            .collect();
        if let Err(w) = first.cells_on(&samples) {
            return Some(Rounding::Unproven(w));
        }
        // Blocks of 64 codes on one input, 8×8 on two, 4 per axis beyond.
        let side: i64 = match dom.len() {
            1 => 64,
            2 => 8,
            _ => 4,
        };
        let tiles: Vec<(i64, i64)> = dom.iter().map(|&(lo, hi)| (0, (hi - lo) / side)).collect();
        let mut blocks = vec![];
        super::bound::for_each_point(&tiles, |t| {
            let lo: Vec<i64> = t.iter().zip(&dom).map(|(&k, d)| d.0 + k * side).collect();
            let hi: Vec<i64> = lo
                .iter()
                .zip(&dom)
                .map(|(&l, d)| (l + side - 1).min(d.1))
                .collect();
            blocks.push((lo, hi));
        });
        let all = first.in_two(&blocks, |r, part| {
            for (lo, hi) in part {
                r.block(lo, hi)?;
            }
            Ok(())
        });
        Some(match all {
            Ok((r, _)) => Rounding::Proven {
                max: r.max,
                cells: r.cells,
                boxes: r.boxes,
            },
            Err(w) => Rounding::Unproven(w),
        })
    }

    /// The rounding term over a domain of too many codes to enclose every
    /// cell alone, in at most about `max_boxes` enclosures: any cell's term
    /// is at most the width of the enclosure of any block holding it. Cells
    /// on a grid (some 2¹² of them) give the largest terms seen; blocks
    /// tiling the domain (some 2¹⁰) are halved, widest first, while wider
    /// than both that and a sixteenth of the output's tolerance, each
    /// half's centre cell enclosed too; a single cell counts its own term.
    /// The term is the largest over the cells and the blocks left, so it is
    /// proven wherever the work stops, and looser than the cells' own terms
    /// by how wide the blocks left are.
    pub fn rounding_in_boxes(&self, e: &Engine, max_boxes: u64) -> Rounding {
        let dom = self.domain();
        let n = dom.len();
        let (seeds, pieces): (u64, u64) = match n {
            1 => (4096, 1024),
            2 => (64, 32),
            3 => (16, 10),
            4 => (8, 5),
            5 | 6 => (4, 3),
            _ => (2, 2),
        };
        let grid = |per: u64| -> Vec<Vec<(i64, i64)>> {
            dom.iter()
                .map(|&(lo, hi)| {
                    let w = (hi - lo) as u128 + 1;
                    let k = (per as u128).min(w);
                    (0..k)
                        .map(|j| {
                            let a = lo + (w * j / k) as i64;
                            let b = lo + (w * (j + 1) / k) as i64 - 1;
                            (a, b)
                        })
                        .collect()
                })
                .collect()
        };
        let mut first = Rounder::new(self, e);
        let centres: Vec<Vec<i64>> = grid(seeds)
            .iter()
            .map(|v| v.iter().map(|&(a, b)| a + (b - a) / 2).collect())
            .collect();
        if let Err(w) = first.cells_on(&centres) {
            return Rounding::Unproven(w);
        }
        let axes = grid(pieces);
        let idx: Vec<(i64, i64)> = axes.iter().map(|v| (0, v.len() as i64 - 1)).collect();
        let mut blocks = vec![];
        super::bound::for_each_point(&idx, |p| {
            let (lo, hi): (Vec<i64>, Vec<i64>) =
                p.iter().zip(&axes).map(|(&j, v)| v[j as usize]).unzip();
            blocks.push((lo, hi));
        });
        let target: Vec<f64> = self.outputs.iter().map(|o| o.tolerance / 16.0).collect();
        let per_part = max_boxes.saturating_sub(first.boxes) / 2;
        match first.in_two(&blocks, |r, part| r.refine(part, per_part, &target)) {
            Ok((mut r, left)) => {
                for l in &left {
                    for (m, v) in r.max.iter_mut().zip(l) {
                        *m = m.max(*v);
                    }
                }
                Rounding::Proven {
                    max: r.max,
                    cells: r.cells,
                    boxes: r.boxes,
                }
            }
            Err(w) => Rounding::Unproven(w),
        }
    }

    /// The largest rounding term, per output, of the cells of `codes`
    /// (each enclosed alone).
    #[cfg(test)]
    pub(crate) fn cell_terms(&self, codes: &[Vec<i64>]) -> Vec<f64> {
        let Reference::Engine(e) = &self.reference else {
            return vec![];
        };
        let mut r = Rounder::new(self, e);
        for c in codes {
            r.cell(c).expect("enclosed");
        }
        r.max
    }

    /// The output names, in order.
    pub fn output_names(&self) -> Vec<&str> {
        self.outputs.iter().map(|o| o.name.as_str()).collect()
    }
}

/// The enclosures behind [`Model::rounding`], and the largest term found.
struct Rounder<'a> {
    model: &'a Model,
    e: &'a Engine,
    max: Vec<f64>,
    cells: u64,
    boxes: u64,
}

impl<'a> Rounder<'a> {
    fn new(model: &'a Model, e: &'a Engine) -> Rounder<'a> {
        Rounder {
            model,
            e,
            max: vec![0.0; model.outputs.len()],
            cells: 0,
            boxes: 0,
        }
    }

    /// Encloses the cell of every point of the grid `axes` (its codes per
    /// axis), stopping at the first that cannot be.
    fn cells_on(&mut self, axes: &[Vec<i64>]) -> Result<(), String> {
        let idx: Vec<(i64, i64)> = axes.iter().map(|v| (0, v.len() as i64 - 1)).collect();
        let mut why = Ok(());
        super::bound::for_each_point(&idx, |p| {
            if why.is_ok() {
                let c: Vec<i64> = p.iter().zip(axes).map(|(&j, v)| v[j as usize]).collect();
                why = self.cell(&c);
            }
        });
        why
    }

    /// `work` on each half of `blocks`, in two threads, each from the
    /// terms found so far: this with every term and count merged, and
    /// what each half returned.
    fn in_two<T: Send>(
        mut self,
        blocks: &[(Vec<i64>, Vec<i64>)],
        work: impl Fn(&mut Rounder<'a>, &[(Vec<i64>, Vec<i64>)]) -> Result<T, String> + Sync,
    ) -> Result<(Rounder<'a>, [T; 2]), String> {
        let (a, b) = blocks.split_at(blocks.len() / 2);
        let run = |part: &[(Vec<i64>, Vec<i64>)]| {
            let mut r = Rounder::new(self.model, self.e);
            r.max.clone_from(&self.max);
            let t = work(&mut r, part)?;
            Ok::<_, String>((r, t))
        };
        let (ra, rb) = std::thread::scope(|s| {
            let h = s.spawn(|| run(a));
            let rb = run(b);
            (h.join(), rb)
        });
        let ((x, tx), (y, ty)) = match (ra, rb) {
            (Ok(Ok(x)), Ok(y)) => (x, y),
            (Ok(Err(w)), _) | (_, Err(w)) => return Err(w),
            (Err(_), _) => return Err("the interval evaluation stopped unexpectedly".into()),
        };
        for p in [&x, &y] {
            for (m, v) in self.max.iter_mut().zip(&p.max) {
                *m = m.max(*v);
            }
            self.cells += p.cells;
            self.boxes += p.boxes;
        }
        Ok((self, [tx, ty]))
    }

    /// The enclosure of the engine over the cells of codes `lo ..= hi`
    /// (half a code beyond, within each range).
    fn enclose(&mut self, lo: &[i64], hi: &[i64]) -> Result<Vec<Enclosure>, String> {
        self.boxes += 1;
        let mut a = Vec::with_capacity(lo.len());
        let mut b = Vec::with_capacity(lo.len());
        for ((i, &l), &h) in self.model.inputs.iter().zip(lo).zip(hi) {
            let d = &i.encoding;
            let (r0, r1) = (d.decode(i.lo as f64), d.decode(i.hi as f64));
            let (r0, r1) = (r0.min(r1), r0.max(r1));
            let x0 = d.decode(l as f64 - 0.5).clamp(r0, r1);
            let x1 = d.decode(h as f64 + 0.5).clamp(r0, r1);
            a.push(x0.min(x1));
            b.push(x0.max(x1));
        }
        self.e.eval_box(&a, &b).map_err(|err| err.to_string())
    }

    /// The term of the cell of code `c`.
    fn cell(&mut self, c: &[i64]) -> Result<(), String> {
        let encl = self.enclose(c, c)?;
        let x: Vec<f64> = c
            .iter()
            .zip(&self.model.inputs)
            .map(|(&c, i)| i.encoding.decode(c as f64))
            .collect();
        let mut y = Vec::new();
        self.e.eval_into(&mut self.e.state(), &x, &mut y);
        for ((m, en), &v) in self.max.iter_mut().zip(&encl).zip(&y) {
            match (en, en.interval()) {
                (Enclosure::Range(_), Some(r)) if v.is_finite() => {
                    *m = m.max(r.hi - v).max(v - r.lo);
                }
                _ => {
                    return Err(format!(
                        "an output may be NaN near input {x:?} (a Function term, or a \
                         defuzzifier of an empty set)"
                    ));
                }
            }
        }
        self.cells += 1;
        Ok(())
    }

    /// The widths of the enclosure over the block `lo ..= hi`, per output
    /// (in its units).
    fn widths(&mut self, lo: &[i64], hi: &[i64]) -> Result<Vec<f64>, String> {
        let encl = self.enclose(lo, hi)?;
        encl.iter()
            .map(|en| match en {
                Enclosure::Range(r) => Ok(r.width()),
                Enclosure::MayBeNaN(_) => Err(format!(
                    "an output may be NaN for codes {lo:?} ..= {hi:?} (a Function term, or a \
                     defuzzifier of an empty set)"
                )),
            })
            .collect()
    }

    /// Refines `blocks` (see [`Model::rounding_in_boxes`]) in at most
    /// `limit` enclosures: per output, the largest width of the blocks
    /// left wider than the largest term found.
    fn refine(
        &mut self,
        blocks: &[(Vec<i64>, Vec<i64>)],
        limit: u64,
        target: &[f64],
    ) -> Result<Vec<f64>, String> {
        struct Block {
            key: f64,
            lo: Vec<i64>,
            hi: Vec<i64>,
            w: Vec<f64>,
        }
        impl PartialEq for Block {
            fn eq(&self, o: &Self) -> bool {
                self.key.total_cmp(&o.key).is_eq()
            }
        }
        impl Eq for Block {}
        impl PartialOrd for Block {
            fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(o))
            }
        }
        impl Ord for Block {
            fn cmp(&self, o: &Self) -> std::cmp::Ordering {
                self.key.total_cmp(&o.key)
            }
        }
        let start = self.boxes;
        let key = |w: &[f64]| {
            w.iter()
                .zip(target)
                .map(|(w, t)| w / t.max(f64::MIN_POSITIVE))
                .fold(0.0, f64::max)
        };
        let mut heap = std::collections::BinaryHeap::new();
        for (lo, hi) in blocks {
            let w = self.widths(lo, hi)?;
            heap.push(Block {
                key: key(&w),
                lo: lo.clone(),
                hi: hi.clone(),
                w,
            });
        }
        let mut left = vec![0.0f64; self.max.len()];
        while let Some(b) = heap.pop() {
            let covered =
                b.w.iter()
                    .zip(&self.max)
                    .zip(target)
                    .all(|((w, m), t)| *w <= m.max(*t));
            if covered || self.boxes - start >= limit {
                for (l, w) in left.iter_mut().zip(&b.w) {
                    *l = l.max(*w);
                }
                continue;
            }
            if b.lo == b.hi {
                self.cell(&b.lo)?;
                continue;
            }
            let k = (0..b.lo.len())
                .max_by_key(|&k| b.hi[k] - b.lo[k])
                .unwrap_or(0);
            let m = b.lo[k] + (b.hi[k] - b.lo[k]) / 2;
            let (mut h1, mut l2) = (b.hi.clone(), b.lo.clone());
            h1[k] = m;
            l2[k] = m + 1;
            for (lo, hi) in [(b.lo.clone(), h1), (l2, b.hi.clone())] {
                let centre: Vec<i64> = lo.iter().zip(&hi).map(|(&l, &h)| l + (h - l) / 2).collect();
                self.cell(&centre)?;
                let w = self.widths(&lo, &hi)?;
                heap.push(Block {
                    key: key(&w),
                    lo,
                    hi,
                    w,
                });
            }
        }
        // A block within the largest term found adds nothing.
        for (l, m) in left.iter_mut().zip(&self.max) {
            if *l <= *m {
                *l = 0.0;
            }
        }
        Ok(left)
    }

    /// Every cell of the block `lo ..= hi` has a term at most the largest
    /// found (see [`Model::rounding`]).
    fn block(&mut self, lo: &[i64], hi: &[i64]) -> Result<(), String> {
        let mut stack = vec![(lo.to_vec(), hi.to_vec())];
        while let Some((lo, hi)) = stack.pop() {
            if lo == hi {
                self.cell(&lo)?;
                continue;
            }
            let encl = self.enclose(&lo, &hi)?;
            let narrow = encl.iter().zip(&self.max).all(|(en, &m)| match en {
                Enclosure::Range(r) => r.width() <= m,
                Enclosure::MayBeNaN(_) => false,
            });
            if narrow {
                continue;
            }
            // Halve the longest side.
            let k = (0..lo.len()).max_by_key(|&k| hi[k] - lo[k]).unwrap_or(0);
            let m = lo[k] + (hi[k] - lo[k]) / 2;
            let (mut h1, mut l2) = (hi.clone(), lo.clone());
            h1[k] = m;
            l2[k] = m + 1;
            stack.push((l2, hi));
            stack.push((lo, h1));
        }
        Ok(())
    }
}

/// The smallest and largest finite value of each output of `e` on a grid
/// over its inputs' ranges (4,097 points on one input, 129² on two, 17 per
/// axis on three and four, fewer on more, at most some 2²⁰ points in all):
/// where codes chosen for an output must reach. A value
/// beyond them between grid points is clamped by the code, and the
/// measured bound shows it.
fn reach(e: &Engine) -> Vec<(f64, f64)> {
    let n = e.inputs.len();
    let per: i64 = match n {
        0 | 1 => 4096,
        2 => 128,
        3 | 4 => 16,
        // (per + 1)^n at most 2^20: 15 on five inputs, 9 on six, 6 on
        // seven, 4 on eight.
        _ => (2f64.powf(20.0 / n as f64).floor() as i64 - 1).max(1),
    };
    let dom: Vec<(i64, i64)> = vec![(0, per); n];
    let mut out = vec![(f64::INFINITY, f64::NEG_INFINITY); e.outputs.len()];
    let mut x = vec![0.0; n];
    let mut y = Vec::new();
    let mut state = e.state();
    super::bound::for_each_point(&dom, |p| {
        for ((v, &j), i) in x.iter_mut().zip(p).zip(&e.inputs) {
            *v = i.range.0 + (i.range.1 - i.range.0) * j as f64 / per as f64;
        }
        state = e.state();
        e.eval_into(&mut state, &x, &mut y);
        for (r, &v) in out.iter_mut().zip(&y) {
            if v.is_finite() {
                *r = (r.0.min(v), r.1.max(v));
            }
        }
    });
    out
}

/// The codes an engine's variable gets when it declares none: the whole of
/// `u16` for the inputs of an engine of one input and for every output, the
/// whole of `u8` for the inputs of an engine of two or more (so that its
/// 2¹⁶ input pairs are measured exhaustively).
pub fn auto_codes(inputs: usize, input: bool) -> (Carrier, (i64, i64)) {
    if input && inputs >= 2 {
        (Carrier::U8, (0, 255))
    } else {
        (Carrier::U16, (0, 65535))
    }
}

/// The carrier and codes of a variable: declared, or the carrier's whole
/// range where only the carrier is, or `auto`.
fn coded(
    carrier: Option<Carrier>,
    codes: Option<(i64, i64)>,
    range: (f64, f64),
    auto: (Carrier, (i64, i64)),
) -> (Carrier, (i64, i64)) {
    match (carrier, codes) {
        (Some(c), Some(k)) => (c, k),
        (Some(c), None) => {
            // A carrier alone: the codes are the values where they are
            // whole numbers the carrier holds, else the carrier's range.
            let (a, b) = (range.0.round(), range.1.round());
            if a >= c.min() as f64 && b <= c.max() as f64 && a < b {
                (c, (range.0.ceil() as i64, range.1.floor() as i64))
            } else {
                (c, (c.min(), c.max()))
            }
        }
        (None, _) => auto,
    }
}

/// The points where a term's membership changes slope or jumps (none for a
/// smooth term).
fn kinks(k: &TermKind) -> Vec<f64> {
    match k {
        TermKind::Triangle { a, b, c } => vec![*a, *b, *c],
        TermKind::Trapezoid { a, b, c, d } => vec![*a, *b, *c, *d],
        TermKind::Rectangle { start, end } => vec![*start, *end],
        TermKind::Ramp { start, end } => vec![*start, *end],
        TermKind::Discrete { points } => points.iter().map(|p| p.0).collect(),
        TermKind::Binary { start, .. } => vec![*start],
        TermKind::Spike { center, .. } => vec![*center],
        TermKind::Cosine { center, width } => {
            vec![center - width / 2.0, *center, center + width / 2.0]
        }
        TermKind::SShape { start, end } | TermKind::ZShape { start, end } => {
            vec![*start, (start + end) / 2.0, *end]
        }
        TermKind::Concave { inflection, .. } => vec![*inflection],
        _ => vec![],
    }
}

/// Why an engine has no [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// An output keeps its previous value: fixed-point code is stateless.
    LockPrevious {
        /// The output.
        output: String,
    },
    /// A variable's range is not finite (codes carry a finite range).
    Range {
        /// The variable.
        variable: String,
        /// Its range.
        range: (f64, f64),
    },
    /// An output's default is NaN, which no code stands for.
    NanDefault {
        /// The output.
        output: String,
    },
}

impl ModelError {
    /// The variable it is about.
    pub fn variable(&self) -> &str {
        match self {
            ModelError::LockPrevious { output } | ModelError::NanDefault { output } => output,
            ModelError::Range { variable, .. } => variable,
        }
    }
}

impl std::fmt::Display for ModelError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ModelError::LockPrevious { output } => write!(
                f,
                "output `{output}` keeps its previous value when no rule fires (lock-previous): \
                 fixed-point code is stateless; give it a default instead"
            ),
            ModelError::Range { variable, range } => write!(
                f,
                "`{variable}` ranges over {} ..= {}: fixed-point codes carry a finite range",
                fuzzy_dsl::Num(range.0),
                fuzzy_dsl::Num(range.1)
            ),
            ModelError::NanDefault { output } => write!(
                f,
                "output `{output}` defaults to NaN (its value where no rule fires), which no \
                 integer code stands for: declare a number (`default {output} = 0.0;` in .fz, \
                 or `--default {output}=0`)"
            ),
        }
    }
}

impl std::error::Error for ModelError {}

impl From<RangeError> for LowerError {
    fn from(r: RangeError) -> LowerError {
        LowerError::Range(r)
    }
}
