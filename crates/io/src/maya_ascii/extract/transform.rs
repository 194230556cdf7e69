//! Transform nodes: translate, rotate, scale, pivots and their Maya vector names.

use super::*;

pub(super) const TRANSFORM_VEC3: [(&str, &str, [&str; 3], [&str; 3]); 9] = [
    (
        "translate",
        "t",
        ["translateX", "translateY", "translateZ"],
        ["tx", "ty", "tz"],
    ),
    (
        "rotate",
        "r",
        ["rotateX", "rotateY", "rotateZ"],
        ["rx", "ry", "rz"],
    ),
    (
        "scale",
        "s",
        ["scaleX", "scaleY", "scaleZ"],
        ["sx", "sy", "sz"],
    ),
    (
        "shear",
        "sh",
        ["shearXY", "shearXZ", "shearYZ"],
        ["shxy", "shxz", "shyz"],
    ),
    (
        "rotatePivot",
        "rp",
        ["rotatePivotX", "rotatePivotY", "rotatePivotZ"],
        ["rpx", "rpy", "rpz"],
    ),
    (
        "rotatePivotTranslate",
        "rpt",
        [
            "rotatePivotTranslateX",
            "rotatePivotTranslateY",
            "rotatePivotTranslateZ",
        ],
        ["rptx", "rpty", "rptz"],
    ),
    (
        "scalePivot",
        "sp",
        ["scalePivotX", "scalePivotY", "scalePivotZ"],
        ["spx", "spy", "spz"],
    ),
    (
        "scalePivotTranslate",
        "spt",
        [
            "scalePivotTranslateX",
            "scalePivotTranslateY",
            "scalePivotTranslateZ",
        ],
        ["sptx", "spty", "sptz"],
    ),
    (
        "rotateAxis",
        "ra",
        ["rotateAxisX", "rotateAxisY", "rotateAxisZ"],
        ["rax", "ray", "raz"],
    ),
];

pub(super) const TVECS: [TVec; 9] = [
    TVec::Translate,
    TVec::Rotate,
    TVec::Scale,
    TVec::Shear,
    TVec::RotatePivot,
    TVec::RotatePivotTranslate,
    TVec::ScalePivot,
    TVec::ScalePivotTranslate,
    TVec::RotateAxis,
];

pub(super) fn build_transform(node: &RawNode) -> MayaTransform {
    let mut t = MayaTransform::default();
    for set in node.attrs.iter().filter(|s| !s.values.is_empty()) {
        if let Ok(path) = attr::parse_path(&set.attr) {
            // errors are reported where the node itself is reported
            let _ = transform_attr(&mut t, &path, set);
        }
    }
    t
}

pub(super) fn transform_attr(
    t: &mut MayaTransform,
    path: &[Segment<'_>],
    set: &SetAttr,
) -> Applied {
    let name = match simple(path) {
        Ok(name) => name,
        Err(_) => return ignored(UNKNOWN),
    };
    if let Some((k, component)) = vec3_name(name, &TRANSFORM_VEC3) {
        let degrees_per_unit = set.radians_per_angle_unit.to_degrees();
        let (target, scale) = match TVECS.get(k) {
            Some(TVec::Translate) => (&mut t.translate, 1.0),
            Some(TVec::Rotate) => (&mut t.rotate, degrees_per_unit),
            Some(TVec::Scale) => (&mut t.scale, 1.0),
            Some(TVec::Shear) => (&mut t.shear, 1.0),
            Some(TVec::RotatePivot) => (&mut t.rotate_pivot, 1.0),
            Some(TVec::RotatePivotTranslate) => (&mut t.rotate_pivot_translate, 1.0),
            Some(TVec::ScalePivot) => (&mut t.scale_pivot, 1.0),
            Some(TVec::ScalePivotTranslate) => (&mut t.scale_pivot_translate, 1.0),
            Some(TVec::RotateAxis) => (&mut t.rotate_axis, degrees_per_unit),
            None => return ignored(UNKNOWN),
        };
        set_vec3_scaled(target, component, set, scale)?;
        return read();
    }
    match name {
        "ro" | "rotateOrder" => {
            t.rotate_order = enum_value(set, "rotateOrder", "0–5", RotateOrder::from_maya)?;
            read()
        }
        "v" | "visibility" => {
            t.visible = attr::boolean(set)?;
            read()
        }
        "it" | "inheritsTransform" => {
            t.inherits_transform = attr::boolean(set)?;
            read()
        }
        "jo" | "jointOrient" => ignored("joint orient is not applied"),
        "do" | "drawOverride" | "dsp" | "displayHandle" | "hdl" | "selectHandle" => {
            ignored(VIEWPORT)
        }
        _ => ignored(UNKNOWN),
    }
}

// ---------------------------------------------------------------------------------------------
// Fluids.
