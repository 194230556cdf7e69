//! Light and camera nodes.

use super::*;

pub(super) struct LightBuilder {
    pub(super) color: [f64; 3],
    pub(super) intensity: f64,
    pub(super) decay: Decay,
    pub(super) cone_angle: f64,
    pub(super) penumbra_angle: f64,
    pub(super) dropoff: f64,
    pub(super) ray_trace_shadows: bool,
    pub(super) depth_map_shadows: bool,
    pub(super) shadow_color: [f64; 3],
    pub(super) depth_map: DepthMap,
    pub(super) light_radius: f64,
    pub(super) light_angle: f64,
    pub(super) shadow_rays: u32,
    pub(super) visible: bool,
}

impl Default for LightBuilder {
    fn default() -> Self {
        let l = Light::default();
        Self {
            color: l.color.as_dvec3().to_array(),
            intensity: f64::from(l.intensity),
            decay: Decay::None,
            cone_angle: f64::from(l.cone_angle),
            penumbra_angle: 0.0,
            dropoff: 0.0,
            ray_trace_shadows: false,
            depth_map_shadows: false,
            shadow_color: [0.0; 3],
            depth_map: DepthMap::default(),
            light_radius: 0.0,
            light_angle: 0.0,
            shadow_rays: 1,
            visible: true,
        }
    }
}

pub(super) const LIGHT_COLOR: [(&str, &str, [&str; 3], [&str; 3]); 1] = [(
    "color",
    "cl",
    ["colorR", "colorG", "colorB"],
    ["cr", "cg", "cb"],
)];

pub(super) const SHADOW_COLOR: [(&str, &str, [&str; 3], [&str; 3]); 1] = [(
    "shadowColor",
    "sc",
    ["shadowColorR", "shadowColorG", "shadowColorB"],
    ["scr", "scg", "scb"],
)];

impl LightBuilder {
    pub(super) fn apply(&mut self, path: &[Segment<'_>], set: &SetAttr) -> Applied {
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        if let Some((_, component)) = vec3_name(name, &LIGHT_COLOR) {
            attr::set_vec3(&mut self.color, component, set)?;
            return read();
        }
        if let Some((_, component)) = vec3_name(name, &SHADOW_COLOR) {
            attr::set_vec3(&mut self.shadow_color, component, set)?;
            return read();
        }
        match name {
            "in" | "intensity" => self.intensity = attr::scalar(set)?,
            "de" | "decayRate" => {
                self.decay = enum_value(set, "decayRate", "0–3", |i| match i {
                    0 => Some(Decay::None),
                    1 => Some(Decay::Linear),
                    2 => Some(Decay::Quadratic),
                    3 => Some(Decay::Cubic),
                    _ => None,
                })?;
            }
            "ca" | "coneAngle" => self.cone_angle = attr::scalar(set)? * set.radians_per_angle_unit,
            "pa" | "penumbraAngle" => {
                self.penumbra_angle = attr::scalar(set)? * set.radians_per_angle_unit;
            }
            "dro" | "dropoff" => self.dropoff = attr::scalar(set)?,
            "urs" | "useRayTraceShadows" => self.ray_trace_shadows = attr::boolean(set)?,
            "dms" | "useDepthMapShadows" => self.depth_map_shadows = attr::boolean(set)?,
            "dr" | "dmapResolution" => {
                self.depth_map.resolution = counted(set, "dmapResolution", 1, MAX_DEPTH_MAP)?;
            }
            "df" | "dmapFilterSize" => {
                self.depth_map.filter_size = counted(set, "dmapFilterSize", 0, MAX_FILTER)?;
            }
            "db" | "dmapBias" => {
                let v = attr::scalar(set)?;
                if !(0.0..1.0).contains(&v) {
                    return Err(format!("dmapBias {v} must be in [0, 1)"));
                }
                self.depth_map.bias = v as f32;
            }
            "lr" | "lightRadius" => {
                let v = attr::scalar(set)?;
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!("lightRadius {v} must be finite and not negative"));
                }
                self.light_radius = v;
            }
            "lang" | "lightAngle" => {
                let v = attr::scalar(set)? * set.radians_per_angle_unit;
                if !(0.0..std::f64::consts::PI).contains(&v) {
                    return Err(format!("lightAngle {v} rad must be in [0, π)"));
                }
                self.light_angle = v;
            }
            "shr" | "shadowRays" => {
                self.shadow_rays = counted(set, "shadowRays", 1, MAX_SHADOW_RAYS)?;
            }
            "v" | "visibility" => self.visible = attr::boolean(set)?,
            "ed" | "emitDiffuse" | "sn" | "emitSpecular" => {
                return ignored("nimbus lights always light the fluid");
            }
            _ => return ignored(UNKNOWN),
        }
        read()
    }
}

/// An integer attribute in `lo..=hi`.
fn counted(set: &SetAttr, what: &str, lo: u32, hi: u32) -> Result<u32, String> {
    let v = attr::scalar(set)?;
    if v.fract() != 0.0 || v < f64::from(lo) || v > f64::from(hi) {
        return Err(format!("{what} {v} must be a whole number in {lo}..={hi}"));
    }
    Ok(v as u32)
}

// ---------------------------------------------------------------------------------------------
// Cameras.

pub(super) struct CameraBuilder {
    pub(super) background: [f32; 3],
    pub(super) camera: Camera,
    pub(super) renderable: bool,
}

impl Default for CameraBuilder {
    fn default() -> Self {
        Self {
            camera: Camera::default(),
            renderable: true,
            background: [0.0; 3],
        }
    }
}

impl CameraBuilder {
    pub(super) fn apply(&mut self, path: &[Segment<'_>], set: &SetAttr) -> Applied {
        let Ok(name) = simple(path) else {
            return ignored(UNKNOWN);
        };
        let c = &mut self.camera;
        let positive = |set: &SetAttr, what: &str| {
            attr::scalar(set).and_then(|v| {
                if v > 0.0 {
                    Ok(v)
                } else {
                    Err(format!("{what} {v} must be > 0"))
                }
            })
        };
        match name {
            "fl" | "focalLength" => c.focal_length = positive(set, "focalLength")?,
            "hfa" | "horizontalFilmAperture" => {
                c.horizontal_film_aperture = positive(set, "horizontalFilmAperture")?;
            }
            "vfa" | "verticalFilmAperture" => {
                c.vertical_film_aperture = positive(set, "verticalFilmAperture")?;
            }
            "cap" | "cameraAperture" => {
                let v = attr::exactly(set, 2)?;
                if let [h, w] = v[..] {
                    if h <= 0.0 || w <= 0.0 {
                        return Err(format!("cameraAperture {h} {w} must be > 0"));
                    }
                    (c.horizontal_film_aperture, c.vertical_film_aperture) = (h, w);
                }
            }
            "ff" | "filmFit" => c.film_fit = enum_value(set, "filmFit", "0–3", FilmFit::from_maya)?,
            "hfo" | "horizontalFilmOffset" => c.horizontal_film_offset = attr::scalar(set)?,
            "vfo" | "verticalFilmOffset" => c.vertical_film_offset = attr::scalar(set)?,
            "fio" | "filmOffset" => {
                let v = attr::exactly(set, 2)?;
                if let [h, w] = v[..] {
                    (c.horizontal_film_offset, c.vertical_film_offset) = (h, w);
                }
            }
            "ncp" | "nearClipPlane" => c.near_clip = positive(set, "nearClipPlane")?,
            "fcp" | "farClipPlane" => c.far_clip = positive(set, "farClipPlane")?,
            "o" | "orthographic" => c.orthographic = attr::boolean(set)?,
            "ow" | "orthographicWidth" => {
                c.orthographic_width = positive(set, "orthographicWidth")?;
            }
            "rnd" | "renderable" => self.renderable = attr::boolean(set)?,
            "ovr" | "overscan" | "coi" | "centerOfInterest" | "dr" | "displayResolution"
            | "dfg" | "displayFilmGate" | "hc" | "homeCommand" => return ignored(VIEWPORT),
            "imn" | "imageName" | "den" | "depthName" | "man" | "maskName" => {
                return ignored("render output names are not used");
            }
            "col" | "backgroundColor" => {
                let v = attr::exactly(set, 3)?;
                if v.iter().any(|x| !x.is_finite() || *x < 0.0) {
                    return Err(format!(
                        "backgroundColor {v:?} must be finite and not negative"
                    ));
                }
                self.background = [v[0] as f32, v[1] as f32, v[2] as f32];
            }
            "lsr" | "lensSqueezeRatio" | "cs" | "cameraScale" | "ffo" | "filmFitOffset"
            | "ptsc" | "postScale" | "pre" | "preScale" | "ct" | "filmTranslate" => {
                return ignored("film-back option nimbus does not apply");
            }
            "v" | "visibility" => return ignored("camera visibility does not stop it rendering"),
            _ => return ignored(UNKNOWN),
        }
        read()
    }
}
