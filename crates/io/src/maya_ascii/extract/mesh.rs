//! Polygon meshes (`mesh` nodes) and the Maya materials assigned to them through shading groups.
//!
//! A mesh's vertices are `.vt` (plus the `.pt` tweaks), its edges `.ed` (two vertices and a
//! smoothing flag each: vertices are split along hard edges) and its faces `.fc` (`polyFaces`: `f n e₀ … eₙ₋₁`, an edge −(e + 1) taken
//! backwards); faces are triangulated as fans. A face's material is the `surfaceShader` of the
//! `shadingEngine` its object group connects to (`instObjGroups[0].objectGroups[k]`, the faces
//! of its `objectGrpCompList`), else the one the whole shape connects to (`instObjGroups`), else
//! lambert1; the faces of each material are one nimbus mesh.

use super::*;
use glam::Vec3;
use nimbus_scene::mesh::{Material, Mesh};

/// More vertices, edges or faces than this in one mesh is refused (a hostile `[0:4000000000]`).
const MAX_ELEMENTS: u64 = 50_000_000;

/// A mesh node, read.
#[derive(Clone, Debug)]
pub struct MayaMesh {
    /// The shape's name.
    pub name: String,
    /// Its parent transform's name (empty at the world).
    pub transform: String,
    /// In world space: one mesh per material its faces are assigned.
    pub parts: Vec<Mesh>,
    /// Whether it and its parents are visible.
    pub visible: bool,
}

/// Values of `attr[a:b]` records of a node, `width` numbers an element, placed by index.
fn elements(node: &RawNode, names: &[&str], width: usize) -> Result<Vec<Vec<f64>>, String> {
    let mut out: Vec<Vec<f64>> = Vec::new();
    for set in &node.attrs {
        let Ok(path) = attr::parse_path(&set.attr) else {
            continue;
        };
        let [segment] = path.as_slice() else {
            continue;
        };
        if !names.contains(&segment.name) {
            continue;
        }
        let Some((a, b)) = segment.index.range() else {
            continue;
        };
        let values =
            attr::numbers(set).map_err(|e| format!("line {}: .{}: {e}", set.line, set.attr))?;
        let count = u64::from(b - a) + 1;
        if u64::from(b) + 1 > MAX_ELEMENTS || values.len() as u64 != count * width as u64 {
            return Err(format!(
                "line {}: .{} holds {} values for {count} elements of {width}",
                set.line,
                set.attr,
                values.len()
            ));
        }
        if out.len() <= b as usize {
            out.resize(b as usize + 1, Vec::new());
        }
        for (k, chunk) in values.chunks_exact(width).enumerate() {
            out[a as usize + k] = chunk.to_vec();
        }
    }
    Ok(out)
}

/// The faces of `.fc` records as edge lists.
fn faces(node: &RawNode) -> Result<Vec<Vec<i64>>, String> {
    let mut out = Vec::new();
    for set in node.attrs.iter().filter(|s| {
        attr::parse_path(&s.attr)
            .is_ok_and(|p| matches!(p.as_slice(), [s] if s.name == "fc" || s.name == "face"))
    }) {
        let mut it = set.values.iter().peekable();
        while let Some(v) = it.next() {
            let word = v.text().unwrap_or_default();
            let mut count = || {
                it.next()
                    .and_then(Value::number)
                    .filter(|n| *n >= 0.0 && n.fract() == 0.0 && *n < 1e6)
                    .map(|n| n as usize)
                    .ok_or_else(|| {
                        format!(
                            "line {}: .{}: `{word}` without its count",
                            set.line, set.attr
                        )
                    })
            };
            // `mu` and `mc` lead with a set index before their count
            let mut n = count()?;
            if word == "mu" || word == "mc" {
                n = count()?;
            }
            let mut list = Vec::with_capacity(n.min(64));
            for _ in 0..n {
                let e = it
                    .next()
                    .and_then(Value::number)
                    .filter(|e| e.fract() == 0.0)
                    .ok_or_else(|| {
                        format!("line {}: .{}: `{word}` is short", set.line, set.attr)
                    })?;
                list.push(e as i64);
            }
            // holes (`h`), UVs (`mu`), colours (`mc`): not read
            if word == "f" {
                out.push(list);
            }
        }
    }
    Ok(out)
}

impl Extractor<'_> {
    /// A `mesh` node: its polygons triangulated, in world space, with its material.
    pub(super) fn mesh(&mut self, index: usize, node: &RawNode) -> Result<MayaMesh, String> {
        let (world, visible) = self.world(node, node.parent);
        let visible = visible
            && !node
                .attrs
                .iter()
                .any(|s| s.attr == "v" && s.values.first().and_then(Value::number) == Some(0.0));
        let mut positions: Vec<Vec3> = elements(node, &["vt", "vrts"], 3)?
            .into_iter()
            .map(|v| match v.as_slice() {
                [x, y, z] => Vec3::new(*x as f32, *y as f32, *z as f32),
                _ => Vec3::ZERO,
            })
            .collect();
        for (i, t) in elements(node, &["pt", "pnts"], 3)?.into_iter().enumerate() {
            if let ([x, y, z], Some(p)) = (t.as_slice(), positions.get_mut(i)) {
                *p += Vec3::new(*x as f32, *y as f32, *z as f32);
            }
        }
        let edges = elements(node, &["ed", "edge"], 3)?;
        // each face's shading group: its object group's, else the shape's (None: lambert1)
        let (whole, groups) = self.shading_groups(index);
        let lists = component_lists(node)?;
        // each face as its corners: (vertex, the edge to the next corner)
        let mut rings: Vec<Vec<(u32, usize)>> = Vec::new();
        for (f, face) in faces(node)?.iter().enumerate() {
            let mut ring = Vec::with_capacity(face.len());
            for &e in face {
                let (edge, backwards) = if e < 0 { (-e - 1, true) } else { (e, false) };
                let Some((i, [a, b, _])) = usize::try_from(edge).ok().and_then(|i| {
                    let v = edges.get(i)?;
                    Some((i, <[f64; 3]>::try_from(v.as_slice()).ok()?))
                }) else {
                    return Err(format!(
                        "{}: face {f} names edge {edge}, which is not there",
                        node.name
                    ));
                };
                let v = if backwards { b } else { a };
                if !(v >= 0.0 && (v as usize) < positions.len()) {
                    return Err(format!(
                        "{}: edge {edge} names vertex {v} of {}",
                        node.name,
                        positions.len()
                    ));
                }
                ring.push((v as u32, i));
            }
            rings.push(ring);
        }
        let (corners, hard) = smoothing_groups(&rings, &edges, &positions);
        let mut parts: Vec<(Option<usize>, Vec<[u32; 3]>)> = Vec::new();
        for (f, ring) in rings.iter().enumerate() {
            let group = groups
                .iter()
                .find(|(k, _)| lists.get(k).is_some_and(|faces| faces.contains(f)))
                .map_or(whole, |&(_, g)| Some(g));
            let part = match parts.iter().position(|p| p.0 == group) {
                Some(i) => i,
                None => {
                    parts.push((group, Vec::new()));
                    parts.len() - 1
                }
            };
            let c = &corners.index[f];
            for k in 1..ring.len().saturating_sub(1) {
                parts[part].1.push([c[0], c[k], c[k + 1]]);
            }
        }
        if parts.is_empty() {
            parts.push((whole, Vec::new()));
        }
        // groups that come to one material (a shading group without a shader is lambert1, as
        // unassigned faces are) are one mesh
        let mut by_material: Vec<(Material, Vec<[u32; 3]>)> = Vec::new();
        for (group, triangles) in parts {
            let material = self.material_of(group);
            match by_material.iter_mut().find(|(m, _)| *m == material) {
                Some((_, t)) => t.extend(triangles),
                None => by_material.push((material, triangles)),
            }
        }
        let several = by_material.len() > 1;
        let mut meshes = Vec::new();
        for (material, triangles) in by_material {
            let name = if several {
                format!("{}:{}", node.name, material.name)
            } else {
                node.name.clone()
            };
            let mut mesh = Mesh::new(
                name,
                corners.positions.clone(),
                Some(corners.normals.clone()),
                triangles,
                material,
            )?;
            mesh.casts_shadows = flag(node, &["csh", "castsShadows"]);
            mesh.receives_shadows = flag(node, &["rcsh", "receiveShadows"]);
            meshes.push(mesh.transformed(world));
        }
        let triangles: usize = meshes.iter().map(|m| m.triangles.len()).sum();
        let materials: Vec<String> = meshes
            .iter()
            .map(|m| format!("`{}`", m.material.name))
            .collect();
        self.push(
            node,
            node.line,
            "(mesh)",
            Status::Read,
            format!(
                "{triangles} triangles, material{} {}{}",
                if several { "s" } else { "" },
                materials.join(", "),
                if hard {
                    ", faceted (every edge hard)"
                } else {
                    ""
                }
            ),
        );
        Ok(MayaMesh {
            name: node.name.clone(),
            transform: self.parent_name(node),
            parts: meshes,
            visible,
        })
    }

    /// The shading groups shape `index` connects to: the whole shape's (`instObjGroups[0]`)
    /// and each object group's (`instObjGroups[0].objectGroups[k]`, by k).
    fn shading_groups(&self, index: usize) -> (Option<usize>, Vec<(u32, usize)>) {
        let raw = self.raw;
        let mut whole = None;
        let mut groups = Vec::new();
        for l in self.links {
            let Some(d) = l.destination.filter(|&d| {
                l.source == Some(index)
                    && raw
                        .nodes
                        .get(d)
                        .is_some_and(|n| n.type_name == "shadingEngine")
            }) else {
                continue;
            };
            let Ok(path) = attr::parse_path(&l.source_attr) else {
                continue;
            };
            match path.as_slice() {
                [iog] if is_iog(iog.name) => {
                    whole.get_or_insert(d);
                }
                [iog, og] if is_iog(iog.name) && is_og(og.name) => {
                    if let attr::Index::One(k) = og.index {
                        groups.push((k, d));
                    }
                }
                _ => {}
            }
        }
        (whole, groups)
    }

    /// The material of shading group `group` (its surfaceShader), or Maya's default lambert1.
    fn material_of(&self, group: Option<usize>) -> Material {
        let raw = self.raw;
        let shader = group.and_then(|g| {
            self.incoming.get(g)?.iter().find_map(|&k| {
                let l = &self.links[k];
                (l.destination_attr == "ss" || l.destination_attr == "surfaceShader")
                    .then_some(l.source)
                    .flatten()
            })
        });
        match shader.and_then(|s| raw.nodes.get(s)) {
            Some(n) => maya_material(n),
            None => Material::default(),
        }
    }
}

/// A boolean shape attribute that is on unless the file sets it off (castsShadows,
/// receiveShadows).
fn flag(node: &RawNode, names: &[&str]) -> bool {
    node.attrs
        .iter()
        .rev()
        .find(|s| names.contains(&s.attr.as_str()))
        .and_then(|s| attr::boolean(s).ok())
        .unwrap_or(true)
}

fn is_iog(name: &str) -> bool {
    name == "iog" || name == "instObjGroups"
}

fn is_og(name: &str) -> bool {
    name == "og" || name == "objectGroups"
}

/// Faces named by a component list: `f[i]`, `f[a:b]`, `f[*]` (every face).
#[derive(Clone, Debug, Default)]
struct FaceSet(Vec<(usize, usize)>);

impl FaceSet {
    fn contains(&self, f: usize) -> bool {
        self.0.iter().any(|&(a, b)| a <= f && f <= b)
    }
}

/// The faces each object group of instance 0 holds (`.iog[0].og[k].gcl`, a `componentList`:
/// its count, then `f[…]` strings; other components are not faces), by k.
fn component_lists(node: &RawNode) -> Result<std::collections::HashMap<u32, FaceSet>, String> {
    let mut out = std::collections::HashMap::new();
    for set in &node.attrs {
        let Ok(path) = attr::parse_path(&set.attr) else {
            continue;
        };
        let [iog, og, list] = path.as_slice() else {
            continue;
        };
        let instance_0 = matches!(iog.index, attr::Index::One(0) | attr::Index::None);
        if !(is_iog(iog.name) && instance_0 && is_og(og.name))
            || !(list.name == "gcl" || list.name == "objectGrpCompList")
        {
            continue;
        }
        let attr::Index::One(k) = og.index else {
            continue;
        };
        let mut faces = FaceSet::default();
        for word in set.values.iter().filter_map(Value::text) {
            let Some(inner) = word.strip_prefix("f[").and_then(|w| w.strip_suffix(']')) else {
                continue;
            };
            let bad = || {
                format!(
                    "line {}: .{}: `{word}` is not a face range",
                    set.line, set.attr
                )
            };
            let range = if inner == "*" {
                (0, usize::MAX)
            } else if let Some((a, b)) = inner.split_once(':') {
                let a: usize = a.parse().map_err(|_| bad())?;
                let b: usize = b.parse().map_err(|_| bad())?;
                (a, b)
            } else {
                let i: usize = inner.parse().map_err(|_| bad())?;
                (i, i)
            };
            faces.0.push(range);
        }
        out.insert(k, faces);
    }
    Ok(out)
}

/// A mesh's vertices split along its hard edges: one output vertex per vertex and smoothing
/// group (the corners around a vertex joined across its smooth edges), its normal the
/// area-weighted mean of its faces' (Newell's normal of each polygon); each face's corners as
/// output vertices.
struct Corners {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    index: Vec<Vec<u32>>,
}

/// The corners of `rings` grouped across smooth edges (`edges[e][2]` ≠ 0), and whether every
/// edge is hard.
fn smoothing_groups(
    rings: &[Vec<(u32, usize)>],
    edges: &[Vec<f64>],
    positions: &[Vec3],
) -> (Corners, bool) {
    let offsets: Vec<usize> = rings
        .iter()
        .scan(0, |n, r| {
            let o = *n;
            *n += r.len();
            Some(o)
        })
        .collect();
    let total: usize = rings.iter().map(Vec::len).sum();
    let mut parent: Vec<usize> = (0..total).collect();
    fn root(parent: &mut [usize], mut c: usize) -> usize {
        while parent[c] != c {
            parent[c] = parent[parent[c]];
            c = parent[c];
        }
        c
    }
    // the corners on each side of every edge: (corner at the edge's start, at its end)
    let mut uses: std::collections::HashMap<usize, Vec<(usize, usize)>> = Default::default();
    for (f, ring) in rings.iter().enumerate() {
        for (k, &(_, e)) in ring.iter().enumerate() {
            let next = (k + 1) % ring.len();
            uses.entry(e)
                .or_default()
                .push((offsets[f] + k, offsets[f] + next));
        }
    }
    let vertex = |c: usize| {
        let f = offsets.partition_point(|&o| o <= c) - 1;
        rings[f][c - offsets[f]].0
    };
    let mut hard = true;
    for (e, sides) in &uses {
        let smooth = edges
            .get(*e)
            .and_then(|v| v.get(2))
            .is_some_and(|&s| s != 0.0);
        hard &= !smooth;
        if !smooth {
            continue;
        }
        let (a0, b0) = sides[0];
        for &(a, b) in &sides[1..] {
            // the same vertex on both sides: faces wind opposite ways across a shared edge
            for (x, y) in [(a0, a), (a0, b), (b0, a), (b0, b)] {
                if vertex(x) == vertex(y) {
                    let (rx, ry) = (root(&mut parent, x), root(&mut parent, y));
                    parent[rx] = ry;
                }
            }
        }
    }
    // Newell's normal of each face (its length twice the area)
    let face_normal: Vec<Vec3> = rings
        .iter()
        .map(|ring| {
            let mut n = Vec3::ZERO;
            for (k, &(v, _)) in ring.iter().enumerate() {
                let p = positions[v as usize];
                let q = positions[ring[(k + 1) % ring.len()].0 as usize];
                n += Vec3::new(
                    (p.y - q.y) * (p.z + q.z),
                    (p.z - q.z) * (p.x + q.x),
                    (p.x - q.x) * (p.y + q.y),
                );
            }
            n
        })
        .collect();
    let mut out = Corners {
        positions: Vec::new(),
        normals: Vec::new(),
        index: rings.iter().map(|r| vec![0; r.len()]).collect(),
    };
    let mut made: std::collections::HashMap<usize, u32> = Default::default();
    for (f, ring) in rings.iter().enumerate() {
        for (k, &(v, _)) in ring.iter().enumerate() {
            let r = root(&mut parent, offsets[f] + k);
            let i = *made.entry(r).or_insert_with(|| {
                out.positions.push(positions[v as usize]);
                out.normals.push(Vec3::ZERO);
                out.positions.len() as u32 - 1
            });
            out.normals[i as usize] += face_normal[f];
            out.index[f][k] = i;
        }
    }
    (out, hard)
}

/// A Maya surface material on nimbus's model (docs/shading.md §surfaces): lambert, blinn, phong,
/// phongE and surfaceShader; anything else is lambert's defaults.
fn maya_material(node: &RawNode) -> Material {
    let ty = node.type_name.as_str();
    let get = |names: &[&str]| {
        node.attrs
            .iter()
            .rev()
            .find(|s| names.contains(&s.attr.as_str()))
            .and_then(|s| attr::numbers(s).ok())
    };
    let vec3 = |names: &[&str], default: Vec3| match get(names).as_deref() {
        Some([r, g, b]) => Vec3::new(*r as f32, *g as f32, *b as f32),
        _ => default,
    };
    let scalar = |names: &[&str], default: f32| match get(names).as_deref() {
        Some([v]) => *v as f32,
        _ => default,
    };
    if ty == "surfaceShader" {
        // outColor, unlit
        return Material {
            name: node.name.clone(),
            color: Vec3::ZERO,
            diffuse: 0.0,
            emission: vec3(&["oc", "outColor"], Vec3::ZERO),
            ..Material::default()
        };
    }
    let specular_default = if matches!(ty, "blinn" | "phong" | "phongE") {
        Vec3::splat(0.5)
    } else {
        Vec3::ZERO
    };
    let shininess = match ty {
        "phong" => scalar(&["cp", "cosinePower"], 20.0),
        // eccentricity as a width: 2/e² − 2 [choice]
        "blinn" => {
            let e = scalar(&["ec", "eccentricity"], 0.3).clamp(0.03, 1.0);
            (2.0 / (e * e) - 2.0).max(0.0)
        }
        "phongE" => {
            let r = scalar(&["rfo", "roughness"], 0.5).clamp(0.03, 1.0);
            (2.0 / (r * r) - 2.0).max(0.0)
        }
        _ => 20.0,
    };
    let transparency = vec3(&["it", "transparency"], Vec3::ZERO);
    Material {
        name: node.name.clone(),
        color: vec3(&["c", "color"], Vec3::splat(0.5)),
        diffuse: scalar(&["dc", "diffuse"], 0.8),
        specular: vec3(&["sc", "specularColor"], specular_default),
        shininess,
        emission: vec3(&["ic", "incandescence"], Vec3::ZERO),
        ambient: vec3(&["ambc", "ambientColor"], Vec3::ZERO),
        transparent: transparency.max_element() > 0.0,
        ..Material::default()
    }
}
