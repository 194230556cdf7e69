//! Where a scene's containers go in the atlases and what the shaders are specialised from, with
//! no GPU: the layout (records, slots, brick table, ramp forms, cache rules per container), the
//! values buffer's bytes, the ramp atlas's texels, and what the light cache is made from.

use crate::shaders::{EVERYWHERE, RAMP_TEXELS, RampForm, Segment};
use glam::{UVec3, Vec3, Vec4};
use nimbus_scene::occupancy::Occupancy;
use nimbus_scene::params::{ContainerParams, LightParams};
use nimbus_scene::record;
use nimbus_scene::scene::Scene;
use nimbus_scene::texture::TextureParams;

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

/// Where a scene's containers go in the atlases, and their records: what the shaders are
/// specialised from (no GPU needed).
#[derive(Clone)]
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
    /// ([`crate::cache_rules::near_steps`]).
    pub near_steps: Vec<u32>,
    /// Whether each container is dense ([`crate::cache_rules::dense`]).
    pub dense: Vec<bool>,
    /// Per container, its shadow_diffusion in [0, 1].
    pub diffusion: Vec<f32>,
    /// Per container, the cells of its light cache layers ([`crate::cache_rules::cells`], finer
    /// where that replaces near samples: [`Layout::refine_caches`]).
    pub cache_cells: Vec<UVec3>,
    /// Whether the scene has meshes (the march then traces them: crate::surfaces).
    pub has_meshes: bool,
    /// Whether every mesh casts shadows (else shadow rays test each triangle's flag).
    pub all_cast: bool,
    /// Whether any mesh with triangles casts shadows (into fluids too: the light cache).
    pub mesh_casters: bool,
    /// Per container, the lights (by index) that do not light it (light linking).
    pub unlit: Vec<Vec<usize>>,
    /// Per light, its shadowRays.
    pub shadow_rays: Vec<u32>,
    /// The lights whose mesh shadows come from depth maps (crate::depth_maps).
    pub depth_lights: Vec<crate::depth_maps::DepthLight>,
}

/// The side of a 3D texture WebGPU's default limits allow: a refined cache keeps within it
/// ([`Layout::refine_caches`]).
const CACHE_SIDE: u64 = 2048;

/// The bytes of the light cache's staging buffer (8 a texel, rows 256-byte aligned) a refined
/// cache keeps within: half of WebGPU's default storage-binding limit (128 MiB).
const REFINED_CACHE_BYTES: u64 = 64 << 20;

/// The samples a refined layer that marches a ray a vertex may take ([`Layout::refine_caches`]):
/// about what 4 near samples cost a 320×240 image whose every step holds the medium.
const REFINED_RAY_SAMPLES: u64 = 1 << 26;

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
        let cache_cells: Vec<UVec3> = containers
            .iter()
            .map(|c| crate::cache_rules::cells(c.resolution))
            .collect();
        let step_depths: Vec<f32> = containers
            .iter()
            .zip(&params)
            .map(|(c, p)| crate::cache_rules::step_depth(c, p))
            .collect();
        let near_steps = containers
            .iter()
            .zip(&textures)
            .zip(step_depths.iter().zip(&cache_cells))
            .map(|((c, t), (&d, &cells))| crate::cache_rules::near_steps(c, t, d, cells))
            .collect();
        let dense = step_depths
            .iter()
            .map(|&d| crate::cache_rules::dense(d, 1.0))
            .collect();
        let mut up = Self {
            depth_lights: crate::depth_maps::depth_lights(scene),
            shadow_rays: scene.lights.iter().map(|l| l.shadow_rays).collect(),
            has_meshes: scene.meshes.iter().any(|m| !m.triangles.is_empty()),
            all_cast: scene.meshes.iter().all(|m| m.casts_shadows),
            unlit: scene
                .containers
                .iter()
                .map(|c| c.unlit_by.clone())
                .collect(),
            mesh_casters: scene
                .meshes
                .iter()
                .any(|m| m.casts_shadows && !m.triangles.is_empty()),
            dense,
            cache_cells,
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
        };
        up.refine_caches(scene, &step_depths);
        up
    }

    /// A finer light cache where it makes a receiver's near samples unnecessary: the fewest cells
    /// a voxel side (up to [`crate::cache_rules::MAX_REFINE`]) at which the cache is neither dense
    /// nor misses its texture ([`crate::cache_rules::finer_cells`]), for a receiver whose faces
    /// hold little ([`crate::cache_rules::faces_thin`]) lit only by parallel lights without mesh
    /// shadows. A dense receiver's layer then still marches a ray a vertex where its light does
    /// not land on vertices (the sweep's interpolation cost the 32³ box in a sphere dropoff 2.6 dB
    /// at 2 cells a voxel), so such a layer is refined only within [`REFINED_RAY_SAMPLES`]. The
    /// refined layers together add at most one layer's vertex budget, and the whole cache (every
    /// layer's slab as wide as the widest, plan.rs `cache_size`) stays within [`CACHE_SIDE`] a
    /// side and [`REFINED_CACHE_BYTES`], so refining adds no size an adapter with WebGPU's default
    /// limits refuses. Blast.ma: 40³ voxels at 4 cells a voxel, 55.0 dB from the reference
    /// against 54.8 with near samples (docs/performance.md).
    fn refine_caches(&mut self, scene: &Scene, step_depths: &[f32]) {
        use crate::cache_rules::vertices;
        let plan = crate::plan::Plan::new(self);
        // the cache texture's extent: the widest layer, every layer's depth stacked
        let mut extent = plan.cache_size(self).as_u64vec3();
        let mut added = 0u64;
        for (i, c) in scene.containers.iter().enumerate() {
            if self.near_steps[i] == 0 {
                continue;
            }
            let p = &self.params[i];
            let lights: Option<Vec<(Vec3, u64)>> = plan
                .bakes
                .iter()
                .filter(|b| b.receiver == i)
                .map(|b| {
                    if b.meshes {
                        return None;
                    }
                    let l = crate::light_cache::parallel_light(self, p, b.light)?;
                    // a ray from a vertex marches each caster's steps across its diagonal
                    let ray = b.casters.iter().fold(0u64, |n, &k| {
                        let caster = &scene.containers[k];
                        let steps =
                            caster.dimensions.as_vec3().length() / self.params[k].shadow_step_local;
                        n.saturating_add(steps.ceil() as u64)
                    });
                    Some((l, ray))
                })
                .collect();
            let Some(lights) = lights.filter(|l| !l.is_empty()) else {
                continue;
            };
            let layers = lights.len() as u64;
            let grown = |cells: UVec3| {
                let v = (cells + 1).as_u64vec3();
                let deeper = layers * (v.z - u64::from(self.cache_cells[i].z) - 1);
                extent.max(v).with_z(extent.z + deeper)
            };
            let fits = |cells: UVec3| {
                let e = grown(cells);
                let v = added + layers * vertices(cells);
                // chains, the sweep (a receiver that is not dense), or rays within the budget
                // (light_cache::layer_record)
                let cheap = lights.iter().all(|&(l, ray)| {
                    crate::light_cache::lattice_step(p, l, cells)
                        .is_some_and(|s| s.aligned || !self.dense[i])
                        || vertices(cells).saturating_mul(ray) <= REFINED_RAY_SAMPLES
                });
                e.max_element() <= CACHE_SIDE
                    && crate::shadow::cache_bytes(e) <= REFINED_CACHE_BYTES
                    && v <= crate::cache_rules::MAX_CACHE_VERTICES
                    && cheap
            };
            let texture = &self.textures[i];
            let finer = crate::cache_rules::finer_cells(c, p, texture, step_depths[i], fits);
            if let Some(cells) = finer {
                extent = grown(cells);
                added += layers * vertices(cells);
                self.cache_cells[i] = cells;
                self.near_steps[i] = 0;
            }
        }
    }
}

/// Lights in the values buffer: at least one entry (WGSL has no empty arrays).
pub(crate) fn light_entries(up: &Layout) -> usize {
    up.lights.len().max(1)
}

/// Every container's record, texture and three ramp forms, then every light, in WGSL's uniform
/// layout.
fn values_unpadded(up: &Layout) -> Vec<u8> {
    let mut out = Vec::new();
    for p in &up.params {
        record::pack(p, &mut out);
    }
    for t in &up.textures {
        record::pack(t, &mut out);
    }
    for forms in &up.analytic_ramps {
        for f in forms {
            record::pack(&RampForm::new(*f), &mut out);
        }
    }
    for l in &up.lights {
        record::pack(l, &mut out);
    }
    if up.lights.is_empty() {
        record::pack(&<LightParams as bytemuck::Zeroable>::zeroed(), &mut out);
    }
    out
}

/// The scene's values buffer (`SceneValues` in WGSL), with room for at least one container
/// (WGSL has no empty arrays; a scene of meshes alone has no container).
pub(crate) fn values(up: &Layout) -> Vec<u8> {
    if !up.params.is_empty() {
        return values_unpadded(up);
    }
    let mut out = Vec::new();
    record::pack(&<ContainerParams as bytemuck::Zeroable>::zeroed(), &mut out);
    record::pack(&TextureParams::default(), &mut out);
    for _ in 0..3 {
        record::pack(&RampForm::default(), &mut out);
    }
    // with no container, the unpadded values are the lights alone
    out.extend(values_unpadded(up));
    out
}

/// Everything the light cache is made from besides the grids and the shaders: the values with
/// the colours zeroed (a shadow is an optical depth; colours, light colours and the ambient
/// light scale it later), the opacity ramps, and where the meshes that cast shadows are. An edit
/// that leaves these as they are keeps the cache.
pub(crate) fn shadow_inputs(up: &Layout, scene: &Scene) -> Vec<u8> {
    let mut out = Vec::new();
    for p in &up.params {
        let mut p = *p;
        p.builtin_light = Vec3::ZERO;
        p.ambient = Vec3::ZERO;
        record::pack(&p, &mut out);
    }
    for t in &up.textures {
        let mut t = *t;
        t.gains.x = 0.0;
        t.gains.y = 0.0;
        record::pack(&t, &mut out);
    }
    for forms in &up.analytic_ramps {
        record::pack(&RampForm::new(forms[2]), &mut out);
    }
    for l in &up.lights {
        let mut l = *l;
        l.color = Vec3::ZERO;
        record::pack(&l, &mut out);
    }
    for c in &scene.containers {
        for v in c.shading.opacity.bake(RAMP_TEXELS as usize) {
            out.extend(v.to_le_bytes());
        }
    }
    // light linking decides which layers the cache has
    for unlit in &up.unlit {
        out.extend((unlit.len() as u32).to_le_bytes());
        for &j in unlit {
            out.extend((j as u32).to_le_bytes());
        }
    }
    // the meshes that cast shadows into the fluids: where their triangles are (a hash)
    if up.mesh_casters {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        for m in scene.meshes.iter().filter(|m| m.casts_shadows) {
            m.triangles.hash(&mut h);
            for p in &m.positions {
                p.to_array().map(f32::to_bits).hash(&mut h);
            }
        }
        out.extend(h.finish().to_le_bytes());
    }
    out
}

/// The ramp atlas's texels: colour, incandescence and opacity rows of [`RAMP_TEXELS`] per
/// container.
pub(crate) fn ramp_texels(scene: &Scene) -> Vec<[f32; 4]> {
    let containers = &scene.containers;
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
    ramp_texels
}

#[cfg(test)]
mod tests {
    use super::*;
    use nimbus_scene::scene::{NoFiles, SceneFile};
    use std::path::Path;

    /// Along S1b's light the cache's rays land on vertices (chains); off it they do not.
    const ALIGNED: &str = "type = \"directional\"\ndirection = [1.0, -1.0, -0.5]";
    const OFF_LATTICE: &str = "type = \"directional\"\ndirection = [-0.7, -1.0, -0.3]";
    const SPHERE: &str = "dropoff_shape = \"sphere\"\nedge_dropoff = 0.3";
    const HARD: &str = "dropoff_shape = \"off\"";

    /// A 32³ container of opacity 1 and transparency `t` (σ = (1 − t) / t a unit; a shadow step
    /// is a voxel, 1/32), `dropoff`, self-shadowed.
    fn container(t: f64, dropoff: &str) -> String {
        format!(
            r#"
[[container]]
generator = {{ kind = "s1_smoke", resolution = 32 }}
[container.shading]
opacity_input = "constant"
opacity = [{{ position = 0.0, value = 1.0 }}]
transparency = [{t}, {t}, {t}]
{dropoff}
self_shadowing = true
shadow_opacity = 0.5
"#
        )
    }

    /// The layout of `containers` (TOML) lit by `lights` (TOML bodies of [[light]] tables).
    fn layout(containers: &str, lights: &[&str]) -> Layout {
        let lights: String = lights.iter().map(|l| format!("[[light]]\n{l}\n")).collect();
        let path = Path::new("boxes.toml");
        let file = SceneFile::parse(&format!("{containers}{lights}"), path).unwrap();
        Layout::new(&file.resolve(path, &NoFiles).unwrap())
    }

    /// The cache cells and near samples of one [`container`] under `lights`.
    fn cache(t: f64, dropoff: &str, lights: &[&str]) -> (UVec3, u32) {
        let up = layout(&container(t, dropoff), lights);
        (up.cache_cells[0], up.near_steps[0])
    }

    #[test]
    fn a_finer_cache_replaces_near_samples_where_it_holds_the_shadow() {
        let (one, four) = (UVec3::splat(32), UVec3::splat(128));
        // thin (0.03 a step): neither
        assert_eq!(cache(0.5, SPHERE, &[ALIGNED]), (one, 0));
        // σ = 30: 0.94 a step, 0.31 a cell at 3 cells a voxel, 0.23 at 4
        assert_eq!(cache(1.0 / 31.0, SPHERE, &[ALIGNED]), (four, 0));
        // the same medium at full strength at its faces: near samples
        assert_eq!(cache(1.0 / 31.0, HARD, &[ALIGNED]), (one, 4));
        // σ = 99 (3.1 a step) would need 13 cells a voxel: past MAX_REFINE, and the vertex
        // budget stops a 32³ receiver at 5
        assert_eq!(cache(0.01, SPHERE, &[ALIGNED]), (one, 4));
        // a point light's cache marches a ray a vertex wherever it is
        let point = "type = \"point\"\nposition = [2.0, 3.0, 1.0]";
        assert_eq!(cache(1.0 / 31.0, SPHERE, &[point]), (one, 4));
        // off the lattice a dense receiver's cache marches a ray a vertex too: 129³ vertices of
        // 56 steps each are past REFINED_RAY_SAMPLES
        assert_eq!(cache(1.0 / 31.0, SPHERE, &[OFF_LATTICE]), (one, 4));
    }

    /// The layout of the refinable box (σ = 30, sphere dropoff) beside `others` hard-faced ones
    /// (not refinable, a 33-deep layer each), all under S1b's light.
    fn beside(others: usize) -> Layout {
        let hard = container(1.0 / 31.0, HARD).repeat(others);
        layout(&(container(1.0 / 31.0, SPHERE) + &hard), &[ALIGNED])
    }

    #[test]
    fn a_refined_cache_keeps_the_whole_cache_within_its_byte_budget() {
        // the cache is as wide as its widest layer: 129³ (rows of 1280 bytes) over a stack of
        // 129 + 33 · others; 64 MiB allow a stack of 406, so 8 others (393) but not 9 (426)
        let up = beside(8);
        assert_eq!(up.cache_cells[0], UVec3::splat(128));
        assert!(up.cache_cells[1..].iter().all(|&c| c == UVec3::splat(32)));
        let up = beside(9);
        assert_eq!((up.cache_cells[0], up.near_steps[0]), (UVec3::splat(32), 4));
    }

    #[test]
    fn refined_caches_stay_within_one_layers_vertex_budget() {
        // two layers of 129³ vertices are 4.29 M, past 4.19 M; 3 cells a voxel fit (2 × 97³)
        // but leave 0.31 a cell
        assert_eq!(
            cache(1.0 / 31.0, SPHERE, &[ALIGNED, ALIGNED]),
            (UVec3::splat(32), 4)
        );
    }
}
