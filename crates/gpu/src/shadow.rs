//! Light and shadow for fluids: the light cache that the volume pass reads — per receiving
//! container and shadowed light, the optical depth towards the light at every vertex of the
//! container's grid — filled either exactly by shadow rays ([`crate::light_cache`], the default)
//! or from Fourier opacity maps (shaders/shadow.wgsl, fom_build.wgsl, fom_bake.wgsl) per light and
//! casting container ([`Method`]).
//!
//! A map covers one caster as tightly as the light allows: an orthographic footprint for
//! directional lights, a perspective frustum around the caster's bounding sphere for point and
//! spot lights outside it, six cube faces for a light inside it. Each map is built once per
//! caster, so which containers shadow which (self_shadowing, casts/receive_shadows, the light's
//! shadow flag: [`nimbus_scene::params::shadows`]) is decided per receiver when the cache sums
//! them, and each caster keeps its own colour (sigma_per_alpha) and shadow_opacity exactly.

use crate::atlas::{self, Uploaded, storage_entry, uniform_entry};
use crate::bindings;
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::Layout;
use crate::light_cache;
use crate::plan::{LightCache, LightRef, Plan};
use crate::scene_block;
use crate::shaders;
use glam::{Mat4, UVec3, Vec3};
use nimbus_scene::params::LightParams;
use nimbus_scene::record;
use nimbus_scene::scene::Scene;
use std::collections::HashMap;
use std::fmt::Write as _;
use wgpu::util::DeviceExt;

/// The size of the Fourier opacity maps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapOptions {
    /// Texels along each side of a map.
    pub size: u32,
    /// Fourier harmonics per texel (2n + 1 coefficients and the texel's depth range).
    pub harmonics: u32,
}

impl Default for MapOptions {
    /// 256² texels, 8 harmonics: chosen by measurement (docs/performance.md §shadows).
    fn default() -> Self {
        Self {
            size: 256,
            harmonics: 8,
        }
    }
}

impl MapOptions {
    /// Floats per map texel: its depth range, then 2n + 1 coefficients.
    fn floats(&self) -> u32 {
        2 * self.harmonics + 3
    }
}

/// One opacity map (`MapParams` in WGSL, generated from this).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct MapParams {
    /// Light-space frame: `u_axis` and `v_axis` span the map, `axis` points away from the light.
    u_axis: Vec3,
    /// [`ORTHOGRAPHIC`] or [`PERSPECTIVE`].
    kind: u32,
    v_axis: Vec3,
    /// The cube face this map is (0–5), or [`SINGLE_FACE`].
    face: u32,
    axis: Vec3,
    /// Orthographic: the footprint's half width; perspective: tan of the half angle.
    extent: f32,
    /// Orthographic: the footprint's centre on the near plane; perspective: the light's position.
    origin: Vec3,
    /// Depth of d = 0 (orthographic: 0, measured from the near plane; perspective: distance).
    near: f32,
    /// The caster's extinction per unit opacity, applied at lookup.
    sigma: Vec3,
    /// Depth of d = 1.
    far: f32,
    /// First float of this map's coefficients in `coefficients`.
    offset: u32,
    /// The casting container.
    caster: u32,
    _pad: [f32; 2],
}
nimbus_scene::record!(MapParams {
    u_axis,
    kind,
    v_axis,
    face,
    axis,
    extent,
    origin,
    near,
    sigma,
    far,
    offset,
    caster,
});

/// One layer of the cache baked from maps (`BakeParams` in WGSL, generated from this).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct BakeParams {
    world_from_texture: Mat4,
    resolution: UVec3,
    /// First z texel of this layer in the light cache.
    origin_z: u32,
    /// The maps to sum: `maps[first_map .. first_map + map_count]`.
    first_map: u32,
    map_count: u32,
    /// The cache's texels a row and rows a slice ([`CacheTarget`]).
    row: u32,
    rows: u32,
}
nimbus_scene::record!(BakeParams {
    world_from_texture,
    resolution,
    origin_z,
    first_map,
    map_count,
    row,
    rows,
});

/// The layout test's view of the map records.
pub(crate) fn mirrored_records() -> Vec<crate::shaders::MirroredRecord> {
    use crate::shaders::mirrored_pod;
    let shader = constants(&MapOptions::default());
    vec![
        mirrored_pod::<MapParams>(shader.clone(), std::mem::size_of::<MapParams>()),
        mirrored_pod::<BakeParams>(shader, std::mem::size_of::<BakeParams>()),
    ]
}

const ORTHOGRAPHIC: u32 = 0;
const PERSPECTIVE: u32 = 1;
const SINGLE_FACE: u32 = 6;

/// Where a light is, for its maps.
#[derive(Clone, Copy, Debug)]
enum Source {
    /// Travelling along this unit direction.
    Directional(Vec3),
    /// At this point.
    Point(Vec3),
}

/// Two unit vectors completing `axis` to an orthonormal frame.
fn frame(axis: Vec3) -> (Vec3, Vec3) {
    let helper = if axis.x.abs() < 0.9 { Vec3::X } else { Vec3::Y };
    let u = axis.cross(helper).normalize();
    (u, axis.cross(u))
}

/// The maps (without offsets) that cover `corners` (a caster's world-space box) from `source`.
fn maps_for(source: Source, corners: &[Vec3; 8], size: u32) -> Vec<MapParams> {
    let map = |kind, face, axis: Vec3, extent, origin, near: f32, far: f32| {
        let (u_axis, v_axis) = frame(axis);
        MapParams {
            u_axis,
            kind,
            v_axis,
            face,
            axis,
            extent,
            origin,
            near,
            sigma: Vec3::ZERO,
            far: far.max(near + 1e-6),
            offset: 0,
            caster: 0,
            _pad: [0.0; 2],
        }
    };
    match source {
        Source::Directional(axis) => {
            let (u, v) = frame(axis);
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for p in corners {
                let l = Vec3::new(p.dot(u), p.dot(v), p.dot(axis));
                lo = lo.min(l);
                hi = hi.max(l);
            }
            let centre = (lo + hi) * 0.5;
            // half a texel of margin so the footprint's edge texels see the caster's edge
            let extent = (hi - lo).truncate().max_element() * 0.5 * (1.0 + 1.0 / size as f32);
            let origin = u * centre.x + v * centre.y + axis * lo.z;
            vec![map(
                ORTHOGRAPHIC,
                SINGLE_FACE,
                axis,
                extent.max(1e-6),
                origin,
                0.0,
                hi.z - lo.z,
            )]
        }
        Source::Point(position) => {
            let centre = corners.iter().copied().sum::<Vec3>() / 8.0;
            let radius = corners
                .iter()
                .map(|p| p.distance(centre))
                .fold(0.0, f32::max);
            let distance = centre.distance(position);
            let far = corners
                .iter()
                .map(|p| p.distance(position))
                .fold(0.0, f32::max);
            if distance > radius * 1.05 {
                // the tangent cone around the bounding sphere, a little wider
                let tan = radius / (distance * distance - radius * radius).sqrt() * 1.01;
                vec![map(
                    PERSPECTIVE,
                    SINGLE_FACE,
                    (centre - position) / distance,
                    tan,
                    position,
                    (distance - radius).max(0.0),
                    far,
                )]
            } else {
                [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z]
                    .into_iter()
                    .enumerate()
                    .map(|(face, axis)| {
                        map(PERSPECTIVE, face as u32, axis, 1.0, position, 0.0, far)
                    })
                    .collect()
            }
        }
    }
}

fn corners(c: &nimbus_scene::fluid::Container) -> [Vec3; 8] {
    let m = c.world_from_texture();
    std::array::from_fn(|k| {
        let u = glam::DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, (k >> 2) as f64);
        m.transform_point3(u).as_vec3()
    })
}

/// `const` lines for the map size, harmonic count and map kinds, and the map records.
fn constants(o: &MapOptions) -> String {
    use bytemuck::Zeroable;
    format!(
        "const MAP_SIZE: u32 = {}u;\nconst HARMONICS: u32 = {}u;\nconst MAP_ORTHOGRAPHIC: u32 = {ORTHOGRAPHIC}u;\nconst MAP_PERSPECTIVE: u32 = {PERSPECTIVE}u;\nconst SINGLE_FACE: u32 = {SINGLE_FACE}u;\n{}{}",
        o.size,
        o.harmonics,
        record::wgsl(&MapParams::zeroed()),
        record::wgsl(&BakeParams::zeroed()),
    )
}

/// The map build shader for a scene (the caster chosen by the `CASTER` override).
pub(crate) fn build_source(up: &Layout, o: &MapOptions) -> String {
    let mut glue = String::from("override CASTER: u32 = 0u;\n");
    for (name, ty, prefix, call) in [
        ("caster", "ContainerParams", "C", "()"),
        ("caster_slot", "Slot", "S", ""),
        ("caster_ramps", "Ramps", "K", "()"),
        ("caster_texture", "TextureParams", "T", "()"),
    ] {
        let _ = write!(glue, "fn {name}() -> {ty} {{\n    switch CASTER {{\n");
        for i in 0..up.params.len() {
            let _ = writeln!(glue, "        case {i}u: {{ return {prefix}{i}{call}; }}");
        }
        let _ = write!(
            glue,
            "        default: {{ return {prefix}0{call}; }}\n    }}\n}}\n"
        );
    }
    [
        shaders::prelude().as_str(),
        &constants(o),
        shaders::SHADING,
        &shaders::permutation(),
        shaders::TEXTURE,
        shaders::VOLUME,
        shaders::SAMPLE,
        &scene_block::constants(up),
        &glue,
        shaders::CUBE,
        shaders::SHADOW,
        shaders::FOM_BUILD,
    ]
    .concat()
}

/// The cache bake shader.
pub fn bake_source(o: &MapOptions) -> String {
    [
        shaders::prelude().as_str(),
        &constants(o),
        shaders::CUBE,
        shaders::SHADOW,
        shaders::CACHE_STORE,
        shaders::FOM_BAKE,
    ]
    .concat()
}

/// Where the light cache's optical depths come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Method {
    /// Shadow rays marched from every cache vertex through the casters
    /// ([`crate::light_cache`]): the reference's quadrature at the vertices.
    #[default]
    Exact,
    /// Fourier opacity maps per light and caster, evaluated at the vertices: cheaper for big
    /// receivers, approximate in dense media (docs/performance.md §shadows).
    FourierOpacityMaps,
}

/// Fills the light cache of `scene`: the optical depth towards each shadowed light at every
/// vertex of each receiving container, by `method`.
pub(crate) fn build(
    gpu: &Gpu,
    scene: &Scene,
    up: &Uploaded,
    method: Method,
    o: &MapOptions,
) -> Result<LightCache, Error> {
    let device = &gpu.device;
    let plan = Plan::new(&up.layout);
    let cache_size = plan.cache_size(&up.layout);
    if let Some(b) = plan.bakes.first() {
        atlas::check_3d(
            gpu,
            "light cache",
            &scene.containers[b.receiver],
            cache_size,
            8,
        )?;
    }
    let size = wgpu::Extent3d {
        width: cache_size.x,
        height: cache_size.y,
        depth_or_array_layers: cache_size.z,
    };
    let cache = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("light cache"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D3,
        format: wgpu::TextureFormat::Rgba16Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    let view = cache.create_view(&wgpu::TextureViewDescriptor::default());
    let mut compile_seconds = 0.0;
    if !plan.bakes.is_empty() {
        let target = CacheTarget::new(gpu, scene, &plan, cache_size)?;
        let compile = std::time::Instant::now();
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("light cache"),
        });
        match method {
            Method::Exact => light_cache::encode(gpu, scene, up, &plan, &target, &mut encoder)?,
            Method::FourierOpacityMaps => {
                encode_maps(gpu, scene, up, &plan, o, &target, &mut encoder)?;
            }
        }
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: &target.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(target.row * TEXEL_BYTES),
                    rows_per_image: Some(target.rows),
                },
            },
            cache.as_image_copy(),
            size,
        );
        compile_seconds = compile.elapsed().as_secs_f64();
        gpu.queue.submit([encoder.finish()]);
        gpu.wait()?;
    }
    Ok(LightCache {
        view,
        layers: plan.layers,
        compile_seconds,
    })
}

/// Bytes of one rgba16float texel of the light cache.
const TEXEL_BYTES: u32 = 8;

/// Bytes of a row of the light cache's staging buffer `width` texels wide: a multiple of 256, as a
/// copy into a texture wants it.
fn cache_row_bytes(width: u64) -> u64 {
    (width * u64::from(TEXEL_BYTES)).next_multiple_of(u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT))
}

/// Bytes of the light cache's staging buffer ([`CacheTarget`]) for a cache of `size` texels.
pub(crate) fn cache_bytes(size: glam::U64Vec3) -> u64 {
    cache_row_bytes(size.x)
        .saturating_mul(size.y)
        .saturating_mul(size.z)
}

/// Where the light cache's passes write: a storage buffer of rgba16float texels, `row` texels a
/// row (a multiple of 256 bytes, as a copy into a texture wants it), `rows` rows a z slice, then
/// copied into the 3D texture the march samples. Not the texture itself: wgpu's GL backend binds
/// only the first z slice of a 3D storage texture (S1b self-shadowed came out at 12.9 dB against
/// the reference on GL llvmpipe).
pub(crate) struct CacheTarget {
    pub buffer: wgpu::Buffer,
    pub row: u32,
    pub rows: u32,
}

impl CacheTarget {
    fn new(gpu: &Gpu, scene: &Scene, plan: &Plan, size: glam::UVec3) -> Result<Self, Error> {
        let row = (cache_row_bytes(u64::from(size.x)) / u64::from(TEXEL_BYTES)) as u32;
        let bytes = cache_bytes(size.as_u64vec3());
        let limit = gpu
            .limits
            .max_storage_buffer_binding_size
            .min(gpu.limits.max_buffer_size);
        if bytes > limit {
            let receiver = plan
                .bakes
                .first()
                .map_or("", |b| scene.containers[b.receiver].name.as_str());
            return Err(Error::OutOfMemory {
                what: format!("the light cache of container `{receiver}`"),
                bytes,
                limit,
            });
        }
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("light cache texels"),
            size: bytes,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Ok(Self {
            buffer,
            row,
            rows: size.y,
        })
    }
}

/// Records the Fourier opacity maps of `plan`'s casters and the bake of every layer from them.
fn encode_maps(
    gpu: &Gpu,
    scene: &Scene,
    up: &Uploaded,
    plan: &Plan,
    o: &MapOptions,
    target: &CacheTarget,
    encoder: &mut wgpu::CommandEncoder,
) -> Result<(), Error> {
    let device = &gpu.device;
    let bake_list = &plan.bakes;
    let up_gpu = up;
    let up = &up_gpu.layout;
    // the maps: one set per (light, caster); a built-in light belongs to its own container
    let source_of = |receiver: usize, light: LightRef| match light {
        LightRef::Builtin => Source::Directional(-up.params[receiver].builtin_light_dir),
        LightRef::Scene(j) => {
            let l: &LightParams = &up.lights[j];
            if l.kind == 0 {
                Source::Directional(l.direction.normalize_or(Vec3::NEG_Y))
            } else {
                Source::Point(l.position)
            }
        }
    };
    let texel_floats = u64::from(o.size * o.size * o.floats());
    let mut maps: Vec<MapParams> = Vec::new();
    let mut sets: HashMap<(LightRef, usize, usize), std::ops::Range<usize>> = HashMap::new();
    for bake in bake_list {
        let (receiver, light) = (bake.receiver, bake.light);
        for &c in &bake.casters {
            // built-in lights are per container: key them by the receiver too
            let owner = if light == LightRef::Builtin {
                receiver
            } else {
                0
            };
            sets.entry((light, c, owner)).or_insert_with(|| {
                let start = maps.len();
                let container = &scene.containers[c];
                for mut m in maps_for(source_of(receiver, light), &corners(container), o.size) {
                    m.offset = (maps.len() as u64 * texel_floats) as u32;
                    m.caster = c as u32;
                    m.sigma = up.params[c].sigma_per_alpha;
                    maps.push(m);
                }
                start..maps.len()
            });
        }
    }
    let coefficient_bytes = maps.len() as u64 * texel_floats * 4;
    let limit = gpu.limits.max_storage_buffer_binding_size;
    if coefficient_bytes > limit {
        return Err(Error::OutOfMemory {
            what: format!(
                "{} Fourier opacity maps of {}x{} texels",
                maps.len(),
                o.size,
                o.size
            ),
            bytes: coefficient_bytes,
            limit,
        });
    }
    let coefficients = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("fourier opacity maps"),
        size: coefficient_bytes,
        usage: wgpu::BufferUsages::STORAGE,
        mapped_at_creation: false,
    });

    // build every map with its caster's pipeline
    let entries = atlas::pass_layout_entries([storage_entry(bindings::COEFFICIENTS, false)]);
    let build = gpu.program("fom build", build_source(up, o), &entries);
    for m in &maps {
        let pipeline = build.pipeline(device, "build", &[("CASTER", f64::from(m.caster))]);
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fom map"),
            contents: bytemuck::bytes_of(m),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let all = up_gpu.bind_entries(
            &uniform,
            [wgpu::BindGroupEntry {
                binding: bindings::COEFFICIENTS,
                resource: coefficients.as_entire_binding(),
            }],
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fom build"),
            layout: &build.layout,
            entries: &all,
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("fom build"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.dispatch_workgroups(o.size.div_ceil(8), o.size.div_ceil(8), 1);
        drop(pass);
    }

    // bake each (receiver, light) layer from the maps of its casters
    let mut records: Vec<MapParams> = Vec::new();
    let mut bakes = Vec::new();
    for bake in bake_list {
        let first = records.len() as u32;
        for &c in &bake.casters {
            let owner = if bake.light == LightRef::Builtin {
                bake.receiver
            } else {
                0
            };
            records.extend_from_slice(&maps[sets[&(bake.light, c, owner)].clone()]);
        }
        let container = &scene.containers[bake.receiver];
        bakes.push(BakeParams {
            world_from_texture: container.world_from_texture().as_mat4(),
            resolution: up.cache_cells[bake.receiver],
            origin_z: bake.origin_z,
            first_map: first,
            map_count: records.len() as u32 - first,
            row: target.row,
            rows: target.rows,
        });
    }
    let record_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("fom records"),
        contents: bytemuck::cast_slice(&records),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let bake = gpu.program(
        "fom bake",
        bake_source(o),
        &[
            uniform_entry(bindings::UNIFORM),
            storage_entry(bindings::BAKE_MAPS, true),
            storage_entry(bindings::BAKE_COEFFICIENTS, true),
            atlas::cache_storage_entry(bindings::BAKE_CACHE),
        ],
    );
    let pipeline = bake.pipeline(device, "main", &[]);
    for b in &bakes {
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("fom bake"),
            contents: bytemuck::bytes_of(b),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("fom bake"),
            layout: &bake.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: bindings::UNIFORM,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::BAKE_MAPS,
                    resource: record_buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::BAKE_COEFFICIENTS,
                    resource: coefficients.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::BAKE_CACHE,
                    resource: target.buffer.as_entire_binding(),
                },
            ],
        });
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("fom bake"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        let v = b.resolution + 1;
        pass.dispatch_workgroups(v.x.div_ceil(4), v.y.div_ceil(4), v.z.div_ceil(4));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_hold_their_caster() {
        // a unit box at the origin, seen from a directional light, a far point light, a point
        // light inside: every corner lands on a map with depth in [0, 1]
        let corners: [Vec3; 8] = std::array::from_fn(|k| {
            Vec3::new((k & 1) as f32, ((k >> 1) & 1) as f32, (k >> 2) as f32) - 0.5
        });
        for source in [
            Source::Directional(Vec3::new(1.0, -1.0, -0.5).normalize()),
            Source::Point(Vec3::new(2.0, 3.0, 1.0)),
            Source::Point(Vec3::new(0.1, 0.0, 0.2)),
        ] {
            let maps = maps_for(source, &corners, 256);
            for p in corners.iter().map(|c| *c * 0.999) {
                let hit = maps.iter().any(|m| {
                    let rel = p - m.origin;
                    let along = rel.dot(m.axis);
                    let (xy, d) = if m.kind == ORTHOGRAPHIC {
                        (
                            glam::Vec2::new(rel.dot(m.u_axis), rel.dot(m.v_axis)) / m.extent,
                            along / (m.far - m.near),
                        )
                    } else {
                        (
                            glam::Vec2::new(rel.dot(m.u_axis), rel.dot(m.v_axis))
                                / (along * m.extent),
                            (rel.length() - m.near) / (m.far - m.near),
                        )
                    };
                    (m.kind == ORTHOGRAPHIC || along > 0.0)
                        && xy.abs().max_element() <= 1.0
                        && (-1e-4..=1.0001).contains(&d)
                });
                assert!(hit, "{source:?}: {p} is on no map");
            }
        }
    }
}
