//! What a scene file says, key for key (docs/scene-format.md): the TOML's own types, before
//! anything is loaded or placed.

use super::*;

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
    /// `[[mesh]]` tables.
    #[serde(rename = "mesh")]
    pub meshes: Vec<MeshSpec>,
}

/// `[[mesh]]`: the meshes of one file (glTF `.gltf`/`.glb` or OBJ `.obj`), placed and, where
/// asked, with their materials overridden.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshSpec {
    /// The mesh file, relative to the scene file.
    pub file: Option<PathBuf>,
    /// A built-in mesh instead of `file` (crate::mesh_generate): `percolator`, `log_pile`,
    /// `table`, `plane`, `box`.
    pub generator: Option<crate::mesh_generate::MeshGenerator>,
    /// A name for its meshes (light links name it): the one mesh's, or `name/part` for each of
    /// several; the file's own names when absent.
    pub name: Option<String>,
    /// `translate`.
    pub translate: Option<[f64; 3]>,
    /// `rotate`, degrees.
    pub rotate: Option<[f64; 3]>,
    /// `rotateOrder`.
    pub rotate_order: Option<RotateOrder>,
    /// `scale`.
    pub scale: Option<[f64; 3]>,
    /// Maya `castsShadows`: its meshes block lights from other surfaces (true).
    pub casts_shadows: Option<bool>,
    /// Maya `receiveShadows`: its meshes are shadowed (true).
    pub receive_shadows: Option<bool>,
    /// Overrides of every material of the file.
    pub material: MaterialSpec,
}

/// `[mesh.material]`: what replaces the file's own values, where given.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialSpec {
    /// Diffuse colour.
    pub color: Option<[f32; 3]>,
    /// The Lambert weight.
    pub diffuse: Option<f32>,
    /// Specular colour.
    pub specular: Option<[f32; 3]>,
    /// The exponent of n·h.
    pub shininess: Option<f32>,
    /// Emitted radiance.
    pub emission: Option<[f32; 3]>,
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

pub(super) fn one() -> u32 {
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
    /// `shadowColor` (black): what a shadow lets through.
    pub shadow_color: [f32; 3],
    /// `useDepthMapShadows` (false): the GPU takes the meshes' shadows from depth maps.
    pub use_depth_map_shadows: bool,
    /// `useRayTraceShadows` (false): shadow rays, the default way; it wins where both are on.
    pub use_ray_trace_shadows: bool,
    /// `dmapResolution` (512).
    pub dmap_resolution: u32,
    /// `dmapFilterSize` (1): the depth-map filter's radius, texels.
    pub dmap_filter_size: u32,
    /// `dmapBias` (0.001).
    pub dmap_bias: f32,
    /// The depth-map filter: `hard`, `pcf` (the default) or `pcss`.
    pub shadow_filter: ShadowFilter,
    /// Where the filter's taps fall: `regular` (the default), `poisson` or `rotated`.
    pub shadow_sampling: ShadowSampling,
    /// `lightRadius` (0; point, spot): the source's radius, world units.
    pub light_radius: f32,
    /// `lightAngle` (0; directional): the source's full angle, degrees.
    pub light_angle: f32,
    /// `shadowRays` (1): shadow rays spread over a source with a size.
    pub shadow_rays: u32,
    /// Light linking: the names of the containers and meshes it lights (all when absent).
    pub links: Option<Vec<String>>,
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
            shadow_color: [0.0; 3],
            use_depth_map_shadows: false,
            use_ray_trace_shadows: false,
            dmap_resolution: 512,
            dmap_filter_size: 1,
            dmap_bias: 0.001,
            shadow_filter: ShadowFilter::default(),
            shadow_sampling: ShadowSampling::default(),
            light_radius: 0.0,
            light_angle: 0.0,
            shadow_rays: 1,
            links: None,
        }
    }
}
