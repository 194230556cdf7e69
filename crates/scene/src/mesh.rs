//! Surfaces: opaque triangle meshes, their materials, and the surface model both renderers follow
//! (docs/shading.md §surfaces). A mesh is held in world space, its transform applied when it is
//! resolved; the renderers intersect it with [`intersect`] and shade the hit with [`shade`].

use glam::{DMat4, Vec2, Vec3};
use std::sync::Arc;

/// How a surface reflects and emits: Lambert diffuse plus a Blinn–Phong lobe, what Maya's
/// `lambert`, `blinn` and `phong` and glTF's metallic–roughness are mapped onto (each mapping is
/// in docs/shading.md).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The material's name in its file.
    pub name: String,
    /// Diffuse colour (Maya `color`; glTF baseColor · (1 − metallic)).
    pub color: Vec3,
    /// The Lambert weight (Maya `diffuse`, 0.8; glTF 1).
    pub diffuse: f32,
    /// Specular colour (Maya `specularColor`; glTF 0.04 · (1 − metallic); OBJ `Ks`).
    pub specular: Vec3,
    /// Specular colour that the tint (vertex colour × colour map) scales, added to `specular`:
    /// glTF's baseColor · metallic, 0 for Maya and OBJ.
    pub metal: Vec3,
    /// The image that tints `color` and `metal` at the surface's texture coordinates (glTF's
    /// baseColorTexture, OBJ `map_Kd`).
    pub color_map: Option<ColorMap>,
    /// The exponent of n·h (Maya Phong `cosinePower`; OBJ `Ns`; from roughness or eccentricity
    /// otherwise) **[choice]**.
    pub shininess: f32,
    /// Emitted radiance (Maya `incandescence`; glTF emissive · strength; OBJ `Ke`).
    pub emission: Vec3,
    /// Maya `ambientColor`: light the surface has whatever the lights, times its colour.
    pub ambient: Vec3,
    /// The file asked for transparency (glTF BLEND or MASK, transmission; OBJ `d` < 1): drawn
    /// opaque until transparent surfaces arrive, with a warning.
    pub transparent: bool,
}

impl Default for Material {
    /// Maya's default `lambert1`: grey 0.5, diffuse 0.8, no specular.
    fn default() -> Self {
        Self {
            name: "lambert1".into(),
            color: Vec3::splat(0.5),
            diffuse: 0.8,
            specular: Vec3::ZERO,
            metal: Vec3::ZERO,
            color_map: None,
            shininess: 20.0,
            emission: Vec3::ZERO,
            ambient: Vec3::ZERO,
            transparent: false,
        }
    }
}

/// A triangle mesh in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Its name in its file.
    pub name: String,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals, one per position (computed where the file has none).
    pub normals: Vec<Vec3>,
    /// Triangles as indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates, one per position, or none; (0, 0) is the colour map's first texel
    /// (glTF's convention: v grows down the image).
    pub uvs: Vec<Vec2>,
    /// Linear vertex colours that tint the material, one per position, or none (white).
    pub colors: Vec<Vec3>,
    /// Its material.
    pub material: Material,
    /// It blocks lights from other surfaces (Maya `castsShadows`, on).
    pub casts_shadows: bool,
    /// Other surfaces and fluids shadow it (Maya `receiveShadows`, on): off, every light reaches
    /// it unshadowed.
    pub receives_shadows: bool,
    /// The scene's lights (by index) that do not light it (light linking; none by default).
    pub unlit_by: Vec<usize>,
}

impl Mesh {
    /// A mesh from its parts, checked: every index names a position, normals (where given) are
    /// one per position, and positions are finite. Missing normals are the area-weighted mean of
    /// the faces around each vertex.
    pub fn new(
        name: String,
        positions: Vec<Vec3>,
        normals: Option<Vec<Vec3>>,
        triangles: Vec<[u32; 3]>,
        material: Material,
    ) -> Result<Self, String> {
        let n = positions.len();
        if let Some(bad) = positions.iter().position(|p| !p.is_finite()) {
            return Err(format!("mesh `{name}`: position {bad} is not finite"));
        }
        if let Some((i, t)) = triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= n))
        {
            return Err(format!(
                "mesh `{name}`: triangle {i} names vertex {} of {n}",
                t.iter().copied().max().unwrap_or(0)
            ));
        }
        let normals = match normals {
            Some(normals) if normals.len() == n => normals
                .into_iter()
                .map(|v| v.try_normalize().unwrap_or(Vec3::Z))
                .collect(),
            Some(normals) => {
                return Err(format!(
                    "mesh `{name}`: {} normals for {n} positions",
                    normals.len()
                ));
            }
            None => face_normals(&positions, &triangles),
        };
        Ok(Self::from_parts(
            name, positions, normals, triangles, material,
        ))
    }

    /// A mesh from parts already checked: no texture coordinates or vertex colours, casting and
    /// receiving shadows, lit by every light.
    pub(crate) fn from_parts(
        name: String,
        positions: Vec<Vec3>,
        normals: Vec<Vec3>,
        triangles: Vec<[u32; 3]>,
        material: Material,
    ) -> Self {
        Self {
            name,
            positions,
            normals,
            triangles,
            uvs: Vec::new(),
            colors: Vec::new(),
            material,
            casts_shadows: true,
            receives_shadows: true,
            unlit_by: Vec::new(),
        }
    }

    /// The mesh with texture coordinates, one per position (checked: the count and finite).
    pub fn with_uvs(mut self, uvs: Vec<Vec2>) -> Result<Self, String> {
        self.uvs = self.per_vertex(uvs, "texture coordinates", Vec2::is_finite)?;
        Ok(self)
    }

    /// The mesh with vertex colours, one per position (checked: the count and finite).
    pub fn with_colors(mut self, colors: Vec<Vec3>) -> Result<Self, String> {
        self.colors = self.per_vertex(colors, "vertex colours", Vec3::is_finite)?;
        Ok(self)
    }

    fn per_vertex<T: Copy>(
        &self,
        v: Vec<T>,
        what: &str,
        finite: fn(T) -> bool,
    ) -> Result<Vec<T>, String> {
        let n = self.positions.len();
        if v.len() != n {
            return Err(format!(
                "mesh `{}`: {} {what} for {n} positions",
                self.name,
                v.len()
            ));
        }
        if let Some(bad) = v.iter().position(|&x| !finite(x)) {
            return Err(format!("mesh `{}`: {what} {bad} is not finite", self.name));
        }
        Ok(v)
    }

    /// What tints the material at barycentrics (b1, b2) of triangle `t`: the interpolated vertex
    /// colour times the colour map at the interpolated texture coordinates (white without them).
    pub fn tint_at(&self, t: usize, b1: f32, b2: f32) -> Vec3 {
        let corners = self.triangles[t];
        let weights = [1.0 - b1 - b2, b1, b2];
        let mut tint = Vec3::ONE;
        if !self.colors.is_empty() {
            let [a, b, c] = corners.map(|i| self.colors[i as usize]);
            tint = a * weights[0] + b * weights[1] + c * weights[2];
        }
        if let Some(map) = &self.material.color_map {
            let uv = if self.uvs.is_empty() {
                Vec2::ZERO
            } else {
                let [a, b, c] = corners.map(|i| self.uvs[i as usize]);
                a * weights[0] + b * weights[1] + c * weights[2]
            };
            tint *= map.sample(uv);
        }
        tint
    }

    /// The mesh moved by `world_from_local` (normals by its inverse transpose).
    pub fn transformed(&self, world_from_local: DMat4) -> Self {
        let m = world_from_local.as_mat4();
        let normal = m.inverse().transpose();
        Self {
            positions: self
                .positions
                .iter()
                .map(|&p| m.transform_point3(p))
                .collect(),
            normals: self
                .normals
                .iter()
                .map(|&v| {
                    normal
                        .transform_vector3(v)
                        .try_normalize()
                        .unwrap_or(Vec3::Z)
                })
                .collect(),
            ..self.clone()
        }
    }

    /// The smallest box holding every vertex a triangle uses, or None without triangles.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        self.triangles
            .iter()
            .flatten()
            .map(|&i| self.positions[i as usize])
            .fold(None, |b, p| match b {
                None => Some((p, p)),
                Some((lo, hi)) => Some((lo.min(p), hi.max(p))),
            })
    }

    /// The interpolated unit normal of triangle `t` at barycentrics (b1, b2).
    pub fn normal_at(&self, t: usize, b1: f32, b2: f32) -> Vec3 {
        let [i0, i1, i2] = self.triangles[t].map(|i| self.normals[i as usize]);
        (i0 * (1.0 - b1 - b2) + i1 * b1 + i2 * b2)
            .try_normalize()
            .unwrap_or_else(|| self.face_normal(t))
    }

    /// Triangle `t`'s geometric unit normal (by its winding).
    pub fn face_normal(&self, t: usize) -> Vec3 {
        let [a, b, c] = self.triangles[t].map(|i| self.positions[i as usize]);
        (b - a).cross(c - a).try_normalize().unwrap_or(Vec3::Z)
    }
}

/// A sphere of `rings` × `segments` quads (two triangles each, the poles' fans included), smooth
/// normals: a mesh of 2·rings·segments triangles for tests and benchmarks.
pub fn uv_sphere(centre: Vec3, radius: f32, rings: u32, segments: u32, material: Material) -> Mesh {
    let (rings, segments) = (rings.max(2), segments.max(3));
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    for r in 0..=rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..=segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let n = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            positions.push(centre + radius * n);
            normals.push(n);
        }
    }
    let row = segments + 1;
    let mut triangles = Vec::new();
    for r in 0..rings {
        for s in 0..segments {
            let (a, b) = (r * row + s, r * row + s + 1);
            let (c, d) = (a + row, b + row);
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    Mesh::from_parts("sphere".into(), positions, normals, triangles, material)
}

/// An 8-bit RGBA image: sRGB-encoded colour and linear alpha (PNG's and glTF's convention), rows
/// from the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture {
    /// Where it came from (a file name, or a glTF image's name or index).
    pub name: String,
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// width · height texels, row by row from the top.
    pub texels: Vec<[u8; 4]>,
}

/// What a texture coordinate outside [0, 1] reads (glTF's sampler wrap modes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles (glTF's default).
    #[default]
    Repeat,
    /// The edge texel extends.
    Clamp,
    /// The image tiles, every other copy mirrored.
    Mirror,
}

/// A texture and how it is sampled: bilinear on the full-resolution image (or nearest, glTF's
/// NEAREST magnification filter), in linear colour — the same arithmetic on both renderers. No
/// mipmaps: a minified texture aliases until the pixel's samples average it **[choice]**.
#[derive(Clone, Debug, PartialEq)]
pub struct ColorMap {
    /// The image (shared between the materials that use it).
    pub texture: Arc<Texture>,
    /// Wrap along u and along v.
    pub wrap: [Wrap; 2],
    /// Nearest texel instead of bilinear.
    pub nearest: bool,
}

/// sRGB's transfer function undone: an 8-bit sRGB value as linear light (IEC 61966-2-1).
pub fn srgb_to_linear(v: u8) -> f32 {
    let c = f32::from(v) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Texel index `i` along an axis of `n` texels, wrapped.
fn wrap_index(i: i32, n: u32, wrap: Wrap) -> u32 {
    let n = n as i32;
    let i = match wrap {
        Wrap::Repeat => i.rem_euclid(n),
        Wrap::Clamp => i.clamp(0, n - 1),
        Wrap::Mirror => {
            let m = i.rem_euclid(2 * n);
            if m >= n { 2 * n - 1 - m } else { m }
        }
    };
    i as u32
}

impl ColorMap {
    /// The linear colour at texture coordinate `uv` (mirrored by shaders/surface.wgsl
    /// `sample_map`).
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        let t = &*self.texture;
        let texel = |x: i32, y: i32| {
            let x = wrap_index(x, t.width, self.wrap[0]);
            let y = wrap_index(y, t.height, self.wrap[1]);
            let [r, g, b, _] = t.texels[(y * t.width + x) as usize];
            Vec3::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b))
        };
        // texel space, saturated into i32's range (a huge or infinite coordinate)
        let x = (uv.x * t.width as f32).clamp(-1e9, 1e9);
        let y = (uv.y * t.height as f32).clamp(-1e9, 1e9);
        if self.nearest {
            return texel(x.floor() as i32, y.floor() as i32);
        }
        let (x, y) = (x - 0.5, y - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (x0, y0) = (x0 as i32, y0 as i32);
        let top = texel(x0, y0).lerp(texel(x0 + 1, y0), fx);
        let bottom = texel(x0, y0 + 1).lerp(texel(x0 + 1, y0 + 1), fx);
        top.lerp(bottom, fy)
    }
}

fn face_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut sum = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        // the cross product's length is twice the area: an area-weighted sum
        let n = (b - a).cross(c - a);
        for &i in t {
            sum[i as usize] += n;
        }
    }
    sum.into_iter()
        .map(|v| v.try_normalize().unwrap_or(Vec3::Z))
        .collect()
}

/// Where the ray `origin + t·dir` meets triangle (a, b, c), Möller–Trumbore, both faces: (t, b1,
/// b2) with the hit at a·(1 − b1 − b2) + b·b1 + c·b2, for t in (t_min, t_max).
pub fn intersect(
    [a, b, c]: [Vec3; 3],
    origin: Vec3,
    dir: Vec3,
    t_min: f32,
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let e1 = b - a;
    let e2 = c - a;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < f32::MIN_POSITIVE {
        return None;
    }
    let inv = 1.0 / det;
    let s = origin - a;
    let b1 = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let q = s.cross(e1);
    let b2 = dir.dot(q) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > t_min && t < t_max).then_some((t, b1, b2))
}

/// How far a shadow ray from a surface point starts along it (and stops short of the light):
/// 10⁻⁴ of the point's largest coordinate plus one, so the surface it leaves does not shadow
/// itself through rounding **[choice]**. Both renderers call a point shadowed by the meshes when
/// any triangle meets `point + t·to_light` for t in (bias, distance − bias).
pub fn shadow_bias(point: Vec3) -> f32 {
    1e-4 * (1.0 + point.abs().max_element())
}

/// Light arriving at a surface point: its radiance (colour · intensity · decay · cone, times the
/// fluids' transmittance toward the light) and the unit direction to it (None: an ambient
/// light, which has no direction).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceLight {
    /// Incident radiance.
    pub radiance: Vec3,
    /// Unit direction toward the light; None for an ambient light.
    pub to_light: Option<Vec3>,
}

/// The radiance a surface sends toward the eye (docs/shading.md §surfaces): emission, plus its
/// colour (times `tint`, Mesh::tint_at) times (its ambient colour + diffuse · Σ E·max(0, n·l) + diffuse · Σ ambient E), plus
/// (specular + metal · tint) · Σ E·max(0, n·h)^shininess over the lights in front of it. `normal` is turned to
/// face the eye (`to_eye`, unit): surfaces are two-sided **[choice]**.
pub fn shade(
    m: &Material,
    tint: Vec3,
    normal: Vec3,
    to_eye: Vec3,
    lights: impl IntoIterator<Item = SurfaceLight>,
) -> Vec3 {
    let n = if normal.dot(to_eye) < 0.0 {
        -normal
    } else {
        normal
    };
    let mut diffuse = m.ambient;
    let mut specular = Vec3::ZERO;
    for light in lights {
        match light.to_light {
            None => diffuse += light.radiance * m.diffuse,
            Some(l) => {
                let cos = n.dot(l);
                if cos <= 0.0 {
                    continue;
                }
                diffuse += light.radiance * (m.diffuse * cos);
                let h = (l + to_eye).normalize_or_zero();
                let spec = n.dot(h).max(0.0).powf(m.shininess.max(0.0));
                specular += light.radiance * spec;
            }
        }
    }
    m.emission + m.color * tint * diffuse + (m.specular + m.metal * tint) * specular
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ray_meets_a_triangle_where_its_barycentrics_say() {
        let tri = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let (t, b1, b2) = intersect(tri, Vec3::new(0.25, 0.5, 2.0), -Vec3::Z, 0.0, 10.0).unwrap();
        assert!((t - 2.0).abs() < 1e-6 && (b1 - 0.25).abs() < 1e-6 && (b2 - 0.5).abs() < 1e-6);
        // from behind too, and not past t_max or outside the edges
        assert!(intersect(tri, Vec3::new(0.25, 0.5, -2.0), Vec3::Z, 0.0, 10.0).is_some());
        assert!(intersect(tri, Vec3::new(0.25, 0.5, 2.0), -Vec3::Z, 0.0, 1.0).is_none());
        assert!(intersect(tri, Vec3::new(0.75, 0.5, 2.0), -Vec3::Z, 0.0, 10.0).is_none());
    }

    #[test]
    fn meshes_are_checked_and_get_normals() {
        let quad = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let m = Mesh::new(
            "q".into(),
            quad.clone(),
            None,
            vec![[0, 1, 2], [0, 2, 3]],
            Material::default(),
        )
        .unwrap();
        assert!(m.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6));
        let e =
            Mesh::new("q".into(), quad, None, vec![[0, 1, 7]], Material::default()).unwrap_err();
        assert!(e.contains("vertex 7 of 4"), "{e}");
    }

    #[test]
    fn lambert_and_blinn_phong() {
        let m = Material {
            color: Vec3::new(0.5, 0.25, 1.0),
            diffuse: 1.0,
            specular: Vec3::ONE,
            shininess: 10.0,
            ..Material::default()
        };
        let l = Vec3::new(0.0, 0.6, 0.8);
        let light = SurfaceLight {
            radiance: Vec3::splat(2.0),
            to_light: Some(l),
        };
        let out = shade(&m, Vec3::ONE, Vec3::Z, Vec3::Z, [light]);
        let h = (l + Vec3::Z).normalize();
        let expected = m.color * 2.0 * 0.8 + Vec3::splat(2.0 * h.z.powf(10.0));
        assert!((out - expected).length() < 1e-5, "{out} {expected}");
        // a light behind the surface adds nothing; the normal faces the eye
        let behind = SurfaceLight {
            radiance: Vec3::ONE,
            to_light: Some(-Vec3::Z),
        };
        assert_eq!(shade(&m, Vec3::ONE, Vec3::Z, Vec3::Z, [behind]), Vec3::ZERO);
        assert!((shade(&m, Vec3::ONE, -Vec3::Z, Vec3::Z, [light]) - out).length() < 1e-6);
    }

    #[test]
    fn colour_maps_filter_in_linear_light_and_wrap() {
        // 2×1: black | white (sRGB 255 = linear 1)
        let texture = Arc::new(Texture {
            name: "t".into(),
            width: 2,
            height: 1,
            texels: vec![[0, 0, 0, 255], [255, 255, 255, 255]],
        });
        let map = |wrap, nearest| ColorMap {
            texture: texture.clone(),
            wrap: [wrap, Wrap::Clamp],
            nearest,
        };
        let at = |m: &ColorMap, u: f32| m.sample(Vec2::new(u, 0.5)).x;
        let repeat = map(Wrap::Repeat, false);
        // texel centres are exact; halfway between them is the linear mean
        assert_eq!(at(&repeat, 0.25), 0.0);
        assert_eq!(at(&repeat, 0.75), 1.0);
        assert!((at(&repeat, 0.5) - 0.5).abs() < 1e-6);
        // repeat: u = 1 is halfway between the last texel and the first again
        assert!((at(&repeat, 1.0) - 0.5).abs() < 1e-6);
        assert_eq!(at(&repeat, 1.25), 0.0);
        let clamp = map(Wrap::Clamp, false);
        assert_eq!(at(&clamp, 1.0), 1.0);
        assert_eq!(at(&clamp, -3.0), 0.0);
        let mirror = map(Wrap::Mirror, false);
        assert_eq!(at(&mirror, 1.25), 1.0);
        assert_eq!(at(&mirror, 1.75), 0.0);
        let nearest = map(Wrap::Repeat, true);
        assert_eq!(at(&nearest, 0.49), 0.0);
        assert_eq!(at(&nearest, 0.51), 1.0);
        assert!(at(&repeat, f32::INFINITY).is_finite());
        // sRGB 128 is about 0.216 in linear light
        assert!((srgb_to_linear(128) - 0.2158605).abs() < 1e-6);
        assert_eq!(srgb_to_linear(0), 0.0);
    }
}
