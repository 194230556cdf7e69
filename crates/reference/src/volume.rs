//! A container as the reference sees it: it answers "what is here?" at a texture position
//! (`sigma` and the source terms), exactly, from the resolved [`ContainerParams`] and the model's
//! exact ramps (docs/shading.md §per-sample).

use glam::Vec3;

use nimbus_scene::fluid::Container;
use nimbus_scene::grid::{Grids, Interpolation};
use nimbus_scene::occupancy::{Occupancy, needs};
use nimbus_scene::params::{ContainerParams, flags};
use nimbus_scene::ramp::Ramp;
use nimbus_scene::sample;
use nimbus_scene::shading::{self, Dropoff, GridValues, Input};
use nimbus_scene::texture::{self, TextureParams};

pub use nimbus_scene::sample::Sample;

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
    /// The built-in texture, where it touches anything.
    texture: Option<TextureParams>,
    dimensions: Vec3,
    /// The lights (by index) that do not light it (light linking).
    pub unlit_by: &'a [usize],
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
            texture: s.texture.active().then(|| s.texture.params()),
            dimensions: container.dimensions.as_vec3(),
            unlit_by: &container.unlit_by,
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

    /// Input `which` (colour, incandescence, opacity) at `u`, before the texture and the bias.
    fn input(&self, which: usize, u: Vec3) -> f32 {
        let input = self.inputs[which];
        shading::input_value(input, u, &self.values(input, u))
    }

    /// The texture's value at `u` for the channels whose inputs are `inputs` (`None`: a channel
    /// that does not count here): 1 without a texture, or where it cannot change anything — it
    /// scales the inputs it is on, so where each of them is 0 its value does not matter (the
    /// GPU's `touches_texture`).
    fn texture_at(&self, u: Vec3, inputs: [Option<f32>; 3]) -> f32 {
        let Some(t) = &self.texture else {
            return 1.0;
        };
        let touches = (0..3).any(|w| t.gains[w] != 0.0 && inputs[w].is_some_and(|x| x != 0.0));
        if !touches {
            return 1.0;
        }
        let velocity = match (t.grid_coordinates, &self.grids.velocity) {
            (1, Some(v)) => {
                Vec3::from(v.sample(u, self.interpolation)) * self.params.velocity_scale
            }
            _ => Vec3::ZERO,
        };
        let local = (u - 0.5) * self.dimensions;
        texture::evaluate(t, texture::lookup_point(t, local, velocity))
    }

    /// Whether the brick holding `u` may hold extinction (false: every sample in it is 0).
    pub fn may_hold(&self, u: Vec3) -> bool {
        self.occupancy.may_hold(u)
    }

    /// Where the texture-space ray `o + t·d` leaves the brick holding `u`.
    pub fn brick_exit(&self, o: Vec3, d: Vec3, u: Vec3) -> f32 {
        self.occupancy.brick_exit(o, d, u)
    }

    /// Extinction per local unit at `u` (all a shadow ray needs: the texture only where it scales
    /// a non-zero opacity input).
    pub fn sigma(&self, u: Vec3) -> Vec3 {
        if !self.occupancy.may_hold(u) {
            return Vec3::ZERO;
        }
        let drop = self.drop(u);
        if drop <= 0.0 {
            return Vec3::ZERO;
        }
        let x = self.input(2, u);
        let tex = self.texture_at(u, [None, None, Some(x)]);
        self.sigma_of(x, tex, drop)
    }

    /// The dropoff at `u`.
    fn drop(&self, u: Vec3) -> f32 {
        let falloff = match self.dropoff {
            Dropoff::UseFalloffGrid => self
                .grids
                .falloff
                .as_ref()
                .map_or(1.0, |g| g.sample(u, self.interpolation)),
            _ => 1.0,
        };
        shading::dropoff(u, self.dropoff, self.params.biases.w, falloff)
    }

    /// Extinction from the opacity input `x`, the texture's value and the dropoff.
    fn sigma_of(&self, x: f32, tex: f32, drop: f32) -> Vec3 {
        let gain = self.gain(2);
        sample::alpha(&self.params, gain, tex, drop, x, |b| self.opacity.eval(b))
            * self.params.sigma_per_alpha
    }

    /// The texture's gain on channel `which` (0 without a texture).
    fn gain(&self, which: usize) -> f32 {
        self.texture.as_ref().map_or(0.0, |t| t.gains[which])
    }

    /// Extinction, colour and emission at `u` (nimbus_scene::sample::compose); each input read
    /// once, colour and incandescence only where σ is not 0.
    pub fn sample(&self, u: Vec3) -> Sample {
        if !self.occupancy.may_hold(u) {
            return Sample::default();
        }
        let drop = self.drop(u);
        if drop <= 0.0 {
            return Sample::default();
        }
        let opacity = self.input(2, u);
        // the colour and incandescence inputs are read up front where the texture may need them
        let early = [0, 1].map(|w| (self.gain(w) != 0.0).then(|| self.input(w, u)));
        let tex = self.texture_at(u, [early[0], early[1], Some(opacity)]);
        let gains = Vec3::new(self.gain(0), self.gain(1), self.gain(2));
        sample::compose(
            &self.params,
            gains,
            tex,
            drop,
            |w| match w {
                2 => opacity,
                _ => early[w].unwrap_or_else(|| self.input(w, u)),
            },
            |w, b| match w {
                0 => self.color.eval(b),
                1 => self.incandescence.eval(b),
                _ => Vec3::splat(self.opacity.eval(b)),
            },
        )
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
                unlit_by: Vec::new(),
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
