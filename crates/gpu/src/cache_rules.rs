//! How fine each receiver's light cache is, and whether the volume pass marches its first shadow
//! samples exactly (near samples) before reading the cache: rules of the scene alone, read by the
//! atlas layout, the light cache and the march alike.

use glam::UVec3;
use nimbus_scene::params::ContainerParams;

/// Optical depth at which the cache clamps: e^−16 ≈ 1e-7 is past the reference's shadow cut-off
/// (a shadow ray stops at transmittance 1e-5), so a clamped vertex changes no image.
pub const TAU_CAP: f32 = 16.0;

/// Vertices one cache layer may hold: a bigger receiver gets a coarser cache ([`cells`]).
pub(crate) const MAX_CACHE_VERTICES: u64 = 1 << 22;

/// The cache cells per axis of a receiver of `resolution` voxels: one per voxel, or one per
/// s voxels (s the smallest integer that keeps the vertices within [`MAX_CACHE_VERTICES`], 161³):
/// a 256³ grid's shadows are cached at 128³ cells. The march itself stays at full resolution;
/// only the optical depth towards the light, an integral and smoother than the grid, is coarser.
pub(crate) fn cells(resolution: UVec3) -> UVec3 {
    let mut stride = 1;
    loop {
        let c = (resolution + stride - 1) / stride;
        if vertices(c) <= MAX_CACHE_VERTICES || c.max_element() <= 1 {
            return c.max(UVec3::ONE);
        }
        stride += 1;
    }
}

/// The vertices of a cache layer of `cells` (a vertex-centred cache: cells + 1 a side).
pub(crate) fn vertices(cells: UVec3) -> u64 {
    (cells + 1).as_u64vec3().element_product()
}

/// How many of a receiver's own shadow samples the volume pass marches exactly before it reads
/// the cache (march.wgsl `near_transmittance`), for a cache of `cells`: none for a thin, smooth
/// medium, whose optical depth the vertex cache interpolates well; [`NEAR_STEPS`] where one cell
/// can hold a large optical depth ([`dense`]: the cloud of the shared data 25 → 34 dB unjittered,
/// 28 → 44 dB converged), or where a texture on opacity has detail finer than two cells (any
/// octave: [`texture_unresolved`] with share 0; BillowyClouds.ma 33 → 45 dB). A finer cache can
/// make them unnecessary ([`finer_cells`]). `step_depth` is the container's [`step_depth`].
pub(crate) fn near_steps(
    c: &nimbus_scene::fluid::Container,
    texture: &nimbus_scene::texture::TextureParams,
    step_depth: f32,
    cells: UVec3,
) -> u32 {
    if needs_near(c, texture, step_depth, cells, 0.0) {
        NEAR_STEPS
    } else {
        0
    }
}

/// Whether a cache of `cells` needs near samples: a dense cell, or texture octaves finer than two
/// cells carrying more than `share` of the texture's amplitude.
fn needs_near(
    c: &nimbus_scene::fluid::Container,
    texture: &nimbus_scene::texture::TextureParams,
    step_depth: f32,
    cells: UVec3,
    share: f32,
) -> bool {
    let cell = (c.dimensions.as_vec3() / cells.as_vec3()).max_element();
    let per_voxel = (cells.as_vec3() / c.resolution.as_vec3()).min_element();
    texture_unresolved(texture, cell, share) || dense(step_depth, per_voxel)
}

/// The most cells a voxel side a refined cache has ([`finer_cells`]).
pub(crate) const MAX_REFINE: u32 = 8;

/// The cells of a cache finer than the grid that needs no near samples: the fewest whole cells a
/// voxel side, 2 to [`MAX_REFINE`], at which no cell is [`dense`] and the texture's octaves finer
/// than two cells carry at most [`UNRESOLVED_SHARE`] of it, within the vertex budget unstrided
/// and accepted by `fits`, for a container whose faces hold little ([`faces_thin`]); `None` where
/// there is none.
pub(crate) fn finer_cells(
    c: &nimbus_scene::fluid::Container,
    p: &ContainerParams,
    texture: &nimbus_scene::texture::TextureParams,
    step_depth: f32,
    fits: impl Fn(UVec3) -> bool,
) -> Option<UVec3> {
    // past this no refined cache is within the vertex budget (nor a 3D texture's side)
    if c.resolution.max_element() > 1024 {
        return None;
    }
    let mut finer = (2..=MAX_REFINE)
        .map(|f| c.resolution * f)
        .take_while(|&n| cells(n) == n && fits(n))
        .peekable();
    // the faces are asked only where a finer cache could be had
    if finer.peek().is_none() || !faces_thin(c, p) {
        return None;
    }
    finer.find(|&n| !needs_near(c, texture, step_depth, n, UNRESOLVED_SHARE))
}

/// Whether the container's faces hold at most [`NEAR_THRESHOLD`] of optical depth a shadow step at
/// each of their vertices (the reference's extinction there: grids, ramps, dropoff, texture). A
/// finer cache converges on the reference's shadows where the medium fades out towards the faces
/// (the 32³ box at 0.31 a step inside a sphere dropoff of edge 0.05: 47.4, 54.9, 64.4 dB at 1, 2
/// and 4 cells a voxel without near samples, 59.1 dB with them at 1), not where it stops at full
/// strength at a face (the box with no dropoff: 34.5, 33.8, 38.9 dB against 54.2; jittered at 256
/// spp 41.2, 40.3, 43.5 against 47.7), where the optical depth jumps by a whole step's at the
/// face and a vertex's shadow ray and the reference's from a sample beside it end on different
/// steps.
pub(crate) fn faces_thin(c: &nimbus_scene::fluid::Container, p: &ContainerParams) -> bool {
    let volume = nimbus_reference::Volume::new(c);
    let per_sigma = p.shadow_scale * p.shadow_step_local;
    face_vertices(c.resolution).all(|u| volume.sigma(u).max_element() * per_sigma <= NEAR_THRESHOLD)
}

/// The texture positions of the vertices on the six faces of a grid of `n` voxels (an edge's
/// vertices on each face they border).
fn face_vertices(n: UVec3) -> impl Iterator<Item = glam::Vec3> {
    (0..3).flat_map(move |a| {
        let (b, d) = ((a + 1) % 3, (a + 2) % 3);
        (0..=n[b]).flat_map(move |i| {
            (0..=n[d]).flat_map(move |j| {
                [0.0, 1.0].map(|side| {
                    let mut u = glam::Vec3::ZERO;
                    u[a] = side;
                    u[b] = i as f32 / n[b] as f32;
                    u[d] = j as f32 / n[d] as f32;
                    u
                })
            })
        })
    })
}

/// Whether a texture on opacity has detail a cache of `cell` (its largest side, local units)
/// misses: whether its octaves finer than two cells (a frequency of half a cycle a cell or more,
/// in cycles per local unit) carry more than `share` of its amplitude (octave k has amplitude
/// ratio^k). A texture the cells resolve, such as 4 octaves of Perlin at frequency 4 on S1b, needs
/// no near samples. For a finer cache ([`UNRESOLVED_SHARE`], ⅛): Blast.ma's third octave (13 % of
/// the first's amplitude, 9 % of the sum) left out of a 4-cells-a-voxel cache costs nothing
/// measurable (54.8 dB with near samples, 55.0 without); at ratio 0.7 (22 %) 56.5 → 54.5 dB, and
/// BillowyClouds.ma with 3 octaves (23 %) 48.1 → 42.2 dB, so both keep theirs.
pub(crate) fn texture_unresolved(
    texture: &nimbus_scene::texture::TextureParams,
    cell: f32,
    share: f32,
) -> bool {
    if texture.gains.z == 0.0 {
        return false;
    }
    // cycles per local unit of the first octave along the texture's most compressed axis
    let scale = (0..3)
        .map(|k| texture.lookup.col(k).length())
        .fold(0.0f32, f32::max);
    let mut frequency = scale * texture.shape.w.abs();
    let (mut amplitude, mut total, mut unresolved) = (1.0f32, 0.0f32, 0.0f32);
    for _ in 0..texture.octaves.min(30) {
        total += amplitude;
        // NaN (an infinite frequency times a cell) counts as unresolved
        if frequency * cell >= 0.5 || (frequency * cell).is_nan() {
            unresolved += amplitude;
        }
        frequency *= texture.frequency_ratio.abs().max(1.0);
        amplitude *= texture.shape.y.abs();
    }
    // an amplitude sum past f32 counts as unresolved
    !total.is_finite() || unresolved > share * total
}

/// Whether one cache cell of a container whose shadow step can hold `step_depth` ([`step_depth`];
/// `per_voxel` cells a voxel side) can hold an optical depth over [`NEAR_THRESHOLD`]: the step's
/// (one voxel at quality 1), over the cells a voxel. A cache coarser than the grid is judged by
/// the step, as the march samples the voxels.
/// On the S1 smoke at 32³ with σ = 30 (0.94 a step), the cache at 1, 2 and 4 cells a voxel without
/// near samples is 45.9, 52.4 and 59.0 dB from the reference, with them at 1 cell 58.0 dB; at
/// σ = 99 (3.1 a step; 0.77 a cell at 4) 37.5, 43.6, 50.9 against 54.5.
pub(crate) fn dense(step_depth: f32, per_voxel: f32) -> bool {
    step_depth / per_voxel.max(1.0) > NEAR_THRESHOLD
}

/// The largest optical depth one shadow step of the container can hold: [`opacity_max`] ×
/// sigma_per_alpha × shadow_scale × the step (a pass over its grids: computed once a container).
pub(crate) fn step_depth(c: &nimbus_scene::fluid::Container, p: &ContainerParams) -> f32 {
    opacity_max(c) * p.sigma_per_alpha.max_element() * p.shadow_scale * p.shadow_step_local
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
/// The share of a texture's amplitude a cache may leave unresolved ([`texture_unresolved`]).
const UNRESOLVED_SHARE: f32 = 0.125;

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_scene::texture::Texture;

    /// Blast.ma's texture on opacity (frequency 2, 3 octaves, frequency ratio 3) at amplitude
    /// ratio `ratio`.
    fn blast(ratio: f32) -> nimbus_scene::texture::TextureParams {
        Texture {
            opacity_texture: true,
            frequency: 2.0,
            frequency_ratio: 3.0,
            depth_max: 3,
            ratio,
            ..Texture::default()
        }
        .params()
    }

    #[test]
    fn a_texture_is_unresolved_where_its_fine_octaves_carry_an_eighth_of_it() {
        // cells of 1/16: octaves at 0.125, 0.375 and 1.125 cycles a cell; the third carries
        // 0.36² / (1 + 0.36 + 0.36²) = 8.8 % at ratio 0.36, 22 % at 0.7
        assert!(!texture_unresolved(
            &blast(0.36),
            1.0 / 16.0,
            UNRESOLVED_SHARE
        ));
        assert!(texture_unresolved(
            &blast(0.7),
            1.0 / 16.0,
            UNRESOLVED_SHARE
        ));
        // cells of 1/4: every octave at half a cycle a cell or more
        assert!(texture_unresolved(&blast(0.36), 0.25, UNRESOLVED_SHARE));
        // without a finer cache any unresolved octave counts
        assert!(texture_unresolved(&blast(0.36), 1.0 / 16.0, 0.0));
        // finer than 1/36: all resolved; a texture off opacity never matters
        assert!(!texture_unresolved(&blast(0.7), 1.0 / 40.0, 0.0));
        let colour_only = Texture {
            opacity_texture: false,
            color_texture: true,
            ..Texture::default()
        };
        assert!(!texture_unresolved(&colour_only.params(), 1.0, 0.0));
        // past f32: unresolved, not silently resolved
        assert!(texture_unresolved(
            &blast(1e30),
            1.0 / 40.0,
            UNRESOLVED_SHARE
        ));
    }
}
