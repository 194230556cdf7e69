// The volume as every pass reads it: the grid and extras atlases, the ramp atlas and the brick
// occupancy (bindings 1–5, the same in every pass that reads the volume), and the functions that
// answer "what is here?" at a texture position of one container (mirroring
// nimbus_reference::volume). A container's records come from the scene block's accessors
// (nimbus_gpu::scene_block), whose structural fields are constants, so every branch on a shading
// choice folds away. RAMP_TEXELS, BRICK and EVERYWHERE come from the prelude.

@group(0) @binding(BINDING_BRICKS) var bricks: texture_2d<u32>;
@group(0) @binding(BINDING_GRIDS) var grids: texture_3d<f32>;
@group(0) @binding(BINDING_EXTRAS) var extras: texture_3d<f32>;
@group(0) @binding(BINDING_RAMPS) var ramps: texture_2d<f32>;
@group(0) @binding(BINDING_SAMPLER) var linear_clamp: sampler;

// Where a container's data sits in the atlases (emitted as constants).
struct Slot {
    // first z texel of its grids in the grid and extras atlases
    origin_z: f32,
    // first entry of its bricks in `bricks`, or EVERYWHERE
    brick_offset: u32,
    // bricks per axis
    bricks: vec3<u32>,
}

// A ray's stretch through one container, in its texture space.
struct Span {
    o: vec3<f32>,
    d: vec3<f32>,
    t0: f32,
    t1: f32,
    // local units per world unit along the ray
    k: f32,
}

// The slab-clipped stretch of the ray origin + t·dir (t < t_far) through container p.
fn span(p: ContainerParams, origin: vec3<f32>, dir: vec3<f32>, t_far: f32) -> Span {
    var s: Span;
    s.o = (p.texture_from_world * vec4<f32>(origin, 1.0)).xyz;
    s.d = (p.texture_from_world * vec4<f32>(dir, 0.0)).xyz;
    let inv = 1.0 / s.d;
    let a = (vec3<f32>(0.0) - s.o) * inv;
    let b = (vec3<f32>(1.0) - s.o) * inv;
    s.t0 = max(max(max(min(a.x, b.x), min(a.y, b.y)), min(a.z, b.z)), 0.0);
    s.t1 = min(min(min(max(a.x, b.x), max(a.y, b.y)), max(a.z, b.z)), t_far);
    s.k = length(p.local_per_texture * s.d);
    return s;
}

// The world step this container asks for along the ray (FAR where the ray misses it).
fn span_step(p: ContainerParams, s: Span) -> f32 {
    return select(FAR, p.step_local / max(s.k, 1e-20), s.t0 < s.t1);
}

// The atlas coordinate of texel position x (voxel centres at n + ½) in a container whose data
// starts at z texel origin_z, clamped to its own voxel centres (clamp-to-edge inside the atlas:
// neighbouring containers never bleed in).
fn atlas_at(p: ContainerParams, origin_z: f32, size: vec3<f32>, x: vec3<f32>) -> vec3<f32> {
    let r = vec3<f32>(p.resolution);
    return (clamp(x, vec3<f32>(0.5), r - 0.5) + vec3<f32>(0.0, 0.0, origin_z)) / size;
}

// An atlas reconstructed at texture position u: trilinear (one filtered fetch) or the tricubic
// B-spline of grid::ScalarGrid::sample as eight filtered fetches (Sigg and Hadwiger's trick).
fn reconstruct(atlas: texture_3d<f32>, p: ContainerParams, origin_z: f32, u: vec3<f32>) -> vec4<f32> {
    let size = vec3<f32>(textureDimensions(atlas));
    let x = u * vec3<f32>(p.resolution);
    if (p.flags & FLAG_SMOOTH) == 0u {
        return textureSampleLevel(atlas, linear_clamp, atlas_at(p, origin_z, size, x), 0.0);
    }
    let c = x - 0.5;
    let i = floor(c);
    let f = c - i;
    let f2 = f * f;
    let f3 = f2 * f;
    let s = 1.0 - f;
    // bspline_weights(f) per axis
    let w0 = s * s * s / 6.0;
    let w1 = (3.0 * f3 - 6.0 * f2 + 4.0) / 6.0;
    let w2 = (-3.0 * f3 + 3.0 * f2 + 3.0 * f + 1.0) / 6.0;
    let w3 = f3 / 6.0;
    let g0 = w0 + w1;
    let g1 = w2 + w3;
    // texel positions of the two filtered fetches per axis (centres at n + ½)
    let h0 = i - 0.5 + w1 / g0;
    let h1 = i + 1.5 + w3 / g1;
    var acc = vec4<f32>(0.0);
    for (var n = 0u; n < 8u; n++) {
        let pick = vec3<bool>((n & 1u) != 0u, (n & 2u) != 0u, (n & 4u) != 0u);
        let h = select(h0, h1, pick);
        let g = select(g0, g1, pick);
        acc += g.x * g.y * g.z * textureSampleLevel(atlas, linear_clamp, atlas_at(p, origin_z, size, h), 0.0);
    }
    return acc;
}

// RampForm (a ramp the shader evaluates without a fetch: RAMP_SEGMENT v0 below p0, v1 above p1,
// linear between, Ramp::segment; RAMP_CONSTANT v0 whatever the input; RAMP_ZERO black) is
// generated with the records (scene_block::records).

fn ramp(p: ContainerParams, which: u32, x: f32) -> vec4<f32> {
    let rows = f32(textureDimensions(ramps).y);
    let row = p.ramp_row + which;
    let s = clamp(x, 0.0, 1.0) * (RAMP_TEXELS - 1.0) / RAMP_TEXELS + 0.5 / RAMP_TEXELS;
    return textureSampleLevel(ramps, linear_clamp, vec2<f32>(s, (f32(row) + 0.5) / rows), 0.0);
}

fn uses_extras(p: ContainerParams) -> bool {
    return p.inputs.x == INPUT_SPEED || p.inputs.y == INPUT_SPEED || p.inputs.z == INPUT_SPEED
        || p.inputs.w == DROPOFF_USE_FALLOFF_GRID;
}

// The grids at one point: the scaled values and the falloff grid (1 where there is none).
struct Here {
    g: GridValues,
    falloff: f32,
    // the built-in texture's value (1 where the container has none)
    tex: f32,
}

// The grids and the texture at u; the texture only where one of the channels `gains` is on for
// reads a non-zero input (tx.gains for a whole sample, the opacity's alone for a shadow sample).
fn here(p: ContainerParams, slot: Slot, tx: TextureParams, u: vec3<f32>, gains: vec3<f32>) -> Here {
    let v = reconstruct(grids, p, slot.origin_z, u);
    // e.xyz is the velocity (scaled by the record's velocity_scale here, so an edit of the scale
    // re-uploads nothing), e.w the falloff grid
    var e = vec4<f32>(0.0, 0.0, 0.0, 1.0);
    let textured = any(tx.gains != vec3<f32>(0.0));
    if uses_extras(p) || (textured && tx.grid_coordinates != 0u) {
        e = reconstruct(extras, p, slot.origin_z, u);
    }
    let velocity = e.xyz * p.velocity_scale;
    let g = GridValues(v.x * p.scales.x, v.y * p.scales.y, v.z * p.scales.z, v.w * p.scales.w, length(velocity));
    var tex = 1.0;
    if textured && touches_texture(p, gains, u, g) {
        tex = texture_value(tx, texture_point(tx, (u - 0.5) * p.local_per_texture, velocity));
    }
    return Here(g, e.w, tex);
}

// Whether the texture can change anything at u: it scales the inputs it is on (those of `gains`),
// so where each of them is 0 its value does not matter (mirrors Volume::texture_at). Skipped where
// a whole SIMD group of invocations agrees: S1b + 4 octaves of Perlin on opacity 633 → 543 ms.
fn touches_texture(p: ContainerParams, gains: vec3<f32>, u: vec3<f32>, g: GridValues) -> bool {
    return (gains.x != 0.0 && input_value(p.inputs.x, u, g) != 0.0)
        || (gains.y != 0.0 && input_value(p.inputs.y, u, g) != 0.0)
        || (gains.z != 0.0 && input_value(p.inputs.z, u, g) != 0.0);
}

// Ramp `which` (0 colour, 1 incandescence, 2 opacity) at its biased input x: from its form
// where it has one (RampForm), else from its row of the ramp atlas (what lib/sample.inc.wgsl
// reads ramps with).
fn ramp_value(p: ContainerParams, f: RampForm, which: u32, x: f32) -> vec4<f32> {
    if f.analytic != RAMP_ATLAS {
        return ramp_form(f, x);
    }
    return ramp(p, which, x);
}

// The raw colour, incandescence and opacity inputs at u.
fn inputs_at(p: ContainerParams, u: vec3<f32>, g: GridValues) -> vec3<f32> {
    return vec3<f32>(input_value(p.inputs.x, u, g), input_value(p.inputs.y, u, g), input_value(p.inputs.z, u, g));
}

// The opacity alone at u (what shadow rays and opacity maps read): the texture only where it
// scales a non-zero opacity input.
fn opacity_at(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, u: vec3<f32>) -> f32 {
    let h = here(p, slot, tx, u, vec3<f32>(0.0, 0.0, tx.gains.z));
    let drop = dropoff(u, p.inputs.w, p.biases.w, h.falloff);
    return alpha(p, k.opacity, tx.gains.z, h.tex, drop, input_value(p.inputs.z, u, h.g));
}

// mirrors nimbus_reference::volume::Volume::sample (docs/shading.md §per-sample)
fn sample_container(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, u: vec3<f32>) -> Sample {
    let h = here(p, slot, tx, u, tx.gains);
    let drop = dropoff(u, p.inputs.w, p.biases.w, h.falloff);
    return compose(p, k, tx.gains, h.tex, drop, inputs_at(p, u, h.g));
}

// The ray parameter where the ray of span s leaves the brick holding texture position u.
fn brick_exit(p: ContainerParams, s: Span, u: vec3<f32>) -> f32 {
    let r = p.resolution;
    let v = min(vec3<u32>(u * vec3<f32>(r)), r - 1u) / BRICK;
    let lo = vec3<f32>(v * BRICK) / vec3<f32>(r);
    let hi = vec3<f32>(min((v + 1u) * BRICK, r)) / vec3<f32>(r);
    let bound = select(lo, hi, s.d > vec3<f32>(0.0));
    let t = select(vec3<f32>(FAR), (bound - s.o) / s.d, s.d != vec3<f32>(0.0));
    return min(min(t.x, t.y), t.z);
}

fn may_hold(p: ContainerParams, slot: Slot, u: vec3<f32>) -> bool {
    if slot.brick_offset == EVERYWHERE {
        return true;
    }
    let r = p.resolution;
    let v = min(vec3<u32>(u * vec3<f32>(r)), r - 1u) / BRICK;
    let b = slot.bricks;
    return linear_texel(bricks, slot.brick_offset + v.x + b.x * (v.y + b.y * v.z)).x != 0u;
}


// Where a shadow ray goes: the unit direction towards the light and the distance to it.
struct ToLight {
    dir: vec3<f32>,
    distance: f32,
}

// mirrors Light::incident's to_light and distance
fn toward(l: LightParams, q: vec3<f32>) -> ToLight {
    if l.kind == LIGHT_DIRECTIONAL {
        return ToLight(-l.direction, FAR);
    }
    let offset = l.position - q;
    let d = length(offset);
    return ToLight(select(-l.direction, offset / d, d > 0.0), d);
}

// The optical depth per channel from world point q towards the light through container p (xyz),
// its extinction scaled by the caster's shadow_scale, and the ray parameter where the march
// stopped (w: where the rest of its lattice begins, or where the ray leaves the container): the midpoint rule at the container's step,
// on the same lattice as Integrator::transmittance without jitter, skipping empty bricks. Stops
// once every channel is past TAU_CAP (the cache clamps there) or after `max_steps` samples.
fn shadow_march(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, q: vec3<f32>, l: ToLight, max_steps: u32) -> vec4<f32> {
    let s = span(p, q, l.dir, l.distance);
    var tau = vec3<f32>(0.0);
    if !(s.t0 < s.t1) {
        return vec4<f32>(tau, FAR);
    }
    let delta = p.shadow_step_local / max(s.k, 1e-20);
    let scale = p.shadow_scale * s.k * delta * p.sigma_per_alpha;
    var t = s.t0 + 0.5 * delta;
    var samples = 0u;
    for (var steps = 0u; t < s.t1 && samples < max_steps && steps < 1000000u; steps++) {
        let u = s.o + t * s.d;
        if !may_hold(p, slot, u) {
            t += max(1.0, ceil((brick_exit(p, s, u) - t) / delta)) * delta;
            continue;
        }
        tau += opacity_at(p, slot, k, tx, u) * scale;
        samples++;
        if min(min(tau.x, tau.y), tau.z) > TAU_CAP {
            break;
        }
        t += delta;
    }
    // past the container: its own part is done, and the rest begins where the ray leaves it
    if t >= s.t1 {
        return vec4<f32>(tau, s.t1);
    }
    return vec4<f32>(tau, t - 0.5 * delta);
}

// The optical depth from q towards the light through container p, all the way.
fn caster_tau(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, q: vec3<f32>, l: ToLight) -> vec3<f32> {
    return shadow_march(p, slot, k, tx, q, l, 1000000u).xyz;
}
