//! Ramps: Maya's transfer functions from an input value to a colour or a scalar
//! (docs/shading.md §ramps).
//!
//! A ramp is a list of entries (position, value, interpolation). Files hold them sparse and
//! unsorted, so [`Ramp::new`] sorts by position. Between two entries the *left* entry's
//! interpolation decides the curve; beyond the first and last entry the ramp is clamped.
//! The CPU evaluates ramps exactly; the GPU reads [`Ramp::bake`]d rows of a 1D texture atlas.

use glam::Vec3;

/// How a ramp goes from one entry to the next (Maya `*_Interp`: 0 None, 1 Linear, 2 Smooth, 3 Spline).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RampInterp {
    /// Step: the left entry's value up to the next entry.
    None,
    /// Straight line.
    #[default]
    Linear,
    /// Hermite ease 3t² − 2t³.
    Smooth,
    /// Catmull-Rom through the neighbouring entries.
    Spline,
}

impl RampInterp {
    /// Maya's enum index.
    pub fn from_maya(index: i64) -> Option<Self> {
        Some(match index {
            0 => Self::None,
            1 => Self::Linear,
            2 => Self::Smooth,
            3 => Self::Spline,
            _ => return None,
        })
    }
}

/// A value a ramp can hold: a scalar (opacity) or an RGB colour.
pub trait RampValue: Copy + std::fmt::Debug + PartialEq {
    /// The value of an empty ramp.
    const ZERO: Self;
    /// a + (b − a)·t.
    fn lerp(a: Self, b: Self, t: f32) -> Self;
    /// Σ values[i]·weights[i].
    fn combine(values: [Self; 4], weights: [f32; 4]) -> Self;
}

impl RampValue for f32 {
    const ZERO: Self = 0.0;
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn combine(v: [Self; 4], w: [f32; 4]) -> Self {
        v[0] * w[0] + v[1] * w[1] + v[2] * w[2] + v[3] * w[3]
    }
}

impl RampValue for Vec3 {
    const ZERO: Self = Vec3::ZERO;
    fn lerp(a: Self, b: Self, t: f32) -> Self {
        a + (b - a) * t
    }
    fn combine(v: [Self; 4], w: [f32; 4]) -> Self {
        v[0] * w[0] + v[1] * w[1] + v[2] * w[2] + v[3] * w[3]
    }
}

/// One entry of a ramp.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RampEntry<T> {
    /// Where the entry sits on the input axis (Maya `*_Position`).
    pub position: f32,
    /// The value there (Maya `*_Color` or `*_FloatValue`).
    pub value: T,
    /// How the ramp continues to the next entry (Maya `*_Interp`).
    #[serde(default)]
    pub interp: RampInterp,
}

/// A ramp with its entries sorted by position.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(from = "Vec<RampEntry<T>>", into = "Vec<RampEntry<T>>")]
#[serde(bound(serialize = "T: RampValue + serde::Serialize"))]
#[serde(bound(deserialize = "T: RampValue + serde::Deserialize<'de>"))]
pub struct Ramp<T: RampValue> {
    entries: Vec<RampEntry<T>>,
}

impl<T: RampValue> From<Vec<RampEntry<T>>> for Ramp<T> {
    fn from(entries: Vec<RampEntry<T>>) -> Self {
        Self::new(entries)
    }
}

impl<T: RampValue> From<Ramp<T>> for Vec<RampEntry<T>> {
    fn from(ramp: Ramp<T>) -> Self {
        ramp.entries
    }
}

impl<T: RampValue> Ramp<T> {
    /// A ramp from entries in any order (a stable sort keeps equal positions in file order).
    /// Entries with a non-finite position are dropped.
    pub fn new(mut entries: Vec<RampEntry<T>>) -> Self {
        entries.retain(|e| e.position.is_finite());
        entries.sort_by(|a, b| a.position.total_cmp(&b.position));
        Self { entries }
    }

    /// A ramp with one entry: the same value everywhere.
    pub fn constant(value: T) -> Self {
        Self::new(vec![RampEntry {
            position: 0.0,
            value,
            interp: RampInterp::Linear,
        }])
    }

    /// A ramp through `(position, value)` points, all linear.
    pub fn linear(points: &[(f32, T)]) -> Self {
        Self::new(
            points
                .iter()
                .map(|&(position, value)| RampEntry {
                    position,
                    value,
                    interp: RampInterp::Linear,
                })
                .collect(),
        )
    }

    /// The ramp as one linear segment `(p0, v0, p1, v1)` where it is one: a single entry
    /// (constant, p0 = p1) or two entries at distinct positions, the left one linear. Then
    /// `eval(x)` is v0 below p0, v1 above p1 and linear between (the GPU evaluates these
    /// exactly instead of reading a baked ramp).
    pub fn segment(&self) -> Option<(f32, T, f32, T)> {
        match self.entries.as_slice() {
            [e] => Some((e.position, e.value, e.position, e.value)),
            [a, b] if b.position > a.position && a.interp == RampInterp::Linear => {
                Some((a.position, a.value, b.position, b.value))
            }
            _ => None,
        }
    }

    /// The entries, sorted by position.
    pub fn entries(&self) -> &[RampEntry<T>] {
        &self.entries
    }

    /// The ramp's value at input `x`, exactly.
    pub fn eval(&self, x: f32) -> T {
        let e = &self.entries;
        let (Some(first), Some(last)) = (e.first(), e.last()) else {
            return T::ZERO;
        };
        if x.is_nan() || x <= first.position {
            return first.value;
        }
        if x >= last.position {
            return last.value;
        }
        // the last entry at or left of x; x < last.position so i + 1 exists
        let i = e.partition_point(|entry| entry.position <= x) - 1;
        let (left, right) = (&e[i], &e[i + 1]);
        let t = (x - left.position) / (right.position - left.position);
        match left.interp {
            RampInterp::None => left.value,
            RampInterp::Linear => T::lerp(left.value, right.value, t),
            RampInterp::Smooth => T::lerp(left.value, right.value, t * t * (3.0 - 2.0 * t)),
            RampInterp::Spline => {
                let before = e[i.saturating_sub(1)].value;
                let after = e[(i + 2).min(e.len() - 1)].value;
                T::combine(
                    [before, left.value, right.value, after],
                    catmull_rom_weights(t),
                )
            }
        }
    }

    /// `texels` samples of the ramp at x = k/(texels − 1), k = 0..texels: one row of the GPU ramp
    /// atlas, read with linear filtering at texel coordinate x·(texels − 1) + ½.
    pub fn bake(&self, texels: usize) -> Vec<T> {
        let last = (texels.max(2) - 1) as f32;
        (0..texels.max(2))
            .map(|k| self.eval(k as f32 / last))
            .collect()
    }
}

/// Catmull-Rom weights of (p₋₁, p₀, p₁, p₂) at fraction t between p₀ and p₁.
fn catmull_rom_weights(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_evaluate_like_the_ramp() {
        let ramps = [Ramp::linear(&[(0.2, 0.1), (0.7, 0.9)]), Ramp::constant(0.4)];
        for ramp in ramps {
            let (p0, v0, p1, v1) = ramp.segment().unwrap();
            for i in -10..=30 {
                let x = i as f32 / 20.0;
                let t = if p1 > p0 {
                    ((x - p0) / (p1 - p0)).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                assert!((v0 + (v1 - v0) * t - ramp.eval(x)).abs() < 1e-6, "{x}");
            }
        }
        let smooth = Ramp::new(vec![
            RampEntry {
                position: 0.0,
                value: 0.0,
                interp: RampInterp::Smooth,
            },
            RampEntry {
                position: 1.0,
                value: 1.0,
                interp: RampInterp::Linear,
            },
        ]);
        assert!(smooth.segment().is_none());
    }

    fn entry(position: f32, value: f32, interp: RampInterp) -> RampEntry<f32> {
        RampEntry {
            position,
            value,
            interp,
        }
    }

    #[test]
    fn sorts_sparse_unsorted_entries_and_clamps_at_the_ends() {
        let r = Ramp::new(vec![
            entry(1.0, 1.0, RampInterp::Linear),
            entry(0.2, 0.0, RampInterp::Linear),
        ]);
        assert_eq!(r.eval(-5.0), 0.0);
        assert_eq!(r.eval(0.2), 0.0);
        // halfway from 0.2 to 1.0 → 0.5
        assert!((r.eval(0.6) - 0.5).abs() < 1e-6);
        assert_eq!(r.eval(7.0), 1.0);
        assert_eq!(r.eval(f32::NAN), 0.0);
    }

    #[test]
    fn each_interpolation_at_known_points() {
        let ramp = |i| Ramp::new(vec![entry(0.0, 0.0, i), entry(1.0, 1.0, i)]);
        // x = 0.25: none → 0, linear → 0.25, smooth → 3/16 − 2/64 = 0.15625
        assert_eq!(ramp(RampInterp::None).eval(0.25), 0.0);
        assert!((ramp(RampInterp::Linear).eval(0.25) - 0.25).abs() < 1e-6);
        assert!((ramp(RampInterp::Smooth).eval(0.25) - 0.15625).abs() < 1e-6);
        // Catmull-Rom with clamped end points through (0,0),(0,0),(1,1),(1,1): at t = ½ → ½
        assert!((ramp(RampInterp::Spline).eval(0.5) - 0.5).abs() < 1e-6);
        // and it passes through the entries
        assert!((ramp(RampInterp::Spline).eval(0.999_999) - 1.0).abs() < 1e-4);
    }

    #[test]
    fn spline_reproduces_a_straight_line_of_equally_spaced_entries() {
        let r = Ramp::new(
            (0..5)
                .map(|k| entry(k as f32 * 0.25, k as f32, RampInterp::Spline))
                .collect(),
        );
        // x = 0.375 is halfway between entries 1 and 2 → 1.5
        assert!((r.eval(0.375) - 1.5).abs() < 1e-5);
    }

    #[test]
    fn the_left_entry_decides() {
        let r = Ramp::new(vec![
            entry(0.0, 0.0, RampInterp::None),
            entry(0.5, 1.0, RampInterp::Linear),
            entry(1.0, 0.0, RampInterp::Linear),
        ]);
        assert_eq!(r.eval(0.49), 0.0);
        assert!((r.eval(0.75) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn baked_ramp_is_within_a_texel_of_eval() {
        let r = Ramp::new(vec![
            entry(0.1, 0.2, RampInterp::Smooth),
            entry(0.4, 0.9, RampInterp::Spline),
            entry(0.7, 0.1, RampInterp::Linear),
            entry(0.9, 0.6, RampInterp::None),
        ]);
        let row = r.bake(1024);
        for (k, v) in row.iter().enumerate() {
            assert_eq!(*v, r.eval(k as f32 / 1023.0));
        }
    }

    #[test]
    fn empty_ramp_is_zero() {
        assert_eq!(Ramp::<Vec3>::new(vec![]).eval(0.5), Vec3::ZERO);
    }
}
