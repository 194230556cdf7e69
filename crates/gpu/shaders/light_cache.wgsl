// The exact light cache (nimbus_gpu::light_cache): one invocation per cache vertex of one layer
// (a receiving container and one light) marches the shadow ray from the vertex towards the light
// through every container that shadows the receiver from it, as the reference's
// Integrator::transmittance does from a sample, and stores the optical depth τ per channel.
//
// The cache is vertex-centred: a receiver of n cache cells along an axis (one a voxel, fewer for
// a big grid, more where a finer cache replaces near samples: cache_rules) has n + 1 vertices at
// texture positions i / n, so it spans the container edge to edge and a sample at the lit face reads the
// optical depth at that face, not at the first voxel centre. The volume pass interpolates τ
// trilinearly and takes exp(−τ): for a homogeneous medium τ is linear along the light and the
// interpolation is exact, where interpolating the transmittance itself would darken every sample
// near the lit face of a dense cloud.
//
// `sweep`, for a directional light (every shadow ray parallel): the vertices slice by slice from
// the light's side, each taking the optical depth of the slice `jump` upstream (K slices towards
// the light, bilinear between its vertices) plus the segment between, sampled at the receiver's
// step: O(vertices) samples instead of a whole ray per vertex. A vertex whose upstream point lies
// outside the container (the first K slices, and where the light enters through a side face)
// marches its whole ray.
//
// `chains`, for a directional light whose direction in voxels is rational with a small
// denominator (a light along an axis, a diagonal, (1, −1, −0.5)): the jump is the shortest that
// lands on a vertex, so the vertices fall into chains along the light, each vertex's upstream
// point the one before it. One invocation walks a chain from the vertex where it enters the
// receiver (its whole ray marched there), adding one segment a vertex: the sweep's midpoint rule
// over the same lattice with no interpolation, in one dispatch and with τ in registers (the
// sweep's dispatch a slice pair cost lavapipe 1.7 ms each, S1b 65 of them).
//
// Meshes that cast shadows (nimbus_gpu::surfaces::trace_source, `layer_meshes()`) block a
// vertex's light where `surface_blocked` finds one toward it — along the whole ray, or, in the
// sweep, along the segment to the upstream point (whose own value has the rest): the cache's
// fourth channel holds that, 1 blocked, 0 not, apart from the fluids' τ, so the march blends the
// mesh shadow linearly between vertices (exp(−τ)·(1 − blocked)) and it does not bleed the way an
// interpolated τ would.
//
// The scene block ahead of this file defines the constant records C<i>, S<i>, K<i> and the glue
// `layer_tau(q)` and `layer_sigma(q, dir)`: switches on the pipeline-overridable LAYER that sum
// `caster_tau` (a whole shadow ray) or `caster_sigma` (extinction at a point) over the layer's
// casters with constant records, so every shading branch folds away per pipeline.

// CacheLayer and SweepSlice come from their Rust descriptions (light_cache.rs), ahead of this file.

@group(0) @binding(BINDING_UNIFORM) var<uniform> layer: CacheLayer;
@group(0) @binding(BINDING_LIGHT_CACHE) var<storage, read_write> light_cache: array<vec2<u32>>;
@group(0) @binding(BINDING_RING) var<storage, read_write> ring: array<vec4<f32>>;
@group(0) @binding(BINDING_SWEEP_SLICE) var<uniform> slice: SweepSlice;

fn world(u: vec3<f32>) -> vec3<f32> {
    return (layer.world_from_texture * vec4<f32>(u, 1.0)).xyz;
}

// Extinction per world unit along `dir` at world point q in container p (0 outside it), scaled
// as a shadow ray scales it.
fn caster_sigma(p: ContainerParams, slot: Slot, k: Ramps, tx: TextureParams, q: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {
    let u = (p.texture_from_world * vec4<f32>(q, 1.0)).xyz;
    if any(u < vec3<f32>(0.0)) || any(u > vec3<f32>(1.0)) || !may_hold(p, slot, u) {
        return vec3<f32>(0.0);
    }
    let per_world = length(p.local_per_texture * (p.texture_from_world * vec4<f32>(dir, 0.0)).xyz);
    return opacity_at(p, slot, k, tx, u) * p.sigma_per_alpha * (p.shadow_scale * per_world);
}

// Ring slot of vertex (x, y) of slice s (vertices per slice: vb × vc).
fn ring_index(s: u32, x: u32, y: u32, vb: u32, vc: u32) -> u32 {
    return ((s % layer.ring) * vc + y) * vb + x;
}

// One vertex of one slice of the sweep.
fn sweep_vertex(index: u32, lateral_id: vec2<u32>) {
    let a = layer.axis;
    let b = (a + 1u) % 3u;
    let c = (a + 2u) % 3u;
    let n = layer.resolution;
    let vb = n[b] + 1u;
    let vc = n[c] + 1u;
    var v = vec3<u32>(0u);
    v[a] = index;
    v[b] = lateral_id.x;
    v[c] = lateral_id.y;
    let nf = vec3<f32>(n);
    let q = world(vec3<f32>(v) / nf);
    let up = vec3<f32>(v) + layer.jump;
    let lateral = vec2<f32>(up[b], up[c]);
    var tau: vec3<f32>;
    // the meshes' shadow (1: blocked) upstream, and what a mesh must block here: the whole ray,
    // or the segment to the upstream point
    var blocked = 0.0;
    var reach = FAR;
    if up[a] < 0.0 || up[a] > nf[a] || any(lateral < vec2<f32>(0.0)) || lateral.x > nf[b] || lateral.y > nf[c] {
        tau = layer_tau(q);
    } else {
        reach = layer.segment;
        let s = u32(round(up[a]));
        let f = floor(lateral);
        let w = lateral - f;
        let x0 = u32(f.x);
        let y0 = u32(f.y);
        let x1 = min(x0 + 1u, vb - 1u);
        let y1 = min(y0 + 1u, vc - 1u);
        let t00 = ring[ring_index(s, x0, y0, vb, vc)];
        let t10 = ring[ring_index(s, x1, y0, vb, vc)];
        let t01 = ring[ring_index(s, x0, y1, vb, vc)];
        let t11 = ring[ring_index(s, x1, y1, vb, vc)];
        let upstream = mix(mix(t00, t10, w.x), mix(t01, t11, w.x), w.y);
        tau = segment_tau(upstream.xyz, q, world(up / nf));
        blocked = upstream.w;
    }
    let value = finish_vertex(q, tau, blocked, reach);
    ring[ring_index(index, lateral_id.x, lateral_id.y, vb, vc)] = value;
    store_cache(vec3<u32>(v.xy, v.z + layer.origin_z), layer.row, layer.rows, value);
}

// τ at q: `upstream`'s at q_up, one jump towards the light, plus the segment between (the
// midpoint rule at the receiver's shadow step), unless it is already past the cap.
fn segment_tau(upstream: vec3<f32>, q: vec3<f32>, q_up: vec3<f32>) -> vec3<f32> {
    if min(min(upstream.x, upstream.y), upstream.z) >= TAU_CAP {
        return upstream;
    }
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < layer.samples; j++) {
        sum += layer_sigma(mix(q, q_up, (f32(j) + 0.5) / f32(layer.samples)), layer.to_light);
    }
    return upstream + sum * (layer.segment / f32(layer.samples));
}

// A vertex's texel: τ capped, and blocked where a mesh lies within `reach` towards the light
// (the rest of the way is the upstream value's).
fn finish_vertex(q: vec3<f32>, tau: vec3<f32>, blocked: f32, reach: f32) -> vec4<f32> {
    var b = blocked;
    if layer_meshes() && b < 1.0 && surface_blocked(q, ToLight(layer.to_light, reach)) {
        b = 1.0;
    }
    return vec4<f32>(min(tau, vec3<f32>(TAU_CAP)), b);
}

// One invocation per lateral vertex fills it in each of the dispatch's slices (they are
// independent), which spreads the invocation's own costs over several vertices.
@compute @workgroup_size(8, 8, 1)
fn sweep(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    let a = layer.axis;
    let n = layer.resolution;
    if id.x > n[(a + 1u) % 3u] || id.y > n[(a + 2u) % 3u] {
        return;
    }
    for (var j = 0u; j < slice.count; j++) {
        sweep_vertex(u32(i32(slice.first) + slice.step * i32(j)), id.xy);
    }
}

// The vertex where chain `t` enters the receiver: the chains start in the slabs, |jump| vertices
// thick, at the faces the light comes in through (upstream outside the receiver), one slab an
// axis; a vertex in the slabs of two axes belongs to the first (the later one skips it).
fn chain_start(t: u32) -> vec4<i32> {
    let n = vec3<i32>(layer.resolution);
    let j = vec3<i32>(layer.jump);
    let depth = min(abs(j), n + 1);
    var first = t;
    for (var a = 0; a < 3; a++) {
        let b = (a + 1) % 3;
        let c = (a + 2) % 3;
        let count = u32(depth[a] * (n[b] + 1) * (n[c] + 1));
        if first >= count {
            first -= count;
            continue;
        }
        var v = vec3<i32>(0);
        let d = i32(first) % depth[a];
        let rest = i32(first) / depth[a];
        v[a] = select(d, n[a] - d, j[a] > 0);
        v[b] = rest % (n[b] + 1);
        v[c] = rest / (n[b] + 1);
        // already a start in an earlier axis's slab
        for (var e = 0; e < a; e++) {
            if (j[e] > 0 && v[e] > n[e] - depth[e]) || (j[e] < 0 && v[e] < depth[e]) {
                return vec4<i32>(-1);
            }
        }
        return vec4<i32>(v, 0);
    }
    return vec4<i32>(-1);
}

@compute @workgroup_size(64, 1, 1)
fn chains(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    load_values();
    let start = chain_start(id.y * groups.x * 64u + id.x);
    if start.w < 0 {
        return;
    }
    let n = vec3<i32>(layer.resolution);
    let nf = vec3<f32>(n);
    let j = vec3<i32>(layer.jump);
    var v = start.xyz;
    var q = world(vec3<f32>(v) / nf);
    var value = finish_vertex(q, layer_tau(q), 0.0, FAR);
    loop {
        store_cache(vec3<u32>(v) + vec3<u32>(0u, 0u, layer.origin_z), layer.row, layer.rows, value);
        let next = v - j;
        if any(next < vec3<i32>(0)) || any(next > n) {
            break;
        }
        let q_next = world(vec3<f32>(next) / nf);
        value = finish_vertex(q_next, segment_tau(value.xyz, q_next, q), value.w, layer.segment);
        v = next;
        q = q_next;
    }
}

@compute @workgroup_size(4, 4, 4)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    if any(id > layer.resolution) {
        return;
    }
    let q = world(vec3<f32>(id) / vec3<f32>(layer.resolution));
    let tau = min(layer_tau(q), vec3<f32>(TAU_CAP));
    // a mesh between the vertex and the light
    let blocked = select(0.0, 1.0, layer_meshes() && surface_blocked(q, layer_toward(q)));
    store_cache(vec3<u32>(id.xy, id.z + layer.origin_z), layer.row, layer.rows, vec4<f32>(tau, blocked));
}
