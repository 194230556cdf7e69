//! Dense conversion: sparse trees become x-fastest arrays over one shared index box.
//!
//! The box is the union of the grids' active boxes (voxels and tiles). Inside it every voxel
//! takes the value the tree stores there: a leaf voxel (active or not), a tile value, or the
//! background where the tree has nothing. A staggered (MAC) vector grid stores component `a` of
//! voxel `i` on the face at the min side of axis `a`; it is moved to voxel centres by averaging
//! each component with the one a voxel further along its axis, so one more voxel is read along
//! each axis.

use std::ops::Range;

use glam::{DMat4, I64Vec3, IVec3, UVec3};
use nimbus_scene::grid::{ScalarGrid, VectorGrid};

use super::error::ErrorKind;
use super::file::{AnyTree, GridClass, GridDescriptor, VdbFile};
use super::info::TreeStats;
use super::tree::{Node, Tree};
use super::values::Value;

/// Default cap on what dense loading may allocate, in `f32` values over all the grids loaded
/// together (a vector grid counts 3 per voxel): 2³⁰ values, 4 GiB.
pub const DEFAULT_MAX_DENSE_VOXELS: u64 = 1 << 30;

/// A dense grid of either kind.
#[derive(Clone, Debug, PartialEq)]
pub enum DenseGrid {
    /// A scalar grid.
    Scalar(ScalarGrid),
    /// A vector grid (staggered grids already moved to voxel centres).
    Vector(VectorGrid),
}

/// Several grids of one file made dense over one common index box.
#[derive(Clone, Debug)]
pub struct DenseSet {
    /// Index coordinate of dense voxel (0, 0, 0).
    pub index_min: IVec3,
    /// Voxels per axis.
    pub resolution: UVec3,
    /// The grids' common index-to-world transform (voxel centres at integer index coordinates).
    pub index_to_world: DMat4,
    /// The grids, in the order requested, by unique name.
    pub grids: Vec<(String, DenseGrid)>,
}

/// A grid selected for loading, with its tree read.
pub(crate) struct Prepared<'f> {
    pub desc: &'f GridDescriptor,
    pub tree: AnyTree,
    pub stats: TreeStats,
}

impl VdbFile {
    /// Loads the named grids (names or unique names) densely over the union of their active
    /// boxes. Refuses level sets, bool, point and other non-float grids, frustum transforms, and
    /// grids whose transforms differ; fails when no grid has an active voxel or the box exceeds
    /// `max_dense_voxels`.
    pub fn load_dense(&self, names: &[&str], max_dense_voxels: u64) -> super::Result<DenseSet> {
        let err = |kind| super::Error::new(&self.path, kind);
        let prepared = names
            .iter()
            .map(|n| self.prepare(n))
            .collect::<Result<Vec<_>, _>>()
            .map_err(err)?;
        self.densify(&prepared, max_dense_voxels).map_err(err)
    }

    /// Finds a grid, checks it is a renderable float grid and reads its tree.
    pub(crate) fn prepare(&self, name: &str) -> Result<Prepared<'_>, ErrorKind> {
        let desc = self.grid(name).ok_or_else(|| ErrorKind::NoSuchGrid {
            name: name.to_owned(),
            available: self.grid_names(),
        })?;
        let refuse = |what| ErrorKind::Refused {
            grid: desc.name.clone(),
            what,
        };
        if desc.class == GridClass::LevelSet {
            return Err(refuse("a level set"));
        }
        match &desc.value_type {
            super::ValueType::Bool => return Err(refuse("a boolean mask grid")),
            super::ValueType::Points => return Err(refuse("a point data grid")),
            _ => {}
        }
        if desc.index_to_world.is_none() {
            return Err(ErrorKind::Unsupported(format!(
                "grid `{}` has a frustum transform ({}); only linear transforms are read",
                desc.name, desc.map_type
            )));
        }
        let tree = self.read_tree(desc)?.ok_or_else(|| {
            ErrorKind::Unsupported(format!(
                "grid `{}` has the type `{}`, which is not read",
                desc.name, desc.type_name
            ))
        })?;
        let stats = tree.stats();
        Ok(Prepared { desc, tree, stats })
    }

    /// Makes prepared grids dense over the union of their active boxes.
    pub(crate) fn densify(
        &self,
        grids: &[Prepared<'_>],
        max_dense_voxels: u64,
    ) -> Result<DenseSet, ErrorKind> {
        let names = grids
            .iter()
            .map(|g| format!("`{}`", g.desc.name))
            .collect::<Vec<_>>()
            .join(", ");
        let first = grids
            .first()
            .ok_or_else(|| ErrorKind::NoRoleGrid(self.grid_names()))?;
        let index_to_world = first.desc.index_to_world.unwrap_or_default();
        for g in grids {
            let m = g.desc.index_to_world.unwrap_or_default();
            let scale = index_to_world
                .abs()
                .to_cols_array()
                .iter()
                .fold(1.0f64, |a, &b| a.max(b));
            if !m.abs_diff_eq(index_to_world, 1e-9 * scale) {
                return Err(ErrorKind::TransformMismatch(
                    first.desc.name.clone(),
                    g.desc.name.clone(),
                ));
            }
        }
        let (lo, hi) = grids
            .iter()
            .filter_map(|g| g.stats.bounds)
            .reduce(|(a, b), (c, d)| (a.min(c), b.max(d)))
            .ok_or_else(|| ErrorKind::NoActiveVoxels(names.clone()))?;
        let dims = (hi.as_i64vec3() - lo.as_i64vec3() + 1).as_u64vec3();
        let voxels = u128::from(dims.x) * u128::from(dims.y) * u128::from(dims.z);
        // every grid of the set is allocated over the whole box
        let components: u128 = grids
            .iter()
            .map(|g| if g.desc.value_type.is_vector() { 3 } else { 1 })
            .sum();
        if voxels * components.max(1) > u128::from(max_dense_voxels) {
            return Err(ErrorKind::TooLarge {
                grids: names,
                min: lo.to_array(),
                max: hi.to_array(),
                limit: max_dense_voxels,
            });
        }
        // Each axis is at most 2³² voxels and the product fits the limit, so these are exact.
        let resolution = dims.as_uvec3();
        let boxed = DenseBox {
            min: lo.as_i64vec3(),
            dims: dims.as_usizevec3().to_array(),
        };
        let oom = |bytes_per_voxel: u64| ErrorKind::OutOfMemory {
            grids: names.clone(),
            bytes: u64::try_from(voxels)
                .unwrap_or(u64::MAX)
                .saturating_mul(bytes_per_voxel),
        };
        let mut out = Vec::with_capacity(grids.len());
        for g in grids {
            let dense = match &g.tree {
                AnyTree::Scalar(t) => {
                    let data = boxed.fill(t).ok_or_else(|| oom(4))?;
                    DenseGrid::Scalar(
                        ScalarGrid::new(resolution, data)
                            .map_err(|e| ErrorKind::Corrupt(e.to_string()))?,
                    )
                }
                AnyTree::Vector(t) => {
                    let data = if g.desc.class == GridClass::Staggered {
                        boxed.fill_unstaggered(t).ok_or_else(|| oom(24))?
                    } else {
                        boxed.fill(t).ok_or_else(|| oom(12))?
                    };
                    DenseGrid::Vector(
                        VectorGrid::new(resolution, data)
                            .map_err(|e| ErrorKind::Corrupt(e.to_string()))?,
                    )
                }
            };
            out.push((g.desc.unique_name.clone(), dense));
        }
        Ok(DenseSet {
            index_min: lo,
            resolution,
            index_to_world,
            grids: out,
        })
    }
}

/// An index box: minimum corner and voxels per axis.
struct DenseBox {
    min: I64Vec3,
    dims: [usize; 3],
}

impl DenseBox {
    /// The voxels of the box covered by the cube at `origin` of side `2^log2`, as ranges of dense
    /// indices per axis; `None` where they do not meet.
    fn clip(&self, origin: IVec3, log2: u32) -> Option<[Range<usize>; 3]> {
        let lo = (origin.as_i64vec3() - self.min).to_array();
        let side = 1i64 << log2;
        let axis = |lo: i64, n: usize| {
            let n = n as i64;
            let (l, h) = (lo.clamp(0, n), (lo + side).clamp(0, n));
            (l < h).then_some(l as usize..h as usize)
        };
        let [x, y, z] = lo;
        let [nx, ny, nz] = self.dims;
        Some([axis(x, nx)?, axis(y, ny)?, axis(z, nz)?])
    }

    /// An array for the box filled from `tree`; `None` if it cannot be allocated.
    fn fill<T: Value>(&self, tree: &Tree<T>) -> Option<Vec<T>> {
        let [nx, ny, nz] = self.dims;
        let n = nx.checked_mul(ny)?.checked_mul(nz)?;
        let mut data = Vec::new();
        data.try_reserve_exact(n).ok()?;
        data.resize(n, tree.background);
        // Tiles and leaves never overlap, so they can be painted in any order.
        let mut leaves = Vec::new();
        tree.visit(
            |origin, log2, value, _| {
                if let Some([xs, ys, zs]) = self.clip(origin, log2) {
                    for z in zs {
                        for y in ys.clone() {
                            let row = (z * ny + y) * nx;
                            if let Some(r) = data.get_mut(row + xs.start..row + xs.end) {
                                r.fill(value);
                            }
                        }
                    }
                }
            },
            |leaf| leaves.push(leaf),
        );
        for leaf in leaves {
            self.paint_leaf(&mut data, leaf, tree.layout.node_log2(leaf.level));
        }
        Some(data)
    }

    /// Copies a leaf's voxels (z fastest) into the box (x fastest).
    fn paint_leaf<T: Value>(&self, data: &mut [T], leaf: &Node<T>, d: u32) {
        let Some([xs, ys, zs]) = self.clip(leaf.origin, d) else {
            return;
        };
        let [nx, ny, _] = self.dims;
        // Dense index i is leaf-local coordinate i + shift along each axis; `clip` keeps the
        // local coordinates within 0..2^d.
        let [sx, sy, sz] = (self.min - leaf.origin.as_i64vec3()).to_array();
        let local = |i: usize, s: i64| (i as i64 + s) as usize;
        for z in zs {
            for y in ys.clone() {
                let row = (z * ny + y) * nx;
                for x in xs.clone() {
                    let slot = (local(x, sx) << (2 * d)) | (local(y, sy) << d) | local(z, sz);
                    if let (Some(dst), Some(&v)) = (data.get_mut(row + x), leaf.values.get(slot)) {
                        *dst = v;
                    }
                }
            }
        }
    }

    /// A staggered vector grid moved to voxel centres: component a of voxel i is the mean of the
    /// faces at i and i + 1 along axis a.
    fn fill_unstaggered(&self, tree: &Tree<[f32; 3]>) -> Option<Vec<[f32; 3]>> {
        let [nx, ny, nz] = self.dims;
        let wide = DenseBox {
            min: self.min,
            dims: [nx + 1, ny + 1, nz + 1],
        };
        let faces = wide.fill(tree)?;
        let at = |x: usize, y: usize, z: usize| {
            faces
                .get((z * (ny + 1) + y) * (nx + 1) + x)
                .copied()
                .unwrap_or_default()
        };
        let mut out = Vec::new();
        out.try_reserve_exact(nx.checked_mul(ny)?.checked_mul(nz)?)
            .ok()?;
        for z in 0..nz {
            for y in 0..ny {
                for x in 0..nx {
                    let [cx, cy, cz] = at(x, y, z);
                    out.push([
                        0.5 * (cx + at(x + 1, y, z)[0]),
                        0.5 * (cy + at(x, y + 1, z)[1]),
                        0.5 * (cz + at(x, y, z + 1)[2]),
                    ]);
                }
            }
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vdb::mask::Mask;
    use crate::vdb::tree::{Layout, RootTile};

    #[test]
    fn leaves_and_tiles_fill_a_box() {
        let layout = Layout::new(vec![3]).unwrap(); // the root holds 8³ leaves directly
        let mut values = vec![0.0f32; 512];
        values[1] = 5.0; // leaf-local (0, 0, 1)
        values[64] = 7.0; // leaf-local (1, 0, 0)
        let bits = vec![0u8; 64];
        let leaf = Node {
            origin: IVec3::ZERO,
            level: 0,
            value_mask: Mask::read(
                &mut crate::vdb::cursor::Cursor::at(&bits, 0, "t").unwrap(),
                512,
                "m",
            )
            .unwrap(),
            child_mask: Mask::none(),
            values,
            children: vec![],
        };
        let tree = Tree {
            layout,
            background: -1.0,
            tiles: vec![RootTile {
                origin: IVec3::new(8, 0, 0),
                value: 3.0,
                active: true,
            }],
            children: vec![leaf],
        };
        let b = DenseBox {
            min: I64Vec3::new(0, 0, 0),
            dims: [10, 1, 2],
        };
        let d = b.fill(&tree).unwrap();
        assert_eq!(d[1], 7.0); // x = 1
        assert_eq!(d[10], 5.0); // z = 1
        assert_eq!(d[8], 3.0); // the tile
        assert_eq!(d[0], 0.0);
        let b = DenseBox {
            min: I64Vec3::new(-1, 0, 0),
            dims: [1, 1, 1],
        };
        assert_eq!(b.fill(&tree).unwrap(), vec![-1.0]); // background outside both
    }
}
