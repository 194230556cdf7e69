//! The splat preview's host half (the paper's quick look at huge grids; issue 13's viewer mode,
//! `nimbus render --splat`): each voxel that holds something becomes one billboard, shaded from
//! the ramps at its centre by the reference's own sample (nimbus_reference::Volume::sample, the
//! shading model defined once) and lit by every light it is linked to, unshadowed; sorted back
//! to front and drawn by nimbus_gpu::splat.

use glam::{Vec3, Vec4};
use nimbus_gpu::splat::Splat;
use nimbus_scene::image::Image;
use nimbus_scene::scene::Scene;

/// A billboard's half side, in voxels (Gaussian footprints that overlap their neighbours).
const RADIUS: f32 = 1.5;
/// 1 / how many footprints overlap a point: a footprint exp(−4r²) over its square (r = 1 at
/// the edge) covers π/4 of it, so R = 1.5 voxels covers (π/4)·R² voxel areas.
const OVERLAP: f32 = 1.0 / (std::f32::consts::FRAC_PI_4 * RADIUS * RADIUS);

/// The most billboards a preview draws: larger grids are strided.
pub const MAX_SPLATS: usize = 2_000_000;

/// The billboards of `scene`'s containers, back to front from its camera.
pub fn splats(scene: &Scene) -> Vec<Splat> {
    let voxels: usize = scene
        .containers
        .iter()
        .map(|c| c.resolution.element_product() as usize)
        .sum();
    // every stride-th voxel along each axis
    let stride = ((voxels as f64 / MAX_SPLATS as f64).cbrt().ceil() as u32).max(1);
    let eye = scene.camera.position().as_vec3();
    let forward = scene.camera.forward().as_vec3();
    let mut out: Vec<(f32, Splat)> = Vec::new();
    for c in &scene.containers {
        let v = nimbus_reference::Volume::new(c);
        let world = c.world_from_texture().as_mat4();
        let n = c.resolution;
        let edge = (world
            .transform_vector3(Vec3::new(1.0 / n.x as f32, 0.0, 0.0))
            .length())
        .max(
            world
                .transform_vector3(Vec3::new(0.0, 1.0 / n.y as f32, 0.0))
                .length(),
        )
        .max(
            world
                .transform_vector3(Vec3::new(0.0, 0.0, 1.0 / n.z as f32))
                .length(),
        );
        let depth = v.params.step_local * stride as f32;
        for k in (0..n.z).step_by(stride as usize) {
            for j in (0..n.y).step_by(stride as usize) {
                for i in (0..n.x).step_by(stride as usize) {
                    let u = (Vec3::new(i as f32, j as f32, k as f32) + 0.5) / n.as_vec3();
                    if !v.may_hold(u) {
                        continue;
                    }
                    let s = v.sample(u);
                    let sigma = (s.sigma.x + s.sigma.y + s.sigma.z) / 3.0;
                    if sigma <= 0.0 && s.emission == Vec3::ZERO {
                        continue;
                    }
                    let alpha = 1.0 - (-sigma * depth).exp();
                    if alpha <= 1e-4 {
                        continue;
                    }
                    let p = world.transform_point3(u);
                    // the lights it is linked to (or its built-in light), and its ambient
                    let sh = &c.shading;
                    let mut light = Vec3::from(sh.ambient_color) * sh.ambient_brightness;
                    if sh.real_lights {
                        for (index, l) in scene.lights.iter().enumerate() {
                            if !c.unlit_by.contains(&index) {
                                light += l.incident(p).radiance;
                            }
                        }
                    } else {
                        light += Vec3::from(sh.light_color) * sh.light_brightness;
                    }
                    let radiance = s.emission + s.color * light;
                    // footprints 1.5 voxels wide overlap into a smooth field; each carries the share
                    // of the voxel's opacity that keeps the overlapped sum at the voxel's
                    let a = alpha * OVERLAP;
                    out.push((
                        (p - eye).dot(forward),
                        Splat {
                            centre: p,
                            radius: RADIUS * edge * stride as f32,
                            color: Vec4::from((radiance * a, a)),
                        },
                    ));
                }
            }
        }
    }
    // far first
    out.sort_by(|a, b| b.0.total_cmp(&a.0));
    out.into_iter().map(|(_, s)| s).collect()
}

/// The splat preview of `scene` at its own size, on `gpu`.
pub fn preview(gpu: &nimbus_gpu::Gpu, scene: &Scene) -> Result<Image, nimbus_gpu::Error> {
    let r = &scene.render;
    nimbus_gpu::splat::draw(
        gpu,
        &splats(scene),
        &scene.camera,
        (r.width, r.height),
        Vec3::from(r.background),
    )
}
