//! The reference's ray–triangle hierarchy against one alternative, side by side in one run:
//! obvhs's compressed 8-wide BVH (CWBVH, what `nimbus_reference` walks) and obvhs's binary BVH
//! (BVH2, from the same builder), each with every triangle test done by
//! `nimbus_scene::mesh::intersect` as the reference does. Build time and primary rays per second
//! (an 800 × 600 grid of camera rays at the mesh) on UV spheres of 12,000 and 1,000,000 triangles
//! and, with NIMBUS_SHARED_DATA set, ../shared/data/mesh/obj/spot.obj.
//!
//!     cargo bench -p nimbus-reference --bench bvh

use glam::Vec3;
use nimbus_scene::mesh::{Mesh, intersect, uv_sphere};
use obvhs::ray::{Ray, RayHit};
use obvhs::triangle::Triangle;
use std::time::Instant;

fn triangles(mesh: &Mesh) -> Vec<Triangle> {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize].into());
            Triangle {
                v0: a,
                v1: b,
                v2: c,
            }
        })
        .collect()
}

/// 800 × 600 rays from a point in front of the mesh's box through a grid spanning it.
fn rays(mesh: &Mesh) -> Vec<(Vec3, Vec3)> {
    let (lo, hi) = mesh.bounds().unwrap();
    let centre = 0.5 * (lo + hi);
    let size = (hi - lo).max_element();
    let eye = centre + Vec3::new(0.3, 0.4, 2.0) * size;
    let forward = (centre - eye).normalize();
    let right = forward.cross(Vec3::Y).normalize();
    let up = right.cross(forward);
    let (w, h) = (800, 600);
    (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let u = (x as f32 + 0.5) / w as f32 - 0.5;
            let v = 0.5 - (y as f32 + 0.5) / h as f32;
            let d = (forward + 0.5 * (u * right * 4.0 / 3.0 + v * up)).normalize();
            (eye, d)
        })
        .collect()
}

fn corners(t: &Triangle) -> [Vec3; 3] {
    [t.v0, t.v1, t.v2].map(Vec3::from)
}

fn main() {
    let mut cases = vec![
        (
            "sphere 12k".to_string(),
            uv_sphere(Vec3::ZERO, 1.0, 60, 100, Default::default()),
        ),
        (
            "sphere 1M".to_string(),
            uv_sphere(Vec3::ZERO, 1.0, 500, 1000, Default::default()),
        ),
    ];
    if let Some(data) = std::env::var_os("NIMBUS_SHARED_DATA") {
        let path = std::path::Path::new(&data).join("mesh/obj/spot.obj");
        let loaded = nimbus_io::mesh::read(&path).unwrap_or_else(|e| panic!("{e}"));
        cases.push(("spot.obj".into(), loaded.meshes[0].clone()));
    }
    println!("| mesh | triangles | hierarchy | build | primary rays / s | hits |");
    println!("|---|---|---|---|---|---|");
    for (name, mesh) in &cases {
        let tris = triangles(mesh);
        let rays = rays(mesh);
        let params = obvhs::BvhBuildParams::medium_build();
        // CWBVH
        let start = Instant::now();
        let cw = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &tris,
            params,
            &mut std::time::Duration::default(),
        );
        let build = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let mut hits = 0usize;
        for &(o, d) in &rays {
            let mut hit = RayHit::none();
            let ray = Ray::new(o.into(), d.into(), 0.0, f32::INFINITY);
            if cw.ray_traverse(ray, &mut hit, |_, id| {
                let p = cw.primitive_indices[id] as usize;
                intersect(corners(&tris[p]), o, d, 0.0, f32::INFINITY)
                    .map_or(f32::INFINITY, |h| h.0)
            }) {
                hits += 1;
            }
        }
        let walk = start.elapsed().as_secs_f64();
        println!(
            "| {name} | {} | CWBVH (obvhs, nimbus's) | {:.1} ms | {:.2} M | {hits} |",
            tris.len(),
            build * 1e3,
            rays.len() as f64 / walk / 1e6
        );
        // BVH2
        let start = Instant::now();
        let b2 = obvhs::bvh2::builder::build_bvh2_from_tris(
            &tris,
            params,
            &mut std::time::Duration::default(),
        );
        let build = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let mut hits2 = 0usize;
        for &(o, d) in &rays {
            let mut hit = RayHit::none();
            let ray = Ray::new(o.into(), d.into(), 0.0, f32::INFINITY);
            if b2.ray_traverse(ray, &mut hit, |_, id| {
                let p = b2.primitive_indices[id] as usize;
                intersect(corners(&tris[p]), o, d, 0.0, f32::INFINITY)
                    .map_or(f32::INFINITY, |h| h.0)
            }) {
                hits2 += 1;
            }
        }
        let walk = start.elapsed().as_secs_f64();
        println!(
            "| {name} | {} | BVH2 (obvhs) | {:.1} ms | {:.2} M | {hits2} |",
            tris.len(),
            build * 1e3,
            rays.len() as f64 / walk / 1e6
        );
        assert_eq!(hits, hits2, "{name}: the two hierarchies disagree");
    }
}
