//! Dense voxel grids, sampled at voxel centres in texture space (docs/shading.md §grids).
//!
//! A grid of resolution (nx, ny, nz) covers the unit cube of texture space; voxel (i, j, k) has its
//! centre at ((i + ½)/nx, (j + ½)/ny, (k + ½)/nz). Storage is x fastest, then y, then z (the order of
//! Maya's caches and of a 3D texture upload). Outside the unit cube every grid is 0; inside it the
//! lookups clamp to the outermost voxel centres, exactly as a GPU sampler with clamp-to-edge does.

use glam::{UVec3, Vec3};

/// How a grid is reconstructed between voxel centres (Maya `renderInterpolator`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Trilinear between the eight nearest voxel centres.
    #[default]
    Linear,
    /// Tricubic uniform B-spline over the 4³ nearest voxel centres (smooth, slightly blurring).
    Smooth,
}

/// A dense grid of `f32` values.
#[derive(Clone, Debug, PartialEq)]
pub struct ScalarGrid {
    resolution: UVec3,
    data: Vec<f32>,
}

/// A dense grid of 3-vectors (velocity), stored at voxel centres.
#[derive(Clone, Debug, PartialEq)]
pub struct VectorGrid {
    resolution: UVec3,
    data: Vec<[f32; 3]>,
}

/// Why a grid could not be made from the values given.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GridError {
    /// The value count does not match nx·ny·nz.
    #[error("grid of {resolution:?} voxels needs {expected} values, found {found}")]
    Size {
        /// The declared resolution.
        resolution: [u32; 3],
        /// nx·ny·nz.
        expected: usize,
        /// Values given.
        found: usize,
    },
    /// A resolution axis is zero.
    #[error("grid resolution {0:?} has a zero axis")]
    Empty([u32; 3]),
}

fn voxel_count(resolution: UVec3) -> Result<usize, GridError> {
    if resolution.min_element() == 0 {
        return Err(GridError::Empty(resolution.to_array()));
    }
    Ok(resolution.x as usize * resolution.y as usize * resolution.z as usize)
}

macro_rules! grid_common {
    ($grid:ident, $value:ty, $zero:expr) => {
        impl $grid {
            /// A grid from values in x-fastest order; their count must be nx·ny·nz.
            pub fn new(resolution: UVec3, data: Vec<$value>) -> Result<Self, GridError> {
                let expected = voxel_count(resolution)?;
                if data.len() != expected {
                    return Err(GridError::Size {
                        resolution: resolution.to_array(),
                        expected,
                        found: data.len(),
                    });
                }
                Ok(Self { resolution, data })
            }

            /// A grid with every voxel `f(i, j, k)`.
            pub fn from_fn(
                resolution: UVec3,
                mut f: impl FnMut(u32, u32, u32) -> $value,
            ) -> Result<Self, GridError> {
                let mut data = Vec::with_capacity(voxel_count(resolution)?);
                for k in 0..resolution.z {
                    for j in 0..resolution.y {
                        for i in 0..resolution.x {
                            data.push(f(i, j, k));
                        }
                    }
                }
                Ok(Self { resolution, data })
            }

            /// Voxels per axis.
            pub fn resolution(&self) -> UVec3 {
                self.resolution
            }

            /// The values, x fastest.
            pub fn data(&self) -> &[$value] {
                &self.data
            }

            /// The value of voxel (i, j, k), clamped to the grid.
            #[inline]
            pub fn voxel(&self, i: i32, j: i32, k: i32) -> $value {
                let r = self.resolution.as_ivec3() - 1;
                let (i, j, k) = (i.clamp(0, r.x), j.clamp(0, r.y), k.clamp(0, r.z));
                self.data[i as usize
                    + self.resolution.x as usize
                        * (j as usize + self.resolution.y as usize * k as usize)]
            }

            /// The grid reconstructed at texture position `u` (0 outside the unit cube).
            pub fn sample(&self, u: Vec3, interpolation: Interpolation) -> $value {
                if !inside_unit_cube(u) {
                    return $zero;
                }
                match interpolation {
                    Interpolation::Linear => self.trilinear(u),
                    Interpolation::Smooth => self.tricubic(u),
                }
            }

            #[inline]
            fn trilinear(&self, u: Vec3) -> $value {
                let r = self.resolution;
                let p = u * r.as_vec3() - 0.5;
                let (x0, x1, fx) = axis(p.x, r.x);
                let (y0, y1, fy) = axis(p.y, r.y);
                let (z0, z1, fz) = axis(p.z, r.z);
                let nx = r.x as usize;
                let nxy = nx * r.y as usize;
                let (r00, r10) = (nx * y0 + nxy * z0, nx * y1 + nxy * z0);
                let (r01, r11) = (nx * y0 + nxy * z1, nx * y1 + nxy * z1);
                let d = &self.data;
                let row = |base: usize| Self::lerp(d[base + x0], d[base + x1], fx);
                let near = Self::lerp(row(r00), row(r10), fy);
                let far = Self::lerp(row(r01), row(r11), fy);
                Self::lerp(near, far, fz)
            }

            fn tricubic(&self, u: Vec3) -> $value {
                let p = u * self.resolution.as_vec3() - 0.5;
                let base = p.floor();
                let f = p - base;
                let b = base.as_ivec3();
                let (wx, wy, wz) = (
                    bspline_weights(f.x),
                    bspline_weights(f.y),
                    bspline_weights(f.z),
                );
                let mut acc = $zero;
                for k in 0..4 {
                    for j in 0..4 {
                        for i in 0..4 {
                            let w = wx[i] * wy[j] * wz[k];
                            let v = self.voxel(
                                b.x + i as i32 - 1,
                                b.y + j as i32 - 1,
                                b.z + k as i32 - 1,
                            );
                            acc = Self::add_scaled(acc, v, w);
                        }
                    }
                }
                acc
            }
        }
    };
}

grid_common!(ScalarGrid, f32, 0.0);
grid_common!(VectorGrid, [f32; 3], [0.0; 3]);

impl ScalarGrid {
    #[inline]
    fn add_scaled(acc: f32, v: f32, w: f32) -> f32 {
        acc + v * w
    }

    #[inline]
    fn lerp(a: f32, b: f32, t: f32) -> f32 {
        a + (b - a) * t
    }

    /// Smallest and largest value.
    pub fn range(&self) -> (f32, f32) {
        self.data
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

impl VectorGrid {
    #[inline]
    fn add_scaled(acc: [f32; 3], v: [f32; 3], w: f32) -> [f32; 3] {
        [acc[0] + v[0] * w, acc[1] + v[1] * w, acc[2] + v[2] * w]
    }

    #[inline]
    fn lerp(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
        [
            a[0] + (b[0] - a[0]) * t,
            a[1] + (b[1] - a[1]) * t,
            a[2] + (b[2] - a[2]) * t,
        ]
    }
}

/// The two clamped lattice indices around continuous index `p` on an axis of `n` voxels, and the
/// fraction between them. `p` ≥ −½ inside the unit cube, so truncation plus a sign fix is floor.
#[inline]
fn axis(p: f32, n: u32) -> (usize, usize, f32) {
    let truncated = p as i32;
    let i = truncated - i32::from(p < truncated as f32);
    let last = n as i32 - 1;
    (
        i.clamp(0, last) as usize,
        (i + 1).clamp(0, last) as usize,
        p - i as f32,
    )
}

/// True where `u` lies in the closed unit cube.
#[inline]
pub fn inside_unit_cube(u: Vec3) -> bool {
    u.cmpge(Vec3::ZERO).all() && u.cmple(Vec3::ONE).all()
}

/// Uniform cubic B-spline weights for the four lattice points around a sample at fraction `t`
/// past the second one. They sum to 1 and are all ≥ 0 (docs/shading.md §grids).
#[inline]
pub fn bspline_weights(t: f32) -> [f32; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    let s = 1.0 - t;
    [
        s * s * s / 6.0,
        (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
        (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
        t3 / 6.0,
    ]
}

/// The grids one container holds; each is optional.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Grids {
    /// Density (Maya `density`).
    pub density: Option<ScalarGrid>,
    /// Temperature (Maya `temperature`; VDB `temperature` or `heat`).
    pub temperature: Option<ScalarGrid>,
    /// Fuel (Maya `fuel`; VDB `fuel`, `flame` or `flames`).
    pub fuel: Option<ScalarGrid>,
    /// Pressure (Maya `pressure`).
    pub pressure: Option<ScalarGrid>,
    /// Velocity at voxel centres (Maya `velocity`; VDB `vel` or `velocity`).
    pub velocity: Option<VectorGrid>,
    /// Falloff (Maya `falloff`), read by the `use_falloff_grid` dropoff.
    pub falloff: Option<ScalarGrid>,
}

impl Grids {
    /// The resolution shared by the scalar grids (the first present), if any grid is present.
    pub fn resolution(&self) -> Option<UVec3> {
        [
            &self.density,
            &self.temperature,
            &self.fuel,
            &self.pressure,
            &self.falloff,
        ]
        .into_iter()
        .flatten()
        .map(ScalarGrid::resolution)
        .chain(self.velocity.as_ref().map(VectorGrid::resolution))
        .next()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp_x(n: u32) -> ScalarGrid {
        ScalarGrid::from_fn(UVec3::new(n, 2, 2), |i, _, _| i as f32).unwrap()
    }

    #[test]
    fn trilinear_hits_voxel_centres_and_midpoints() {
        let g = ramp_x(4);
        // centre of voxel 1 is u.x = 1.5/4
        assert!(
            (g.sample(Vec3::new(1.5 / 4.0, 0.5, 0.5), Interpolation::Linear) - 1.0).abs() < 1e-6
        );
        // halfway between voxels 1 and 2
        assert!((g.sample(Vec3::new(0.5, 0.5, 0.5), Interpolation::Linear) - 1.5).abs() < 1e-6);
        // clamped between the last centre and the face
        assert!((g.sample(Vec3::new(1.0, 0.5, 0.5), Interpolation::Linear) - 3.0).abs() < 1e-6);
        assert_eq!(
            g.sample(Vec3::new(1.01, 0.5, 0.5), Interpolation::Linear),
            0.0
        );
    }

    #[test]
    fn bspline_reproduces_linear_functions() {
        // A cubic B-spline reproduces linear data exactly away from the clamped border.
        let g = ramp_x(8);
        let v = g.sample(Vec3::new(0.45, 0.5, 0.5), Interpolation::Smooth);
        // p = 0.45·8 − 0.5 = 3.1
        assert!((v - 3.1).abs() < 1e-5, "{v}");
        let w = bspline_weights(0.3);
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn wrong_value_count_is_an_error() {
        let e = ScalarGrid::new(UVec3::new(2, 2, 2), vec![0.0; 7]).unwrap_err();
        assert_eq!(
            e,
            GridError::Size {
                resolution: [2, 2, 2],
                expected: 8,
                found: 7
            }
        );
    }
}
