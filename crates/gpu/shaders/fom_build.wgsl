// Builds one Fourier opacity map (see shadow.wgsl): one invocation per map texel. The scene block
// ahead of this file defines `caster()`, `caster_slot()`, `caster_ramps()` and `caster_texture()`, the constant record of container
// CASTER (a pipeline-overridable constant), so every shading branch folds away.

@group(0) @binding(BINDING_UNIFORM) var<uniform> map: MapParams;
@group(0) @binding(BINDING_COEFFICIENTS) var<storage, read_write> coefficients: array<f32>;

@compute @workgroup_size(8, 8)
fn build(@builtin(global_invocation_id) id: vec3<u32>) {
    load_values();
    if id.x >= MAP_SIZE || id.y >= MAP_SIZE {
        return;
    }
    let xy = (vec2<f32>(id.xy) + 0.5) / f32(MAP_SIZE) * 2.0 - 1.0;
    let ray = map_ray(map, xy);
    let p = caster();
    let slot = caster_slot();
    let k = caster_ramps();
    let tx = caster_texture();
    let s = span(p, ray.o, ray.d, ray.t1);
    // a[0], a[1]: the depths (d) where this texel's extinction starts and ends; its series spans
    // just that stretch, so the harmonics resolve the medium rather than the empty space around it
    var a = array<f32, COEFFICIENTS>();
    let t_start = max(s.t0, ray.t0);
    if t_start < s.t1 {
        let delta = p.shadow_step_local / max(s.k, 1e-20);
        // optical thickness per unit opacity of one step, in the caster's local units
        let thickness = p.shadow_scale * s.k * delta;
        let depth_scale = 1.0 / (ray.t1 - ray.t0);
        var first = FAR;
        var last = -FAR;
        var t = t_start + 0.5 * delta;
        for (var steps = 0u; t < s.t1 && steps < 1000000u; steps++) {
            let u = s.o + t * s.d;
            if !may_hold(p, slot, u) {
                t += max(1.0, ceil((brick_exit(p, s, u) - t) / delta)) * delta;
                continue;
            }
            if opacity_at(p, slot, k, tx, u) > 0.0 {
                first = min(first, t);
                last = t;
            }
            t += delta;
        }
        if first <= last {
            // each sample stands for one step around it
            let lo = first - 0.5 * delta;
            let hi = last + 0.5 * delta;
            a[0] = (lo - ray.t0) * depth_scale;
            a[1] = (hi - ray.t0) * depth_scale;
            let local_scale = 1.0 / (hi - lo);
            t = first;
            for (var steps = 0u; t <= last && steps < 1000000u; steps++) {
                let u = s.o + t * s.d;
                if !may_hold(p, slot, u) {
                    t += max(1.0, ceil((brick_exit(p, s, u) - t) / delta)) * delta;
                    continue;
                }
                let w = 2.0 * thickness * opacity_at(p, slot, k, tx, u);
                // cos and sin of 2πkd by the angle-addition recurrence
                let angle = TWO_PI * (t - lo) * local_scale;
                let c1 = cos(angle);
                let s1 = sin(angle);
                var ck = 1.0;
                var sk = 0.0;
                a[2] += w;
                for (var k = 1u; k <= HARMONICS; k++) {
                    let c = ck * c1 - sk * s1;
                    sk = sk * c1 + ck * s1;
                    ck = c;
                    a[2 + k] += w * ck;
                    a[2 + HARMONICS + k] += w * sk;
                }
                t += delta;
            }
        }
    }
    let base = map.offset + (id.y * MAP_SIZE + id.x) * COEFFICIENTS;
    for (var k = 0u; k < COEFFICIENTS; k++) {
        coefficients[base + k] = a[k];
    }
}
