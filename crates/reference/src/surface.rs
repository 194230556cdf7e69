//! The scene's meshes as the reference sees them: every triangle in one BVH (obvhs's compressed
//! wide BVH), exact ray–triangle hits (nimbus_scene::mesh::intersect), the interpolated normal.

use glam::Vec3;
use nimbus_scene::mesh::{Mesh, intersect};
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;

/// Where a ray meets a surface.
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f32,
    /// Which mesh.
    pub mesh: usize,
    /// Its unit shading normal there (not yet turned toward the ray).
    pub normal: Vec3,
    /// What tints its material there (vertex colour × colour map; Mesh::tint_at).
    pub tint: Vec3,
}

/// Every triangle of a scene, ready for rays.
pub struct Surfaces<'a> {
    meshes: &'a [Mesh],
    /// (mesh, triangle) of each BVH primitive.
    primitives: Vec<(u32, u32)>,
    triangles: Vec<Triangle>,
    bvh: CwBvh,
    /// Whether any mesh casts shadows.
    casts: bool,
}

impl<'a> Surfaces<'a> {
    /// The BVH of `meshes`' triangles; None without any.
    pub fn new(meshes: &'a [Mesh]) -> Option<Self> {
        let mut primitives = Vec::new();
        let mut triangles = Vec::new();
        for (m, mesh) in meshes.iter().enumerate() {
            for (t, tri) in mesh.triangles.iter().enumerate() {
                let [a, b, c] = tri.map(|i| mesh.positions[i as usize].into());
                primitives.push((m as u32, t as u32));
                triangles.push(Triangle {
                    v0: a,
                    v1: b,
                    v2: c,
                });
            }
        }
        if triangles.is_empty() {
            return None;
        }
        let bvh = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &triangles,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        Some(Self {
            meshes,
            primitives,
            triangles,
            bvh,
            casts: meshes
                .iter()
                .any(|m| m.casts_shadows && !m.triangles.is_empty()),
        })
    }

    fn corners(&self, primitive: usize) -> [Vec3; 3] {
        let t = &self.triangles[primitive];
        [t.v0, t.v1, t.v2].map(Vec3::from)
    }

    /// The nearest surface along `origin + t·dir` for t in (0, t_max).
    pub fn hit(&self, origin: Vec3, dir: Vec3, t_max: f32) -> Option<Hit> {
        let ray = Ray::new(origin.into(), dir.into(), 0.0, t_max);
        let mut hit = RayHit::none();
        let found = self.bvh.ray_traverse(ray, &mut hit, |_, id| {
            self.distance(self.bvh.primitive_indices[id] as usize, origin, dir, t_max)
        });
        if !found {
            return None;
        }
        let p = self.bvh.primitive_indices[hit.primitive_id as usize] as usize;
        let (t, b1, b2) = intersect(self.corners(p), origin, dir, 0.0, t_max)?;
        let (mesh, triangle) = self.primitives[p];
        let m = &self.meshes[mesh as usize];
        Some(Hit {
            t,
            mesh: mesh as usize,
            normal: m.normal_at(triangle as usize, b1, b2),
            tint: m.tint_at(triangle as usize, b1, b2),
        })
    }

    /// Where the ray meets primitive `p`, or infinity.
    fn distance(&self, p: usize, origin: Vec3, dir: Vec3, t_max: f32) -> f32 {
        intersect(self.corners(p), origin, dir, 0.0, t_max).map_or(f32::INFINITY, |h| h.0)
    }

    /// Whether a mesh that casts shadows stands between surface point `point` and a light
    /// `distance` away along unit `to_light` (mesh::shadow_bias says where the ray starts and
    /// stops): the walk ends at the first such triangle.
    pub fn occluded(&self, point: Vec3, to_light: Vec3, distance: f32) -> bool {
        let bias = nimbus_scene::mesh::shadow_bias(point);
        let reach = distance - 2.0 * bias;
        if reach.is_nan() || reach <= 0.0 {
            return false;
        }
        let origin = point + to_light * bias;
        let ray = Ray::new(origin.into(), to_light.into(), 0.0, reach);
        !self.bvh.ray_traverse_miss(ray, |_, id| {
            let p = self.bvh.primitive_indices[id] as usize;
            if !self.meshes[self.primitives[p].0 as usize].casts_shadows {
                return f32::INFINITY;
            }
            self.distance(p, origin, to_light, reach)
        })
    }

    /// Whether any of the meshes casts shadows.
    pub fn any_casts(&self) -> bool {
        self.casts
    }

    /// The meshes.
    pub fn meshes(&self) -> &[Mesh] {
        self.meshes
    }
}
