//! Maya ASCII (`.ma`) scenes: fluids, their transforms, lights and cameras.
//!
//! A `.ma` file is a MEL script of a few commands (`createNode`, `setAttr`, `connectAttr`,
//! `parent`, ...). [`parse`] runs the subset that builds a scene — it never executes MEL — and
//! [`read`] does the same for a file on disk. The result, a [`MayaScene`], holds:
//!
//! - every `fluidShape` as a [`MayaFluid`]: resolution, dimensions, its [`FluidShading`] (every
//!   attribute by short and long name, ramps in both of the file forms), its contents methods and
//!   what feeds it ([`Contents`]: an nCache, grids written in the file or gradients, or nothing),
//!   its texture settings (applied through `shading.texture`) and its world transform;
//! - every `transform`, with pivots, rotate order and parents ([`MayaTransform`]);
//! - directional, point, spot and ambient lights as [`Light`]s in world space;
//! - cameras as [`Camera`]s in world space, and which one renders ([`MayaScene::render_camera`]);
//! - a [`Report`] line for every attribute set on those nodes: read, ignored (with the reason), or
//!   not parsed (with the reason); and a [`Skipped`] line for every node and command not used.
//!
//! Values are kept in the file's units: lengths in its linear unit ([`MayaScene::linear_unit`],
//! see [`MayaScene::centimetres_per_unit`]), angles converted from its angle unit to degrees
//! (transforms) or radians ([`Light`]). Animation curves driven by time are evaluated at the
//! scene's current time (`time1.outTime`), linearly between keys. Syntax errors (unbalanced quotes,
//! a statement without its `;`) are errors naming the file and line; everything else that nimbus
//! cannot use is reported and skipped, never fatal.

mod attr;
mod commands;
mod extract;
mod lexer;

use glam::{DMat4, DVec3, UVec3};
use nimbus_scene::camera::Camera;
use nimbus_scene::fluid::FluidShading;
use nimbus_scene::grid::{Grids, ScalarGrid};
use nimbus_scene::light::Light;
use nimbus_scene::transform::RotateOrder;
use std::fmt;
use std::path::{Path, PathBuf};

/// Largest grid [`contents_grids`] builds, in voxels (512³).
pub const MAX_GRID_VOXELS: u64 = 512 * 512 * 512;

/// A `.ma` file that could not be read. Every message starts with the file's path (and line).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The file could not be read from disk.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The MEL text is malformed: an unbalanced quote or bracket, an unterminated statement or
    /// comment.
    #[error("{}:{line}: {message}", .path.display())]
    Syntax {
        /// The file.
        path: PathBuf,
        /// The line (1-based) where the problem starts.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// The result of this module's functions.
pub type Result<T> = std::result::Result<T, Error>;

/// Reads and parses the `.ma` file at `path` (bytes that are not UTF-8 are replaced).
pub fn read(path: &Path) -> Result<MayaScene> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })?;
    parse(path, &String::from_utf8_lossy(&bytes))
}

/// Parses `.ma` text; `path` names it in messages and anchors relative cache paths. Animation
/// curves are evaluated at the file's current time (`time1`).
pub fn parse(path: &Path, text: &str) -> Result<MayaScene> {
    parse_at(path, text, None)
}

/// Parses `.ma` text with animation curves evaluated at frame `time` (the file's current time
/// when `None`).
pub fn parse_at(path: &Path, text: &str, time: Option<f64>) -> Result<MayaScene> {
    let raw = commands::parse_commands(text).map_err(|e| Error::Syntax {
        path: path.to_owned(),
        line: e.line,
        message: e.message,
    })?;
    Ok(extract::extract(path, raw, time))
}

/// A parsed Maya ASCII scene.
#[derive(Clone, Debug)]
pub struct MayaScene {
    /// The file.
    pub path: PathBuf,
    /// `requires maya "…"`: the Maya version that wrote it.
    pub maya_version: Option<String>,
    /// `currentUnit -l`: `mm`, `cm` (Maya's default), `m`, `km`, `in`, `ft`, `yd` or `mi`. Every
    /// length in this scene is in this unit.
    pub linear_unit: String,
    /// `currentUnit -a` as written in the file: `deg` (default), `rad`, `min` or `sec`. Angles here
    /// are already converted (degrees in transforms, radians in lights).
    pub angle_unit: String,
    /// `currentUnit -t` (`film`, `ntsc`, ...; empty when absent).
    pub time_unit: String,
    /// `time1.outTime`: the frame animation curves are evaluated at (1 when the file has none).
    pub current_time: f64,
    /// `fileInfo` pairs.
    pub file_info: Vec<(String, String)>,
    /// `requires` of plug-ins: (plug-in, version).
    pub plugins: Vec<(String, String)>,
    /// Every `fluidShape`, in file order.
    pub fluids: Vec<MayaFluid>,
    /// Every `transform` (and `joint`), in file order.
    pub transforms: Vec<MayaTransform>,
    /// Every directional, point, spot and ambient light, in file order.
    pub lights: Vec<MayaLight>,
    /// Every camera, in file order.
    pub cameras: Vec<MayaCamera>,
    /// The camera that renders: the first renderable camera other than Maya's default persp, top,
    /// front and side; else persp; else the first camera; `None` without cameras.
    pub render_camera: Option<usize>,
    /// Every `connectAttr` that is still connected at the end of the file.
    pub connections: Vec<Connection>,
    /// What happened to each attribute set (or driven) on fluids, transforms, lights and cameras.
    pub report: Vec<Report>,
    /// Nodes, commands and references not used.
    pub skipped: Vec<Skipped>,
}

impl MayaScene {
    /// Centimetres per unit of [`linear_unit`](Self::linear_unit).
    pub fn centimetres_per_unit(&self) -> f64 {
        Units::centimetres(&self.linear_unit).unwrap_or(1.0)
    }

    /// The fluid named `name` (with its namespace, if any).
    pub fn fluid(&self, name: &str) -> Option<&MayaFluid> {
        self.fluids.iter().find(|f| f.name == name)
    }

    /// The report lines of node `name`.
    pub fn report_for<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Report> + 'a {
        self.report.iter().filter(move |r| r.node == name)
    }

    /// The render camera, if any.
    pub fn camera(&self) -> Option<&MayaCamera> {
        self.render_camera.and_then(|i| self.cameras.get(i))
    }

    /// The report and the skipped list as text, one line each.
    pub fn report_text(&self) -> String {
        let mut out = String::new();
        for r in &self.report {
            out.push_str(&format!("{r}\n"));
        }
        for s in &self.skipped {
            out.push_str(&format!("{s}\n"));
        }
        out
    }
}

/// A `fluidShape`.
#[derive(Clone, Debug)]
pub struct MayaFluid {
    /// The shape's name (namespace kept).
    pub name: String,
    /// Its parent transform's name (empty when the shape sits at the world).
    pub transform: String,
    /// Line of its `createNode`.
    pub line: usize,
    /// `resolution` (`res`, `rw rh rd`): voxels per axis (Maya's default 10³).
    pub resolution: [u32; 3],
    /// `dimensions` (`dim`, `dw dh dd`): the container's size in local units (default 3³ as in
    /// Maya's node; every example file sets it).
    pub dimensions: [f64; 3],
    /// `is2d` (`is2`).
    pub is_2d: bool,
    /// `visibility` of the shape and all its parents.
    pub visible: bool,
    /// `dynamicOffset` (`dofx dofy dofz`): the auto-resize offset, already in `world_from_local`.
    pub dynamic_offset: [f64; 3],
    /// The container's transform: its parents' matrices times the dynamic offset.
    pub world_from_local: DMat4,
    /// The shading attributes (Maya's defaults where the file sets none).
    pub shading: FluidShading,
    /// How each grid is filled (`densityMethod`, ...).
    pub methods: ContentMethods,
    /// What feeds the grids.
    pub contents: Contents,
    /// The built-in texture, when colour, incandescence or opacity texturing is on (also in
    /// `shading.texture`, converted).
    pub texture: Option<MayaTexture>,
}

/// The grids of a fluid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// `density`.
    Density,
    /// `temperature`.
    Temperature,
    /// `fuel`.
    Fuel,
    /// `velocity`.
    Velocity,
    /// `pressure`.
    Pressure,
}

impl Channel {
    /// The Maya long name.
    pub fn maya_name(self) -> &'static str {
        match self {
            Channel::Density => "density",
            Channel::Temperature => "temperature",
            Channel::Fuel => "fuel",
            Channel::Velocity => "velocity",
            Channel::Pressure => "pressure",
        }
    }
}

/// A contents gradient (`densityGradient` etc.: 0 constant, 1 X, 2 Y, 3 Z, 4 −X, 5 −Y, 6 −Z,
/// 7 center). X runs 1 → 0 along +X; −X runs 0 → 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Gradient {
    /// 1 everywhere.
    Constant,
    /// 1 − u.x.
    X,
    /// 1 − u.y.
    Y,
    /// 1 − u.z.
    Z,
    /// u.x.
    NegX,
    /// u.y.
    NegY,
    /// u.z.
    NegZ,
    /// max(0, 1 − √2·|u − ½|), the same falloff as the center-gradient ramp input (a choice).
    Center,
}

impl Gradient {
    /// Maya's enum index.
    pub fn from_maya(index: i64) -> Option<Self> {
        use Gradient::*;
        [Constant, X, Y, Z, NegX, NegY, NegZ, Center]
            .get(usize::try_from(index).ok()?)
            .copied()
    }

    /// The gradient's value at texture position `u` ∈ [0, 1]³.
    pub fn value(self, u: DVec3) -> f64 {
        match self {
            Gradient::Constant => 1.0,
            Gradient::X => 1.0 - u.x,
            Gradient::Y => 1.0 - u.y,
            Gradient::Z => 1.0 - u.z,
            Gradient::NegX => u.x,
            Gradient::NegY => u.y,
            Gradient::NegZ => u.z,
            Gradient::Center => (1.0 - std::f64::consts::SQRT_2 * (u - 0.5).length()).max(0.0),
        }
    }
}

/// A contents method (`densityMethod` etc.: 0 off, 1 static grid, 2 dynamic grid, 3 gradient).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Off: the grid is zero.
    Off,
    /// A grid that does not change (its values written in the file or a cache).
    StaticGrid,
    /// A simulated grid (its values from a cache or the file's initial state).
    DynamicGrid,
    /// A gradient, with the matching `*Gradient` attribute.
    Gradient(Gradient),
}

impl Method {
    /// Maya's enum index, with the gradient to use for index 3.
    pub fn from_maya(index: i64, gradient: Gradient) -> Option<Self> {
        Some(match index {
            0 => Method::Off,
            1 => Method::StaticGrid,
            2 => Method::DynamicGrid,
            3 => Method::Gradient(gradient),
            _ => return None,
        })
    }
}

/// How each of a fluid's grids is filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ContentMethods {
    /// `densityMethod` (`dmt`, default dynamic grid) with `densityGradient` (`dgr`).
    pub density: Method,
    /// `temperatureMethod` (`tmet`, default off) with `temperatureGradient` (`tgr`).
    pub temperature: Method,
    /// `fuelMethod` (`fmet`, default off) with `fuelGradient` (`fgr`).
    pub fuel: Method,
    /// `velocityMethod` (`vmt`, default dynamic grid) with `velocityGradient` (`vgr`).
    pub velocity: Method,
}

impl Default for ContentMethods {
    fn default() -> Self {
        Self {
            density: Method::DynamicGrid,
            temperature: Method::Off,
            fuel: Method::Off,
            velocity: Method::DynamicGrid,
        }
    }
}

/// What feeds a fluid's grids.
#[derive(Clone, Debug)]
pub enum Contents {
    /// A `cacheFile` node feeds the fluid (directly or through a `cacheBlend`).
    Cache(CacheRef),
    /// Everything comes from the file: grid values written in it (`grids`), gradients (built by
    /// [`contents_grids`]) and channels that are off (absent, i.e. zero). A fluid whose every
    /// method is off is `Static` with nothing in it: it renders through gradient ramp inputs.
    Static {
        /// Channels whose values the file holds.
        grids: Grids,
        /// Channels set to a gradient.
        gradients: Vec<(Channel, Gradient)>,
    },
    /// Dynamic grids with neither a cache nor values in the file: Maya simulates them, nimbus
    /// has nothing to render.
    Empty {
        /// Which grids are missing and why.
        reason: String,
    },
}

/// A fluid's nCache, from its `cacheFile` node.
#[derive(Clone, Debug, PartialEq)]
pub struct CacheRef {
    /// The `cacheFile` node.
    pub node: String,
    /// `cachePath`/`cacheName` + `.xml`, relative paths resolved against the `.ma` file's folder.
    pub xml: PathBuf,
    /// The channel prefix: the part of the cache's channel names before `_density` etc. (from
    /// the node's `channel` list; else the fluid's name with `:` replaced by `_` (unsure)).
    pub channel_prefix: String,
    /// The node's `channel` entries as written.
    pub channels: Vec<String>,
}

/// A fluid's built-in texture settings (Maya names in snake_case), as read. nimbus does not yet
/// apply them.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaTexture {
    /// `textureType` (`tty`): 0 Perlin, 1 Billow, 2 Volume Wave, 3 Wispy, 4 Space Time,
    /// 5 Mandelbrot.
    pub texture_type: i64,
    /// `colorTexture` (`ctx`).
    pub color_texture: bool,
    /// `colorTexGain` (`ctxg`).
    pub color_tex_gain: f64,
    /// `incandTexture` (`itx`).
    pub incand_texture: bool,
    /// `incandTexGain` (`itxg`).
    pub incand_tex_gain: f64,
    /// `opacityTexture` (`otx`).
    pub opacity_texture: bool,
    /// `opacityTexGain` (`otxg`).
    pub opacity_tex_gain: f64,
    /// `invertTexture` (`ivt`).
    pub invert_texture: bool,
    /// `amplitude` (`a`).
    pub amplitude: f64,
    /// `ratio` (`ra`).
    pub ratio: f64,
    /// `threshold` (`th`).
    pub threshold: f64,
    /// `frequency` (`fq`).
    pub frequency: f64,
    /// `frequencyRatio` (`fr`).
    pub frequency_ratio: f64,
    /// `depthMax` (`dm`).
    pub depth_max: i64,
    /// `inflection` (`in`).
    pub inflection: bool,
    /// `textureTime` (`tti`).
    pub texture_time: f64,
    /// `zoomFactor` (`zfc`).
    pub zoom_factor: f64,
    /// `textureScale` (`txsc`).
    pub texture_scale: [f64; 3],
    /// `textureOrigin` (`tor`).
    pub texture_origin: [f64; 3],
    /// `textureRotate`.
    pub texture_rotate: [f64; 3],
    /// `implode` (`imp`).
    pub implode: f64,
    /// `implodeCenter` (`imc`).
    pub implode_center: [f64; 3],
    /// `billowDensity` (`bd`).
    pub billow_density: f64,
    /// `spottyness` (`sp`).
    pub spottyness: f64,
    /// `sizeRand` (`sr`).
    pub size_rand: f64,
    /// `randomness` (`rnd`).
    pub randomness: f64,
    /// `falloff` (`falo`): 0 linear, 1 smooth, 2 fast, 3 bubble.
    pub falloff: i64,
    /// `numWaves` (`nw`).
    pub num_waves: i64,
    /// `coordinateMethod` (`cmet`): 0 fixed, 1 grid.
    pub coordinate_method: i64,
    /// `coordinateSpeed` (`csd`).
    pub coordinate_speed: f64,
}

impl MayaTexture {
    /// The model's texture (`None` when `textureType` is one nimbus does not have: Mandelbrot and
    /// newer).
    pub fn texture(&self) -> Option<nimbus_scene::texture::Texture> {
        use nimbus_scene::texture::{BillowFalloff, CoordinateMethod, Texture, TextureType};
        let f = |v: f64| v as f32;
        let v3 = |v: [f64; 3]| v.map(f);
        Some(Texture {
            texture_type: TextureType::from_maya(self.texture_type)?,
            color_texture: self.color_texture,
            color_tex_gain: f(self.color_tex_gain),
            incand_texture: self.incand_texture,
            incand_tex_gain: f(self.incand_tex_gain),
            opacity_texture: self.opacity_texture,
            opacity_tex_gain: f(self.opacity_tex_gain),
            invert_texture: self.invert_texture,
            amplitude: f(self.amplitude),
            ratio: f(self.ratio),
            threshold: f(self.threshold),
            frequency: f(self.frequency),
            frequency_ratio: f(self.frequency_ratio),
            depth_max: self.depth_max.clamp(0, 20) as u32,
            inflection: self.inflection,
            texture_time: nimbus_scene::frames::FrameExpr::Number(self.texture_time),
            zoom_factor: f(self.zoom_factor),
            texture_scale: v3(self.texture_scale),
            texture_origin: v3(self.texture_origin),
            texture_rotate: v3(self.texture_rotate),
            implode: f(self.implode),
            implode_center: v3(self.implode_center),
            billow_density: f(self.billow_density),
            spottyness: f(self.spottyness),
            size_rand: f(self.size_rand),
            randomness: f(self.randomness),
            falloff: BillowFalloff::from_maya(self.falloff).unwrap_or_default(),
            num_waves: self.num_waves.clamp(1, 64) as u32,
            coordinate_method: if self.coordinate_method == 1 {
                CoordinateMethod::Grid
            } else {
                CoordinateMethod::Fixed
            },
            coordinate_speed: f(self.coordinate_speed),
        })
    }
}

impl Default for MayaTexture {
    /// Maya's defaults, as the model defines them once ([`nimbus_scene::texture::Texture`]'s).
    fn default() -> Self {
        let t = nimbus_scene::texture::Texture::default();
        let f = f64::from;
        let v3 = |v: [f32; 3]| v.map(f64::from);
        Self {
            texture_type: t.texture_type as i64,
            color_texture: t.color_texture,
            color_tex_gain: f(t.color_tex_gain),
            incand_texture: t.incand_texture,
            incand_tex_gain: f(t.incand_tex_gain),
            opacity_texture: t.opacity_texture,
            opacity_tex_gain: f(t.opacity_tex_gain),
            invert_texture: t.invert_texture,
            amplitude: f(t.amplitude),
            ratio: f(t.ratio),
            threshold: f(t.threshold),
            frequency: f(t.frequency),
            frequency_ratio: f(t.frequency_ratio),
            depth_max: i64::from(t.depth_max),
            inflection: t.inflection,
            texture_time: match t.texture_time {
                nimbus_scene::frames::FrameExpr::Number(v) => v,
                _ => 0.0,
            },
            zoom_factor: f(t.zoom_factor),
            texture_scale: v3(t.texture_scale),
            texture_origin: v3(t.texture_origin),
            texture_rotate: v3(t.texture_rotate),
            implode: f(t.implode),
            implode_center: v3(t.implode_center),
            billow_density: f(t.billow_density),
            spottyness: f(t.spottyness),
            size_rand: f(t.size_rand),
            randomness: f(t.randomness),
            falloff: t.falloff as i64,
            num_waves: i64::from(t.num_waves),
            coordinate_method: t.coordinate_method as i64,
            coordinate_speed: f(t.coordinate_speed),
        }
    }
}

/// A `transform` node.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaTransform {
    /// Its name.
    pub name: String,
    /// Its parent's name, if any.
    pub parent: Option<String>,
    /// Line of its `createNode`.
    pub line: usize,
    /// `translate` (`t`).
    pub translate: [f64; 3],
    /// `rotate` (`r`), degrees.
    pub rotate: [f64; 3],
    /// `rotateOrder` (`ro`).
    pub rotate_order: RotateOrder,
    /// `scale` (`s`).
    pub scale: [f64; 3],
    /// `shear` (`sh`): xy, xz, yz.
    pub shear: [f64; 3],
    /// `rotatePivot` (`rp`).
    pub rotate_pivot: [f64; 3],
    /// `rotatePivotTranslate` (`rpt`).
    pub rotate_pivot_translate: [f64; 3],
    /// `scalePivot` (`sp`).
    pub scale_pivot: [f64; 3],
    /// `scalePivotTranslate` (`spt`).
    pub scale_pivot_translate: [f64; 3],
    /// `rotateAxis` (`ra`), degrees.
    pub rotate_axis: [f64; 3],
    /// `visibility` (`v`) of this node alone.
    pub visible: bool,
    /// `inheritsTransform` (`it`).
    pub inherits_transform: bool,
    /// `world_from_local` through its parents.
    pub world_from_local: DMat4,
}

impl Default for MayaTransform {
    fn default() -> Self {
        Self {
            name: String::new(),
            parent: None,
            line: 0,
            translate: [0.0; 3],
            rotate: [0.0; 3],
            rotate_order: RotateOrder::Xyz,
            scale: [1.0; 3],
            shear: [0.0; 3],
            rotate_pivot: [0.0; 3],
            rotate_pivot_translate: [0.0; 3],
            scale_pivot: [0.0; 3],
            scale_pivot_translate: [0.0; 3],
            rotate_axis: [0.0; 3],
            visible: true,
            inherits_transform: true,
            world_from_local: DMat4::IDENTITY,
        }
    }
}

impl MayaTransform {
    /// `parent_from_local`, Maya's order:
    /// T · Rpt · Rp · R · Ra · Rp⁻¹ · Spt · Sp · Sh · S · Sp⁻¹ (column vectors).
    pub fn local_matrix(&self) -> DMat4 {
        let v = DVec3::from;
        let radians = |d: [f64; 3]| v(d).map(f64::to_radians);
        let r = DMat4::from_quat(self.rotate_order.quat(radians(self.rotate)));
        let ra = DMat4::from_quat(RotateOrder::Xyz.quat(radians(self.rotate_axis)));
        let [xy, xz, yz] = self.shear;
        // x' = x + xy·y + xz·z, y' = y + yz·z
        let sh = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, xy, 1.0, 0.0, 0.0, xz, yz, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let t = DMat4::from_translation;
        t(v(self.translate))
            * t(v(self.rotate_pivot_translate))
            * t(v(self.rotate_pivot))
            * r
            * ra
            * t(-v(self.rotate_pivot))
            * t(v(self.scale_pivot_translate))
            * t(v(self.scale_pivot))
            * sh
            * DMat4::from_scale(v(self.scale))
            * t(-v(self.scale_pivot))
    }
}

/// A light shape.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaLight {
    /// The shape's name.
    pub name: String,
    /// Its parent transform's name (empty at the world).
    pub transform: String,
    /// The light in world space: position and direction (local −Z) from its transform, `color`
    /// (`cl`), `intensity` (`in`), `decayRate` (`de`), `coneAngle` (`ca`), `penumbraAngle` (`pa`),
    /// `dropoff` (`dro`); `shadows` = `useRayTraceShadows` or `useDepthMapShadows` (both off by
    /// default in Maya — Maya's fluid self-shadowing does not need them).
    pub light: Light,
    /// `useRayTraceShadows` (`urs`).
    pub ray_trace_shadows: bool,
    /// `useDepthMapShadows` (`dms`).
    pub depth_map_shadows: bool,
    /// `visibility` of the shape and all its parents (hidden lights do not shine in Maya).
    pub visible: bool,
}

/// A camera shape.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaCamera {
    /// The shape's name.
    pub name: String,
    /// Its parent transform's name (empty at the world).
    pub transform: String,
    /// The camera: `focalLength` (`fl`), `horizontalFilmAperture` (`hfa`),
    /// `verticalFilmAperture` (`vfa`) or `cameraAperture` (`cap`), `filmFit` (`ff`),
    /// `horizontalFilmOffset` (`hfo`), `verticalFilmOffset` (`vfo`) or `filmOffset` (`fio`),
    /// `nearClipPlane` (`ncp`), `farClipPlane` (`fcp`), `orthographic` (`o`),
    /// `orthographicWidth` (`ow`), and its world transform.
    pub camera: Camera,
    /// `renderable` (`rnd`, default on).
    pub renderable: bool,
    /// One of Maya's default cameras (persp, top, front, side).
    pub default_camera: bool,
}

/// A connection `source → destination`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Connection {
    /// Line of the `connectAttr`.
    pub line: usize,
    /// The source node.
    pub source: String,
    /// The source attribute.
    pub source_attr: String,
    /// The destination node.
    pub destination: String,
    /// The destination attribute.
    pub destination_attr: String,
}

/// What nimbus did with one attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Read and used.
    Read,
    /// Understood and deliberately not used (the reason says why).
    Ignored,
    /// Not understood: a bad value, a wrong count, an unknown form (the reason says what).
    NotParsed,
}

/// One attribute of one node and what nimbus did with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Report {
    /// Line of the `setAttr` (or the `connectAttr` driving it).
    pub line: usize,
    /// The node.
    pub node: String,
    /// The node's type.
    pub node_type: String,
    /// The attribute as written (`cl[0].clp`), the destination attribute of a connection, or
    /// one of two summary lines: `(contents)` (what feeds a fluid's grids) and `(transform)` (a
    /// node of another type parenting a shape, read as a transform).
    pub attribute: String,
    /// What happened.
    pub status: Status,
    /// Why, or a note (may be empty for a plain read).
    pub reason: String,
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let status = match self.status {
            Status::Read => "read",
            Status::Ignored => "ignored",
            Status::NotParsed => "NOT PARSED",
        };
        write!(
            f,
            "line {}: {}.{} ({}): {status}",
            self.line, self.node, self.attribute, self.node_type
        )?;
        if !self.reason.is_empty() {
            write!(f, ": {}", self.reason)?;
        }
        Ok(())
    }
}

/// A node, command or reference that nimbus skipped.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Skipped {
    /// Line of the statement.
    pub line: usize,
    /// What was skipped (`createNode imagePlane "imagePlane1"`, `unknownCommand`, ...).
    pub what: String,
    /// Why.
    pub reason: String,
}

impl fmt::Display for Skipped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "line {}: skipped {}: {}",
            self.line, self.what, self.reason
        )
    }
}

/// The file's units while parsing.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Units {
    /// Normalised linear unit.
    pub linear: String,
    /// Normalised angle unit.
    pub angle: String,
    /// Time unit as written.
    pub time: String,
}

impl Default for Units {
    fn default() -> Self {
        Self {
            linear: "cm".into(),
            angle: "deg".into(),
            time: String::new(),
        }
    }
}

impl Units {
    /// Centimetres per unit of a normalised linear unit.
    fn centimetres(unit: &str) -> Option<f64> {
        Some(match unit {
            "mm" => 0.1,
            "cm" => 1.0,
            "m" => 100.0,
            "km" => 100_000.0,
            "in" => 2.54,
            "ft" => 30.48,
            "yd" => 91.44,
            "mi" => 160_934.4,
            _ => return None,
        })
    }

    /// Sets the linear unit from a `currentUnit -l` value; false if unknown.
    pub(crate) fn set_linear(&mut self, value: &str) -> bool {
        let unit = match value {
            "mm" | "millimeter" | "millimetre" => "mm",
            "cm" | "centimeter" | "centimetre" => "cm",
            "m" | "meter" | "metre" => "m",
            "km" | "kilometer" | "kilometre" => "km",
            "in" | "inch" => "in",
            "ft" | "foot" => "ft",
            "yd" | "yard" => "yd",
            "mi" | "mile" => "mi",
            _ => return false,
        };
        self.linear = unit.into();
        true
    }

    /// Sets the angle unit from a `currentUnit -a` value; false if unknown.
    pub(crate) fn set_angle(&mut self, value: &str) -> bool {
        let unit = match value {
            "deg" | "degree" => "deg",
            "rad" | "radian" => "rad",
            "min" | "minute" => "min",
            "sec" | "second" => "sec",
            _ => return false,
        };
        self.angle = unit.into();
        true
    }

    /// Radians per unit of the angle unit.
    pub(crate) fn radians_per_angle_unit(&self) -> f64 {
        let degree = std::f64::consts::PI / 180.0;
        match self.angle.as_str() {
            "rad" => 1.0,
            "min" => degree / 60.0,
            "sec" => degree / 3600.0,
            _ => degree,
        }
    }
}

/// The grids of a fluid whose contents come from the file ([`Contents::Static`]): the values
/// written in it plus each gradient built at the fluid's resolution (scalar channels; a velocity
/// gradient is not built). `None` for a cache or empty contents, and for a gradient grid over
/// [`MAX_GRID_VOXELS`].
pub fn contents_grids(fluid: &MayaFluid) -> Option<Grids> {
    let Contents::Static { grids, gradients } = &fluid.contents else {
        return None;
    };
    let mut out = grids.clone();
    if gradients.is_empty() {
        return Some(out);
    }
    let [nx, ny, nz] = fluid.resolution;
    let voxels = u64::from(nx)
        .saturating_mul(u64::from(ny))
        .saturating_mul(u64::from(nz));
    if voxels == 0 || voxels > MAX_GRID_VOXELS {
        return None;
    }
    let resolution = UVec3::new(nx, ny, nz);
    let size = resolution.as_dvec3();
    for &(channel, gradient) in gradients {
        let grid = ScalarGrid::from_fn(resolution, |i, j, k| {
            let u = (DVec3::new(f64::from(i), f64::from(j), f64::from(k)) + 0.5) / size;
            gradient.value(u) as f32
        })
        .ok()?;
        let slot = match channel {
            Channel::Density => &mut out.density,
            Channel::Temperature => &mut out.temperature,
            Channel::Fuel => &mut out.fuel,
            Channel::Pressure => &mut out.pressure,
            Channel::Velocity => continue,
        };
        *slot = Some(grid);
    }
    Some(out)
}
