//! A fluid as the scene file gives it: its attributes, contents, texture and cache.

use super::*;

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
