//! Node types: which become nodes nimbus reads, and why the others are skipped.

use super::*;

/// Attribute names kept on nodes nimbus does not read (transform attributes, in case the node
/// parents a shape).
pub(super) const TRANSFORM_ATTRS: &[&str] = &[
    "t",
    "tx",
    "ty",
    "tz",
    "translate",
    "translateX",
    "translateY",
    "translateZ",
    "r",
    "rx",
    "ry",
    "rz",
    "rotate",
    "rotateX",
    "rotateY",
    "rotateZ",
    "s",
    "sx",
    "sy",
    "sz",
    "scale",
    "scaleX",
    "scaleY",
    "scaleZ",
    "ro",
    "rotateOrder",
    "sh",
    "shxy",
    "shxz",
    "shyz",
    "shear",
    "rp",
    "rpx",
    "rpy",
    "rpz",
    "rotatePivot",
    "rpt",
    "rptx",
    "rpty",
    "rptz",
    "rotatePivotTranslate",
    "sp",
    "spx",
    "spy",
    "spz",
    "scalePivot",
    "spt",
    "sptx",
    "spty",
    "sptz",
    "scalePivotTranslate",
    "ra",
    "rax",
    "ray",
    "raz",
    "rotateAxis",
    "v",
    "visibility",
    "it",
    "inheritsTransform",
];

pub(super) fn kind_of(type_name: &str) -> Kind {
    use nimbus_scene::light::LightKind;
    match type_name {
        "transform" | "joint" => Kind::Transform,
        "fluidShape" => Kind::Fluid,
        "camera" => Kind::Camera,
        "directionalLight" => Kind::Light(LightKind::Directional),
        "pointLight" => Kind::Light(LightKind::Point),
        "spotLight" => Kind::Light(LightKind::Spot),
        "ambientLight" => Kind::Light(LightKind::Ambient),
        "cacheFile" => Kind::CacheFile,
        "cacheBlend" => Kind::CacheBlend,
        "animCurveTL" | "animCurveTA" | "animCurveTU" | "animCurveTT" => Kind::AnimCurve,
        "time" => Kind::Time,
        "mesh" => Kind::Mesh,
        "lambert" | "blinn" | "phong" | "phongE" | "surfaceShader" => Kind::Material,
        _ => Kind::Other,
    }
}

/// Why a node type is skipped, for the report.
pub(super) fn skip_reason(type_name: &str) -> &'static str {
    match type_name {
        "fluidEmitter" | "pointEmitter" => "emitters only act in Maya's simulation",
        "fluidTexture2D" | "fluidTexture3D" => "fluid textures are not rendered by nimbus",
        "areaLight" | "volumeLight" => "light type not supported by nimbus",
        "nurbsSurface" | "nurbsCurve" | "subdiv" | "nParticle" | "particle" => {
            "geometry is not rendered by nimbus"
        }
        "expression" => "expressions are not evaluated",
        "script" => "script nodes are not run",
        t if t.starts_with("animCurve") => "animation curve not driven by time: not evaluated",
        _ => "node type not used by nimbus",
    }
}
