//! The per-sample composition (docs/shading.md §per-sample), defined once: what one container
//! holds at one point, from its raw inputs, the texture's value there and the dropoff. The
//! reference calls [`compose`] and [`alpha`]; the WGSL twins (`compose`, `alpha` in
//! crates/gpu/shaders/lib/volume.inc.wgsl) are held to them point by point by
//! crates/gpu/tests/agreement.rs. How a ramp is evaluated is the caller's: the reference's exact
//! ramps, the GPU's atlas or segment.

use crate::params::ContainerParams;
use crate::shading::input_bias;
use crate::texture::gained;
use glam::Vec3;

/// What one container holds at one point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Sample {
    /// Extinction per local unit, per channel.
    pub sigma: Vec3,
    /// The colour ramp's value (the albedo lights multiply).
    pub color: Vec3,
    /// The incandescence (emission) ramp's value.
    pub emission: Vec3,
}

/// A channel's input as its ramp reads it: the raw value `x` times the texture's factor for the
/// channel (`tex` the texture's value, `gain` the channel's texture gain; 1 without a texture),
/// then biased.
pub fn biased_input(x: f32, tex: f32, gain: f32, bias: f32) -> f32 {
    input_bias(x * gained(tex, gain), bias)
}

/// The opacity α from the raw opacity input `x`: through the opacity ramp (`opacity`), never
/// below 0, times the dropoff `drop`. σ = α · sigma_per_alpha.
pub fn alpha(
    p: &ContainerParams,
    gain: f32,
    tex: f32,
    drop: f32,
    x: f32,
    opacity: impl FnOnce(f32) -> f32,
) -> f32 {
    opacity(biased_input(x, tex, gain, p.biases.z)).max(0.0) * drop
}

/// The sample: σ from the opacity channel ([`alpha`]), then colour and incandescence through
/// their ramps. `x(which)` is the raw input of channel `which` (0 colour, 1 incandescence,
/// 2 opacity), `ramp(which, biased)` its ramp's value; `gains` the texture's gain per channel.
/// Where σ is 0 nothing else is read (the sample is empty).
pub fn compose(
    p: &ContainerParams,
    gains: Vec3,
    tex: f32,
    drop: f32,
    x: impl Fn(usize) -> f32,
    ramp: impl Fn(usize, f32) -> Vec3,
) -> Sample {
    let a = alpha(p, gains.z, tex, drop, x(2), |b| ramp(2, b).x);
    let sigma = a * p.sigma_per_alpha;
    if sigma == Vec3::ZERO {
        return Sample::default();
    }
    let channel = |w: usize| ramp(w, biased_input(x(w), tex, gains[w], p.biases[w]));
    Sample {
        sigma,
        color: channel(0),
        emission: channel(1),
    }
}
