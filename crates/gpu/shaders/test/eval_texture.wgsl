// Agreement kernel for lib/texture.inc.wgsl: evaluates the texture TX (a constant the test emits
// ahead of this file) at many local positions, so crates/gpu/tests/agreement.rs can compare each
// value with nimbus_scene::texture::evaluate. Input: position and velocity per point.

struct TexturePoint {
    local: vec3<f32>,
    _pad0: f32,
    velocity: vec3<f32>,
    _pad1: f32,
}

@group(0) @binding(0) var<storage, read> points: array<TexturePoint>;
@group(0) @binding(1) var<storage, read_write> results: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&points) {
        return;
    }
    let p = points[i];
    results[i] = texture_value(TX, texture_point(TX, p.local, p.velocity));
}
