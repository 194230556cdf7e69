//! Built-in content generators, so examples and tests need no data files.
//!
//! - `s1_smoke`: the exact S1 smoke of the shared benchmark (value-noise fBm from the `lowbias32`
//!   hash, computed in f64 and stored as f32), 128³ over [−½, ½]³ by default.
//! - `smoke_plume`: a rising, widening column of noisy smoke.
//! - `fire_ball`: a burning ball with density, temperature and fuel.
//! - `cloud_layer`: a flat bank of cloud (4 × 1 × 4), dense in the middle of its height and thinning
//!   towards its top, bottom and sides: the large shape that a built-in texture breaks into clouds.
//!
//! Each grid covers a container of [`Generated::dimensions`] centred on the origin.

use crate::grid::{GridError, Grids, ScalarGrid};
use glam::{DVec3, UVec3};

/// Which generator.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GeneratorKind {
    /// The benchmark's S1 smoke (density only).
    S1Smoke,
    /// A smoke plume (density, temperature).
    SmokePlume,
    /// A fire ball (density, temperature, fuel).
    FireBall,
    /// A flat cloud bank (density).
    CloudLayer,
    /// Homogeneous fog: density 1 everywhere in a unit cube (the paper's Figure 8).
    Fog,
}

/// What a generator made.
#[derive(Clone, Debug)]
pub struct Generated {
    /// The grids.
    pub grids: Grids,
    /// The natural container size.
    pub dimensions: DVec3,
}

/// The `lowbias32` integer hash (Chris Wellons' constants).
pub fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^= x >> 16;
    x
}

/// The lattice value of the cell whose axis hashes (each coordinate times its constant) are
/// `hx`, `hy`, `hz`.
fn lattice(hx: u32, hy: u32, hz: u32, seed: u32) -> f64 {
    f64::from(lowbias32(hx ^ hy ^ hz ^ seed)) / 4_294_967_296.0
}

/// ⌊x⌋ for the finite coordinates the generators use, without a libm call (the baseline x86-64
/// target has no rounding instruction): the same value.
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x { t - 1.0 } else { t }
}

fn fade(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

/// Value noise in [0, 1): lattice values trilinearly blended with the fade t²(3 − 2t).
pub fn value_noise(p: DVec3, seed: u32) -> f64 {
    let base = DVec3::new(floor(p.x), floor(p.y), floor(p.z));
    let f = p - base;
    let (ix, iy, iz) = (base.x as i64, base.y as i64, base.z as i64);
    let (fx, fy, fz) = (fade(f.x), fade(f.y), fade(f.z));
    let lerp = |a: f64, b: f64, t: f64| a + (b - a) * t;
    let axis = |i: i64, k: u32| [(i as u32).wrapping_mul(k), ((i + 1) as u32).wrapping_mul(k)];
    let (hx, hy, hz) = (
        axis(ix, 0x8DA6_B343),
        axis(iy, 0xD816_3841),
        axis(iz, 0xCB1A_B31F),
    );
    let c = |dx: usize, dy: usize, dz: usize| lattice(hx[dx], hy[dy], hz[dz], seed);
    lerp(
        lerp(
            lerp(c(0, 0, 0), c(1, 0, 0), fx),
            lerp(c(0, 1, 0), c(1, 1, 0), fx),
            fy,
        ),
        lerp(
            lerp(c(0, 0, 1), c(1, 0, 1), fx),
            lerp(c(0, 1, 1), c(1, 1, 1), fx),
            fy,
        ),
        fz,
    )
}

/// Normalised fBm: Σ ½ᵒ·noise(p·f0·2ᵒ, seed + o) / Σ ½ᵒ over `octaves` octaves.
pub fn fbm(p: DVec3, octaves: u32, f0: f64, seed: u32) -> f64 {
    fbm_while(p, octaves, f0, seed, |_| true).expect("never stopped")
}

/// [`fbm`], stopped (None) before an octave where `go(upper)` is false, `upper` a bound above the
/// value the remaining octaves can still reach (each noise is below 1). The value, where it
/// finishes, is [`fbm`]'s bit for bit (the same sums in the same order).
fn fbm_while(p: DVec3, octaves: u32, f0: f64, seed: u32, go: impl Fn(f64) -> bool) -> Option<f64> {
    let weight = |o: u32| 0.5f64.powi(o as i32);
    // sums of powers of two: exact
    let norm_all: f64 = (0..octaves).map(weight).sum();
    let (mut sum, mut norm, mut rest) = (0.0, 0.0, norm_all);
    for o in 0..octaves {
        // a margin far above the rounding of these few sums
        if !go((sum + rest) / norm_all + 1e-9) {
            return None;
        }
        let w = weight(o);
        sum += w * value_noise(p * f0 * 2f64.powi(o as i32), seed.wrapping_add(o));
        norm += w;
        rest -= w;
    }
    Some(sum / norm)
}

fn smoothstep(e0: f64, e1: f64, x: f64) -> f64 {
    fade(((x - e0) / (e1 - e0)).clamp(0.0, 1.0))
}

/// The S1 density at point `p` of [−½, ½]³ (bench README formula); `seed` 1 is the benchmark's.
///
/// The density is 0 wherever s ≤ 0, so the shape's octaves stop where even the largest rest of
/// them cannot lift s above 0, and the detail's fBm is skipped where the edge is 0: the same grid
/// bit for bit, with 8 octaves a voxel only inside the smoke (16 % of the 128³ voxels).
pub fn s1_density(p: DVec3, seed: u32) -> f64 {
    let r = p.length();
    let lift = |shape: f64| 0.33 + 0.55 * (shape - 0.5) - r;
    let Some(shape) = fbm_while(p, 5, 6.0, seed, |upper| lift(upper) > 0.0) else {
        return 0.0;
    };
    let edge = smoothstep(0.0, 0.12, lift(shape));
    if edge == 0.0 {
        return 0.0;
    }
    edge * (0.35 + 0.65 * fbm(p, 3, 12.0, seed.wrapping_add(100)))
}

/// Voxel centres of an n-voxel axis over [−d/2, d/2].
fn centre(i: u32, n: u32, d: f64) -> f64 {
    ((f64::from(i) + 0.5) / f64::from(n) - 0.5) * d
}

/// The grids of the N fields `f` gives at the voxel centres of `res` over `dims` (evaluated once
/// a voxel for all N), one z slice per task (the 128³ S1 smoke: 0.4 s single-threaded, half that
/// on two cores).
fn fields<const N: usize>(
    res: UVec3,
    dims: DVec3,
    f: impl Fn(DVec3) -> [f64; N] + Sync,
) -> Result<[ScalarGrid; N], GridError> {
    use rayon::prelude::*;
    let (nx, ny) = (res.x as usize, res.y as usize);
    let slice = (nx * ny).max(1);
    let mut data = vec![[0.0f32; N]; nx * ny * res.z as usize];
    data.par_chunks_mut(slice).enumerate().for_each(|(k, out)| {
        let z = centre(k as u32, res.z, dims.z);
        for (n, v) in out.iter_mut().enumerate() {
            let (i, j) = ((n % nx) as u32, (n / nx) as u32);
            let p = DVec3::new(centre(i, res.x, dims.x), centre(j, res.y, dims.y), z);
            *v = f(p).map(|x| x as f32);
        }
    });
    let mut grids = Vec::with_capacity(N);
    for c in 0..N {
        grids.push(ScalarGrid::new(res, data.iter().map(|v| v[c]).collect())?);
    }
    Ok(grids
        .try_into()
        .unwrap_or_else(|_| unreachable!("N grids were made")))
}

/// One field's grid ([`fields`]).
fn scalar(
    res: UVec3,
    dims: DVec3,
    f: impl Fn(DVec3) -> f64 + Sync,
) -> Result<ScalarGrid, GridError> {
    let [grid] = fields(res, dims, |p| [f(p)])?;
    Ok(grid)
}

/// Runs generator `kind` at `resolution` voxels along its longest axis with `seed`.
pub fn generate(kind: GeneratorKind, resolution: u32, seed: u32) -> Result<Generated, GridError> {
    match kind {
        GeneratorKind::S1Smoke => {
            let res = UVec3::splat(resolution);
            let dims = DVec3::ONE;
            let density = scalar(res, dims, |p| s1_density(p, seed))?;
            Ok(Generated {
                grids: Grids {
                    density: Some(density),
                    ..Grids::default()
                },
                dimensions: dims,
            })
        }
        GeneratorKind::SmokePlume => {
            let res = UVec3::new(resolution.div_ceil(2), resolution, resolution.div_ceil(2));
            let dims = DVec3::new(1.0, 2.0, 1.0);
            // height h ∈ [0, 1] from the bottom; the column widens and thins as it rises
            let shape = |p: DVec3| {
                let h = p.y / dims.y + 0.5;
                let radius = 0.12 + 0.25 * h;
                let swirl = DVec3::new(0.15 * (h * 7.0).sin(), 0.0, 0.15 * (h * 5.0).cos()) * h;
                let r = DVec3::new(p.x - swirl.x, 0.0, p.z - swirl.z).length();
                let n = fbm(p + DVec3::new(0.0, -0.3 * h, 0.0), 5, 4.0, seed);
                let s = radius * (0.6 + 0.8 * n) - r;
                (
                    smoothstep(0.0, 0.08, s)
                        * (1.0 - h).powf(0.7)
                        * (0.4 + 0.6 * fbm(p, 3, 10.0, seed + 50)),
                    h,
                )
            };
            let [density, temperature] = fields(res, dims, |p| {
                let (d, h) = shape(p);
                [d, d * (1.0 - h).powi(3)]
            })?;
            Ok(Generated {
                grids: Grids {
                    density: Some(density),
                    temperature: Some(temperature),
                    ..Grids::default()
                },
                dimensions: dims,
            })
        }
        GeneratorKind::FireBall => {
            let res = UVec3::splat(resolution);
            let dims = DVec3::ONE;
            let field = |p: DVec3| {
                let n = fbm(p, 5, 5.0, seed);
                let r = p.length() / (0.3 + 0.25 * (n - 0.5) * 2.0).max(0.05);
                // r < 1 inside the ball; the core burns
                let density = smoothstep(1.05, 0.75, r) * (0.5 + 0.5 * fbm(p, 3, 11.0, seed + 7));
                let heat = smoothstep(0.95, 0.2, r) * (0.6 + 0.6 * n);
                let fuel = smoothstep(0.7, 0.1, r) * fbm(p, 2, 8.0, seed + 13);
                [density, heat, fuel]
            };
            let [density, temperature, fuel] = fields(res, dims, field)?;
            Ok(Generated {
                grids: Grids {
                    density: Some(density),
                    temperature: Some(temperature),
                    fuel: Some(fuel),
                    ..Grids::default()
                },
                dimensions: dims,
            })
        }
        GeneratorKind::Fog => {
            let res = UVec3::splat(resolution);
            let dims = DVec3::ONE;
            let density = scalar(res, dims, |_| 1.0)?;
            Ok(Generated {
                grids: Grids {
                    density: Some(density),
                    ..Grids::default()
                },
                dimensions: dims,
            })
        }
        GeneratorKind::CloudLayer => {
            let res = UVec3::new(resolution, resolution.div_ceil(4).max(2), resolution);
            let dims = DVec3::new(4.0, 1.0, 4.0);
            let density = scalar(res, dims, |p| {
                // heights h ∈ [0, 1]: a flat base at 0.2, a billowing top up to 0.9
                let h = p.y + 0.5;
                let top = 0.55 + 0.35 * fbm(DVec3::new(p.x, 0.0, p.z) * 0.35, 3, 1.0, seed);
                let band = smoothstep(0.15, 0.3, h) * smoothstep(top, top - 0.25, h);
                let edge = smoothstep(2.0, 1.4, p.x.abs().max(p.z.abs()));
                band * edge
            })?;
            Ok(Generated {
                grids: Grids {
                    density: Some(density),
                    ..Grids::default()
                },
                dimensions: dims,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lowbias32_known_values() {
        // lowbias32(0) = 0 (every step keeps 0); lowbias32(1) from the constants by hand
        assert_eq!(lowbias32(0), 0);
        let mut x: u32 = 1;
        x ^= x >> 16;
        x = x.wrapping_mul(0x7feb352d);
        x ^= x >> 15;
        x = x.wrapping_mul(0x846ca68b);
        x ^= x >> 16;
        assert_eq!(lowbias32(1), x);
    }

    #[test]
    fn value_noise_interpolates_lattice_values() {
        let v = value_noise(DVec3::new(2.0, -3.0, 5.0), 9);
        let cell = lattice(
            2u32.wrapping_mul(0x8DA6_B343),
            (-3i32 as u32).wrapping_mul(0xD816_3841),
            5u32.wrapping_mul(0xCB1A_B31F),
            9,
        );
        assert_eq!(v, cell);
        for x in [-2.5, -2.0, -1e-9, 0.0, 0.7, 3.0, 95.9] {
            assert_eq!(floor(x), f64::floor(x), "{x}");
        }
        let f = fbm(DVec3::new(0.1, 0.2, 0.3), 4, 3.0, 1);
        assert!((0.0..1.0).contains(&f));
    }

    #[test]
    fn s1_density_skips_only_what_is_zero() {
        // the formula as the bench README writes it, every octave at every point
        let plain = |p: DVec3, seed: u32| {
            let s = 0.33 + 0.55 * (fbm(p, 5, 6.0, seed) - 0.5) - p.length();
            smoothstep(0.0, 0.12, s) * (0.35 + 0.65 * fbm(p, 3, 12.0, seed.wrapping_add(100)))
        };
        let n = 48;
        let mut inside = 0;
        for seed in [1, 7] {
            for i in 0..n * n * n {
                let c = |k: u32| centre(k, n, 1.3);
                let p = DVec3::new(c(i % n), c(i / n % n), c(i / (n * n)));
                let v = s1_density(p, seed);
                assert_eq!(v.to_bits(), plain(p, seed).to_bits(), "{p} seed {seed}");
                inside += usize::from(v > 0.0);
            }
        }
        // both kinds of point were met
        assert!(
            inside > 1000 && inside < 2 * 48 * 48 * 48 - 1000,
            "{inside}"
        );
    }

    /// The bench README's check values at 128³: max 0.92844, 335,904 non-zero voxels.
    /// (Small resolution here; the full check runs against the real file in the io tests.)
    #[test]
    fn s1_is_zero_outside_the_sphere_of_radius_0_62() {
        // |p| ≥ 0.33 + 0.275 = 0.605 → s ≤ 0
        assert_eq!(s1_density(DVec3::new(0.61, 0.0, 0.0), 1), 0.0);
        assert!(s1_density(DVec3::ZERO, 1) > 0.3);
    }
}
