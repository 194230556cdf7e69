//! Empty-space skipping shared by both renderers: bricks of 8³ voxels known to hold no extinction
//! anywhere (including the interpolation's reach into neighbouring voxels), so a march can step
//! over them without changing a single sample.

use crate::fluid::Container;
use crate::grid::Interpolation;
use crate::shading::Input;
use glam::Vec3;

/// Bricks of voxels that are known to hold no extinction anywhere (including the interpolation's
/// reach into neighbouring voxels): a sample there is 0 without touching the grids. Exact, never an
/// approximation: a brick is empty only where every grid value the opacity input reads is 0 and
/// the opacity ramp is 0 at input 0.
#[derive(Debug)]
pub struct Occupancy {
    /// Voxels per brick edge.
    brick: u32,
    bricks: glam::UVec3,
    resolution: glam::UVec3,
    /// `None`: every brick may be occupied.
    occupied: Option<Vec<bool>>,
}

/// Voxels per brick edge.
pub const BRICK: u32 = 8;

impl Occupancy {
    /// No skipping: every brick may hold extinction.
    pub fn everywhere() -> Self {
        Self {
            brick: BRICK,
            bricks: glam::UVec3::ONE,
            resolution: glam::UVec3::ONE,
            occupied: None,
        }
    }

    /// The occupancy of `container`'s grids as its opacity input reads them.
    pub fn new(container: &Container, interpolation: Interpolation) -> Self {
        let s = &container.shading;
        if s.opacity.eval(0.0) > 0.0 {
            return Self::everywhere();
        }
        let g = &container.grids;
        let (d, t, f, p, v) = needs(s.opacity_input);
        if !(d || t || f || p || v) {
            return Self::everywhere();
        }
        let resolution = container.resolution;
        // bricks are laid over the container's voxels: grids of another size get no skipping
        let sizes = [&g.density, &g.temperature, &g.fuel, &g.pressure]
            .into_iter()
            .flatten()
            .map(|x| x.resolution());
        if sizes
            .chain(g.velocity.as_ref().map(|v| v.resolution()))
            .any(|r| r != resolution)
        {
            return Self::everywhere();
        }
        let bricks = (resolution + BRICK - 1) / BRICK;
        let mut occupied = vec![false; (bricks.x * bricks.y * bricks.z) as usize];
        let halo = if interpolation == Interpolation::Smooth {
            2
        } else {
            1
        } as i64;
        let mut mark = |i: u32, j: u32, k: u32| {
            let range = |v: u32, n: u32| {
                let lo =
                    ((i64::from(v) - 7 - halo).max(0) as u64).div_ceil(u64::from(BRICK)) as u32;
                let lo = lo.min(n - 1);
                let hi = (((i64::from(v) + halo) / i64::from(BRICK)) as u32).min(n - 1);
                lo..=hi
            };
            for bz in range(k, bricks.z) {
                for by in range(j, bricks.y) {
                    for bx in range(i, bricks.x) {
                        occupied[(bx + bricks.x * (by + bricks.y * bz)) as usize] = true;
                    }
                }
            }
        };
        let scalars = [
            (d, &g.density),
            (t, &g.temperature),
            (f, &g.fuel),
            (p, &g.pressure),
        ];
        for grid in scalars
            .iter()
            .filter(|(used, _)| *used)
            .filter_map(|(_, grid)| grid.as_ref())
        {
            for_each_nonzero(
                grid.resolution(),
                grid.data().iter().map(|&x| x != 0.0),
                &mut mark,
            );
        }
        if let (true, Some(vel)) = (v, &g.velocity) {
            for_each_nonzero(
                vel.resolution(),
                vel.data().iter().map(|x| *x != [0.0; 3]),
                &mut mark,
            );
        }
        Self {
            brick: BRICK,
            bricks,
            resolution,
            occupied: Some(occupied),
        }
    }

    /// Whether the brick holding texture position `u` may hold extinction.
    #[inline]
    pub fn may_hold(&self, u: Vec3) -> bool {
        let Some(occupied) = &self.occupied else {
            return true;
        };
        let v = (u * self.resolution.as_vec3())
            .as_uvec3()
            .min(self.resolution - 1)
            / self.brick;
        occupied[(v.x + self.bricks.x * (v.y + self.bricks.y * v.z)) as usize]
    }
}

/// Calls `f(i, j, k)` for every voxel whose flag is set (x fastest).
fn for_each_nonzero(
    r: glam::UVec3,
    flags: impl Iterator<Item = bool>,
    f: &mut impl FnMut(u32, u32, u32),
) {
    for (n, set) in flags.enumerate() {
        if set {
            let n = n as u32;
            f(n % r.x, (n / r.x) % r.y, n / (r.x * r.y));
        }
    }
}

/// What an input needs from the grids.
pub fn needs(input: Input) -> (bool, bool, bool, bool, bool) {
    // (density, temperature, fuel, pressure, velocity)
    match input {
        Input::Density => (true, false, false, false, false),
        Input::Temperature => (false, true, false, false, false),
        Input::Fuel => (false, false, true, false, false),
        Input::Pressure => (false, false, false, true, false),
        Input::Speed => (false, false, false, false, true),
        Input::DensityAndFuel => (true, false, true, false, false),
        _ => (false, false, false, false, false),
    }
}

impl Occupancy {
    /// The parameter where the texture-space ray `o + t·d` leaves the brick holding `u` (mirrors
    /// `brick_exit` in volume.inc.wgsl); a march jumps there, on its own lattice, from a brick
    /// that [`Self::may_hold`] says is empty.
    pub fn brick_exit(&self, o: Vec3, d: Vec3, u: Vec3) -> f32 {
        let r = self.resolution;
        let v = (u * r.as_vec3()).as_uvec3().min(r - 1) / self.brick;
        let lo = (v * self.brick).as_vec3() / r.as_vec3();
        let hi = ((v + 1) * self.brick).min(r).as_vec3() / r.as_vec3();
        let bound = Vec3::select(d.cmpgt(Vec3::ZERO), hi, lo);
        let t = Vec3::select(
            d.cmpne(Vec3::ZERO),
            (bound - o) / d,
            Vec3::splat(f32::INFINITY),
        );
        t.min_element()
    }

    /// Whether no brick can hold extinction: the container renders as nothing.
    pub fn holds_nothing(&self) -> bool {
        self.occupied
            .as_ref()
            .is_some_and(|f| f.iter().all(|&b| !b))
    }

    /// Bricks per axis.
    pub fn bricks(&self) -> glam::UVec3 {
        self.bricks
    }

    /// One flag per brick, x fastest (`None`: no skipping, every brick may hold extinction).
    pub fn occupied(&self) -> Option<&[bool]> {
        self.occupied.as_deref()
    }
}
