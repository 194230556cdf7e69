//! Scenes and the scene file (TOML), documented attribute by attribute in docs/scene-format.md.
//!
//! A [`SceneFile`] is what the TOML says; [`SceneFile::resolve`] turns it into a [`Scene`] once:
//! it loads every grid source (through a [`SourceLoader`], since file formats live in nimbus-io),
//! places containers and lights, and frames the camera when the file does not place it.
//! Unknown keys are errors (serde `deny_unknown_fields`).

use crate::camera::{Camera, FilmFit, look_at};
use crate::fluid::{Container, FluidShading};
use crate::frames::{FrameExpr, substitute_frame};
use crate::generate::{GeneratorKind, generate};
use crate::grid::Grids;
use crate::light::{
    DepthMap, Light, LightKind, MAX_DEPTH_MAP, MAX_FILTER, MAX_SHADOW_RAYS, ShadowFilter,
    ShadowSampling,
};
use crate::mesh::Mesh;
use crate::shading::Decay;
use crate::transform::{RotateOrder, Transform};
use glam::{DMat4, DVec3, Vec3};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Image size when neither the scene nor the command line gives one.
pub const DEFAULT_RESOLUTION: [u32; 2] = [800, 600];

/// A scene ready to render.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Fluid containers.
    pub containers: Vec<Container>,
    /// Opaque meshes, in world space.
    pub meshes: Vec<Mesh>,
    /// Lights (never empty unless the scene asked for no default light).
    pub lights: Vec<Light>,
    /// The render camera.
    pub camera: Camera,
    /// Image and sampling settings.
    pub render: RenderSettings,
    /// What the scene's files ask for that is drawn differently (a transparent material drawn
    /// opaque, a material library that could not be read), one line each, naming the file.
    pub warnings: Vec<String>,
}

/// How to render: image size, samples, seed.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Jittered samples per pixel.
    pub spp: u32,
    /// Seed of every jitter hash.
    pub seed: u32,
    /// Jitter pixel positions and march offsets (off: pixel centres, fixed offsets).
    pub jitter: bool,
    /// Frame number (part of the jitter hash; selects sequence frames).
    pub frame: i32,
    /// Linear background colour.
    pub background: [f32; 3],
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            width: DEFAULT_RESOLUTION[0],
            height: DEFAULT_RESOLUTION[1],
            spp: 1,
            seed: 0,
            jitter: true,
            frame: 1,
            background: [0.0; 3],
        }
    }
}

/// Why a scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Read {
        /// The scene file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The TOML is malformed or has unknown or mistyped keys.
    #[error("{path}: {message}")]
    Parse {
        /// The scene file.
        path: PathBuf,
        /// What toml reported (with line and column, and the key).
        message: String,
    },
    /// A value is out of range or a combination makes no sense.
    #[error("{path}: {message}")]
    Invalid {
        /// The scene file.
        path: PathBuf,
        /// What is wrong, naming the table and key.
        message: String,
    },
    /// A grid source failed to load.
    #[error("{}", source_text(path, container, error.as_ref()))]
    Source {
        /// The scene file.
        path: PathBuf,
        /// Which container.
        container: String,
        /// Why: the loader's own error (naming its grid file; `downcast_ref` gives the format's
        /// error type), or what is wrong with the container's entry. The message says it with
        /// its causes, so it is not also the error's `source()` (a report of the chain said it
        /// twice).
        error: SourceError,
    },
}

/// `path: container `c`: message: causes`, naming the file once where the message already starts
/// with it (a .vdb or .xml rendered directly is its own scene file), and each cause the message
/// does not already say.
fn source_text(path: &Path, container: &str, error: &(dyn std::error::Error + 'static)) -> String {
    let mut message = error.to_string();
    let mut cause = error.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !message.contains(&text) {
            message = format!("{message}: {text}");
        }
        cause = c.source();
    }
    let prefix = format!("{}: ", path.display());
    match message.strip_prefix(&prefix) {
        Some(rest) => format!("{prefix}container `{container}`: {rest}"),
        None => format!("{prefix}container `{container}`: {message}"),
    }
}

mod resolve;
mod spec;

pub use resolve::{
    KEY_LIGHT_STEPS, default_stereo, frame_containers, key_light, view_distance, world_bounds,
};
pub use spec::*;

/// A grid source loaded from a file.
#[derive(Clone, Debug)]
pub struct LoadedSource {
    /// The grids.
    pub grids: Grids,
    /// The source's natural dimensions (local units).
    pub dimensions: DVec3,
    /// Where the source puts its container (`world_from_local`, before the scene's transform).
    pub world_from_local: DMat4,
}

/// What a container asks of a grid file.
#[derive(Clone, Copy, Debug)]
pub struct SourceRequest<'a> {
    /// The file, resolved against the scene's folder and with `#` replaced by the frame.
    pub path: &'a Path,
    /// Grid names for each role.
    pub names: &'a GridNames,
    /// The frame to read (caches and sequences).
    pub frame: f64,
    /// The fluid shape to read, where a file holds several.
    pub shape: Option<&'a str>,
}

/// Why a grid source could not be loaded: the loader's own error, which names its file.
pub type SourceError = Box<dyn std::error::Error + Send + Sync>;

/// Loads grid files; nimbus-io implements it for the formats it reads.
pub trait SourceLoader {
    /// Loads what `request` names.
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, SourceError>;
    /// Loads every mesh of a mesh file (local space, its own hierarchy applied), with what it
    /// asks for that is drawn differently.
    fn load_meshes(&self, path: &Path) -> Result<(Vec<Mesh>, Vec<String>), SourceError>;
}

/// The loader of a scene that reads no files (built-in generators only: examples, tests): every
/// file it is asked for is an error naming the file and the frame.
pub struct NoFiles;

impl SourceLoader for NoFiles {
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, SourceError> {
        Err(format!(
            "{}: no such file (frame {}; this scene reads no files)",
            request.path.display(),
            request.frame
        )
        .into())
    }

    fn load_meshes(&self, path: &Path) -> Result<(Vec<Mesh>, Vec<String>), SourceError> {
        Err(format!(
            "{}: no such file (this scene reads no files)",
            path.display()
        )
        .into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_names_and_cache_frames_follow_the_frame() {
        let text = "[[container]]\nfile = \"cache/smoke.####.vdb\"\nframe = \"frame * 2\"\n";
        let file = SceneFile::parse(text, Path::new("s.toml")).unwrap();
        let e = file
            .resolve_frame(Path::new("s.toml"), &NoFiles, 6)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("cache/smoke.0012.vdb") && e.contains("frame 12"),
            "{e}"
        );
        let text = "[[container]]\nfile = \"c.xml\"\nframe = \"frame +\"\n";
        let e = SceneFile::parse(text, Path::new("s.toml"))
            .unwrap()
            .resolve(Path::new("s.toml"), &NoFiles)
            .unwrap_err()
            .to_string();
        assert!(e.contains("frame:"), "{e}");
    }

    #[test]
    fn light_shadow_keys_take_maya_names_and_are_checked() {
        let resolve = |light: &str| {
            let text = format!("[[light]]\n{light}\n");
            SceneFile::parse(&text, Path::new("s.toml"))
                .map_err(|e| e.to_string())
                .and_then(|f| {
                    f.resolve(Path::new("s.toml"), &NoFiles)
                        .map_err(|e| e.to_string())
                })
        };
        let scene = resolve(
            "type = \"spot\"\nuse_depth_map_shadows = true\ndmap_resolution = 1024\n\
             dmap_filter_size = 2\ndmap_bias = 0.002\nshadow_filter = \"pcss\"\n\
             shadow_sampling = \"rotated\"\nlight_radius = 0.3\nshadow_rays = 8",
        )
        .unwrap();
        let l = &scene.lights[0];
        assert_eq!(
            l.depth_map,
            Some(DepthMap {
                resolution: 1024,
                filter_size: 2,
                bias: 0.002,
                filter: ShadowFilter::Pcss,
                sampling: ShadowSampling::Rotated,
            })
        );
        assert_eq!((l.size, l.shadow_rays), (0.3, 8));
        // ray tracing wins; a sun's size is its angle
        let scene =
            resolve("use_depth_map_shadows = true\nuse_ray_trace_shadows = true\nlight_angle = 90")
                .unwrap();
        assert_eq!(scene.lights[0].depth_map, None);
        assert!((scene.lights[0].size - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
        for (bad, says) in [
            ("dmap_resolution = 0", "dmap_resolution"),
            ("dmap_resolution = 100000", "dmap_resolution"),
            ("dmap_filter_size = 99", "dmap_filter_size"),
            ("dmap_bias = -0.1", "dmap_bias"),
            ("shadow_rays = 0", "shadow_rays"),
            ("light_radius = 1", "light_angle, not light_radius"),
            (
                "type = \"point\"\nlight_angle = 3",
                "light_radius, not light_angle",
            ),
            ("light_angle = 200", "light_angle"),
            (
                "shadows = false\nuse_depth_map_shadows = true",
                "shadows = false",
            ),
            ("shadow_filter = \"soft\"", "shadow_filter"),
        ] {
            let e = resolve(bad).unwrap_err();
            assert!(e.contains(says), "{bad}: {e}");
        }
    }

    #[test]
    fn unknown_key_names_the_key_and_the_file() {
        let e = SceneFile::parse("[[container]]\nopacity_inptu = 3\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("s.toml:") && e.contains("opacity_inptu"),
            "{e}"
        );
        let e = SceneFile::parse(
            "[[container]]\n[container.shading]\nopacity_inptu = 3\n",
            Path::new("s.toml"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("opacity_inptu"), "{e}");
    }

    #[test]
    fn generator_scene_resolves_with_a_framed_camera_and_key_light() {
        let text = "[[container]]\ngenerator = { kind = \"fire_ball\", resolution = 8 }\n[container.shading]\nopacity_input = \"density\"\n";
        let scene = SceneFile::parse(text, Path::new("a.toml"))
            .unwrap()
            .resolve(Path::new("a.toml"), &NoFiles)
            .unwrap();
        assert_eq!(scene.lights.len(), 1);
        let c = scene.camera.project(4.0 / 3.0, DVec3::ZERO).unwrap();
        assert!(c.x.abs() < 1e-9 && c.y.abs() < 1e-9);
        for corner in [DVec3::splat(0.5), DVec3::splat(-0.5)] {
            let p = scene.camera.project(4.0 / 3.0, corner).unwrap();
            assert!(p.x.abs() < 1.0 && p.y.abs() < 1.0, "{p}");
        }
    }

    #[test]
    fn the_key_light_lands_on_the_voxel_lattice_near_where_it_was_aimed() {
        for eye in [
            DVec3::new(0.0, 0.0, 2.0),
            DVec3::new(718.9, 619.6, 685.6),
            DVec3::new(-3.0, 1.0, 0.2),
            DVec3::new(0.3, -2.0, -1.7),
        ] {
            let camera = crate::camera::Camera {
                world_from_view: crate::camera::look_at(eye, DVec3::ZERO, DVec3::Y),
                ..crate::camera::Camera::default()
            };
            let aimed = camera
                .world_from_view
                .transform_vector3(DVec3::new(0.45, -0.65, -0.6))
                .normalize();
            let d = key_light(&camera).direction.as_dvec3();
            assert!(
                d.angle_between(aimed).to_degrees() <= 10.2,
                "{eye}: {d} from {aimed}"
            );
            // a quarter-voxel multiple of its largest step along every axis
            let steps = d * (f64::from(KEY_LIGHT_STEPS) / d.abs().max_element());
            assert!(
                (steps - steps.round()).abs().max_element() < 1e-5,
                "{eye}: {steps}"
            );
        }
    }

    #[test]
    fn missing_file_names_the_container_and_path() {
        let text = "[[container]]\nname = \"smoke\"\nfile = \"gone.vdb\"\n";
        let e = SceneFile::parse(text, Path::new("dir/s.toml"))
            .unwrap()
            .resolve(Path::new("dir/s.toml"), &NoFiles)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("dir/s.toml") && e.contains("smoke") && e.contains("dir/gone.vdb"),
            "{e}"
        );
    }

    #[test]
    fn bad_values_are_errors() {
        for (text, needle) in [
            ("[render]\nresolution = [0, 10]\n", "resolution"),
            ("[camera]\nfocal_length = -1\n", "focal_length"),
            (
                "[[container]]\ngenerator = { kind = \"s1_smoke\", resolution = 4 }\n[container.shading]\nquality = 0\n",
                "quality",
            ),
            (
                "[[light]]\ntype = \"spot\"\ndirection = [0, 0, 0]\n",
                "zero length",
            ),
        ] {
            let e = SceneFile::parse(text, Path::new("b.toml"))
                .unwrap()
                .resolve(Path::new("b.toml"), &NoFiles)
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    fn scale_in_the_transform_keeps_the_local_step() {
        let text = "[[container]]\ngenerator = { kind = \"s1_smoke\", resolution = 4 }\nscale = [3, 3, 3]\n";
        let scene = SceneFile::parse(text, Path::new("c.toml"))
            .unwrap()
            .resolve(Path::new("c.toml"), &NoFiles)
            .unwrap();
        let p = crate::params::ContainerParams::new(&scene.containers[0], 0);
        // dimensions 1, 4 voxels → Δ = 0.25 local; a world unit is 1/3 local unit
        assert_eq!(p.step_local, 0.25);
        assert!((p.local_per_world(Vec3::X) - 1.0 / 3.0).abs() < 1e-6);
    }
}
