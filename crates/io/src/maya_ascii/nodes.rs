//! Transforms, lights, cameras and connections as the scene file gives them.

use super::*;

/// A `transform` node.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaTransform {
    /// Its name.
    pub name: String,
    /// Its parent's name, if any.
    pub parent: Option<String>,
    /// Line of its `createNode`.
    pub line: usize,
    /// `translate` (`t`).
    pub translate: [f64; 3],
    /// `rotate` (`r`), degrees.
    pub rotate: [f64; 3],
    /// `rotateOrder` (`ro`).
    pub rotate_order: RotateOrder,
    /// `scale` (`s`).
    pub scale: [f64; 3],
    /// `shear` (`sh`): xy, xz, yz.
    pub shear: [f64; 3],
    /// `rotatePivot` (`rp`).
    pub rotate_pivot: [f64; 3],
    /// `rotatePivotTranslate` (`rpt`).
    pub rotate_pivot_translate: [f64; 3],
    /// `scalePivot` (`sp`).
    pub scale_pivot: [f64; 3],
    /// `scalePivotTranslate` (`spt`).
    pub scale_pivot_translate: [f64; 3],
    /// `rotateAxis` (`ra`), degrees.
    pub rotate_axis: [f64; 3],
    /// `visibility` (`v`) of this node alone.
    pub visible: bool,
    /// `inheritsTransform` (`it`).
    pub inherits_transform: bool,
    /// `world_from_local` through its parents.
    pub world_from_local: DMat4,
}

impl Default for MayaTransform {
    fn default() -> Self {
        Self {
            name: String::new(),
            parent: None,
            line: 0,
            translate: [0.0; 3],
            rotate: [0.0; 3],
            rotate_order: RotateOrder::Xyz,
            scale: [1.0; 3],
            shear: [0.0; 3],
            rotate_pivot: [0.0; 3],
            rotate_pivot_translate: [0.0; 3],
            scale_pivot: [0.0; 3],
            scale_pivot_translate: [0.0; 3],
            rotate_axis: [0.0; 3],
            visible: true,
            inherits_transform: true,
            world_from_local: DMat4::IDENTITY,
        }
    }
}

impl MayaTransform {
    /// `parent_from_local`, Maya's order:
    /// T · Rpt · Rp · R · Ra · Rp⁻¹ · Spt · Sp · Sh · S · Sp⁻¹ (column vectors).
    pub fn local_matrix(&self) -> DMat4 {
        let v = DVec3::from;
        let radians = |d: [f64; 3]| v(d).map(f64::to_radians);
        let r = DMat4::from_quat(self.rotate_order.quat(radians(self.rotate)));
        let ra = DMat4::from_quat(RotateOrder::Xyz.quat(radians(self.rotate_axis)));
        let [xy, xz, yz] = self.shear;
        // x' = x + xy·y + xz·z, y' = y + yz·z
        let sh = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, xy, 1.0, 0.0, 0.0, xz, yz, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let t = DMat4::from_translation;
        t(v(self.translate))
            * t(v(self.rotate_pivot_translate))
            * t(v(self.rotate_pivot))
            * r
            * ra
            * t(-v(self.rotate_pivot))
            * t(v(self.scale_pivot_translate))
            * t(v(self.scale_pivot))
            * sh
            * DMat4::from_scale(v(self.scale))
            * t(-v(self.scale_pivot))
    }
}

/// A light shape.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaLight {
    /// The shape's name.
    pub name: String,
    /// Its parent transform's name (empty at the world).
    pub transform: String,
    /// The light in world space: position and direction (local −Z) from its transform, `color`
    /// (`cl`), `intensity` (`in`), `decayRate` (`de`), `coneAngle` (`ca`), `penumbraAngle` (`pa`),
    /// `dropoff` (`dro`); `shadows` = `useRayTraceShadows` or `useDepthMapShadows` (both off by
    /// default in Maya — Maya's fluid self-shadowing does not need them).
    pub light: Light,
    /// `useRayTraceShadows` (`urs`).
    pub ray_trace_shadows: bool,
    /// `useDepthMapShadows` (`dms`).
    pub depth_map_shadows: bool,
    /// `visibility` of the shape and all its parents (hidden lights do not shine in Maya).
    pub visible: bool,
    /// The fluids and meshes (shape names) it does not light: Maya's light linking (the
    /// lightLinker's `link` and `ignore` entries, extract/links.rs); empty where the file links
    /// nothing.
    pub unlinked: Vec<String>,
}

/// A camera shape.
#[derive(Clone, Debug, PartialEq)]
pub struct MayaCamera {
    /// The shape's name.
    pub name: String,
    /// Its parent transform's name (empty at the world).
    pub transform: String,
    /// The camera: `focalLength` (`fl`), `horizontalFilmAperture` (`hfa`),
    /// `verticalFilmAperture` (`vfa`) or `cameraAperture` (`cap`), `filmFit` (`ff`),
    /// `horizontalFilmOffset` (`hfo`), `verticalFilmOffset` (`vfo`) or `filmOffset` (`fio`),
    /// `nearClipPlane` (`ncp`), `farClipPlane` (`fcp`), `orthographic` (`o`),
    /// `orthographicWidth` (`ow`), and its world transform.
    pub camera: Camera,
    /// `renderable` (`rnd`, default on).
    pub renderable: bool,
    /// `backgroundColor` (`col`, default black): the render's background through this camera
    /// (alpha stays 0 where nothing is in front of it).
    pub background: [f32; 3],
    /// One of Maya's default cameras (persp, top, front, side).
    pub default_camera: bool,
}

/// A connection `source → destination`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Connection {
    /// Line of the `connectAttr`.
    pub line: usize,
    /// The source node.
    pub source: String,
    /// The source attribute.
    pub source_attr: String,
    /// The destination node.
    pub destination: String,
    /// The destination attribute.
    pub destination_attr: String,
}
