//! Mesh files: glTF 2.0 (`.gltf` with its buffers, `.glb`) through the `gltf` crate, and
//! Wavefront OBJ (`.obj` with its `.mtl`) through `tobj`, read into nimbus meshes in the file's
//! own space (a glTF node hierarchy applied). Every size a file declares is checked against the
//! bytes it has before anything is read from them; each error names the file.

mod gltf_mesh;
mod obj_mesh;

pub use gltf_mesh::gltf_camera;

use nimbus_scene::mesh::{Mesh, Texture};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A mesh file that could not be read: the file and why.
#[derive(Debug, thiserror::Error)]
#[error("{}: {message}", .path.display())]
pub struct Error {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// The meshes a file holds, and what it asks for that is not drawn (transparency, …).
#[derive(Clone, Debug, Default)]
pub struct Loaded {
    /// The meshes, in the file's space.
    pub meshes: Vec<Mesh>,
    /// What is drawn differently from what the file asks, one line each.
    pub warnings: Vec<String>,
}

/// Reads every mesh of `path` (by its extension: `.gltf`, `.glb`, `.obj`).
pub fn read(path: &Path) -> Result<Loaded, Error> {
    let bytes = std::fs::read(path).map_err(|e| Error {
        path: path.to_owned(),
        message: format!("cannot read the file: {e}"),
    })?;
    parse(path, &bytes)
}

/// The meshes of `bytes`, the contents of `path` (its extension says the format; the files it
/// names, buffers and material libraries, are read beside it).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Loaded, Error> {
    let fail = |message: String| Error {
        path: path.to_owned(),
        message,
    };
    let loaded = match crate::scene::extension(path).as_deref() {
        Some("gltf" | "glb") => gltf_mesh::read(path, bytes).map_err(fail)?,
        Some("obj") => obj_mesh::read(path, bytes).map_err(fail)?,
        _ => {
            return Err(fail(
                "not a mesh file (nimbus reads .gltf, .glb and .obj)".into(),
            ));
        }
    };
    if loaded.meshes.iter().all(|m| m.triangles.is_empty()) {
        return Err(fail("holds no triangles".into()));
    }
    Ok(loaded)
}

/// Whether `path` names a mesh file nimbus reads.
pub fn is_mesh_file(path: &Path) -> bool {
    matches!(
        crate::scene::extension(path).as_deref(),
        Some("gltf" | "glb" | "obj")
    )
}

/// The textures a file's materials name, each decoded once.
#[derive(Default)]
pub(super) struct Textures(std::collections::HashMap<String, Option<Arc<Texture>>>);

impl Textures {
    /// The texture called `name`, from the bytes `load` finds, or None with a warning: a missing
    /// or bad texture draws the material's own colour, as Maya and glTF viewers do **[choice]**.
    pub(super) fn get(
        &mut self,
        name: String,
        warnings: &mut Vec<String>,
        load: impl FnOnce() -> Result<Vec<u8>, String>,
    ) -> Option<Arc<Texture>> {
        self.0
            .entry(name)
            .or_insert_with_key(|name| {
                let texture = load().and_then(|bytes| crate::texture::decode(name, &bytes));
                texture
                    .map(Arc::new)
                    .map_err(|e| warnings.push(format!("{name}: {e}; drawn without this texture")))
                    .ok()
            })
            .clone()
    }
}
