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
use crate::light::{Light, LightKind};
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
    /// Lights (never empty unless the scene asked for no default light).
    pub lights: Vec<Light>,
    /// The render camera.
    pub camera: Camera,
    /// Image and sampling settings.
    pub render: RenderSettings,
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
    #[error("{}", source_text(path, container, message))]
    Source {
        /// The scene file.
        path: PathBuf,
        /// Which container.
        container: String,
        /// The loader's error, with its own file path.
        message: String,
    },
}

/// `path: container `c`: message`, naming the file once where the message already starts with it
/// (a .vdb or .xml rendered directly is its own scene file).
fn source_text(path: &Path, container: &str, message: &str) -> String {
    let prefix = format!("{}: ", path.display());
    match message.strip_prefix(&prefix) {
        Some(rest) => format!("{prefix}container `{container}`: {rest}"),
        None => format!("{prefix}container `{container}`: {message}"),
    }
}

/// The whole scene file.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneFile {
    /// `[render]`.
    pub render: RenderSpec,
    /// `[camera]`.
    pub camera: CameraSpec,
    /// `[[container]]` tables.
    #[serde(rename = "container")]
    pub containers: Vec<ContainerSpec>,
    /// `[[light]]` tables.
    #[serde(rename = "light")]
    pub lights: Vec<LightSpec>,
}

/// `[render]`: defaults for the command line's flags.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RenderSpec {
    /// Image size [width, height] (800×600).
    pub resolution: [u32; 2],
    /// Samples per pixel (1).
    pub spp: u32,
    /// Jitter seed (0).
    pub seed: u32,
    /// Background colour, linear RGB (black).
    pub background: [f32; 3],
    /// Add one key light when the scene has no `[[light]]` (true).
    pub default_light: bool,
}

impl Default for RenderSpec {
    fn default() -> Self {
        Self {
            resolution: DEFAULT_RESOLUTION,
            spp: 1,
            seed: 0,
            background: [0.0; 3],
            default_light: true,
        }
    }
}

/// `[camera]`: a Maya camera, placed by `eye`/`target`/`up` or by `translate`/`rotate`, or framed
/// automatically around the containers when neither is given.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraSpec {
    /// `focalLength`, mm (35).
    pub focal_length: f64,
    /// `horizontalFilmAperture`, inches (1.417).
    pub horizontal_film_aperture: f64,
    /// `verticalFilmAperture`, inches (0.945).
    pub vertical_film_aperture: f64,
    /// `filmFit` (fill).
    pub film_fit: FilmFit,
    /// `horizontalFilmOffset`, inches (0).
    pub horizontal_film_offset: f64,
    /// `verticalFilmOffset`, inches (0).
    pub vertical_film_offset: f64,
    /// `nearClipPlane` (0.1).
    pub near_clip: f64,
    /// `farClipPlane` (10000).
    pub far_clip: f64,
    /// `orthographic` (false).
    pub orthographic: bool,
    /// `orthographicWidth` (30).
    pub orthographic_width: f64,
    /// Eye position (with `target` and `up`).
    pub eye: Option<[f64; 3]>,
    /// The point looked at (origin).
    pub target: Option<[f64; 3]>,
    /// Up vector (+Y).
    pub up: [f64; 3],
    /// `translate` (instead of eye/target).
    pub translate: Option<[f64; 3]>,
    /// `rotate`, degrees.
    pub rotate: [f64; 3],
    /// `rotateOrder` (xyz).
    pub rotate_order: RotateOrder,
}

impl Default for CameraSpec {
    fn default() -> Self {
        let c = Camera::default();
        Self {
            focal_length: c.focal_length,
            horizontal_film_aperture: c.horizontal_film_aperture,
            vertical_film_aperture: c.vertical_film_aperture,
            film_fit: c.film_fit,
            horizontal_film_offset: 0.0,
            vertical_film_offset: 0.0,
            near_clip: c.near_clip,
            far_clip: c.far_clip,
            orthographic: false,
            orthographic_width: c.orthographic_width,
            eye: None,
            target: None,
            up: [0.0, 1.0, 0.0],
            translate: None,
            rotate: [0.0; 3],
            rotate_order: RotateOrder::Xyz,
        }
    }
}

/// A built-in generator as a grid source.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeneratorSpec {
    /// `s1_smoke`, `smoke_plume`, `fire_ball` or `cloud_layer`.
    pub kind: GeneratorKind,
    /// Voxels along the longest axis (128 for s1_smoke, else 64).
    pub resolution: Option<u32>,
    /// Noise seed (1; s1_smoke with seed 1 is the benchmark grid).
    #[serde(default = "one")]
    pub seed: u32,
}

fn one() -> u32 {
    1
}

/// Which file grid feeds which role, when the names are not the usual ones.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GridNames {
    /// Grid read as density.
    pub density: Option<String>,
    /// Grid read as temperature.
    pub temperature: Option<String>,
    /// Grid read as fuel.
    pub fuel: Option<String>,
    /// Grid read as pressure.
    pub pressure: Option<String>,
    /// Grid read as velocity.
    pub velocity: Option<String>,
}

/// `[[container]]`: one fluid container.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ContainerSpec {
    /// A name for messages.
    pub name: Option<String>,
    /// A grid file (`.vdb`), relative to the scene file.
    pub file: Option<PathBuf>,
    /// A built-in generator, instead of `file`.
    pub generator: Option<GeneratorSpec>,
    /// Grid names in `file` for each role.
    pub grids: GridNames,
    /// Which frame of the file to read: a number or an expression of `frame`, the frame being
    /// rendered (default: that frame). A run of `#` in `file` is replaced by it, zero-padded.
    pub frame: Option<FrameExpr>,
    /// The fluid shape to read from a cache holding several (default: the only or first one).
    pub shape: Option<String>,
    /// Maya `dimensions` in local units (the source's own size).
    pub dimensions: Option<[f64; 3]>,
    /// `translate`.
    pub translate: Option<[f64; 3]>,
    /// `rotate`, degrees.
    pub rotate: Option<[f64; 3]>,
    /// `rotateOrder`.
    pub rotate_order: Option<RotateOrder>,
    /// `scale`.
    pub scale: Option<[f64; 3]>,
    /// The fluidShape shading attributes.
    pub shading: FluidShading,
}

/// `[[light]]`: one light.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightSpec {
    /// `directional`, `point`, `spot` or `ambient`.
    #[serde(rename = "type")]
    pub kind: LightKind,
    /// `color` (white).
    pub color: [f32; 3],
    /// `intensity` (1).
    pub intensity: f32,
    /// Position (point, spot).
    pub position: [f64; 3],
    /// Direction the light travels (directional, spot), instead of `target` or `rotate`.
    pub direction: Option<[f64; 3]>,
    /// A point the light aims at (directional, spot).
    pub target: Option<[f64; 3]>,
    /// `rotate`, degrees: the light shines down its local −Z (Maya).
    pub rotate: Option<[f64; 3]>,
    /// `decayRate` (none).
    pub decay_rate: Decay,
    /// `coneAngle`, degrees (40).
    pub cone_angle: f32,
    /// `penumbraAngle`, degrees (0).
    pub penumbra_angle: f32,
    /// `dropoff` (0).
    pub dropoff: f32,
    /// Whether fluids cast shadows from this light (true).
    pub shadows: bool,
}

impl Default for LightSpec {
    fn default() -> Self {
        Self {
            kind: LightKind::Directional,
            color: [1.0; 3],
            intensity: 1.0,
            position: [0.0; 3],
            direction: None,
            target: None,
            rotate: None,
            decay_rate: Decay::None,
            cone_angle: 40.0,
            penumbra_angle: 0.0,
            dropoff: 0.0,
            shadows: true,
        }
    }
}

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

/// Loads grid files; nimbus-io implements it for the formats it reads.
pub trait SourceLoader {
    /// Loads what `request` names.
    fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, String>;
}

impl SceneFile {
    /// Parses scene TOML; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            path: path.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })
    }

    /// Reads and parses a scene file.
    pub fn read(path: &Path) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Builds the scene at frame 1 (see [`SceneFile::resolve_frame`]).
    pub fn resolve(&self, path: &Path, loader: &dyn SourceLoader) -> Result<Scene, SceneError> {
        self.resolve_frame(path, loader, 1)
    }

    /// Builds the scene for `frame`: loads sources (relative paths against `path`'s folder), places
    /// everything, frames the camera if the file does not place it, adds the key light if there is
    /// no light.
    pub fn resolve_frame(
        &self,
        path: &Path,
        loader: &dyn SourceLoader,
        frame: i32,
    ) -> Result<Scene, SceneError> {
        let invalid = |message: String| SceneError::Invalid {
            path: path.to_owned(),
            message,
        };
        let [width, height] = self.render.resolution;
        if width == 0 || height == 0 || width > 32768 || height > 32768 {
            return Err(invalid(format!(
                "render.resolution {width}x{height} is outside 1..=32768"
            )));
        }
        if self.render.spp == 0 {
            return Err(invalid("render.spp must be at least 1".into()));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        let mut containers = Vec::with_capacity(self.containers.len());
        for (index, spec) in self.containers.iter().enumerate() {
            containers.push(spec.resolve(index, base, path, loader, frame)?);
        }
        let render = RenderSettings {
            width,
            height,
            spp: self.render.spp,
            seed: self.render.seed,
            background: self.render.background,
            frame,
            ..RenderSettings::default()
        };
        let camera = self
            .camera
            .resolve(&containers, f64::from(width) / f64::from(height))
            .map_err(invalid)?;
        let mut lights = Vec::with_capacity(self.lights.len().max(1));
        for (index, spec) in self.lights.iter().enumerate() {
            lights.push(
                spec.resolve()
                    .map_err(|m| invalid(format!("light {}: {m}", index + 1)))?,
            );
        }
        if lights.is_empty() && self.render.default_light {
            lights.push(key_light(&camera));
        }
        Ok(Scene {
            containers,
            lights,
            camera,
            render,
        })
    }
}

fn check_finite(values: &[f64], what: &str) -> Result<(), String> {
    match values.iter().all(|v| v.is_finite()) {
        true => Ok(()),
        false => Err(format!("{what} must be finite, found {values:?}")),
    }
}

impl ContainerSpec {
    fn resolve(
        &self,
        index: usize,
        base: &Path,
        path: &Path,
        loader: &dyn SourceLoader,
        frame: i32,
    ) -> Result<Container, SceneError> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("container {}", index + 1));
        let fail = |message: String| SceneError::Source {
            path: path.to_owned(),
            container: name.clone(),
            message,
        };
        let source = match (&self.file, &self.generator) {
            (Some(_), Some(_)) => {
                return Err(fail("give either `file` or `generator`, not both".into()));
            }
            (None, None) => return Err(fail("needs a `file` or a `generator`".into())),
            (Some(file), None) => {
                let cache_frame = match &self.frame {
                    Some(expr) => expr
                        .eval(f64::from(frame))
                        .map_err(|e| fail(format!("frame: {e}")))?,
                    None => f64::from(frame),
                };
                let file = substitute_frame(&file.to_string_lossy(), cache_frame.round() as i32);
                let file = base.join(file);
                let request = SourceRequest {
                    path: &file,
                    names: &self.grids,
                    frame: cache_frame,
                    shape: self.shape.as_deref(),
                };
                loader.load(&request).map_err(fail)?
            }
            (None, Some(g)) => {
                let default = if g.kind == GeneratorKind::S1Smoke {
                    128
                } else {
                    64
                };
                let resolution = g.resolution.unwrap_or(default);
                if !(2..=1024).contains(&resolution) {
                    return Err(fail(format!(
                        "generator.resolution {resolution} is outside 2..=1024"
                    )));
                }
                let made = generate(g.kind, resolution, g.seed).map_err(|e| fail(e.to_string()))?;
                LoadedSource {
                    grids: made.grids,
                    dimensions: made.dimensions,
                    world_from_local: DMat4::IDENTITY,
                }
            }
        };
        let dimensions = self
            .dimensions
            .map(DVec3::from)
            .unwrap_or(source.dimensions);
        let s = &self.shading;
        let checks = [
            check_finite(&dimensions.to_array(), "dimensions"),
            (dimensions.min_element() > 0.0)
                .then_some(())
                .ok_or(format!("dimensions must be positive, found {dimensions}")),
            (s.quality > 0.0 && s.quality <= 64.0)
                .then_some(())
                .ok_or(format!("shading.quality {} is outside (0, 64]", s.quality)),
            s.transparency
                .iter()
                .all(|t| (0.0..=1.0).contains(t))
                .then_some(())
                .ok_or(format!(
                    "shading.transparency {:?} must lie in [0, 1]",
                    s.transparency
                )),
            (0.0..=1.0)
                .contains(&s.edge_dropoff)
                .then_some(())
                .ok_or(format!(
                    "shading.edge_dropoff {} must lie in [0, 1]",
                    s.edge_dropoff
                )),
        ];
        for check in checks {
            check.map_err(&fail)?;
        }
        let transform = Transform {
            translate: self.translate.unwrap_or([0.0; 3]),
            rotate: self.rotate.unwrap_or([0.0; 3]),
            rotate_order: self.rotate_order.unwrap_or_default(),
            scale: self.scale.unwrap_or([1.0; 3]),
        };
        if transform.scale.iter().any(|&v| v == 0.0 || !v.is_finite()) {
            return Err(fail(format!(
                "scale {:?} must be finite and non-zero",
                transform.scale
            )));
        }
        let mut shading = self.shading.clone();
        shading.texture.resolve_time(frame).map_err(&fail)?;
        Ok(Container {
            name: name.clone(),
            resolution: source.grids.resolution().unwrap_or(glam::UVec3::ONE),
            grids: Arc::new(source.grids),
            dimensions,
            world_from_local: transform.matrix() * source.world_from_local,
            shading,
        })
    }
}

impl CameraSpec {
    fn resolve(&self, containers: &[Container], aspect: f64) -> Result<Camera, String> {
        let mut camera = Camera {
            focal_length: self.focal_length,
            horizontal_film_aperture: self.horizontal_film_aperture,
            vertical_film_aperture: self.vertical_film_aperture,
            film_fit: self.film_fit,
            horizontal_film_offset: self.horizontal_film_offset,
            vertical_film_offset: self.vertical_film_offset,
            near_clip: self.near_clip,
            far_clip: self.far_clip,
            orthographic: self.orthographic,
            orthographic_width: self.orthographic_width,
            world_from_view: DMat4::IDENTITY,
        };
        let positive = [
            ("focal_length", self.focal_length),
            ("horizontal_film_aperture", self.horizontal_film_aperture),
            ("vertical_film_aperture", self.vertical_film_aperture),
            ("near_clip", self.near_clip),
            ("orthographic_width", self.orthographic_width),
        ];
        for (key, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("camera.{key} must be positive, found {v}"));
            }
        }
        if self.far_clip.is_nan() || self.far_clip <= self.near_clip {
            return Err(format!(
                "camera.far_clip {} must exceed near_clip {}",
                self.far_clip, self.near_clip
            ));
        }
        camera.world_from_view = match (self.eye, self.translate) {
            (Some(_), Some(_)) => return Err("camera: give `eye` or `translate`, not both".into()),
            (Some(eye), None) => {
                let target = self.target.unwrap_or([0.0; 3]);
                let (eye, target, up) =
                    (DVec3::from(eye), DVec3::from(target), DVec3::from(self.up));
                let forward = target - eye;
                if forward.length() == 0.0
                    || forward.cross(up).length() < 1e-9 * forward.length() * up.length()
                {
                    return Err("camera: eye, target and up must not be collinear".into());
                }
                look_at(eye, target, up)
            }
            (None, Some(t)) => Transform {
                translate: t,
                rotate: self.rotate,
                rotate_order: self.rotate_order,
                scale: [1.0; 3],
            }
            .matrix(),
            (None, None) => frame_containers(&mut camera, containers, aspect),
        };
        Ok(camera)
    }
}

/// The world-space bounds of all containers.
pub fn world_bounds(containers: &[Container]) -> Option<(DVec3, DVec3)> {
    let mut bounds: Option<(DVec3, DVec3)> = None;
    for c in containers {
        let m = c.world_from_texture();
        for corner in 0..8 {
            let u = DVec3::new(
                (corner & 1) as f64,
                ((corner >> 1) & 1) as f64,
                (corner >> 2) as f64,
            );
            let p = m.transform_point3(u);
            bounds = Some(bounds.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        }
    }
    bounds
}

/// Places `camera` to see every container, from Maya's default perspective direction (1, 0.75, 1).
pub fn frame_containers(camera: &mut Camera, containers: &[Container], aspect: f64) -> DMat4 {
    let (lo, hi) = world_bounds(containers).unwrap_or((DVec3::splat(-1.0), DVec3::ONE));
    let centre = 0.5 * (lo + hi);
    let radius = (0.5 * (hi - lo).length()).max(1e-6);
    let (fw, fh) = camera.fitted_film(aspect);
    let half_angle = (0.5 * fw.min(fh) * crate::camera::MM_PER_INCH / camera.focal_length).atan();
    let distance = 1.05 * radius / half_angle.sin();
    camera.near_clip = camera.near_clip.min(0.01 * distance);
    camera.far_clip = camera.far_clip.max(4.0 * (distance + radius));
    if camera.orthographic {
        camera.orthographic_width = 2.1 * radius * camera.horizontal_film_aperture / fw.min(fh);
    }
    look_at(
        centre + DVec3::new(1.0, 0.75, 1.0).normalize() * distance,
        centre,
        DVec3::Y,
    )
}

/// The default key light: directional, from above left of the camera.
pub fn key_light(camera: &Camera) -> Light {
    let direction = camera
        .world_from_view
        .transform_vector3(DVec3::new(0.45, -0.65, -0.6))
        .normalize();
    Light {
        kind: LightKind::Directional,
        direction: direction.as_vec3(),
        ..Light::default()
    }
}

impl LightSpec {
    fn resolve(&self) -> Result<Light, String> {
        let position = DVec3::from(self.position);
        let direction = match (self.direction, self.target, self.rotate) {
            (Some(d), None, None) => DVec3::from(d),
            (None, Some(t), None) => DVec3::from(t) - position,
            (None, None, Some(r)) => Transform {
                rotate: r,
                ..Transform::default()
            }
            .matrix()
            .transform_vector3(DVec3::NEG_Z),
            (None, None, None) => DVec3::NEG_Z,
            _ => return Err("give one of `direction`, `target` and `rotate`".into()),
        };
        check_finite(&direction.to_array(), "direction")?;
        check_finite(&self.position, "position")?;
        if direction.length() == 0.0 {
            return Err("direction has zero length".into());
        }
        if !(self.intensity.is_finite() && self.color.iter().all(|c| c.is_finite())) {
            return Err("color and intensity must be finite".into());
        }
        Ok(Light {
            kind: self.kind,
            color: Vec3::from(self.color),
            intensity: self.intensity,
            position: position.as_vec3(),
            direction: direction.normalize().as_vec3(),
            decay: self.decay_rate,
            cone_angle: self.cone_angle.to_radians(),
            penumbra_angle: self.penumbra_angle.to_radians(),
            dropoff: self.dropoff,
            shadows: self.shadows,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct NoFiles;
    impl SourceLoader for NoFiles {
        fn load(&self, request: &SourceRequest<'_>) -> Result<LoadedSource, String> {
            Err(format!(
                "{}: no such file (frame {})",
                request.path.display(),
                request.frame
            ))
        }
    }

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
