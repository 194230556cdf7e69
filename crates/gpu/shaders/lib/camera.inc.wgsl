// The camera's rays (docs/shading.md §integration): a pixel's samples and the ray through each,
// read by the march and by the visibility pass, which must see along the same rays.

@group(0) @binding(BINDING_UNIFORM) var<uniform> frame: FrameParams;

// Sample `sample` of a pixel's (x, y, march offset), in [0, 1)³: the additive recurrence
// fract(r + s·α) with Roberts's α = (φ⁻¹, φ⁻², φ⁻³), φ the root of x⁴ = x + 1 (1.2207…). A
// pixel's n samples spread over the cube far more evenly than n independent ones, which lowers
// the noise at equal spp (docs/performance.md §noise). x and y start at the pixel's centre, the
// same for every pixel of a sample (`sample_position`): the visibility pass draws the meshes once
// a sample, shifted by that offset, so that each pixel's centre looks along its ray, and the
// centre errs least (at an edge a random offset errs twice as much on average, a corner four
// times; a field's gradient adds a random offset's variance everywhere). The march offset starts
// at a random point per pixel and key. 32-bit fixed point, so the sum wraps exactly.
const R3: vec3<u32> = vec3<u32>(3518319155u, 2882110345u, 2360945575u);

fn fixed_to_unit(x: u32) -> f32 {
    return f32(x >> 8u) / 16777216.0;
}

// The sample's x, y within every pixel: jittered from the centre, or the centre.
fn sample_position() -> vec2<f32> {
    if frame.resolution_frame_sample.w == 0u {
        return vec2<f32>(0.5);
    }
    let x = vec2<u32>(0x80000000u) + frame.sample * R3.xy;
    return vec2<f32>(fixed_to_unit(x.x), fixed_to_unit(x.y));
}

// The pixel's sample offset: the sample's position and the pixel's own march offset (0.5
// unjittered).
fn sample_offset(pixel: vec2<u32>) -> vec3<f32> {
    if frame.resolution_frame_sample.w == 0u {
        return vec3<f32>(0.5);
    }
    let z = hash(pixel.x ^ hash(pixel.y ^ hash(frame.resolution_frame_sample.z))) + frame.sample * R3.z;
    return vec3<f32>(sample_position(), fixed_to_unit(z));
}

// A camera ray: its origin, unit direction and length to the far plane.
struct CameraRay {
    origin: vec3<f32>,
    dir: vec3<f32>,
    t_far: f32,
}

// The ray through point `offset` (in [0, 1)², 0.5 the centre) of pixel `pixel` of a
// `size` image: its NDC point unprojected at depth 0 and 1.
fn camera_ray(pixel: vec2<u32>, size: vec2<u32>, offset: vec2<f32>) -> CameraRay {
    let ndc = vec2<f32>(2.0 * (f32(pixel.x) + offset.x) / f32(size.x) - 1.0, 1.0 - 2.0 * (f32(pixel.y) + offset.y) / f32(size.y));
    let near = frame.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin = near.xyz / near.w;
    let ray = far.xyz / far.w - origin;
    let t_far = length(ray);
    return CameraRay(origin, ray / t_far, t_far);
}
