//! A scene's data on the GPU, shared by every pass that reads the volume: where each container
//! goes in the grid and extras atlases (rgba16float 3D textures, containers stacked along z; the
//! shader clamps each lookup to its own container's voxel centres, so filtering never bleeds
//! between containers), the ramp atlas ([`RAMP_TEXELS`] texels, three rows per container), the
//! brick table, and the bind group entries those passes share.

use crate::bindings;
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::{Layout, ramp_texels, values};
use crate::shaders::RAMP_TEXELS;
use glam::UVec3;
use half::f16;
use nimbus_scene::scene::Scene;
use wgpu::util::DeviceExt;

/// A scene's data on the GPU, shared by the shadow and march passes.
pub(crate) struct Uploaded {
    pub layout: Layout,
    /// The scene's values ([`values`]), rewritten by an edit.
    pub values: wgpu::Buffer,
    /// The brick flags (crate::linear), rewritten by an edit.
    pub bricks: wgpu::Texture,
    bricks_view: wgpu::TextureView,
    pub grids: wgpu::TextureView,
    pub extras: wgpu::TextureView,
    ramp_atlas: wgpu::Texture,
    pub ramps: wgpu::TextureView,
    pub sampler: wgpu::Sampler,
    /// The meshes' hierarchy, triangles, materials and extra words (crate::surfaces; empty
    /// without meshes), read by the march and, for meshes shadowing fluids, the light cache; and
    /// the visibility pass's vertices.
    pub surfaces: crate::surfaces::Surfaces,
    /// The depth maps of the lights that have them (crate::depth_maps), drawn.
    pub depth_maps: Option<crate::depth_maps::DepthMaps>,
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

/// The memory an upload of `texels` atlas texels takes: the host packs each texel as half floats
/// (8 bytes, 16 with velocity or falloff) and wgpu stages a copy of them; on a CPU adapter
/// (lavapipe) the textures live in host memory too.
fn upload_bytes(texels: u64, extras: bool, cpu_adapter: bool) -> u64 {
    // the packed half floats and wgpu's staging copy of them
    let mut per_texel = 8 + 8;
    if extras {
        per_texel += 8 + 8;
    }
    if cpu_adapter {
        per_texel += if extras { 16 } else { 8 };
    }
    texels.saturating_mul(per_texel)
}

/// Refuses an upload that would not fit in the memory the machine has available: a 1024³ grid
/// needs 16–48 GiB ([`upload_bytes`]), and a clear error (in auto mode, the reference) is better
/// than the kernel's out-of-memory kill.
fn check_host_memory(gpu: &Gpu, texels: u64, extras: bool) -> Result<(), Error> {
    let Some(available) = crate::device::available_memory() else {
        return Ok(());
    };
    let bytes = upload_bytes(
        texels,
        extras,
        gpu.info.device_type == wgpu::DeviceType::Cpu,
    );
    if bytes > available {
        return Err(Error::HostMemory {
            what: format!("uploading the grids ({texels} atlas texels)"),
            bytes,
            available,
        });
    }
    Ok(())
}

/// The texels of an atlas of `size` as half floats, `C` a texel: each container's voxels
/// (`texel(container, x, y, z)`) at its slot, `default` elsewhere; a z slice a task.
fn pack<const C: usize>(
    layout: &Layout,
    containers: &[nimbus_scene::fluid::Container],
    size: UVec3,
    default: [f32; C],
    texel: impl Fn(&nimbus_scene::fluid::Container, i32, i32, i32) -> [f32; C] + Sync,
) -> Vec<u16> {
    use rayon::prelude::*;
    let fill = default.map(|v| f16::from_f32(v).to_bits());
    let slice = (size.x * size.y) as usize * C;
    let mut out = vec![0u16; slice * size.z as usize];
    out.par_chunks_mut(slice).enumerate().for_each(|(z, out)| {
        for t in out.chunks_exact_mut(C) {
            t.copy_from_slice(&fill);
        }
        let z = z as u32;
        let Some((c, slot)) = containers
            .iter()
            .zip(&layout.slots)
            .find(|(c, s)| (s.origin_z..s.origin_z + c.resolution.z).contains(&z))
        else {
            return;
        };
        let r = c.resolution;
        let k = (z - slot.origin_z) as i32;
        for y in 0..r.y as usize {
            let row = (y * size.x as usize) * C;
            for (x, t) in out[row..row + r.x as usize * C]
                .chunks_exact_mut(C)
                .enumerate()
            {
                for (t, v) in t.iter_mut().zip(texel(c, x as i32, y as i32, k)) {
                    *t = f16::from_f32(v).to_bits();
                }
            }
        }
    });
    out
}

impl Uploaded {
    /// Uploads `scene`'s grids, laid out as `layout` ([`Layout::new`] of the scene).
    pub(crate) fn new(gpu: &Gpu, scene: &Scene, layout: Layout) -> Result<Self, Error> {
        let (device, queue) = (&gpu.device, &gpu.queue);
        let containers = &scene.containers;
        for (c, slot) in containers.iter().zip(&layout.slots) {
            let size = layout.atlas.with_z(slot.origin_z + c.resolution.z);
            check_3d(gpu, "grid atlas", c, size, 8)?;
        }
        let atlas = layout.atlas;
        // without a velocity or falloff grid anywhere every extras texel is (0, 0, 0, 1): one
        // texel says the same (lookups clamp), and the atlas costs nothing
        let any_extras = containers
            .iter()
            .any(|c| c.grids.velocity.is_some() || c.grids.falloff.is_some());
        let atlas_texels = atlas.as_u64vec3().element_product();
        check_host_memory(gpu, atlas_texels, any_extras)?;
        let extras_size = if any_extras { atlas } else { UVec3::ONE };
        // r16float where only density is read, else rgba16float: density, temperature, fuel,
        // pressure
        let grid_texels = if layout.density_only {
            pack(&layout, containers, atlas, [0.0], |c, x, y, z| {
                [c.grids.density.as_ref().map_or(0.0, |g| g.voxel(x, y, z))]
            })
        } else {
            pack(&layout, containers, atlas, [0.0; 4], |c, x, y, z| {
                let g = &c.grids;
                [&g.density, &g.temperature, &g.fuel, &g.pressure]
                    .map(|g| g.as_ref().map_or(0.0, |g| g.voxel(x, y, z)))
            })
        };
        // velocity and the falloff grid (without either anywhere, the one texel of no velocity
        // and no falloff)
        let no_extras = [0.0, 0.0, 0.0, 1.0];
        let extra_texels = if any_extras {
            pack(&layout, containers, extras_size, no_extras, |c, x, y, z| {
                let g = &c.grids;
                let [u, v, w] = g.velocity.as_ref().map_or([0.0; 3], |v| v.voxel(x, y, z));
                [
                    u,
                    v,
                    w,
                    g.falloff.as_ref().map_or(1.0, |f| f.voxel(x, y, z)),
                ]
            })
        } else {
            no_extras.map(|v| f16::from_f32(v).to_bits()).to_vec()
        };
        let atlas_texture = |label: &str, data: &[u16], size: UVec3, density_only: bool| {
            let format = if density_only {
                wgpu::TextureFormat::R16Float
            } else {
                wgpu::TextureFormat::Rgba16Float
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
                bytemuck::cast_slice(data),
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

        let rows = (3 * containers.len()).max(1) as u32;
        let ramp_texels = ramp_texels(scene);
        let ramp_atlas = device.create_texture_with_data(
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
        );
        let ramps = view(ramp_atlas.clone());
        let values = values(&layout);
        if values.len() as u64 > gpu.limits.max_uniform_buffer_binding_size {
            return Err(Error::OutOfMemory {
                what: format!(
                    "the values of {} containers and {} lights",
                    containers.len(),
                    scene.lights.len()
                ),
                bytes: values.len() as u64,
                limit: gpu.limits.max_uniform_buffer_binding_size,
            });
        }
        let values = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene values"),
            contents: &values,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let table: &[u8] = bytemuck::cast_slice(&layout.brick_table);
        let bricks = crate::linear::texture(
            gpu,
            "brick occupancy",
            table,
            wgpu::TextureFormat::R32Uint,
            4,
        )
        .ok_or_else(|| Error::OutOfMemory {
            what: format!("the brick table of {} bricks", layout.brick_table.len()),
            bytes: table.len() as u64,
            limit: crate::linear::limit(gpu, 4),
        })?;
        let bricks_view = bricks.create_view(&wgpu::TextureViewDescriptor::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("linear clamp"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let surfaces = if layout.has_meshes {
            crate::surfaces::upload(gpu, &scene.meshes)?
        } else {
            crate::surfaces::Surfaces::default()
        };
        let depth_maps = crate::depth_maps::DepthMaps::new(gpu, scene, &layout)?;
        Ok(Self {
            depth_maps,
            layout,
            values,
            bricks,
            bricks_view,
            grids,
            extras,
            ramp_atlas,
            ramps,
            sampler,
            surfaces,
        })
    }

    /// The bind group entries of the surfaces' textures (none without meshes).
    pub fn surface_entries(&self) -> impl Iterator<Item = wgpu::BindGroupEntry<'_>> {
        crate::surfaces::BINDINGS
            .into_iter()
            .zip(&self.surfaces.textures)
            .map(|(binding, view)| wgpu::BindGroupEntry {
                binding,
                resource: wgpu::BindingResource::TextureView(view),
            })
    }

    /// The bind group entries of the depth maps (none without depth-map lights): the march's.
    pub fn depth_entries(&self) -> impl Iterator<Item = wgpu::BindGroupEntry<'_>> {
        self.depth_maps.iter().flat_map(|m| m.entries())
    }

    /// Takes the values of `scene` (laid out as `layout`), an edit of the scene this was uploaded
    /// from with the same grids: its records, ramps and brick flags are written over the old ones
    /// in place. False
    /// (and nothing written) where the edit moves the atlas layout (containers, lights, the
    /// grids a shader reads) and needs a fresh upload.
    pub(crate) fn rewrite(
        &mut self,
        gpu: &Gpu,
        scene: &Scene,
        layout: Layout,
    ) -> Result<bool, Error> {
        let old = &self.layout;
        let same_place = layout.atlas == old.atlas
            && layout.density_only == old.density_only
            && layout.lights.len() == old.lights.len()
            && layout.brick_table.len() == old.brick_table.len()
            && layout.slots.len() == old.slots.len()
            && layout
                .slots
                .iter()
                .zip(&old.slots)
                .all(|(a, b)| a.origin_z == b.origin_z);
        if !same_place
            || layout.has_meshes != old.has_meshes
            || layout.depth_lights != old.depth_lights
        {
            return Ok(false);
        }
        // the meshes' tables and depth maps are made again (an edit may move or change any
        // mesh, light or the camera the cascades follow)
        if let Some(maps) = &self.depth_maps
            && !maps.rewrite(gpu, scene, &layout)?
        {
            return Ok(false);
        }
        if layout.has_meshes {
            self.surfaces = crate::surfaces::upload(gpu, &scene.meshes)?;
        }
        let queue = &gpu.queue;
        queue.write_buffer(&self.values, 0, &values(&layout));
        crate::linear::write(
            gpu,
            &self.bricks,
            bytemuck::cast_slice(&layout.brick_table),
            4,
        );
        let size = self.ramp_atlas.size();
        queue.write_texture(
            self.ramp_atlas.as_image_copy(),
            &texels(&ramp_texels(scene)),
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(RAMP_TEXELS * 8),
                rows_per_image: Some(size.height),
            },
            size,
        );
        self.layout = layout;
        Ok(true)
    }

    /// A pass's bind group entries: its uniform (bindings::UNIFORM), the volume data, then `extra`.
    pub fn bind_entries<'a>(
        &'a self,
        uniform: &'a wgpu::Buffer,
        extra: impl IntoIterator<Item = wgpu::BindGroupEntry<'a>>,
    ) -> Vec<wgpu::BindGroupEntry<'a>> {
        let mut all = vec![wgpu::BindGroupEntry {
            binding: bindings::UNIFORM,
            resource: uniform.as_entire_binding(),
        }];
        all.extend(self.entries());
        all.extend(extra);
        all
    }

    /// The bind group entries of the volume data (bindings::BRICKS … SAMPLER, VALUES).
    pub fn entries(&self) -> [wgpu::BindGroupEntry<'_>; 6] {
        [
            wgpu::BindGroupEntry {
                binding: bindings::VALUES,
                resource: self.values.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: bindings::BRICKS,
                resource: wgpu::BindingResource::TextureView(&self.bricks_view),
            },
            wgpu::BindGroupEntry {
                binding: bindings::GRIDS,
                resource: wgpu::BindingResource::TextureView(&self.grids),
            },
            wgpu::BindGroupEntry {
                binding: bindings::EXTRAS,
                resource: wgpu::BindingResource::TextureView(&self.extras),
            },
            wgpu::BindGroupEntry {
                binding: bindings::RAMPS,
                resource: wgpu::BindingResource::TextureView(&self.ramps),
            },
            wgpu::BindGroupEntry {
                binding: bindings::SAMPLER,
                resource: wgpu::BindingResource::Sampler(&self.sampler),
            },
        ]
    }
}

/// A pass's bind group layout: its uniform (bindings::UNIFORM), the volume data, then `extra`
/// (mirrors [`Uploaded::bind_entries`]).
pub(crate) fn pass_layout_entries(
    extra: impl IntoIterator<Item = wgpu::BindGroupLayoutEntry>,
) -> Vec<wgpu::BindGroupLayoutEntry> {
    let mut entries = vec![uniform_entry(bindings::UNIFORM)];
    entries.extend(volume_layout_entries());
    entries.extend(extra);
    entries
}

/// The light cache as its passes fill it: a storage buffer of rgba16float texels
/// ([`crate::shadow::CacheTarget`]), copied into the 3D texture the march samples.
pub(crate) fn cache_storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    storage_entry(binding, false)
}

/// The bind group layout entries of the volume data (bindings::BRICKS … SAMPLER, VALUES).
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
        uniform_entry(bindings::VALUES),
        crate::linear::entry(bindings::BRICKS),
        texture(bindings::GRIDS, wgpu::TextureViewDimension::D3),
        texture(bindings::EXTRAS, wgpu::TextureViewDimension::D3),
        texture(bindings::RAMPS, wgpu::TextureViewDimension::D2),
        wgpu::BindGroupLayoutEntry {
            binding: bindings::SAMPLER,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_1024_cubed_upload_is_counted_before_anything_is_allocated() {
        let gib = 1u64 << 30;
        assert_eq!(upload_bytes(1 << 30, false, false), 16 * gib);
        assert_eq!(upload_bytes(1 << 30, false, true), 24 * gib);
        assert_eq!(upload_bytes(1 << 30, true, true), 48 * gib);
        assert_eq!(upload_bytes(u64::MAX, true, true), u64::MAX);
        // Linux says what it has
        if cfg!(target_os = "linux") {
            assert!(crate::device::available_memory().is_some_and(|b| b > 0));
        }
    }
}
