//! Maya-style transforms: translate, rotate (degrees, with a rotate order) and scale.

use glam::{DMat4, DQuat, DVec3};

/// Maya `rotateOrder`: the order in which the three axis rotations apply (xyz: X first).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotateOrder {
    /// X, then Y, then Z (Maya's default).
    #[default]
    Xyz,
    /// Y, Z, X.
    Yzx,
    /// Z, X, Y.
    Zxy,
    /// X, Z, Y.
    Xzy,
    /// Y, X, Z.
    Yxz,
    /// Z, Y, X.
    Zyx,
}

impl RotateOrder {
    /// Maya's enum index (0 xyz, 1 yzx, 2 zxy, 3 xzy, 4 yxz, 5 zyx).
    pub fn from_maya(index: i64) -> Option<Self> {
        use RotateOrder::*;
        [Xyz, Yzx, Zxy, Xzy, Yxz, Zyx]
            .get(usize::try_from(index).ok()?)
            .copied()
    }

    /// The rotation of Euler angles `radians` (about X, Y, Z) applied in this order.
    pub fn quat(self, radians: DVec3) -> DQuat {
        let (qx, qy, qz) = (
            DQuat::from_rotation_x(radians.x),
            DQuat::from_rotation_y(radians.y),
            DQuat::from_rotation_z(radians.z),
        );
        // the first rotation applied stands rightmost
        match self {
            Self::Xyz => qz * qy * qx,
            Self::Yzx => qx * qz * qy,
            Self::Zxy => qy * qx * qz,
            Self::Xzy => qy * qz * qx,
            Self::Yxz => qz * qx * qy,
            Self::Zyx => qx * qy * qz,
        }
    }
}

/// Translate · rotate · scale, with rotation in degrees.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Transform {
    /// Maya `translate`.
    pub translate: [f64; 3],
    /// Maya `rotate`, degrees.
    pub rotate: [f64; 3],
    /// Maya `rotateOrder`.
    pub rotate_order: RotateOrder,
    /// Maya `scale`.
    pub scale: [f64; 3],
}

impl Default for Transform {
    fn default() -> Self {
        Self {
            translate: [0.0; 3],
            rotate: [0.0; 3],
            rotate_order: RotateOrder::Xyz,
            scale: [1.0; 3],
        }
    }
}

impl Transform {
    /// The matrix `parent_from_local` = T · R · S.
    pub fn matrix(&self) -> DMat4 {
        let r = self
            .rotate_order
            .quat(DVec3::from(self.rotate).map(f64::to_radians));
        DMat4::from_scale_rotation_translation(self.scale.into(), r, self.translate.into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn xyz_applies_x_first() {
        // rotate x 90° then z 90°: +Y → +Z (about X) → stays +Z (about Z)
        let t = Transform {
            rotate: [90.0, 0.0, 90.0],
            ..Transform::default()
        };
        let v = t.matrix().transform_vector3(DVec3::Y);
        assert!((v - DVec3::Z).length() < 1e-12, "{v}");
        // zyx applies z first: +Y → −X (about Z) → −X (about X)
        let t = Transform {
            rotate_order: RotateOrder::Zyx,
            ..t
        };
        let v = t.matrix().transform_vector3(DVec3::Y);
        assert!((v - DVec3::NEG_X).length() < 1e-12, "{v}");
    }

    #[test]
    fn scale_then_rotate_then_translate() {
        let t = Transform {
            translate: [1.0, 2.0, 3.0],
            rotate: [0.0, 0.0, 90.0],
            scale: [2.0, 1.0, 1.0],
            ..Transform::default()
        };
        // +X scaled to 2, rotated to +2Y, moved by (1, 2, 3)
        let p = t.matrix().transform_point3(DVec3::X);
        assert!((p - DVec3::new(1.0, 4.0, 3.0)).length() < 1e-12, "{p}");
    }
}
