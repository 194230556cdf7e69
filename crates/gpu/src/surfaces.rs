//! The scene's meshes on the GPU: every triangle in one bounding-volume hierarchy (obvhs's PLOC
//! build, leaves of up to four triangles, depth first: an inner node's left child follows it),
//! the triangles with their vertex normals, and the materials; read by the march, which stops at
//! the nearest surface and shades it (shaders/surface.wgsl, the twin of nimbus_scene::mesh).

use crate::bindings;
use crate::layout::Layout;
use glam::{UVec4, Vec3};
use nimbus_scene::mesh::{Mesh, Texture, Wrap};
use nimbus_scene::params::flags;
use nimbus_scene::record;
use std::fmt::Write as _;
use std::sync::Arc;

/// Triangles a leaf holds at most.
const LEAF: usize = 4;
/// The entries of the stack surface.wgsl `walk_surfaces` walks the hierarchy with: a tree at most
/// this deep (the walk pushes at most one entry a level).
const WALK_STACK: usize = 32;

/// A node of the hierarchy (`BvhNode` in WGSL): its box; a leaf's first triangle and count, an
/// inner node's right child (count 0; the left child is the next node).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BvhNode {
    lo: Vec3,
    first: u32,
    hi: Vec3,
    count: u32,
}
nimbus_scene::record!(BvhNode {
    lo,
    first,
    hi,
    count
});

/// A triangle (`SurfaceTriangle` in WGSL): its corners, its mesh, where its corners' texture
/// coordinates and colours start in the extra words (NO_CORNERS: the mesh has neither), whether
/// it blocks lights (1) or not (0), its corner normals.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SurfaceTriangle {
    a: Vec3,
    mesh: u32,
    b: Vec3,
    corners: u32,
    c: Vec3,
    casts: u32,
    na: Vec3,
    nb: Vec3,
    nc: Vec3,
}
nimbus_scene::record!(SurfaceTriangle {
    a,
    mesh,
    b,
    corners,
    c,
    casts,
    na,
    nb,
    nc
});

/// A mesh's material (`SurfaceMaterial` in WGSL; nimbus_scene::mesh::Material), with whether the
/// mesh is shadowed (`receives`, 1 or 0). `map`: its colour map's first texel in the extra
/// words, width, height and MAP_* flags (0: no map).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SurfaceMaterial {
    color: Vec3,
    diffuse: f32,
    specular: Vec3,
    shininess: f32,
    emission: Vec3,
    receives: u32,
    ambient: Vec3,
    lights: u32,
    metal: Vec3,
    map: UVec4,
}
nimbus_scene::record!(SurfaceMaterial {
    color,
    diffuse,
    specular,
    shininess,
    emission,
    receives,
    ambient,
    lights,
    metal,
    map
});

/// A triangle without texture coordinates or vertex colours (with them, its 15 extra words are
/// three (u, v) and then three linear RGB colours).
const NO_CORNERS: u32 = u32::MAX;

/// The material's map flags (SurfaceMaterial.map.w): it has one, nearest filtering, and the wrap
/// modes along u (bits 2–3) and v (bits 4–5).
const MAP_ON: u32 = 1;
const MAP_NEAREST: u32 = 2;

/// The bindings of the four textures, in SurfaceData's order.
pub(crate) const BINDINGS: [u32; 4] = [
    bindings::SURFACE_NODES,
    bindings::SURFACE_TRIANGLES,
    bindings::SURFACE_MATERIALS,
    bindings::SURFACE_EXTRA,
];

/// The four textures' bytes: nodes, triangles, materials (records, 16 bytes a texel), and the
/// extra words (4 bytes a texel: corner attributes and colour-map texels, RGBA8 with red in the
/// low byte); and the visibility pass's vertices.
pub(crate) struct SurfaceData {
    pub buffers: [Vec<u8>; 4],
    /// Three vertices a triangle, in the triangle table's order, each holding all three
    /// corners (a, b, c: f32 × 9) — [`crate::visibility`]'s vertex buffer.
    pub corners: Vec<u8>,
}

/// The surfaces on the GPU: the four tables (crate::linear) in BINDINGS' order and the
/// visibility pass's vertex buffer (none without a triangle).
#[derive(Default)]
pub(crate) struct Surfaces {
    pub textures: Vec<wgpu::TextureView>,
    pub corners: Option<wgpu::Buffer>,
}

/// The texel formats of the four textures, in BINDINGS' order, with their texels' bytes.
const FORMATS: [(wgpu::TextureFormat, usize); 4] = [
    (wgpu::TextureFormat::Rgba32Uint, 16),
    (wgpu::TextureFormat::Rgba32Uint, 16),
    (wgpu::TextureFormat::Rgba32Uint, 16),
    (wgpu::TextureFormat::R32Uint, 4),
];

/// The surfaces' textures on the GPU; refused naming what overflows where one would be taller
/// than the adapter's 2D textures (or the corners longer than its buffers).
pub(crate) fn upload(
    gpu: &crate::device::Gpu,
    meshes: &[Mesh],
) -> Result<Surfaces, crate::error::Error> {
    use wgpu::util::DeviceExt;
    let Some(s) = build(meshes) else {
        return Ok(Surfaces::default());
    };
    let count = || meshes.iter().map(|m| m.triangles.len()).sum::<usize>();
    let corners = s.corners.len() as u64;
    if corners > gpu.limits.max_buffer_size {
        return Err(crate::error::Error::OutOfMemory {
            what: format!(
                "the visibility pass's corners of the scene's {} triangles",
                count()
            ),
            bytes: corners,
            limit: gpu.limits.max_buffer_size,
        });
    }
    let mut textures = Vec::new();
    for ((bytes, (format, texel)), binding) in s.buffers.iter().zip(FORMATS).zip(BINDINGS) {
        let Some(texture) = crate::linear::texture(gpu, "surfaces", bytes, format, texel) else {
            let what = if binding == bindings::SURFACE_EXTRA {
                format!(
                    "the textures and vertex attributes of the scene's {} triangles",
                    count()
                )
            } else {
                format!("the {} triangles of the scene's meshes", count())
            };
            return Err(crate::error::Error::OutOfMemory {
                what,
                bytes: bytes.len() as u64,
                limit: crate::linear::limit(gpu, texel),
            });
        };
        textures.push(texture.create_view(&wgpu::TextureViewDescriptor::default()));
    }
    let corners = gpu
        .device
        .create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("surfaces"),
            contents: &s.corners,
            usage: wgpu::BufferUsages::VERTEX,
        });
    Ok(Surfaces {
        textures,
        corners: Some(corners),
    })
}

/// The hierarchy, triangles and materials of `meshes`; None without a triangle.
pub(crate) fn build(meshes: &[Mesh]) -> Option<SurfaceData> {
    let mut tris = Vec::new();
    // the extra words open with mesh::srgb_to_linear of every byte (surface.wgsl reads it)
    let mut extra: Vec<u32> = (0..=255u8)
        .map(|v| nimbus_scene::mesh::srgb_to_linear(v).to_bits())
        .collect();
    for (m, mesh) in meshes.iter().enumerate() {
        let attributes = !mesh.uvs.is_empty() || !mesh.colors.is_empty();
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let [na, nb, nc] = t.map(|i| mesh.normals[i as usize]);
            let mut corners = NO_CORNERS;
            if attributes {
                corners = extra.len() as u32;
                for &i in t {
                    let uv = mesh.uvs.get(i as usize).copied().unwrap_or_default();
                    extra.extend([uv.x, uv.y].map(f32::to_bits));
                }
                for &i in t {
                    let c = mesh.colors.get(i as usize).copied().unwrap_or(Vec3::ONE);
                    extra.extend(c.to_array().map(f32::to_bits));
                }
            }
            tris.push(SurfaceTriangle {
                a,
                mesh: m as u32,
                b,
                corners,
                c,
                casts: u32::from(mesh.casts_shadows),
                na,
                nb,
                nc,
            });
        }
    }
    if tris.is_empty() {
        return None;
    }
    let (nodes, order) = hierarchy(&tris);
    let [mut nodes_bytes, mut triangles, mut materials, mut words] = Default::default();
    for n in &nodes {
        record::pack(n, &mut nodes_bytes);
    }
    let mut corners = Vec::with_capacity(order.len() * 3 * 36);
    for &i in &order {
        let t = &tris[i];
        record::pack(t, &mut triangles);
        let abc = [t.a, t.b, t.c].map(|p| p.to_array());
        for _ in 0..3 {
            corners.extend_from_slice(bytemuck::cast_slice(&abc));
        }
    }
    // each texture once, however many materials share it
    let mut placed: Vec<(*const Texture, u32)> = Vec::new();
    for mesh in meshes {
        let m = &mesh.material;
        let map = m.color_map.as_ref().map_or(UVec4::ZERO, |map| {
            let key = Arc::as_ptr(&map.texture);
            let t = &*map.texture;
            let first = match placed.iter().find(|p| p.0 == key) {
                Some(&(_, first)) => first,
                None => {
                    let first = extra.len() as u32;
                    extra.extend(t.texels.iter().map(|&texel| u32::from_le_bytes(texel)));
                    placed.push((key, first));
                    first
                }
            };
            let wrap = |w: Wrap| match w {
                Wrap::Repeat => 0,
                Wrap::Clamp => 1,
                Wrap::Mirror => 2,
            };
            let flags = MAP_ON
                | if map.nearest { MAP_NEAREST } else { 0 }
                | wrap(map.wrap[0]) << 2
                | wrap(map.wrap[1]) << 4;
            UVec4::new(first, t.width, t.height, flags)
        });
        record::pack(
            &SurfaceMaterial {
                color: m.color,
                diffuse: m.diffuse,
                specular: m.specular,
                shininess: m.shininess,
                emission: m.emission,
                receives: u32::from(mesh.receives_shadows),
                ambient: m.ambient,
                // bit j: light j lights it (light linking; lights from 32 on light everything)
                lights: (0..32u32)
                    .filter(|j| !mesh.unlit_by.contains(&(*j as usize)))
                    .fold(0, |bits, j| bits | 1 << j),
                metal: m.metal,
                map,
            },
            &mut materials,
        );
    }
    words.extend(extra.iter().flat_map(|w| w.to_le_bytes()));
    Some(SurfaceData {
        buffers: [nodes_bytes, triangles, materials, words],
        corners,
    })
}

/// The hierarchy over `tris` and the triangle order its leaves index: obvhs's (PLOC clustering
/// refined by reinsertion against the surface-area cost, the build the reference's CWBVH starts
/// from) in this module's depth-first layout; median splits where that tree is deeper than the
/// walk's stack holds ([`WALK_STACK`]). Against median splits alone, the same images and at
/// 800×600 a TransmissionTest.glb frame (128,775 triangles) 2.88 → 1.73 s (docs/performance.md).
fn hierarchy(tris: &[SurfaceTriangle]) -> (Vec<BvhNode>, Vec<usize>) {
    let (mut nodes, mut order) = (Vec::new(), Vec::new());
    if flatten(&ploc(tris), 0, 0, &mut order, &mut nodes) {
        return (nodes, order);
    }
    let mut order: Vec<usize> = (0..tris.len()).collect();
    nodes.clear();
    split(tris, &mut order, 0, tris.len(), &mut nodes);
    (nodes, order)
}

/// obvhs's tree over `tris` (leaves of up to [`LEAF`] triangles).
fn ploc(tris: &[SurfaceTriangle]) -> obvhs::bvh2::Bvh2 {
    let corners: Vec<obvhs::triangle::Triangle> = tris
        .iter()
        .map(|t| obvhs::triangle::Triangle {
            v0: t.a.into(),
            v1: t.b.into(),
            v2: t.c.into(),
        })
        .collect();
    let params = obvhs::BvhBuildParams {
        max_prims_per_leaf: LEAF as u32,
        ..obvhs::BvhBuildParams::medium_build()
    };
    obvhs::bvh2::builder::build_bvh2_from_tris(&corners, params, &mut Default::default())
}

/// Appends obvhs node `n` (at `depth`) and its subtree in this module's layout; false where the
/// tree is deeper than the walk's stack.
fn flatten(
    bvh: &obvhs::bvh2::Bvh2,
    n: usize,
    depth: usize,
    order: &mut Vec<usize>,
    nodes: &mut Vec<BvhNode>,
) -> bool {
    let b = &bvh.nodes[n];
    let index = nodes.len();
    nodes.push(BvhNode {
        lo: b.aabb.min.into(),
        first: order.len() as u32,
        hi: b.aabb.max.into(),
        count: b.prim_count,
    });
    if b.prim_count > 0 {
        let first = b.first_index as usize;
        order.extend(
            bvh.primitive_indices[first..first + b.prim_count as usize]
                .iter()
                .map(|&i| i as usize),
        );
        return true;
    }
    if depth + 1 >= WALK_STACK {
        return false;
    }
    let left = b.first_index as usize;
    if !flatten(bvh, left, depth + 1, order, nodes) {
        return false;
    }
    nodes[index].first = nodes.len() as u32;
    flatten(bvh, left + 1, depth + 1, order, nodes)
}

/// Builds the node for `order[start..end]` and its subtree, depth first.
fn split(
    tris: &[SurfaceTriangle],
    order: &mut [usize],
    start: usize,
    end: usize,
    nodes: &mut Vec<BvhNode>,
) {
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for &i in &order[start..end] {
        let t = &tris[i];
        lo = lo.min(t.a).min(t.b).min(t.c);
        hi = hi.max(t.a).max(t.b).max(t.c);
    }
    let index = nodes.len();
    nodes.push(BvhNode {
        lo,
        first: start as u32,
        hi,
        count: (end - start) as u32,
    });
    if end - start <= LEAF {
        return;
    }
    // the median along the box's longest axis, by centroid
    let axis = (hi - lo).max_position();
    let centroid = |i: usize| (tris[i].a + tris[i].b + tris[i].c)[axis];
    let mid = start + (end - start) / 2;
    order[start..end]
        .select_nth_unstable_by(mid - start, |&x, &y| centroid(x).total_cmp(&centroid(y)));
    split(tris, order, start, mid, nodes);
    nodes[index].first = nodes.len() as u32;
    nodes[index].count = 0;
    split(tris, order, mid, end, nodes);
}

/// SurfaceHit (WGSL), what a pass learns of a ray's nearest surface.
const SURFACE_HIT: &str = r#"// Where a camera ray meets its nearest surface (shaders/surface.wgsl; t = FAR: none), the mesh
// , the unit shading normal there, what tints its material (vertex colour × colour map) and
// which lights the meshes block there.
struct SurfaceHit {
    t: f32,
    mesh: u32,
    normal: vec3<f32>,
    tint: vec3<f32>,
    // bit k: a mesh blocks shadowed light k there (trace_scene; 0 from trace_surfaces)
    blocked: u32,
}
"#;

/// The WGSL every pass that traces surfaces reads them with: SurfaceHit; without meshes, a
/// trace that never hits; with them, the records, their bindings and shaders/surface.wgsl
/// (`trace_surfaces`, `surface_blocked`).
pub(crate) fn trace_source(up: &Layout) -> String {
    let has_meshes = up.has_meshes;
    let mut s = String::from(SURFACE_HIT);
    if !has_meshes {
        s.push_str("const SURFACES: bool = false;\nfn trace_surfaces(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {\n    return SurfaceHit(FAR, 0u, vec3<f32>(0.0), vec3<f32>(1.0), 0u);\n}\nfn surface_blocked(q: vec3<f32>, l: ToLight) -> bool {\n    return false;\n}\n");
        return s;
    }
    s.push_str("const SURFACES: bool = true;\n");
    let _ = writeln!(s, "const WALK_STACK: u32 = {WALK_STACK}u;");
    s.push_str(&record::wgsl(&BvhNode::default()));
    s.push_str(&record::wgsl(&SurfaceTriangle::default()));
    s.push_str(&record::wgsl(&SurfaceMaterial::default()));
    // the four tables (upload), in BINDINGS' order
    for name in ["nodes", "triangles", "materials", "extra"] {
        let binding = name.to_uppercase();
        let _ = writeln!(
            s,
            "@group(0) @binding(BINDING_SURFACE_{binding}) var surface_{name}: texture_2d<u32>;\nfn {name}_texel(k: u32) -> vec4<u32> {{\n    return linear_texel(surface_{name}, k);\n}}"
        );
    }
    s.push_str(&record::texel_reader(
        &BvhNode::default(),
        "surface_node",
        "nodes_texel",
    ));
    s.push_str(&record::texel_reader(
        &SurfaceTriangle::default(),
        "surface_triangle",
        "triangles_texel",
    ));
    s.push_str(&record::texel_reader(
        &SurfaceMaterial::default(),
        "surface_material",
        "materials_texel",
    ));
    // the extra words, one a texel
    s.push_str("fn surface_word(i: u32) -> u32 {\n    return extra_texel(i).x;\n}\n");
    let _ = writeln!(
        s,
        "const NO_CORNERS: u32 = {NO_CORNERS}u;\nconst MAP_ON: u32 = {MAP_ON}u;\nconst MAP_NEAREST: u32 = {MAP_NEAREST}u;"
    );
    // every mesh casts shadows (the usual case): shadow rays test every triangle unasked
    let _ = writeln!(s, "const ALL_CAST: bool = {};", up.all_cast);
    s.push_str(crate::shaders::TRIANGLE);
    s.push_str(include_str!("../shaders/surface.wgsl"));
    s
}

/// The WGSL the march reads surfaces with: [`trace_source`], then without meshes a shading
/// that is never asked; with them the depth maps' lookups (crate::depth_maps; only the march's
/// surfaces read them), shaders/surface_shading.wgsl (`visible_surface`, `trace_scene`) and
/// `surface_radiance`, the lights of docs/shading.md §surfaces, each blocked by the meshes and
/// dimmed by the fluids that cast shadows from it.
pub(crate) fn source(up: &Layout) -> String {
    let mut s = trace_source(up);
    if !up.has_meshes {
        s.push_str("fn visible_surface(pixel: vec2<u32>, ray: CameraRay) -> SurfaceHit {\n    return trace_surfaces(ray.origin, ray.dir, ray.t_far);\n}\nfn trace_scene(seen: SurfaceHit, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {\n    return seen;\n}\nfn surface_radiance(h: SurfaceHit, q: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {\n    return vec3<f32>(0.0);\n}\n");
        return s;
    }
    s.push_str(&crate::depth_maps::source(up));
    // the lights whose shadows meshes cast by ray, numbered for trace_scene's shadow rays (the
    // others' come from their depth maps)
    let depth_light = |j: usize| up.depth_lights.iter().position(|d| d.light == j);
    let shadowed: Vec<usize> = up
        .lights
        .iter()
        .enumerate()
        .filter(|(j, l)| {
            l.shadows != 0
                && l.kind != nimbus_scene::light::LightKind::Ambient as u32
                && depth_light(*j).is_none()
        })
        .map(|(j, _)| j)
        // one bit each in SurfaceHit.blocked
        .take(32)
        .collect();
    let _ = writeln!(s, "const SHADOW_LIGHTS: u32 = {}u;", shadowed.len());
    s.push_str("fn shadow_light(k: u32, q: vec3<f32>) -> ToLight {\n    switch k {\n");
    for (k, &j) in shadowed.iter().enumerate() {
        let toward = crate::scene_block::toward_light(j);
        // a light with a size: a point of its source (a light's size is structure)
        let toward = if up.lights[j].size > 0.0 {
            format!(
                "toward_area(L{j}(), q, {toward}, {}u, {k}u)",
                up.shadow_rays[j]
            )
        } else {
            toward
        };
        let _ = writeln!(
            s,
            "        case {k}u: {{\n            return {toward};\n        }}"
        );
    }
    s.push_str("        default: {\n            return ToLight(vec3<f32>(0.0, 1.0, 0.0), FAR);\n        }\n    }\n}\n");
    s.push_str(include_str!("../shaders/surface_shading.wgsl"));
    // the lights: ambient ones as they are; the others in one loop, each (where it casts
    // shadows) blocked where trace_scene found a mesh toward it, else through the containers
    // that cast shadows
    s.push_str("fn surface_radiance(h: SurfaceHit, q: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {\n    let m = surface_material(h.mesh);\n    let n = select(h.normal, -h.normal, dot(h.normal, to_eye) < 0.0);\n    let receives = m.receives != 0u;\n    var lit = SurfaceLit(m.ambient, vec3<f32>(0.0));\n");
    // the depth-map lights' visibility, one call site for them all
    let depth = up.depth_lights.len();
    if depth > 0 {
        let _ = writeln!(
            s,
            "    var depth_lit: array<f32, {depth}>;\n    for (var k = 0u; k < {depth}u; k++) {{\n        depth_lit[k] = select(1.0, depth_visibility(k, q, n, select(0u, frame.sample + 1u, frame.resolution_frame_sample.w != 0u)), receives);\n    }}"
        );
    }
    let mut cases = String::new();
    let mut count = 0;
    for (j, l) in up.lights.iter().enumerate() {
        // light linking: the mesh's bit for this light (lights from 32 on light every mesh)
        let linked = if j < 32 {
            format!("(m.lights & {}u) != 0u", 1u32 << j)
        } else {
            "true".to_owned()
        };
        if l.kind == nimbus_scene::light::LightKind::Ambient as u32 {
            let _ = writeln!(
                s,
                "    if {linked} {{\n        lit.diffuse += radiance(L{j}(), q) * m.diffuse;\n    }}"
            );
            continue;
        }
        let mut shadow = String::from("vec3<f32>(1.0)");
        let mut blocked = String::from("false");
        let fluids = shadowed.contains(&j) || depth_light(j).is_some();
        if let Some(k) = shadowed.iter().position(|&x| x == j) {
            blocked = format!("(h.blocked & {}u) != 0u", 1u32 << k);
        }
        if let Some(k) = depth_light(j) {
            blocked = format!("depth_lit[{k}] <= 0.0");
            shadow = format!("vec3<f32>(depth_lit[{k}])");
        }
        if fluids {
            for (i, p) in up.params.iter().enumerate() {
                if p.has(flags::CASTS_SHADOWS) {
                    let _ = write!(
                        shadow,
                        " * exp(-shadow_march(C{i}(), S{i}, K{i}(), TS{i}(), q, to, 1000000u).xyz)"
                    );
                }
            }
        }
        let tinted = if crate::scene_block::shadow_coloured(up, j) {
            format!("shadowed(L{j}(), t)")
        } else {
            "t".to_owned()
        };
        let _ = writeln!(
            cases,
            "            case {count}u: {{\n                to = {};\n                // unlinked, or behind the surface: nothing (light_surface), nothing to march\n                if {linked} && dot(n, to.dir) > 0.0 {{\n                    var t = vec3<f32>(1.0);\n                    if receives {{\n                        if {blocked} {{\n                            t = vec3<f32>(0.0);\n                        }} else {{\n                            t = {shadow};\n                        }}\n                    }}\n                    e = radiance(L{j}(), q) * {tinted};\n                }}\n            }}",
            crate::scene_block::toward_light(j),
        );
        count += 1;
    }
    if count > 0 {
        let _ = writeln!(
            s,
            "    for (var j = 0u; j < {count}u; j++) {{\n        var to = ToLight(vec3<f32>(0.0, 1.0, 0.0), FAR);\n        var e = vec3<f32>(0.0);\n        switch j {{\n{cases}            default: {{}}\n        }}\n        light_surface(&lit, m, n, to_eye, to.dir, e);\n    }}"
        );
    }
    s.push_str("    return m.emission + m.color * h.tint * lit.diffuse + (m.specular + m.metal * h.tint) * lit.specular;\n}\n");
    s
}

/// The layout entries of the surface textures a pass reads (none without meshes; they mirror
/// `Uploaded::surface_entries`).
pub(crate) fn layout_entries(up: &Layout) -> Vec<wgpu::BindGroupLayoutEntry> {
    if !up.has_meshes {
        return Vec::new();
    }
    BINDINGS.map(crate::linear::entry).to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle(at: Vec3, size: f32) -> SurfaceTriangle {
        SurfaceTriangle {
            a: at,
            b: at + Vec3::X * size,
            c: at + Vec3::Y * size,
            ..Default::default()
        }
    }

    /// Triangles ever larger and further apart along a line: agglomerative clustering chains them.
    fn line() -> Vec<SurfaceTriangle> {
        (0..120)
            .map(|i| {
                let x = 1.25f32.powi(i);
                triangle(Vec3::X * x, 0.1 * x)
            })
            .collect()
    }

    /// The depth of the deepest leaf below node `i`, asserting that every box holds its subtree's
    /// triangles.
    fn check(nodes: &[BvhNode], order: &[usize], tris: &[SurfaceTriangle], i: usize) -> usize {
        let n = nodes[i];
        let inside = |p: Vec3| p.cmpge(n.lo).all() && p.cmple(n.hi).all();
        if n.count > 0 {
            for &t in &order[n.first as usize..(n.first + n.count) as usize] {
                assert!([tris[t].a, tris[t].b, tris[t].c].into_iter().all(inside));
            }
            return 1;
        }
        for child in [i + 1, n.first as usize] {
            assert!(inside(nodes[child].lo) && inside(nodes[child].hi));
        }
        1 + check(nodes, order, tris, i + 1).max(check(nodes, order, tris, n.first as usize))
    }

    fn each_once(order: &[usize], count: usize) {
        let mut seen = order.to_vec();
        seen.sort_unstable();
        assert_eq!(seen, (0..count).collect::<Vec<_>>());
    }

    #[test]
    fn the_hierarchy_holds_every_triangle_once_within_the_walks_stack() {
        // a grid of triangles (a balanced tree), and triangles spaced ever wider along a line,
        // which clusters into a chain deeper than the stack: median splits instead
        let grid: Vec<_> = (0..1000)
            .map(|i| {
                let at = Vec3::new((i % 10) as f32, (i / 10 % 10) as f32, (i / 100) as f32);
                triangle(at, 0.1)
            })
            .collect();
        for tris in [grid, line()] {
            let (nodes, order) = hierarchy(&tris);
            each_once(&order, tris.len());
            assert!(check(&nodes, &order, &tris, 0) <= WALK_STACK);
        }
        // the line did take the fallback
        assert!(!flatten(
            &ploc(&line()),
            0,
            0,
            &mut Vec::new(),
            &mut Vec::new()
        ));
    }
}
