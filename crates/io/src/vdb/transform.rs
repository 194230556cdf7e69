//! Grid transforms (`math::Transform`): the map from index space to world space.
//!
//! Layout: the map type name (string), then the map's own fields, all `f64`:
//! - `UniformScaleMap`, `ScaleMap`: scale, voxel size, inverse scale, inverse scale², inverse
//!   twice scale (five `Vec3d`; only the scale is used, the rest are cached derivatives);
//! - `UniformScaleTranslateMap`, `ScaleTranslateMap`: translation, then the five `Vec3d` above;
//! - `TranslationMap`: translation;
//! - `AffineMap`, `UnitaryMap`: a 4×4 matrix, row-major, acting on row vectors (translation in
//!   the last row), which is exactly glam's column-major layout for column vectors.
//!
//! `NonlinearFrustumMap` is not linear; it is reported as such and its grids are refused.
//!
//! Index space has voxel centres at integer coordinates.

use glam::{DMat4, DVec3};

use super::cursor::Cursor;
use super::error::ErrorKind;

/// The map type name of frustum transforms.
pub(crate) const FRUSTUM_MAP: &str = "NonlinearFrustumMap";

/// A transform as read: the map type, and the index-to-world matrix when the map is linear.
pub(crate) struct Transform {
    pub map_type: String,
    pub index_to_world: Option<DMat4>,
}

/// Reads a transform. A frustum map is returned without a matrix and with its fields unread,
/// so the cursor is left inside it.
pub(crate) fn read_transform(cur: &mut Cursor<'_>) -> Result<Transform, ErrorKind> {
    let map_type = cur.string("transform map type")?;
    let v = |cur: &mut Cursor<'_>| cur.dvec3("transform").map(DVec3::from_array);
    let matrix = match map_type.as_str() {
        "UniformScaleMap" | "ScaleMap" => {
            let scale = v(cur)?;
            skip_scale_derivatives(cur)?;
            DMat4::from_scale(scale)
        }
        "UniformScaleTranslateMap" | "ScaleTranslateMap" => {
            let translation = v(cur)?;
            let scale = v(cur)?;
            skip_scale_derivatives(cur)?;
            DMat4::from_translation(translation) * DMat4::from_scale(scale)
        }
        "TranslationMap" => DMat4::from_translation(v(cur)?),
        "AffineMap" | "UnitaryMap" => {
            let mut m = [0.0; 16];
            for x in &mut m {
                *x = cur.f64("transform matrix")?;
            }
            DMat4::from_cols_array(&m)
        }
        FRUSTUM_MAP => {
            return Ok(Transform {
                map_type,
                index_to_world: None,
            });
        }
        other => {
            return Err(ErrorKind::Unsupported(format!(
                "{} has the transform map type `{other}`, which this reader does not know",
                cur.context()
            )));
        }
    };
    if !matrix.is_finite() || matrix.determinant() == 0.0 {
        return Err(cur.corrupt(format!(
            "transform ({map_type}) is not finite and invertible"
        )));
    }
    Ok(Transform {
        map_type,
        index_to_world: Some(matrix),
    })
}

/// Skips the voxel size, inverse scale, inverse scale squared and inverse twice scale.
fn skip_scale_derivatives(cur: &mut Cursor<'_>) -> Result<(), ErrorKind> {
    cur.take(4 * 24, "transform").map(|_| ())
}

/// The world-space length of one index step along each axis.
pub(crate) fn voxel_size(m: &DMat4) -> DVec3 {
    DVec3::new(
        m.x_axis.truncate().length(),
        m.y_axis.truncate().length(),
        m.z_axis.truncate().length(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bytes(map: &str, values: &[f64]) -> Vec<u8> {
        let mut b = (map.len() as u32).to_le_bytes().to_vec();
        b.extend_from_slice(map.as_bytes());
        values
            .iter()
            .for_each(|v| b.extend_from_slice(&v.to_le_bytes()));
        b
    }

    #[test]
    fn scale_translate_maps_index_to_world() {
        let mut values = vec![1.0, 2.0, 3.0, 0.5, 0.5, 0.5];
        values.extend([0.0; 12]);
        let b = bytes("ScaleTranslateMap", &values);
        let t = read_transform(&mut Cursor::at(&b, 0, "t").unwrap()).unwrap();
        let m = t.index_to_world.unwrap();
        assert_eq!(
            m.transform_point3(DVec3::new(2.0, 0.0, 0.0)),
            DVec3::new(2.0, 2.0, 3.0)
        );
        assert_eq!(voxel_size(&m), DVec3::splat(0.5));
    }

    #[test]
    fn affine_rows_are_glam_columns() {
        let mut values = vec![0.0; 16];
        for (i, v) in [
            2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 7.0, 8.0, 9.0, 1.0,
        ]
        .into_iter()
        .enumerate()
        {
            values[i] = v;
        }
        let b = bytes("AffineMap", &values);
        let m = read_transform(&mut Cursor::at(&b, 0, "t").unwrap())
            .unwrap()
            .index_to_world
            .unwrap();
        assert_eq!(m.transform_point3(DVec3::ONE), DVec3::new(9.0, 10.0, 11.0));
    }

    #[test]
    fn frustum_is_reported_and_unknown_maps_are_errors() {
        let b = bytes(FRUSTUM_MAP, &[]);
        assert!(
            read_transform(&mut Cursor::at(&b, 0, "t").unwrap())
                .unwrap()
                .index_to_world
                .is_none()
        );
        let b = bytes("PolarMap", &[]);
        assert!(read_transform(&mut Cursor::at(&b, 0, "t").unwrap()).is_err());
    }
}
