//! The march pass (shaders/march.wgsl): one invocation per pixel marches the camera ray through
//! every container at once, front to back, reading the light cache, and adds its sample to an
//! accumulation buffer. Its pipeline is specialised for the scene ([`crate::scene_block`]).

use crate::atlas::{Uploaded, pass_layout_entries, storage_entry};
use crate::bindings;
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::Layout;
use crate::plan::LightCache;
use crate::scene_block;
use crate::shaders;
use crate::shadow;
use crate::visibility::Visibility;
use glam::Vec3;
use nimbus_scene::image::Image;
use nimbus_scene::params::FrameParams;
use nimbus_scene::scene::Scene;
use wgpu::util::DeviceExt;

/// Containers one march handles (the shader is unrolled over them).
pub const MAX_CONTAINERS: usize = 8;

/// The march shader for a scene: prelude, records, shading, volume, the scene's constants and
/// glue, the pass.
pub(crate) fn source(up: &Layout, layers: &crate::plan::Layers) -> String {
    [
        shaders::prelude().as_str(),
        shaders::SHADING,
        &shaders::permutation(),
        shaders::TEXTURE,
        shaders::VOLUME,
        shaders::SAMPLE,
        &scene_block::constants(up),
        &scene_block::glue(up, layers),
        &crate::surfaces::source(up),
        shaders::RESAMPLE,
        shaders::CAMERA,
        shaders::MARCH,
    ]
    .concat()
}

/// Every shader `scene` needs, specialised for it, by name (for validation without an adapter).
pub fn sources(scene: &Scene) -> Vec<(String, String)> {
    let layout = Layout::new(scene);
    let plan = crate::plan::Plan::new(&layout);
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

/// A split march's accumulation (elements of vec4): per reduced pixel (ΣC, centre depth) and
/// (ΣT, 0) from 0; per output pixel its full-size sums from the first number, its mask from the
/// second; the third is the length.
pub(crate) fn split_regions(size: (u32, u32), output: (u32, u32)) -> [u64; 3] {
    let reduced = u64::from(size.0) * u64::from(size.1);
    let full = u64::from(output.0) * u64::from(output.1);
    [2 * reduced, 2 * reduced + full, 2 * reduced + 2 * full]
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

/// The march's compiled pipelines: one, or a split march's three.
pub(crate) enum Pipelines {
    Whole(wgpu::ComputePipeline),
    Split {
        full: wgpu::ComputePipeline,
        reduced: wgpu::ComputePipeline,
        depth: wgpu::ComputePipeline,
    },
}

/// The march program of a scene laid out as `up` with light cache `layers`, and its pipelines
/// (compiled once: [`Gpu::program`] keeps them, so frame.rs compiles them ahead on another
/// thread and [`MarchPass::new`] finds them made).
pub(crate) fn compile_pipelines(
    gpu: &Gpu,
    up: &Layout,
    layers: &crate::plan::Layers,
    split: bool,
) -> (std::sync::Arc<crate::device::Program>, Pipelines) {
    let entries = pass_layout_entries(
        [
            wgpu::BindGroupLayoutEntry {
                binding: bindings::LIGHT_CACHE,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D3,
                    multisampled: false,
                },
                count: None,
            },
            storage_entry(bindings::ACCUMULATION, false),
        ]
        .into_iter()
        .chain(crate::surfaces::layout_entries(up))
        .chain(up.has_meshes.then(crate::visibility::layout_entry))
        .chain(crate::depth_maps::layout_entries(up)),
    );
    let program = gpu.program("march", source(up, layers), &entries);
    let device = &gpu.device;
    let pipelines = if split {
        Pipelines::Split {
            full: program.pipeline(device, "split_full", &[]),
            reduced: program.pipeline(device, "split_reduced", &[]),
            depth: program.pipeline(device, "split_depth", &[]),
        }
    } else {
        Pipelines::Whole(program.pipeline(device, "main", &[]))
    };
    (program, pipelines)
}

/// A split march's second pipeline and sizes (shaders/march.wgsl `split_*`): the fluid at the
/// pass's size, the surfaces at the output's.
struct Split {
    /// The reduced pass (the fluid's C and T apart).
    reduced: wgpu::ComputePipeline,
    /// The reduced pixels' centre depths, after the first sample.
    depth: wgpu::ComputePipeline,
    /// The output size.
    output: (u32, u32),
}

/// The march pass of one scene at one size.
pub(crate) struct MarchPass {
    width: u32,
    height: u32,
    frame: FrameParams,
    /// Where the fluid runs smaller than the surfaces.
    split: Option<Split>,
    seed: u32,
    jitter: bool,
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    uniform: wgpu::Buffer,
    accumulation: wgpu::Buffer,
    readback: wgpu::Buffer,
    /// Begin/end timestamps of the pass, where the device has timestamp queries.
    timestamps: Option<Timestamps>,
    /// The meshes' nearest triangle per output pixel, drawn before each sample (with meshes).
    visibility: Option<Visibility>,
}

impl MarchPass {
    /// The pass for `scene` at `size` pixels of an `output`-sized image, reading `up` and
    /// `cache`; `split`: the surfaces at the output size and the fluid composited over them
    /// (the accumulation then holds [`split_regions`]). With the seconds its pipelines took to
    /// compile.
    pub fn new(
        gpu: &Gpu,
        scene: &Scene,
        up: &Uploaded,
        cache: &LightCache,
        size: (u32, u32),
        output: (u32, u32),
        split: bool,
    ) -> Result<(Self, f64), Error> {
        let device = &gpu.device;
        let (w, h) = size;
        let pixels = u64::from(w) * u64::from(h);
        let elements = if split {
            split_regions(size, output)[2]
        } else {
            pixels
        };
        if elements * 16 > gpu.limits.max_storage_buffer_binding_size {
            return Err(Error::OutOfMemory {
                what: format!("a {}x{} image", output.0, output.1),
                bytes: elements * 16,
                limit: gpu.limits.max_storage_buffer_binding_size,
            });
        }
        let compile = std::time::Instant::now();
        let (program, pipelines) = compile_pipelines(gpu, &up.layout, &cache.layers, split);
        let (pipeline, split) = match pipelines {
            Pipelines::Whole(p) => (p, None),
            Pipelines::Split {
                full,
                reduced,
                depth,
            } => (
                full,
                Some(Split {
                    reduced,
                    depth,
                    output,
                }),
            ),
        };
        let compile_seconds = compile.elapsed().as_secs_f64();
        // the output's camera: the reduced pixels tile the same frustum
        let background = Vec3::from(scene.render.background);
        let mut frame = FrameParams::new(&scene.camera, output.0, output.1, background);
        frame.resolution_frame_sample = glam::UVec4::new(w, h, 0, 0);
        if split.is_some() {
            let [full, mask, _] = split_regions(size, output);
            frame.output.z = full as u32;
            frame.output.w = mask as u32;
        }
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("march frame"),
            contents: bytemuck::bytes_of(&frame),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let accumulation = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("march accumulation"),
            size: elements * 16,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("march readback"),
            size: pixels * 16 * if split.is_some() { 2 } else { 1 },
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let visibility = match &up.surfaces.corners {
            Some(corners) => Some(Visibility::new(gpu, corners, &uniform, output)?),
            None => None,
        };
        let all = up.bind_entries(
            &uniform,
            [
                wgpu::BindGroupEntry {
                    binding: bindings::LIGHT_CACHE,
                    resource: wgpu::BindingResource::TextureView(&cache.view),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::ACCUMULATION,
                    resource: accumulation.as_entire_binding(),
                },
            ]
            .into_iter()
            .chain(up.surface_entries())
            .chain(visibility.iter().map(|v| wgpu::BindGroupEntry {
                binding: bindings::VISIBILITY,
                resource: wgpu::BindingResource::TextureView(v.ids()),
            }))
            .chain(up.depth_entries()),
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("march"),
            layout: &program.layout,
            entries: &all,
        });
        let pass = Self {
            width: w,
            height: h,
            frame,
            split,
            seed: (scene.render.frame as u32).wrapping_mul(0x9E37_79B9)
                ^ scene.render.seed.wrapping_mul(0x85EB_CA6B),
            jitter: scene.render.jitter,
            pipeline,
            bind,
            uniform,
            accumulation,
            readback,
            timestamps: Timestamps::new(gpu),
            visibility,
        };
        Ok((pass, compile_seconds))
    }

    /// The accumulation buffer (the upsample pass reads it).
    pub fn accumulation(&self) -> &wgpu::Buffer {
        &self.accumulation
    }

    /// Looks through `camera` from the next sample on (the output's rays; the reduced pixels
    /// tile the same frustum).
    pub fn set_camera(&mut self, camera: &nimbus_scene::camera::Camera) {
        let (w, h) = (self.frame.output.x, self.frame.output.y);
        let rays = nimbus_scene::camera::RayGenerator::new(camera, w, h);
        self.frame.world_from_clip = rays.world_from_clip();
        self.frame.clip_from_world = rays.clip_from_world();
    }

    /// Records sample `sample` (added to the accumulation unless it is the first).
    pub fn encode(&mut self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, sample: u32) {
        self.frame.resolution_frame_sample.z = self.seed;
        self.frame.resolution_frame_sample.w = u32::from(self.jitter);
        self.frame.sample = sample;
        gpu.queue
            .write_buffer(&self.uniform, 0, bytemuck::bytes_of(&self.frame));
        // the timestamps open the first pass (the visibility pass, with meshes) and close the last
        let split = self.split.is_some();
        if let Some(v) = &self.visibility {
            let start = self
                .timestamps
                .as_ref()
                .map(|t| wgpu::RenderPassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: Some(0),
                    end_of_pass_write_index: None,
                });
            v.encode(gpu, encoder, start);
        }
        let opened = self.visibility.is_some();
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("march"),
            timestamp_writes: self
                .timestamps
                .as_ref()
                .filter(|_| !opened || !split)
                .map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: (!opened).then_some(0),
                    end_of_pass_write_index: (!split).then_some(1),
                }),
        });
        pass.set_bind_group(0, &self.bind, &[]);
        let Some(split) = &self.split else {
            pass.set_pipeline(&self.pipeline);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
            return;
        };
        // the reduced fluid first: the full-size pass reads its depths
        pass.set_pipeline(&split.reduced);
        pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        drop(pass);
        if sample == 0 {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("march depths"),
                timestamp_writes: None,
            });
            pass.set_bind_group(0, &self.bind, &[]);
            pass.set_pipeline(&split.depth);
            pass.dispatch_workgroups(self.width.div_ceil(8), self.height.div_ceil(8), 1);
        }
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("march full size"),
            timestamp_writes: self
                .timestamps
                .as_ref()
                .map(|t| wgpu::ComputePassTimestampWrites {
                    query_set: &t.queries,
                    beginning_of_pass_write_index: None,
                    end_of_pass_write_index: Some(1),
                }),
        });
        pass.set_bind_group(0, &self.bind, &[]);
        pass.set_pipeline(&self.pipeline);
        pass.dispatch_workgroups(split.output.0.div_ceil(8), split.output.1.div_ceil(8), 1);
    }

    /// Where a split march's regions start in its accumulation, and its length (elements):
    /// None where the march is not split.
    pub fn split_regions(&self) -> Option<[u64; 3]> {
        let split = self.split.as_ref()?;
        Some(split_regions((self.width, self.height), split.output))
    }

    /// Marches sample `sample` and waits: the wall time of submit-to-done and, where the device
    /// has timestamp queries, the GPU time of the pass, in seconds.
    pub fn march_timed(&mut self, gpu: &Gpu, sample: u32) -> Result<(f64, Option<f64>), Error> {
        let start = std::time::Instant::now();
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.encode(gpu, &mut encoder, sample);
        if let Some(t) = &self.timestamps {
            encoder.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
            encoder.copy_buffer_to_buffer(&t.resolve, 0, &t.readback, 0, 16);
        }
        gpu.queue.submit([encoder.finish()]);
        gpu.wait()?;
        let wall = start.elapsed().as_secs_f64();
        let time = match &self.timestamps {
            Some(t) => {
                let data = gpu.read(&t.readback)?;
                let ticks: &[u64] = bytemuck::cast_slice(&data);
                Some(ticks[1].saturating_sub(ticks[0]) as f64 * f64::from(t.period) * 1e-9)
            }
            None => None,
        };
        Ok((wall, time))
    }

    /// The average of `spp` accumulated samples at the pass's own size.
    pub fn read(&self, gpu: &Gpu, spp: u32) -> Result<Image, Error> {
        let bytes = self.readback.size();
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        encoder.copy_buffer_to_buffer(&self.accumulation, 0, &self.readback, 0, bytes);
        gpu.queue.submit([encoder.finish()]);
        let data = gpu.read(&self.readback)?;
        let scale = 1.0 / spp.max(1) as f32;
        let sums = bytemuck::cast_slice::<u8, [f32; 4]>(&data);
        let pixels = if self.split.is_some() {
            // the fluid alone, over the background
            let bg = Vec3::from_slice(&self.frame.background.to_array());
            sums.chunks_exact(2)
                .map(|ct| {
                    let c = Vec3::from_slice(&ct[0][..3]) * scale;
                    let t = Vec3::from_slice(&ct[1][..3]) * scale;
                    let rgb = c + t * bg;
                    [rgb.x, rgb.y, rgb.z, 1.0 - t.element_sum() / 3.0]
                })
                .collect()
        } else {
            sums.iter().map(|p| p.map(|v| v * scale)).collect()
        };
        Ok(Image {
            width: self.width,
            height: self.height,
            pixels,
        })
    }
}
