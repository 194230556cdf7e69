//! The volume pass on the GPU: uploads a scene's grids, ramps and brick occupancy once, builds a
//! march pipeline specialised for the scene (shaders/march.wgsl) and renders frames from it.
//!
//! Grids live in two rgba16float 3D atlases, containers stacked along z (density, temperature,
//! fuel, pressure; velocity ⊙ velocity_scale and falloff); the shader clamps each lookup to its own
//! container's voxel centres, so filtering never bleeds between containers. Ramps are baked to
//! [`RAMP_TEXELS`] texels, three rows per container. Shadowed lights come from the light cache
//! that [`crate::shadow`] fills.

use crate::device::Gpu;
use crate::shaders;
use crate::shadow;
use glam::{Mat4, UVec3, Vec3, Vec4};
use half::f16;
use nimbus_scene::image::Image;
use nimbus_scene::occupancy::Occupancy;
use nimbus_scene::params::{ContainerParams, FrameParams, LightParams};
use nimbus_scene::scene::Scene;
use nimbus_scene::texture::TextureParams;
use std::fmt::Write as _;
use wgpu::util::DeviceExt;

/// Containers one march handles (the shader is unrolled over them).
pub const MAX_CONTAINERS: usize = 8;
/// Texels per baked ramp row.
pub const RAMP_TEXELS: u32 = 1024;
/// `Slot::brick_offset` of a container without a brick table.
const EVERYWHERE: u32 = u32::MAX;

/// Why a scene cannot be rendered on this adapter.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// More containers than one march takes.
    #[error("the scene has {0} containers; the GPU march takes at most {MAX_CONTAINERS}")]
    TooManyContainers(usize),
    /// A grid atlas would exceed the adapter's 3D texture size.
    #[error(
        "container `{container}` ({}x{}x{} voxels): the {what} would be {}x{}x{} texels, over the adapter's 3D texture limit of {limit}",
        resolution[0], resolution[1], resolution[2], size[0], size[1], size[2]
    )]
    TooLarge {
        /// The container that overflowed it.
        container: String,
        /// Its grid resolution.
        resolution: [u32; 3],
        /// Which texture.
        what: &'static str,
        /// The texture's size.
        size: [u32; 3],
        /// `max_texture_dimension_3d`.
        limit: u32,
    },
    /// A buffer or texture would exceed the adapter's memory limits.
    #[error("{what} needs {bytes} bytes, over the adapter's limit of {limit} bytes")]
    OutOfMemory {
        /// What it is.
        what: String,
        /// Its size.
        bytes: u64,
        /// The limit.
        limit: u64,
    },
    /// The device was lost, ran out of memory or a readback failed.
    #[error("the GPU failed: {0}")]
    Device(String),
}

/// Where one container sits in the atlases (mirrors `Slot` in march.wgsl).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Slot {
    /// First z texel of its grids in the atlases.
    pub origin_z: u32,
    /// First entry of its bricks in the brick table, or [`EVERYWHERE`].
    pub brick_offset: u32,
    /// Bricks per axis.
    pub bricks: UVec3,
}

/// A ramp as one linear segment (p0, v0, p1, v1), values widened to vec4.
pub(crate) type Segment = (f32, Vec4, f32, Vec4);

/// Where a scene's containers go in the atlases, and their records: what the shaders are
/// specialised from (no GPU needed).
pub(crate) struct Layout {
    pub params: Vec<ContainerParams>,
    pub lights: Vec<LightParams>,
    pub slots: Vec<Slot>,
    /// Width, height and depth of the grid atlases.
    pub atlas: UVec3,
    /// Every container's brick flags, one u32 each.
    pub brick_table: Vec<u32>,
    /// Per container, its colour, incandescence and opacity ramps where the shader evaluates them
    /// without a fetch: (p0, v0, p1, v1) of a one-segment ramp, or its value at a constant input.
    pub analytic_ramps: Vec<[Option<Segment>; 3]>,
    /// Whether no container reads temperature, fuel or pressure: the grid atlas then holds only
    /// density (r16float), a cheaper fetch.
    pub density_only: bool,
    /// Per container, its built-in texture (gains 0 where a toggle is off).
    pub textures: Vec<TextureParams>,
    /// Per container, the shadow samples the march takes exactly before it reads the light cache
    /// ([`crate::light_cache::near_steps`]).
    pub near_steps: Vec<u32>,
    /// Per container, its shadow_diffusion in [0, 1].
    pub diffusion: Vec<f32>,
    /// Per container, the cells of its light cache layers ([`crate::light_cache::cells`]).
    pub cache_cells: Vec<UVec3>,
}

impl Layout {
    pub fn new(scene: &Scene) -> Self {
        let containers = &scene.containers;
        let atlas_xy = containers
            .iter()
            .fold(UVec3::ONE, |m, c| m.max(c.resolution.with_z(1)));
        let mut depth = 0u32;
        let mut slots = Vec::with_capacity(containers.len());
        let mut brick_table = Vec::new();
        let mut params = Vec::with_capacity(containers.len());
        for (i, c) in containers.iter().enumerate() {
            let p = ContainerParams::new(c, 3 * i as u32);
            let occupancy = Occupancy::new(c, c.shading.render_interpolator);
            let brick_offset = match occupancy.occupied() {
                Some(flags) => {
                    let start = brick_table.len() as u32;
                    brick_table.extend(flags.iter().map(|&f| u32::from(f)));
                    start
                }
                None => EVERYWHERE,
            };
            slots.push(Slot {
                origin_z: depth,
                brick_offset,
                bricks: occupancy.bricks(),
            });
            params.push(p);
            depth = depth.saturating_add(c.resolution.z);
        }
        if brick_table.is_empty() {
            brick_table.push(0);
        }
        let analytic_ramps = containers
            .iter()
            .map(|c| {
                let s = &c.shading;
                let t = &s.texture;
                let textured = [
                    t.color_texture && t.color_tex_gain != 0.0,
                    t.incand_texture && t.incand_tex_gain != 0.0,
                    t.opacity_texture && t.opacity_tex_gain != 0.0,
                ];
                let form = |which: usize,
                            input: nimbus_scene::shading::Input,
                            at_one: Vec4,
                            segment: Option<Segment>| {
                    // a constant input is 1 whatever its bias (1^x = 1), unless a texture scales it
                    if input == nimbus_scene::shading::Input::Constant && !textured[which] {
                        Some((0.0, at_one, 0.0, at_one))
                    } else {
                        segment
                    }
                };
                let rgb = |r: &nimbus_scene::ramp::Ramp<Vec3>| {
                    r.segment()
                        .map(|(p0, v0, p1, v1)| (p0, v0.extend(1.0), p1, v1.extend(1.0)))
                };
                let grey = |v: f32| Vec4::new(v, 0.0, 0.0, 1.0);
                [
                    form(
                        0,
                        s.color_input,
                        s.color.eval(1.0).extend(1.0),
                        rgb(&s.color),
                    ),
                    form(
                        1,
                        s.incandescence_input,
                        s.incandescence.eval(1.0).extend(1.0),
                        rgb(&s.incandescence),
                    ),
                    form(
                        2,
                        s.opacity_input,
                        grey(s.opacity.eval(1.0)),
                        s.opacity
                            .segment()
                            .map(|(p0, v0, p1, v1)| (p0, grey(v0), p1, grey(v1))),
                    ),
                ]
            })
            .collect();
        let density_only = containers.iter().all(|c| {
            let s = &c.shading;
            [s.color_input, s.incandescence_input, s.opacity_input]
                .into_iter()
                .all(|input| {
                    let (_, t, f, p, _) = nimbus_scene::occupancy::needs(input);
                    !(t || f || p)
                })
        });
        let textures: Vec<TextureParams> = containers
            .iter()
            .map(|c| c.shading.texture.params())
            .collect();
        let near_steps = containers
            .iter()
            .zip(&params)
            .zip(&textures)
            .map(|((c, p), t)| crate::light_cache::near_steps(c, p, t))
            .collect();
        Self {
            cache_cells: containers
                .iter()
                .map(|c| crate::light_cache::cells(c.resolution))
                .collect(),
            diffusion: containers
                .iter()
                .map(|c| c.shading.shadow_diffusion.clamp(0.0, 1.0))
                .collect(),
            near_steps,
            textures,
            analytic_ramps,
            density_only,
            params,
            lights: scene.lights.iter().map(LightParams::new).collect(),
            slots,
            atlas: atlas_xy.with_z(depth.max(1)),
            brick_table,
        }
    }
}

/// A scene's data on the GPU, shared by the shadow and march passes.
pub(crate) struct Uploaded {
    pub layout: Layout,
    pub bricks: wgpu::Buffer,
    pub grids: wgpu::TextureView,
    pub extras: wgpu::TextureView,
    pub ramps: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
    pub permutation: wgpu::Buffer,
}

fn texels(data: &[[f32; 4]]) -> Vec<u8> {
    data.iter()
        .flat_map(|t| t.map(|v| f16::from_f32(v).to_bits().to_le_bytes()))
        .flatten()
        .collect()
}

/// Checks a 3D texture of `size` against the adapter's limits.
pub(crate) fn check_3d(
    gpu: &Gpu,
    what: &'static str,
    container: &nimbus_scene::fluid::Container,
    size: UVec3,
    bytes_per_texel: u64,
) -> Result<(), Error> {
    let limit = gpu.limits.max_texture_dimension_3d;
    if size.max_element() > limit {
        return Err(Error::TooLarge {
            container: container.name.clone(),
            resolution: container.resolution.to_array(),
            what,
            size: size.to_array(),
            limit,
        });
    }
    let bytes = u64::from(size.x) * u64::from(size.y) * u64::from(size.z) * bytes_per_texel;
    let limit = gpu.limits.max_buffer_size;
    if bytes > limit {
        return Err(Error::OutOfMemory {
            what: format!("the {what} (container `{}`)", container.name),
            bytes,
            limit,
        });
    }
    Ok(())
}

impl Uploaded {
    fn new(gpu: &Gpu, scene: &Scene) -> Result<Self, Error> {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let containers = &scene.containers;
        let layout = Layout::new(scene);
        for (c, slot) in containers.iter().zip(&layout.slots) {
            let size = layout.atlas.with_z(slot.origin_z + c.resolution.z);
            check_3d(gpu, "grid atlas", c, size, 8)?;
        }
        let slots = &layout.slots;
        let atlas = layout.atlas;
        let texel_count = (atlas.x * atlas.y * atlas.z) as usize;
        let mut grid_texels = vec![[0.0f32; 4]; texel_count];
        // without a velocity or falloff grid anywhere every extras texel is (0, 0, 0, 1): one
        // texel says the same (lookups clamp), and the atlas costs nothing
        let any_extras = containers
            .iter()
            .any(|c| c.grids.velocity.is_some() || c.grids.falloff.is_some());
        let extras_size = if any_extras { atlas } else { UVec3::ONE };
        let mut extra_texels =
            vec![[0.0, 0.0, 0.0, 1.0f32]; (extras_size.x * extras_size.y * extras_size.z) as usize];
        for (c, slot) in containers.iter().zip(slots) {
            let g = &c.grids;
            let r = c.resolution;
            let scale = Vec3::from(c.shading.velocity_scale);
            let needs_extras = g.velocity.is_some() || g.falloff.is_some();
            for z in 0..r.z {
                for y in 0..r.y {
                    for x in 0..r.x {
                        let (xi, yi, zi) = (x as i32, y as i32, z as i32);
                        let at = x as usize
                            + atlas.x as usize
                                * (y as usize + atlas.y as usize * (slot.origin_z + z) as usize);
                        let v = |grid: &Option<nimbus_scene::grid::ScalarGrid>| {
                            grid.as_ref().map_or(0.0, |g| g.voxel(xi, yi, zi))
                        };
                        grid_texels[at] =
                            [v(&g.density), v(&g.temperature), v(&g.fuel), v(&g.pressure)];
                        if needs_extras {
                            let vel = g
                                .velocity
                                .as_ref()
                                .map_or(Vec3::ZERO, |v| Vec3::from(v.voxel(xi, yi, zi)))
                                * scale;
                            let falloff = g.falloff.as_ref().map_or(1.0, |f| f.voxel(xi, yi, zi));
                            extra_texels[at] = [vel.x, vel.y, vel.z, falloff];
                        }
                    }
                }
            }
        }
        let atlas_texture = |label: &str, data: &[[f32; 4]], size: UVec3, density_only: bool| {
            let (format, bytes) = if density_only {
                let r: Vec<u8> = data
                    .iter()
                    .flat_map(|t| f16::from_f32(t[0]).to_bits().to_le_bytes())
                    .collect();
                (wgpu::TextureFormat::R16Float, r)
            } else {
                (wgpu::TextureFormat::Rgba16Float, texels(data))
            };
            device.create_texture_with_data(
                queue,
                &wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: size.x,
                        height: size.y,
                        depth_or_array_layers: size.z,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D3,
                    format,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                },
                wgpu::util::TextureDataOrder::LayerMajor,
                &bytes,
            )
        };
        let view = |t: wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        let grids = view(atlas_texture(
            "grid atlas",
            &grid_texels,
            atlas,
            layout.density_only,
        ));
        let extras = view(atlas_texture(
            "extras atlas",
            &extra_texels,
            extras_size,
            false,
        ));

        // ramps: colour, incandescence, opacity rows per container
        let rows = (3 * containers.len()).max(1) as u32;
        let mut ramp_texels = vec![[0.0f32; 4]; (RAMP_TEXELS * rows) as usize];
        for (i, c) in containers.iter().enumerate() {
            let s = &c.shading;
            let row = 3 * i as u32;
            let rgb = |ramp: &nimbus_scene::ramp::Ramp<Vec3>| -> Vec<[f32; 4]> {
                let baked = ramp.bake(RAMP_TEXELS as usize);
                baked
                    .into_iter()
                    .map(|v| v.extend(1.0).to_array())
                    .collect()
            };
            let rows = [
                rgb(&s.color),
                rgb(&s.incandescence),
                s.opacity
                    .bake(RAMP_TEXELS as usize)
                    .into_iter()
                    .map(|v| [v, 0.0, 0.0, 1.0])
                    .collect(),
            ];
            for (k, values) in rows.iter().enumerate() {
                let start = ((row + k as u32) * RAMP_TEXELS) as usize;
                ramp_texels[start..start + values.len()].copy_from_slice(values);
            }
        }
        let ramps = view(device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some("ramp atlas"),
                size: wgpu::Extent3d {
                    width: RAMP_TEXELS,
                    height: rows,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &texels(&ramp_texels),
        ));
        let bricks = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("brick occupancy"),
            contents: bytemuck::cast_slice(&layout.brick_table),
            usage: wgpu::BufferUsages::STORAGE,
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("linear clamp"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let permutation = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("texture permutation"),
            contents: bytemuck::cast_slice(nimbus_scene::texture::PERMUTATION.as_slice()),
            usage: wgpu::BufferUsages::STORAGE,
        });
        Ok(Self {
            permutation,
            layout,
            bricks,
            grids,
            extras,
            ramps,
            sampler,
        })
    }

    /// The bind group entries of the volume data (bindings 1–5 of march.wgsl and shadow.wgsl).
    pub fn entries(&self) -> [wgpu::BindGroupEntry<'_>; 6] {
        [
            wgpu::BindGroupEntry {
                binding: 9,
                resource: self.permutation.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: self.bricks.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::TextureView(&self.grids),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: wgpu::BindingResource::TextureView(&self.extras),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: wgpu::BindingResource::TextureView(&self.ramps),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: wgpu::BindingResource::Sampler(&self.sampler),
            },
        ]
    }
}

/// The bind group layout entries of the volume data (bindings 1–5).
pub(crate) fn volume_layout_entries() -> [wgpu::BindGroupLayoutEntry; 6] {
    let texture = |binding, dimension| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: dimension,
            multisampled: false,
        },
        count: None,
    };
    [
        storage_entry(9, true),
        storage_entry(1, true),
        texture(2, wgpu::TextureViewDimension::D3),
        texture(3, wgpu::TextureViewDimension::D3),
        texture(4, wgpu::TextureViewDimension::D2),
        wgpu::BindGroupLayoutEntry {
            binding: 5,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
            count: None,
        },
    ]
}

/// A storage-buffer layout entry.
pub(crate) fn storage_entry(binding: u32, read_only: bool) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A uniform-buffer layout entry.
pub(crate) fn uniform_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A WGSL float literal that reads back as exactly `v` (Rust prints the shortest round trip).
pub(crate) fn float(v: f32) -> String {
    if v.is_finite() {
        format!("{v:?}f")
    } else if v.is_nan() {
        "0.0f".into()
    } else {
        format!("{:?}f", f32::MAX.copysign(v))
    }
}

fn vec3f(v: Vec3) -> String {
    format!("vec3<f32>({}, {}, {})", float(v.x), float(v.y), float(v.z))
}

fn vec4f(v: Vec4) -> String {
    format!(
        "vec4<f32>({}, {}, {}, {})",
        float(v.x),
        float(v.y),
        float(v.z),
        float(v.w)
    )
}

fn vec3u(v: UVec3) -> String {
    format!("vec3<u32>({}u, {}u, {}u)", v.x, v.y, v.z)
}

fn mat4f(m: Mat4) -> String {
    let cols: Vec<String> = m.to_cols_array().iter().map(|&v| float(v)).collect();
    format!("mat4x4<f32>({})", cols.join(", "))
}

/// `p` as a WGSL `ContainerParams(...)` constructor, field for field.
pub(crate) fn container_literal(p: &ContainerParams) -> String {
    format!(
        "ContainerParams({}, {}, {}, {}, {}, {}, {}u, vec4<u32>({}u, {}u, {}u, {}u), {}, {}, {}, {}u, {}, 0.0f, {}, 0.0f, {}, 0.0f)",
        mat4f(p.texture_from_world),
        vec3f(p.local_per_texture),
        float(p.step_local),
        vec3f(p.sigma_per_alpha),
        float(p.shadow_scale),
        vec3u(p.resolution),
        p.flags,
        p.inputs.x,
        p.inputs.y,
        p.inputs.z,
        p.inputs.w,
        vec4f(p.biases),
        vec4f(p.scales),
        vec3f(p.velocity_scale),
        p.ramp_row,
        vec3f(p.builtin_light_dir),
        vec3f(p.builtin_light),
        vec3f(p.ambient),
    )
}

/// `t` as a WGSL `TextureParams(...)` constructor, field for field.
pub fn texture_literal(t: &TextureParams) -> String {
    let m = t.lookup.to_cols_array();
    format!(
        "TextureParams({}u, {}u, {}u, {}u, mat3x3<f32>({}), {}, {}, {}, {}, {}, {}, {}, {}u, {}u, {}u, {}, {})",
        t.kind,
        t.octaves,
        t.inflection,
        t.invert,
        m.iter().map(|&v| float(v)).collect::<Vec<_>>().join(", "),
        vec3f(t.origin),
        float(t.implode),
        vec3f(t.implode_center),
        vec4f(t.shape),
        float(t.frequency_ratio),
        float(t.time),
        vec4f(t.billow),
        t.falloff,
        t.waves,
        t.grid_coordinates,
        float(t.coordinate_speed),
        vec3f(t.gains),
    )
}

/// `l` as a WGSL `LightParams(...)` constructor.
pub(crate) fn light_literal(l: &LightParams) -> String {
    format!(
        "LightParams({}, {}u, {}, {}u, {}, {}u, {}, {}, {}, 0.0f)",
        vec3f(l.color),
        l.kind,
        vec3f(l.position),
        l.decay,
        vec3f(l.direction),
        l.shadows,
        float(l.cone_angle),
        float(l.penumbra_angle),
        float(l.dropoff),
    )
}

/// The scene's constants, emitted ahead of the passes that read the volume: every container's
/// record `C<i>` and slot `S<i>` and every light `L<j>`.
pub(crate) fn constants_block(up: &Layout) -> String {
    let n = up.params.len();
    let mut s = String::from("// generated by nimbus_gpu::march::constants_block for this scene\n");
    let _ = writeln!(s, "const CONTAINER_COUNT: u32 = {n}u;");
    for (i, (p, slot)) in up.params.iter().zip(&up.slots).enumerate() {
        let _ = writeln!(s, "const C{i}: ContainerParams = {};", container_literal(p));
        let form = |f: Option<Segment>| match f {
            Some((p0, v0, p1, v1)) => format!(
                "RampForm(1u, {}, {}, {}, {})",
                float(p0),
                float(p1),
                vec4f(v0),
                vec4f(v1)
            ),
            None => "RampForm(0u, 0.0f, 0.0f, vec4<f32>(), vec4<f32>())".into(),
        };
        let _ = writeln!(
            s,
            "const T{i}: TextureParams = {};",
            texture_literal(&up.textures[i])
        );
        // what a shadow ray reads: only opacity, so a texture on colour alone costs it nothing
        let mut opacity_only = up.textures[i];
        opacity_only.gains.x = 0.0;
        opacity_only.gains.y = 0.0;
        let _ = writeln!(
            s,
            "const TS{i}: TextureParams = {};",
            texture_literal(&opacity_only)
        );
        let [color, incandescence, opacity] = up.analytic_ramps[i];
        let _ = writeln!(
            s,
            "const K{i}: Ramps = Ramps({}, {}, {});",
            form(color),
            form(incandescence),
            form(opacity)
        );
        let _ = writeln!(
            s,
            "const CELLS{i}: vec3<f32> = {};",
            vec3f(up.cache_cells[i].as_vec3())
        );
        let _ = writeln!(
            s,
            "const S{i}: Slot = Slot({}, {}u, {});",
            float(slot.origin_z as f32),
            slot.brick_offset,
            vec3u(slot.bricks)
        );
    }
    for (j, l) in up.lights.iter().enumerate() {
        let _ = writeln!(s, "const L{j}: LightParams = {};", light_literal(l));
    }
    s
}

/// The march's per-container glue, emitted after the constants: `scene_spans`, `scene_extent`,
/// `lighting_<i>` and `scene_gather` call the generic functions of march.wgsl once per container
/// with constant arguments, so the driver folds every shading branch away.
pub(crate) fn glue_block(up: &Layout, layers: &shadow::Layers) -> String {
    let n = up.params.len();
    let mut s = String::from("// generated by nimbus_gpu::march::glue_block for this scene\n");
    let _ = writeln!(
        s,
        "struct Spans {{\n    s: array<Span, {n}>,\n    step: array<f32, {n}>,\n}}"
    );
    s.push_str("fn scene_spans(origin: vec3<f32>, dir: vec3<f32>, t_far: f32) -> Spans {\n    var r: Spans;\n");
    for i in 0..n {
        let _ = writeln!(
            s,
            "    r.s[{i}] = span(C{i}, origin, dir, t_far);\n    r.step[{i}] = span_step(C{i}, r.s[{i}]);"
        );
    }
    s.push_str("    return r;\n}\n");
    s.push_str("// (first entry, last exit, step) over the containers the ray meets\nfn scene_extent(r: ptr<function, Spans>) -> vec3<f32> {\n    var e = vec3<f32>(FAR, -FAR, FAR);\n");
    for i in 0..n {
        let _ = writeln!(
            s,
            "    if (*r).s[{i}].t0 < (*r).s[{i}].t1 {{\n        e = vec3<f32>(min(e.x, (*r).s[{i}].t0), max(e.y, (*r).s[{i}].t1), min(e.z, (*r).step[{i}]));\n    }}"
        );
    }
    s.push_str("    return e;\n}\n");
    for (i, seen) in layers.iter().enumerate() {
        let _ = writeln!(
            s,
            "fn lighting_{i}(q: vec3<f32>, u: vec3<f32>) -> vec3<f32> {{\n    var total = C{i}.ambient;"
        );
        for &(light, origin_z) in seen {
            let incident = match light {
                shadow::LightRef::Builtin => format!("C{i}.builtin_light"),
                shadow::LightRef::Scene(j) => format!("radiance(L{j}, q)"),
            };
            match origin_z {
                Some(z) if up.near_steps[i] > 0 => {
                    let _ = writeln!(
                        s,
                        "    total += {incident} * near_transmittance(C{i}, S{i}, K{i}, TS{i}, CELLS{i}, {}, {}u, q, u, {});",
                        float(z as f32),
                        up.near_steps[i],
                        crate::light_cache::toward(i, light)
                    );
                }
                Some(z) if up.diffusion[i] > 0.0 => {
                    let _ = writeln!(
                        s,
                        "    total += {incident} * diffused_transmittance(CELLS{i}, {}, u, {});",
                        float(z as f32),
                        float(up.diffusion[i])
                    );
                }
                Some(z) => {
                    let _ = writeln!(
                        s,
                        "    total += {incident} * cached_transmittance(CELLS{i}, {}, u);",
                        float(z as f32)
                    );
                }
                None => {
                    let _ = writeln!(s, "    total += {incident};");
                }
            }
        }
        s.push_str("    return total;\n}\n");
    }
    s.push_str("fn scene_gather(r: ptr<function, Spans>, t: f32, q: vec3<f32>, g: ptr<function, Gather>) {\n");
    for i in 0..n {
        let _ = writeln!(
            s,
            "    {{\n        let s = (*r).s[{i}];\n        let u = s.o + t * s.d;\n        gather(C{i}, S{i}, K{i}, T{i}, s, t, u, lighting_{i}(q, u), g);\n    }}"
        );
    }
    s.push_str("}\n");
    s
}

/// The march shader for a scene: prelude, records, shading, volume, the scene's constants and
/// glue, the pass.
pub(crate) fn source(up: &Layout, layers: &shadow::Layers) -> String {
    [
        shaders::prelude().as_str(),
        shaders::PARAMS,
        shaders::SHADING,
        &shaders::permutation(false),
        shaders::TEXTURE,
        shaders::VOLUME,
        &constants_block(up),
        &glue_block(up, layers),
        shaders::MARCH,
    ]
    .concat()
}

/// Every shader `scene` needs, specialised for it, by name (for validation without an adapter).
pub fn sources(scene: &Scene) -> Vec<(String, String)> {
    let layout = Layout::new(scene);
    let plan = shadow::Plan::new(&layout);
    vec![
        ("march".into(), source(&layout, &plan.layers)),
        (
            "fom build".into(),
            shadow::build_source(&layout, &shadow::MapOptions::default()),
        ),
        (
            "light cache".into(),
            crate::light_cache::source(&layout, &plan),
        ),
    ]
}

/// A timestamp query pair and its buffers.
struct Timestamps {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    period: f32,
}

impl Timestamps {
    fn new(gpu: &Gpu) -> Option<Self> {
        if !gpu.features.contains(wgpu::Features::TIMESTAMP_QUERY) {
            return None;
        }
        let device = &gpu.device;
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Self {
            queries: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("march timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: 2,
            }),
            resolve: buffer(
                "timestamp resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "timestamp readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            period: gpu.queue.get_timestamp_period(),
        })
    }
}

/// How the GPU renders, beyond the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The volume pass runs at this fraction of the output resolution (in (0, 1]) and is
    /// upsampled bilinearly: 0.5 marches a quarter of the rays.
    pub fluid_scale: f32,
    /// Where the light cache comes from.
    pub shadows: shadow::Method,
    /// The Fourier opacity maps' size (with [`shadow::Method::FourierOpacityMaps`]).
    pub maps: shadow::MapOptions,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            fluid_scale: 1.0,
            shadows: shadow::Method::default(),
            maps: shadow::MapOptions::default(),
        }
    }
}

/// A scene uploaded and its march pipeline built: renders frames.
pub struct Prepared<'g> {
    gpu: &'g Gpu,
    /// The output size.
    output: (u32, u32),
    /// The volume pass's size.
    width: u32,
    height: u32,
    frame: FrameParams,
    seed: u32,
    jitter: bool,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    accumulation: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// Begin/end timestamps of the march, where the device has timestamp queries.
    timestamps: Option<Timestamps>,
    /// Seconds spent filling the light cache (shadow rays or opacity maps, with their compiles).
    pub shadow_seconds: f64,
    /// Where the preparation went.
    pub timings: Timings,
}

/// Seconds each stage of [`Prepared::new`] took, start to finish on the host.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Packing the grids, ramps and bricks and creating their textures.
    pub upload: f64,
    /// Compiling the light cache's pipelines.
    pub cache_compile: f64,
    /// Running them (the shadow rays or opacity maps), submit to done.
    pub cache_run: f64,
    /// Compiling the march pipeline.
    pub march_compile: f64,
}

impl std::fmt::Display for Timings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "upload {:.2} s, light cache {:.2} s (compile {:.2} s), march compile {:.2} s",
            self.upload,
            self.cache_compile + self.cache_run,
            self.cache_compile,
            self.march_compile
        )
    }
}

impl<'g> Prepared<'g> {
    /// Uploads `scene`, builds its shadows and its march pipeline.
    pub fn new(gpu: &'g Gpu, scene: &Scene, options: &Options) -> Result<Self, Error> {
        let n = scene.containers.len();
        if n > MAX_CONTAINERS {
            return Err(Error::TooManyContainers(n));
        }
        let device = &gpu.device;
        let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let clock = std::time::Instant::now();
        let up = Uploaded::new(gpu, scene)?;
        let mut timings = Timings {
            upload: clock.elapsed().as_secs_f64(),
            ..Timings::default()
        };
        let start = std::time::Instant::now();
        let cache = shadow::build(gpu, scene, &up, options.shadows, &options.maps)?;
        let shadow_seconds = start.elapsed().as_secs_f64();
        timings.cache_compile = cache.compile_seconds;
        timings.cache_run = shadow_seconds - cache.compile_seconds;
        let output = (scene.render.width, scene.render.height);
        let scale = options.fluid_scale.clamp(0.05, 1.0);
        let reduce = |n: u32| ((n as f32 * scale).round() as u32).max(1);
        let (w, h) = (reduce(output.0), reduce(output.1));
        let pixels = u64::from(w) * u64::from(h);
        if pixels * 16 > gpu.limits.max_storage_buffer_binding_size {
            return Err(Error::OutOfMemory {
                what: format!("a {w}x{h} image"),
                bytes: pixels * 16,
                limit: gpu.limits.max_storage_buffer_binding_size,
            });
        }
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("march"),
            source: wgpu::ShaderSource::Wgsl(source(&up.layout, &cache.layers).into()),
        });
        let mut entries = vec![uniform_entry(0)];
        entries.extend(volume_layout_entries());
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 6,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D3,
                multisampled: false,
            },
            count: None,
        });
        entries.push(storage_entry(7, false));
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("march"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("march"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let compile = std::time::Instant::now();
        let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("march"),
            layout: Some(&pipeline_layout),
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        timings.march_compile = compile.elapsed().as_secs_f64();
        let frame = FrameParams::new(&scene.camera, w, h, Vec3::from(scene.render.background));
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("march frame"),
            contents: bytemuck::bytes_of(&frame),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let accumulation = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("march accumulation"),
            size: pixels * 16,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("march readback"),
            size: pixels * 16,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut all = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }];
        all.extend(up.entries());
        all.push(wgpu::BindGroupEntry {
            binding: 6,
            resource: wgpu::BindingResource::TextureView(&cache.view),
        });
        all.push(wgpu::BindGroupEntry {
            binding: 7,
            resource: accumulation.as_entire_binding(),
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("march"),
            layout: &layout,
            entries: &all,
        });
        if let Some(e) = pollster::block_on(validation.pop()) {
            return Err(Error::Device(e.to_string()));
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(Error::Device(e.to_string()));
        }
        Ok(Self {
            gpu,
            output,
            width: w,
            height: h,
            frame,
            seed: (scene.render.frame as u32).wrapping_mul(0x9E37_79B9)
                ^ scene.render.seed.wrapping_mul(0x85EB_CA6B),
            jitter: scene.render.jitter,
            pipeline,
            bind,
            uniform,
            accumulation,
            readback,
            timestamps: Timestamps::new(gpu),
            shadow_seconds,
            timings,
        })
    }

    /// Records one march of sample `sample` (added to the accumulation unless it is the first).
    pub fn encode(&mut self, encoder: &mut wgpu::CommandEncoder, sample: u32) {
        self.frame.resolution_frame_sample.z = self.seed ^ sample;
        self.frame.resolution_frame_sample.w = u32::from(self.jitter);
        self.frame.accumulate = u32::from(sample > 0);
        self.gpu
            .queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&self.frame));
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("march"),
            timestamp_writes: self
                .timestamps
                .as_ref()
                .map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: Some(1),
                }),
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
    }

    /// Marches sample `sample` and waits: the wall time of submit-to-done and, where the device
    /// has timestamp queries, the GPU time of the pass, in seconds.
    pub fn march_timed(&mut self, sample: u32) -> Result<(f64, Option<f64>), Error> {
        let start = std::time::Instant::now();
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.encode(&mut encoder, sample);
        if let Some(t) = &self.timestamps {
            encoder.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
            encoder.copy_buffer_to_buffer(&t.resolve, 0, &t.readback, 0, 16);
        }
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.wait()?;
        let wall = start.elapsed().as_secs_f64();
        let gpu = match &self.timestamps {
            Some(t) => {
                let data = self.gpu.read(&t.readback)?;
                let ticks: &[u64] = bytemuck::cast_slice(&data);
                Some(ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(t.period) * 1e-9)
            }
            None => None,
        };
        Ok((wall, gpu))
    }

    /// Marches sample `sample` and waits for it.
    pub fn march(&mut self, sample: u32) -> Result<(), Error> {
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.encode(&mut encoder, sample);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.wait()
    }

    /// Reads the accumulation back as the average of `spp` samples.
    pub fn read(&self, spp: u32) -> Result<Image, Error> {
        let bytes = self.readback.size();
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        encoder.copy_buffer_to_buffer(&self.accumulation, 0, &self.readback, 0, bytes);
        self.gpu.queue.submit([encoder.finish()]);
        let data = self.gpu.read(&self.readback)?;
        let scale = 1.0 / spp.max(1) as f32;
        let pixels = bytemuck::cast_slice::<u8, [f32; 4]>(&data)
            .iter()
            .map(|p| p.map(|v| v * scale))
            .collect();
        let image = Image {
            width: self.width,
            height: self.height,
            pixels,
        };
        Ok(if (self.width, self.height) == self.output {
            image
        } else {
            image.upsample(self.output.0, self.output.1)
        })
    }

    /// Marches `spp` jittered samples, accumulating on the GPU, and reads back their average.
    pub fn render(&mut self, spp: u32) -> Result<Image, Error> {
        for sample in 0..spp.max(1) {
            self.march(sample)?;
        }
        self.read(spp)
    }
}

/// Whether `scene` renders as its background alone: no container, or none that can hold
/// extinction anywhere (an all-zero grid): nothing to upload, compile or march.
pub fn renders_empty(scene: &Scene) -> bool {
    scene
        .containers
        .iter()
        .all(|c| Occupancy::new(c, c.shading.render_interpolator).holds_nothing())
}

/// Renders `scene`, averaging `scene.render.spp` jittered frames.
pub fn render(gpu: &Gpu, scene: &Scene, options: &Options) -> Result<Image, Error> {
    if renders_empty(scene) {
        let b = scene.render.background;
        return Ok(Image {
            width: scene.render.width,
            height: scene.render.height,
            pixels: vec![
                [b[0], b[1], b[2], 0.0];
                (scene.render.width * scene.render.height) as usize
            ],
        });
    }
    Prepared::new(gpu, scene, options)?.render(scene.render.spp)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn float_literals_round_trip() {
        for v in [0.1f32, 1.0, -2.5e-7, 3.4e38, 1.0 / 3.0] {
            let s = float(v);
            let back: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(back, v, "{s}");
        }
        assert_eq!(float(f32::INFINITY), format!("{:?}f", f32::MAX));
    }
}
