// Surfaces as the march sees them (docs/shading.md §surfaces), the twin of nimbus_scene::mesh:
// the nearest triangle along a ray through the hierarchy nimbus_gpu::surfaces builds, and the
// Lambert + Blinn–Phong model. After the records and bindings surfaces.rs emits; SurfaceHit is
// march.wgsl's.

// mirrors mesh::intersect (Möller–Trumbore, both faces): (t, b1, b2), t = FAR for a miss
fn intersect_triangle(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> vec3<f32> {
    let miss = vec3<f32>(FAR, 0.0, 0.0);
    let e1 = b - a;
    let e2 = c - a;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if abs(det) < 1.17549435e-38 {
        return miss;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let b1 = dot(s, p) * inv;
    if b1 < 0.0 || b1 > 1.0 {
        return miss;
    }
    let q = cross(s, e1);
    let b2 = dot(d, q) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return miss;
    }
    let t = dot(e2, q) * inv;
    if t > 0.0 && t < t_max {
        return vec3<f32>(t, b1, b2);
    }
    return miss;
}

// Where the ray o + t·d (inverse direction inv) enters the box, or FAR where it misses it
// before t_max.
fn box_entry(lo: vec3<f32>, hi: vec3<f32>, o: vec3<f32>, inv: vec3<f32>, t_max: f32) -> f32 {
    let a = (lo - o) * inv;
    let b = (hi - o) * inv;
    let near = max(max(min(a.x, b.x), min(a.y, b.y)), min(a.z, b.z));
    let far = min(min(max(a.x, b.x), max(a.y, b.y)), max(a.z, b.z));
    return select(FAR, max(near, 0.0), near <= far && far > 0.0 && near < t_max);
}

// The nearest surface along o + t·d for t in (0, t_max): the hierarchy walked near child first,
// a child skipped once the nearest hit so far is in front of it.
fn trace_surfaces(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {
    var hit = SurfaceHit(FAR, 0u, vec3<f32>(0.0));
    var best = t_max;
    var best_b = vec2<f32>(0.0);
    var best_tri = 0u;
    let inv = 1.0 / select(d, vec3<f32>(1e-30), d == vec3<f32>(0.0));
    // (node, its entry distance) pairs; the root first
    var stack: array<vec2<f32>, 32>;
    var top = 0u;
    let root = surface_nodes[0];
    let root_entry = box_entry(root.lo, root.hi, o, inv, best);
    if root_entry < FAR {
        stack[0] = vec2<f32>(0.0, root_entry);
        top = 1u;
    }
    for (var guard = 0u; top > 0u && guard < 1000000u; guard++) {
        top -= 1u;
        let entry = stack[top];
        if entry.y >= best {
            continue;
        }
        let index = u32(entry.x);
        let node = surface_nodes[index];
        if node.count == 0u {
            // both children (the left follows its parent), the nearer popped first
            let left = surface_nodes[index + 1u];
            let right = surface_nodes[node.first];
            let tl = box_entry(left.lo, left.hi, o, inv, best);
            let tr = box_entry(right.lo, right.hi, o, inv, best);
            let near_first = tl <= tr;
            let far_pair = select(vec2<f32>(f32(index + 1u), tl), vec2<f32>(f32(node.first), tr), near_first);
            let near_pair = select(vec2<f32>(f32(node.first), tr), vec2<f32>(f32(index + 1u), tl), near_first);
            if far_pair.y < FAR && top < 32u {
                stack[top] = far_pair;
                top += 1u;
            }
            if near_pair.y < FAR && top < 32u {
                stack[top] = near_pair;
                top += 1u;
            }
            continue;
        }
        for (var i = node.first; i < node.first + node.count; i++) {
            let tri = surface_triangles[i];
            let h = intersect_triangle(tri.a, tri.b, tri.c, o, d, best);
            if h.x < best {
                best = h.x;
                best_b = h.yz;
                best_tri = i;
            }
        }
    }
    if best < t_max {
        let tri = surface_triangles[best_tri];
        let n = tri.na * (1.0 - best_b.x - best_b.y) + tri.nb * best_b.x + tri.nc * best_b.y;
        let face = cross(tri.b - tri.a, tri.c - tri.a);
        var normal = normalize(face);
        if dot(n, n) > 0.0 {
            normal = normalize(n);
        }
        hit = SurfaceHit(best, tri.mesh, normal);
    }
    return hit;
}

// What the lights add to a surface point: the diffuse and specular sums of mesh::shade.
struct SurfaceLit {
    diffuse: vec3<f32>,
    specular: vec3<f32>,
}

// mirrors the directional part of mesh::shade for one light: e arriving from direction l
fn light_surface(lit: ptr<function, SurfaceLit>, m: SurfaceMaterial, n: vec3<f32>, to_eye: vec3<f32>, l: vec3<f32>, e: vec3<f32>) {
    let cos = dot(n, l);
    if cos <= 0.0 {
        return;
    }
    (*lit).diffuse += e * (m.diffuse * cos);
    let h = l + to_eye;
    var spec = 1.0;
    if m.shininess > 0.0 {
        let len = length(h);
        let nh = select(0.0, max(dot(n, h / len), 0.0), len > 0.0);
        spec = pow(nh, m.shininess);
    }
    (*lit).specular += e * spec;
}
