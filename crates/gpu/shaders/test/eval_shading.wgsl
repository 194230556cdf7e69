// Agreement kernel: evaluates the lib/shading.inc.wgsl and lib/sample.inc.wgsl functions at many
// points so that crates/gpu/tests/agreement.rs can compare each result with its Rust twin.
// Input: one Point per invocation. Output: OUT_STRIDE floats per point, in the order below. The
// test puts the constants KP (a ContainerParams) and KR (Ramps of three segments) ahead of it.

struct Point {
    u: vec3<f32>,
    x: f32,
    bias: f32,
    edge: f32,
    falloff: f32,
    cos_theta: f32,
}

const OUT_STRIDE: u32 = 35u;

// the kernel has no ramp atlas: every ramp has a form
fn ramp_value(p: ContainerParams, f: RampForm, which: u32, x: f32) -> vec4<f32> {
    return ramp_form(f, x);
}

@group(0) @binding(0) var<storage, read> points: array<Point>;
@group(0) @binding(1) var<storage, read_write> results: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&points) {
        return;
    }
    let p = points[i];
    let base = i * OUT_STRIDE;
    // 0: the input bias
    results[base] = input_bias(p.x, p.bias);
    // 1..=12: every dropoff shape
    for (var shape = 0u; shape < 12u; shape++) {
        results[base + 1u + shape] = dropoff(p.u, shape, p.edge, p.falloff);
    }
    // 13: a spot cone of 40°, penumbra 10°, dropoff 1.5
    results[base + 13u] = spot_factor(p.cos_theta, 0.6981317, 0.17453292, 1.5);
    // 14..=18: the gradient inputs (grid inputs only read the values passed in)
    let g = GridValues(p.x, 0.0, 0.0, 0.0, 0.0);
    for (var input = 0u; input < 5u; input++) {
        results[base + 14u + input] = input_value(input, p.u, g);
    }
    // 19: quadratic decay at distance 3x
    results[base + 19u] = decay_factor(3.0 * p.x, 2u);
    // 20..=25: an integration step behind T = u, σ = (8x, 2·edge, falloff), Δ = 0.3 (weight, behind)
    let step = integration_step(p.u, vec3<f32>(8.0 * p.x, 2.0 * p.edge, p.falloff), 0.3);
    for (var k = 0u; k < 3u; k++) {
        results[base + 20u + k] = step.weight[k];
        results[base + 23u + k] = step.behind[k];
    }
    // 26..=34: the composition (σ, colour, emission) with biases from the point, gains
    // (falloff, 0, 2·edge), the texture's value cos θ, the dropoff falloff, raw inputs (x, u.x, u.y)
    var params = KP;
    params.biases = vec4<f32>(p.bias, -0.5 * p.bias, 0.7 * p.bias, 0.0);
    let gains = vec3<f32>(p.falloff, 0.0, 2.0 * p.edge);
    let s = compose(params, KR, gains, p.cos_theta, p.falloff, vec3<f32>(p.x, p.u.x, p.u.y));
    for (var k = 0u; k < 3u; k++) {
        results[base + 26u + k] = s.sigma[k];
        results[base + 29u + k] = s.color[k];
        results[base + 32u + k] = s.emission[k];
    }
}
