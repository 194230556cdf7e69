//! Maya's built-in fluid textures (docs/shading.md §textures): Perlin noise, Billow, Volume Wave,
//! Wispy and Space Time, as pure functions of a texture-space point. These are the definition; the
//! GPU's WGSL (crates/gpu/shaders/lib/texture.inc.wgsl) mirrors them with the same permutation
//! table, which Rust emits into the shader prelude ([`PERMUTATION`]).
//!
//! Every function works in f32 with the same operations in the same order as the WGSL, and the
//! lattice hashing is integer arithmetic, so both renderers agree to rounding.

use crate::frames::FrameExpr;
pub use crate::noise::{PERMUTATION, perlin3, perlin4};
use glam::{Mat3, Vec3, Vec4};

/// Maya `textureType`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TextureType {
    /// Perlin noise: fBm, or turbulence with `inflection`.
    #[default]
    Perlin = 0,
    /// Puffs: spheres at jittered lattice points, summed.
    Billow = 1,
    /// A sum of plane waves in `num_waves` directions.
    VolumeWave = 2,
    /// Perlin noise through a Perlin domain warp.
    Wispy = 3,
    /// Four-dimensional Perlin noise, time the fourth axis.
    SpaceTime = 4,
}

impl TextureType {
    /// From Maya's enum index (Mandelbrot and newer types are not supported).
    pub fn from_maya(index: i64) -> Option<Self> {
        Some(match index {
            0 => Self::Perlin,
            1 => Self::Billow,
            2 => Self::VolumeWave,
            3 => Self::Wispy,
            4 => Self::SpaceTime,
            _ => return None,
        })
    }
}

/// Maya `falloff`: the profile of one Billow puff.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BillowFalloff {
    /// 1 − d.
    Linear = 0,
    /// 1 − (3d² − 2d³).
    Smooth = 1,
    /// (1 − d)², Maya's default.
    #[default]
    Fast = 2,
    /// 4d(1 − d): a shell, empty in the middle.
    Bubble = 3,
}

impl BillowFalloff {
    /// From Maya's enum index.
    pub fn from_maya(index: i64) -> Option<Self> {
        Some(match index {
            0 => Self::Linear,
            1 => Self::Smooth,
            2 => Self::Fast,
            3 => Self::Bubble,
            _ => return None,
        })
    }
}

/// Maya `coordinateMethod`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CoordinateMethod {
    /// The container's own local coordinates.
    #[default]
    Fixed = 0,
    /// Coordinates that follow the fluid: local − velocity · coordinate_speed · texture_time.
    Grid = 1,
}

/// A fluid's built-in texture: Maya's attributes (long names in snake_case) and defaults. It
/// multiplies the colour, incandescence and/or opacity input (`*_texture`, with their gains).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Texture {
    /// `textureType` (perlin).
    pub texture_type: TextureType,
    /// `colorTexture` (off): the texture multiplies the colour input.
    pub color_texture: bool,
    /// `colorTexGain` (1).
    pub color_tex_gain: f32,
    /// `incandTexture` (off).
    pub incand_texture: bool,
    /// `incandTexGain` (1).
    pub incand_tex_gain: f32,
    /// `opacityTexture` (off).
    pub opacity_texture: bool,
    /// `opacityTexGain` (1).
    pub opacity_tex_gain: f32,
    /// `invertTexture` (off): 1 − texture.
    pub invert_texture: bool,
    /// `amplitude` (1): contrast around the mean.
    pub amplitude: f32,
    /// `ratio` (0.707): amplitude of each octave relative to the one before.
    pub ratio: f32,
    /// `threshold` (0): added to the whole texture.
    pub threshold: f32,
    /// `frequency` (1): of the first octave, per local unit.
    pub frequency: f32,
    /// `frequencyRatio` (2): of each octave relative to the one before.
    pub frequency_ratio: f32,
    /// `depthMax` (2): octaves.
    pub depth_max: u32,
    /// `inflection` (off): |noise| per octave (turbulence).
    pub inflection: bool,
    /// `textureTime` (0): animates the texture; a number or an expression of `frame`.
    pub texture_time: FrameExpr,
    /// `zoomFactor` (1): divides the coordinates.
    pub zoom_factor: f32,
    /// `textureScale` (1, 1, 1).
    pub texture_scale: [f32; 3],
    /// `textureOrigin` (0, 0, 0).
    pub texture_origin: [f32; 3],
    /// `textureRotate` (0, 0, 0), degrees, applied in XYZ order.
    pub texture_rotate: [f32; 3],
    /// `implode` (0): radial warp towards `implode_center`.
    pub implode: f32,
    /// `implodeCenter` (0, 0, 0).
    pub implode_center: [f32; 3],
    /// `billowDensity` (1): the chance that a lattice cell holds a puff.
    pub billow_density: f32,
    /// `spottyness` (0.1): random variation of each puff's strength.
    pub spottyness: f32,
    /// `sizeRand` (0): random variation of each puff's size.
    pub size_rand: f32,
    /// `randomness` (1): how far puffs wander from their cell centres.
    pub randomness: f32,
    /// `falloff` (fast): the puff profile.
    pub falloff: BillowFalloff,
    /// `numWaves` (5): directions of Volume Wave.
    pub num_waves: u32,
    /// `coordinateMethod` (fixed).
    pub coordinate_method: CoordinateMethod,
    /// `coordinateSpeed` (0.2).
    pub coordinate_speed: f32,
}

impl Default for Texture {
    fn default() -> Self {
        Self {
            texture_type: TextureType::Perlin,
            color_texture: false,
            color_tex_gain: 1.0,
            incand_texture: false,
            incand_tex_gain: 1.0,
            opacity_texture: false,
            opacity_tex_gain: 1.0,
            invert_texture: false,
            amplitude: 1.0,
            ratio: 0.707,
            threshold: 0.0,
            frequency: 1.0,
            frequency_ratio: 2.0,
            depth_max: 2,
            inflection: false,
            texture_time: FrameExpr::Number(0.0),
            zoom_factor: 1.0,
            texture_scale: [1.0; 3],
            texture_origin: [0.0; 3],
            texture_rotate: [0.0; 3],
            implode: 0.0,
            implode_center: [0.0; 3],
            billow_density: 1.0,
            spottyness: 0.1,
            size_rand: 0.0,
            randomness: 1.0,
            falloff: BillowFalloff::Fast,
            num_waves: 5,
            coordinate_method: CoordinateMethod::Fixed,
            coordinate_speed: 0.2,
        }
    }
}

/// Octaves beyond this are ignored (Maya's slider goes to 20; more is below f32 precision).
pub const MAX_OCTAVES: u32 = 20;
/// Volume Wave directions beyond this are ignored.
pub const MAX_WAVES: u32 = 64;

impl Texture {
    /// Whether the texture touches anything.
    pub fn active(&self) -> bool {
        self.color_texture || self.incand_texture || self.opacity_texture
    }

    /// The texture time as resolved for the frame (`texture_time` is made a number when the
    /// scene is resolved; an unresolved expression counts as 0).
    pub fn time(&self) -> f32 {
        match self.texture_time {
            FrameExpr::Number(t) => t as f32,
            FrameExpr::Expression(_) => 0.0,
        }
    }

    /// Evaluates `texture_time` at `frame` (an expression of `frame` becomes a number) and checks
    /// the parameters.
    pub fn resolve_time(&mut self, frame: i32) -> Result<(), String> {
        let t = self
            .texture_time
            .eval(f64::from(frame))
            .map_err(|e| format!("shading.texture.texture_time: {e}"))?;
        self.texture_time = FrameExpr::Number(t);
        let finite = [
            self.amplitude,
            self.ratio,
            self.threshold,
            self.frequency,
            self.frequency_ratio,
            self.zoom_factor,
            self.implode,
            self.coordinate_speed,
            self.color_tex_gain,
            self.incand_tex_gain,
            self.opacity_tex_gain,
        ];
        if finite.iter().any(|v| !v.is_finite()) || !t.is_finite() {
            return Err("shading.texture: every number must be finite".into());
        }
        Ok(())
    }

    /// The resolved record both renderers evaluate.
    pub fn params(&self) -> TextureParams {
        let r = Vec3::from(self.texture_rotate).map(f32::to_radians);
        // rotate X then Y then Z; the lookup applies the inverse
        let rotate =
            Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
        let scale = Vec3::from(self.texture_scale).map(|s| if s.abs() > 1e-12 { s } else { 1e-12 });
        let zoom = if self.zoom_factor.abs() > 1e-12 {
            self.zoom_factor
        } else {
            1e-12
        };
        TextureParams {
            kind: self.texture_type as u32,
            octaves: self.depth_max.min(MAX_OCTAVES),
            inflection: u32::from(self.inflection),
            invert: u32::from(self.invert_texture),
            // texture point = (rotate⁻¹ · (local − origin)) / (scale · zoom)
            lookup: Mat3::from_diagonal(1.0 / (scale * zoom)) * rotate.transpose(),
            origin: Vec3::from(self.texture_origin),
            implode: self.implode,
            implode_center: Vec3::from(self.implode_center),
            shape: Vec4::new(self.amplitude, self.ratio, self.threshold, self.frequency),
            frequency_ratio: self.frequency_ratio,
            time: self.time(),
            // randomness ≤ 1 keeps every puff centre in its own cell (billow_octave relies on it)
            billow: Vec4::new(
                self.billow_density,
                self.spottyness,
                self.size_rand.clamp(0.0, 1.0),
                self.randomness.clamp(0.0, 1.0),
            ),
            falloff: self.falloff as u32,
            waves: self.num_waves.clamp(1, MAX_WAVES),
            grid_coordinates: u32::from(self.coordinate_method == CoordinateMethod::Grid),
            coordinate_speed: self.coordinate_speed,
            gains: Vec3::new(
                if self.color_texture {
                    self.color_tex_gain
                } else {
                    0.0
                },
                if self.incand_texture {
                    self.incand_tex_gain
                } else {
                    0.0
                },
                if self.opacity_texture {
                    self.opacity_tex_gain
                } else {
                    0.0
                },
            ),
        }
    }
}

/// A texture resolved for rendering (both renderers read this; the GPU gets it in a buffer).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TextureParams {
    /// [`TextureType`] index.
    pub kind: u32,
    /// Octaves.
    pub octaves: u32,
    /// 1: |noise| per octave.
    pub inflection: u32,
    /// 1: 1 − texture.
    pub invert: u32,
    /// Texture point = lookup · (local − origin).
    pub lookup: Mat3,
    /// `textureOrigin`.
    pub origin: Vec3,
    /// `implode`.
    pub implode: f32,
    /// `implodeCenter`.
    pub implode_center: Vec3,
    /// amplitude, ratio, threshold, frequency.
    pub shape: Vec4,
    /// `frequencyRatio`.
    pub frequency_ratio: f32,
    /// `textureTime`, resolved.
    pub time: f32,
    /// billow_density, spottyness, size_rand, randomness.
    pub billow: Vec4,
    /// [`BillowFalloff`] index.
    pub falloff: u32,
    /// Volume Wave directions.
    pub waves: u32,
    /// 1: grid coordinates.
    pub grid_coordinates: u32,
    /// `coordinateSpeed`.
    pub coordinate_speed: f32,
    /// The gain on colour, incandescence and opacity (0 where that toggle is off).
    pub gains: Vec3,
}

/// The direction time moves the Perlin-family textures along (unit length) **[choice]**.
pub const TIME_DIRECTION: Vec3 = Vec3::new(0.577_350_26, 0.577_350_26, 0.577_350_26);
/// Wispy's domain warp: strength and the offsets of its three noise lookups.
pub const WISPY_WARP: f32 = 1.3;
/// Offsets of Wispy's three warp lookups.
pub const WISPY_OFFSETS: [Vec3; 3] = [
    Vec3::new(0.0, 0.0, 0.0),
    Vec3::new(17.1, 31.7, 5.3),
    Vec3::new(43.9, 7.3, 29.1),
];

/// A uniform number in [0, 1) from a hash (24 bits, exact in f32 on both renderers).
fn unit(h: u32) -> f32 {
    (h >> 8) as f32 / 16_777_216.0
}

/// The hash of lattice cell `c` in octave `octave`.
fn cell_hash(c: [i32; 3], octave: u32) -> u32 {
    let h = (c[0] as u32).wrapping_mul(0x8da6_b343)
        ^ (c[1] as u32).wrapping_mul(0xd816_3841)
        ^ (c[2] as u32).wrapping_mul(0xcb1a_b31f)
        ^ octave.wrapping_mul(0x9e37_79b9);
    crate::generate::lowbias32(h)
}

/// The squared distance from q's coordinate (fraction `f` of its cell) to the nearest puff centre
/// the cell `d` cells along can hold (within ½·`randomness` of that cell's centre).
fn billow_gap(d: i32, f: f32, randomness: f32) -> f32 {
    let lo = d as f32 + 0.5 - 0.5 * randomness - f;
    let hi = d as f32 + 0.5 + 0.5 * randomness - f;
    let gap = lo.max(-hi).max(0.0);
    gap * gap
}

/// Squared distances past which no puff reaches q: a radius is at most 1 (the margin covers the
/// rounding of the distance itself, so skipping such a cell changes no value).
const BILLOW_REACH: f32 = 1.0001;

/// The puff of lattice cell `c` in octave `octave` at q: present with probability
/// billow_density, its centre within ½·randomness of the cell's, its radius at most 1.
fn billow_puff(q: Vec3, c: [i32; 3], t: &TextureParams, octave: u32) -> f32 {
    let [density, spottyness, size_rand, randomness] = t.billow.to_array();
    let h = cell_hash(c, octave);
    let h1 = crate::generate::lowbias32(h ^ 0x68e3_1da4);
    let h2 = crate::generate::lowbias32(h1 ^ 0xb529_7a4d);
    let h3 = crate::generate::lowbias32(h2 ^ 0x1b56_c4e9);
    let h4 = crate::generate::lowbias32(h3 ^ 0x7f4a_7c15);
    let h5 = crate::generate::lowbias32(h4 ^ 0x2545_f491);
    let present = if unit(h) < density { 1.0 } else { 0.0 };
    let jitter = Vec3::new(unit(h1), unit(h2), unit(h3)) - 0.5;
    let centre = Vec3::new(c[0] as f32, c[1] as f32, c[2] as f32) + 0.5 + jitter * randomness;
    let radius = (1.0 - size_rand * unit(h4)).max(0.05);
    let d = ((q - centre).length() / radius).min(1.0);
    let profile = match t.falloff {
        0 => 1.0 - d,
        1 => 1.0 - d * d * (3.0 - 2.0 * d),
        3 => 4.0 * d * (1.0 - d),
        _ => (1.0 - d) * (1.0 - d),
    };
    present * profile * (1.0 - spottyness * unit(h5))
}

/// One Billow octave at q (texture units): the sum of the puffs of the 27 cells around it, ≥ 0
/// (so Billow combines its octaves like turbulence: threshold + amplitude · Σ). A cell whose
/// puff cannot reach q, wherever its centre and whatever its radius, adds 0 and is skipped
/// before it is hashed (the reference on BillowyClouds.ma: 2.47 → 2.19 s; the GPU adds up all 27,
/// the same value: on lavapipe the skip made its frame 35 % slower).
fn billow_octave(q: Vec3, t: &TextureParams, octave: u32) -> f32 {
    let base = q.floor();
    let f = q - base;
    let gaps = |f: f32| [-1, 0, 1].map(|d| billow_gap(d, f, t.billow.w));
    let (gx, gy, gz) = (gaps(f.x), gaps(f.y), gaps(f.z));
    let mut sum = 0.0;
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (ix, iy, iz) = ((dx + 1) as usize, (dy + 1) as usize, (dz + 1) as usize);
                if gx[ix] + gy[iy] + gz[iz] >= BILLOW_REACH {
                    continue;
                }
                let c = [base.x as i32 + dx, base.y as i32 + dy, base.z as i32 + dz];
                sum += billow_puff(q, c, t, octave);
            }
        }
    }
    sum
}

/// One Volume Wave octave at q: the mean of `waves` plane waves along fixed spiral directions.
fn wave_octave(q: Vec3, t: &TextureParams) -> f32 {
    let n = t.waves;
    let mut sum = 0.0;
    for k in 0..n {
        let z = 1.0 - (2.0 * k as f32 + 1.0) / n as f32;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.399_963 * k as f32;
        let d = Vec3::new(r * phi.cos(), r * phi.sin(), z);
        sum += (std::f32::consts::TAU * q.dot(d) + t.time).cos();
    }
    sum / n as f32
}

/// The texture's lookup point for local position `local` (and velocity there, for grid
/// coordinates).
pub fn lookup_point(t: &TextureParams, local: Vec3, velocity: Vec3) -> Vec3 {
    let mut l = local;
    if t.grid_coordinates != 0 {
        l -= velocity * (t.coordinate_speed * t.time);
    }
    let mut p = t.lookup * (l - t.origin);
    if t.implode != 0.0 {
        let r = p - t.implode_center;
        let len = r.length();
        if len > 1e-6 {
            p = t.implode_center + r * len.powf(-t.implode);
        }
    }
    p
}

/// The texture's value at texture point `p`, in [0, 1], before gains (docs/shading.md §textures).
pub fn evaluate(t: &TextureParams, p: Vec3) -> f32 {
    let [amplitude, ratio, threshold, frequency] = t.shape.to_array();
    let mut q = p;
    if t.kind == TextureType::Wispy as u32 {
        let h = p * 0.5;
        q += WISPY_WARP
            * Vec3::new(
                perlin3(h + WISPY_OFFSETS[0]),
                perlin3(h + WISPY_OFFSETS[1]),
                perlin3(h + WISPY_OFFSETS[2]),
            );
    }
    if t.kind != TextureType::SpaceTime as u32 && t.kind != TextureType::VolumeWave as u32 {
        q += TIME_DIRECTION * t.time;
    }
    let mut sum = 0.0;
    let mut a = 1.0;
    let mut f = frequency;
    for octave in 0..t.octaves {
        let x = q * f;
        let mut n = match t.kind {
            1 => billow_octave(x, t, octave),
            2 => wave_octave(x, t),
            4 => perlin4(x.extend(t.time * f)),
            _ => perlin3(x),
        };
        if t.inflection != 0 {
            n = n.abs();
        }
        sum += a * n;
        a *= ratio;
        f *= t.frequency_ratio;
    }
    let v = if t.inflection != 0 || t.kind == TextureType::Billow as u32 {
        threshold + amplitude * sum
    } else {
        threshold + 0.5 + 0.5 * amplitude * sum
    };
    let v = v.clamp(0.0, 1.0);
    if t.invert != 0 { 1.0 - v } else { v }
}

/// How a texture value scales an input with gain g: 1 + g·(texture − 1) (g = 0 or the toggle off:
/// no effect; g = 1: the texture itself) **[choice]**.
pub fn gained(value: f32, gain: f32) -> f32 {
    1.0 + gain * (value - 1.0)
}

crate::record!(TextureParams {
    kind,
    octaves,
    inflection,
    invert,
    lookup,
    origin,
    implode,
    implode_center,
    shape,
    frequency_ratio,
    time,
    billow,
    falloff,
    waves,
    grid_coordinates,
    coordinate_speed,
    gains,
});

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_permutation() {
        let mut seen = [false; 256];
        for &v in &PERMUTATION[..256] {
            seen[v as usize] = true;
        }
        assert!(seen.iter().all(|&s| s));
        assert_eq!(PERMUTATION[256..], PERMUTATION[..256]);
    }

    #[test]
    fn perlin_is_zero_on_the_lattice_and_bounded() {
        assert_eq!(perlin3(Vec3::new(3.0, -2.0, 7.0)), 0.0);
        assert_eq!(perlin4(Vec4::new(1.0, 2.0, -3.0, 4.0)), 0.0);
        let mut max: f32 = 0.0;
        for i in 0..20_000 {
            let x = i as f32 * 0.0137;
            let p = Vec3::new(x, x * 1.71 + 0.3, -x * 0.53 + 2.1);
            max = max
                .max(perlin3(p).abs())
                .max(perlin4(p.extend(x * 0.3)).abs());
        }
        assert!(max <= 1.5 && max > 0.4, "{max}");
    }

    #[test]
    fn every_type_stays_in_the_unit_interval_and_varies() {
        for kind in 0..5 {
            let mut t = Texture {
                texture_type: TextureType::from_maya(kind).unwrap(),
                depth_max: 4,
                opacity_texture: true,
                ..Default::default()
            }
            .params();
            t.time = 0.3;
            let values: Vec<f32> = (0..2000)
                .map(|i| {
                    let x = i as f32 * 0.031;
                    evaluate(&t, Vec3::new(x, (x * 3.1).sin(), x * 0.7))
                })
                .collect();
            let (lo, hi) = values
                .iter()
                .fold((1.0f32, 0.0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
            assert!((0.0..=1.0).contains(&lo) && hi <= 1.0, "{kind}: {lo}..{hi}");
            assert!(hi - lo > 0.2, "type {kind} hardly varies: {lo}..{hi}");
        }
    }

    #[test]
    fn billow_skips_only_cells_that_add_nothing() {
        // every cell's puff added up, none skipped, against billow_octave at random points, for
        // each falloff and the extremes of randomness and size
        let every_cell = |q: Vec3, t: &TextureParams, octave: u32| {
            (0..27)
                .map(|n| {
                    let d = [n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1];
                    billow_puff(q, [0, 1, 2].map(|a| q[a].floor() as i32 + d[a]), t, octave)
                })
                .sum::<f32>()
        };
        let mut skipped_some = false;
        for (falloff, randomness, size_rand) in
            [(0, 1.0, 0.0), (1, 0.0, 0.5), (2, 0.5, 1.0), (3, 1.0, 0.4)]
        {
            let mut t = Texture {
                texture_type: TextureType::Billow,
                ..Default::default()
            }
            .params();
            t.falloff = falloff;
            t.billow.z = size_rand;
            t.billow.w = randomness;
            for i in 0..4000u32 {
                let r = |k: u32| unit(crate::generate::lowbias32(i * 3 + k + 1)) * 20.0 - 10.0;
                let q = Vec3::new(r(0), r(1), r(2));
                let (a, b) = (billow_octave(q, &t, i % 3), every_cell(q, &t, i % 3));
                assert!((a - b).abs() <= 1e-6, "{q}: {a} against {b}");
                let f = q - q.floor();
                skipped_some |=
                    (0..3).map(|k| billow_gap(1, f[k], randomness)).sum::<f32>() >= BILLOW_REACH;
            }
        }
        assert!(skipped_some);
    }

    #[test]
    fn gain_blends_towards_no_effect() {
        assert_eq!(gained(0.25, 0.0), 1.0);
        assert_eq!(gained(0.25, 1.0), 0.25);
        assert_eq!(gained(0.25, 0.5), 0.625);
    }
}
