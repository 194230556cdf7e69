//! The volume pass on the GPU: uploads a scene once ([`crate::atlas`]), fills its light cache
//! ([`crate::shadow`]), builds a march pipeline specialised for the scene (shaders/march.wgsl,
//! [`crate::scene_block`]) and renders frames from it.

use crate::atlas::{Layout, Uploaded, pass_layout_entries, storage_entry};
use crate::bindings;
use crate::device::Gpu;
use crate::error::Error;
use crate::scene_block;
use crate::shaders;
use crate::shadow;
use crate::upsample::Upsample;
use glam::Vec3;
use nimbus_scene::image::Image;
use nimbus_scene::occupancy::Occupancy;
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
        shaders::PARAMS,
        shaders::SHADING,
        &shaders::permutation(),
        shaders::TEXTURE,
        shaders::VOLUME,
        &scene_block::constants(up),
        &scene_block::glue(up, layers),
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
    /// The pass to the output size, where the volume pass runs smaller.
    upsample: Option<Upsample>,
    /// Begin/end timestamps of the march, where the device has timestamp queries.
    timestamps: Option<Timestamps>,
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

impl Timings {
    /// Seconds spent filling the light cache (shadow rays or opacity maps, with their compiles).
    pub fn light_cache(&self) -> f64 {
        self.cache_compile + self.cache_run
    }
}

impl std::fmt::Display for Timings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "upload {:.2} s, light cache {:.2} s (compile {:.2} s), march compile {:.2} s",
            self.upload,
            self.light_cache(),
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
            return Err(Error::TooManyContainers(n, MAX_CONTAINERS));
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
        timings.cache_compile = cache.compile_seconds;
        timings.cache_run = start.elapsed().as_secs_f64() - cache.compile_seconds;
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
        let entries = pass_layout_entries([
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
        ]);
        let compile = std::time::Instant::now();
        let program = gpu.program("march", source(&up.layout, &cache.layers), &entries);
        let pipeline = program.pipeline(device, "main", &[]);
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
            ],
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("march"),
            layout: &program.layout,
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
            upsample: if (w, h) == output {
                None
            } else {
                Some(Upsample::new(gpu, &accumulation, (w, h), output)?)
            },
            accumulation,
            readback,
            timestamps: Timestamps::new(gpu),
            timings,
        })
    }

    /// Records one march of sample `sample` (added to the accumulation unless it is the first).
    pub fn encode(&mut self, encoder: &mut wgpu::CommandEncoder, sample: u32) {
        self.frame.resolution_frame_sample.z = self.seed;
        self.frame.resolution_frame_sample.w = u32::from(self.jitter);
        self.frame.sample = sample;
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

    /// The average of `spp` accumulated samples at the output size (upsampled on the GPU where
    /// the volume pass runs smaller).
    pub fn read(&self, spp: u32) -> Result<Image, Error> {
        let Some(upsample) = &self.upsample else {
            return self.read_volume(spp);
        };
        Ok(Image {
            width: self.output.0,
            height: self.output.1,
            pixels: upsample.read(self.gpu, spp)?,
        })
    }

    /// The average of `spp` accumulated samples at the volume pass's own size.
    pub fn read_volume(&self, spp: u32) -> Result<Image, Error> {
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
        Ok(Image {
            width: self.width,
            height: self.height,
            pixels,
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
