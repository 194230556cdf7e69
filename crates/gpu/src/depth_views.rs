//! What each depth map sees (crate::depth_maps): a spot light's perspective view over its cone,
//! a point light's six faces, a directional light's cascades fitted to the camera's view of the
//! scene (bounding spheres, texel-snapped, blend bands) and its scene-wide view; the record the
//! shaders read them by (`DepthView`).

use crate::depth_maps::{CASCADES, DepthLight};
use glam::{DVec3, Mat4, Vec4};
use nimbus_scene::light::LightKind;
use nimbus_scene::scene::Scene;

/// How far a cascade blends into the next, as a fraction of its depth range.
const BLEND: f32 = 0.1;
/// The share of the split distances that is logarithmic (the rest uniform).
const SPLIT_LOG: f64 = 0.75;

/// One view of a depth map (`DepthView` in WGSL).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct DepthView {
    /// Clip from world (depth 0 at the near plane, 1 at the far).
    pub clip_from_world: Mat4,
    /// Point, spot: the position and the source's radius; directional: the direction the light
    /// travels and the source's angle.
    light: Vec4,
    /// A cascade: the camera's position, and the view depth where the cascade ends.
    camera: Vec4,
    /// A cascade: the camera's forward axis, and the view depth where it starts blending into
    /// the next.
    forward: Vec4,
    /// The share of the array's side the view uses, its near and far depths, and a texel's
    /// world size (perspective: at unit depth).
    map: Vec4,
    /// The light's dmapBias, 1 for an orthographic view (0 perspective), unused, unused.
    bias: Vec4,
}
nimbus_scene::record!(DepthView {
    clip_from_world,
    light,
    camera,
    forward,
    map,
    bias
});

/// A light's depth map views for `scene` as its camera sees it, in `lights`' order; `size`:
/// the array's side.
pub(crate) fn views(scene: &Scene, lights: &[DepthLight], size: u32) -> Vec<DepthView> {
    let Some((lo, hi)) = nimbus_scene::scene::world_bounds(&scene.containers, &scene.meshes) else {
        return Vec::new();
    };
    let corners: Vec<DVec3> = (0..8)
        .map(|i| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .collect();
    let mut out = Vec::new();
    for dl in lights {
        let l = &scene.lights[dl.light];
        let bias = Vec4::new(l.depth_map.map_or(0.0, |m| m.bias), 0.0, 0.0, 0.0);
        let share = dl.resolution as f32 / size as f32;
        let res = f64::from(dl.resolution);
        match dl.kind {
            LightKind::Spot | LightKind::Point => {
                let eye = l.position.as_dvec3();
                let far = corners
                    .iter()
                    .map(|c| (*c - eye).length())
                    .fold(0.0, f64::max)
                    .max(1e-6)
                    * 1.01;
                let inside = eye.cmpge(lo).all() && eye.cmple(hi).all();
                let gap = (eye.clamp(lo, hi) - eye).length();
                let near = if inside { 0.0 } else { 0.5 * gap }.max(far * 1e-4);
                // a border of the filter's width past the cone or face, so taps there are real
                let border = 2.0 * f64::from(dl.filter_size + 2) / res;
                let faces: Vec<(DVec3, f64)> = if dl.kind == LightKind::Spot {
                    let cone = f64::from(l.cone_angle + 2.0 * l.penumbra_angle.max(0.0));
                    let half = (0.5 * cone).clamp(1e-3, 87f64.to_radians());
                    vec![(l.direction.as_dvec3(), half.tan() * (1.0 + border))]
                } else {
                    [
                        DVec3::X,
                        DVec3::NEG_X,
                        DVec3::Y,
                        DVec3::NEG_Y,
                        DVec3::Z,
                        DVec3::NEG_Z,
                    ]
                    .into_iter()
                    .map(|d| (d, 1.0 + border))
                    .collect()
                };
                for (dir, tan_half) in faces {
                    let (_, up) = nimbus_scene::light::basis(dir.as_vec3());
                    let view = glam::DMat4::look_to_rh(eye, dir, up.as_dvec3());
                    let fov = 2.0 * tan_half.atan();
                    let proj = glam::DMat4::perspective_rh(fov, 1.0, near, far);
                    out.push(DepthView {
                        clip_from_world: (proj * view).as_mat4(),
                        light: l.position.extend(l.size),
                        map: Vec4::new(
                            share,
                            near as f32,
                            far as f32,
                            (2.0 * tan_half / res) as f32,
                        ),
                        bias,
                        ..DepthView::default()
                    });
                }
            }
            _ => {
                let dir = l.direction.as_dvec3().normalize();
                let (t, b) = nimbus_scene::light::basis(dir.as_vec3());
                let (t, b) = (t.as_dvec3(), b.as_dvec3());
                // the depth range: the whole scene along the light
                let along: Vec<f64> = corners.iter().map(|c| c.dot(dir)).collect();
                let pad = 0.01 * (hi - lo).length().max(1e-6);
                let z0 = along.iter().copied().fold(f64::MAX, f64::min) - pad;
                let z1 = along.iter().copied().fold(f64::MIN, f64::max) + pad;
                let camera = &scene.camera;
                let eye = camera.position();
                let forward = camera.forward();
                let rays = nimbus_scene::camera::RayGenerator::new(
                    camera,
                    scene.render.width,
                    scene.render.height,
                );
                let (w, h) = (
                    f64::from(scene.render.width),
                    f64::from(scene.render.height),
                );
                let image_corners =
                    [(0.0, 0.0), (w, 0.0), (0.0, h), (w, h)].map(|(x, y)| rays.ray(x, y));
                // the view depths the camera sees the scene over
                let near = camera.near_clip.max(1e-6);
                let deepest = corners
                    .iter()
                    .map(|c| (*c - eye).dot(forward))
                    .fold(near, f64::max);
                let far = deepest.min(camera.far_clip).max(near * 1.0001);
                let split = |i: u32| {
                    let f = f64::from(i) / f64::from(CASCADES);
                    SPLIT_LOG * near * (far / near).powf(f)
                        + (1.0 - SPLIT_LOG) * (near + (far - near) * f)
                };
                let at_depth = |d: f64| {
                    image_corners.map(|r| {
                        let o = r.origin.as_dvec3();
                        let dir = r.direction.as_dvec3();
                        let t = (d - (o - eye).dot(forward)) / dir.dot(forward).max(1e-12);
                        o + dir * t
                    })
                };
                let light = l.direction.extend(l.size);
                for i in 0..=CASCADES {
                    // a cascade's bounding sphere (its size does not turn with the camera),
                    // its centre snapped to whole texels (it does not crawl as the camera moves);
                    // the last view holds the whole scene
                    let (centre, radius, ends, blends) = if i < CASCADES {
                        let (d0, d1) = (split(i), split(i + 1));
                        let ps: Vec<DVec3> = at_depth(d0).into_iter().chain(at_depth(d1)).collect();
                        let centre = ps.iter().sum::<DVec3>() / ps.len() as f64;
                        let radius = ps
                            .iter()
                            .map(|p| (*p - centre).length())
                            .fold(0.0, f64::max);
                        let ends = if i + 1 == CASCADES { far } else { d1 };
                        (centre, radius, ends, ends - f64::from(BLEND) * (d1 - d0))
                    } else {
                        let centre = 0.5 * (lo + hi);
                        (centre, 0.5 * (hi - lo).length(), f64::MAX, f64::MAX)
                    };
                    let radius =
                        radius.max(1e-6) * (1.0 + 2.0 * f64::from(dl.filter_size + 2) / res);
                    let texel = 2.0 * radius / res;
                    let snap = |x: f64| (x / texel).round() * texel;
                    let (ct, cb) = (snap(centre.dot(t)), snap(centre.dot(b)));
                    let view = glam::DMat4::from_cols(
                        t.extend(0.0),
                        b.extend(0.0),
                        (-dir).extend(0.0),
                        glam::DVec4::W,
                    )
                    .transpose();
                    let proj = glam::DMat4::orthographic_rh(
                        ct - radius,
                        ct + radius,
                        cb - radius,
                        cb + radius,
                        z0,
                        z1,
                    );
                    out.push(DepthView {
                        clip_from_world: (proj * view).as_mat4(),
                        light,
                        camera: eye.as_vec3().extend(ends.min(f64::from(f32::MAX)) as f32),
                        forward: forward
                            .as_vec3()
                            .extend(blends.min(f64::from(f32::MAX)) as f32),
                        map: Vec4::new(share, z0 as f32, z1 as f32, texel as f32),
                        bias: Vec4::new(bias.x, 1.0, 0.0, 0.0),
                    });
                }
            }
        }
    }
    out
}
