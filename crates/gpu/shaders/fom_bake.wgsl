// Bakes one layer of the light cache (see shadow.wgsl, light_cache.wgsl) from Fourier opacity
// maps: one invocation per vertex of a receiving container, the optical depth towards one light
// through every map in maps[first_map .. first_map + map_count].

@group(0) @binding(BINDING_UNIFORM) var<uniform> bake: BakeParams;
@group(0) @binding(BINDING_BAKE_MAPS) var<storage, read> maps: array<MapParams>;
@group(0) @binding(BINDING_BAKE_COEFFICIENTS) var<storage, read> coefficients: array<f32>;
@group(0) @binding(BINDING_BAKE_CACHE) var<storage, read_write> light_cache: array<vec2<u32>>;

// The optical depth per unit opacity at depth d from one texel's coefficients (its series spans
// depths coefficients[base] to coefficients[base + 1]).
fn optical_depth(texel: u32, d: f32) -> f32 {
    let lo = coefficients[texel];
    let hi = coefficients[texel + 1u];
    if hi <= lo {
        return 0.0;
    }
    let x = clamp((d - lo) / (hi - lo), 0.0, 1.0);
    let base = texel + 2u;
    let a0 = coefficients[base];
    var tau = 0.5 * a0 * x;
    let angle = TWO_PI * x;
    let c1 = cos(angle);
    let s1 = sin(angle);
    var ck = 1.0;
    var sk = 0.0;
    for (var k = 1u; k <= HARMONICS; k++) {
        let c = ck * c1 - sk * s1;
        sk = sk * c1 + ck * s1;
        ck = c;
        // Lanczos σ factor sinc(k / (n + 1))
        let z = PI * f32(k) / f32(HARMONICS + 1u);
        let lanczos = sin(z) / z;
        let kf = TWO_PI * f32(k);
        tau += lanczos * (coefficients[base + k] * sk + coefficients[base + HARMONICS + k] * (1.0 - ck)) / kf;
    }
    return clamp(tau, 0.0, 0.5 * a0);
}

// The bilinearly filtered optical depth of map m at map position (xy in [-1, 1]², depth d).
fn map_depth(m: MapParams, xy: vec2<f32>, d: f32) -> f32 {
    if d <= 0.0 {
        return 0.0;
    }
    let texel = (xy * 0.5 + 0.5) * f32(MAP_SIZE) - 0.5;
    let i = floor(texel);
    let f = texel - i;
    let last = i32(MAP_SIZE) - 1;
    let i0 = clamp(vec2<i32>(i), vec2<i32>(0), vec2<i32>(last));
    let i1 = clamp(vec2<i32>(i) + 1, vec2<i32>(0), vec2<i32>(last));
    var tau = 0.0;
    tau += (1.0 - f.x) * (1.0 - f.y) * optical_depth(m.offset + (u32(i0.y) * MAP_SIZE + u32(i0.x)) * COEFFICIENTS, d);
    tau += f.x * (1.0 - f.y) * optical_depth(m.offset + (u32(i0.y) * MAP_SIZE + u32(i1.x)) * COEFFICIENTS, d);
    tau += (1.0 - f.x) * f.y * optical_depth(m.offset + (u32(i1.y) * MAP_SIZE + u32(i0.x)) * COEFFICIENTS, d);
    tau += f.x * f.y * optical_depth(m.offset + (u32(i1.y) * MAP_SIZE + u32(i1.x)) * COEFFICIENTS, d);
    return tau;
}

@compute @workgroup_size(4, 4, 4)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id > bake.resolution) {
        return;
    }
    let u = vec3<f32>(id) / vec3<f32>(bake.resolution);
    let q = (bake.world_from_texture * vec4<f32>(u, 1.0)).xyz;
    var tau = vec3<f32>(0.0);
    for (var n = 0u; n < bake.map_count; n++) {
        let m = maps[bake.first_map + n];
        if m.face != SINGLE_FACE && cube_face(q - m.origin) != m.face {
            continue;
        }
        let pos = map_position(m, q);
        // a point off the map's footprint has no caster between it and the light
        if any(abs(pos.xy) > vec2<f32>(1.0)) {
            continue;
        }
        let depth = map_depth(m, pos.xy, pos.z);
        tau += depth * m.sigma;
    }
    store_cache(vec3<u32>(id.xy, id.z + bake.origin_z), bake.row, bake.rows, vec4<f32>(min(tau, vec3<f32>(TAU_CAP)), 0.0));
}
