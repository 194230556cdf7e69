//! Records that cross to WGSL, each described once: [`record!`](crate::record!) lists a struct's
//! fields, and its WGSL struct text ([`wgsl`]), its bytes in WGSL's layout ([`pack`]), its WGSL
//! constructor ([`literal`]), its field offsets ([`offsets`], what the layout test compares with
//! naga's) and its WGSL reader from 16-byte texels ([`texel_reader`]) all come from that list.
//! Padding is WGSL's own alignment rule, never a field.

use glam::{Mat3, Mat4, UVec3, UVec4, Vec3, Vec4};

/// One field's value, with its WGSL type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// `f32`.
    F32(f32),
    /// `u32`.
    U32(u32),
    /// `i32`.
    I32(i32),
    /// `vec3<f32>`.
    Vec3(Vec3),
    /// `vec4<f32>`.
    Vec4(Vec4),
    /// `vec3<u32>`.
    UVec3(UVec3),
    /// `vec4<u32>`.
    UVec4(UVec4),
    /// `mat3x3<f32>` (three columns of 16 bytes).
    Mat3(Mat3),
    /// `mat4x4<f32>`.
    Mat4(Mat4),
}

impl Value {
    /// The WGSL type.
    pub fn wgsl_type(&self) -> &'static str {
        match self {
            Value::F32(_) => "f32",
            Value::U32(_) => "u32",
            Value::I32(_) => "i32",
            Value::Vec3(_) => "vec3<f32>",
            Value::Vec4(_) => "vec4<f32>",
            Value::UVec3(_) => "vec3<u32>",
            Value::UVec4(_) => "vec4<u32>",
            Value::Mat3(_) => "mat3x3<f32>",
            Value::Mat4(_) => "mat4x4<f32>",
        }
    }

    /// WGSL's alignment and size of the type, in bytes.
    pub fn align_size(&self) -> (usize, usize) {
        match self {
            Value::F32(_) | Value::U32(_) | Value::I32(_) => (4, 4),
            Value::Vec3(_) | Value::UVec3(_) => (16, 12),
            Value::Vec4(_) | Value::UVec4(_) => (16, 16),
            Value::Mat3(_) => (16, 48),
            Value::Mat4(_) => (16, 64),
        }
    }

    /// The value as 32-bit words, in WGSL's layout (a mat3's columns padded to four).
    fn words(&self) -> Vec<u32> {
        let f = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect();
        match self {
            Value::F32(v) => vec![v.to_bits()],
            Value::U32(v) => vec![*v],
            Value::I32(v) => vec![*v as u32],
            Value::Vec3(v) => f(&v.to_array()),
            Value::Vec4(v) => f(&v.to_array()),
            Value::UVec3(v) => v.to_array().to_vec(),
            Value::UVec4(v) => v.to_array().to_vec(),
            Value::Mat3(m) => {
                let c = m.to_cols_array();
                f(&[
                    c[0], c[1], c[2], 0.0, c[3], c[4], c[5], 0.0, c[6], c[7], c[8],
                ])
            }
            Value::Mat4(m) => f(&m.to_cols_array()),
        }
    }

    /// The WGSL expression of this field read from texels `t<k>`, `t<k+1>`, … (`vec4<u32>`) where
    /// it starts at component `c` of texel k (a vector or matrix starts a texel: c is 0).
    fn read_from_texels(&self, k: usize, c: usize) -> String {
        let component = ["x", "y", "z", "w"][c];
        let columns = |n: usize, swizzle: &str| {
            (0..n)
                .map(|j| {
                    format!(
                        "bitcast<vec{}<f32>>(t{}{swizzle})",
                        swizzle.len() - 1,
                        k + j
                    )
                })
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Value::F32(_) => format!("bitcast<f32>(t{k}.{component})"),
            Value::U32(_) => format!("t{k}.{component}"),
            Value::I32(_) => format!("bitcast<i32>(t{k}.{component})"),
            Value::Vec3(_) => format!("bitcast<vec3<f32>>(t{k}.xyz)"),
            Value::Vec4(_) => format!("bitcast<vec4<f32>>(t{k})"),
            Value::UVec3(_) => format!("t{k}.xyz"),
            Value::UVec4(_) => format!("t{k}"),
            Value::Mat3(_) => format!("mat3x3<f32>({})", columns(3, ".xyz")),
            Value::Mat4(_) => format!("mat4x4<f32>({})", columns(4, ".xyzw")),
        }
    }

    /// The value as a WGSL expression that reads back exactly.
    pub fn literal(&self) -> String {
        let list = |v: &[f32]| v.iter().map(|&x| float(x)).collect::<Vec<_>>().join(", ");
        let ulist = |v: &[u32]| {
            v.iter()
                .map(|x| format!("{x}u"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match self {
            Value::F32(v) => float(*v),
            Value::U32(v) => format!("{v}u"),
            Value::I32(v) => format!("{v}i"),
            Value::Vec3(v) => format!("vec3<f32>({})", list(&v.to_array())),
            Value::Vec4(v) => format!("vec4<f32>({})", list(&v.to_array())),
            Value::UVec3(v) => format!("vec3<u32>({})", ulist(&v.to_array())),
            Value::UVec4(v) => format!("vec4<u32>({})", ulist(&v.to_array())),
            Value::Mat3(m) => format!("mat3x3<f32>({})", list(&m.to_cols_array())),
            Value::Mat4(m) => format!("mat4x4<f32>({})", list(&m.to_cols_array())),
        }
    }
}

/// A WGSL float literal that reads back as exactly `v` (Rust prints the shortest round trip);
/// NaN becomes 0 and ±∞ the largest finite float (WGSL has neither).
pub fn float(v: f32) -> String {
    if v.is_finite() {
        format!("{v:?}f")
    } else if v.is_nan() {
        "0.0f".into()
    } else {
        format!("{:?}f", f32::MAX.copysign(v))
    }
}

macro_rules! value_from {
    ($($t:ty => $v:ident),* $(,)?) => {
        $(impl From<$t> for Value {
            fn from(v: $t) -> Self {
                Value::$v(v)
            }
        })*
    };
}
value_from!(f32 => F32, u32 => U32, i32 => I32, Vec3 => Vec3, Vec4 => Vec4, UVec3 => UVec3, UVec4 => UVec4, Mat3 => Mat3, Mat4 => Mat4);

/// A record that crosses to WGSL: its name and its fields in order (write it with
/// [`record!`](crate::record!)).
pub trait Record {
    /// The WGSL struct's name.
    const NAME: &'static str;
    /// Every field, in order, with its value.
    fn fields(&self) -> Vec<(&'static str, Value)>;
    /// Every field's offset in the Rust struct (for a `#[repr(C)]` record uploaded as its own
    /// bytes, the layout test holds these to [`offsets`]).
    fn rust_offsets() -> Vec<(&'static str, usize)>;
}

/// Describes a struct's fields once: `record!(Name { field, … })` implements [`Record`] for it
/// (padding fields are left out; WGSL's alignment puts the others where they go).
#[macro_export]
macro_rules! record {
    ($t:ident { $($f:ident),* $(,)? }) => {
        impl $crate::record::Record for $t {
            const NAME: &'static str = stringify!($t);
            fn fields(&self) -> Vec<(&'static str, $crate::record::Value)> {
                vec![$((stringify!($f), $crate::record::Value::from(self.$f))),*]
            }
            fn rust_offsets() -> Vec<(&'static str, usize)> {
                vec![$((stringify!($f), ::core::mem::offset_of!($t, $f))),*]
            }
        }
    };
}

/// Each field's offset in WGSL's layout, and the struct's size (a multiple of its alignment).
pub fn offsets<R: Record>(r: &R) -> (Vec<(&'static str, usize)>, usize) {
    let mut at = 0usize;
    let mut align = 4usize;
    let mut out = Vec::new();
    for (name, v) in r.fields() {
        let (a, size) = v.align_size();
        align = align.max(a);
        at = at.next_multiple_of(a);
        out.push((name, at));
        at += size;
    }
    (out, at.next_multiple_of(align))
}

/// The record's bytes in WGSL's layout (padding zero), appended to `out`.
pub fn pack<R: Record>(r: &R, out: &mut Vec<u8>) {
    let (at, size) = offsets(r);
    let start = out.len();
    out.resize(start + size, 0);
    for ((_, offset), (_, v)) in at.iter().zip(r.fields()) {
        for (k, w) in v.words().iter().enumerate() {
            let i = start + offset + 4 * k;
            out[i..i + 4].copy_from_slice(&w.to_le_bytes());
        }
    }
}

/// The WGSL struct declaration.
pub fn wgsl<R: Record>(r: &R) -> String {
    let mut s = format!("struct {} {{\n", R::NAME);
    for (name, v) in r.fields() {
        s.push_str(&format!("    {name}: {},\n", v.wgsl_type()));
    }
    s.push_str("}\n");
    s
}

/// `fn <name>(i: u32) -> <Name>`: record `i` read back from 16-byte texels holding [`pack`]'s
/// bytes, record after record, where `fetch` names a WGSL `fn(u32) -> vec4<u32>` returning texel
/// k. A record of this kind must fill whole texels (its size a multiple of 16).
pub fn texel_reader<R: Record>(r: &R, name: &str, fetch: &str) -> String {
    let (at, size) = offsets(r);
    assert!(
        size % 16 == 0,
        "{} is {size} bytes, not whole texels",
        R::NAME
    );
    let texels = size / 16;
    let mut s = format!("fn {name}(i: u32) -> {} {{\n", R::NAME);
    for k in 0..texels {
        s.push_str(&format!("    let t{k} = {fetch}(i * {texels}u + {k}u);\n"));
    }
    let fields: Vec<String> = at
        .iter()
        .zip(r.fields())
        .map(|(&(_, offset), (_, v))| v.read_from_texels(offset / 16, offset % 16 / 4))
        .collect();
    s.push_str(&format!(
        "    return {}({});\n}}\n",
        R::NAME,
        fields.join(", ")
    ));
    s
}

/// The record as a WGSL constructor, `Name(field, …)`.
pub fn literal<R: Record>(r: &R) -> String {
    let fields: Vec<String> = r.fields().iter().map(|(_, v)| v.literal()).collect();
    format!("{}({})", R::NAME, fields.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Example {
        a: f32,
        b: Vec3,
        c: u32,
        d: Mat3,
        e: f32,
    }
    record!(Example { a, b, c, d, e });

    #[test]
    fn wgsl_alignment_places_the_fields() {
        let r = Example {
            a: 1.0,
            b: Vec3::new(2.0, 3.0, 4.0),
            c: 5,
            d: Mat3::from_cols_array(&[6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 13.0, 14.0]),
            e: 15.0,
        };
        let (at, size) = offsets(&r);
        assert_eq!(at, [("a", 0), ("b", 16), ("c", 28), ("d", 32), ("e", 80)]);
        assert_eq!(size, 96);
        let mut bytes = Vec::new();
        pack(&r, &mut bytes);
        let word = |i: usize| f32::from_le_bytes(bytes[4 * i..4 * i + 4].try_into().unwrap());
        assert_eq!(word(4), 2.0);
        assert_eq!(u32::from_le_bytes(bytes[28..32].try_into().unwrap()), 5);
        assert_eq!(
            (word(8), word(11), word(12), word(20)),
            (6.0, 0.0, 9.0, 15.0)
        );
        assert!(wgsl(&r).contains("    d: mat3x3<f32>,\n"));
        let reader = texel_reader(&r, "example", "fetch");
        assert!(reader.contains("let t5 = fetch(i * 6u + 5u);"), "{reader}");
        assert!(reader.contains("return Example(bitcast<f32>(t0.x), bitcast<vec3<f32>>(t1.xyz), t1.w, mat3x3<f32>(bitcast<vec3<f32>>(t2.xyz), bitcast<vec3<f32>>(t3.xyz), bitcast<vec3<f32>>(t4.xyz)), bitcast<f32>(t5.x));"), "{reader}");
        assert!(literal(&r).starts_with("Example(1.0f, vec3<f32>(2.0f, 3.0f, 4.0f), 5u, "));
    }

    #[test]
    fn float_literals_round_trip() {
        for v in [0.1f32, 1.0, -2.5e-7, 3.4e38, 1.0 / 3.0] {
            let s = float(v);
            let back: f32 = s.trim_end_matches('f').parse().unwrap();
            assert_eq!(back, v, "{s}");
        }
        assert_eq!(float(f32::INFINITY), format!("{:?}f", f32::MAX));
    }
}
