//! The binding numbers of bind group 0, named once: Rust's layout entries use these constants and
//! the WGSL reads them from the prelude (`BINDING_*`, shaders::prelude). Every pass that reads the
//! volume (march, light cache, opacity-map build) shares bindings 0–5 and 9 (the scene's values); a
//! pass's own resources start at 6.

/// The pass's own uniform record (FrameParams, CacheLayer, MapParams).
pub const UNIFORM: u32 = 0;
/// The brick occupancy table.
pub const BRICKS: u32 = 1;
/// The grid atlas.
pub const GRIDS: u32 = 2;
/// The velocity / falloff atlas.
pub const EXTRAS: u32 = 3;
/// The ramp atlas.
pub const RAMPS: u32 = 4;
/// The linear clamp sampler.
pub const SAMPLER: u32 = 5;
/// The scene's values (scene_block::values): every pass that reads the volume.
pub const VALUES: u32 = 9;
/// The march's surfaces (crate::surfaces): the hierarchy's nodes.
pub const SURFACE_NODES: u32 = 10;
/// The march's surfaces: the triangles.
pub const SURFACE_TRIANGLES: u32 = 11;
/// The march's surfaces: the materials.
pub const SURFACE_MATERIALS: u32 = 12;
/// The march's surfaces: texture coordinates, vertex colours and colour-map texels.
pub const SURFACE_EXTRA: u32 = 13;
/// The meshes' depth maps (crate::depth_maps): the Depth32Float array.
pub const DEPTH_MAPS: u32 = 14;
/// The depth maps' views (a uniform array).
pub const DEPTH_VIEWS: u32 = 15;
/// The visibility pass's image (crate::visibility): each output pixel's nearest triangle.
pub const VISIBILITY: u32 = 16;
/// The light cache: read by the march, written by the light-cache pass.
pub const LIGHT_CACHE: u32 = 6;
/// The march's accumulation buffer.
pub const ACCUMULATION: u32 = 7;
/// The light-cache sweep's ring of slices.
pub const RING: u32 = 7;
/// The light-cache sweep's slice record (dynamic offset).
pub const SWEEP_SLICE: u32 = 8;
/// An opacity-map build's coefficients.
pub const COEFFICIENTS: u32 = 6;
/// The opacity-map bake's maps (its records), after its uniform.
pub const BAKE_MAPS: u32 = 1;
/// The opacity-map bake's coefficients.
pub const BAKE_COEFFICIENTS: u32 = 2;
/// The opacity-map bake's light cache (written).
pub const BAKE_CACHE: u32 = 3;
/// The upsample pass's source (the accumulation), after its uniform.
pub const UPSAMPLE_SOURCE: u32 = 1;
/// The upsample pass's output image.
pub const UPSAMPLE_OUTPUT: u32 = 2;

/// Every binding with its WGSL name, for the prelude.
pub const ALL: [(&str, u32); 24] = [
    ("DEPTH_MAPS", DEPTH_MAPS),
    ("VISIBILITY", VISIBILITY),
    ("DEPTH_VIEWS", DEPTH_VIEWS),
    ("SURFACE_NODES", SURFACE_NODES),
    ("SURFACE_EXTRA", SURFACE_EXTRA),
    ("SURFACE_TRIANGLES", SURFACE_TRIANGLES),
    ("SURFACE_MATERIALS", SURFACE_MATERIALS),
    ("VALUES", VALUES),
    ("UNIFORM", UNIFORM),
    ("BRICKS", BRICKS),
    ("GRIDS", GRIDS),
    ("EXTRAS", EXTRAS),
    ("RAMPS", RAMPS),
    ("SAMPLER", SAMPLER),
    ("LIGHT_CACHE", LIGHT_CACHE),
    ("ACCUMULATION", ACCUMULATION),
    ("RING", RING),
    ("SWEEP_SLICE", SWEEP_SLICE),
    ("COEFFICIENTS", COEFFICIENTS),
    ("BAKE_MAPS", BAKE_MAPS),
    ("BAKE_COEFFICIENTS", BAKE_COEFFICIENTS),
    ("BAKE_CACHE", BAKE_CACHE),
    ("UPSAMPLE_SOURCE", UPSAMPLE_SOURCE),
    ("UPSAMPLE_OUTPUT", UPSAMPLE_OUTPUT),
];
