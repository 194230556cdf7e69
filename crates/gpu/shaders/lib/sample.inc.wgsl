// The per-sample composition, mirroring nimbus_scene::sample function for function (the Rust is
// the definition; crates/gpu/tests/agreement.rs holds them together point by point). How a ramp
// is read is the includer's: `ramp_value(p, form, which, x)` (volume.inc.wgsl: the form or the
// ramp atlas; the agreement kernel: the form). No entry points.

// A container's colour, incandescence and opacity ramp forms.
struct Ramps {
    color: RampForm,
    incandescence: RampForm,
    opacity: RampForm,
}

struct Sample {
    sigma: vec3<f32>,
    color: vec3<f32>,
    emission: vec3<f32>,
}

// A ramp's value at x from its form (RampForm; not RAMP_ATLAS): v0 where the form is constant,
// the segment otherwise.
fn ramp_form(f: RampForm, x: f32) -> vec4<f32> {
    if f.analytic == RAMP_ZERO {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    if f.analytic == RAMP_CONSTANT {
        return f.v0;
    }
    return mix(f.v0, f.v1, clamp((x - f.p0) * f.inv_width, 0.0, 1.0));
}

// mirrors texture::gained
fn gained(value: f32, gain: f32) -> f32 {
    return 1.0 + gain * (value - 1.0);
}

// mirrors sample::biased_input
fn biased_input(x: f32, tex: f32, gain: f32, bias: f32) -> f32 {
    return input_bias(x * gained(tex, gain), bias);
}

// mirrors sample::alpha: σ = α · sigma_per_alpha
fn alpha(p: ContainerParams, opacity: RampForm, gain: f32, tex: f32, drop: f32, x: f32) -> f32 {
    return max(ramp_value(p, opacity, 2u, biased_input(x, tex, gain, p.biases.z)).x, 0.0) * drop;
}

// mirrors sample::compose: x holds the raw colour, incandescence and opacity inputs
fn compose(p: ContainerParams, k: Ramps, gains: vec3<f32>, tex: f32, drop: f32, x: vec3<f32>) -> Sample {
    var s: Sample;
    s.sigma = alpha(p, k.opacity, gains.z, tex, drop, x.z) * p.sigma_per_alpha;
    if all(s.sigma == vec3<f32>(0.0)) {
        return s;
    }
    s.color = ramp_value(p, k.color, 0u, biased_input(x.x, tex, gains.x, p.biases.x)).xyz;
    s.emission = ramp_value(p, k.incandescence, 1u, biased_input(x.y, tex, gains.y, p.biases.y)).xyz;
    return s;
}
