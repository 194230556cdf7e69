// Surface shading for the march (docs/shading.md §surfaces), the twin of nimbus_scene::mesh::shade
// and the reference's shadow rays: after surface.wgsl and the generated SHADOW_LIGHTS /
// shadow_light (nimbus_gpu::surfaces).

// The nearest surface along o + t·d (t < t_max) and, where there is one, which of the
// SHADOW_LIGHTS lights a mesh blocks there (mirrors Surfaces::occluded, mesh::shadow_bias: each
// shadow ray starts and stops `bias` away). Every ray goes through the one walk below: each
// inlined call of trace_surfaces costs lavapipe on every pixel.
fn trace_scene(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {
    var first = SurfaceHit(FAR, 0u, vec3<f32>(0.0), vec3<f32>(1.0), 0u);
    var ro = o;
    var rd = d;
    var reach = t_max;
    var q = vec3<f32>(0.0);
    var facing = vec3<f32>(0.0);
    for (var k = 0u; k <= SHADOW_LIGHTS; k++) {
        let h = trace_surfaces(ro, rd, reach, k > 0u);
        if k == 0u {
            first = h;
            if !(h.t < t_max) {
                break;
            }
            q = o + h.t * d;
            facing = select(h.normal, -h.normal, dot(h.normal, d) > 0.0);
        } else if h.t < reach {
            first.blocked |= 1u << (k - 1u);
        }
        if k < SHADOW_LIGHTS {
            let to = shadow_light(k, q);
            let bias = shadow_bias(q);
            ro = q + to.dir * bias;
            rd = to.dir;
            reach = max(min(to.distance, FAR) - 2.0 * bias, 0.0);
            // a light behind the surface adds nothing (light_surface): no ray toward it
            reach = select(0.0, reach, dot(facing, to.dir) > 0.0);
        }
    }
    return first;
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
