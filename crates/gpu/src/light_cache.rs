//! The exact light cache pass (shaders/light_cache.wgsl): for every receiving container and
//! shadowed light, the optical depth towards the light at each vertex of the container's grid,
//! marched through every container that shadows it, as the reference marches its shadow rays.
//! For a point or spot light each vertex marches its own ray; for a directional light (every
//! shadow ray parallel) the vertices are swept slice by slice from the light's side, each vertex
//! continuing the optical depth of the slice one [`jump`] upstream, at most [`SWEEP_JUMP`] slices
//! (S1b 128³: 1.13 s → 0.46 s of cache on lavapipe, 256³: 15.6 → 2.4 s; a light direction off the
//! voxel lattice costs 65.1 → 58.7 dB against the reference through the interpolation). Where the
//! light's ray lands on a vertex sooner, the vertices form chains along the light, each walked by
//! one invocation in a single dispatch (`Fill::Chains`: S1b's cache run 0.48 → 0.25 s).
//!
//! The cache holds τ, not the transmittance: the volume pass interpolates τ trilinearly between
//! vertices and takes exp(−τ), which is exact through a homogeneous medium and keeps the lit face
//! of a dense cloud lit. This replaced the Fourier opacity maps as the default source of the
//! cache: their truncated series spreads a steep rise of optical depth over the depths in front
//! of it, which darkened dense media (docs/performance.md §shadows has the measurements).

use crate::atlas::{self, Uploaded};
use crate::bindings;
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::Layout;
use crate::plan::{Bake, LightRef, Plan};
use crate::scene_block;
use crate::shaders;
use glam::{Mat4, UVec3, Vec3};
use nimbus_scene::light::LightKind;
use nimbus_scene::params::ContainerParams;
use nimbus_scene::record;
use nimbus_scene::scene::Scene;
use std::fmt::Write as _;
use wgpu::util::DeviceExt;

/// Slices a sweep jumps upstream per step (light_cache.wgsl `sweep`): each jump interpolates the
/// upstream slice once, so fewer, longer jumps blur the shadow less and cost more samples.
const SWEEP_JUMP: u32 = 4;
// the default key light's direction lands on a vertex within this many slices (chains)
const _: () = assert!(SWEEP_JUMP >= nimbus_scene::scene::KEY_LIGHT_STEPS);

/// One layer of the cache as the bake reads it (its WGSL struct comes from this: [`record!`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CacheLayer {
    /// The receiver's texture space to world.
    pub world_from_texture: Mat4,
    /// The layer's cells per axis ([`cells`]; one vertex more per axis).
    pub resolution: UVec3,
    /// First z texel of the layer in the cache.
    pub origin_z: u32,
    /// Sweep: the upstream point's offset from a vertex, in voxels (±K along `axis`).
    pub jump: Vec3,
    /// Sweep: the axis the slices are perpendicular to.
    pub axis: u32,
    /// Sweep: the world direction towards the light.
    pub to_light: Vec3,
    /// Sweep: slices the ring holds.
    pub ring: u32,
    /// Sweep: the world length of one jump.
    pub segment: f32,
    /// Sweep: the samples one jump takes.
    pub samples: u32,
    /// The cache's texels a row (crate::shadow::CacheTarget).
    pub row: u32,
    /// The cache's rows a z slice.
    pub rows: u32,
}
nimbus_scene::record!(CacheLayer {
    world_from_texture,
    resolution,
    origin_z,
    jump,
    axis,
    to_light,
    ring,
    segment,
    samples,
    row,
    rows,
});

/// The slices one sweep dispatch fills, at a 256-byte stride (the dynamic offset's alignment):
/// `count` of them from `first`, `step` (±1) apart. They are independent: each reads only slices
/// K or more upstream, filled by earlier dispatches.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct SweepSlice {
    first: u32,
    count: u32,
    step: i32,
    _pad: [u32; 61],
}
nimbus_scene::record!(SweepSlice { first, count, step });

/// The layout test's view of this pass's records (SweepSlice by its WGSL size: the Rust one is a
/// 256-byte stride).
pub(crate) fn mirrored_records() -> Vec<crate::shaders::MirroredRecord> {
    use crate::shaders::mirrored_pod;
    let shader = || {
        record::wgsl(&<CacheLayer as bytemuck::Zeroable>::zeroed())
            + &record::wgsl(&SweepSlice::new(0, 0, 0))
    };
    let slice_size = record::offsets(&SweepSlice::new(0, 0, 0)).1;
    vec![
        mirrored_pod::<CacheLayer>(shader(), std::mem::size_of::<CacheLayer>()),
        mirrored_pod::<SweepSlice>(shader(), slice_size),
    ]
}

impl SweepSlice {
    fn new(first: u32, count: u32, step: i32) -> Self {
        Self {
            first,
            count,
            step,
            _pad: [0; 61],
        }
    }
}

/// How one layer is filled.
enum Fill {
    /// One whole shadow ray per vertex.
    Rays,
    /// Slice by slice along the record's axis, in this order, K slices a dispatch.
    Sweep { slices: Vec<u32>, jump: u32 },
    /// The jump lands on a vertex: one invocation walks each chain of vertices along the light
    /// from the `starts` where the chains enter the receiver.
    Chains { starts: u32 },
}

/// The record and fill of one layer: a sweep where the light is directional, rays otherwise.
fn layer_record(scene: &Scene, up: &Layout, bake: &Bake) -> (CacheLayer, Fill) {
    let receiver = &scene.containers[bake.receiver];
    let p = &up.params[bake.receiver];
    let n = up.cache_cells[bake.receiver];
    let mut record = CacheLayer {
        world_from_texture: receiver.world_from_texture().as_mat4(),
        resolution: n,
        origin_z: bake.origin_z,
        jump: Vec3::ZERO,
        axis: 0,
        to_light: Vec3::ZERO,
        ring: 1,
        segment: 0.0,
        samples: 1,
        row: 0,
        rows: 0,
    };
    let Some(to_light) = parallel_light(up, p, bake.light) else {
        return (record, Fill::Rays);
    };
    let Some(LatticeStep {
        axis,
        k,
        jump,
        aligned,
    }) = lattice_step(p, to_light, n)
    else {
        return (record, Fill::Rays);
    };
    // a dense receiver keeps one ray per vertex unless its light lands on vertices (chains
    // interpolate nothing): the sweep's interpolation between slices cost the cloud of the shared
    // data 2.7 dB (a receiver whose near samples are for texture detail sweeps: the
    // three-container preset's cache 10.6 → 3.9 s)
    if up.dense[bake.receiver] && !aligned {
        return (record, Fill::Rays);
    }
    let texture_jump = jump / n.as_vec3();
    record.jump = jump;
    record.axis = axis as u32;
    record.to_light = to_light;
    record.ring = 2 * k;
    record.segment = record
        .world_from_texture
        .transform_vector3(texture_jump)
        .length();
    let local = (p.local_per_texture * texture_jump).length();
    record.samples = ((local / p.shadow_step_local).ceil() as u32).clamp(1, 1 << 16);
    if aligned {
        // per axis, the slab of vertices whose upstream point is outside (light_cache.wgsl
        // chain_start): |jump| vertices thick, the two other axes whole
        let v = n + 1;
        let depth = jump.abs().as_uvec3().min(v);
        let starts = (0..3)
            .map(|a| depth[a] * v[(a + 1) % 3] * v[(a + 2) % 3])
            .sum();
        return (record, Fill::Chains { starts });
    }
    // from the light's side: the slices whose upstream point is already filled come later
    let slices: Vec<u32> = if jump[axis] > 0.0 {
        (0..=n[axis]).rev().collect()
    } else {
        (0..=n[axis]).collect()
    };
    (record, Fill::Sweep { slices, jump: k })
}

/// The direction towards a light whose rays are parallel (a directional light, or the built-in
/// light), `None` for any other.
pub(crate) fn parallel_light(up: &Layout, p: &ContainerParams, light: LightRef) -> Option<Vec3> {
    match light {
        LightRef::Builtin => Some(p.builtin_light_dir),
        LightRef::Scene(j) => {
            (up.lights[j].kind == LightKind::Directional as u32).then(|| -up.lights[j].direction)
        }
    }
}

/// How a parallel light crosses a cache of `n` cells: along `axis`, `jump` cells every `k`
/// slices, `aligned` where that lands on a vertex.
pub(crate) struct LatticeStep {
    pub axis: usize,
    pub k: u32,
    pub jump: Vec3,
    pub aligned: bool,
}

/// The sweep's step for the light `to_light` through a receiver's cache of `n` cells (`None`
/// where the direction has no component in the receiver's space).
pub(crate) fn lattice_step(p: &ContainerParams, to_light: Vec3, n: UVec3) -> Option<LatticeStep> {
    let voxels = p.texture_from_world.transform_vector3(to_light) * n.as_vec3();
    let axis = voxels.abs().max_position();
    if !voxels.is_finite() || voxels[axis] == 0.0 {
        return None;
    }
    let per_slice = voxels / voxels[axis].abs();
    let (k, jump, aligned) = jump(per_slice, SWEEP_JUMP.min(n[axis]).max(1));
    Some(LatticeStep {
        axis,
        k,
        jump,
        aligned,
    })
}

/// The sweep's jump for a light whose direction moves `per_slice` voxels a slice (±1 along the
/// axis): the fewest slices, up to `most`, after which it lands on a vertex (then exactly, and
/// `true`: the upstream value is read, not interpolated), else `most`.
fn jump(per_slice: Vec3, most: u32) -> (u32, Vec3, bool) {
    for k in 1..=most {
        let jump = per_slice * k as f32;
        if (jump - jump.round()).abs().max_element() < 1e-4 {
            return (k, jump.round(), true);
        }
    }
    (most, per_slice * most as f32, false)
}

/// The bake shader's glue: `layer_tau(q)` per layer, a switch on the `LAYER` override that sums
/// the shadow march of each of the layer's casters with its records (`TS<i>()`, the texture
/// record a shadow ray reads: scene_block::constants).
fn glue(plan: &Plan) -> String {
    let mut s = String::from("// generated by nimbus_gpu::light_cache::glue for this scene\n");
    s.push_str("override LAYER: u32 = 0u;\nfn layer_tau(q: vec3<f32>) -> vec3<f32> {\n    switch LAYER {\n");
    for (n, bake) in plan.bakes.iter().enumerate() {
        let toward = scene_block::toward(bake.receiver, bake.light);
        let sum: Vec<String> = bake
            .casters
            .iter()
            .map(|c| format!("caster_tau(C{c}(), S{c}, K{c}(), TS{c}(), q, l)"))
            .collect();
        let sum = if sum.is_empty() {
            "vec3<f32>(0.0)".to_owned()
        } else {
            sum.join(" + ")
        };
        let _ = writeln!(
            s,
            "        case {n}u: {{\n            let l = {toward};\n            return {sum};\n        }}"
        );
    }
    s.push_str("        default: {\n            return vec3<f32>(0.0);\n        }\n    }\n}\n");
    // whether the layer's meshes block, and which way its light is from q
    s.push_str("fn layer_meshes() -> bool {\n    switch LAYER {\n");
    for (n, bake) in plan.bakes.iter().enumerate() {
        let _ = writeln!(
            s,
            "        case {n}u: {{\n            return {};\n        }}",
            bake.meshes
        );
    }
    s.push_str("        default: {\n            return false;\n        }\n    }\n}\n");
    s.push_str("fn layer_toward(q: vec3<f32>) -> ToLight {\n    switch LAYER {\n");
    for (n, bake) in plan.bakes.iter().enumerate() {
        let toward = scene_block::toward(bake.receiver, bake.light);
        let _ = writeln!(
            s,
            "        case {n}u: {{\n            return {toward};\n        }}"
        );
    }
    s.push_str("        default: {\n            return ToLight(vec3<f32>(0.0, 1.0, 0.0), FAR);\n        }\n    }\n}\n");
    s.push_str("fn layer_sigma(q: vec3<f32>, dir: vec3<f32>) -> vec3<f32> {\n    switch LAYER {\n");
    for (n, bake) in plan.bakes.iter().enumerate() {
        let sum: Vec<String> = bake
            .casters
            .iter()
            .map(|c| format!("caster_sigma(C{c}(), S{c}, K{c}(), TS{c}(), q, dir)"))
            .collect();
        let sum = if sum.is_empty() {
            "vec3<f32>(0.0)".to_owned()
        } else {
            sum.join(" + ")
        };
        let _ = writeln!(
            s,
            "        case {n}u: {{\n            return {sum};\n        }}"
        );
    }
    s.push_str("        default: {\n            return vec3<f32>(0.0);\n        }\n    }\n}\n");
    s
}

/// The bake shader for a scene.
pub(crate) fn source(up: &Layout, plan: &Plan) -> String {
    [
        shaders::prelude().as_str(),
        shaders::SHADING,
        &shaders::permutation(),
        shaders::TEXTURE,
        shaders::VOLUME,
        shaders::SAMPLE,
        &scene_block::constants(up),
        &glue(plan),
        &crate::surfaces::trace_source(up),
        &record::wgsl(&<CacheLayer as bytemuck::Zeroable>::zeroed()),
        &record::wgsl(&SweepSlice::new(0, 0, 0)),
        shaders::CACHE_STORE,
        shaders::LIGHT_CACHE,
    ]
    .concat()
}

/// The bake program of `plan` and each layer's pipeline, in the plan's order (compiled once:
/// [`Gpu::program`] keeps them, so frame.rs compiles them ahead on another thread while the grids
/// upload).
pub(crate) fn compile_pipelines(
    gpu: &Gpu,
    scene: &Scene,
    layout: &Layout,
    plan: &Plan,
) -> (
    std::sync::Arc<crate::device::Program>,
    Vec<wgpu::ComputePipeline>,
) {
    let entries = atlas::pass_layout_entries(
        [
            atlas::cache_storage_entry(bindings::LIGHT_CACHE),
            atlas::storage_entry(bindings::RING, false),
            wgpu::BindGroupLayoutEntry {
                binding: bindings::SWEEP_SLICE,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: std::num::NonZeroU64::new(16),
                },
                count: None,
            },
        ]
        .into_iter()
        .chain(crate::surfaces::layout_entries(layout)),
    );
    let program = gpu.program("light cache", source(layout, plan), &entries);
    let pipelines = plan
        .bakes
        .iter()
        .enumerate()
        .map(|(n, bake)| {
            let entry = match layer_record(scene, layout, bake).1 {
                Fill::Rays => "main",
                Fill::Sweep { .. } => "sweep",
                Fill::Chains { .. } => "chains",
            };
            program.pipeline(&gpu.device, entry, &[("LAYER", n as f64)])
        })
        .collect();
    (program, pipelines)
}

/// Records the bake of every layer of `plan` into `cache`.
pub(crate) fn encode(
    gpu: &Gpu,
    scene: &Scene,
    up: &Uploaded,
    plan: &Plan,
    cache: &crate::shadow::CacheTarget,
    encoder: &mut wgpu::CommandEncoder,
) -> Result<(), Error> {
    if plan.bakes.is_empty() {
        return Ok(());
    }
    let device = &gpu.device;
    let (program, pipelines) = compile_pipelines(gpu, scene, &up.layout, plan);
    let stride = std::mem::size_of::<SweepSlice>() as u64;
    for (n, bake) in plan.bakes.iter().enumerate() {
        let (mut record, fill) = layer_record(scene, &up.layout, bake);
        (record.row, record.rows) = (cache.row, cache.rows);
        let pipeline = &pipelines[n];
        let v = record.resolution + 1;
        let (ring_bytes, dispatches) = match &fill {
            Fill::Rays | Fill::Chains { .. } => (16, vec![SweepSlice::new(0, 0, 0)]),
            Fill::Sweep { slices, jump } => {
                let lateral = [1, 2, 0][record.axis as usize];
                let per_slice = u64::from(v[lateral]) * u64::from(v[(lateral + 1) % 3]);
                let step = if slices.len() > 1 && slices[1] < slices[0] {
                    -1
                } else {
                    1
                };
                let chunks = slices
                    .chunks(*jump as usize)
                    .map(|c| SweepSlice::new(c[0], c.len() as u32, step))
                    .collect();
                (u64::from(record.ring) * per_slice * 16, chunks)
            }
        };
        if ring_bytes > gpu.limits.max_storage_buffer_binding_size {
            return Err(Error::OutOfMemory {
                what: format!(
                    "the light cache sweep of container `{}`",
                    scene.containers[bake.receiver].name
                ),
                bytes: ring_bytes,
                limit: gpu.limits.max_storage_buffer_binding_size,
            });
        }
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("light cache layer"),
            contents: bytemuck::bytes_of(&record),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let ring = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("light cache sweep ring"),
            size: ring_bytes,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let slice_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("light cache sweep slices"),
            contents: bytemuck::cast_slice(&dispatches),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let all = up.bind_entries(
            &uniform,
            [
                wgpu::BindGroupEntry {
                    binding: bindings::LIGHT_CACHE,
                    resource: cache.buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::RING,
                    resource: ring.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: bindings::SWEEP_SLICE,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &slice_buffer,
                        offset: 0,
                        size: std::num::NonZeroU64::new(16),
                    }),
                },
            ]
            .into_iter()
            .chain(up.surface_entries()),
        );
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("light cache"),
            layout: &program.layout,
            entries: &all,
        });
        match fill {
            Fill::Rays => one_pass(
                encoder,
                pipeline,
                &bind,
                v.to_array().map(|n| n.div_ceil(4)),
            ),
            Fill::Chains { starts } => {
                // 64 an invocation group, rows of at most 65535 groups (chain_start linearises
                // them)
                let groups = starts.div_ceil(64);
                let row = groups.clamp(1, 65535);
                one_pass(encoder, pipeline, &bind, [row, groups.div_ceil(row), 1]);
            }
            Fill::Sweep { .. } => {
                let a = record.axis as usize;
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                // K slices a dispatch: each reads only slices earlier dispatches filled
                let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("light cache sweep"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(pipeline);
                for k in 0..dispatches.len() {
                    pass.set_bind_group(0, &bind, &[(k as u64 * stride) as u32]);
                    pass.dispatch_workgroups(v[b].div_ceil(8), v[c].div_ceil(8), 1);
                }
            }
        }
    }
    Ok(())
}

/// A fill that is one dispatch of `groups` (rays, chains).
fn one_pass(
    encoder: &mut wgpu::CommandEncoder,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: [u32; 3],
) {
    let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
        label: Some("light cache"),
        timestamp_writes: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind, &[0]);
    pass.dispatch_workgroups(groups[0], groups[1], groups[2]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_jumps_to_the_first_vertex_on_its_light_ray() {
        // along an axis: every slice; S1b's (1, −1, −0.5): every second; off the lattice: K,
        // interpolated
        assert_eq!(
            jump(Vec3::new(0.0, -1.0, 0.0), 4),
            (1, Vec3::new(0.0, -1.0, 0.0), true)
        );
        assert_eq!(
            jump(Vec3::new(1.0, -1.0, -0.5), 4),
            (2, Vec3::new(2.0, -2.0, -1.0), true)
        );
        assert_eq!(
            jump(Vec3::new(1.0, 0.25, 0.0), 4),
            (4, Vec3::new(4.0, 1.0, 0.0), true)
        );
        let (k, j, aligned) = jump(Vec3::new(1.0, 0.3, -0.7), 4);
        assert_eq!((k, aligned), (4, false));
        assert!((j - Vec3::new(4.0, 1.2, -2.8)).abs().max_element() < 1e-6);
        // a receiver too thin for K slices
        assert_eq!(jump(Vec3::new(1.0, 0.3, 0.0), 2).0, 2);
    }
}
