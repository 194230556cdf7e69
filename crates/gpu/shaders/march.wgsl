// The volume pass (docs/shading.md §integration, the paper's equations 5–6): one compute
// invocation per pixel marches the camera ray through every container at once, front to back.
//
// The shader is specialised per scene: nimbus_gpu::march::scene_block emits, ahead of this file,
// every container's ContainerParams and every light's LightParams as WGSL constants plus the
// glue that calls the functions below once per container (`scene_spans`, `scene_gather`) with a
// constant record. Every branch on a shading choice (input, dropoff, interpolation, light type,
// shadowed or not) then folds away when the driver compiles the pipeline: software adapters such
// as lavapipe execute both sides of every `if`, so code that is not folded away costs on every step.
//
// Inputs: FrameParams; the brick occupancy of each container (exact empty-space skipping, the
// reference's own table); the grid atlas (density, temperature, fuel, pressure of every container
// in one rgba16float 3D texture, containers stacked along z); the velocity/falloff
// atlas laid out the same way; the ramp atlas (three 1024-texel rows per container: colour,
// incandescence, opacity); the light cache (the optical depth towards each shadowed light at each
// vertex of each receiver, light_cache.wgsl). Output: linear RGBA, accumulated over samples.

@group(0) @binding(BINDING_UNIFORM) var<uniform> frame: FrameParams;
@group(0) @binding(BINDING_LIGHT_CACHE) var light_cache: texture_3d<f32>;
@group(0) @binding(BINDING_ACCUMULATION) var<storage, read_write> accumulation: array<vec4<f32>>;

// What the containers add at one step.
struct Gather {
    sigma: vec3<f32>,
    source: vec3<f32>,
    // whether any container covering the point may hold extinction here
    occupied: bool,
    // where the ray can next meet extinction, when nothing here may hold any
    next: f32,
}

// Where a camera ray meets its nearest surface (shaders/surface.wgsl; t = FAR: none), the mesh
// , the unit shading normal there and what tints its material (vertex colour × colour map).
struct SurfaceHit {
    t: f32,
    mesh: u32,
    normal: vec3<f32>,
    tint: vec3<f32>,
}

// The light l sends towards world point q, unshadowed (mirrors Light::incident).
fn radiance(light: LightParams, q: vec3<f32>) -> vec3<f32> {
    switch light.kind {
        case LIGHT_AMBIENT, LIGHT_DIRECTIONAL: {
            return light.color;
        }
        default: {
            let offset = light.position - q;
            let d = length(offset);
            let to_light = select(-light.direction, offset / d, d > 0.0);
            var r = light.color * decay_factor(d, light.decay);
            if light.kind == LIGHT_SPOT {
                r *= spot_factor(dot(-to_light, light.direction), light.cone_angle, light.penumbra_angle, light.dropoff);
            }
            return r;
        }
    }
}

// The transmittance towards a shadowed light at texture position u: the optical depth of the
// light cache's vertex-centred layer (z origin `origin_z`, `cells` cells per axis; vertex i of n
// at u = i / n) interpolated trilinearly, then exp(−τ) (light_cache.wgsl says why τ and not the
// transmittance).
fn cached_transmittance(cells: vec3<f32>, origin_z: f32, u: vec3<f32>) -> vec3<f32> {
    let size = vec3<f32>(textureDimensions(light_cache));
    let x = clamp(u * cells, vec3<f32>(0.0), cells) + vec3<f32>(0.5, 0.5, 0.5 + origin_z);
    return exp(-textureSampleLevel(light_cache, linear_clamp, x / size, 0.0).xyz);
}

// shadow_diffusion d > 0 ([choice], Maya renders none): the cached transmittance averaged with
// six lookups d/16 of the container away along its axes (weights ¼ and ⅛ each).
fn diffused_transmittance(cells: vec3<f32>, origin_z: f32, u: vec3<f32>, d: f32) -> vec3<f32> {
    var sum = 2.0 * cached_transmittance(cells, origin_z, u);
    for (var a = 0u; a < 3u; a++) {
        var o = vec3<f32>(0.0);
        o[a] = d / 16.0;
        sum += cached_transmittance(cells, origin_z, u + o) + cached_transmittance(cells, origin_z, u - o);
    }
    return sum / 8.0;
}

// The same for a dense container (one whose extinction per step is large, so the optical depth
// jumps within a voxel and interpolating it misses the lit face): its own first `near` shadow
// samples from q exactly, the rest from the cache where that march stopped. (The samples sit at
// the midpoint of their steps: jittering them per camera sample, as the reference jitters each of
// its shadow rays, raised the cloud's 1-spp noise by a quarter.)
fn near_transmittance(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, cells: vec3<f32>, origin_z: f32, near: u32, q: vec3<f32>, u: vec3<f32>, l: ToLight) -> vec3<f32> {
    let m = shadow_march(p, slot, k, tx, q, l, near);
    var rest = u;
    if m.w < FAR {
        rest = (p.texture_from_world * vec4<f32>(q + m.w * l.dir, 1.0)).xyz;
    }
    return exp(-m.xyz) * cached_transmittance(cells, origin_z, rest);
}

// Whether container p may hold extinction at ray parameter t (texture position u); where it
// cannot, notes where it next may. Checked before `gather`, so a container's lighting (and its
// near shadow samples) is evaluated only where it can matter.
fn reaches(p: ContainerParams, slot: Slot, s: Span, t: f32, u: vec3<f32>, g: ptr<function, Gather>) -> bool {
    if !(s.t0 <= t && t < s.t1) {
        if t < s.t0 {
            (*g).next = min((*g).next, s.t0);
        }
        return false;
    }
    if !may_hold(p, slot, u) {
        (*g).next = min((*g).next, brick_exit(p, s, u));
        return false;
    }
    (*g).occupied = true;
    return true;
}

// One container's part of the step at texture position u: its extinction and source (lit by
// `light`, the container's lighting there).
fn gather(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, s: Span, u: vec3<f32>, light: vec3<f32>, g: ptr<function, Gather>) {
    let smp = sample_container(p, slot, k, tx, u);
    let sigma_world = smp.sigma * s.k;
    (*g).sigma += sigma_world;
    (*g).source += sigma_world * (smp.color * light + smp.emission);
}

// Sample `sample` of a pixel's (x, y, march offset), in [0, 1)³: the additive recurrence
// fract(r + s·α) with Roberts's α = (φ⁻¹, φ⁻², φ⁻³), φ the root of x⁴ = x + 1 (1.2207…), and r
// a random rotation per pixel and key. A pixel's n samples spread over the cube far more evenly
// than n independent ones (and one sample is uniform), which lowers the noise at equal spp
// (docs/performance.md §noise). 32-bit fixed point, so the sum wraps exactly.
fn jitter(pixel: vec2<u32>, key: u32, sample: u32) -> vec3<f32> {
    let h = hash(pixel.x ^ hash(pixel.y ^ hash(key)));
    let r = vec3<u32>(h, hash(h ^ 0x68e31da4u), hash(h ^ 0xb5297a4du));
    let x = r + sample * vec3<u32>(3518319155u, 2882110345u, 2360945575u);
    return vec3<f32>(x >> vec3<u32>(8u)) / 16777216.0;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    let size = frame.resolution_frame_sample.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    // the pixel's ray: unproject its centre (or a jittered point) at depth 0 and 1
    var offset = vec3<f32>(0.5);
    if frame.resolution_frame_sample.w != 0u {
        offset = jitter(id.xy, frame.resolution_frame_sample.z, frame.sample);
    }
    let ndc = vec2<f32>(2.0 * (f32(id.x) + offset.x) / f32(size.x) - 1.0, 1.0 - 2.0 * (f32(id.y) + offset.y) / f32(size.y));
    let near = frame.world_from_clip * vec4<f32>(ndc, 0.0, 1.0);
    let far = frame.world_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let origin = near.xyz / near.w;
    let ray = far.xyz / far.w - origin;
    let t_far = length(ray);
    let dir = ray / t_far;

    // the nearest surface ends the march (mirrors Integrator::trace)
    var hit = SurfaceHit(FAR, 0u, vec3<f32>(0.0), vec3<f32>(1.0));
    if SURFACES {
        hit = trace_surfaces(origin, dir, t_far);
    }
    let surface = SURFACES && hit.t < t_far;
    var spans = scene_spans(origin, dir, min(t_far, hit.t));
    let extent = scene_extent(&spans);
    let t_end = extent.y;
    let delta = extent.z;
    var c_acc = vec3<f32>(0.0);
    var t_acc = vec3<f32>(1.0);
    let t_start = extent.x;
    var t = t_start + offset.z * delta;
    for (var steps = 0u; steps < 1000000u; steps++) {
        // the step that would cross the surface is cut to the stretch in front of it
        var t_step = t;
        var delta_step = delta;
        var cut = false;
        if surface {
            let a = max(t - offset.z * delta, t_start);
            if t + (1.0 - offset.z) * delta > hit.t && a < hit.t {
                t_step = 0.5 * (a + hit.t);
                delta_step = hit.t - a;
                cut = true;
            }
        }
        if !(t < t_end) && !cut {
            break;
        }
        var g = Gather(vec3<f32>(0.0), vec3<f32>(0.0), false, FAR);
        scene_gather(&spans, t_step, origin + t_step * dir, &g);
        if !g.occupied {
            // nothing here can hold extinction: go to the next step where something may
            if g.next >= FAR {
                break;
            }
            t += max(1.0, ceil((g.next - t) / delta)) * delta;
            continue;
        }
        if any(g.sigma > vec3<f32>(0.0)) {
            let step = integration_step(t_acc, g.sigma, delta_step);
            let source = select(vec3<f32>(0.0), g.source / g.sigma, g.sigma > vec3<f32>(0.0));
            c_acc += step.weight * source;
            t_acc = step.behind;
            if max(max(t_acc.x, t_acc.y), t_acc.z) < T_MIN {
                break;
            }
        }
        if delta_step < delta {
            break;
        }
        t += delta;
    }
    if surface {
        // opaque: the surface's radiance behind the fluid, nothing past it (I = C + T·I_s)
        c_acc += t_acc * surface_radiance(hit, origin + hit.t * dir, -dir);
        t_acc = vec3<f32>(0.0);
    }
    let rgb = c_acc + t_acc * frame.background;
    let value = vec4<f32>(rgb, 1.0 - (t_acc.x + t_acc.y + t_acc.z) / 3.0);
    let index = id.y * size.x + id.x;
    if frame.sample != 0u {
        accumulation[index] += value;
    } else {
        accumulation[index] = value;
    }
}
