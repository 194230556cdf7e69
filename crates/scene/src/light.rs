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
        }
    }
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
}
