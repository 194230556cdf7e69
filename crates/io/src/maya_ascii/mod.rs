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
mod fluid_types;
mod lexer;
mod nodes;
mod report;

pub use extract::MayaMesh;
pub use fluid_types::*;
pub use nodes::*;
pub use report::*;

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
    /// Every polygon mesh, in file order, in world space with its material.
    pub meshes: Vec<MayaMesh>,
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
