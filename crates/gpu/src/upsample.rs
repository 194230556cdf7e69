//! The upsample pass (shaders/upsample.wgsl): a volume pass run at a fraction of the image size
//! (`--fluid-scale`) averaged over its samples and brought to the output size on the GPU, so one
//! readback of the output is all that crosses to the host.

use crate::atlas::{storage_entry, uniform_entry};
use crate::bindings;
use crate::device::{Gpu, Program};
use crate::error::Error;
use std::sync::Arc;
use wgpu::util::DeviceExt;

/// The upsample pass's record (`Params` in WGSL, generated from this).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct Params {
    /// Source width, height; output width, height.
    sizes: glam::UVec4,
    /// 1 / samples accumulated.
    scale: f32,
    _pad: [f32; 3],
    /// A split march's full-size sums and mask, where they start in the source (elements).
    regions: glam::UVec4,
}
nimbus_scene::record!(Params {
    sizes,
    scale,
    regions
});

/// The pass's shader: the prelude (its binding numbers), its record, then upsample.wgsl.
pub(crate) fn shader() -> String {
    [
        crate::shaders::prelude().as_str(),
        &nimbus_scene::record::wgsl(&<Params as bytemuck::Zeroable>::zeroed()),
        crate::shaders::RESAMPLE,
        include_str!("../shaders/upsample.wgsl"),
    ]
    .concat()
}

/// The layout test's view of the pass's record.
pub(crate) fn mirrored_record() -> crate::shaders::MirroredRecord {
    crate::shaders::mirrored_pod::<Params>(shader(), std::mem::size_of::<Params>())
}

/// The pass, bound to one accumulation buffer.
pub(crate) struct Upsample {
    program: Arc<Program>,
    source: wgpu::Buffer,
    output: wgpu::Buffer,
    readback: wgpu::Buffer,
    sizes: [u32; 4],
    /// A split march's full-size sums and mask (march::split_regions), or None: bilinear.
    split: Option<[u32; 2]>,
}

impl Upsample {
    /// The pass from `source` (`from` pixels of `vec4<f32>`) to an image of `to` pixels; from
    /// a split march's accumulation where `split` gives its regions (march::split_regions).
    pub fn new(
        gpu: &Gpu,
        source: &wgpu::Buffer,
        from: (u32, u32),
        to: (u32, u32),
        split: Option<[u64; 3]>,
    ) -> Result<Self, Error> {
        let bytes = u64::from(to.0) * u64::from(to.1) * 16;
        if bytes > gpu.limits.max_storage_buffer_binding_size {
            return Err(Error::OutOfMemory {
                what: format!("a {}x{} image", to.0, to.1),
                bytes,
                limit: gpu.limits.max_storage_buffer_binding_size,
            });
        }
        let program = gpu.program(
            "upsample",
            shader(),
            &[
                uniform_entry(bindings::UNIFORM),
                storage_entry(bindings::UPSAMPLE_SOURCE, true),
                storage_entry(bindings::UPSAMPLE_OUTPUT, false),
            ],
        );
        let buffer = |label, usage| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes,
                usage,
                mapped_at_creation: false,
            })
        };
        Ok(Self {
            program,
            source: source.clone(),
            output: buffer(
                "upsample output",
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "upsample readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
            sizes: [from.0, from.1, to.0, to.1],
            split: split.map(|[full, mask, _]| [full as u32, mask as u32]),
        })
    }

    /// Upsamples the average of `spp` accumulated samples and reads it back.
    pub fn read(&self, gpu: &Gpu, spp: u32) -> Result<Vec<[f32; 4]>, Error> {
        let device = &gpu.device;
        let params = Params {
            sizes: glam::UVec4::from_array(self.sizes),
            scale: 1.0 / spp.max(1) as f32,
            _pad: [0.0; 3],
            regions: glam::UVec4::new(
                self.split.map_or(0, |r| r[0]),
                self.split.map_or(0, |r| r[1]),
                0,
                0,
            ),
        };
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("upsample"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("upsample"),
            layout: &self.program.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: bindings::UNIFORM,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::UPSAMPLE_SOURCE,
                    resource: self.source.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::UPSAMPLE_OUTPUT,
                    resource: self.output.as_entire_binding(),
                },
            ],
        });
        let entry = if self.split.is_some() {
            "composite"
        } else {
            "main"
        };
        let pipeline = self.program.pipeline(device, entry, &[]);
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("upsample"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(self.sizes[2].div_ceil(8), self.sizes[3].div_ceil(8), 1);
        }
        encoder.copy_buffer_to_buffer(&self.output, 0, &self.readback, 0, self.readback.size());
        gpu.queue.submit([encoder.finish()]);
        let data = gpu.read(&self.readback)?;
        Ok(bytemuck::cast_slice::<u8, [f32; 4]>(&data).to_vec())
    }
}
