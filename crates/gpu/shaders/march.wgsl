// The volume pass (docs/shading.md §integration, the paper's equations 5–6): one compute
// invocation per pixel marches the camera ray through every container at once, front to back.
// Inputs: FrameParams, the containers' ContainerParams, the lights, the grid atlas (every
// container's density, temperature, fuel and pressure as one rgba16float 3D texture, containers
// stacked along z), the velocity·velocity_scale/falloff atlas laid out the same way, and the ramp atlas (three
// 1024-texel rows per container: colour, incandescence, opacity). Output: linear RGBA.
// Not yet here: shadows (Fourier opacity maps), smooth (B-spline) interpolation, meshes.

struct Slot {
    // z texel where this container's grids start in the atlases, and its size in texels
    origin_z: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

@group(0) @binding(0) var<uniform> frame: FrameParams;
@group(0) @binding(1) var<storage, read> containers: array<ContainerParams>;
@group(0) @binding(2) var<storage, read> slots: array<Slot>;
@group(0) @binding(3) var<storage, read> lights: array<LightParams>;
@group(0) @binding(4) var grids: texture_3d<f32>;
@group(0) @binding(5) var extras: texture_3d<f32>;
@group(0) @binding(6) var ramps: texture_2d<f32>;
@group(0) @binding(7) var linear_clamp: sampler;
@group(0) @binding(8) var output: texture_storage_2d<rgba32float, write>;

const MAX_CONTAINERS: u32 = 8u;
const RAMP_TEXELS: f32 = 1024.0;

fn hash(x: u32) -> u32 {
    // lowbias32, as nimbus_scene::generate::lowbias32
    var h = x;
    h ^= h >> 16u;
    h *= 0x7feb352du;
    h ^= h >> 15u;
    h *= 0x846ca68bu;
    h ^= h >> 16u;
    return h;
}

// The atlas coordinate of texture position u in container c, clamped to its own voxel centres
// (clamp-to-edge inside the atlas, so neighbouring containers never bleed in).
fn atlas_uvw(p: ContainerParams, origin_z: f32, atlas_size: vec3<f32>, u: vec3<f32>) -> vec3<f32> {
    let r = vec3<f32>(p.resolution);
    let texel = clamp(u * r, vec3<f32>(0.5), r - 0.5) + vec3<f32>(0.0, 0.0, origin_z);
    return texel / atlas_size;
}

fn ramp(p: ContainerParams, which: u32, rows: f32, x: f32) -> vec4<f32> {
    let row = p.ramp_row + which;
    let s = clamp(x, 0.0, 1.0) * (RAMP_TEXELS - 1.0) / RAMP_TEXELS + 0.5 / RAMP_TEXELS;
    return textureSampleLevel(ramps, linear_clamp, vec2<f32>(s, (f32(row) + 0.5) / rows), 0.0);
}

struct Sample {
    sigma: vec3<f32>,
    color: vec3<f32>,
    emission: vec3<f32>,
}

// mirrors nimbus_reference::volume::Volume::sample (docs/shading.md §per-sample)
fn sample_container(p: ContainerParams, origin_z: f32, atlas_size: vec3<f32>, rows: f32, u: vec3<f32>) -> Sample {
    var s: Sample;
    let uvw = atlas_uvw(p, origin_z, atlas_size, u);
    let v = textureSampleLevel(grids, linear_clamp, uvw, 0.0);
    let e = textureSampleLevel(extras, linear_clamp, uvw, 0.0);
    // e.xyz is velocity ⊙ velocity_scale, e.w the falloff grid (1 where there is none)
    let g = GridValues(v.x * p.scales.x, v.y * p.scales.y, v.z * p.scales.z, v.w * p.scales.w, length(e.xyz));
    let drop = dropoff(u, p.inputs.w, p.biases.w, e.w);
    if drop <= 0.0 {
        return s;
    }
    let x_o = input_bias(input_value(p.inputs.z, u, g), p.biases.z);
    let alpha = max(0.0, ramp(p, 2u, rows, x_o).x) * drop;
    if alpha <= 0.0 {
        return s;
    }
    s.sigma = alpha * p.sigma_per_alpha;
    let x_c = input_bias(input_value(p.inputs.x, u, g), p.biases.x);
    let x_i = input_bias(input_value(p.inputs.y, u, g), p.biases.y);
    s.color = ramp(p, 0u, rows, x_c).xyz;
    s.emission = ramp(p, 1u, rows, x_i).xyz;
    return s;
}

// The light reaching world point q in container c, unshadowed (mirrors Light::incident).
fn lighting(p: ContainerParams, q: vec3<f32>) -> vec3<f32> {
    var total = p.ambient;
    if (p.flags & FLAG_BUILTIN_LIGHT) != 0u {
        return total + p.builtin_light;
    }
    for (var l = 0u; l < arrayLength(&lights); l++) {
        let light = lights[l];
        switch light.kind {
            case 0u, 3u: { total += light.color; }
            default: {
                let offset = light.position - q;
                let d = length(offset);
                var to_light = -light.direction;
                if d > 0.0 {
                    to_light = offset / d;
                }
                var radiance = light.color * decay_factor(d, light.decay);
                if light.kind == 2u {
                    radiance *= spot_factor(dot(-to_light, light.direction), light.cone_angle, light.penumbra_angle, light.dropoff);
                }
                total += radiance;
            }
        }
    }
    return total;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = frame.resolution_frame_sample.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    // the pixel's ray: unproject its centre at depth 0 and 1 (jitter: frame > 0)
    let jitter = frame.resolution_frame_sample.w;
    var offset = vec3<f32>(0.5);
    if jitter != 0u {
        let h = hash(id.x ^ hash(id.y ^ hash(frame.resolution_frame_sample.z)));
        offset = vec3<f32>(f32(h & 1023u), f32((h >> 10u) & 1023u), f32((h >> 20u) & 1023u)) / 1024.0;
    }
    let ndc = vec2<f32>(2.0 * (f32(id.x) + offset.x) / f32(size.x) - 1.0, 1.0 - 2.0 * (f32(id.y) + offset.y) / f32(size.y));
    let near = frame.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin = near.xyz / near.w;
    let span = far.xyz / far.w - origin;
    let t_far = length(span);
    let dir = span / t_far;

    // every container's stretch of the ray, in texture space
    var t0: array<f32, MAX_CONTAINERS>;
    var t1: array<f32, MAX_CONTAINERS>;
    var o_u: array<vec3<f32>, MAX_CONTAINERS>;
    var d_u: array<vec3<f32>, MAX_CONTAINERS>;
    var k: array<f32, MAX_CONTAINERS>;
    let count = min(frame.container_count, MAX_CONTAINERS);
    var t_start = 1e30;
    var t_end = -1e30;
    var delta = 1e30;
    for (var c = 0u; c < count; c++) {
        let m = containers[c].texture_from_world;
        o_u[c] = (m * vec4<f32>(origin, 1.0)).xyz;
        d_u[c] = (m * vec4<f32>(dir, 0.0)).xyz;
        let inv = 1.0 / d_u[c];
        let a = (vec3<f32>(0.0) - o_u[c]) * inv;
        let b = (vec3<f32>(1.0) - o_u[c]) * inv;
        t0[c] = max(max(max(min(a.x, b.x), min(a.y, b.y)), min(a.z, b.z)), 0.0);
        t1[c] = min(min(min(max(a.x, b.x), max(a.y, b.y)), max(a.z, b.z)), t_far);
        k[c] = length(containers[c].local_per_texture * d_u[c]);
        if t0[c] < t1[c] {
            t_start = min(t_start, t0[c]);
            t_end = max(t_end, t1[c]);
            delta = min(delta, containers[c].step_local / max(k[c], 1e-20));
        }
    }
    let atlas_size = vec3<f32>(textureDimensions(grids));
    let rows = f32(textureDimensions(ramps).y);
    var c_acc = vec3<f32>(0.0);
    var t_acc = vec3<f32>(1.0);
    var t = t_start + offset.z * delta;
    for (var steps = 0u; t < t_end && steps < 100000u; steps++) {
        var sigma_total = vec3<f32>(0.0);
        var source_sum = vec3<f32>(0.0);
        let q = origin + t * dir;
        for (var c = 0u; c < count; c++) {
            if t0[c] <= t && t < t1[c] {
                let p = containers[c];
                let s = sample_container(p, f32(slots[c].origin_z), atlas_size, rows, o_u[c] + t * d_u[c]);
                if any(s.sigma > vec3<f32>(0.0)) {
                    let sigma_world = s.sigma * k[c];
                    sigma_total += sigma_world;
                    source_sum += sigma_world * (s.color * lighting(p, q) + s.emission);
                }
            }
        }
        if any(sigma_total > vec3<f32>(0.0)) {
            let one_minus_t = vec3<f32>(1.0) - exp(-sigma_total * delta);
            let source = select(vec3<f32>(0.0), source_sum / sigma_total, sigma_total > vec3<f32>(0.0));
            c_acc += t_acc * source * one_minus_t;
            t_acc *= vec3<f32>(1.0) - one_minus_t;
            if max(max(t_acc.x, t_acc.y), t_acc.z) < T_MIN {
                break;
            }
        }
        t += delta;
    }
    let rgb = c_acc + t_acc * frame.background;
    textureStore(output, vec2<i32>(id.xy), vec4<f32>(rgb, 1.0 - (t_acc.x + t_acc.y + t_acc.z) / 3.0));
}
