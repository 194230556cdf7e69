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
        Self {
            params,
            grids: &container.grids,
            color: &s.color,
            incandescence: &s.incandescence,
            opacity: &s.opacity,
            interpolation: if params.has(flags::SMOOTH) { Interpolation::Smooth } else { Interpolation::Linear },
            dropoff: params.dropoff(),
            inputs: [s.color_input, s.incandescence_input, s.opacity_input],
        }
    }

    fn scalar(&self, grid: &Option<nimbus_scene::grid::ScalarGrid>, u: Vec3) -> f32 {
        grid.as_ref().map_or(0.0, |g| g.sample(u, self.interpolation))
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
            let vel = self.grids.velocity.as_ref().map_or([0.0; 3], |g| g.sample(u, self.interpolation));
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
        let falloff = match self.dropoff {
            Dropoff::UseFalloffGrid => self.grids.falloff.as_ref().map_or(1.0, |g| g.sample(u, self.interpolation)),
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
