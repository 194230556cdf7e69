//! A container as the reference sees it: it answers "what is here?" at a texture position
//! (`sigma` and the source terms), exactly, from the resolved [`ContainerParams`] and the model's
//! exact ramps (docs/shading.md §per-sample).

use glam::Vec3;

use nimbus_scene::fluid::Container;
use nimbus_scene::grid::{Grids, Interpolation};
use nimbus_scene::params::{ContainerParams, flags};
use nimbus_scene::ramp::Ramp;
use nimbus_scene::shading::{self, Dropoff, GridValues, Input};

/// What one container holds at one point.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sample {
    /// Extinction per local unit, per channel.
    pub sigma: Vec3,
    /// The colour ramp's value (the albedo lights multiply).
    pub color: Vec3,
    /// The incandescence (emission) ramp's value.
    pub emission: Vec3,
}

/// One container prepared for marching.
#[derive(Debug)]
pub struct Volume<'a> {
    /// The resolved record (shared with the GPU).
    pub params: ContainerParams,
    grids: &'a Grids,
    color: &'a Ramp<Vec3>,
    incandescence: &'a Ramp<Vec3>,
    opacity: &'a Ramp<f32>,
    interpolation: Interpolation,
    dropoff: Dropoff,
    inputs: [Input; 3],
    occupancy: Occupancy,
}

/// Bricks of voxels that are known to hold no extinction anywhere (including the interpolation's
/// reach into neighbouring voxels): a sample there is 0 without touching the grids. Exact, never an
/// approximation: a brick is empty only where every grid value the opacity input reads is 0 and
/// the opacity ramp is 0 at input 0.
#[derive(Debug)]
struct Occupancy {
    /// Voxels per brick edge.
    brick: u32,
    bricks: glam::UVec3,
    resolution: glam::UVec3,
    /// `None`: every brick may be occupied.
    occupied: Option<Vec<bool>>,
}

const BRICK: u32 = 8;

impl Occupancy {
    fn everywhere() -> Self {
        Self {
            brick: BRICK,
            bricks: glam::UVec3::ONE,
            resolution: glam::UVec3::ONE,
            occupied: None,
        }
    }

    fn new(container: &Container, interpolation: Interpolation) -> Self {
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
    fn may_hold(&self, u: Vec3) -> bool {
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
fn needs(input: Input) -> (bool, bool, bool, bool, bool) {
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

impl<'a> Volume<'a> {
    /// Prepares `container`.
    pub fn new(container: &'a Container) -> Self {
        let params = ContainerParams::new(container, 0);
        let s = &container.shading;
        let interpolation = if params.has(flags::SMOOTH) {
            Interpolation::Smooth
        } else {
            Interpolation::Linear
        };
        Self {
            params,
            grids: &container.grids,
            color: &s.color,
            incandescence: &s.incandescence,
            opacity: &s.opacity,
            interpolation,
            dropoff: params.dropoff(),
            inputs: [s.color_input, s.incandescence_input, s.opacity_input],
            occupancy: Occupancy::new(container, interpolation),
        }
    }

    fn scalar(&self, grid: &Option<nimbus_scene::grid::ScalarGrid>, u: Vec3) -> f32 {
        grid.as_ref()
            .map_or(0.0, |g| g.sample(u, self.interpolation))
    }

    /// The grid values `input` needs at `u`, scaled (others stay 0).
    fn values(&self, input: Input, u: Vec3) -> GridValues {
        let (d, t, f, p, v) = needs(input);
        let sc = self.params.scales;
        let mut g = GridValues::default();
        if d {
            g.density = self.scalar(&self.grids.density, u) * sc.x;
        }
        if t {
            g.temperature = self.scalar(&self.grids.temperature, u) * sc.y;
        }
        if f {
            g.fuel = self.scalar(&self.grids.fuel, u) * sc.z;
        }
        if p {
            g.pressure = self.scalar(&self.grids.pressure, u) * sc.w;
        }
        if v {
            let vel = self
                .grids
                .velocity
                .as_ref()
                .map_or([0.0; 3], |g| g.sample(u, self.interpolation));
            g.speed = (Vec3::from(vel) * self.params.velocity_scale).length();
        }
        g
    }

    fn biased_input(&self, which: usize, u: Vec3) -> f32 {
        let input = self.inputs[which];
        let x = shading::input_value(input, u, &self.values(input, u));
        shading::input_bias(x, self.params.biases[which])
    }

    /// Extinction per local unit at `u` (all a shadow ray needs).
    pub fn sigma(&self, u: Vec3) -> Vec3 {
        if !self.occupancy.may_hold(u) {
            return Vec3::ZERO;
        }
        let falloff = match self.dropoff {
            Dropoff::UseFalloffGrid => self
                .grids
                .falloff
                .as_ref()
                .map_or(1.0, |g| g.sample(u, self.interpolation)),
            _ => 1.0,
        };
        let drop = shading::dropoff(u, self.dropoff, self.params.biases.w, falloff);
        if drop <= 0.0 {
            return Vec3::ZERO;
        }
        let alpha = self.opacity.eval(self.biased_input(2, u)).max(0.0) * drop;
        alpha * self.params.sigma_per_alpha
    }

    /// Extinction, colour and emission at `u`.
    pub fn sample(&self, u: Vec3) -> Sample {
        let sigma = self.sigma(u);
        if sigma == Vec3::ZERO {
            return Sample::default();
        }
        Sample {
            sigma,
            color: self.color.eval(self.biased_input(0, u)),
            emission: self.incandescence.eval(self.biased_input(1, u)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat4, DVec3, UVec3};
    use nimbus_scene::grid::ScalarGrid;
    use std::sync::Arc;

    /// Skipping empty bricks never changes a sample: compare with the brute-force lookup at points
    /// all over a grid that is zero except for a few scattered voxels.
    #[test]
    fn occupancy_skipping_is_exact() {
        let r = UVec3::new(37, 20, 9);
        let grid = ScalarGrid::from_fn(r, |i, j, k| {
            if (i * 7 + j * 3 + k) % 97 == 0 {
                1.0 + i as f32
            } else {
                0.0
            }
        })
        .unwrap();
        for interpolation in [Interpolation::Linear, Interpolation::Smooth] {
            let container = Container {
                name: "sparse".into(),
                resolution: r,
                grids: Arc::new(Grids {
                    density: Some(grid.clone()),
                    ..Grids::default()
                }),
                dimensions: DVec3::ONE,
                world_from_local: DMat4::IDENTITY,
                shading: nimbus_scene::fluid::FluidShading {
                    render_interpolator: interpolation,
                    ..Default::default()
                },
            };
            let fast = Volume::new(&container);
            let mut slow = Volume::new(&container);
            slow.occupancy = Occupancy::everywhere();
            let mut sampler = crate::Sampler::new(1, 2, 3, 4, 5);
            let mut nonzero = 0;
            for _ in 0..200_000 {
                let u = Vec3::new(sampler.uniform(), sampler.uniform(), sampler.uniform());
                let (a, b) = (fast.sigma(u), slow.sigma(u));
                assert_eq!(a, b, "at {u}");
                nonzero += usize::from(b != Vec3::ZERO);
            }
            assert!(
                nonzero > 1000,
                "the test must reach occupied bricks: {nonzero}"
            );
        }
    }
}
