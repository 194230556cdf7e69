//! Attribute paths (`cl[0].clp`, `opa[1:3]`) and the values of a `setAttr`.

use super::commands::{SetAttr, Value};

/// The index part of a path segment.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Index {
    /// No brackets.
    None,
    /// `[i]`.
    One(u32),
    /// `[a:b]`, inclusive, a ≤ b.
    Range(u32, u32),
    /// `[*]`.
    All,
}

impl Index {
    /// The inclusive element range, for `One` and `Range`.
    pub(crate) fn range(self) -> Option<(u32, u32)> {
        match self {
            Index::One(i) => Some((i, i)),
            Index::Range(a, b) => Some((a, b)),
            Index::None | Index::All => None,
        }
    }
}

/// One `.`-separated part of an attribute path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Segment<'a> {
    /// The attribute name (short or long).
    pub name: &'a str,
    /// Its index.
    pub index: Index,
}

fn parse_index(text: &str) -> Result<u32, String> {
    text.trim().parse::<u32>().map_err(|_| {
        format!(
            "element index `{text}` is not a number from 0 to {}",
            u32::MAX
        )
    })
}

/// Splits an attribute path (without the node and its `.`) into segments.
pub(crate) fn parse_path(attr: &str) -> Result<Vec<Segment<'_>>, String> {
    if attr.is_empty() {
        return Err("empty attribute name".into());
    }
    attr.split('.')
        .map(|part| {
            let (name, index) = match part.split_once('[') {
                None => (part, Index::None),
                Some((name, rest)) => {
                    let inner = rest
                        .strip_suffix(']')
                        .ok_or_else(|| format!("`{part}`: `[` without a closing `]`"))?;
                    let index = if inner == "*" {
                        Index::All
                    } else if let Some((a, b)) = inner.split_once(':') {
                        let (a, b) = (parse_index(a)?, parse_index(b)?);
                        if b < a {
                            return Err(format!("`{part}`: range {a}:{b} runs backwards"));
                        }
                        Index::Range(a, b)
                    } else {
                        Index::One(parse_index(inner)?)
                    };
                    (name, index)
                }
            };
            if name.is_empty() || name.contains(['[', ']']) {
                return Err(format!("`{part}` is not an attribute name"));
            }
            Ok(Segment { name, index })
        })
        .collect()
}

/// How many numbers one array element holds for a `-type` array.
fn array_width(ty: &str) -> Option<usize> {
    Some(match ty {
        "doubleArray" | "floatArray" | "Int32Array" | "int32Array" | "Int64Array" => 1,
        "vectorArray" | "float3Array" | "double3Array" => 3,
        "pointArray" => 4,
        _ => return None,
    })
}

/// Types whose values are plain numbers.
fn is_numeric_type(ty: &str) -> bool {
    matches!(
        ty,
        "float2"
            | "float3"
            | "double2"
            | "double3"
            | "double4"
            | "long2"
            | "long3"
            | "short2"
            | "short3"
            | "int2"
            | "int3"
            | "matrix"
            | "reflectanceRGB"
            | "spectrumRGB"
    )
}

/// The numbers of a `setAttr`: bare values, a numeric `-type`, or a typed array (its leading
/// count checked against the values; a count is never used to allocate).
pub(crate) fn numbers(set: &SetAttr) -> Result<Vec<f64>, String> {
    let values = &set.values;
    let all = |vals: &[Value]| -> Result<Vec<f64>, String> {
        vals.iter()
            .map(|v| {
                v.number()
                    .ok_or_else(|| format!("`{}` is not a number", v.describe()))
            })
            .collect()
    };
    match set.ty.as_deref() {
        None => all(values),
        Some(ty) if is_numeric_type(ty) => all(values),
        Some(ty) => match array_width(ty) {
            Some(width) => {
                let (count, rest) = values
                    .split_first()
                    .ok_or_else(|| format!("-type \"{ty}\" without its element count"))?;
                let count = count
                    .number()
                    .filter(|c| *c >= 0.0 && c.fract() == 0.0)
                    .ok_or_else(|| format!("-type \"{ty}\": bad element count"))?;
                let have = rest.len() / width;
                if rest.len() % width != 0 || count != have as f64 {
                    return Err(format!(
                        "-type \"{ty}\" declares {count} elements but holds {} values",
                        rest.len()
                    ));
                }
                all(rest)
            }
            None => Err(format!("values of -type \"{ty}\" are not read")),
        },
    }
}

/// Exactly `n` numbers.
pub(crate) fn exactly(set: &SetAttr, n: usize) -> Result<Vec<f64>, String> {
    let v = numbers(set)?;
    if v.len() != n {
        return Err(format!(
            "{} value{} where {n} {} expected",
            v.len(),
            if v.len() == 1 { "" } else { "s" },
            if n == 1 { "is" } else { "are" }
        ));
    }
    Ok(v)
}

/// One number.
pub(crate) fn scalar(set: &SetAttr) -> Result<f64, String> {
    exactly(set, 1).map(|v| v.first().copied().unwrap_or_default())
}

/// One whole number (an enum index or a count).
pub(crate) fn integer(set: &SetAttr) -> Result<i64, String> {
    let v = scalar(set)?;
    if v.fract() != 0.0 || v.abs() > 9.0e15 {
        return Err(format!("{v} is not a whole number"));
    }
    Ok(v as i64)
}

/// A boolean: `yes`/`no`, `on`/`off`, `true`/`false` or a number (non-zero is true).
pub(crate) fn boolean(set: &SetAttr) -> Result<bool, String> {
    scalar(set).map(|v| v != 0.0)
}

/// One string.
pub(crate) fn string(set: &SetAttr) -> Result<String, String> {
    match set.values.as_slice() {
        [v] => v
            .text()
            .map(str::to_owned)
            .ok_or_else(|| format!("`{}` is not a string", v.describe())),
        other => Err(format!(
            "{} values where one string is expected",
            other.len()
        )),
    }
}

/// Sets `target` (a 3-vector) from a compound set (`component` None, three values) or a child
/// set (one value for `component`).
pub(crate) fn set_vec3(
    target: &mut [f64; 3],
    component: Option<usize>,
    set: &SetAttr,
) -> Result<(), String> {
    match component {
        None => {
            let v = exactly(set, 3)?;
            for (t, v) in target.iter_mut().zip(v) {
                *t = v;
            }
        }
        Some(c) => {
            let v = scalar(set)?;
            if let Some(t) = target.get_mut(c) {
                *t = v;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set(ty: Option<&str>, values: Vec<Value>) -> SetAttr {
        SetAttr {
            line: 1,
            attr: "x".into(),
            ty: ty.map(str::to_owned),
            values,
            radians_per_angle_unit: 1.0,
            origin: None,
        }
    }

    #[test]
    fn paths() {
        let p = parse_path("cl[0].clp").unwrap();
        assert_eq!(p[0].name, "cl");
        assert_eq!(p[0].index, Index::One(0));
        assert_eq!(p[1].name, "clp");
        assert_eq!(parse_path("opa[1:3]").unwrap()[0].index, Index::Range(1, 3));
        assert_eq!(parse_path("ch[*]").unwrap()[0].index, Index::All);
        assert!(parse_path("opa[3:1]").is_err());
        assert!(parse_path("opa[0:99999999999]").is_err());
        assert!(parse_path("opa[0").is_err());
        assert!(parse_path("").is_err());
        assert!(parse_path("a..b").is_err());
    }

    #[test]
    fn typed_arrays_check_their_count() {
        let n = |v: f64| Value::Num(v);
        let s = set(Some("doubleArray"), vec![n(2.0), n(1.0), n(2.0)]);
        assert_eq!(numbers(&s).unwrap(), [1.0, 2.0]);
        let s = set(Some("doubleArray"), vec![n(99999999999.0), n(1.0)]);
        assert!(numbers(&s).is_err());
        let s = set(Some("vectorArray"), vec![n(1.0), n(1.0), n(2.0), n(3.0)]);
        assert_eq!(numbers(&s).unwrap(), [1.0, 2.0, 3.0]);
        let s = set(None, vec![Value::Word("yes".into())]);
        assert!(boolean(&s).unwrap());
        let s = set(Some("string"), vec![Value::Str("a".into())]);
        assert!(numbers(&s).is_err());
        assert_eq!(string(&s).unwrap(), "a");
    }
}
