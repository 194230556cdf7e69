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

// What passes a shadow of transmittance t from light l, tinted by its shadowColor (mirrors
// Light::shadowed).
fn shadowed(l: LightParams, t: vec3<f32>) -> vec3<f32> {
    return t + (vec3<f32>(1.0) - t) * l.shadow_color;
}

// The transmittance towards a shadowed light at texture position u, the meshes' shadow in it:
// the optical depth of the light cache's vertex-centred layer (z origin `origin_z`, `cells` cells per axis; vertex i of n
// at u = i / n) interpolated trilinearly, then exp(−τ) (light_cache.wgsl says why τ and not the
// transmittance).
fn cached_transmittance(cells: vec3<f32>, origin_z: f32, u: vec3<f32>) -> vec3<f32> {
    let size = vec3<f32>(textureDimensions(light_cache));
    let x = clamp(u * cells, vec3<f32>(0.0), cells) + vec3<f32>(0.5, 0.5, 0.5 + origin_z);
    let cached = textureSampleLevel(light_cache, linear_clamp, x / size, 0.0);
    // the fluids' optical depth, and how much a mesh blocks (light_cache.wgsl)
    return exp(-cached.xyz) * (1.0 - cached.w);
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

// One container's part of the step: its sample's extinction and source (lit by `light`, the
// container's lighting there). The glue calls it only where the sample holds extinction, so the
// lighting (near shadow samples and all) is evaluated only where it is seen.
fn gather(smp: Sample, s: Span, light: vec3<f32>, g: ptr<function, Gather>) {
    let sigma_world = smp.sigma * s.k;
    (*g).sigma += sigma_world;
    (*g).source += sigma_world * (smp.color * light + smp.emission);
}

// What the fluids in front of the nearest surface (or the far plane) make of a ray: their
// colour C and transmittance T, and the surface that stopped it.
struct Marched {
    c: vec3<f32>,
    t: vec3<f32>,
    hit: SurfaceHit,
    surface: bool,
}

// Marches `ray` front to back, the march offset `offset_z` in [0, 1) of a step (mirrors
// Integrator::trace): `hit`, its nearest surface (trace_surfaces), ends it.
fn march_ray(ray: CameraRay, offset_z: f32, hit: SurfaceHit) -> Marched {
    let origin = ray.origin;
    let dir = ray.dir;
    let t_far = ray.t_far;
    let surface = SURFACES && hit.t < t_far;
    var spans = scene_spans(origin, dir, min(t_far, hit.t));
    let extent = scene_extent(&spans);
    let t_end = extent.y;
    let delta = extent.z;
    var c_acc = vec3<f32>(0.0);
    var t_acc = vec3<f32>(1.0);
    let t_start = extent.x;
    var t = t_start + offset_z * delta;
    for (var steps = 0u; steps < 1000000u; steps++) {
        // the step that would cross the surface is cut to the stretch in front of it
        var t_step = t;
        var delta_step = delta;
        var cut = false;
        if surface {
            let a = max(t - offset_z * delta, t_start);
            if t + (1.0 - offset_z) * delta > hit.t && a < hit.t {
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
    return Marched(c_acc, t_acc, hit, surface);
}

// A marched ray's pixel value: the fluid over the surface (opaque: I = C + T·I_s, nothing past
// it) or over the background, alpha 1 − mean T.
fn composite(m: Marched, ray: CameraRay) -> vec4<f32> {
    var c = m.c;
    var t = m.t;
    if m.surface {
        c += t * surface_radiance(m.hit, ray.origin + m.hit.t * ray.dir, -ray.dir);
        t = vec3<f32>(0.0);
    }
    return vec4<f32>(c + t * frame.background, 1.0 - (t.x + t.y + t.z) / 3.0);
}

fn accumulate(index: u32, value: vec4<f32>) {
    if frame.sample != 0u {
        accumulation[index] += value;
    } else {
        accumulation[index] = value;
    }
}

// The march: one sample of every pixel, composited.
@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    let size = frame.resolution_frame_sample.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let offset = sample_offset(id.xy);
    let ray = camera_ray(id.xy, size, offset.xy);
    let hit = trace_scene(visible_surface(id.xy, ray), ray.origin, ray.dir, ray.t_far);
    accumulate(id.y * size.x + id.x, composite(march_ray(ray, offset.z, hit), ray));
}

// --- The split march: the fluid at a fraction of the output size, surfaces at full size
// (docs/shading.md §surfaces, reduced resolution). The accumulation holds, per reduced pixel,
// (ΣC, the depth of its centre's surface) and (ΣT, 0); from frame.output.z, per output pixel,
// the full-size sums; from frame.output.w, per output pixel, (1 where it is marched at full
// size, 0 where the reduced fluid is composited over its surface).

// Whether two depths see the same surface: both none, or within 5 % of each other **[choice]**.
fn same_depth(a: f32, b: f32) -> bool {
    if a >= FAR || b >= FAR {
        return a >= FAR && b >= FAR;
    }
    return abs(a - b) <= 0.05 * max(a, b);
}

// The reduced pass: the fluid in front of each ray's surface, C and T apart.
@compute @workgroup_size(8, 8)
fn split_reduced(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    let size = frame.resolution_frame_sample.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let offset = sample_offset(id.xy);
    let ray = camera_ray(id.xy, size, offset.xy);
    let m = march_ray(ray, offset.z, trace_surfaces(ray.origin, ray.dir, ray.t_far));
    let index = 2u * (id.y * size.x + id.x);
    accumulate(index, vec4<f32>(m.c, 0.0));
    accumulate(index + 1u, vec4<f32>(m.t, 0.0));
}

// After the first reduced sample: the depth of the surface each reduced pixel's centre sees
// (FAR: none), beside its ΣC. Its own entry point: a second trace inlined into the march costs
// lavapipe far more than the trace itself.
@compute @workgroup_size(8, 8)
fn split_depth(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = frame.resolution_frame_sample.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let ray = camera_ray(id.xy, size, vec2<f32>(0.5));
    accumulation[2u * (id.y * size.x + id.x)].w = trace_surfaces(ray.origin, ray.dir, ray.t_far).t;
}

// The full-size pass: at the first sample, each output pixel is marked for a full-size march
// unless every reduced pixel of the 4 × 4 block around it sees the surface its own ray sees
// (so the reduced fluid it is composited from, bilinearly from the middle 2 × 2, was marched
// to the same surface, and so were its neighbours, whose samples may reach into it). Marked
// pixels march their own ray; the others trace their surface and shade it.
@compute @workgroup_size(8, 8)
fn split_full(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = frame.output.xy;
    if id.x >= size.x || id.y >= size.y {
        return;
    }
    let reduced = frame.resolution_frame_sample.xy;
    let pixel = id.y * size.x + id.x;
    let mask = frame.output.w + pixel;
    let offset = sample_offset(id.xy);
    let ray = camera_ray(id.xy, size, offset.xy);
    let hit = trace_scene(visible_surface(id.xy, ray), ray.origin, ray.dir, ray.t_far);
    if frame.sample == 0u {
        // the first sample's surface stands for the pixel's (one trace fewer than its centre's)
        let ax = resample_axis(size.x, reduced.x, id.x);
        let ay = resample_axis(size.y, reduced.y, id.y);
        var same = true;
        for (var j = -1; j <= 2; j++) {
            for (var i = -1; i <= 2; i++) {
                let x = u32(clamp(i32(ax.x) + i, 0, i32(reduced.x) - 1));
                let y = u32(clamp(i32(ay.x) + j, 0, i32(reduced.y) - 1));
                same = same && same_depth(hit.t, accumulation[2u * (y * reduced.x + x)].w);
            }
        }
        accumulation[mask] = vec4<f32>(select(1.0, 0.0, same), hit.t, 0.0, 0.0);
    }
    // unmarked: no fluid here, only the surface (or background) and its coverage, alpha 1 or 0
    let marched = accumulation[mask].x != 0.0;
    let surface = hit.t < ray.t_far;
    var value = vec4<f32>(frame.background, 0.0);
    if marched || surface {
        // the scene's values only where they are read: copying them costs lavapipe per pixel
        load_values();
        var m = Marched(vec3<f32>(0.0), vec3<f32>(1.0), hit, surface);
        if marched {
            m = march_ray(ray, offset.z, hit);
        }
        value = composite(m, ray);
    }
    accumulate(frame.output.z + pixel, value);
}
