//! Surfaces: opaque triangle meshes, their materials, and the surface model both renderers follow
//! (docs/shading.md §surfaces). A mesh is held in world space, its transform applied when it is
//! resolved; the renderers intersect it with [`intersect`] and shade the hit with [`shade`].

use glam::{DMat4, Vec3};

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
    /// Specular colour (Maya `specularColor`; glTF mix(0.04, baseColor, metallic); OBJ `Ks`).
    pub specular: Vec3,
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
    /// Its material.
    pub material: Material,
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
        Ok(Self {
            name,
            positions,
            normals,
            triangles,
            material,
        })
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
    Mesh {
        name: "sphere".into(),
        positions,
        normals,
        triangles,
        material,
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
/// colour times (its ambient colour + diffuse · Σ E·max(0, n·l) + diffuse · Σ ambient E), plus
/// specular · Σ E·max(0, n·h)^shininess over the lights in front of it. `normal` is turned to
/// face the eye (`to_eye`, unit): surfaces are two-sided **[choice]**.
pub fn shade(
    m: &Material,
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
    m.emission + m.color * diffuse + m.specular * specular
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
        let out = shade(&m, Vec3::Z, Vec3::Z, [light]);
        let h = (l + Vec3::Z).normalize();
        let expected = m.color * 2.0 * 0.8 + Vec3::splat(2.0 * h.z.powf(10.0));
        assert!((out - expected).length() < 1e-5, "{out} {expected}");
        // a light behind the surface adds nothing; the normal faces the eye
        let behind = SurfaceLight {
            radiance: Vec3::ONE,
            to_light: Some(-Vec3::Z),
        };
        assert_eq!(shade(&m, Vec3::Z, Vec3::Z, [behind]), Vec3::ZERO);
        assert!((shade(&m, -Vec3::Z, Vec3::Z, [light]) - out).length() < 1e-6);
    }
}
