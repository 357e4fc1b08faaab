//! The size limits ([`crate::limits`]) on an engine from any reader, so
//! that evaluating, writing and compiling it cost a bounded amount.

use crate::diag::{Diagnostic, Diagnostics};
use crate::engine::{Engine, TermKind};
use crate::limits::{
    MAX_BLOCKS, MAX_INPUTS, MAX_NAME_BYTES, MAX_OUTPUTS, MAX_POINTS, MAX_RESOLUTION, MAX_RULES,
    MAX_TERMS,
};

impl Engine {
    /// Every size limit the engine exceeds, each at the item that exceeds
    /// it, and every Discrete term whose points are out of order (the
    /// interpreter interpolates between neighbours in x), whatever the
    /// reader.
    pub fn check_limits(&self) -> Diagnostics {
        let mut d = Diagnostics::default();
        let mut unordered = Vec::new();
        let mut over = |span, what: String, limit: usize| {
            d.push(
                Diagnostic::error(span, format!("{what}: the limit is {limit}"), "here")
                    .with_note("limits keep every evaluation and build bounded"),
            );
        };
        if self.inputs.len() > MAX_INPUTS {
            over(
                self.inputs[MAX_INPUTS].span,
                format!("{} inputs", self.inputs.len()),
                MAX_INPUTS,
            );
        }
        if self.outputs.len() > MAX_OUTPUTS {
            over(
                self.outputs[MAX_OUTPUTS].span,
                format!("{} outputs", self.outputs.len()),
                MAX_OUTPUTS,
            );
        }
        if self.blocks.len() > MAX_BLOCKS {
            over(
                self.blocks[MAX_BLOCKS].span,
                format!("{} rule blocks", self.blocks.len()),
                MAX_BLOCKS,
            );
        }
        let rules = self.rule_count();
        if rules > MAX_RULES {
            let span = self
                .blocks
                .iter()
                .flat_map(|b| &b.rules)
                .nth(MAX_RULES)
                .map(|r| r.span)
                .unwrap_or_default();
            over(span, format!("{rules} rules"), MAX_RULES);
        }
        let vars = self
            .inputs
            .iter()
            .map(|i| (&i.name, i.span, &i.terms))
            .chain(self.outputs.iter().map(|o| (&o.name, o.span, &o.terms)));
        for (name, span, terms) in vars {
            if name.len() > MAX_NAME_BYTES {
                over(
                    span,
                    format!("a name of {} bytes", name.len()),
                    MAX_NAME_BYTES,
                );
            }
            if terms.len() > MAX_TERMS {
                over(
                    terms[MAX_TERMS].span,
                    format!("{} terms in `{name}`", terms.len()),
                    MAX_TERMS,
                );
            }
            for t in terms {
                if t.name.len() > MAX_NAME_BYTES {
                    over(
                        t.span,
                        format!("a name of {} bytes", t.name.len()),
                        MAX_NAME_BYTES,
                    );
                }
                if let TermKind::Discrete { points } = &t.kind {
                    if points.len() > MAX_POINTS {
                        over(
                            t.span,
                            format!("{} points in `{}`", points.len(), t.name),
                            MAX_POINTS,
                        );
                    }
                    if points
                        .windows(2)
                        .any(|p| p[0].0.partial_cmp(&p[1].0).is_none_or(|o| o.is_gt()))
                    {
                        unordered.push(t.span);
                    }
                }
            }
        }
        for o in &self.outputs {
            if let Some(r) = o.defuzzifier.and_then(|d| d.resolution())
                && r > MAX_RESOLUTION
            {
                over(
                    o.span,
                    format!("a resolution of {r} for `{}`", o.name),
                    MAX_RESOLUTION as usize,
                );
            }
        }
        for span in unordered {
            d.push(Diagnostic::error(
                span,
                "a Discrete term's points must be in increasing order of x",
                "x decreases, or is NaN",
            ));
        }
        d
    }
}
