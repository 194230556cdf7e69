//! The volume pass on the GPU (in progress): uploads a scene's grids and ramps, marches every
//! pixel's ray through all containers at once (shaders/march.wgsl) and reads the image back.
//!
//! Grids live in two rgba16float 3D atlases, containers stacked along z (density, temperature,
//! fuel, pressure; velocity ⊙ velocity_scale and falloff); the shader clamps each lookup to its own
//! container's voxel centres, so trilinear filtering never bleeds between containers. Ramps are
//! baked to 1024 texels, three rows per container. Not yet: shadows (Fourier opacity maps), smooth
//! interpolation, more than [`MAX_CONTAINERS`] containers.

use crate::device::Gpu;
use crate::shaders;
use glam::Vec3;
use half::f16;
use nimbus_scene::image::Image;
use nimbus_scene::params::{ContainerParams, FrameParams, LightParams};
use nimbus_scene::scene::Scene;
use wgpu::util::DeviceExt;

/// Containers one march handles (the shader's fixed arrays).
pub const MAX_CONTAINERS: usize = 8;
/// Texels per baked ramp row.
pub const RAMP_TEXELS: u32 = 1024;

/// Why a scene cannot be rendered on this adapter.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// More containers than one march takes.
    #[error("the scene has {0} containers; the GPU march takes at most {MAX_CONTAINERS}")]
    TooManyContainers(usize),
    /// A grid atlas would exceed the adapter's 3D texture size.
    #[error(
        "container `{container}`: the grid atlas would be {size:?} texels, over the adapter's 3D texture limit of {limit}"
    )]
    TooLarge {
        /// The container that overflowed it.
        container: String,
        /// The atlas size.
        size: [u32; 3],
        /// `max_texture_dimension_3d`.
        limit: u32,
    },
    /// The device was lost or a readback failed.
    #[error("the GPU failed: {0}")]
    Device(String),
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Slot {
    origin_z: u32,
    _pad: [u32; 3],
}

fn texels(data: &[[f32; 4]]) -> Vec<u8> {
    data.iter()
        .flat_map(|t| t.map(|v| f16::from_f32(v).to_bits().to_le_bytes()))
        .flatten()
        .collect()
}

/// Renders `scene` (without shadows), averaging `scene.render.spp` jittered frames.
pub fn render(gpu: &Gpu, scene: &Scene) -> Result<Image, Error> {
    let (device, queue) = (&gpu.device, &gpu.queue);
    let n = scene.containers.len();
    if n > MAX_CONTAINERS {
        return Err(Error::TooManyContainers(n));
    }
    // atlas layout
    let width = scene
        .containers
        .iter()
        .map(|c| c.resolution.x)
        .max()
        .unwrap_or(1)
        .max(1);
    let height = scene
        .containers
        .iter()
        .map(|c| c.resolution.y)
        .max()
        .unwrap_or(1)
        .max(1);
    let limit = gpu.limits.max_texture_dimension_3d;
    let mut depth = 0u32;
    let mut slots = Vec::with_capacity(n.max(1));
    for c in &scene.containers {
        slots.push(Slot {
            origin_z: depth,
            _pad: [0; 3],
        });
        depth += c.resolution.z;
        if width > limit || height > limit || depth > limit {
            return Err(Error::TooLarge {
                container: c.name.clone(),
                size: [width, height, depth],
                limit,
            });
        }
    }
    let depth = depth.max(1);
    let texel_count = width as usize * height as usize * depth as usize;
    let mut grid_texels = vec![[0.0f32; 4]; texel_count];
    let mut extra_texels = vec![[0.0, 0.0, 0.0, 1.0f32]; texel_count];
    for (c, slot) in scene.containers.iter().zip(&slots) {
        let g = &c.grids;
        let r = c.resolution;
        let scale = Vec3::from(c.shading.velocity_scale);
        for z in 0..r.z {
            for y in 0..r.y {
                for x in 0..r.x {
                    let (xi, yi, zi) = (x as i32, y as i32, z as i32);
                    let at = x as usize
                        + width as usize
                            * (y as usize + height as usize * (slot.origin_z + z) as usize);
                    let v = |grid: &Option<nimbus_scene::grid::ScalarGrid>| {
                        grid.as_ref().map_or(0.0, |g| g.voxel(xi, yi, zi))
                    };
                    grid_texels[at] =
                        [v(&g.density), v(&g.temperature), v(&g.fuel), v(&g.pressure)];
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
    let atlas = |label: &str, data: &[[f32; 4]]| {
        device.create_texture_with_data(
            queue,
            &wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: depth,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D3,
                format: wgpu::TextureFormat::Rgba16Float,
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &texels(data),
        )
    };
    let grids = atlas("march grids", &grid_texels);
    let extras = atlas("march extras", &extra_texels);

    // ramps: colour, incandescence, opacity rows per container
    let rows = (3 * n).max(1) as u32;
    let mut ramp_texels = vec![[0.0f32; 4]; (RAMP_TEXELS * rows) as usize];
    let mut params = Vec::with_capacity(n.max(1));
    for (i, c) in scene.containers.iter().enumerate() {
        let s = &c.shading;
        let row = 3 * i as u32;
        params.push(ContainerParams::new(c, row));
        let put = |texels: &mut Vec<[f32; 4]>, r: u32, values: Vec<[f32; 4]>| {
            let start = (r * RAMP_TEXELS) as usize;
            texels[start..start + values.len()].copy_from_slice(&values);
        };
        put(
            &mut ramp_texels,
            row,
            s.color
                .bake(RAMP_TEXELS as usize)
                .into_iter()
                .map(|v| v.extend(1.0).to_array())
                .collect(),
        );
        put(
            &mut ramp_texels,
            row + 1,
            s.incandescence
                .bake(RAMP_TEXELS as usize)
                .into_iter()
                .map(|v| v.extend(1.0).to_array())
                .collect(),
        );
        put(
            &mut ramp_texels,
            row + 2,
            s.opacity
                .bake(RAMP_TEXELS as usize)
                .into_iter()
                .map(|v| [v, 0.0, 0.0, 1.0])
                .collect(),
        );
    }
    if params.is_empty() {
        params.push(bytemuck::Zeroable::zeroed());
    }
    let ramps = device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("march ramps"),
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
    );
    let mut lights: Vec<LightParams> = scene.lights.iter().map(LightParams::new).collect();
    if lights.is_empty() {
        // a black ambient light: storage buffers cannot be empty
        let dark = nimbus_scene::light::Light {
            kind: nimbus_scene::light::LightKind::Ambient,
            intensity: 0.0,
            ..Default::default()
        };
        lights.push(LightParams::new(&dark));
    }
    let storage = |label: &str, bytes: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::STORAGE,
        })
    };
    let container_buffer = storage("march containers", bytemuck::cast_slice(&params));
    let slot_buffer = storage(
        "march slots",
        bytemuck::cast_slice(
            &slots
                .iter()
                .copied()
                .chain(std::iter::once(Slot {
                    origin_z: 0,
                    _pad: [0; 3],
                }))
                .collect::<Vec<_>>(),
        ),
    );
    let light_buffer = storage("march lights", bytemuck::cast_slice(&lights));

    let (w, h) = (scene.render.width, scene.render.height);
    let output = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("march output"),
        size: wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let source = [
        shaders::prelude().as_str(),
        shaders::PARAMS,
        shaders::SHADING,
        shaders::MARCH,
    ]
    .concat();
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("march"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("march"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("march linear clamp"),
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        ..Default::default()
    });
    let row_bytes = (w * 16).div_ceil(256) * 256;
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("march readback"),
        size: u64::from(row_bytes) * u64::from(h),
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    // the camera and background are the same for every sample; only the jitter seed changes
    let mut frame = FrameParams::new(
        &scene.camera,
        w,
        h,
        Vec3::from(scene.render.background),
        n as u32,
    );
    frame.resolution_frame_sample.w = u32::from(scene.render.jitter);
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("march frame"),
        contents: bytemuck::bytes_of(&frame),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
    let (grid_view, extra_view, ramp_view, out_view) =
        (view(&grids), view(&extras), view(&ramps), view(&output));
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("march"),
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: container_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: slot_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: light_buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: wgpu::BindingResource::TextureView(&grid_view),
            },
            wgpu::BindGroupEntry {
                binding: 5,
                resource: wgpu::BindingResource::TextureView(&extra_view),
            },
            wgpu::BindGroupEntry {
                binding: 6,
                resource: wgpu::BindingResource::TextureView(&ramp_view),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: wgpu::BindingResource::Sampler(&sampler),
            },
            wgpu::BindGroupEntry {
                binding: 8,
                resource: wgpu::BindingResource::TextureView(&out_view),
            },
        ],
    });
    let mut sum = vec![[0.0f32; 4]; (w * h) as usize];
    let spp = scene.render.spp.max(1);
    for sample in 0..spp {
        frame.resolution_frame_sample.z = (scene.render.frame as u32).wrapping_mul(0x9E37_79B9)
            ^ sample
            ^ scene.render.seed.wrapping_mul(0x85EB_CA6B);
        queue.write_buffer(&uniform, 0, bytemuck::bytes_of(&frame));
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("march"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("march"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &output,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes),
                    rows_per_image: Some(h),
                },
            },
            wgpu::Extent3d {
                width: w,
                height: h,
                depth_or_array_layers: 1,
            },
        );
        queue.submit([encoder.finish()]);
        let slice = readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Device(e.to_string()))?;
        rx.recv()
            .map_err(|e| Error::Device(e.to_string()))?
            .map_err(|e| Error::Device(e.to_string()))?;
        {
            let mapped = slice
                .get_mapped_range()
                .map_err(|e| Error::Device(e.to_string()))?;
            for y in 0..h as usize {
                let row: &[[f32; 4]] =
                    bytemuck::cast_slice(&mapped[y * row_bytes as usize..][..w as usize * 16]);
                for (x, p) in row.iter().enumerate() {
                    let s = &mut sum[y * w as usize + x];
                    for c in 0..4 {
                        s[c] += p[c];
                    }
                }
            }
        }
        readback.unmap();
    }
    let pixels = sum.into_iter().map(|p| p.map(|v| v / spp as f32)).collect();
    Ok(Image {
        width: w,
        height: h,
        pixels,
    })
}
