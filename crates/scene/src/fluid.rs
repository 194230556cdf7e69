//! A fluid container: its grids, placement and Maya fluidShape shading attributes.

use crate::grid::{Grids, Interpolation};
use crate::ramp::{Ramp, RampEntry, RampInterp};
use crate::shading::{Dropoff, Input};
use glam::{DMat4, DVec3, Vec3};
use std::sync::Arc;

/// The shading attributes of a Maya fluidShape, with Maya's defaults. Names are Maya's long names in
/// snake_case; docs/scene-format.md lists each with its Maya name.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FluidShading {
    /// `densityScale` (0.5): multiplies density before shading.
    pub density_scale: f32,
    /// `temperatureScale` (1).
    pub temperature_scale: f32,
    /// `fuelScale` (1).
    pub fuel_scale: f32,
    /// `pressureScale` (1).
    pub pressure_scale: f32,
    /// `velocityScale` (1, 1, 1): used by the speed input.
    pub velocity_scale: [f32; 3],
    /// `color` ramp: the scattering colour (white).
    pub color: Ramp<Vec3>,
    /// `colorInput` (constant).
    pub color_input: Input,
    /// `colorInputBias` (0).
    pub color_input_bias: f32,
    /// `incandescence` ramp: emission (black → orange → yellow over temperature).
    pub incandescence: Ramp<Vec3>,
    /// `incandescenceInput` (temperature).
    pub incandescence_input: Input,
    /// `incandescenceInputBias` (0).
    pub incandescence_input_bias: f32,
    /// `opacity` ramp (linear 0 → 0, 1 → 1).
    pub opacity: Ramp<f32>,
    /// `opacityInput` (density).
    pub opacity_input: Input,
    /// `opacityInputBias` (0).
    pub opacity_input_bias: f32,
    /// `transparency` RGB (0.25 grey): σ = α·(1 − τ)/τ per channel.
    pub transparency: [f32; 3],
    /// `dropoffShape` (cube).
    pub dropoff_shape: Dropoff,
    /// `edgeDropoff` (0.05): width of the soft edge.
    pub edge_dropoff: f32,
    /// `quality` (1): march samples per voxel.
    pub quality: f32,
    /// `renderInterpolator` (linear).
    pub render_interpolator: Interpolation,
    /// `selfShadowing` (false).
    pub self_shadowing: bool,
    /// `shadowOpacity` (0.5): 0 no shadow, 0.5 the fluid's own extinction, 1 black.
    pub shadow_opacity: f32,
    /// `shadowDiffusion` (0): softens shadows (GPU opacity maps; the reference ignores it).
    pub shadow_diffusion: f32,
    /// `realLights` (true): off lights the fluid with one built-in directional light.
    pub real_lights: bool,
    /// `directionalLight` (0.5, 0.8, 0.5): world direction towards the built-in light.
    pub directional_light: [f32; 3],
    /// `lightBrightness` (1): intensity of the built-in light.
    pub light_brightness: f32,
    /// `lightColor` (white): colour of the built-in light.
    pub light_color: [f32; 3],
    /// `ambientBrightness` (0): a constant, unshadowed light inside the fluid.
    pub ambient_brightness: f32,
    /// `ambientColor` (0.5, 0.7, 1.0).
    pub ambient_color: [f32; 3],
    /// `castsShadows` (true): whether this fluid shadows other fluids.
    pub casts_shadows: bool,
    /// `receiveShadows` (true): whether other fluids shadow this one.
    pub receive_shadows: bool,
    /// The built-in texture (`textureType` and its attributes; off by default).
    pub texture: crate::texture::Texture,
}

impl Default for FluidShading {
    fn default() -> Self {
        let entry = |position, value: [f32; 3]| RampEntry {
            position,
            value: Vec3::from(value),
            interp: RampInterp::Linear,
        };
        Self {
            density_scale: 0.5,
            temperature_scale: 1.0,
            fuel_scale: 1.0,
            pressure_scale: 1.0,
            velocity_scale: [1.0; 3],
            color: Ramp::constant(Vec3::ONE),
            color_input: Input::Constant,
            color_input_bias: 0.0,
            incandescence: Ramp::new(vec![
                entry(0.0, [0.0, 0.0, 0.0]),
                entry(0.8, [0.9, 0.2, 0.0]),
                entry(1.0, [1.5, 1.0, 0.3]),
            ]),
            incandescence_input: Input::Temperature,
            incandescence_input_bias: 0.0,
            opacity: Ramp::linear(&[(0.0, 0.0), (1.0, 1.0)]),
            opacity_input: Input::Density,
            opacity_input_bias: 0.0,
            transparency: [0.25; 3],
            dropoff_shape: Dropoff::Cube,
            edge_dropoff: 0.05,
            quality: 1.0,
            render_interpolator: Interpolation::Linear,
            self_shadowing: false,
            shadow_opacity: 0.5,
            shadow_diffusion: 0.0,
            real_lights: true,
            directional_light: [0.5, 0.8, 0.5],
            light_brightness: 1.0,
            light_color: [1.0; 3],
            ambient_brightness: 0.0,
            ambient_color: [0.5, 0.7, 1.0],
            casts_shadows: true,
            receive_shadows: true,
            texture: crate::texture::Texture::default(),
        }
    }
}

/// A fluid container ready to render: grids, size, placement and shading.
#[derive(Clone, Debug)]
pub struct Container {
    /// A name for messages (the scene's or the file's).
    pub name: String,
    /// The grids (shared: a sequence of frames or several containers may hold the same).
    pub grids: Arc<Grids>,
    /// Maya `resolution`: voxels per axis. The grids have this resolution; a container without
    /// grids (shaded by gradient inputs only) still marches at its voxel size.
    pub resolution: glam::UVec3,
    /// Maya `dimensions`: the container's size in local units, centred on the local origin.
    pub dimensions: DVec3,
    /// `world_from_local`: the container's transform (local units → world).
    pub world_from_local: DMat4,
    /// The shading attributes.
    pub shading: FluidShading,
    /// The scene's lights (by index) that do not light it (light linking; none by default).
    pub unlit_by: Vec<usize>,
}

impl Container {
    /// `world_from_texture`: texture space is the unit cube, u = local/D + ½.
    pub fn world_from_texture(&self) -> DMat4 {
        self.world_from_local
            * DMat4::from_translation(-0.5 * self.dimensions)
            * DMat4::from_scale(self.dimensions)
    }

    /// The march step Δ in local units: the smallest voxel size over quality.
    pub fn step_local(&self) -> f64 {
        let voxel = self.dimensions / self.resolution.as_dvec3();
        voxel.min_element() / f64::from(self.shading.quality.max(1e-3))
    }

    /// The shadow rays' step in local units: the smallest voxel size, or the march step where
    /// quality is under 1. Quality is the camera ray's samples per voxel; a shadow is resolved per
    /// voxel (the GPU caches it at the voxel vertices, finer only where that saves its exact near
    /// samples), so sampling it finer than a voxel costs
    /// quality× the work for detail the cache cannot hold [choice] (docs/shading.md §quality).
    pub fn shadow_step_local(&self) -> f64 {
        let voxel = self.dimensions / self.resolution.as_dvec3();
        voxel.min_element() / f64::from(self.shading.quality.clamp(1e-3, 1.0))
    }
}
