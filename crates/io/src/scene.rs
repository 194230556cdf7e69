//! Scene loading: scene files (.toml) and grid files rendered directly (.vdb), and the
//! [`SourceLoader`] that reads the grid files a scene names.

use crate::vdb;
use glam::{DMat4, DVec3};
use nimbus_scene::scene::{
    ContainerSpec, GridNames, LoadedSource, Scene, SceneError, SceneFile, SourceLoader,
    SourceRequest,
};
use std::path::{Path, PathBuf};

/// What the command line can render, opened once and resolved per frame.
#[derive(Clone, Debug)]
pub enum Input {
    /// A scene file, or a grid file wrapped in a one-container scene.
    Scene {
        /// The scene.
        file: SceneFile,
        /// The path its relative paths resolve against.
        path: PathBuf,
    },
}

/// Settings the command line puts over the input's own.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Image size.
    pub resolution: Option<[u32; 2]>,
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Jitter seed.
    pub seed: Option<u32>,
}

/// Opens `path`: a `.toml` scene file, or a `.vdb` that becomes a one-container scene with Maya's
/// default shading (self-shadowing on), an automatically framed camera and the default key light.
pub fn open(path: &Path) -> Result<Input, SceneError> {
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("vdb") => {
            // Maya's default shading, except that the key light's shadows are on: a volume lit
            // without them renders as a flat silhouette.
            let mut container = ContainerSpec {
                name: path.file_stem().map(|s| s.to_string_lossy().into_owned()),
                file: Some(
                    path.file_name()
                        .map(PathBuf::from)
                        .unwrap_or_else(|| path.to_owned()),
                ),
                ..ContainerSpec::default()
            };
            container.shading.self_shadowing = true;
            let file = SceneFile {
                containers: vec![container],
                ..SceneFile::default()
            };
            Ok(Input::Scene {
                file,
                path: path.to_owned(),
            })
        }
        Some("toml") => Ok(Input::Scene {
            file: SceneFile::read(path)?,
            path: path.to_owned(),
        }),
        _ => Err(SceneError::Invalid {
            path: path.to_owned(),
            message:
                "unknown input kind: nimbus renders scene files (.toml) and OpenVDB files (.vdb)"
                    .into(),
        }),
    }
}

impl Input {
    /// The scene at `frame`, with `overrides` applied, grid files read through `loader`.
    pub fn resolve(
        &self,
        frame: i32,
        overrides: &Overrides,
        loader: &FileLoader,
    ) -> Result<Scene, SceneError> {
        match self {
            Input::Scene { file, path } => {
                let mut file = file.clone();
                if let Some(r) = overrides.resolution {
                    file.render.resolution = r;
                }
                if let Some(spp) = overrides.spp {
                    file.render.spp = spp;
                }
                if let Some(seed) = overrides.seed {
                    file.render.seed = seed;
                }
                file.resolve_frame(path, loader, frame)
            }
        }
    }
}

/// Reads the grid files that scene files name.
#[derive(Clone, Copy, Debug)]
pub struct FileLoader {
    /// Largest dense grid, in voxels, before loading is refused.
    pub max_dense_voxels: u64,
}

impl Default for FileLoader {
    fn default() -> Self {
        Self {
            max_dense_voxels: vdb::DEFAULT_MAX_DENSE_VOXELS,
        }
    }
}

impl SourceLoader for FileLoader {
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, String> {
        let path = request.path;
        let extension = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("vdb") => {
                load_vdb(path, request.names, self.max_dense_voxels).map_err(|e| e.to_string())
            }
            _ => Err(format!(
                "{}: unknown grid file kind (nimbus reads .vdb)",
                path.display()
            )),
        }
    }
}

fn load_vdb(
    path: &Path,
    names: &GridNames,
    max_dense_voxels: u64,
) -> Result<LoadedSource, vdb::Error> {
    let mut options = vdb::LoadOptions {
        max_dense_voxels,
        ..vdb::LoadOptions::default()
    };
    let roles = [
        (&names.density, vdb::Role::Density),
        (&names.temperature, vdb::Role::Temperature),
        (&names.fuel, vdb::Role::Fuel),
        (&names.pressure, vdb::Role::Pressure),
        (&names.velocity, vdb::Role::Velocity),
    ];
    for (name, role) in roles {
        if let Some(name) = name {
            options.names.push((name.clone(), role));
        }
    }
    let volume = vdb::load_volume(path, &options)?;
    Ok(placement(
        &volume.index_to_world,
        volume.texture_to_world(),
        volume.resolution,
        volume.grids,
    ))
}

/// The container of a dense box of `resolution` voxels: its dimensions are the box's size in world
/// lengths along each index axis, and its transform keeps whatever rotation (or shear) the grid's
/// map has.
fn placement(
    index_to_world: &DMat4,
    world_from_texture: DMat4,
    resolution: glam::UVec3,
    grids: nimbus_scene::grid::Grids,
) -> LoadedSource {
    let voxel = DVec3::new(
        index_to_world.x_axis.truncate().length(),
        index_to_world.y_axis.truncate().length(),
        index_to_world.z_axis.truncate().length(),
    );
    let dimensions = resolution.as_dvec3() * voxel;
    let texture_from_local =
        DMat4::from_translation(DVec3::splat(0.5)) * DMat4::from_scale(dimensions.recip());
    LoadedSource {
        grids,
        dimensions,
        world_from_local: world_from_texture * texture_from_local,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::UVec3;

    #[test]
    fn placement_of_the_s1_grid_is_the_unit_cube() {
        // voxel size 1/128, index (0,0,0) at −0.49609375: index_to_world = translate(−0.49609375)·scale(1/128)
        let m = DMat4::from_translation(DVec3::splat(-0.49609375))
            * DMat4::from_scale(DVec3::splat(1.0 / 128.0));
        // texture → index: c = u·128 − ½, so world = m·(u·128 − ½)
        let world_from_texture = m
            * DMat4::from_translation(DVec3::splat(-0.5))
            * DMat4::from_scale(DVec3::splat(128.0));
        let s = placement(
            &m,
            world_from_texture,
            UVec3::splat(128),
            Default::default(),
        );
        assert!((s.dimensions - DVec3::ONE).length() < 1e-12);
        // local origin at the world origin, no rotation
        assert!(
            s.world_from_local.abs_diff_eq(DMat4::IDENTITY, 1e-12),
            "{}",
            s.world_from_local
        );
    }

    #[test]
    fn unknown_input_kind_is_an_error() {
        let e = open(Path::new("x.obj")).unwrap_err().to_string();
        assert!(e.contains("x.obj") && e.contains(".vdb"), "{e}");
    }
}
