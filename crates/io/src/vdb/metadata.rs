//! Metadata maps (`MetaMap`), as stored for the file and for each grid.
//!
//! Layout: `u32` entry count, then per entry: name (string), type name (string), `u32` value size,
//! then that many value bytes. Strings are a `u32` length and the bytes. Known types are
//! `string` (the bytes), `bool` (1 byte), `int32`, `int64`, `float`, `double`, `vec3i`, `vec3s`,
//! `vec3d`; any other type is skipped by its size.

use std::fmt;

use super::cursor::Cursor;
use super::error::ErrorKind;

/// One metadata value.
#[derive(Clone, Debug, PartialEq)]
pub enum MetaValue {
    /// `string`.
    String(String),
    /// `bool`.
    Bool(bool),
    /// `int32`.
    Int32(i32),
    /// `int64`.
    Int64(i64),
    /// `float`.
    Float(f32),
    /// `double`.
    Double(f64),
    /// `vec3i`.
    Vec3i([i32; 3]),
    /// `vec3s`.
    Vec3s([f32; 3]),
    /// `vec3d`.
    Vec3d([f64; 3]),
    /// A type this reader does not decode (its value was skipped).
    Other {
        /// The type name in the file, e.g. `mat4d`.
        type_name: String,
        /// The value's size in bytes.
        size: u32,
    },
}

impl fmt::Display for MetaValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::String(s) => write!(f, "{s}"),
            Self::Bool(b) => write!(f, "{b}"),
            Self::Int32(v) => write!(f, "{v}"),
            Self::Int64(v) => write!(f, "{v}"),
            Self::Float(v) => write!(f, "{v}"),
            Self::Double(v) => write!(f, "{v}"),
            Self::Vec3i([x, y, z]) => write!(f, "[{x}, {y}, {z}]"),
            Self::Vec3s([x, y, z]) => write!(f, "[{x}, {y}, {z}]"),
            Self::Vec3d([x, y, z]) => write!(f, "[{x}, {y}, {z}]"),
            Self::Other { type_name, size } => write!(f, "<{type_name}, {size} bytes>"),
        }
    }
}

/// The smallest entry: empty name, empty type name, zero-size value (three `u32`s).
const MIN_ENTRY_BYTES: u64 = 12;

/// Reads a metadata map.
pub(crate) fn read_meta_map(cur: &mut Cursor<'_>) -> Result<Vec<(String, MetaValue)>, ErrorKind> {
    let count = cur.u32("metadata count")?;
    cur.ensure(
        u64::from(count) * MIN_ENTRY_BYTES,
        &format!("{count} metadata entries"),
    )?;
    let mut entries = Vec::new();
    for _ in 0..count {
        let name = cur.string("metadata name")?;
        let type_name = cur.string("metadata type name")?;
        let size = cur.u32("metadata value size")?;
        let bytes = cur.take_u64(u64::from(size), &format!("metadata `{name}` value"))?;
        let value = decode(&type_name, bytes).ok_or_else(|| {
            cur.corrupt(format!(
                "metadata `{name}` of type `{type_name}` has {size} bytes"
            ))
        })?;
        entries.push((name, value));
    }
    Ok(entries)
}

/// Decodes a value of a known type, or `None` where its size does not fit the type.
fn decode(type_name: &str, b: &[u8]) -> Option<MetaValue> {
    fn words<const N: usize, const W: usize>(b: &[u8]) -> Option<[[u8; W]; N]> {
        if b.len() != N * W {
            return None;
        }
        let mut out = [[0; W]; N];
        for (slot, chunk) in out.iter_mut().zip(b.chunks_exact(W)) {
            *slot = *chunk.first_chunk::<W>()?;
        }
        Some(out)
    }
    Some(match type_name {
        "string" => MetaValue::String(String::from_utf8_lossy(b).into_owned()),
        "bool" => MetaValue::Bool(words::<1, 1>(b)?[0][0] != 0),
        "int32" => MetaValue::Int32(i32::from_le_bytes(words::<1, 4>(b)?[0])),
        "int64" => MetaValue::Int64(i64::from_le_bytes(words::<1, 8>(b)?[0])),
        "float" => MetaValue::Float(f32::from_le_bytes(words::<1, 4>(b)?[0])),
        "double" => MetaValue::Double(f64::from_le_bytes(words::<1, 8>(b)?[0])),
        "vec3i" => MetaValue::Vec3i(words::<3, 4>(b)?.map(i32::from_le_bytes)),
        "vec3s" => MetaValue::Vec3s(words::<3, 4>(b)?.map(f32::from_le_bytes)),
        "vec3d" => MetaValue::Vec3d(words::<3, 8>(b)?.map(f64::from_le_bytes)),
        other => MetaValue::Other {
            type_name: other.to_owned(),
            size: b.len() as u32,
        },
    })
}

/// The value of the entry `name`, if present.
pub(crate) fn find<'m>(meta: &'m [(String, MetaValue)], name: &str) -> Option<&'m MetaValue> {
    meta.iter().find(|(n, _)| n == name).map(|(_, v)| v)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entry(out: &mut Vec<u8>, name: &str, ty: &str, value: &[u8]) {
        for s in [name.as_bytes(), ty.as_bytes(), value] {
            out.extend_from_slice(&(s.len() as u32).to_le_bytes());
            out.extend_from_slice(s);
        }
    }

    #[test]
    fn decodes_known_types_and_skips_others() {
        let mut b = 4u32.to_le_bytes().to_vec();
        entry(&mut b, "class", "string", b"fog volume");
        entry(&mut b, "half", "bool", &[1]);
        entry(
            &mut b,
            "bbox",
            "vec3i",
            &[1, 0, 0, 0, 2, 0, 0, 0, 0xff, 0xff, 0xff, 0xff],
        );
        entry(&mut b, "m", "mat4s", &[0; 64]);
        let mut c = Cursor::at(&b, 0, "test").unwrap();
        let m = read_meta_map(&mut c).unwrap();
        assert_eq!(
            find(&m, "class"),
            Some(&MetaValue::String("fog volume".into()))
        );
        assert_eq!(find(&m, "half"), Some(&MetaValue::Bool(true)));
        assert_eq!(find(&m, "bbox"), Some(&MetaValue::Vec3i([1, 2, -1])));
        assert_eq!(
            find(&m, "m"),
            Some(&MetaValue::Other {
                type_name: "mat4s".into(),
                size: 64
            })
        );
        assert_eq!(c.remaining(), 0);
    }

    #[test]
    fn a_wrong_size_or_a_huge_count_is_an_error() {
        let mut b = 1u32.to_le_bytes().to_vec();
        entry(&mut b, "x", "int32", &[0; 3]);
        assert!(read_meta_map(&mut Cursor::at(&b, 0, "t").unwrap()).is_err());
        let b = u32::MAX.to_le_bytes();
        assert!(matches!(
            read_meta_map(&mut Cursor::at(&b, 0, "t").unwrap()),
            Err(ErrorKind::Truncated { .. })
        ));
    }
}
