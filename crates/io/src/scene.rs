//! Scene loading: scene files (.toml) and grid files rendered directly (.vdb), and the
//! [`SourceLoader`] that reads the grid files a scene names.

use crate::maya_ascii::{self, Contents, MayaScene};
use crate::{ncache, vdb};
use glam::{DMat4, DVec3};
use nimbus_scene::fluid::Container;
use nimbus_scene::mesh::Mesh;
use nimbus_scene::scene::{
    ContainerSpec, GridNames, LoadedSource, RenderSettings, Scene, SceneError, SceneFile,
    SourceError, SourceLoader, SourceRequest,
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
    /// A Maya ASCII scene: its fluids, lights and cameras.
    Maya {
        /// The scene at the file's current time.
        scene: MayaScene,
        /// The file's text, parsed again for frames at other times (animation curves).
        text: String,
    },
}

/// The lower-case extension of `path`.
pub fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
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
    /// The camera to render through (Maya scenes: a camera shape or transform name).
    pub camera: Option<String>,
}

/// A grid file (`.vdb`, or a Maya nCache `.xml` read at the rendered frame) as a one-container
/// scene with Maya's default shading, an automatically framed camera and the default key light.
/// Self-shadowing is on, unlike Maya's default: a volume lit without it renders as a flat
/// silhouette.
impl Overrides {
    /// Puts the size, samples and seed given into a scene file's `[render]`.
    pub fn apply(&self, render: &mut nimbus_scene::scene::RenderSpec) {
        if let Some(r) = self.resolution {
            render.resolution = r;
        }
        if let Some(spp) = self.spp {
            render.spp = spp;
        }
        if let Some(seed) = self.seed {
            render.seed = seed;
        }
    }
}

fn grid_file_scene(path: &Path) -> Input {
    let mut container = ContainerSpec {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()),
        file: Some(file_name(path)),
        ..ContainerSpec::default()
    };
    container.shading.self_shadowing = true;
    let file = SceneFile {
        containers: vec![container],
        ..SceneFile::default()
    };
    Input::Scene {
        file,
        path: path.to_owned(),
    }
}

/// `path`'s file name, as a scene wrapped around the file names it (relative to the file's folder).
fn file_name(path: &Path) -> PathBuf {
    path.file_name()
        .map(PathBuf::from)
        .unwrap_or_else(|| path.to_owned())
}

/// A mesh file as a scene of its meshes, seen through the file's own camera (glTF) or framed by
/// the camera like a grid file; a glTF camera's aspect ratio sets the image width.
fn mesh_file_scene(path: &Path) -> Input {
    let mesh = nimbus_scene::scene::MeshSpec {
        file: Some(file_name(path)),
        ..Default::default()
    };
    let mut file = SceneFile {
        meshes: vec![mesh],
        ..SceneFile::default()
    };
    if let Some((camera, aspect)) = crate::mesh::gltf_camera(path) {
        file.camera = camera;
        if let Some(aspect) = aspect {
            let height = file.render.resolution[1];
            file.render.resolution[0] = ((f64::from(height) * aspect).round() as u32).max(1);
        }
    }
    Input::Scene {
        file,
        path: path.to_owned(),
    }
}

/// Opens `path`: a `.toml` scene file, a `.ma` Maya scene, a grid file (`.vdb`, `.xml`) as a
/// one-container scene, or a mesh file (`.gltf`, `.glb`, `.obj`) as a scene of its meshes.
pub fn open(path: &Path) -> Result<Input, SceneError> {
    match extension(path).as_deref() {
        Some("vdb" | "xml") => Ok(grid_file_scene(path)),
        Some("gltf" | "glb" | "obj") => Ok(mesh_file_scene(path)),
        Some("ma") => {
            let invalid = |message: String| SceneError::Invalid {
                path: path.to_owned(),
                message,
            };
            let bytes = std::fs::read(path).map_err(|e| invalid(e.to_string()))?;
            let text = String::from_utf8_lossy(&bytes).into_owned();
            let scene = maya_ascii::parse(path, &text).map_err(|e| invalid(e.to_string()))?;
            Ok(Input::Maya { scene, text })
        }
        Some("toml") => Ok(Input::Scene {
            file: SceneFile::read(path)?,
            path: path.to_owned(),
        }),
        // formats an artist has that nimbus does not read (yet): say which, and what it reads
        Some("nvdb") => Err(SceneError::Invalid {
            path: path.to_owned(),
            message: "a NanoVDB file: nimbus does not read NanoVDB yet; convert it to OpenVDB \
                      (.vdb), which it reads"
                .into(),
        }),
        Some("mb") => Err(SceneError::Invalid {
            path: path.to_owned(),
            message: "a Maya binary scene: nimbus reads Maya ASCII; save it as .ma".into(),
        }),
        _ => Err(SceneError::Invalid {
            path: path.to_owned(),
            message:
                "unknown input kind: nimbus renders scene files (.toml), OpenVDB files (.vdb), \
                 Maya nCaches (.xml), Maya ASCII scenes (.ma) and meshes (.gltf, .glb, .obj)"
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
                overrides.apply(&mut file.render);
                if overrides.camera.is_some() {
                    return Err(SceneError::Invalid {
                        path: path.clone(),
                        message: "--camera picks a camera of a Maya scene (.ma); a scene file has one `[camera]`".into(),
                    });
                }
                file.resolve_frame(path, loader, frame)
            }
            Input::Maya { scene, text } => {
                if f64::from(frame) == scene.current_time {
                    return maya_scene(scene, frame, overrides);
                }
                let at = maya_ascii::parse_at(&scene.path, text, Some(f64::from(frame))).map_err(
                    |e| SceneError::Invalid {
                        path: scene.path.clone(),
                        message: e.to_string(),
                    },
                )?;
                maya_scene(&at, frame, overrides)
            }
        }
    }

    /// The frame rendered when none is asked for: a Maya scene's current time, else 1.
    pub fn default_frame(&self) -> i32 {
        match self {
            Input::Maya { scene, .. } => scene.current_time.round() as i32,
            Input::Scene { .. } => 1,
        }
    }

    /// What the user should know before rendering (fluids that will render empty, ...).
    pub fn warnings(&self) -> Vec<String> {
        match self {
            Input::Scene { .. } => Vec::new(),
            Input::Maya { scene: maya, .. } => {
                let mut warnings: Vec<String> = maya
                    .fluids
                    .iter()
                    .filter_map(|f| match &f.contents {
                        Contents::Empty { reason } => Some(format!(
                            "{}: fluid `{}` renders empty: {reason}",
                            maya.path.display(),
                            f.name
                        )),
                        _ => None,
                    })
                    .collect();
                if !maya.fluids.iter().any(|f| f.visible) && !maya.meshes.iter().any(|m| m.visible)
                {
                    warnings.push(format!(
                        "{}: the scene holds no visible fluid or polygon mesh, the only things \
                         nimbus renders from it; the image is the background",
                        maya.path.display()
                    ));
                }
                warnings
            }
        }
    }
}

/// The scene a Maya ASCII file describes at `frame`: every visible fluid with its shading,
/// transform and contents (its nCache at that frame, or the values and gradients in the file),
/// every visible light (a key light when there is none, as Maya renders), and the render camera
/// (or `overrides.camera`; framed automatically when the file has no camera).
fn maya_scene(maya: &MayaScene, frame: i32, overrides: &Overrides) -> Result<Scene, SceneError> {
    let path = &maya.path;
    let invalid = |message: String| SceneError::Invalid {
        path: path.clone(),
        message,
    };
    let mut containers = Vec::new();
    for fluid in maya.fluids.iter().filter(|f| f.visible) {
        let fail = |message: String| SceneError::Source {
            path: path.clone(),
            container: fluid.name.clone(),
            error: message.into(),
        };
        let mut world_from_local = fluid.world_from_local;
        let grids = match &fluid.contents {
            Contents::Cache(cache) => {
                let description = ncache::read_description(&cache.xml).map_err(|e| {
                    fail(format!(
                        "the cacheFile node `{}` names {}: {e}",
                        cache.node,
                        cache.xml.display()
                    ))
                })?;
                let cached = description
                    .read_fluid(&cache.channel_prefix, f64::from(frame))
                    .map_err(|e| fail(e.to_string()))?;
                world_from_local *= DMat4::from_translation(cached.offset.as_dvec3());
                cached.grids
            }
            Contents::Static { .. } => maya_ascii::contents_grids(fluid).ok_or_else(|| {
                fail(format!(
                    "its {:?} voxels are too many to build",
                    fluid.resolution
                ))
            })?,
            // reported by `Input::warnings`
            Contents::Empty { .. } => continue,
        };
        let resolution = grids
            .resolution()
            .unwrap_or_else(|| glam::UVec3::from(fluid.resolution).max(glam::UVec3::ONE));
        containers.push(Container {
            name: fluid.name.clone(),
            resolution,
            grids: std::sync::Arc::new(grids),
            dimensions: DVec3::from(fluid.dimensions),
            world_from_local,
            shading: fluid.shading.clone(),
            unlit_by: Vec::new(),
        });
    }
    let mut render = RenderSettings::default();
    if let Some([w, h]) = overrides.resolution {
        (render.width, render.height) = (w, h);
    }
    render.spp = overrides.spp.unwrap_or(1);
    render.seed = overrides.seed.unwrap_or(0);
    render.frame = frame;
    let aspect = f64::from(render.width) / f64::from(render.height);
    let meshes: Vec<_> = maya
        .meshes
        .iter()
        .filter(|m| m.visible)
        .flat_map(|m| m.parts.iter().cloned())
        .collect();
    let chosen = match &overrides.camera {
        Some(name) => maya
            .cameras
            .iter()
            .find(|c| c.name == *name || c.transform == *name),
        None => maya.camera(),
    };
    // the render camera's backgroundColor is the render's background
    if let Some(c) = chosen {
        render.background = c.background;
    }
    let camera = match &overrides.camera {
        Some(name) => {
            let found = chosen;
            found.map(|c| c.camera.clone()).ok_or_else(|| {
                let names: Vec<&str> = maya.cameras.iter().map(|c| c.transform.as_str()).collect();
                invalid(format!(
                    "no camera `{name}`; the scene has: {}",
                    names.join(", ")
                ))
            })?
        }
        None => match maya.camera() {
            Some(c) => c.camera.clone(),
            None => {
                let mut camera = nimbus_scene::camera::Camera::default();
                camera.world_from_view = nimbus_scene::scene::frame_containers(
                    &mut camera,
                    &containers,
                    &meshes,
                    aspect,
                );
                camera
            }
        },
    };
    let visible_lights: Vec<&maya_ascii::MayaLight> =
        maya.lights.iter().filter(|l| l.visible).collect();
    let mut lights: Vec<_> = visible_lights.iter().map(|l| l.light).collect();
    if lights.is_empty() {
        lights.push(nimbus_scene::scene::key_light(&camera));
    }
    // Maya's light linking: what each light does not light gets its index
    let mut meshes = meshes;
    let owners: Vec<&str> = maya
        .meshes
        .iter()
        .filter(|m| m.visible)
        .flat_map(|m| m.parts.iter().map(|_| m.name.as_str()))
        .collect();
    for (j, l) in visible_lights.iter().enumerate() {
        for c in containers
            .iter_mut()
            .filter(|c| l.unlinked.contains(&c.name))
        {
            c.unlit_by.push(j);
        }
        for (m, owner) in meshes.iter_mut().zip(&owners) {
            if l.unlinked.iter().any(|u| u == owner) {
                m.unlit_by.push(j);
            }
        }
    }
    let warnings = meshes
        .iter()
        .filter(|m| m.material.transparent)
        .map(|m| {
            format!(
                "{}: mesh `{}`: material `{}` is transparent; drawn opaque",
                path.display(),
                m.name,
                m.material.name
            )
        })
        .collect();
    Ok(Scene {
        containers,
        meshes,
        lights,
        camera,
        render,
        warnings,
    })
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
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, SourceError> {
        let path = request.path;
        match extension(path).as_deref() {
            Some("vdb") => Ok(load_vdb(path, request.names, self.max_dense_voxels)?),
            Some("xml") => Ok(load_ncache(request)?),
            _ => Err(format!(
                "{}: unknown grid file kind (nimbus reads .vdb and Maya nCache .xml)",
                path.display()
            )
            .into()),
        }
    }

    fn load_meshes(&self, path: &Path) -> Result<(Vec<Mesh>, Vec<String>), SourceError> {
        let loaded = crate::mesh::read(path)?;
        Ok((loaded.meshes, loaded.warnings))
    }
}

/// A fluid shape of a Maya nCache at the request's frame. The container's dimensions come from the
/// description's `<shape>.dimensionsW/H/D` lines (else a unit box of the grid's aspect); its
/// dynamic offset (`<shape>_offset`) moves it.
fn load_ncache(request: &SourceRequest<'_>) -> Result<LoadedSource, ncache::Error> {
    let description = ncache::read_description(request.path)?;
    let shapes = description.fluid_shapes();
    let shape = match request.shape {
        Some(shape) => shape.to_owned(),
        None => shapes
            .first()
            .cloned()
            .ok_or_else(|| ncache::Error::NoSuchChannel {
                path: request.path.to_owned(),
                channel: "<shape>_density or <shape>_resolution (a fluid)".into(),
                available: description
                    .channels
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?,
    };
    let fluid = description.read_fluid(&shape, request.frame)?;
    let extra = |axis: &str| {
        let key = format!("{shape}.dimensions{axis}=");
        description
            .extra
            .iter()
            .find_map(|line| line.trim().strip_prefix(&key)?.trim().parse::<f64>().ok())
    };
    let dimensions = match (extra("W"), extra("H"), extra("D")) {
        (Some(w), Some(h), Some(d)) if w > 0.0 && h > 0.0 && d > 0.0 => DVec3::new(w, h, d),
        _ => fluid.resolution.as_dvec3() / f64::from(fluid.resolution.max_element().max(1)),
    };
    Ok(LoadedSource {
        grids: fluid.grids,
        dimensions,
        world_from_local: DMat4::from_translation(fluid.offset.as_dvec3()),
    })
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
    fn formats_nimbus_does_not_read_are_named() {
        for (file, says) in [
            ("shot.nvdb", "NanoVDB"),
            ("shot.mb", "Maya binary"),
            ("shot.abc", "unknown input kind"),
        ] {
            let Err(e) = open(Path::new(file)) else {
                panic!("{file} opened");
            };
            let text = e.to_string();
            assert!(text.starts_with(file) && text.contains(says), "{text}");
        }
    }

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

    /// A grid file that fails to load reaches the caller as the format's own error (typed across
    /// the crate boundary), and the message names each file once.
    #[test]
    fn a_broken_grid_file_is_a_typed_error_naming_each_file_once() {
        let dir = std::env::temp_dir().join(format!("nimbus-typed-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("smoke.vdb"), b"not a vdb at all").unwrap();
        let scene = dir.join("scene.toml");
        std::fs::write(
            &scene,
            "[[container]]\nname = \"plume\"\nfile = \"smoke.vdb\"\n",
        )
        .unwrap();
        let file = SceneFile::parse(&std::fs::read_to_string(&scene).unwrap(), &scene).unwrap();
        let e = file.resolve(&scene, &FileLoader::default()).unwrap_err();
        let SceneError::Source { error: source, .. } = &e else {
            panic!("{e}")
        };
        let vdb = source
            .downcast_ref::<crate::vdb::Error>()
            .unwrap_or_else(|| panic!("not a vdb::Error: {source}"));
        assert!(vdb.path.ends_with("smoke.vdb"));
        let text = e.to_string();
        assert_eq!(text.matches("smoke.vdb").count(), 1, "{text}");
        assert_eq!(text.matches("scene.toml").count(), 1, "{text}");
        assert!(text.contains("container `plume`"), "{text}");
        // a .vdb rendered directly is its own scene file: named once too
        let e = open(&dir.join("smoke.vdb"))
            .and_then(|input| {
                input
                    .resolve(1, &Overrides::default(), &FileLoader::default())
                    .map(|_| ())
            })
            .unwrap_err()
            .to_string();
        assert_eq!(e.matches("smoke.vdb").count(), 1, "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn unknown_input_kind_is_an_error() {
        let e = open(Path::new("x.fbx")).unwrap_err().to_string();
        assert!(
            e.contains("x.fbx") && e.contains(".vdb") && e.contains(".glb"),
            "{e}"
        );
    }
}
