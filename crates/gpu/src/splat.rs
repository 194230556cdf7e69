//! The paper's splat preview (issue 13's viewer mode; `nimbus render --splat`): every voxel that
//! holds something drawn as a camera-facing billboard, shaded from the ramps on the host
//! (nimbus_render::splat), sorted back to front and composited "over" in one instanced draw —
//! a quick look at a huge grid, not the march's image.

use crate::device::Gpu;
use crate::error::Error;
use glam::{Mat4, Vec3, Vec4};
use nimbus_scene::image::Image;
use wgpu::util::DeviceExt;

/// One billboard: its centre, radius (world units), and premultiplied colour and opacity.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Splat {
    /// The voxel's centre, world space.
    pub centre: Vec3,
    /// Half the billboard's side, world units.
    pub radius: f32,
    /// Premultiplied colour (rgb) and opacity (a) at the billboard's middle.
    pub color: Vec4,
}

/// The pass's uniform: the camera's view-projection and its right and up axes.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct View {
    clip_from_world: Mat4,
    right: Vec4,
    up: Vec4,
}

const SOURCE: &str = r#"
struct View {
    clip_from_world: mat4x4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
}
@group(0) @binding(0) var<uniform> view: View;

struct Out {
    @builtin(position) position: vec4<f32>,
    @location(0) corner: vec2<f32>,
    @location(1) color: vec4<f32>,
}

// four corners of a triangle strip, each instance a splat
@vertex
fn vs(@builtin(vertex_index) v: u32, @location(0) centre_radius: vec4<f32>, @location(1) color: vec4<f32>) -> Out {
    let corner = vec2<f32>(f32(v & 1u) * 2.0 - 1.0, f32(v >> 1u) * 2.0 - 1.0);
    let p = centre_radius.xyz + (view.right.xyz * corner.x + view.up.xyz * corner.y) * centre_radius.w;
    return Out(view.clip_from_world * vec4<f32>(p, 1.0), corner, color);
}

// a Gaussian footprint: the voxel's opacity at the middle, falling to ~2 % at the edge
@fragment
fn fs(in: Out) -> @location(0) vec4<f32> {
    let w = exp(-4.0 * dot(in.corner, in.corner));
    return in.color * w;
}
"#;

/// Draws `splats` (sorted back to front by the caller) for `camera` into a `width`×`height`
/// image over `background`, as the march's images are: colour composited over the background,
/// alpha the coverage.
pub fn draw(
    gpu: &Gpu,
    splats: &[Splat],
    camera: &nimbus_scene::camera::Camera,
    (width, height): (u32, u32),
    background: Vec3,
) -> Result<Image, Error> {
    let device = &gpu.device;
    let aspect = f64::from(width) / f64::from(height.max(1));
    let m = camera.world_from_view;
    let view = View {
        clip_from_world: camera.clip_from_world(aspect).as_mat4(),
        right: m.x_axis.truncate().normalize().as_vec3().extend(0.0),
        up: m.y_axis.truncate().normalize().as_vec3().extend(0.0),
    };
    let format = wgpu::TextureFormat::Rgba16Float;
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("splats"),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    let target = texture.create_view(&Default::default());
    let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("splat view"),
        contents: bytemuck::bytes_of(&view),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("splats"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("splats"),
        layout: &layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: uniform.as_entire_binding(),
        }],
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("splats"),
        source: wgpu::ShaderSource::Wgsl(SOURCE.into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("splats"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    // premultiplied "over", back to front
    let over = wgpu::BlendComponent {
        src_factor: wgpu::BlendFactor::One,
        dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
        operation: wgpu::BlendOperation::Add,
    };
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("splats"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Splat>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4],
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleStrip,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState {
                    color: over,
                    alpha: over,
                }),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    let instances = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("splat instances"),
        contents: if splats.is_empty() {
            &[0u8; std::mem::size_of::<Splat>()]
        } else {
            bytemuck::cast_slice(splats)
        },
        usage: wgpu::BufferUsages::VERTEX,
    });
    let row = (width * 8).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("splat readback"),
        size: u64::from(row) * u64::from(height),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("splats"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target,
                resolve_target: None,
                depth_slice: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &bind, &[]);
        pass.set_vertex_buffer(0, instances.slice(..));
        pass.draw(0..4, 0..splats.len() as u32);
    }
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(row),
                rows_per_image: Some(height),
            },
        },
        texture.size(),
    );
    gpu.queue.submit([encoder.finish()]);
    let bytes = gpu.read(&readback)?;
    let mut pixels = Vec::with_capacity((width * height) as usize);
    for y in 0..height as usize {
        for x in 0..width as usize {
            let at = y * row as usize + x * 8;
            let c: [f32; 4] = std::array::from_fn(|k| {
                half::f16::from_le_bytes([bytes[at + 2 * k], bytes[at + 2 * k + 1]]).to_f32()
            });
            // over the background, as the march composites
            let behind = background * (1.0 - c[3]);
            pixels.push([c[0] + behind.x, c[1] + behind.y, c[2] + behind.z, c[3]]);
        }
    }
    Ok(Image {
        width,
        height,
        pixels,
    })
}
