//! Wavefront OBJ (`.obj` with its `.mtl`) through `tobj`: objects and groups, n-gons, `vt`, and
//! the material library's Kd, Ks, Ns, Ke, `map_Kd` and `d`.

use super::{Loaded, Textures};
use glam::{Vec2, Vec3};
use nimbus_scene::mesh::{ColorMap, Material, Mesh, Wrap};
use std::path::Path;

/// The meshes of the OBJ `bytes`, the contents of `path` (its `.mtl` read beside it).
pub(super) fn read(path: &Path, bytes: &[u8]) -> Result<Loaded, String> {
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let base = path.parent().unwrap_or(Path::new("."));
    let (models, materials) =
        tobj::load_obj_buf(&mut std::io::Cursor::new(bytes), &options, |mtl| {
            tobj::load_mtl(base.join(mtl))
        })
        .map_err(|e| format!("not a valid OBJ file: {e}"))?;
    let mut warnings = Vec::new();
    let mut textures = Textures::default();
    let materials: Vec<Material> = match materials {
        Ok(m) => m
            .iter()
            .map(|m| obj_material(m, base, &mut textures, &mut warnings))
            .collect(),
        Err(e) => {
            warnings.push(format!(
                "{}: its material library could not be read ({e}); drawn with the default material",
                path.display()
            ));
            Vec::new()
        }
    };
    let mut meshes = Vec::new();
    for model in models {
        let m = &model.mesh;
        if m.indices.is_empty() {
            continue;
        }
        let positions: Vec<Vec3> = m
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let normals = (m.normals.len() == m.positions.len()).then(|| {
            m.normals
                .chunks_exact(3)
                .map(|n| Vec3::new(n[0], n[1], n[2]))
                .collect()
        });
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let material = m
            .material_id
            .and_then(|i| materials.get(i).cloned())
            .unwrap_or_default();
        if material.transparent {
            warnings.push(format!(
                "{}: material `{}` is transparent (d < 1); drawn opaque",
                path.display(),
                material.name
            ));
        }
        let mut mesh = Mesh::new(model.name.clone(), positions, normals, triangles, material)?;
        if m.texcoords.len() / 2 == mesh.positions.len() {
            // OBJ's v runs up the image, glTF's (nimbus's) down it
            let uvs = m
                .texcoords
                .chunks_exact(2)
                .map(|t| Vec2::new(t[0], 1.0 - t[1]))
                .collect();
            mesh = mesh.with_uvs(uvs)?;
        }
        meshes.push(mesh);
    }
    Ok(Loaded { meshes, warnings })
}

/// An MTL material: Kd, Ks, Ns, Ke, `map_Kd` (its file beside the OBJ, bilinear, repeating),
/// `d` < 1 as transparent.
fn obj_material(
    m: &tobj::Material,
    base: &Path,
    textures: &mut Textures,
    warnings: &mut Vec<String>,
) -> Material {
    // map_Kd's options (`-s 1 1 1`, `-clamp on`, …) come before the file name
    let color_map = m
        .diffuse_texture
        .as_deref()
        .and_then(|t| t.split_whitespace().last())
        .and_then(|file| {
            let path = base.join(file.replace('\\', "/"));
            let name = path.display().to_string();
            textures.get(name, warnings, || {
                std::fs::read(&path).map_err(|e| e.to_string())
            })
        })
        .map(|texture| ColorMap {
            texture,
            wrap: [Wrap::Repeat; 2],
            nearest: false,
        });
    let v = |c: Option<[f32; 3]>, or: Vec3| c.map_or(or, Vec3::from);
    let d = Material::default();
    Material {
        name: m.name.clone(),
        color: v(m.diffuse, d.color),
        diffuse: 1.0,
        specular: v(m.specular, Vec3::ZERO),
        shininess: m.shininess.unwrap_or(d.shininess),
        emission: m
            .unknown_param
            .get("Ke")
            .and_then(|s| parse3(s))
            .unwrap_or(Vec3::ZERO),
        ambient: Vec3::ZERO,
        transparent: m.dissolve.is_some_and(|d| d < 1.0),
        color_map,
        ..Material::default()
    }
}

fn parse3(s: &str) -> Option<Vec3> {
    let v: Vec<f32> = s
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()
        .ok()?;
    (v.len() == 3).then(|| Vec3::new(v[0], v[1], v[2]))
}
