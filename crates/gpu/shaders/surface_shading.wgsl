// Surface shading for the march (docs/shading.md §surfaces), the twin of nimbus_scene::mesh::shade
// and the reference's shadow rays: after surface.wgsl and the generated SHADOW_LIGHTS /
// shadow_light (nimbus_gpu::surfaces).

@group(0) @binding(BINDING_VISIBILITY) var visibility: texture_2d<u32>;

// The nearest triangle the camera ray of `pixel` meets (its ray `ray`, the sample's): the one
// the visibility pass kept at the pixel, or, on an edge (a neighbour kept another), the nearest of
// it and its four neighbours' the ray meets — each tested as trace_surfaces tests them (the same t
// and barycentrics). The rasteriser snaps corners to a fraction of a pixel, so its coverage and
// the exact test can differ by a hair at an edge: a triangle it left out of a pixel shows at a
// neighbour, and where the pixel's own triangle fails the exact test the ray is traced. A pixel
// far from any mesh tests nothing, one inside a triangle tests one.
fn visible_surface(pixel: vec2<u32>, ray: CameraRay) -> SurfaceHit {
    let last = vec2<i32>(textureDimensions(visibility)) - vec2<i32>(1);
    let p = vec2<i32>(pixel);
    let own = textureLoad(visibility, p, 0).x;
    let left = textureLoad(visibility, max(p - vec2<i32>(1, 0), vec2<i32>(0)), 0).x;
    let right = textureLoad(visibility, min(p + vec2<i32>(1, 0), last), 0).x;
    let up = textureLoad(visibility, max(p - vec2<i32>(0, 1), vec2<i32>(0)), 0).x;
    let down = textureLoad(visibility, min(p + vec2<i32>(0, 1), last), 0).x;
    // the candidates, each 0 (none there) or a triangle's index + 1: the pixel's own (k = 0) and,
    // on an edge, its neighbours' (k = 1…4); none where no triangle is near
    let edge = left != own || right != own || up != own || down != own;
    let count = select(select(0u, 1u, own != 0u), 5u, edge);
    var best = TriangleHit(ray.t_far, vec2<f32>(0.0), 0u);
    var met = false;
    for (var k = 0u; k < count; k++) {
        let id = select(select(select(select(own, left, k == 1u), right, k == 2u), up, k == 3u), down, k == 4u);
        let j = max(id, 1u) - 1u;
        let tri = surface_triangle(j);
        let g = intersect_triangle(tri.a, tri.b, tri.c, ray.origin, ray.dir, best.t);
        met = met || (k == 0u && g.x < FAR);
        if id != 0u && (k == 0u || id != own) && g.x < best.t {
            best = TriangleHit(g.x, g.yz, j);
        }
    }
    // the pixel's own triangle missed by a hair: the walk
    if own != 0u && !met {
        best = walk_surfaces(ray.origin, ray.dir, ray.t_far, false);
    }
    if best.t < ray.t_far {
        return surface_hit(best.tri, best.t, best.b);
    }
    return SurfaceHit(FAR, 0u, vec3<f32>(0.0), vec3<f32>(1.0), 0u);
}

// The camera ray's surface `seen` (along o + t·d, nearer than t_max) with which of the
// SHADOW_LIGHTS lights a mesh blocks there (mirrors Surfaces::occluded, mesh::shadow_bias: each
// shadow ray starts and stops `bias` away), every shadow ray through the one walk below.
fn trace_scene(seen: SurfaceHit, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {
    var hit = seen;
    if !(hit.t < t_max) {
        return hit;
    }
    let q = o + hit.t * d;
    let facing = select(hit.normal, -hit.normal, dot(hit.normal, d) > 0.0);
    let bias = shadow_bias(q);
    for (var k = 0u; k < SHADOW_LIGHTS; k++) {
        let to = shadow_light(k, q);
        // a light behind the surface adds nothing (light_surface): no ray toward it
        let reach = select(0.0, max(min(to.distance, FAR) - 2.0 * bias, 0.0), dot(facing, to.dir) > 0.0);
        if walk_surfaces(q + to.dir * bias, to.dir, reach, true).t < reach {
            hit.blocked |= 1u << k;
        }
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

// mirrors light::basis: two unit vectors making an orthonormal basis with unit w
fn source_basis(w: vec3<f32>) -> array<vec3<f32>, 2> {
    let sign = select(1.0, -1.0, w.z < 0.0);
    let a = -1.0 / (sign + w.z);
    let b = w.x * w.y * a;
    return array<vec3<f32>, 2>(vec3<f32>(1.0 + sign * w.x * w.x * a, sign * b, -sign * w.x), vec3<f32>(b, sign + w.y * w.y * a, -w.y));
}

// mirrors light::source_point: point i of n over the unit disk, moved by u within its stratum
// where `jittered` (else a single point is the centre)
fn source_point(i: u32, n: u32, u: vec2<f32>, jittered: bool) -> vec2<f32> {
    if !jittered && n == 1u {
        return vec2<f32>(0.0);
    }
    let v = select(vec2<f32>(0.5, 0.0), u, jittered);
    let r = sqrt((f32(i) + v.x) / f32(n));
    let angle = f32(i) * 2.399963 + v.y * 6.2831855;
    return vec2<f32>(cos(angle), sin(angle)) * r;
}

// mirrors Light::toward_source: the shadow ray from q toward point `disk` of light l's source
// (`to`: toward its centre)
fn toward_source(l: LightParams, q: vec3<f32>, to: ToLight, disk: vec2<f32>) -> ToLight {
    let w = to.dir;
    let tb = source_basis(w);
    if l.kind == LIGHT_DIRECTIONAL {
        let o = disk * tan(0.5 * l.size);
        return ToLight(normalize(w + tb[0] * o.x + tb[1] * o.y), FAR);
    }
    let target_point = l.position + (tb[0] * disk.x + tb[1] * disk.y) * l.size;
    let offset = target_point - q;
    let distance = length(offset);
    return ToLight(offset / max(distance, 1.17549435e-38), distance);
}

// The shadow ray of this sample toward light l with a size (`rays`: its shadowRays): one ray a
// sample, in stratum sample mod rays, at a random place in it where the samples are jittered
// (toward the centre where they are not) — the reference's rays spread over the samples.
fn toward_area(l: LightParams, q: vec3<f32>, to: ToLight, rays: u32, k: u32) -> ToLight {
    let jittered = frame.resolution_frame_sample.w != 0u;
    if !jittered {
        return to;
    }
    let h = hash(frame.sample ^ hash(k ^ point_hash(q)));
    let u = vec2<f32>(f32(h >> 8u), f32(hash(h) >> 8u)) * (1.0 / 16777216.0);
    return toward_source(l, q, to, source_point(frame.sample % rays, rays, u, true));
}
