// Surfaces as the passes see them (docs/shading.md §surfaces), the twin of nimbus_scene::mesh:
// the nearest triangle along a ray through the hierarchy nimbus_gpu::surfaces builds, its normal
// and tint. After the records, bindings and SurfaceHit surfaces.rs emits; the shading is
// surface_shading.wgsl's.

// Where the ray o + t·d (inverse direction inv) enters the box, or FAR where it misses it
// before t_max.
fn box_entry(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> f32 {
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    let near = max(max(min(a.x, b.x), min(a.y, b.y)), min(a.z, b.z));
    let far = min(min(max(a.x, b.x), max(a.y, b.y)), max(a.z, b.z));
    return select(FAR, max(near, 0.0), near <= far && far > 0.0 && near < t_max);
}

// A triangle a ray meets: at t (t_max of the walk where it meets none), barycentrics b, its index.
struct TriangleHit {
    t: f32,
    b: vec2<f32>,
    tri: u32,
}

// The walk's stack of (node, its entry distance) pairs: one an invocation, which every walk
// shares (walks never nest). A function's own array is zeroed at the entry point's start for each
// place the walk is inlined, whether it runs or not (lavapipe, Box.glb, 16 frames at 800×600:
// 2.68–3.03 s with a stack per walk, 2.16–2.64 s with this one).
var<private> walk_stack: array<vec2<f32>, WALK_STACK>;

// The nearest triangle along o + t·d for t in (0, t_max): the hierarchy walked near child first,
// a child skipped once the nearest hit so far is in front of it. A `shadow` ray sees only the
// triangles of meshes that cast shadows, and ends at the first.
fn walk_surfaces(o: vec3<f32>, d: vec3<f32>, t_max: f32, shadow: bool) -> TriangleHit {
    var best = t_max;
    var best_b = vec2<f32>(0.0);
    var best_tri = 0u;
    let inv = 1.0 / select(d, vec3<f32>(1e-30), d == vec3<f32>(0.0));
    // the root first
    var top = 0u;
    let root = surface_node(0u);
    let root_entry = box_entry(root.lo, root.hi, o, inv, best);
    if root_entry < FAR {
        walk_stack[0] = vec2<f32>(0.0, root_entry);
        top = 1u;
    }
    for (var guard = 0u; top > 0u && guard < 1000000u; guard++) {
        top -= 1u;
        let entry = walk_stack[top];
        if entry.y >= best {
            continue;
        }
        let index = u32(entry.x);
        let node = surface_node(index);
        if node.count == 0u {
            // both children (the left follows its parent), the nearer popped first
            let left = surface_node(index + 1u);
            let right = surface_node(node.first);
            let tl = box_entry(left.lo, left.hi, o, inv, best);
            let tr = box_entry(right.lo, right.hi, o, inv, best);
            let near_first = tl <= tr;
            let far_pair = select(vec2<f32>(f32(index + 1u), tl), vec2<f32>(f32(node.first), tr), near_first);
            let near_pair = select(vec2<f32>(f32(node.first), tr), vec2<f32>(f32(index + 1u), tl), near_first);
            if far_pair.y < FAR && top < WALK_STACK {
                walk_stack[top] = far_pair;
                top += 1u;
            }
            if near_pair.y < FAR && top < WALK_STACK {
                walk_stack[top] = near_pair;
                top += 1u;
            }
            continue;
        }
        for (var i = node.first; i < node.first + node.count; i++) {
            let tri = surface_triangle(i);
            if !ALL_CAST && shadow && tri.casts == 0u {
                continue;
            }
            let h = intersect_triangle(tri.a, tri.b, tri.c, o, d, best);
            if shadow && h.x < best {
                // a shadow ray asks only whether something is in the way
                return TriangleHit(h.x, h.yz, i);
            }
            if h.x < best {
                best = h.x;
                best_b = h.yz;
                best_tri = i;
            }
        }
    }
    return TriangleHit(best, best_b, best_tri);
}

// The nearest surface along o + t·d for t in (0, t_max) (walk_surfaces), its normal and tint.
fn trace_surfaces(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {
    let w = walk_surfaces(o, d, t_max, false);
    if w.t < t_max {
        return surface_hit(w.tri, w.t, w.b);
    }
    return SurfaceHit(FAR, 0u, vec3<f32>(0.0), vec3<f32>(1.0), 0u);
}

// What a ray learns of triangle i, met at t with barycentrics b: its mesh, the interpolated
// shading normal (the face's where the mesh has none) and the tint.
fn surface_hit(i: u32, t: f32, b: vec2<f32>) -> SurfaceHit {
    let tri = surface_triangle(i);
    let n = tri.na * (1.0 - b.x - b.y) + tri.nb * b.x + tri.nc * b.y;
    let face = cross(tri.b - tri.a, tri.c - tri.a);
    var normal = normalize(face);
    if dot(n, n) > 0.0 {
        normal = normalize(n);
    }
    return SurfaceHit(t, tri.mesh, normal, surface_tint(tri, b), 0u);
}

// mirrors Mesh::tint_at: the interpolated vertex colour times the colour map at the
// interpolated texture coordinates
fn surface_tint(tri: SurfaceTriangle, b: vec2<f32>) -> vec3<f32> {
    let w = vec3<f32>(1.0 - b.x - b.y, b.x, b.y);
    var tint = vec3<f32>(1.0);
    var uv = vec2<f32>(0.0);
    if tri.corners != NO_CORNERS {
        let k = tri.corners;
        uv = extra_vec2(k) * w.x + extra_vec2(k + 2u) * w.y + extra_vec2(k + 4u) * w.z;
        tint = extra_vec3(k + 6u) * w.x + extra_vec3(k + 9u) * w.y + extra_vec3(k + 12u) * w.z;
    }
    let map = surface_material(tri.mesh).map;
    if (map.w & MAP_ON) != 0u {
        tint *= sample_map(map, uv);
    }
    return tint;
}

fn extra_vec2(i: u32) -> vec2<f32> {
    return vec2<f32>(bitcast<f32>(surface_word(i)), bitcast<f32>(surface_word(i + 1u)));
}

fn extra_vec3(i: u32) -> vec3<f32> {
    return vec3<f32>(extra_vec2(i), bitcast<f32>(surface_word(i + 2u)));
}

// mesh::srgb_to_linear of an 8-bit value: the table at the start of the extra words (the
// same f32s the reference computes; a table read instead of three powers per texel)
fn srgb_to_linear(v: u32) -> f32 {
    return bitcast<f32>(surface_word(v & 255u));
}

// mirrors mesh's wrap_index: texel i along an axis of n, wrapped by mode (0 repeat, 1 clamp,
// 2 mirror)
fn wrap_index(i: i32, n: u32, mode: u32) -> u32 {
    let m = i32(n);
    if mode == 1u {
        return u32(clamp(i, 0, m - 1));
    }
    var r = i % m;
    r = select(r, r + m, r < 0);
    if mode == 2u {
        var p = i % (2 * m);
        p = select(p, p + 2 * m, p < 0);
        return u32(select(p, 2 * m - 1 - p, p >= m));
    }
    return u32(r);
}

// mirrors ColorMap::sample's texel: linear RGB
fn map_texel(map: vec4<u32>, x: i32, y: i32) -> vec3<f32> {
    let tx = wrap_index(x, map.y, (map.w >> 2u) & 3u);
    let ty = wrap_index(y, map.z, (map.w >> 4u) & 3u);
    let texel = surface_word(map.x + ty * map.y + tx);
    return vec3<f32>(srgb_to_linear(texel), srgb_to_linear(texel >> 8u), srgb_to_linear(texel >> 16u));
}

// mirrors ColorMap::sample: bilinear (or nearest) in linear light
fn sample_map(map: vec4<u32>, uv: vec2<f32>) -> vec3<f32> {
    let x = clamp(uv.x * f32(map.y), -1e9, 1e9);
    let y = clamp(uv.y * f32(map.z), -1e9, 1e9);
    if (map.w & MAP_NEAREST) != 0u {
        return map_texel(map, i32(floor(x)), i32(floor(y)));
    }
    let fx = x - 0.5;
    let fy = y - 0.5;
    let x0 = floor(fx);
    let y0 = floor(fy);
    let ax = fx - x0;
    let ay = fy - y0;
    let i = i32(x0);
    let j = i32(y0);
    let t00 = map_texel(map, i, j);
    let t01 = map_texel(map, i, j + 1);
    let top = t00 + (map_texel(map, i + 1, j) - t00) * ax;
    let bottom = t01 + (map_texel(map, i + 1, j + 1) - t01) * ax;
    return top + (bottom - top) * ay;
}

// mirrors mesh::shadow_bias: how far a shadow ray from q starts along it, and stops short
fn shadow_bias(q: vec3<f32>) -> f32 {
    return 1e-4 * (1.0 + max(max(abs(q.x), abs(q.y)), abs(q.z)));
}

// Whether a mesh that casts shadows stands between q and the light `l` points to (mirrors
// Surfaces::occluded, mesh::shadow_bias): for a point in a fluid, the light cache's vertices.
fn surface_blocked(q: vec3<f32>, l: ToLight) -> bool {
    let bias = shadow_bias(q);
    let reach = min(l.distance, FAR) - 2.0 * bias;
    return reach > 0.0 && walk_surfaces(q + l.dir * bias, l.dir, reach, true).t < reach;
}
