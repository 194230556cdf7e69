// The meshes' shadows from depth-map lights (nimbus_gpu::depth_maps; docs/shading.md §shadows):
// which view of a light holds a point, and how much of the light the map lets through there,
// hard, PCF or PCSS. After the records, bindings, DEPTH_LIGHTS, POISSON and depth_light that
// depth_maps.rs emits.

const DEPTH_SPOT: u32 = 0u;
const DEPTH_POINT: u32 = 1u;
const DEPTH_DIRECTIONAL: u32 = 2u;
const FILTER_HARD: u32 = 0u;
const FILTER_PCF: u32 = 1u;
const FILTER_PCSS: u32 = 2u;
const TAPS_REGULAR: u32 = 0u;
const TAPS_POISSON: u32 = 1u;
const TAPS_ROTATED: u32 = 2u;
// a surface point moves this many texels along its normal before it is compared, and up to
// MAX_SLOPE times half the filter's width more where the light grazes it [choice]
const NORMAL_OFFSET: f32 = 0.5;
const MAX_SLOPE: f32 = 8.0;
// PCSS's blocker search and penumbra, at most this many texels wide [choice]
const SEARCH_TEXELS: f32 = 16.0;
const PENUMBRA_TEXELS: f32 = 32.0;

// A light with depth maps: its kind, first view and view count, filter, taps, dmapFilterSize.
struct DepthLight {
    kind: u32,
    first: u32,
    count: u32,
    filtering: u32,
    taps: u32,
    filter_size: u32,
}

// Where a point falls in a view: texture coordinates (in the view's share of the array), its
// depth there (0 near, 1 far), its linear depth, and a texel's world size at it.
struct InView {
    uv: vec2<f32>,
    z: f32,
    depth: f32,
    texel: f32,
    inside: bool,
}

// The map depth of texel t (clamped to the array) of view `layer`.
fn depth_at(t: vec2<i32>, layer: u32) -> f32 {
    return textureLoad(depth_maps, clamp(t, vec2<i32>(0), vec2<i32>(i32(DEPTH_SIZE) - 1)), layer, 0);
}

// Linear depth of map depth z in view v.
fn linear_depth(v: DepthView, z: f32) -> f32 {
    let near = v.map.y;
    let far = v.map.z;
    if v.bias.y > 0.5 {
        return near + z * (far - near);
    }
    return near * far / (far - z * (far - near));
}

fn in_view(v: DepthView, q: vec3<f32>) -> InView {
    let c = v.clip_from_world * vec4<f32>(q, 1.0);
    // behind the light (w ≤ 0) nothing is finite: every value below is made finite, so that a
    // lane that will not use them still fetches in bounds (lavapipe runs both sides of a branch)
    let w = select(1.0, c.w, c.w > 1e-30);
    let ndc = c.xyz / w;
    let inside = c.w > 1e-30 && all(abs(ndc.xy) <= vec2<f32>(1.0)) && ndc.z >= 0.0 && ndc.z <= 1.0;
    let uv = select(vec2<f32>(0.0), vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5) * v.map.x, inside);
    let z = select(0.0, ndc.z, inside);
    let depth = linear_depth(v, z);
    let texel = v.map.w * select(depth, 1.0, v.bias.y > 0.5);
    return InView(uv, z, depth, texel, inside);
}

// Tap t of n around the centre, in texels: a square grid of side `grid`, or the Poisson disk
// (turned by `turn` radians), scaled by `radius`.
fn tap(t: u32, taps: u32, grid: u32, radius: f32, turn: f32) -> vec2<f32> {
    if taps == TAPS_REGULAR {
        if grid <= 1u {
            return vec2<f32>(0.0);
        }
        let step = 2.0 * radius / f32(grid - 1u);
        return vec2<f32>(f32(t % grid), f32(t / grid)) * step - vec2<f32>(radius);
    }
    let p = POISSON[t];
    let c = cos(turn);
    let s = sin(turn);
    return vec2<f32>(c * p.x - s * p.y, s * p.x + c * p.y) * radius;
}

// Whether the map holds nothing nearer than z at uv, bilinear between the four texels around
// it (a comparison sampler's filtering, by hand), the view's share of the array clamped to its
// edge.
fn compared(layer: u32, uv: vec2<f32>, z: f32, share: f32) -> f32 {
    let p = uv * DEPTH_SIZE - vec2<f32>(0.5);
    let f = floor(p);
    let w = p - f;
    let last = vec2<i32>(i32(share * DEPTH_SIZE) - 1);
    let a = clamp(vec2<i32>(f), vec2<i32>(0), last);
    let b = clamp(vec2<i32>(f) + vec2<i32>(1), vec2<i32>(0), last);
    let c00 = select(0.0, 1.0, z <= depth_at(a, layer));
    let c10 = select(0.0, 1.0, z <= depth_at(vec2<i32>(b.x, a.y), layer));
    let c01 = select(0.0, 1.0, z <= depth_at(vec2<i32>(a.x, b.y), layer));
    let c11 = select(0.0, 1.0, z <= depth_at(b, layer));
    return mix(mix(c00, c10, w.x), mix(c01, c11, w.x), w.y);
}

// The fraction of taps around uv at which the map holds nothing nearer than z (each tap a
// bilinear comparison).
fn filtered(layer: u32, uv: vec2<f32>, z: f32, share: f32, taps: u32, grid: u32, radius: f32, turn: f32) -> f32 {
    let n = select(POISSON_TAPS, grid * grid, taps == TAPS_REGULAR);
    var lit = 0.0;
    for (var t = 0u; t < n; t++) {
        lit += compared(layer, uv + tap(t, taps, grid, radius, turn) / DEPTH_SIZE, z, share);
    }
    return lit / f32(n);
}

// How much of depth light dl's light view v lets through to q (normal n).
fn view_visibility(dl: DepthLight, v: u32, q: vec3<f32>, n: vec3<f32>, turn: f32) -> f32 {
    let rec = depth_views[v];
    let ortho = rec.bias.y > 0.5;
    var to = -rec.light.xyz;
    var reach = rec.map.z - rec.map.y;
    if !ortho {
        let off = rec.light.xyz - q;
        reach = length(off);
        to = off / max(reach, 1e-30);
    }
    let at = in_view(rec, q);
    // off the surface along its normal by texels, more the more it turns from the light (the
    // depth a filter's footprint spans grows as sin/cos²), and toward the light by dmapBias
    let c = clamp(abs(dot(n, to)), 0.05, 1.0);
    let slope = min(sqrt(1.0 - c * c) / (c * c), MAX_SLOPE);
    let reach_texels = f32(dl.filter_size) + 1.0;
    let offset = at.texel * (NORMAL_OFFSET + 0.5 * reach_texels * slope);
    let p = q + n * offset + to * (rec.bias.x * reach);
    let s = in_view(rec, p);
    if !s.inside {
        return 1.0;
    }
    let size = rec.light.w;
    if dl.filtering == FILTER_HARD {
        let texel = vec2<i32>(floor(s.uv * DEPTH_SIZE));
        return select(0.0, 1.0, s.z <= depth_at(texel, v));
    }
    if dl.filtering == FILTER_PCSS && size > 0.0 {
        // the blockers the light's disk (or cone) sees past, and how far they are
        let spread = select(size / max(s.depth, 1e-30), tan(0.5 * size), ortho);
        let search = clamp(spread * (s.depth - rec.map.y) / s.texel, 1.0, SEARCH_TEXELS);
        var sum = 0.0;
        var count = 0.0;
        for (var t = 0u; t < POISSON_TAPS; t++) {
            let o = tap(t, TAPS_POISSON, 0u, search, turn);
            let texel = clamp(vec2<i32>(floor(s.uv * DEPTH_SIZE + o)), vec2<i32>(0), vec2<i32>(i32(rec.map.x * DEPTH_SIZE) - 1));
            let d = depth_at(texel, v);
            if d < s.z {
                sum += linear_depth(rec, d);
                count += 1.0;
            }
        }
        if count == 0.0 {
            return 1.0;
        }
        let blocker = sum / count;
        // the penumbra's half width on the receiver, in its texels
        let half = select(size * (s.depth - blocker) / max(blocker, 1e-30), tan(0.5 * size) * (s.depth - blocker), ortho);
        let radius = clamp(half / s.texel, 0.5, PENUMBRA_TEXELS);
        let taps = select(dl.taps, TAPS_POISSON, dl.taps == TAPS_REGULAR);
        return filtered(v, s.uv, s.z, rec.map.x, taps, 5u, radius, turn);
    }
    let radius = f32(dl.filter_size);
    return filtered(v, s.uv, s.z, rec.map.x, dl.taps, 2u * dl.filter_size + 1u, max(radius, select(0.0, 0.5, dl.taps != TAPS_REGULAR)), turn);
}

// How much of depth light k's light the meshes let through to q (normal n toward the side it
// is seen from); `key` turns rotated taps (0: unturned).
fn depth_visibility(k: u32, q: vec3<f32>, n: vec3<f32>, key: u32) -> f32 {
    let dl = depth_light(k);
    var v = dl.first;
    if dl.kind == DEPTH_POINT {
        v += cube_face(q - depth_views[v].light.xyz);
    }
    var w = 1.0;
    var next = v;
    if dl.kind == DEPTH_DIRECTIONAL {
        // the cascade q's view depth falls in (the scene-wide view past the last), blended into
        // the next over the end of its range
        let cam = depth_views[v];
        let d = dot(q - cam.camera.xyz, cam.forward.xyz);
        var i = 0u;
        for (; i + 1u < dl.count; i++) {
            if d <= depth_views[v + i].camera.w {
                break;
            }
        }
        v += i;
        let rec = depth_views[v];
        if i + 1u < dl.count && d > rec.forward.w {
            w = clamp((rec.camera.w - d) / max(rec.camera.w - rec.forward.w, 1e-30), 0.0, 1.0);
            next = v + 1u;
        }
    }
    var turn = 0.0;
    if dl.taps == TAPS_ROTATED && key != 0u {
        let h = hash(key ^ point_hash(q));
        turn = f32(h >> 8u) * (6.2831855 / 16777216.0);
    }
    var lit = 0.0;
    for (var m = 0u; m < select(1u, 2u, next != v); m++) {
        let weight = select(w, 1.0 - w, m == 1u);
        lit += weight * view_visibility(dl, select(v, next, m == 1u), q, n, turn);
    }
    return lit;
}
