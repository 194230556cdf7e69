// Fourier opacity maps (Jansen and Bavoil 2010, the paper's shadows; ../shared/research/
// fourier-opacity-maps.md) and the light cache built from them.
//
// `build`: one invocation per texel of one map (one light, one casting container, one face)
// marches the light ray through the caster and sums the Fourier coefficients of its extinction
// along normalised depth d ∈ [0, 1]: a sample of optical thickness Δτ at depth d adds 2Δτ to a₀,
// 2Δτ·cos(2πkd) to aₖ and 2Δτ·sin(2πkd) to bₖ. Δτ is the opacity α times the caster's
// shadow_scale per local unit (the colour, sigma_per_alpha, is applied at lookup). The caster's
// record is the constant C<CASTER> of the scene block, so the march folds like the volume pass.
//
// `bake`: one invocation per voxel of one receiving container and one light sums, over the maps of
// every container that shadows it from that light, the optical depth
//     τ(d) = a₀·d/2 + Σₖ σₖ [aₖ·sin(2πkd) + bₖ·(1 − cos(2πkd))] / (2πk)
// (σₖ Lanczos factors against ringing; τ clamped to [0, a₀/2]) times the caster's colour, and
// stores exp(−τ) per channel in the light cache that the volume pass reads.

// MapParams, BakeParams and the map kinds come from their Rust definitions (shadow.rs), ahead
// of this file.
const TWO_PI: f32 = 6.283185307179586;
// per texel: the depth range of its series, then a₀, a₁…aₙ, b₁…bₙ
const COEFFICIENTS: u32 = 2u * HARMONICS + 3u;

// The ray of map texel (x, y): origin, direction, and the parameters of d = 0 and d = 1.
struct MapRay {
    o: vec3<f32>,
    d: vec3<f32>,
    t0: f32,
    t1: f32,
}

fn map_ray(m: MapParams, xy: vec2<f32>) -> MapRay {
    var r: MapRay;
    if m.kind == MAP_ORTHOGRAPHIC {
        r.o = m.origin + (m.u_axis * xy.x + m.v_axis * xy.y) * m.extent;
        r.d = m.axis;
        r.t0 = m.near;
        r.t1 = m.far;
    } else {
        r.o = m.origin;
        r.d = normalize(m.axis + (m.u_axis * xy.x + m.v_axis * xy.y) * m.extent);
        r.t0 = m.near;
        r.t1 = m.far;
    }
    return r;
}

// Map coordinates in [-1, 1]² and depth d of world point q (x > 1 where q is not on this map).
fn map_position(m: MapParams, q: vec3<f32>) -> vec3<f32> {
    let rel = q - m.origin;
    let along = dot(rel, m.axis);
    if m.kind == MAP_ORTHOGRAPHIC {
        let xy = vec2<f32>(dot(rel, m.u_axis), dot(rel, m.v_axis)) / m.extent;
        return vec3<f32>(xy, (along - m.near) / (m.far - m.near));
    }
    if along <= 0.0 {
        return vec3<f32>(2.0, 2.0, 0.0);
    }
    let xy = vec2<f32>(dot(rel, m.u_axis), dot(rel, m.v_axis)) / (along * m.extent);
    return vec3<f32>(xy, (length(rel) - m.near) / (m.far - m.near));
}

