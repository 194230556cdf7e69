//! Polygon meshes (`mesh` nodes) and the Maya materials assigned to them through shading groups.
//!
//! A mesh's vertices are `.vt` (plus the `.pt` tweaks), its edges `.ed` (two vertices and a
//! smoothing flag each) and its faces `.fc` (`polyFaces`: `f n e₀ … eₙ₋₁`, an edge −(e + 1) taken
//! backwards); faces are triangulated as fans. The material is the `surfaceShader` of the
//! `shadingEngine` the shape's `instObjGroups` connect to.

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
    /// In world space, with its material.
    pub mesh: Mesh,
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
            let n = it
                .next()
                .and_then(Value::number)
                .filter(|n| *n >= 0.0 && n.fract() == 0.0 && *n < 1e6)
                .ok_or_else(|| {
                    format!(
                        "line {}: .{}: `{word}` without its count",
                        set.line, set.attr
                    )
                })? as usize;
            // `mu` and `mc` lead with a set index before their count
            let n = if word == "mu" || word == "mc" {
                it.next()
                    .and_then(Value::number)
                    .filter(|n| *n >= 0.0 && n.fract() == 0.0 && *n < 1e6)
                    .ok_or_else(|| {
                        format!(
                            "line {}: .{}: `{word}` without its count",
                            set.line, set.attr
                        )
                    })? as usize
            } else {
                n
            };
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
        let mut triangles = Vec::new();
        let mut hard = true;
        for (f, face) in faces(node)?.iter().enumerate() {
            let mut ring = Vec::with_capacity(face.len());
            for &e in face {
                let (edge, backwards) = if e < 0 { (-e - 1, true) } else { (e, false) };
                let Some([a, b, smooth]) = usize::try_from(edge)
                    .ok()
                    .and_then(|i| edges.get(i))
                    .and_then(|v| <[f64; 3]>::try_from(v.as_slice()).ok())
                else {
                    return Err(format!(
                        "{}: face {f} names edge {edge}, which is not there",
                        node.name
                    ));
                };
                hard &= smooth == 0.0;
                ring.push(if backwards { b } else { a } as u32);
            }
            for k in 1..ring.len().saturating_sub(1) {
                triangles.push([ring[0], ring[k], ring[k + 1]]);
            }
        }
        let material = self.material_of(index);
        let mut mesh = Mesh::new(node.name.clone(), positions, None, triangles, material)?;
        if hard {
            mesh = faceted(mesh)?;
        }
        let mesh = mesh.transformed(world);
        self.push(
            node,
            node.line,
            "(mesh)",
            Status::Read,
            format!(
                "{} triangles, material `{}`{}",
                mesh.triangles.len(),
                mesh.material.name,
                if hard {
                    ", faceted (every edge hard)"
                } else {
                    ""
                }
            ),
        );
        Ok(MayaMesh {
            name: node.name.clone(),
            mesh,
            visible,
        })
    }

    /// The material of the shading group shape `index`'s instObjGroups connect to (its first,
    /// where faces go to several), or Maya's default lambert1.
    fn material_of(&self, index: usize) -> Material {
        let raw = self.raw;
        let group = self.links.iter().find_map(|l| {
            (l.source == Some(index)
                && (l.source_attr.starts_with("iog") || l.source_attr.starts_with("instObjGroups")))
            .then_some(l.destination)
            .flatten()
            .filter(|&d| {
                raw.nodes
                    .get(d)
                    .is_some_and(|n| n.type_name == "shadingEngine")
            })
        });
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

/// Every triangle with its own three vertices, so the computed normals are the faces'.
fn faceted(mesh: Mesh) -> Result<Mesh, String> {
    let mut positions = Vec::with_capacity(mesh.triangles.len() * 3);
    let mut triangles = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let base = positions.len() as u32;
        positions.extend(t.map(|i| mesh.positions[i as usize]));
        triangles.push([base, base + 1, base + 2]);
    }
    Mesh::new(mesh.name, positions, None, triangles, mesh.material)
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
