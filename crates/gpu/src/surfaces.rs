//! The scene's meshes on the GPU: every triangle in one bounding-volume hierarchy (median
//! splits, leaves of up to four triangles, depth first: an inner node's left child follows it),
//! the triangles with their vertex normals, and the materials; read by the march, which stops at
//! the nearest surface and shades it (shaders/surface.wgsl, the twin of nimbus_scene::mesh).

use crate::bindings;
use crate::layout::Layout;
use glam::Vec3;
use nimbus_scene::mesh::Mesh;
use nimbus_scene::params::flags;
use nimbus_scene::record;
use std::fmt::Write as _;

/// Triangles a leaf holds at most.
const LEAF: usize = 4;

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

/// A triangle (`SurfaceTriangle` in WGSL): its corners, its mesh, its corner normals.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SurfaceTriangle {
    a: Vec3,
    mesh: u32,
    b: Vec3,
    c: Vec3,
    na: Vec3,
    nb: Vec3,
    nc: Vec3,
}
nimbus_scene::record!(SurfaceTriangle {
    a,
    mesh,
    b,
    c,
    na,
    nb,
    nc
});

/// A mesh's material (`SurfaceMaterial` in WGSL; nimbus_scene::mesh::Material).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct SurfaceMaterial {
    color: Vec3,
    diffuse: f32,
    specular: Vec3,
    shininess: f32,
    emission: Vec3,
    ambient: Vec3,
}
nimbus_scene::record!(SurfaceMaterial {
    color,
    diffuse,
    specular,
    shininess,
    emission,
    ambient
});

/// The three buffers' bytes.
pub(crate) struct SurfaceData {
    pub nodes: Vec<u8>,
    pub triangles: Vec<u8>,
    pub materials: Vec<u8>,
}

/// The hierarchy, triangles and materials of `meshes`; None without a triangle.
pub(crate) fn build(meshes: &[Mesh]) -> Option<SurfaceData> {
    let mut tris = Vec::new();
    for (m, mesh) in meshes.iter().enumerate() {
        for t in &mesh.triangles {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let [na, nb, nc] = t.map(|i| mesh.normals[i as usize]);
            tris.push(SurfaceTriangle {
                a,
                mesh: m as u32,
                b,
                c,
                na,
                nb,
                nc,
            });
        }
    }
    if tris.is_empty() {
        return None;
    }
    let mut order: Vec<usize> = (0..tris.len()).collect();
    let mut nodes = Vec::new();
    split(&tris, &mut order, 0, tris.len(), &mut nodes);
    let mut data = SurfaceData {
        nodes: Vec::new(),
        triangles: Vec::new(),
        materials: Vec::new(),
    };
    for n in &nodes {
        record::pack(n, &mut data.nodes);
    }
    for &i in &order {
        record::pack(&tris[i], &mut data.triangles);
    }
    for mesh in meshes {
        let m = &mesh.material;
        record::pack(
            &SurfaceMaterial {
                color: m.color,
                diffuse: m.diffuse,
                specular: m.specular,
                shininess: m.shininess,
                emission: m.emission,
                ambient: m.ambient,
            },
            &mut data.materials,
        );
    }
    Some(data)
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

/// The WGSL the march reads surfaces with: without meshes, a trace that never hits; with them,
/// the records, their bindings, shaders/surface.wgsl and `surface_radiance`, the lights of
/// docs/shading.md §surfaces each through the fluids that cast shadows from it.
pub(crate) fn source(up: &Layout, has_meshes: bool) -> String {
    if !has_meshes {
        return "const SURFACES: bool = false;\nfn trace_surfaces(o: vec3<f32>, d: vec3<f32>, t_max: f32) -> SurfaceHit {\n    return SurfaceHit(FAR, 0u, vec3<f32>(0.0));\n}\nfn surface_radiance(h: SurfaceHit, q: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {\n    return vec3<f32>(0.0);\n}\n".into();
    }
    let mut s = String::from("const SURFACES: bool = true;\n");
    s.push_str(&record::wgsl(&BvhNode::default()));
    s.push_str(&record::wgsl(&SurfaceTriangle::default()));
    s.push_str(&record::wgsl(&SurfaceMaterial::default()));
    s.push_str("@group(0) @binding(BINDING_SURFACE_NODES) var<storage, read> surface_nodes: array<BvhNode>;\n");
    s.push_str("@group(0) @binding(BINDING_SURFACE_TRIANGLES) var<storage, read> surface_triangles: array<SurfaceTriangle>;\n");
    s.push_str("@group(0) @binding(BINDING_SURFACE_MATERIALS) var<storage, read> surface_materials: array<SurfaceMaterial>;\n");
    s.push_str(include_str!("../shaders/surface.wgsl"));
    // the lights, each shadowed by the containers that cast shadows where it casts shadows
    s.push_str("fn surface_radiance(h: SurfaceHit, q: vec3<f32>, to_eye: vec3<f32>) -> vec3<f32> {\n    let m = surface_materials[h.mesh];\n    let n = select(h.normal, -h.normal, dot(h.normal, to_eye) < 0.0);\n    var lit = SurfaceLit(m.ambient, vec3<f32>(0.0));\n");
    for (j, l) in up.lights.iter().enumerate() {
        if l.kind == nimbus_scene::light::LightKind::Ambient as u32 {
            let _ = writeln!(s, "    lit.diffuse += radiance(L{j}(), q) * m.diffuse;");
            continue;
        }
        let mut shadow = String::from("vec3<f32>(1.0)");
        if l.shadows != 0 {
            for (i, p) in up.params.iter().enumerate() {
                if p.has(flags::CASTS_SHADOWS) {
                    let _ = write!(
                        shadow,
                        " * exp(-shadow_march(C{i}(), S{i}, K{i}(), TS{i}(), q, to, 1000000u).xyz)"
                    );
                }
            }
        }
        let _ = writeln!(
            s,
            "    {{\n        let to = {};\n        light_surface(&lit, m, n, to_eye, to.dir, radiance(L{j}(), q) * {shadow});\n    }}",
            crate::scene_block::toward_light(j)
        );
    }
    s.push_str("    return m.emission + m.color * lit.diffuse + m.specular * lit.specular;\n}\n");
    s
}

/// The march pass's layout entries for the surface buffers.
pub(crate) fn layout_entries() -> [wgpu::BindGroupLayoutEntry; 3] {
    [
        bindings::SURFACE_NODES,
        bindings::SURFACE_TRIANGLES,
        bindings::SURFACE_MATERIALS,
    ]
    .map(|b| crate::atlas::storage_entry(b, true))
}
