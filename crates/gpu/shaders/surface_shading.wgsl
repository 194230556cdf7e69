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
