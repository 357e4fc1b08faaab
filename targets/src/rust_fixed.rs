//! The fixed-point Rust back end: prints a [`Plan`] as a module body.
//!
//! The generated code has typed `Inputs`/`Outputs` structs (named fields,
//! carrier types) and a `pub fn eval(inputs: Inputs) -> Outputs` that
//! computes exactly [`Plan::eval`]: one `let` per value of the plan's
//! program, in the 32-bit word where it fits (the walk and the types are
//! `print`'s, shared with the C back end); on 16-bit targets (AVR), chosen
//! by `cfg(target_pointer_width)`, in the narrowest type its interval
//! allows, with min, max and `>=` as sign masks ([`Widths`]). No `if` or
//! `match`, no float, no allocation, `core` only. Overflow is impossible
//! because every type holds its value's proven interval; table indices are
//! clamped to the table's length (on 16-bit targets read by `get`, whose
//! test the interval always passes) so there is no bounds-check panic;
//! divisions go through `NonZero`, so there is no division-by-zero path
//! either.

use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::quote;

use crate::lower::{Plan, Table, Ty};
use crate::print::{self, Locals, Syntax, Target, Walk};

/// The integer types the evaluation computes in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Widths {
    /// Two evaluations, one chosen by `cfg(target_pointer_width)`:
    /// [`Widths::Narrowest`] on 16-bit targets (AVR), [`Widths::Word`]
    /// elsewhere. The same values either way.
    ByTarget,
    /// Locals in the 32-bit word where a value fits it, min and max by
    /// comparison: no extensions on 32-bit MCUs and hosts.
    Word,
    /// Locals in the narrowest type their proven interval allows, min, max,
    /// clamp and `>=` by sign masks: what an 8-bit MCU computes fastest, and
    /// with no comparison to become a branch where there is no conditional
    /// move.
    Narrowest,
}

/// How to print.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RustOptions {
    /// The name of the evaluation function.
    pub fn_name: String,
    /// The types of its locals.
    pub widths: Widths,
}

impl Default for RustOptions {
    fn default() -> Self {
        RustOptions {
            fn_name: "eval".into(),
            widths: Widths::ByTarget,
        }
    }
}

/// Why a plan could not be printed.
#[derive(Debug, Clone, PartialEq)]
pub enum EmitError {
    /// A name is not usable as a Rust identifier.
    Name {
        /// The name in the controller (or the options).
        name: String,
        /// The identifier it became.
        ident: String,
    },
    /// A division whose dividend may be negative or whose divisor may not
    /// be positive: `NonZero` unsigned division cannot print it.
    Division {
        /// The value of the division.
        value: usize,
        /// The dividend's interval.
        dividend: (i64, i64),
        /// The divisor's interval.
        divisor: (i64, i64),
    },
    /// Two names of one struct are one identifier after the case mapping.
    Collision {
        /// The first name in the controller.
        first: String,
        /// The second.
        second: String,
        /// The identifier both became.
        ident: String,
    },
    /// A constant of the float code that is not finite in its float type
    /// (a term narrower than the type resolves, a value beyond its range).
    Literal {
        /// The constant, as computed in `f64`.
        value: f64,
        /// The float type.
        ty: &'static str,
    },
}

impl std::fmt::Display for EmitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EmitError::Name { name, ident } if name == ident => {
                write!(f, "`{name}` is not a usable Rust name")
            }
            EmitError::Name { name, ident } => {
                write!(f, "`{name}` (as `{ident}`) is not a usable Rust name")
            }
            EmitError::Division {
                value,
                dividend,
                divisor,
            } => write!(
                f,
                "division v{value} of {}..={} by {}..={}: the dividend must be proven \
                 non-negative and the divisor positive",
                dividend.0, dividend.1, divisor.0, divisor.1
            ),
            EmitError::Collision {
                first,
                second,
                ident,
            } => write!(
                f,
                "`{first}` and `{second}` are both `{ident}` in Rust: rename one"
            ),
            EmitError::Literal { value, ty } => write!(
                f,
                "the float code needs the constant {value:e}, which is not a finite {ty}: \
                 a term narrower or a value wider than {ty} resolves"
            ),
        }
    }
}

impl std::error::Error for EmitError {}

/// A field or function name, made by the namer every Rust back end shares.
fn ident(name: &str) -> Result<Ident, EmitError> {
    let id = crate::names::rust_snake(name);
    syn::parse_str::<Ident>(&id).map_err(|_| EmitError::Name {
        name: name.to_string(),
        ident: id,
    })
}

/// The identifiers of `names` (one struct's fields), refused if one is
/// not usable or two are the same.
pub(crate) fn fields<'a>(
    names: impl IntoIterator<Item = &'a str>,
) -> Result<Vec<Ident>, EmitError> {
    let mut out: Vec<(String, Ident)> = vec![];
    for n in names {
        let id = ident(n)?;
        if let Some((first, _)) = out.iter().find(|(_, i)| *i == id) {
            return Err(EmitError::Collision {
                first: first.clone(),
                second: n.to_string(),
                ident: id.to_string(),
            });
        }
        out.push((n.to_string(), id));
    }
    Ok(out.into_iter().map(|(_, i)| i).collect())
}

/// The type's name as a token.
fn ty(t: Ty) -> Ident {
    Ident::new(t.name(), Span::call_site())
}

/// `c` as an expression: a literal, negated when negative.
fn int(c: i64) -> TokenStream {
    let lit = Literal::u64_unsuffixed(c.unsigned_abs());
    if c < 0 { quote!(-#lit) } else { quote!(#lit) }
}

/// The local holding `v`.
fn local(v: usize) -> Ident {
    Ident::new(&format!("v{v}"), Span::call_site())
}

/// The unsigned type of a division computed in `t`, and its width.
fn unsigned(t: Ty) -> (&'static str, Ty) {
    match t {
        Ty::I16 | Ty::U16 | Ty::U8 | Ty::I8 => ("u16", Ty::U16),
        Ty::I32 | Ty::U32 => ("u32", Ty::U32),
        Ty::I64 => ("u64", Ty::I64),
    }
}

/// `min(x, c)` (`is_min`) or `max(x, c)` of an `i16` expression `x` and a
/// constant `c` by a sign mask, in 16 bits though `x − c` may not fit them:
/// `x < c` is read from the signs of `x` and of the wrapped `d = x − c` (for
/// `c >= 0`, `x < c` iff either is negative; for `c < 0`, iff both are), as
/// the C back end does; then min is `c + (d & n)` and max `c + (d & !n)`,
/// wrapping. The mask passes through `black_box` (see `Rust::by_mask`).
fn min_max_i16(x: TokenStream, c: i64, is_min: bool) -> TokenStream {
    let keep = if is_min { quote!() } else { quote!(!) };
    if c == 0 {
        return quote!({
            let x: i16 = #x;
            x & #keep ::core::hint::black_box(x >> 15)
        });
    }
    let join = if c > 0 { quote!(|) } else { quote!(&) };
    let (arg, lit) = (int(c), Literal::i16_suffixed(c as i16));
    let recv = if c < 0 { quote!((#lit)) } else { quote!(#lit) };
    quote!({
        let x: i16 = #x;
        let d = x.wrapping_sub(#arg);
        let n = ::core::hint::black_box((x #join d) >> 15);
        #recv.wrapping_add(d & #keep n)
    })
}

/// The syntax of each operation in Rust.
struct Rust<'a> {
    /// The input fields.
    fields: &'a [Ident],
    /// The type of each division, in order.
    divisions: Vec<Ty>,
    /// How many divisions are steps of restoring division.
    restoring: usize,
    /// The statements so far.
    body: TokenStream,
    /// Whether they read an input (none does when no rule can fire).
    reads_input: bool,
    /// Whether min, max, clamp and `>=` are sign masks ([`Self::by_mask`])
    /// rather than comparisons, and products of bytes 16-bit: for the
    /// narrow locals of 16-bit targets, where a comparison becomes a branch.
    masks: bool,
    /// The pairs `(a, b)` compared so far and the value whose mask local
    /// (`m` and its number) they share.
    shared: Vec<(usize, usize, usize)>,
}

impl Rust<'_> {
    /// Value `v` as an operand of type `t`.
    fn operand(w: &Walk, v: usize, t: Ty) -> TokenStream {
        match w.konst(v) {
            Some(c) if c < 0 => {
                let e = int(c);
                quote!((#e))
            }
            Some(c) => int(c),
            None if w.ty(v) == t => {
                let l = local(v);
                quote!(#l)
            }
            None => {
                let (l, t) = (local(v), ty(t));
                quote!((#l as #t))
            }
        }
    }

    /// Value `v` as type `t`, as a method's argument: as [`Self::operand`],
    /// without the parentheses an argument does not need.
    fn arg(w: &Walk, v: usize, t: Ty) -> TokenStream {
        match w.konst(v) {
            Some(c) => int(c),
            None if w.ty(v) == t => {
                let l = local(v);
                quote!(#l)
            }
            None => {
                let (l, t) = (local(v), ty(t));
                quote!(#l as #t)
            }
        }
    }

    /// The narrowest arithmetic type holding the locals `vs`, the literals
    /// among them and `t`.
    fn common(w: &Walk, vs: &[usize], t: Ty) -> Ty {
        let mut tys: Vec<Ty> = vs
            .iter()
            .map(|&v| match w.konst(v) {
                Some(c) => Ty::arith_for(c, c).unwrap_or(Ty::I64),
                None => w.ty(v),
            })
            .collect();
        tys.push(t);
        Ty::common(&tys)
    }

    /// `e`, computed in `w`, as `t`.
    fn cast(e: TokenStream, w: Ty, t: Ty) -> TokenStream {
        if w == t {
            e
        } else {
            let t = ty(t);
            quote!((#e) as #t)
        }
    }

    fn binary(w: &Walk, k: usize, a: usize, b: usize, op: TokenStream) -> TokenStream {
        let t = w.ty(k);
        let c = Self::common(w, &[a, b], t);
        let (ea, eb) = (Self::operand(w, a, c), Self::operand(w, b, c));
        Self::cast(quote!(#ea #op #eb), c, t)
    }

    /// `min(a, b)` (`Some(true)`), `max(a, b)` (`Some(false)`) or `a >= b`
    /// as 0 or 1 (`None`) by a sign mask `m`, all ones where `a < b`, kept
    /// in a local of its own that min, max and `>=` of one pair share.
    ///
    /// Two bytes: `m` is the high byte of the wrapped 16-bit `a − b`; min is
    /// `b ^ ((a ^ b) & m)`, max `a ^ ((a ^ b) & m)`, `>=` `1 + m`. Else, in
    /// a signed type holding `a`, `b` and `d = a − b`, `m = d >> (bits − 1)`
    /// and min is `b + (d & m)`, max `a − (d & m)`. The mask passes through
    /// `black_box`: LLVM otherwise turns `x & m` back into a select, which
    /// is a branch where there is no conditional move (AVR).
    fn by_mask(
        &mut self,
        w: &Walk,
        k: usize,
        a: usize,
        b: usize,
        is_min: Option<bool>,
    ) -> TokenStream {
        let (ra, rb) = (w.range(a), w.range(b));
        let (j, new) = match self.shared.iter().find(|s| (s.0, s.1) == (a, b)) {
            Some(&(_, _, j)) => (j, false),
            None => {
                self.shared.push((a, b, k));
                (k, true)
            }
        };
        let m = Ident::new(&format!("m{j}"), Span::call_site());
        if print::within(ra, Ty::U8) && print::within(rb, Ty::U8) {
            let (ea, eb) = (Self::operand(w, a, Ty::U8), Self::operand(w, b, Ty::U8));
            if new {
                self.body.extend(quote! {
                    let #m: u8 = ::core::hint::black_box(
                        ((#ea as u16).wrapping_sub(#eb as u16) >> 8) as u8
                    );
                });
            }
            let e = match is_min {
                Some(true) => quote!(#eb ^ ((#ea ^ #eb) & #m)),
                Some(false) => quote!(#ea ^ ((#ea ^ #eb) & #m)),
                None => quote!(#m.wrapping_add(1)),
            };
            return Self::cast(e, Ty::U8, w.ty(k));
        }
        let d = Ty::arith_for(ra.0 - rb.1, ra.1 - rb.0).unwrap_or(Ty::I64);
        if let (Some(c), Some(is_min)) = (w.konst(b), is_min)
            && d != Ty::I16
            && print::within(ra, Ty::I16)
            && print::within((c, c), Ty::I16)
        {
            let e = min_max_i16(Self::operand(w, a, Ty::I16), c, is_min);
            return Self::cast(e, Ty::I16, w.ty(k));
        }
        let c = Self::common(w, &[a, b], d);
        let (ea, eb, t) = (Self::operand(w, a, c), Self::operand(w, b, c), ty(c));
        let sh = Literal::u32_unsuffixed(c.bytes() as u32 * 8 - 1);
        // `x - 0` and `0 + x` are left out (clippy's `identity_op`).
        let zero = w.konst(b) == Some(0);
        let d = if zero {
            ea.clone()
        } else {
            quote!((#ea - #eb))
        };
        if new {
            self.body.extend(quote! {
                let #m: #t = ::core::hint::black_box(#d >> #sh);
            });
        }
        let e = match is_min {
            Some(true) if zero => quote!(#d & #m),
            Some(true) => quote!(#eb + (#d & #m)),
            Some(false) => quote!(#ea - (#d & #m)),
            None => quote!(#m + 1),
        };
        Self::cast(e, c, w.ty(k))
    }

    /// `a op b` (`m`: `wrapping_add`, `wrapping_sub` or `wrapping_mul`) in
    /// wrapping `u16` arithmetic where the operands and the result all lie
    /// in `-32768..=65535` but no 16-bit type holds all three: exact modulo
    /// 2^16, so exact, as the result's type holds it. `None` elsewhere.
    fn wrapping16(w: &Walk, k: usize, a: usize, b: usize, m: &str) -> Option<TokenStream> {
        let sixteen = |r: (i64, i64)| r.0 >= i16::MIN as i64 && r.1 <= u16::MAX as i64;
        let (ra, rb, rk) = (w.range(a), w.range(b), w.range(k));
        if Self::common(w, &[a, b], w.ty(k)) == Ty::I16
            || !(sixteen(ra) && sixteen(rb) && sixteen(rk))
            || !(print::within(rk, Ty::I16) || print::within(rk, Ty::U16))
        {
            return None;
        }
        let u = |v: usize| match w.konst(v) {
            Some(c) => {
                let lit = Literal::u16_unsuffixed(c.rem_euclid(1 << 16) as u16);
                quote!(#lit)
            }
            None if w.ty(v) == Ty::U16 => {
                let l = local(v);
                quote!(#l)
            }
            None => {
                let l = local(v);
                quote!((#l as u16))
            }
        };
        let (ea, eb, m) = (u(a), u(b), Ident::new(m, Span::call_site()));
        Some(Self::cast(quote!(#ea.#m(#eb)), Ty::U16, w.ty(k)))
    }

    fn method(w: &Walk, k: usize, a: usize, c: Ty, m: &str, args: &[TokenStream]) -> TokenStream {
        let ea = Self::operand(w, a, c);
        let m = Ident::new(m, Span::call_site());
        Self::cast(quote!(#ea.#m(#(#args),*)), c, w.ty(k))
    }
}

impl Syntax for Rust<'_> {
    type Expr = TokenStream;

    fn input(&mut self, w: &Walk, k: usize, input: usize) -> TokenStream {
        let f = &self.fields[input];
        self.reads_input = true;
        Self::cast(quote!(inputs.#f), w.p.tys[k], w.ty(k))
    }

    fn add(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if let Some(e) = self
            .masks
            .then(|| Self::wrapping16(w, k, a, b, "wrapping_add"))
            .flatten()
        {
            return e;
        }
        Self::binary(w, k, a, b, quote!(+))
    }

    fn sub(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if let Some(e) = self
            .masks
            .then(|| Self::wrapping16(w, k, a, b, "wrapping_sub"))
            .flatten()
        {
            return e;
        }
        Self::binary(w, k, a, b, quote!(-))
    }

    fn mul(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if let Some(e) = self
            .masks
            .then(|| Self::wrapping16(w, k, a, b, "wrapping_mul"))
            .flatten()
        {
            return e;
        }
        Self::binary(w, k, a, b, quote!(*))
    }

    fn xor(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        Self::binary(w, k, a, b, quote!(^))
    }

    fn shr(&mut self, w: &Walk, k: usize, a: usize, s: u32) -> TokenStream {
        let c = w.ty(a);
        let (ea, s) = (Self::operand(w, a, c), Literal::u32_unsuffixed(s));
        Self::cast(quote!(#ea >> #s), c, w.ty(k))
    }

    fn shr_var(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        let c = w.ty(a);
        let (ea, eb) = (Self::operand(w, a, c), Self::operand(w, b, w.ty(b)));
        Self::cast(quote!(#ea >> #eb), c, w.ty(k))
    }

    fn and_const(&mut self, w: &Walk, k: usize, a: usize, m: i64) -> TokenStream {
        // A narrow local may be narrower than the mask's literal.
        let c = match w.ty(a) {
            t if print::within((m, m), t) => t,
            t => Ty::common(&[t, Ty::arith_for(m, m).unwrap_or(Ty::I64)]),
        };
        let (ea, m) = (Self::operand(w, a, c), int(m));
        Self::cast(quote!(#ea & #m), c, w.ty(k))
    }

    fn div(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        let t = w.ty(k);
        let (u, width) = unsigned(Self::common(w, &[a, b], t));
        self.divisions.push(width);
        let ut = Ident::new(u, Span::call_site());
        // Both proven non-negative (checked before printing): unsigned.
        let as_u = |v: usize| match w.konst(v) {
            Some(c) => {
                // Within the type: its interval is.
                let c = c.unsigned_abs();
                let lit = match width {
                    Ty::U16 => Literal::u16_suffixed(c as u16),
                    Ty::U32 => Literal::u32_suffixed(c as u32),
                    _ => Literal::u64_suffixed(c),
                };
                quote!(#lit)
            }
            None => {
                let l = local(v);
                quote!((#l as #ut))
            }
        };
        let (ea, eb, t) = (as_u(a), as_u(b), ty(t));
        quote! {
            (#ea / ::core::num::NonZero::<#ut>::MIN.saturating_add(#eb.wrapping_sub(1))) as #t
        }
    }

    fn div_steps(&mut self, w: &Walk, k: usize, n: usize, d: usize, bits: u32) -> TokenStream {
        // Long division over the low `bits` bits of n: r starts as
        // n >> bits (below d, as n < d·2^bits); each step brings down the
        // next bit, u = 2r + bit, and with t = u − d and m its sign mask
        // (−1 where u < d) keeps r = t + (d & m) and sets quotient bit
        // 1 + m. In one word holding n and 2·d.
        self.restoring += 1;
        let (n_hi, d_hi) = (w.range(n).1, w.range(d).1);
        let c = Ty::common(&[
            w.ty(n),
            w.ty(d),
            Ty::arith_for(0, n_hi.max(2 * d_hi)).unwrap_or(Ty::I64),
        ]);
        let (en, ed) = (Self::operand(w, n, c), Self::operand(w, d, c));
        let sign = Literal::u32_unsuffixed(c.bytes() as u32 * 8 - 1);
        let top = Literal::u32_unsuffixed(bits);
        let mut steps = quote!(let r = n >> #top;);
        for i in (0..bits).rev() {
            let sh = Literal::u32_unsuffixed(i);
            let bit = if i == 0 {
                quote!((n & 1))
            } else {
                quote!(((n >> #sh) & 1))
            };
            steps.extend(quote! {
                let t = r + r + #bit - d;
                let m = t >> #sign;
            });
            if i > 0 {
                steps.extend(quote!(let r = t + (d & m);));
            }
            let q = if i + 1 == bits {
                quote!(m + 1)
            } else {
                quote!(q + q + m + 1)
            };
            if i == 0 {
                steps.extend(q);
            } else {
                steps.extend(quote!(let q = #q;));
            }
        }
        Self::cast(
            quote!({
                let (n, d) = (#en, #ed);
                #steps
            }),
            c,
            w.ty(k),
        )
    }

    fn min(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if self.masks {
            return self.by_mask(w, k, a, b, Some(true));
        }
        let c = Self::common(w, &[a, b], w.ty(k));
        Self::method(w, k, a, c, "min", &[Self::arg(w, b, c)])
    }

    fn max(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if self.masks {
            return self.by_mask(w, k, a, b, Some(false));
        }
        let c = Self::common(w, &[a, b], w.ty(k));
        Self::method(w, k, a, c, "max", &[Self::arg(w, b, c)])
    }

    fn clamp(&mut self, w: &Walk, k: usize, a: usize, lo: i64, hi: i64) -> TokenStream {
        if self.masks {
            // min(a, hi), then max(·, lo), each by a sign mask as in
            // `by_mask`, in one signed type that holds a, both differences
            // and both bounds.
            let ra = w.range(a);
            let h = (ra.0.min(hi), ra.1.min(hi));
            let (l, u) = (
                ra.0.min(ra.0 - hi).min(h.0 - lo).min(lo),
                ra.1.max(ra.1 - hi).max(h.1 - lo).max(hi),
            );
            let c = Ty::common(&[w.ty(a), Ty::arith_for(l, u).unwrap_or(Ty::I64)]);
            let paren = |v: i64| {
                let e = int(v);
                if v < 0 { quote!((#e)) } else { e }
            };
            let i16s = |r: (i64, i64)| print::within(r, Ty::I16);
            if c != Ty::I16 && i16s(ra) && i16s((lo, hi)) {
                // In 16 bits though a − hi may not fit them.
                let h = min_max_i16(Self::operand(w, a, Ty::I16), hi, true);
                return Self::cast(min_max_i16(h, lo, false), Ty::I16, w.ty(k));
            }
            let ea = Self::operand(w, a, c);
            let sh = Literal::u32_unsuffixed(c.bytes() as u32 * 8 - 1);
            // `x - 0` and `0 + x` are left out (clippy's `identity_op`).
            let (d1, h) = if hi == 0 {
                (ea, quote!(d & ::core::hint::black_box(d >> #sh)))
            } else {
                let hi = paren(hi);
                (
                    quote!(#ea - #hi),
                    quote!(#hi + (d & ::core::hint::black_box(d >> #sh))),
                )
            };
            let d2 = if lo == 0 {
                quote!(h)
            } else {
                let lo = paren(lo);
                quote!(h - #lo)
            };
            let e = quote!({
                let d = #d1;
                let h = #h;
                let d = #d2;
                h - (d & ::core::hint::black_box(d >> #sh))
            });
            return Self::cast(e, c, w.ty(k));
        }
        Self::method(w, k, a, w.ty(a), "clamp", &[int(lo), int(hi)])
    }

    fn ge(&mut self, w: &Walk, k: usize, a: usize, b: usize) -> TokenStream {
        if self.masks {
            return self.by_mask(w, k, a, b, None);
        }
        let c = Self::common(w, &[a, b], Ty::I16);
        let (ea, eb, t) = (Self::operand(w, a, c), Self::operand(w, b, c), ty(w.ty(k)));
        quote!((#ea >= #eb) as #t)
    }

    fn select(&mut self, w: &Walk, k: usize, c: usize, a: usize, b: usize) -> TokenStream {
        let t = w.ty(k);
        let m = Self::common(w, &[c, a, b], t);
        let (ec, ea, eb) = (
            Self::operand(w, c, m),
            Self::operand(w, a, m),
            Self::operand(w, b, m),
        );
        Self::cast(quote!((#ea & -#ec) | (#eb & (#ec - 1))), m, t)
    }

    fn load(&mut self, w: &Walk, k: usize, table: &Table, i: usize) -> TokenStream {
        let name = Ident::new(&table.name, Span::call_site());
        let last = Literal::usize_unsuffixed(table.data.len() - 1);
        let e = match w.konst(i) {
            Some(c) => {
                let c = Literal::usize_unsuffixed(c as usize);
                quote!(#name[#c])
            }
            // A narrow local's range is hidden from LLVM behind the masks'
            // `black_box`: a clamp to the last entry would branch one way
            // at that entry and the other below it, so the read is `get`,
            // whose test the proven interval always passes.
            None if self.masks => {
                let l = local(i);
                quote!(#name.get(#l as usize).copied().unwrap_or(0))
            }
            None => {
                let l = local(i);
                quote!(#name[(#l as usize).min(#last)])
            }
        };
        Self::cast(e, table.ty, w.ty(k))
    }

    fn tri(
        &mut self,
        w: &Walk,
        k: usize,
        n: [usize; 3],
        hi: usize,
        lo: usize,
        one: i64,
    ) -> TokenStream {
        let bytes = [n[0], n[1], n[2], hi, lo]
            .iter()
            .all(|&x| print::within(w.range(x), Ty::U8))
            && one <= 256
            && one.count_ones() == 1;
        if self.masks && bytes {
            // n0·(one − 1 − hi) + n1·(hi − lo) + n2·lo + n0, each weight a
            // byte: three 8×8-bit products, in wrapping 16-bit arithmetic,
            // exact as the result is in 0..=65535 (the C back end's form).
            let u = |x: usize| {
                let e = Self::operand(w, x, Ty::U8);
                quote!(#e as u16)
            };
            let (h, l) = (Self::operand(w, hi, Ty::U8), Self::operand(w, lo, Ty::U8));
            let top = Literal::u8_suffixed((one - 1) as u8);
            let (n0, n1, n2, last) = (u(n[0]), u(n[1]), u(n[2]), u(n[0]));
            let (n0, n1, n2) = (quote!((#n0)), quote!((#n1)), quote!((#n2)));
            let e = if n[1] == n[2] {
                quote! {
                    #n0.wrapping_mul(#top.wrapping_sub(#h) as u16)
                        .wrapping_add(#n1.wrapping_mul(#h as u16))
                        .wrapping_add(#last)
                }
            } else {
                quote! {
                    #n0.wrapping_mul(#top.wrapping_sub(#h) as u16)
                        .wrapping_add(#n1.wrapping_mul(#h.wrapping_sub(#l) as u16))
                        .wrapping_add(#n2.wrapping_mul(#l as u16))
                        .wrapping_add(#last)
                }
            };
            return Self::cast(e, Ty::U16, w.ty(k));
        }
        // Exact in a type that holds every partial sum.
        let bound = w.p.tri_term_bound(n, hi, lo, one);
        let c = Ty::arith_for(-bound, bound).unwrap_or(Ty::I64);
        let o = |x: usize| Self::operand(w, x, c);
        let (n0, n1, n2, h, l, one) = (o(n[0]), o(n[1]), o(n[2]), o(hi), o(lo), int(one));
        let e = if n[1] == n[2] {
            quote!(#n0 * #one + (#n1 - #n0) * #h)
        } else {
            quote!(#n0 * #one + (#n1 - #n0) * #h + (#n2 - #n1) * #l)
        };
        Self::cast(e, c, w.ty(k))
    }

    fn local(&mut self, w: &Walk, k: usize, e: TokenStream) {
        let (l, t) = (local(k), ty(w.ty(k)));
        self.body.extend(quote! { let #l: #t = #e; });
    }
}

/// `text` as `#[doc]` attributes, one per line.
fn doc(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| {
        let l = if l.is_empty() {
            String::new()
        } else {
            format!(" {l}")
        };
        quote!(#[doc = #l])
    });
    quote!(#(#lines)*)
}

/// The generated module body as tokens (for the proc macro).
pub fn emit_tokens(plan: &Plan, opts: &RustOptions) -> Result<TokenStream, EmitError> {
    let fields: Vec<Ident> = fields(plan.inputs.iter().map(|i| i.name.as_str()))?;
    let outs: Vec<Ident> = self::fields(plan.outputs.iter().map(|o| o.name.as_str()))?;
    let fn_name = ident(&opts.fn_name)?;
    let p = &plan.program;
    for (value, op) in p.ops.iter().enumerate() {
        if let crate::lower::Op::Div(a, b) = *op {
            let (dividend, divisor) = (p.ranges[a], p.ranges[b]);
            if dividend.0 < 0 || divisor.0 < 1 {
                return Err(EmitError::Division {
                    value,
                    dividend,
                    divisor,
                });
            }
        }
    }
    let name = &plan.name;
    let units = if crate::print::identity_codes(plan) {
        "in declared units"
    } else {
        crate::print::units_phrase(plan)
    };
    let inputs_doc = doc(&format!("The inputs of `{name}`, {units}."));
    let outputs_doc = doc(&format!("The outputs of `{name}`, {units}."));
    let in_docs = plan.inputs.iter().map(|i| {
        doc(&format!(
            "`{}`; values outside {}..={} are clamped to it.",
            i.name, i.lo, i.hi
        ))
    });
    let in_tys = plan.inputs.iter().map(|i| ty(i.carrier.into()));
    let out_docs = plan.outputs.iter().zip(&plan.bound.errors).map(|(o, e)| {
        doc(&format!(
            "`{}`, {}.",
            o.name,
            print::field_bound(&plan.bound, e.max)
        ))
    });
    let out_tys: Vec<Ident> = plan.outputs.iter().map(|o| ty(o.carrier.into())).collect();
    let millis_doc = doc(&format!(
        "The worst-case error of each output against the reference interpreter, in \
         thousandths of an output unit, rounded up ({}).",
        print::qualifier(&plan.bound)
    ));
    let millis: Vec<Literal> = plan
        .bound
        .errors
        .iter()
        .map(|e| Literal::u64_unsuffixed((e.max * 1000.0 - 1e-6).ceil().max(0.0) as u64))
        .collect();
    let n_millis = Literal::usize_unsuffixed(millis.len());
    let tables = p.tables.iter().map(|t| {
        let d = doc(&format!("{} ({} bytes).", t.doc, t.bytes()));
        let (name, et, n) = (
            Ident::new(&t.name, Span::call_site()),
            ty(t.ty),
            Literal::usize_unsuffixed(t.data.len()),
        );
        let data = t.data.iter().map(|&v| int(v));
        quote! {
            #d
            static #name: [#et; #n] = [#(#data),*];
        }
    });
    let eval = |locals| evaluator(plan, locals, &fields, &outs, &out_tys, &fn_name);
    let evals = match opts.widths {
        Widths::Word => eval(Locals::Word),
        Widths::Narrowest => eval(Locals::Narrowest),
        Widths::ByTarget => {
            let (word, narrow) = (eval(Locals::Word), eval(Locals::Narrowest));
            quote! {
                #[cfg(not(target_pointer_width = "16"))]
                #word
                #[cfg(target_pointer_width = "16")]
                #narrow
            }
        }
    };
    Ok(quote! {
        #inputs_doc
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
        pub struct Inputs {
            #( #in_docs pub #fields: #in_tys, )*
        }
        #outputs_doc
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
        pub struct Outputs {
            #( #out_docs pub #outs: #out_tys, )*
        }
        #millis_doc
        pub const ERROR_BOUND_MILLIS: [u32; #n_millis] = [#(#millis),*];
        #(#tables)*
        #evals
    })
}

/// The evaluation function, its docs included, with locals stored as
/// `locals` says: the 32-bit word with comparisons for min and max
/// ([`Locals::Word`]), or the narrowest types with sign masks
/// ([`Locals::Narrowest`], for 16-bit targets).
fn evaluator(
    plan: &Plan,
    locals: Locals,
    fields: &[Ident],
    outs: &[Ident],
    out_tys: &[Ident],
    fn_name: &Ident,
) -> TokenStream {
    let (p, name) = (&plan.program, &plan.name);
    let walk = Walk::new(p, locals);
    let mut r = Rust {
        fields,
        divisions: vec![],
        restoring: 0,
        body: TokenStream::new(),
        reads_input: false,
        masks: locals == Locals::Narrowest,
        shared: vec![],
    };
    print::body(&walk, &mut r);
    let target = match locals {
        Locals::Word => Target::Rust,
        Locals::Narrowest => Target::Rust16,
    };
    let routines: Vec<_> = r
        .divisions
        .iter()
        .flat_map(|&u| print::division_routines(target, u))
        .collect();
    let timing = print::timing(target, &routines, r.divisions.len(), r.restoring);
    let facts = print::facts(plan, &timing).join("\n\n");
    let claim = if timing.constant {
        "no branch on data, no panic, no float"
    } else {
        "no branch, no panic, no float"
    };
    let eval_doc = doc(&format!(
        "Evaluates `{name}` in fixed point: {claim}.\n\n{facts}"
    ));
    let results = outs
        .iter()
        .zip(&p.outputs)
        .zip(out_tys)
        .map(|((f, &v), t)| {
            let e = match walk.konst(v) {
                Some(c) => int(c),
                None => {
                    let l = local(v);
                    if *t == walk.ty(v).name() {
                        quote!(#l)
                    } else {
                        quote!(#l as #t)
                    }
                }
            };
            quote!(#f: #e,)
        });
    let body = r.body;
    // No output depends on an input (no rule can fire): the parameter is
    // unused, which `-D warnings` would reject.
    let param = if r.reads_input {
        quote!(inputs)
    } else {
        quote!(_inputs)
    };
    quote! {
        #eval_doc
        #[must_use]
        pub fn #fn_name(#param: Inputs) -> Outputs {
            #body
            Outputs { #(#results)* }
        }
    }
}

/// The generated module body, formatted.
pub fn emit(plan: &Plan, opts: &RustOptions) -> Result<String, EmitError> {
    emit_tokens(plan, opts).map(crate::format_rust)
}

#[cfg(test)]
mod tests {
    use std::process::Command;

    use super::*;
    use crate::lower::{LowerOptions, Strategy, lower};

    fn p3dx() -> fuzzy_dsl::ir::Controller {
        let src = include_str!("../../examples/p3dx.fz");
        fuzzy_dsl::compile(src).controller.expect("p3dx checks")
    }

    /// Points on a grid over each input's range and a little beyond.
    fn axis(p: &Plan, k: usize) -> Vec<i64> {
        let i = &p.inputs[k];
        let pad = (i.hi - i.lo) / 20 + 1;
        let lo = (i.lo - pad).max(i.carrier.min());
        let hi = (i.hi + pad).min(i.carrier.max());
        let step = ((hi - lo) / 400).max(1) as usize;
        let mut v: Vec<i64> = (lo..=hi).step_by(step).collect();
        v.push(hi);
        v
    }

    /// Compiles `dir/generated.rs` as a module of a `no_std` library with
    /// warnings denied, with rustc's `args`, into `dir/out`.
    fn rustc_lib(dir: &std::path::Path, args: &[&str], out: &str) {
        let lib =
            "#![no_std]\n#![deny(warnings)]\npub mod generated { include!(\"generated.rs\"); }\n";
        std::fs::write(dir.join("lib.rs"), lib).unwrap();
        let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
        let o = Command::new(&rustc)
            .args(["--edition", "2024", "--crate-type", "lib"])
            .args(args)
            .arg("-o")
            .arg(dir.join(out))
            .arg(dir.join("lib.rs"))
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "rustc lib: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }

    /// Compiles `code` into a program that prints `eval` on a grid, runs it,
    /// and checks every line against [`Plan::eval`].
    fn compile_and_compare(plan: &Plan, code: &str, tag: &str) {
        let dir =
            std::env::temp_dir().join(format!("fuzzy-rust-fixed-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("generated.rs"), code).unwrap();
        assert_eq!(plan.inputs.len(), 2, "this test drives two inputs");
        let (a, b) = (&plan.inputs[0], &plan.inputs[1]);
        let (xa, xb) = (axis(plan, 0), axis(plan, 1));
        let list = |v: &[i64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let outs: Vec<String> = plan
            .outputs
            .iter()
            .map(|o| format!("o.{}", o.name))
            .collect();
        let main = format!(
            "#![deny(warnings)]\nmod generated {{ include!(\"generated.rs\"); }}\n\
             fn main() {{\n    println!(\"{{:?}}\", generated::ERROR_BOUND_MILLIS);\n    for a in [{}] {{ for b in [{}] {{\n        \
             let o = generated::eval(generated::Inputs {{ {}: a, {}: b }});\n        \
             println!(\"{{a}} {{b}}{}\", {});\n    }} }}\n}}\n",
            list(&xa),
            list(&xb),
            a.name,
            b.name,
            " {}".repeat(outs.len()),
            outs.join(", ")
        );
        std::fs::write(dir.join("main.rs"), main).unwrap();
        let bin = dir.join("main");
        let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
        let out = Command::new(&rustc)
            .args(["--edition", "2024", "-O", "-D", "warnings", "-o"])
            .arg(&bin)
            .arg(dir.join("main.rs"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "rustc: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        // No panic path survives optimisation in a no_std library.
        rustc_lib(
            &dir,
            &[
                "-C",
                "opt-level=3",
                "-C",
                "panic=abort",
                "--emit",
                "llvm-ir",
            ],
            "lib.ll",
        );
        let ir = std::fs::read_to_string(dir.join("lib.ll")).unwrap();
        assert!(ir.contains("define"), "the library has code");
        assert!(!ir.contains("panic"), "a panic path is left");
        // Clippy, where installed, finds nothing either.
        if let Ok(out) = Command::new("clippy-driver")
            .args([
                "--edition",
                "2024",
                "-D",
                "warnings",
                "--emit",
                "metadata",
                "-o",
            ])
            .arg(dir.join("clippy.rmeta"))
            .arg(dir.join("main.rs"))
            .output()
        {
            assert!(
                out.status.success(),
                "clippy: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let run = Command::new(&bin).output().unwrap();
        assert!(run.status.success());
        let text = String::from_utf8(run.stdout).unwrap();
        let mut lines = text.lines();
        let millis: Vec<String> = plan
            .bound
            .errors
            .iter()
            .map(|e| ((e.max * 1000.0 - 1e-6).ceil() as u64).to_string())
            .collect();
        assert_eq!(
            lines.next(),
            Some(format!("[{}]", millis.join(", ")).as_str())
        );
        let mut n = 0;
        for line in lines {
            let v: Vec<i64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
            assert_eq!(&v[2..], &plan.eval(&v[..2])[..], "at {:?}", &v[..2]);
            n += 1;
        }
        assert_eq!(n, xa.len() * xb.len());
        let _ = std::fs::remove_dir_all(&dir);
    }

    fn check(strategy: Strategy, tolerance: Option<f64>, widths: Widths, tag: &str) {
        let c = p3dx();
        let opts = LowerOptions {
            strategy: Some(strategy),
            tolerance,
            ..Default::default()
        };
        let plan = lower(&c, &opts).unwrap();
        let ropts = RustOptions {
            widths,
            ..RustOptions::default()
        };
        let code = emit(&plan, &ropts).unwrap();
        for banned in [
            "if ", "match ", "f32", "f64", "unsafe", "std::", "loop", "while",
        ] {
            assert!(
                !code.contains(banned),
                "`{banned}` in generated code:\n{code}"
            );
        }
        assert!(code.contains("pub struct Inputs"));
        assert!(code.contains("pub e: i16"));
        assert!(emit_tokens(&plan, &ropts).is_ok());
        compile_and_compare(&plan, &code, tag);
    }

    #[test]
    fn inline_code_compiles_and_equals_the_plan() {
        check(Strategy::Inline, None, Widths::ByTarget, "inline");
    }

    #[test]
    fn table_code_compiles_and_equals_the_plan() {
        check(Strategy::Table, Some(6.0), Widths::ByTarget, "table");
    }

    // The 16-bit targets' evaluation, compiled for the host: the same
    // values as the plan (and so as the word-sized one).
    #[test]
    fn narrowest_inline_code_compiles_and_equals_the_plan() {
        check(Strategy::Inline, None, Widths::Narrowest, "inline-narrow");
    }

    #[test]
    fn narrowest_table_code_compiles_and_equals_the_plan() {
        check(
            Strategy::Table,
            Some(6.0),
            Widths::Narrowest,
            "table-narrow",
        );
    }

    #[test]
    fn rules_that_never_fire_leave_no_unused_parameter() {
        // Every term lies beyond its input's range: every output is its
        // default, and `inputs` was left unused (`-D unused-variables`).
        let c = fuzzy_dsl::compile(
            "controller idle { input x: i16 in 0.0 ..= 10.0 { A = tri(20.0, 30.0, 40.0) } \
             input z: i16 in 0.0 ..= 10.0 { B = tri(20.0, 30.0, 40.0) } \
             output y: i16 in 0.0 ..= 100.0 { L = 100.0 } default y = 7.0; \
             if x is A and z is B then y is L; }",
        )
        .controller
        .expect("the controller checks");
        let plan = lower(&c, &LowerOptions::default()).unwrap();
        let code = emit(&plan, &RustOptions::default()).unwrap();
        assert!(code.contains("_inputs: Inputs"), "{code}");
        let dir =
            std::env::temp_dir().join(format!("fuzzy-rust-fixed-idle-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("generated.rs"), &code).unwrap();
        rustc_lib(&dir, &["--emit", "metadata"], "lib.rmeta");
        assert_eq!(plan.eval(&[5, 5]), vec![7]);
    }

    /// The calls (`bl`) in the thumbv6m assembly of `code`'s `eval`.
    fn thumbv6m_calls(code: &str, tag: &str) -> Vec<String> {
        let dir =
            std::env::temp_dir().join(format!("fuzzy-rust-fixed-m0-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("generated.rs"), code).unwrap();
        let lib = "#![no_std]\n#![deny(warnings)]\npub mod generated { include!(\"generated.rs\"); }\n\
                   #[unsafe(no_mangle)]\npub fn run(e: i16, de: i16) -> (i16, i16) {\n    \
                   let o = generated::eval(generated::Inputs { e, de });\n    (o.v_l, o.v_r)\n}\n";
        std::fs::write(dir.join("lib.rs"), lib).unwrap();
        let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
        let out = Command::new(&rustc)
            .args([
                "--edition",
                "2024",
                "--crate-type",
                "lib",
                "--target",
                "thumbv6m-none-eabi",
                "-C",
                "opt-level=3",
                "-C",
                "panic=abort",
                "--emit",
                "asm",
                "-o",
            ])
            .arg(dir.join("lib.s"))
            .arg(dir.join("lib.rs"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "rustc for thumbv6m (rustup target add thumbv6m-none-eabi): {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let asm = std::fs::read_to_string(dir.join("lib.s")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        asm.lines()
            .filter_map(|l| l.trim().strip_prefix("bl\t"))
            .map(|s| s.trim().to_string())
            .collect()
    }

    #[test]
    fn thumbv6m_makes_the_division_calls_the_docs_say() {
        for (strategy, tolerance) in [(Strategy::Inline, None), (Strategy::Table, Some(6.0))] {
            let opts = LowerOptions {
                strategy: Some(strategy),
                tolerance,
                ..Default::default()
            };
            let plan = lower(&p3dx(), &opts).unwrap();
            let code = emit(&plan, &RustOptions::default()).unwrap();
            let calls = thumbv6m_calls(&code, &format!("{strategy:?}"));
            let divisions: Vec<&String> = calls.iter().filter(|c| c.contains("div")).collect();
            let constant = code
                .to_lowercase()
                .replace("not constant time", "")
                .contains("constant time");
            match strategy {
                Strategy::Inline => {
                    // The divisions are steps of restoring division: no
                    // `__aeabi_uidiv` (which branches on data) on thumbv6m.
                    assert!(code.contains("no library call"), "{code}");
                    assert!(!code.contains("__aeabi_uidiv"), "{code}");
                    assert!(constant, "{code}");
                    assert!(code.contains("no branch on data"), "{code}");
                    assert!(divisions.is_empty(), "{calls:?}");
                }
                Strategy::Table => {
                    assert!(constant, "{code}");
                    assert!(code.contains("no branch on data"), "{code}");
                    assert!(divisions.is_empty(), "{calls:?}");
                }
                Strategy::Auto => unreachable!("a plan is of a concrete strategy"),
            }
        }
    }

    #[test]
    fn a_sampled_bound_is_never_called_proven() {
        let opts = LowerOptions {
            strategy: Some(Strategy::Inline),
            max_exhaustive: 0,
            samples: 1000,
            prove: false,
            ..Default::default()
        };
        let plan = lower(&p3dx(), &opts).unwrap();
        let code = emit(&plan, &RustOptions::default()).unwrap();
        assert!(!code.contains("proven"), "{code}");
        assert!(
            code.contains("(sampled, a lower bound on the true maximum)"),
            "{code}"
        );
        let exhaustive = lower(
            &p3dx(),
            &LowerOptions {
                strategy: Some(Strategy::Inline),
                ..Default::default()
            },
        )
        .unwrap();
        let code = emit(&exhaustive, &RustOptions::default()).unwrap();
        assert!(code.contains("(proven)"), "{code}");
        assert!(!code.contains("sampled"), "{code}");
    }

    #[test]
    fn a_bad_name_is_an_error_not_a_panic() {
        let plan = lower(&p3dx(), &LowerOptions::default()).unwrap();
        let opts = RustOptions {
            fn_name: String::new(),
            ..RustOptions::default()
        };
        let e = emit_tokens(&plan, &opts).unwrap_err();
        assert_eq!(
            e,
            EmitError::Name {
                name: String::new(),
                ident: "_".into()
            }
        );
        assert!(e.to_string().contains("not a usable Rust name"), "{e}");
    }
}
