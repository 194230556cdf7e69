//! Per-grid summaries, as `vdb_print` gives them: active voxel and tile counts, the active
//! bounding box and the range of active values.
//!
//! A tile counts as `extent³` active voxels and widens the box by its whole extent, as OpenVDB's
//! `activeVoxelCount` and `evalActiveVoxelBoundingBox` do.

use glam::{DMat4, DVec3, I64Vec3, IVec3};

use super::error::ErrorKind;
use super::file::{AnyTree, GridClass, GridDescriptor, ValueType, VdbFile};
use super::metadata::MetaValue;
use super::tree::{Layout, Tree};
use super::values::Value;

/// A summary of one grid.
#[derive(Clone, Debug)]
pub struct GridInfo {
    /// The grid's name.
    pub name: String,
    /// The name as stored, unique within the file.
    pub unique_name: String,
    /// What the voxels hold.
    pub value_type: ValueType,
    /// Grid class.
    pub class: GridClass,
    /// Compression flags: 0x1 zip, 0x2 active mask, 0x4 blosc.
    pub compression: u32,
    /// The transform's map type.
    pub map_type: String,
    /// Index-to-world transform; `None` for frustum transforms.
    pub index_to_world: Option<DMat4>,
    /// World-space size of a voxel along each index axis; `None` for frustum transforms.
    pub voxel_size: Option<DVec3>,
    /// Background value (1 or 3 components); `None` where the tree was not read.
    pub background: Option<Vec<f32>>,
    /// Active voxels, tiles included; `None` where the tree was not read (bool, point and other
    /// value types, frustum transforms).
    pub active_voxels: Option<u64>,
    /// Active tiles at all levels.
    pub active_tiles: Option<u64>,
    /// Leaf nodes.
    pub leaf_nodes: Option<u64>,
    /// Index-space bounding box (inclusive) of the active voxels and tiles; `None` when there are
    /// none or the tree was not read.
    pub active_bounds: Option<(IVec3, IVec3)>,
    /// Smallest and largest active value (vector length for vector grids).
    pub value_range: Option<(f32, f32)>,
    /// Grid metadata.
    pub metadata: Vec<(String, MetaValue)>,
}

/// Counts and extents of a tree's active values.
#[derive(Clone, Debug, Default)]
pub(crate) struct TreeStats {
    pub active_voxels: u64,
    pub active_tiles: u64,
    pub leaf_nodes: u64,
    pub bounds: Option<(IVec3, IVec3)>,
    pub range: Option<(f32, f32)>,
}

impl TreeStats {
    fn add_box(&mut self, lo: I64Vec3, hi: I64Vec3) {
        // Every node and voxel coordinate is an i32, so the casts are exact.
        let (lo, hi) = (lo.as_ivec3(), hi.as_ivec3());
        self.bounds = Some(match self.bounds {
            Some((a, b)) => (a.min(lo), b.max(hi)),
            None => (lo, hi),
        });
    }

    fn add_value(&mut self, v: f32) {
        if v.is_nan() {
            return;
        }
        self.range = Some(match self.range {
            Some((a, b)) => (a.min(v), b.max(v)),
            None => (v, v),
        });
    }
}

/// The active counts, box and value range of a tree.
pub(crate) fn tree_stats<T: Value>(tree: &Tree<T>) -> TreeStats {
    let mut s = TreeStats::default();
    let mut leaves = 0u64;
    let mut leaf_stats = TreeStats::default();
    tree.visit(
        |origin, log2, value, active| {
            if active {
                let lo = origin.as_i64vec3();
                s.active_tiles += 1;
                s.active_voxels = s.active_voxels.saturating_add(1u64 << (3 * log2));
                s.add_box(lo, lo + I64Vec3::splat((1i64 << log2) - 1));
                s.add_value(value.magnitude());
            }
        },
        |leaf| {
            leaves += 1;
            let d = tree.layout.node_log2(leaf.level);
            for n in leaf.value_mask.iter_on() {
                let p = (leaf.origin + Layout::local(n, d)).as_i64vec3();
                leaf_stats.active_voxels += 1;
                leaf_stats.add_box(p, p);
                if let Some(v) = leaf.values.get(n) {
                    leaf_stats.add_value(v.magnitude());
                }
            }
        },
    );
    s.leaf_nodes = leaves;
    s.active_voxels = s.active_voxels.saturating_add(leaf_stats.active_voxels);
    if let Some((lo, hi)) = leaf_stats.bounds {
        s.add_box(lo.as_i64vec3(), hi.as_i64vec3());
    }
    if let Some((lo, hi)) = leaf_stats.range {
        s.add_value(lo);
        s.add_value(hi);
    }
    s
}

impl AnyTree {
    pub(crate) fn stats(&self) -> TreeStats {
        match self {
            Self::Scalar(t) => tree_stats(t),
            Self::Vector(t) => tree_stats(t),
        }
    }

    fn background(&self) -> Vec<f32> {
        match self {
            Self::Scalar(t) => vec![t.background],
            Self::Vector(t) => t.background.to_vec(),
        }
    }
}

impl VdbFile {
    /// Summaries of every grid, reading the trees of the value types this reader handles
    /// (level sets included) to count their active voxels.
    pub fn info(&self) -> super::Result<Vec<GridInfo>> {
        self.grids
            .iter()
            .map(|g| {
                self.grid_info(g)
                    .map_err(|kind| super::Error::new(&self.path, kind))
            })
            .collect()
    }

    fn grid_info(&self, g: &GridDescriptor) -> Result<GridInfo, ErrorKind> {
        let tree = self.read_tree(g)?;
        let stats = tree.as_ref().map(AnyTree::stats);
        Ok(GridInfo {
            name: g.name.clone(),
            unique_name: g.unique_name.clone(),
            value_type: g.value_type.clone(),
            class: g.class,
            compression: g.compression,
            map_type: g.map_type.clone(),
            index_to_world: g.index_to_world,
            voxel_size: g.voxel_size(),
            background: tree.as_ref().map(AnyTree::background),
            active_voxels: stats.as_ref().map(|s| s.active_voxels),
            active_tiles: stats.as_ref().map(|s| s.active_tiles),
            leaf_nodes: stats.as_ref().map(|s| s.leaf_nodes),
            active_bounds: stats.as_ref().and_then(|s| s.bounds),
            value_range: stats.as_ref().and_then(|s| s.range),
            metadata: g.metadata.clone(),
        })
    }
}
