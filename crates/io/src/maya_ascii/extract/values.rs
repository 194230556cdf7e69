//! Typed values out of `setAttr` arguments and attribute paths: names, enums, scaled vectors.

use super::*;

/// A path with one segment and no index: its name; otherwise an error for known attributes.
pub(super) fn simple<'a>(path: &[Segment<'a>]) -> Result<&'a str, String> {
    match path {
        [only] if only.index == Index::None => Ok(only.name),
        _ => Err("unexpected index or child for this attribute".into()),
    }
}

pub(super) fn enum_value<T>(
    set: &SetAttr,
    what: &str,
    range: &str,
    f: impl Fn(i64) -> Option<T>,
) -> Result<T, String> {
    let i = attr::integer(set)?;
    f(i).ok_or_else(|| format!("{i} is not a {what} ({range})"))
}

/// Sets `target` from a compound or child set, scaled by `scale`.
pub(super) fn set_vec3_scaled(
    target: &mut [f64; 3],
    component: Option<usize>,
    set: &SetAttr,
    scale: f64,
) -> Result<(), String> {
    let mut v = *target;
    attr::set_vec3(&mut v, component, set)?;
    for (k, (t, new)) in target.iter_mut().zip(v).enumerate() {
        if component.is_none_or(|c| c == k) {
            *t = new * scale;
        }
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------------
// Transforms.

#[derive(Clone, Copy)]
pub(super) enum TVec {
    Translate,
    Rotate,
    Scale,
    Shear,
    RotatePivot,
    RotatePivotTranslate,
    ScalePivot,
    ScalePivotTranslate,
    RotateAxis,
}

/// A vec3 attribute name: the compound (component None) or a child.
pub(super) fn vec3_name(
    name: &str,
    table: &[(&str, &str, [&str; 3], [&str; 3])],
) -> Option<(usize, Option<usize>)> {
    table
        .iter()
        .enumerate()
        .find_map(|(k, (long, short, longs, shorts))| {
            if name == *long || name == *short {
                return Some((k, None));
            }
            (0..3)
                .find(|&c| longs.get(c) == Some(&name) || shorts.get(c) == Some(&name))
                .map(|c| (k, Some(c)))
        })
}
