//! Maya's ramp attributes (colour, opacity, incandescence, …) built entry by entry.

use super::*;

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum RampKind {
    Color,
    Incandescence,
    Opacity,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum RampChild {
    Position,
    /// The value, or one colour component.
    Value(Option<usize>),
    Interp,
}

impl RampKind {
    pub(super) fn of(name: &str) -> Option<Self> {
        Some(match name {
            "cl" | "color" => RampKind::Color,
            "i" | "incandescence" => RampKind::Incandescence,
            "opa" | "opacity" => RampKind::Opacity,
            _ => return None,
        })
    }

    pub(super) fn name(self) -> &'static str {
        match self {
            RampKind::Color => "color",
            RampKind::Incandescence => "incandescence",
            RampKind::Opacity => "opacity",
        }
    }

    pub(super) fn value_width(self) -> usize {
        if self == RampKind::Opacity { 1 } else { 3 }
    }

    pub(super) fn child(self, name: &str) -> Option<RampChild> {
        use RampChild::*;
        Some(match (self, name) {
            (RampKind::Color, "clp" | "color_Position") => Position,
            (RampKind::Color, "clc" | "color_Color") => Value(None),
            (RampKind::Color, "clcr" | "color_ColorR") => Value(Some(0)),
            (RampKind::Color, "clcg" | "color_ColorG") => Value(Some(1)),
            (RampKind::Color, "clcb" | "color_ColorB") => Value(Some(2)),
            (RampKind::Color, "cli" | "color_Interp") => Interp,
            (RampKind::Incandescence, "ip" | "incandescence_Position") => Position,
            (RampKind::Incandescence, "ic" | "incandescence_Color") => Value(None),
            (RampKind::Incandescence, "icr" | "incandescence_ColorR") => Value(Some(0)),
            (RampKind::Incandescence, "icg" | "incandescence_ColorG") => Value(Some(1)),
            (RampKind::Incandescence, "icb" | "incandescence_ColorB") => Value(Some(2)),
            (RampKind::Incandescence, "ii" | "incandescence_Interp") => Interp,
            (RampKind::Opacity, "opap" | "opacity_Position") => Position,
            (RampKind::Opacity, "opafv" | "opacity_FloatValue") => Value(None),
            (RampKind::Opacity, "opai" | "opacity_Interp") => Interp,
            _ => return None,
        })
    }
}

#[derive(Clone, Copy, Default)]
pub(super) struct PartialEntry {
    pub(super) position: Option<f64>,
    pub(super) value: [Option<f64>; 3],
    pub(super) interp: Option<RampInterp>,
}

/// A ramp as the file writes it: entries by index, each child possibly missing.
#[derive(Default)]
pub(super) struct RampBuilder {
    pub(super) entries: BTreeMap<u32, PartialEntry>,
}

pub(super) fn interp(v: f64) -> Result<RampInterp, String> {
    if v.fract() != 0.0 {
        return Err(format!("ramp interpolation {v} is not a whole number"));
    }
    RampInterp::from_maya(v as i64)
        .ok_or_else(|| format!("ramp interpolation {v} is not 0–3 (none, linear, smooth, spline)"))
}

impl RampBuilder {
    pub(super) fn apply(
        &mut self,
        kind: RampKind,
        index: Index,
        rest: &[Segment<'_>],
        set: &SetAttr,
    ) -> Applied {
        let Some((lo, hi)) = index.range() else {
            return Err(format!(
                "the {} ramp needs an element index ([i] or [a:b])",
                kind.name()
            ));
        };
        let child = match rest {
            [] => None,
            [c] if c.index == Index::None => Some(kind.child(c.name).ok_or_else(|| {
                format!("`{}` is not a child of the {} ramp", c.name, kind.name())
            })?),
            _ => return Err("unexpected path form".into()),
        };
        // position, value(s), interp per element; or one child
        let width = match child {
            None => kind.value_width() + 2,
            Some(RampChild::Value(None)) => kind.value_width(),
            Some(_) => 1,
        };
        let numbers = attr::numbers(set)?;
        let count = u64::from(hi - lo) + 1;
        if numbers.len() as u64 != count * width as u64 {
            return Err(format!(
                "{} values for {count} element{} of {width}",
                numbers.len(),
                if count == 1 { "" } else { "s" }
            ));
        }
        // check every interpolation before changing anything
        for chunk in numbers.chunks_exact(width) {
            match child {
                None | Some(RampChild::Interp) => {
                    interp(chunk.last().copied().unwrap_or_default())?;
                }
                _ => {}
            }
        }
        for (k, chunk) in (lo..=hi).zip(numbers.chunks_exact(width)) {
            let e = self.entries.entry(k).or_default();
            match (child, chunk) {
                (None, [p, r, g, b, i]) => {
                    e.position = Some(*p);
                    e.value = [Some(*r), Some(*g), Some(*b)];
                    e.interp = interp(*i).ok();
                }
                (None, [p, v, i]) => {
                    e.position = Some(*p);
                    e.value[0] = Some(*v);
                    e.interp = interp(*i).ok();
                }
                (Some(RampChild::Position), [p]) => e.position = Some(*p),
                (Some(RampChild::Interp), [i]) => e.interp = interp(*i).ok(),
                (Some(RampChild::Value(None)), values) => {
                    for (slot, v) in e.value.iter_mut().zip(values) {
                        *slot = Some(*v);
                    }
                }
                (Some(RampChild::Value(Some(c))), [v]) => {
                    if let Some(slot) = e.value.get_mut(c) {
                        *slot = Some(*v);
                    }
                }
                _ => {}
            }
        }
        read()
    }

    pub(super) fn is_set(&self) -> bool {
        !self.entries.is_empty()
    }

    /// The written entries (missing children: position 0, value 0, linear).
    pub(super) fn entries(&self) -> impl Iterator<Item = (f32, [f32; 3], RampInterp)> + '_ {
        self.entries.values().map(|e| {
            (
                e.position.unwrap_or(0.0) as f32,
                e.value.map(|v| v.unwrap_or(0.0) as f32),
                e.interp.unwrap_or(RampInterp::Linear),
            )
        })
    }

    pub(super) fn color(&self) -> Ramp<Vec3> {
        Ramp::new(
            self.entries()
                .map(|(position, value, interp)| RampEntry {
                    position,
                    value: Vec3::from(value),
                    interp,
                })
                .collect(),
        )
    }

    pub(super) fn scalar(&self) -> Ramp<f32> {
        Ramp::new(
            self.entries()
                .map(|(position, [value, ..], interp)| RampEntry {
                    position,
                    value,
                    interp,
                })
                .collect(),
        )
    }
}
