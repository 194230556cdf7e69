//! Depth maps: the meshes' shadows from lights with Maya's depth-map shadows
//! (`useDepthMapShadows`; docs/shading.md §shadows). Each such light gets views into one
//! Depth32Float array — a perspective map for a spot light, a cube of six for a point light,
//! cascades fitted to the camera plus one over the whole scene for a directional light — drawn
//! from the casting meshes' triangles, depth only, which the march's surface shading reads
//! through shaders/depth_map.wgsl (`depth_visibility`): hard, PCF or
//! PCSS, with regular, Poisson-disk or rotated taps. What a view covers (its matrix, the
//! cascades' splits) is values in a uniform buffer, so a camera edit redraws the maps and
//! compiles nothing; which lights have maps, their kinds and filters are compiled in.
//!
//! The light cache does not read them: the meshes' shadow in a fluid is baked once by exact
//! rays from the cache's vertices (light_cache.wgsl), which its cells, not the map's texels,
//! make soft. (Reading the maps there was built and measured: lavapipe crashed on the spot
//! light's lookups in the cache's ray pass, and the cascades follow the camera, which the
//! cache must not.)

use crate::bindings;
use crate::depth_views::{DepthView, views};
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::Layout;
use nimbus_scene::light::{LightKind, ShadowFilter, ShadowSampling};
use nimbus_scene::record;
use nimbus_scene::scene::Scene;
use std::fmt::Write as _;
use wgpu::util::DeviceExt;

/// Cascades fitted to the camera's view of a directional light (the scene-wide view follows).
pub const CASCADES: u32 = 4;
/// The most lights with depth maps (later ones are ray-traced).
pub const MAX_DEPTH_LIGHTS: usize = 32;
/// Bytes the depth maps may take.
const MAX_BYTES: u64 = 1 << 30;
/// Taps of the Poisson disk (and of PCSS's blocker search).
const POISSON_TAPS: usize = 16;

/// A light with depth maps, as the shaders see it (structure: compiled in).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DepthLight {
    /// The scene light's index.
    pub light: usize,
    pub kind: LightKind,
    /// Its first view in the array, and how many.
    pub first: u32,
    pub count: u32,
    /// Texels along a side of each of its views.
    pub resolution: u32,
    pub filter_size: u32,
    pub filter: ShadowFilter,
    pub sampling: ShadowSampling,
}

/// The lights of `scene` whose mesh shadows come from depth maps: a depth map asked for,
/// shadows on, and a mesh that casts (else there is nothing to draw).
pub(crate) fn depth_lights(scene: &Scene) -> Vec<DepthLight> {
    let casters = scene
        .meshes
        .iter()
        .any(|m| m.casts_shadows && !m.triangles.is_empty());
    let mut first = 0;
    let mut out = Vec::new();
    for (j, l) in scene.lights.iter().enumerate() {
        let Some(map) = l.depth_map else { continue };
        if !casters || !l.shadows || l.kind == LightKind::Ambient || out.len() == MAX_DEPTH_LIGHTS {
            continue;
        }
        let count = match l.kind {
            LightKind::Spot => 1,
            LightKind::Point => 6,
            _ => CASCADES + 1,
        };
        out.push(DepthLight {
            light: j,
            kind: l.kind,
            first,
            count,
            resolution: map.resolution,
            filter_size: map.filter_size,
            filter: map.filter,
            sampling: map.sampling,
        });
        first += count;
    }
    out
}

/// A scene's depth maps on the GPU: the array they are drawn into and their views.
pub(crate) struct DepthMaps {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    pub views: wgpu::Buffer,
    size: u32,
}

/// The array's side for `lights`: the largest resolution asked for.
fn side(lights: &[DepthLight]) -> u32 {
    lights.iter().map(|l| l.resolution).max().unwrap_or(1)
}

/// The views a shader's uniform array holds: at least [`MIN_VIEWS`] (lavapipe miscompiles a
/// dynamic index into a uniform array of one element: a spot light alone crashed it).
fn view_slots(lights: &[DepthLight]) -> u32 {
    lights.iter().map(|l| l.count).sum::<u32>().max(MIN_VIEWS)
}

/// The fewest views the uniform array holds.
const MIN_VIEWS: u32 = 2;

/// The views' uniform bytes, padded to [`view_slots`].
fn view_bytes(views: &[DepthView], slots: u32) -> Vec<u8> {
    let mut bytes = Vec::new();
    for v in views {
        record::pack(v, &mut bytes);
    }
    for _ in views.len()..slots as usize {
        record::pack(&DepthView::default(), &mut bytes);
    }
    bytes
}

impl DepthMaps {
    /// The maps of `layout`'s depth lights for `scene`, drawn; None without such a light. Refused
    /// naming the lights where they are past the adapter's texture limits or [`MAX_BYTES`].
    pub fn new(gpu: &Gpu, scene: &Scene, layout: &Layout) -> Result<Option<Self>, Error> {
        let lights = &layout.depth_lights;
        if lights.is_empty() {
            return Ok(None);
        }
        let size = side(lights);
        let layers: u32 = lights.iter().map(|l| l.count).sum();
        let bytes = u64::from(size) * u64::from(size) * 4 * u64::from(layers);
        let limit = MAX_BYTES.min(gpu.limits.max_buffer_size);
        let what = || {
            let numbers: Vec<String> = lights.iter().map(|l| (l.light + 1).to_string()).collect();
            format!(
                "the depth maps of light {}: {layers} maps of {size}×{size} (dmapResolution)",
                numbers.join(", ")
            )
        };
        if bytes > limit {
            return Err(Error::OutOfMemory {
                what: what(),
                bytes,
                limit,
            });
        }
        if size > gpu.limits.max_texture_dimension_2d
            || layers > gpu.limits.max_texture_array_layers
        {
            return Err(Error::OutOfMemory {
                what: format!(
                    "{} (the adapter's largest: {} texels a side, {} maps)",
                    what(),
                    gpu.limits.max_texture_dimension_2d,
                    gpu.limits.max_texture_array_layers
                ),
                bytes,
                limit,
            });
        }
        let device = &gpu.device;
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth maps"),
            size: wgpu::Extent3d {
                width: size,
                height: size,
                depth_or_array_layers: layers,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let seen = views(scene, lights, size);
        let views = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("depth views"),
            contents: &view_bytes(&seen, view_slots(lights)),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let maps = Self {
            texture,
            view,
            views,
            size,
        };
        maps.draw(gpu, scene, lights, &seen)?;
        Ok(Some(maps))
    }

    /// Takes the views of `scene` (an edit: the camera, a light, a mesh moved) and draws the
    /// maps again; false where the maps' structure changed (prepare anew).
    pub fn rewrite(&self, gpu: &Gpu, scene: &Scene, layout: &Layout) -> Result<bool, Error> {
        let lights = &layout.depth_lights;
        if side(lights) != self.size {
            return Ok(false);
        }
        let seen = views(scene, lights, self.size);
        gpu.queue
            .write_buffer(&self.views, 0, &view_bytes(&seen, view_slots(lights)));
        self.draw(gpu, scene, lights, &seen)?;
        Ok(true)
    }

    /// Draws every view (`views`, of `lights`): the casting meshes' triangles, depth only.
    fn draw(
        &self,
        gpu: &Gpu,
        scene: &Scene,
        lights: &[DepthLight],
        views: &[DepthView],
    ) -> Result<(), Error> {
        let device = &gpu.device;
        let positions: Vec<f32> = scene
            .meshes
            .iter()
            .filter(|m| m.casts_shadows)
            .flat_map(|m| {
                m.triangles
                    .iter()
                    .flat_map(|t| t.map(|i| m.positions[i as usize].to_array()))
            })
            .flatten()
            .collect();
        let vertices = (positions.len() / 3) as u32;
        let vertex_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("depth map triangles"),
            contents: bytemuck::cast_slice(&positions),
            usage: wgpu::BufferUsages::VERTEX,
        });
        // each view's matrix at its own 256-byte offset
        let stride = u64::from(gpu.limits.min_uniform_buffer_offset_alignment).max(64);
        let mut matrices = vec![0u8; stride as usize * views.len().max(1)];
        for (i, v) in views.iter().enumerate() {
            let at = i * stride as usize;
            matrices[at..at + 64].copy_from_slice(bytemuck::bytes_of(&v.clip_from_world));
        }
        let matrix_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("depth map views"),
            contents: &matrices,
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let (layout, pipeline) = gpu.depth_pipeline();
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("depth map pass"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &matrix_buffer,
                    offset: 0,
                    size: std::num::NonZeroU64::new(64),
                }),
            }],
        });
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("depth maps"),
        });
        let mut layer = 0u32;
        for dl in lights {
            for _ in 0..dl.count {
                let target = self.texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: layer,
                    array_layer_count: Some(1),
                    ..Default::default()
                });
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("depth map"),
                    color_attachments: &[],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &target,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Store,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                let r = dl.resolution as f32;
                pass.set_viewport(0.0, 0.0, r, r, 0.0, 1.0);
                pass.set_scissor_rect(0, 0, dl.resolution, dl.resolution);
                pass.set_pipeline(pipeline);
                pass.set_bind_group(0, &bind, &[(u64::from(layer) * stride) as u32]);
                pass.set_vertex_buffer(0, vertex_buffer.slice(..));
                pass.draw(0..vertices, 0..1);
                layer += 1;
            }
        }
        gpu.queue.submit([encoder.finish()]);
        Ok(())
    }

    /// The bind group entries of the maps and their views (binding order of
    /// [`layout_entries`]).
    pub fn entries(&self) -> [wgpu::BindGroupEntry<'_>; 2] {
        [
            wgpu::BindGroupEntry {
                binding: bindings::DEPTH_MAPS,
                resource: wgpu::BindingResource::TextureView(&self.view),
            },
            wgpu::BindGroupEntry {
                binding: bindings::DEPTH_VIEWS,
                resource: self.views.as_entire_binding(),
            },
        ]
    }
}

/// The layout entries of the depth maps a pass reads (none without depth lights).
pub(crate) fn layout_entries(up: &Layout) -> Vec<wgpu::BindGroupLayoutEntry> {
    if up.depth_lights.is_empty() {
        return Vec::new();
    }
    let stage = wgpu::ShaderStages::COMPUTE;
    vec![
        wgpu::BindGroupLayoutEntry {
            binding: bindings::DEPTH_MAPS,
            visibility: stage,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Depth,
                view_dimension: wgpu::TextureViewDimension::D2Array,
                multisampled: false,
            },
            count: None,
        },
        wgpu::BindGroupLayoutEntry {
            binding: bindings::DEPTH_VIEWS,
            visibility: stage,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        },
    ]
}

/// A fixed Poisson disk of [`POISSON_TAPS`] points in the unit disk: dart throwing with a
/// shrinking distance, from a fixed hash (the same taps every run).
fn poisson_disk() -> Vec<[f32; 2]> {
    let mut points: Vec<[f32; 2]> = Vec::new();
    let mut min = 0.45f32;
    let mut key = 1u32;
    while points.len() < POISSON_TAPS {
        for _ in 0..2000 {
            key = nimbus_scene::generate::lowbias32(key);
            let x = (key >> 8) as f32 / 8_388_608.0 - 1.0;
            key = nimbus_scene::generate::lowbias32(key);
            let y = (key >> 8) as f32 / 8_388_608.0 - 1.0;
            if x * x + y * y > 1.0 {
                continue;
            }
            if points.iter().all(|p| (p[0] - x).hypot(p[1] - y) >= min) {
                points.push([x, y]);
                if points.len() == POISSON_TAPS {
                    break;
                }
            }
        }
        min *= 0.9;
    }
    points
}

/// The WGSL that reads the depth maps: without depth lights a `depth_visibility` never asked;
/// with them the records, bindings, each light's structure and shaders/depth_map.wgsl.
pub(crate) fn source(up: &Layout) -> String {
    let lights = &up.depth_lights;
    if lights.is_empty() {
        return "const DEPTH_LIGHTS: u32 = 0u;\nfn depth_visibility(k: u32, q: vec3<f32>, n: vec3<f32>, key: u32) -> f32 {\n    return 1.0;\n}\n".to_owned();
    }
    let mut s = record::wgsl(&DepthView::default());
    let views = view_slots(lights);
    let _ = writeln!(
        s,
        "const DEPTH_LIGHTS: u32 = {}u;\nconst DEPTH_SIZE: f32 = {:.1};\nconst POISSON_TAPS: u32 = {POISSON_TAPS}u;",
        lights.len(),
        side(lights) as f32
    );
    s.push_str("@group(0) @binding(BINDING_DEPTH_MAPS) var depth_maps: texture_depth_2d_array;\n");
    let _ = writeln!(
        s,
        "@group(0) @binding(BINDING_DEPTH_VIEWS) var<uniform> depth_views: array<DepthView, {views}>;"
    );
    let taps: Vec<String> = poisson_disk()
        .iter()
        .map(|p| format!("vec2<f32>({:?}, {:?})", p[0], p[1]))
        .collect();
    let _ = writeln!(
        s,
        "const POISSON: array<vec2<f32>, {POISSON_TAPS}> = array<vec2<f32>, {POISSON_TAPS}>({});",
        taps.join(", ")
    );
    s.push_str("fn depth_light(k: u32) -> DepthLight {\n    switch k {\n");
    for (k, l) in lights.iter().enumerate() {
        let kind = match l.kind {
            LightKind::Directional => "DEPTH_DIRECTIONAL",
            LightKind::Point => "DEPTH_POINT",
            _ => "DEPTH_SPOT",
        };
        let filter = match l.filter {
            ShadowFilter::Hard => "FILTER_HARD",
            ShadowFilter::Pcf => "FILTER_PCF",
            ShadowFilter::Pcss => "FILTER_PCSS",
        };
        let sampling = match l.sampling {
            ShadowSampling::Regular => "TAPS_REGULAR",
            ShadowSampling::Poisson => "TAPS_POISSON",
            ShadowSampling::Rotated => "TAPS_ROTATED",
        };
        let _ = writeln!(
            s,
            "        case {k}u: {{\n            return DepthLight({kind}, {}u, {}u, {filter}, {sampling}, {}u);\n        }}",
            l.first, l.count, l.filter_size
        );
    }
    s.push_str("        default: {\n            return DepthLight(DEPTH_SPOT, 0u, 1u, FILTER_HARD, TAPS_REGULAR, 0u);\n        }\n    }\n}\n");
    s.push_str(crate::shaders::CUBE);
    s.push_str(include_str!("../shaders/depth_map.wgsl"));
    s
}

/// The depth pass's WGSL: each triangle's corners into one view's clip space.
pub(crate) const PASS_SOURCE: &str = "struct PassView {\n    clip_from_world: mat4x4<f32>,\n}\n@group(0) @binding(0) var<uniform> pass_view: PassView;\n@vertex\nfn main(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {\n    return pass_view.clip_from_world * vec4<f32>(p, 1.0);\n}\n";

/// The depth pass's bind group layout and pipeline (device.rs keeps them).
pub(crate) fn pipeline(device: &wgpu::Device) -> (wgpu::BindGroupLayout, wgpu::RenderPipeline) {
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("depth map pass"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: true,
                min_binding_size: std::num::NonZeroU64::new(64),
            },
            count: None,
        }],
    });
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("depth map pass"),
        source: wgpu::ShaderSource::Wgsl(PASS_SOURCE.into()),
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("depth map pass"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("depth map pass"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: 12,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &[wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x3,
                    offset: 0,
                    shader_location: 0,
                }],
            })],
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            // slope-scaled: a plane at a grazing angle to the light keeps clear of its own map
            bias: wgpu::DepthBiasState {
                constant: 2,
                slope_scale: 1.5,
                clamp: 0.0,
            },
        }),
        multisample: Default::default(),
        fragment: None,
        multiview_mask: None,
        cache: None,
    });
    (layout, pipeline)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_poisson_disk_spreads_its_taps() {
        let p = poisson_disk();
        assert_eq!(p.len(), POISSON_TAPS);
        let closest = p
            .iter()
            .enumerate()
            .flat_map(|(i, a)| {
                p[i + 1..]
                    .iter()
                    .map(move |b| (a[0] - b[0]).hypot(a[1] - b[1]))
            })
            .fold(f32::MAX, f32::min);
        assert!(closest > 0.2, "{closest}");
        assert!(p.iter().all(|q| q[0].hypot(q[1]) <= 1.0));
    }
}
