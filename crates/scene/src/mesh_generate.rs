//! Built-in meshes for examples and benchmarks (`[[mesh]] generator = "…"`): the paper's Table 1
//! scenes need a metal percolator on a table and a log pile under a fire. Each is built around
//! the origin in unit-ish sizes and placed by the `[[mesh]]`'s translate / rotate / scale.

use crate::mesh::{Material, Mesh};
use glam::Vec3;
use std::f32::consts::{PI, TAU};

/// What a `[[mesh]] generator` builds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshGenerator {
    /// A stovetop percolator of brushed metal, 0.5 wide and 1 tall, standing on y = 0: a lathed
    /// body, a spout and a handle, about 12,000 triangles.
    Percolator,
    /// Eight logs crossed in two layers, about 1 across, on y = 0: about 300 triangles.
    LogPile,
    /// A table 2 × 1.2, its top at y = 0 (legs below): 5 boxes.
    Table,
    /// The square y = 0 from −0.5 to 0.5: 2 triangles, facing up.
    Plane,
    /// The cube from −0.5 to 0.5: 12 triangles, flat faces.
    Box,
}

impl MeshGenerator {
    /// The mesh, with `material`.
    pub fn build(self, material: Material) -> Mesh {
        let mut b = Builder::default();
        match self {
            MeshGenerator::Percolator => percolator(&mut b),
            MeshGenerator::LogPile => log_pile(&mut b),
            MeshGenerator::Table => {
                b.cuboid(Vec3::new(-1.0, -0.06, -0.6), Vec3::new(1.0, 0.0, 0.6));
                for (x, z) in [(-0.9, -0.5), (0.9, -0.5), (-0.9, 0.5), (0.9, 0.5)] {
                    b.cuboid(
                        Vec3::new(x - 0.05, -1.0, z - 0.05),
                        Vec3::new(x + 0.05, -0.06, z + 0.05),
                    );
                }
            }
            MeshGenerator::Plane => {
                let p = [(-0.5, -0.5), (0.5, -0.5), (0.5, 0.5), (-0.5, 0.5)];
                let base = b.positions.len() as u32;
                for (x, z) in p {
                    b.vertex(Vec3::new(x, 0.0, z), Vec3::Y);
                }
                b.triangles.push([base, base + 2, base + 1]);
                b.triangles.push([base, base + 3, base + 2]);
            }
            MeshGenerator::Box => b.cuboid(Vec3::splat(-0.5), Vec3::splat(0.5)),
        }
        let name = format!("{self:?}").to_lowercase();
        Mesh::from_parts(name, b.positions, b.normals, b.triangles, material)
    }
}

#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.positions.push(p);
        self.normals.push(n.normalize_or(Vec3::Y));
        self.positions.len() as u32 - 1
    }

    /// A grid of `rows` × `columns` vertices from `at(i, j)` (position, normal), closed around
    /// the columns when `wrap`, as two triangles a cell.
    fn grid(&mut self, rows: u32, columns: u32, wrap: bool, at: impl Fn(u32, u32) -> (Vec3, Vec3)) {
        let base = self.positions.len() as u32;
        for i in 0..rows {
            for j in 0..columns {
                let (p, n) = at(i, j);
                self.vertex(p, n);
            }
        }
        let cells = if wrap { columns } else { columns - 1 };
        for i in 0..rows - 1 {
            for j in 0..cells {
                let j1 = (j + 1) % columns;
                let (a, b) = (base + i * columns + j, base + i * columns + j1);
                let (c, d) = (a + columns, b + columns);
                self.triangles.push([a, c, b]);
                self.triangles.push([b, c, d]);
            }
        }
    }

    /// The box from lo to hi, flat faces.
    fn cuboid(&mut self, lo: Vec3, hi: Vec3) {
        let corner = |i: u32| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        let faces = [
            ([0, 2, 3, 1], Vec3::NEG_Z),
            ([4, 5, 7, 6], Vec3::Z),
            ([0, 1, 5, 4], Vec3::NEG_Y),
            ([2, 6, 7, 3], Vec3::Y),
            ([0, 4, 6, 2], Vec3::NEG_X),
            ([1, 3, 7, 5], Vec3::X),
        ];
        for (f, n) in faces {
            let base = self.positions.len() as u32;
            for i in f {
                self.vertex(corner(i), n);
            }
            self.triangles.push([base, base + 1, base + 2]);
            self.triangles.push([base, base + 2, base + 3]);
        }
    }

    /// A tube along the polyline `path` (radius per point), `sides` around, ends open.
    fn tube(&mut self, path: &[(Vec3, f32)], sides: u32) {
        let frames: Vec<(Vec3, Vec3, Vec3)> = (0..path.len())
            .map(|i| {
                let prev = path[i.saturating_sub(1)].0;
                let next = path[(i + 1).min(path.len() - 1)].0;
                let t = (next - prev).normalize_or(Vec3::Y);
                let (u, v) = crate::light::basis(t);
                (t, u, v)
            })
            .collect();
        self.grid(path.len() as u32, sides, true, |i, j| {
            let (centre, r) = path[i as usize];
            let (_, u, v) = frames[i as usize];
            let a = TAU * j as f32 / sides as f32;
            let n = u * a.cos() + v * a.sin();
            (centre + n * r, n)
        });
    }

    /// A closed cylinder from `a` to `b` of radius `r`: `sides` around, flat caps.
    fn cylinder(&mut self, a: Vec3, b: Vec3, r: f32, sides: u32) {
        self.tube(&[(a, r), (b, r)], sides);
        let axis = (b - a).normalize_or(Vec3::Y);
        let (u, v) = crate::light::basis(axis);
        for (centre, n) in [(a, -axis), (b, axis)] {
            let mid = self.vertex(centre, n);
            let first = self.positions.len() as u32;
            for j in 0..sides {
                let t = TAU * j as f32 / sides as f32;
                self.vertex(centre + (u * t.cos() + v * t.sin()) * r, n);
            }
            for j in 0..sides {
                let (p, q) = (first + j, first + (j + 1) % sides);
                self.triangles
                    .push(if n == axis { [mid, p, q] } else { [mid, q, p] });
            }
        }
    }
}

/// The percolator: a lathed profile (radius, height) from the base's rim to the knob's tip.
fn percolator(b: &mut Builder) {
    // the profile, bottom to top: base, lower chamber, waist, upper chamber, lid, knob
    let keys: [(f32, f32); 12] = [
        (0.0, 0.0),
        (0.22, 0.0),
        (0.25, 0.05),
        (0.26, 0.35),
        (0.2, 0.45),
        (0.17, 0.5),
        (0.21, 0.58),
        (0.25, 0.85),
        (0.22, 0.92),
        (0.08, 0.96),
        (0.04, 1.0),
        (0.0, 1.02),
    ];
    // 64 profile points by arc length along the key polyline, 96 around: 12,096 triangles
    let (rows, sides) = (64u32, 96u32);
    let lengths: Vec<f32> = keys
        .windows(2)
        .map(|w| (w[1].0 - w[0].0).hypot(w[1].1 - w[0].1))
        .collect();
    let total: f32 = lengths.iter().sum();
    let profile: Vec<(f32, f32)> = (0..rows)
        .map(|i| {
            let mut s = total * i as f32 / (rows - 1) as f32;
            for (k, &l) in lengths.iter().enumerate() {
                if s <= l || k + 1 == lengths.len() {
                    let f = (s / l.max(1e-9)).clamp(0.0, 1.0);
                    let (a, c) = (keys[k], keys[k + 1]);
                    return (a.0 + (c.0 - a.0) * f, a.1 + (c.1 - a.1) * f);
                }
                s -= l;
            }
            keys[keys.len() - 1]
        })
        .collect();
    b.grid(rows, sides, true, |i, j| {
        let (r, y) = profile[i as usize];
        // the normal: the profile's tangent turned outward
        let (r0, y0) = profile[i.saturating_sub(1) as usize];
        let (r1, y1) = profile[(i + 1).min(rows - 1) as usize];
        let a = TAU * j as f32 / sides as f32;
        let (c, s) = (a.cos(), a.sin());
        let n2 = (y1 - y0, -(r1 - r0));
        (
            Vec3::new(r * c, y, r * s),
            Vec3::new(n2.0 * c, n2.1, n2.0 * s),
        )
    });
    // the spout: a tapering tube from the upper chamber out and up
    let spout: Vec<(Vec3, f32)> = (0..12)
        .map(|i| {
            let t = i as f32 / 11.0;
            let p = Vec3::new(0.2 + 0.16 * t, 0.62 + 0.2 * t + 0.06 * (t * PI).sin(), 0.0);
            (p, 0.045 - 0.02 * t)
        })
        .collect();
    b.tube(&spout, 16);
    // the handle: an arc of tube on the far side
    let handle: Vec<(Vec3, f32)> = (0..24)
        .map(|i| {
            let a = PI * (0.15 + 0.7 * i as f32 / 23.0);
            (
                Vec3::new(-0.25 - 0.14 * a.sin(), 0.72 - 0.22 * a.cos(), 0.0),
                0.025,
            )
        })
        .collect();
    b.tube(&handle, 12);
}

/// Eight logs, each a closed 10-sided cylinder: two layers crossed, a third pair on top.
fn log_pile(b: &mut Builder) {
    let r = 0.06;
    let logs = [
        (Vec3::new(-0.5, r, -0.2), Vec3::new(0.5, r, -0.2)),
        (Vec3::new(-0.5, r, 0.2), Vec3::new(0.5, r, 0.2)),
        (
            Vec3::new(-0.25, 3.0 * r, -0.5),
            Vec3::new(-0.25, 3.0 * r, 0.5),
        ),
        (
            Vec3::new(0.25, 3.0 * r, -0.5),
            Vec3::new(0.25, 3.0 * r, 0.5),
        ),
        (
            Vec3::new(-0.45, 5.0 * r, 0.0),
            Vec3::new(0.45, 5.0 * r, 0.05),
        ),
        (
            Vec3::new(-0.4, 5.0 * r, -0.35),
            Vec3::new(0.4, 5.0 * r, -0.3),
        ),
        (Vec3::new(-0.4, 5.0 * r, 0.35), Vec3::new(0.4, 5.0 * r, 0.3)),
        (Vec3::new(-0.1, 7.0 * r, -0.4), Vec3::new(0.1, 7.0 * r, 0.4)),
    ];
    for (a, c) in logs {
        b.cylinder(a, c, r, 10);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_meshes_have_their_sizes() {
        let count = |g: MeshGenerator| g.build(Material::default()).triangles.len();
        let percolator = count(MeshGenerator::Percolator);
        assert!((11_000..14_000).contains(&percolator), "{percolator}");
        let logs = count(MeshGenerator::LogPile);
        assert!((250..350).contains(&logs), "{logs}");
        assert_eq!(count(MeshGenerator::Box), 12);
        assert_eq!(count(MeshGenerator::Plane), 2);
        let p = MeshGenerator::Percolator.build(Material::default());
        let (lo, hi) = p.bounds().unwrap();
        assert!(lo.y.abs() < 1e-6 && (hi.y - 1.02).abs() < 0.05, "{lo} {hi}");
        // the lathe's normals point outward
        for (q, n) in p.positions.iter().zip(&p.normals).take(64 * 96) {
            let out = Vec3::new(q.x, 0.0, q.z);
            if out.length() > 0.05 && n.y.abs() < 0.9 {
                assert!(n.dot(out) > 0.0, "{q} {n}");
            }
        }
    }
}
