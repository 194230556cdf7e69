//! The visibility pass (shaders/visibility.wgsl): once a sample, before the march, the meshes'
//! triangles are drawn at the output size, shifted by the sample's offset, and each pixel keeps
//! the nearest triangle its camera ray meets. The march takes that triangle (surface_shading.wgsl
//! `visible_surface`) instead of walking the hierarchy with the camera ray: on lavapipe the mesh
//! files render 1.2–1.5× faster where meshes fill much of the frame (docs/performance.md).

use crate::device::Gpu;
use crate::error::Error;
use crate::shaders;

/// The image the march reads: each pixel's triangle (its index + 1; 0: none).
const IDS: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
/// The ray's t / t_far of each pixel's kept triangle.
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Bytes a vertex holds: its triangle's three corners.
const VERTEX_BYTES: u64 = 36;

/// The pass's shader: the prelude, the shading helpers (`hash`), the camera's rays, the pass.
fn source() -> String {
    [
        shaders::prelude().as_str(),
        shaders::SHADING,
        shaders::CAMERA,
        shaders::VISIBILITY,
    ]
    .concat()
}

/// The pass's bind group layout (the march's frame record) and pipeline: one for every scene.
pub(crate) fn pipeline(device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::RenderPipeline) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("visibility"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: crate::bindings::UNIFORM,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }],
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("visibility"),
        source: wgpu::ShaderSource::Wgsl(source().into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("visibility"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let corner = |k: u32| wgpu::VertexAttribute {
        format: wgpu::VertexFormat::Float32x3,
        offset: 12 * u64::from(k),
        shader_location: k,
    };
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("visibility"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vertex"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: VERTEX_BYTES,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &[corner(0), corner(1), corner(2)],
            })],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fragment"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: IDS,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    (layout, pipeline)
}

/// The march's binding of the pass's image.
pub(crate) fn layout_entry() -> wgpu::BindGroupLayoutEntry {
    crate::linear::entry(crate::bindings::VISIBILITY)
}

/// The pass of one scene at one output size.
pub(crate) struct Visibility {
    ids: wgpu::TextureView,
    depth: wgpu::TextureView,
    bind: wgpu::BindGroup,
    corners: wgpu::Buffer,
    vertices: u32,
}

impl Visibility {
    /// The pass drawing `corners` (crate::surfaces' vertex buffer) at `output` pixels with the
    /// march's frame record `frame`; refused where the image is past the adapter's 2D texture
    /// size.
    pub fn new(
        gpu: &Gpu,
        corners: &wgpu::Buffer,
        frame: &wgpu::Buffer,
        output: (u32, u32),
    ) -> Result<Self, Error> {
        let limit = gpu.limits.max_texture_dimension_2d;
        if output.0 > limit || output.1 > limit {
            return Err(Error::ImageTooLarge {
                width: output.0,
                height: output.1,
                limit,
            });
        }
        let device = &gpu.device;
        let texture = |label, format, usage| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d {
                        width: output.0,
                        height: output.1,
                        depth_or_array_layers: 1,
                    },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        let ids = texture(
            "visibility",
            IDS,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let depth = texture(
            "visibility depth",
            DEPTH,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        );
        let (layout, _) = gpu.visibility_pipeline();
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("visibility"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: crate::bindings::UNIFORM,
                resource: frame.as_entire_binding(),
            }],
        });
        Ok(Self {
            ids,
            depth,
            bind,
            corners: corners.clone(),
            vertices: (corners.size() / VERTEX_BYTES) as u32,
        })
    }

    /// The image the march reads.
    pub fn ids(&self) -> &wgpu::TextureView {
        &self.ids
    }

    /// Records the pass for the sample the frame record holds; `timestamp`: where its start is
    /// written.
    pub fn encode(
        &self,
        gpu: &Gpu,
        encoder: &mut wgpu::CommandEncoder,
        timestamp: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let (_, pipeline) = gpu.visibility_pipeline();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("visibility"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.ids,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &self.depth,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            timestamp_writes: timestamp,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind, &[]);
        pass.set_vertex_buffer(0, self.corners.slice(..));
        pass.draw(0..self.vertices, 0..1);
    }
}
