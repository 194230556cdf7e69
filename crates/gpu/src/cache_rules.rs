//! How fine each receiver's light cache is, and whether the volume pass marches its first shadow
//! samples exactly (near samples) before reading the cache: rules of the scene alone, read by the
//! atlas layout, the light cache and the march alike.

use glam::UVec3;
use nimbus_scene::params::ContainerParams;

/// Optical depth at which the cache clamps: e^−16 ≈ 1e-7 is past the reference's shadow cut-off
/// (a shadow ray stops at transmittance 1e-5), so a clamped vertex changes no image.
pub const TAU_CAP: f32 = 16.0;

/// Vertices one cache layer may hold: a bigger receiver gets a coarser cache ([`cells`]).
const MAX_CACHE_VERTICES: u64 = 1 << 22;

/// The cache cells per axis of a receiver of `resolution` voxels: one per voxel, or one per
/// s voxels (s the smallest integer that keeps the vertices within [`MAX_CACHE_VERTICES`], 161³):
/// a 256³ grid's shadows are cached at 128³ cells. The march itself stays at full resolution;
/// only the optical depth towards the light, an integral and smoother than the grid, is coarser.
pub(crate) fn cells(resolution: UVec3) -> UVec3 {
    let vertices = |c: UVec3| (c + 1).as_u64vec3().element_product();
    let mut stride = 1;
    loop {
        let c = (resolution + stride - 1) / stride;
        if vertices(c) <= MAX_CACHE_VERTICES || c.max_element() <= 1 {
            return c.max(UVec3::ONE);
        }
        stride += 1;
    }
}

/// How many of a receiver's own shadow samples the volume pass marches exactly before it reads
/// the cache (march.wgsl `near_transmittance`): none for a thin, smooth medium, whose optical
/// depth the vertex cache interpolates well; [`NEAR_STEPS`] where one step can hold a large
/// optical depth (the cloud of the shared data: 25 → 34 dB unjittered, 28 → 44 dB converged), or
/// where a texture on opacity has detail finer than two cache cells (BillowyClouds.ma: 33 → 45
/// dB; a texture the cells resolve, such as 4 octaves of Perlin at frequency 4 on S1b, needs none).
pub(crate) fn near_steps(
    c: &nimbus_scene::fluid::Container,
    p: &ContainerParams,
    texture: &nimbus_scene::texture::TextureParams,
) -> u32 {
    if texture.gains.z != 0.0 {
        // the finest frequency (cycles per local unit) against the largest cell side
        let scale = (0..3)
            .map(|k| texture.lookup.col(k).length())
            .fold(0.0f32, f32::max);
        let finest = scale
            * texture.shape.w.abs()
            * texture
                .frequency_ratio
                .abs()
                .max(1.0)
                .powi(texture.octaves.saturating_sub(1).min(30) as i32);
        let cell = (c.dimensions.as_vec3() / cells(c.resolution).as_vec3()).max_element();
        if finest * cell >= 0.5 || !finest.is_finite() {
            return NEAR_STEPS;
        }
    }
    if dense(c, p) { NEAR_STEPS } else { 0 }
}

/// Whether one shadow step of the container can hold an optical depth over [`NEAR_THRESHOLD`].
pub(crate) fn dense(c: &nimbus_scene::fluid::Container, p: &ContainerParams) -> bool {
    let alpha_max = opacity_max(c);
    alpha_max * p.sigma_per_alpha.max_element() * p.shadow_scale * p.shadow_step_local
        > NEAR_THRESHOLD
}

/// The largest opacity the container's grids can produce: its opacity ramp up to the largest input
/// the grids hold (the whole ramp where the input is not a grid, or a bias or texture reshapes it).
fn opacity_max(c: &nimbus_scene::fluid::Container) -> f32 {
    use nimbus_scene::shading::Input;
    let s = &c.shading;
    let g = &c.grids;
    let max = |grid: &Option<nimbus_scene::grid::ScalarGrid>, scale: f32| {
        grid.as_ref()
            .map_or(0.0, |g| g.data().iter().fold(0.0f32, |m, &v| m.max(v)))
            * scale
    };
    let input_max = match s.opacity_input {
        _ if s.opacity_input_bias != 0.0 || s.texture.params().gains.z != 0.0 => f32::INFINITY,
        Input::Density => max(&g.density, s.density_scale),
        Input::Temperature => max(&g.temperature, s.temperature_scale),
        Input::Fuel => max(&g.fuel, s.fuel_scale),
        Input::Pressure => max(&g.pressure, s.pressure_scale),
        Input::DensityAndFuel => max(&g.density, s.density_scale) + max(&g.fuel, s.fuel_scale),
        _ => f32::INFINITY,
    };
    let ramp = &s.opacity;
    ramp.entries()
        .iter()
        .filter(|e| e.position <= input_max)
        .map(|e| e.value)
        .fold(ramp.eval(input_max.min(1.0e6)), f32::max)
}

/// Optical depth per step above which a receiver gets exact near shadow samples.
const NEAR_THRESHOLD: f32 = 0.25;
/// The near samples such a receiver marches.
const NEAR_STEPS: u32 = 4;
