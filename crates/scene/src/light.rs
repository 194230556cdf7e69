//! Lights: Maya's directional, point, spot and ambient lights (docs/shading.md §lights).

use crate::shading::{Decay, decay_factor, spot_factor};
use glam::Vec3;

/// What kind of light.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u32)]
pub enum LightKind {
    /// Parallel light travelling along `direction`, no decay.
    Directional = 0,
    /// Light from `position` in every direction.
    Point = 1,
    /// Light from `position` in a cone around `direction`.
    Spot = 2,
    /// Light from everywhere, unshadowed.
    Ambient = 3,
}

/// A light, resolved to world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// The kind.
    pub kind: LightKind,
    /// Maya `color` (white).
    pub color: Vec3,
    /// Maya `intensity` (1).
    pub intensity: f32,
    /// World position (point, spot).
    pub position: Vec3,
    /// Unit direction the light travels (directional, spot): the light's local −Z.
    pub direction: Vec3,
    /// Maya `decayRate` (point, spot).
    pub decay: Decay,
    /// Maya `coneAngle`, radians, full angle (40°).
    pub cone_angle: f32,
    /// Maya `penumbraAngle`, radians (0).
    pub penumbra_angle: f32,
    /// Maya `dropoff` (0).
    pub dropoff: f32,
    /// Whether fluids block this light (their self_shadowing and casts_shadows still decide).
    pub shadows: bool,
    /// Maya `shadowColor` (black): what a shadow lets through, [`Light::shadowed`].
    pub shadow_color: Vec3,
    /// Maya `useDepthMapShadows`: the GPU finds the meshes' shadows from this light in depth
    /// maps, filtered as this says; None: by shadow rays (`useRayTraceShadows`, the default).
    pub depth_map: Option<DepthMap>,
    /// The source's size, which softens the meshes' shadows: Maya `lightRadius` (point, spot;
    /// world units) or `lightAngle` (directional; radians, the full angle). 0: a point.
    pub size: f32,
    /// Maya `shadowRays` (1): the shadow rays toward a light with a size, spread over it.
    pub shadow_rays: u32,
}

/// The largest `dmapResolution` (texels along a side).
pub const MAX_DEPTH_MAP: u32 = 16384;
/// The largest `dmapFilterSize` (texels).
pub const MAX_FILTER: u32 = 32;
/// The most `shadowRays`.
pub const MAX_SHADOW_RAYS: u32 = 256;

/// A light's depth maps (Maya's depth-map shadows; docs/shading.md §shadows): one perspective
/// map for a spot light, a cube of six for a point light, cascades fitted to the view for a
/// directional light.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthMap {
    /// Maya `dmapResolution` (512): texels along each side of each map.
    pub resolution: u32,
    /// Maya `dmapFilterSize` (1): the filter's radius in texels.
    pub filter_size: u32,
    /// Maya `dmapBias` (0.001): how far a receiver moves toward the light before it is compared,
    /// as a fraction of its distance to the light (of the map's depth range for a directional
    /// light).
    pub bias: f32,
    /// How the map is filtered.
    pub filter: ShadowFilter,
    /// Where the filter's taps fall.
    pub sampling: ShadowSampling,
}

impl Default for DepthMap {
    fn default() -> Self {
        Self {
            resolution: 512,
            filter_size: 1,
            bias: 0.001,
            filter: ShadowFilter::Pcf,
            sampling: ShadowSampling::Regular,
        }
    }
}

/// How a depth map is filtered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadowFilter {
    /// One comparison: hard edges, stepped at the texels.
    Hard,
    /// Percentage-closer filtering over `filter_size` texels.
    #[default]
    Pcf,
    /// Percentage-closer soft shadows: a penumbra as wide as the light's size makes it from the
    /// blockers' distance (the reference's area light is the truth it approximates).
    Pcss,
}

/// Where a depth-map filter's taps fall.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShadowSampling {
    /// A square grid.
    #[default]
    Regular,
    /// A fixed Poisson disk.
    Poisson,
    /// The Poisson disk turned by a random angle per pixel and sample: noise instead of
    /// banding, averaged away by the samples.
    Rotated,
}

impl Default for Light {
    fn default() -> Self {
        Self {
            kind: LightKind::Directional,
            color: Vec3::ONE,
            intensity: 1.0,
            position: Vec3::ZERO,
            direction: Vec3::NEG_Z,
            decay: Decay::None,
            cone_angle: 40f32.to_radians(),
            penumbra_angle: 0.0,
            dropoff: 0.0,
            shadows: true,
            shadow_color: Vec3::ZERO,
            depth_map: None,
            size: 0.0,
            shadow_rays: 1,
        }
    }
}

/// Two unit vectors that make an orthonormal basis with unit `w` (Duff et al. 2017; WGSL
/// `source_basis` mirrors it).
pub fn basis(w: Vec3) -> (Vec3, Vec3) {
    let sign = if w.z < 0.0 { -1.0 } else { 1.0 };
    let a = -1.0 / (sign + w.z);
    let b = w.x * w.y * a;
    (
        Vec3::new(1.0 + sign * w.x * w.x * a, sign * b, -sign * w.x),
        Vec3::new(b, sign + w.y * w.y * a, -w.y),
    )
}

/// Point `i` of `n` spread over the unit disk (a Vogel spiral, stratified in radius), moved
/// within its stratum by `u` where the samples are jittered; without jitter a single point is
/// the centre. The reference's shadow rays toward a light with a size and the GPU's
/// (surface_shading.wgsl `source_point`) take their points from here.
pub fn source_point(i: u32, n: u32, u: Option<[f32; 2]>) -> glam::Vec2 {
    let n = n.max(1);
    let (radial, turn) = match u {
        Some([a, b]) => (a, b),
        None if n == 1 => return glam::Vec2::ZERO,
        None => (0.5, 0.0),
    };
    let r = ((i as f32 + radial) / n as f32).sqrt();
    let angle = i as f32 * 2.399_963 + turn * std::f32::consts::TAU;
    glam::Vec2::new(angle.cos(), angle.sin()) * r
}

/// How a light reaches one point, before shadows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incident {
    /// Radiance-like colour · intensity · decay · cone.
    pub radiance: Vec3,
    /// Unit vector from the point towards the light (zero for ambient).
    pub to_light: Vec3,
    /// Distance to the light (∞ for directional and ambient).
    pub distance: f32,
}

impl Light {
    /// Light that passes a shadow of transmittance `t` (1: unshadowed, 0: fully shadowed), as
    /// Maya's shadowColor tints it: t + (1 − t) ⊙ shadowColor (docs/shading.md §lights).
    pub fn shadowed(&self, t: Vec3) -> Vec3 {
        t + (Vec3::ONE - t) * self.shadow_color
    }

    /// Whether the light has a size that softens its shadows (not ambient).
    pub fn is_area(&self) -> bool {
        self.size > 0.0 && self.kind != LightKind::Ambient
    }

    /// The shadow ray from `p` toward point `disk` (in the unit disk, [`source_point`]) of the
    /// light's source: a disk of radius `size` facing `p` around a point or spot light's
    /// position, or the cone of full angle `size` around a directional light's direction.
    /// Unit direction and distance; the centre's for a light without a size.
    pub fn toward_source(&self, p: Vec3, disk: glam::Vec2) -> (Vec3, f32) {
        let centre = self.incident(p);
        if !self.is_area() || centre.to_light == Vec3::ZERO {
            return (centre.to_light, centre.distance);
        }
        let w = centre.to_light;
        let (t, b) = basis(w);
        if self.kind == LightKind::Directional {
            let o = disk * (0.5 * self.size).tan();
            return ((w + t * o.x + b * o.y).normalize(), f32::INFINITY);
        }
        let target = self.position + (t * disk.x + b * disk.y) * self.size;
        let offset = target - p;
        let distance = offset.length();
        (offset / distance.max(f32::MIN_POSITIVE), distance)
    }

    /// The light arriving at world point `p`, unshadowed (docs/shading.md §lights).
    pub fn incident(&self, p: Vec3) -> Incident {
        let emitted = self.color * self.intensity;
        match self.kind {
            LightKind::Ambient => Incident {
                radiance: emitted,
                to_light: Vec3::ZERO,
                distance: f32::INFINITY,
            },
            LightKind::Directional => Incident {
                radiance: emitted,
                to_light: -self.direction,
                distance: f32::INFINITY,
            },
            LightKind::Point | LightKind::Spot => {
                let offset = self.position - p;
                let distance = offset.length();
                let to_light = if distance > 0.0 {
                    offset / distance
                } else {
                    -self.direction
                };
                let mut radiance = emitted * decay_factor(distance, self.decay as u32);
                if self.kind == LightKind::Spot {
                    let cos_theta = (-to_light).dot(self.direction);
                    radiance *= spot_factor(
                        cos_theta,
                        self.cone_angle,
                        self.penumbra_angle,
                        self.dropoff,
                    );
                }
                Incident {
                    radiance,
                    to_light,
                    distance,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_light_with_quadratic_decay() {
        let l = Light {
            kind: LightKind::Point,
            position: Vec3::new(0.0, 2.0, 0.0),
            intensity: 8.0,
            decay: Decay::Quadratic,
            ..Light::default()
        };
        let i = l.incident(Vec3::ZERO);
        // 8 / 2² = 2, pointing up
        assert_eq!(i.radiance, Vec3::splat(2.0));
        assert_eq!(i.to_light, Vec3::Y);
        assert_eq!(i.distance, 2.0);
    }

    #[test]
    fn spot_light_is_dark_outside_its_cone() {
        let l = Light {
            kind: LightKind::Spot,
            position: Vec3::new(0.0, 0.0, 5.0),
            direction: Vec3::NEG_Z,
            ..Light::default()
        };
        assert_eq!(l.incident(Vec3::ZERO).radiance, Vec3::ONE);
        // 45° off axis, outside the 20° half angle
        assert_eq!(l.incident(Vec3::new(5.0, 0.0, 0.0)).radiance, Vec3::ZERO);
    }

    #[test]
    fn directional_light_points_back_along_its_travel() {
        let l = Light {
            direction: Vec3::new(0.0, -1.0, 0.0),
            color: Vec3::new(1.0, 0.5, 0.25),
            intensity: 2.0,
            ..Light::default()
        };
        let i = l.incident(Vec3::new(3.0, 4.0, 5.0));
        assert_eq!(i.to_light, Vec3::Y);
        assert_eq!(i.radiance, Vec3::new(2.0, 1.0, 0.5));
    }

    #[test]
    fn a_shadow_lets_its_colour_through() {
        let l = Light {
            shadow_color: Vec3::new(0.5, 0.25, 0.0),
            ..Light::default()
        };
        assert_eq!(l.shadowed(Vec3::ONE), Vec3::ONE);
        assert_eq!(l.shadowed(Vec3::ZERO), Vec3::new(0.5, 0.25, 0.0));
        assert_eq!(
            Light::default().shadowed(Vec3::splat(0.3)),
            Vec3::splat(0.3)
        );
    }

    #[test]
    fn source_points_cover_the_disk_and_rays_reach_the_source() {
        // one unjittered point is the centre; many fill the disk with an even spread
        assert_eq!(source_point(0, 1, None), glam::Vec2::ZERO);
        let n = 256;
        let points: Vec<glam::Vec2> = (0..n).map(|i| source_point(i, n, None)).collect();
        assert!(points.iter().all(|p| p.length() <= 1.0));
        let mean = points.iter().sum::<glam::Vec2>() / n as f32;
        assert!(mean.length() < 0.02, "{mean}");
        // half the area inside radius 1/√2
        let inner = points.iter().filter(|p| p.length() < 0.5f32.sqrt()).count();
        assert!((inner as i32 - 128).abs() <= 2, "{inner}");
        let (t, b) = basis(Vec3::new(0.0, 0.6, -0.8));
        assert!(t.dot(b).abs() < 1e-6 && t.dot(Vec3::new(0.0, 0.6, -0.8)).abs() < 1e-6);
        assert!((t.length() - 1.0).abs() < 1e-6 && (b.length() - 1.0).abs() < 1e-6);
        // a sphere light's rays end on its disk, within `size` of its centre
        let l = Light {
            kind: LightKind::Point,
            position: Vec3::new(0.0, 4.0, 0.0),
            size: 0.5,
            ..Light::default()
        };
        let (dir, distance) = l.toward_source(Vec3::ZERO, glam::Vec2::new(1.0, 0.0));
        let end = dir * distance;
        assert!((end - l.position).length() - 0.5 < 1e-5 && (end.y - 4.0).abs() < 1e-5);
        // a sun of angle 2θ tilts its rays by θ at the disk's rim
        let sun = Light {
            size: 10f32.to_radians(),
            ..Light::default()
        };
        let (dir, distance) = sun.toward_source(Vec3::ZERO, glam::Vec2::new(0.0, 1.0));
        assert!(distance.is_infinite());
        assert!((dir.dot(Vec3::Z).acos().to_degrees() - 5.0).abs() < 1e-3);
        // no size: the centre
        assert_eq!(
            Light::default().toward_source(Vec3::ZERO, glam::Vec2::ONE),
            (Vec3::Z, f32::INFINITY)
        );
    }
}
