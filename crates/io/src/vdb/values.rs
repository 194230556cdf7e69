//! Voxel value types and how they are stored.
//!
//! A grid's values are `float`, `double`, `vec3s` or `vec3d`; nimbus keeps them as `f32` or
//! `[f32; 3]`. Values in node buffers (leaf voxels and internal-node tiles) are stored either at
//! full precision or, for grids saved "as half float", as IEEE binary16 per component. The
//! background, root tiles and the inactive values of the mask-compression scheme are always full
//! precision (`sizeof(ValueType)`), whatever the half flag.

use half::f16;

use super::cursor::Cursor;
use super::error::ErrorKind;

/// A value nimbus keeps per voxel.
pub(crate) trait Value:
    Copy + Default + PartialEq + std::fmt::Debug + Send + Sync + 'static
{
    /// Components per value (1 or 3).
    const COMPONENTS: usize;
    /// The value from its first `COMPONENTS` components.
    fn from_components(c: [f32; 3]) -> Self;
    /// The value negated (the "minus background" of mask compression).
    fn negated(self) -> Self;
    /// The number ranges are taken over: the value itself, or the vector's length.
    fn magnitude(self) -> f32;
}

impl Value for f32 {
    const COMPONENTS: usize = 1;
    fn from_components([x, ..]: [f32; 3]) -> Self {
        x
    }
    fn negated(self) -> Self {
        -self
    }
    fn magnitude(self) -> f32 {
        self
    }
}

impl Value for [f32; 3] {
    const COMPONENTS: usize = 3;
    fn from_components(c: [f32; 3]) -> Self {
        c
    }
    fn negated(self) -> Self {
        self.map(|x| -x)
    }
    fn magnitude(self) -> f32 {
        let [x, y, z] = self;
        (x * x + y * y + z * z).sqrt()
    }
}

/// The precision of a grid's value components in memory (`float` or `double`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Precision {
    /// 32-bit.
    F32,
    /// 64-bit.
    F64,
}

/// How one grid's values are stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Codec {
    /// The component type of the grid's value type.
    pub precision: Precision,
    /// Node buffers hold binary16 components.
    pub half: bool,
}

impl Codec {
    fn full_width(self) -> usize {
        match self.precision {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }

    fn stored_width(self) -> usize {
        if self.half { 2 } else { self.full_width() }
    }

    /// Bytes of one value in a node buffer.
    pub fn stored_size<T: Value>(self) -> usize {
        T::COMPONENTS * self.stored_width()
    }

    /// Bytes of one full-precision value (`sizeof(ValueType)`).
    pub fn full_size<T: Value>(self) -> usize {
        T::COMPONENTS * self.full_width()
    }

    /// Reads one full-precision value.
    pub fn read_full<T: Value>(self, cur: &mut Cursor<'_>, what: &str) -> Result<T, ErrorKind> {
        let bytes = cur.take(self.full_size::<T>(), what)?;
        Ok(decode_one(bytes, self.full_width()))
    }

    /// Decodes node-buffer values; `bytes` holds a whole number of them.
    pub fn decode_stored<T: Value>(self, bytes: &[u8]) -> Vec<T> {
        let width = self.stored_width();
        bytes
            .chunks_exact(T::COMPONENTS * width)
            .map(|v| decode_one(v, width))
            .collect()
    }
}

/// One value from `COMPONENTS` little-endian components of `width` bytes each.
fn decode_one<T: Value>(bytes: &[u8], width: usize) -> T {
    let mut c = [0.0f32; 3];
    for (slot, b) in c.iter_mut().zip(bytes.chunks_exact(width)) {
        *slot = match width {
            2 => b
                .first_chunk()
                .map_or(0.0, |b| f16::from_le_bytes(*b).to_f32()),
            4 => b.first_chunk().map_or(0.0, |b| f32::from_le_bytes(*b)),
            _ => b
                .first_chunk()
                .map_or(0.0, |b| f64::from_le_bytes(*b) as f32),
        };
    }
    T::from_components(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decodes_half_float_and_double() {
        let half = Codec {
            precision: Precision::F32,
            half: true,
        };
        let b = [f16::from_f32(1.5), f16::from_f32(-2.0), f16::from_f32(0.25)]
            .iter()
            .flat_map(|h| h.to_le_bytes())
            .collect::<Vec<_>>();
        assert_eq!(half.decode_stored::<[f32; 3]>(&b), vec![[1.5, -2.0, 0.25]]);
        assert_eq!(half.decode_stored::<f32>(&b), vec![1.5, -2.0, 0.25]);
        let double = Codec {
            precision: Precision::F64,
            half: false,
        };
        assert_eq!(
            double.decode_stored::<f32>(&0.5f64.to_le_bytes()),
            vec![0.5]
        );
        assert_eq!(half.full_size::<f32>(), 4);
        assert_eq!(half.stored_size::<[f32; 3]>(), 6);
    }
}
