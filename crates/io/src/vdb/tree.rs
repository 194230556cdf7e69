//! The sparse tree (`tree::Tree<RootNode<InternalNode<InternalNode<LeafNode>>>>`) and how it is
//! read: topology first, then, in a second pass, the leaf buffers.
//!
//! Topology:
//! - `i32` buffer count (1);
//! - root: background (full precision), `u32` tile count, `u32` child count, then per tile its
//!   origin (3 × `i32`), value (full precision) and active flag (1 byte), then per child its
//!   origin (3 × `i32`) and the child's topology;
//! - internal node of dimension `2^d`: child mask, value mask (`2^3d` bits each), the tile values
//!   as a compressed value array (see `compression`; before version 222 only the slots without a
//!   child are stored), then the children's topology in child-mask order;
//! - leaf: its value mask.
//!
//! Buffers, for every leaf in tree order (root children sorted by origin, x then y then z, then
//! child-mask order): the value mask again, (before version 222: origin and a buffer count,) then
//! the compressed voxel values.
//!
//! The node dimensions come from the grid type name (`Tree_float_5_4_3`: internal 32³, internal
//! 16³, leaf 8³). A child's origin is its parent's origin plus its slot's local coordinate times
//! the child's extent.

use glam::IVec3;

use super::compression::{COMPRESS_ZIP, VERSION_NODE_MASK_COMPRESSION, ValueReader};
use super::cursor::Cursor;
use super::error::ErrorKind;
use super::mask::Mask;
use super::values::{Codec, Value};

/// The log2 dimension of each node level, from the root's children down to the leaves.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Layout {
    log2: Vec<u32>,
}

impl Layout {
    /// The layout from type-name digits (`[5, 4, 3]`); `None` unless there are 1–4 levels of
    /// dimension 2¹–2⁷ spanning at most 2²⁰ voxels (which keeps tile extents and voxel counts
    /// well inside 64 bits).
    pub fn new(log2: Vec<u32>) -> Option<Self> {
        let ok = (1..=4).contains(&log2.len())
            && log2.iter().all(|d| (1..=7).contains(d))
            && log2.iter().sum::<u32>() <= 20;
        ok.then_some(Self { log2 })
    }

    /// Whether `level` holds leaves.
    pub fn is_leaf(&self, level: usize) -> bool {
        level + 1 >= self.log2.len()
    }

    /// The log2 dimension of nodes at `level`.
    pub fn node_log2(&self, level: usize) -> u32 {
        self.log2.get(level).copied().unwrap_or(0)
    }

    /// The log2 extent in voxels of a node at `level`.
    pub fn extent_log2(&self, level: usize) -> u32 {
        self.log2.iter().skip(level).sum()
    }

    /// Slots in a node at `level`.
    pub fn slots(&self, level: usize) -> usize {
        1 << (3 * self.node_log2(level))
    }

    /// The local coordinate of slot `n` of a node of log2 dimension `d`.
    pub fn local(n: usize, d: u32) -> IVec3 {
        let m = (1usize << d) - 1;
        IVec3::new(
            (n >> (2 * d)) as i32 & m as i32,
            ((n >> d) & m) as i32,
            (n & m) as i32,
        )
    }
}

/// A root tile: a constant value over a whole top-level node's extent.
#[derive(Clone, Debug)]
pub(crate) struct RootTile<T> {
    pub origin: IVec3,
    pub value: T,
    pub active: bool,
}

/// An internal node or a leaf.
#[derive(Clone, Debug)]
pub(crate) struct Node<T> {
    /// Index coordinate of the node's minimum corner.
    pub origin: IVec3,
    /// Depth below the root (0 = the root's children).
    pub level: usize,
    /// Active slots (voxels of a leaf, tiles of an internal node).
    pub value_mask: Mask,
    /// Slots holding a child (empty for a leaf).
    pub child_mask: Mask,
    /// One value per slot (for a leaf, filled by the buffer pass).
    pub values: Vec<T>,
    /// The children, in child-mask order.
    pub children: Vec<Node<T>>,
}

/// A whole tree.
#[derive(Clone, Debug)]
pub(crate) struct Tree<T> {
    pub layout: Layout,
    pub background: T,
    pub tiles: Vec<RootTile<T>>,
    /// The root's children, sorted by origin.
    pub children: Vec<Node<T>>,
}

/// How to read one grid's tree.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct TreeFormat {
    /// Node dimensions.
    pub layout: Layout,
    /// Value storage.
    pub codec: Codec,
    /// Values are 3-vectors.
    pub vector: bool,
    /// File format version.
    pub version: u32,
    /// The grid's compression flags.
    pub compression: u32,
}

/// Reads a tree, both passes, leaving `cur` after the last leaf buffer.
pub(crate) fn read_tree<T: Value>(
    cur: &mut Cursor<'_>,
    format: &TreeFormat,
) -> Result<Tree<T>, ErrorKind> {
    let (layout, codec) = (&format.layout, format.codec);
    let _buffer_count = cur.i32("tree buffer count")?;
    let background = codec.read_full::<T>(cur, "background value")?;
    let tile_count = cur.u32("root tile count")?;
    let child_count = cur.u32("root child count")?;

    let tile_bytes = 12 + 1 + codec.full_size::<T>() as u64;
    cur.ensure(
        u64::from(tile_count) * tile_bytes,
        &format!("{tile_count} root tiles"),
    )?;
    // A child is at least its origin and its masks.
    let masks = if layout.is_leaf(0) { 1 } else { 2 };
    let child_bytes = 12 + masks * layout.slots(0) as u64 / 8;
    cur.ensure(
        u64::from(child_count) * child_bytes,
        &format!("{child_count} root children"),
    )?;

    // Nodes are aligned to their extent; OpenVDB rounds origins down the same way.
    let align = !((1i32 << layout.extent_log2(0)) - 1);
    let mut tiles = Vec::new();
    for _ in 0..tile_count {
        let origin = IVec3::from_array(cur.ivec3("root tile origin")?) & align;
        let value = codec.read_full::<T>(cur, "root tile value")?;
        let active = cur.u8("root tile active flag")? != 0;
        tiles.push(RootTile {
            origin,
            value,
            active,
        });
    }

    let reader = TreeReader {
        layout,
        values: ValueReader {
            version: format.version,
            compression: format.compression,
            codec,
            background,
        },
    };
    let mut children = Vec::new();
    for _ in 0..child_count {
        let origin = IVec3::from_array(cur.ivec3("root child origin")?) & align;
        children.push(reader.topology(cur, origin, 0)?);
    }

    // The root keeps its children in a map ordered by origin, and writes buffers in that order.
    children.sort_by_key(|c| c.origin.to_array());
    for pair in children.windows(2) {
        if let [a, b] = pair
            && a.origin == b.origin
        {
            return Err(cur.corrupt(format!("two root children at origin {}", a.origin)));
        }
    }
    for child in &mut children {
        reader.buffers(cur, child)?;
    }
    Ok(Tree {
        layout: layout.clone(),
        background,
        tiles,
        children,
    })
}

struct TreeReader<'l, T> {
    layout: &'l Layout,
    values: ValueReader<T>,
}

impl<T: Value> TreeReader<'_, T> {
    /// Reads the topology of the node at `origin`, `level` below the root.
    fn topology(
        &self,
        cur: &mut Cursor<'_>,
        origin: IVec3,
        level: usize,
    ) -> Result<Node<T>, ErrorKind> {
        let slots = self.layout.slots(level);
        if self.layout.is_leaf(level) {
            let value_mask = Mask::read(cur, slots, "leaf value mask")?;
            return Ok(Node {
                origin,
                level,
                value_mask,
                child_mask: Mask::none(),
                values: Vec::new(),
                children: Vec::new(),
            });
        }
        let child_mask = Mask::read(cur, slots, "internal node child mask")?;
        let value_mask = Mask::read(cur, slots, "internal node value mask")?;
        let what = "internal node tile values";
        let values = if self.values.version < VERSION_NODE_MASK_COMPRESSION {
            // Only the slots without a child were written, in slot order.
            let stored = slots - child_mask.count_on();
            let mut compact = self
                .values
                .read_compressed(cur, stored, &value_mask, what)?
                .into_iter();
            (0..slots)
                .map(|n| {
                    if child_mask.is_on(n) {
                        self.values.background
                    } else {
                        compact.next().unwrap_or_default()
                    }
                })
                .collect()
        } else {
            self.values.read_compressed(cur, slots, &value_mask, what)?
        };
        let d = self.layout.node_log2(level);
        let child_log2 = self.layout.extent_log2(level + 1);
        let mut children = Vec::with_capacity(child_mask.count_on());
        for n in child_mask.iter_on() {
            // `origin` is aligned to this node's extent, so the sum stays within i32.
            let child_origin = origin.wrapping_add(Layout::local(n, d) << child_log2 as i32);
            children.push(self.topology(cur, child_origin, level + 1)?);
        }
        Ok(Node {
            origin,
            level,
            value_mask,
            child_mask,
            values,
            children,
        })
    }

    /// Reads the buffers of every leaf under `node`.
    fn buffers(&self, cur: &mut Cursor<'_>, node: &mut Node<T>) -> Result<(), ErrorKind> {
        if !self.layout.is_leaf(node.level) {
            return node
                .children
                .iter_mut()
                .try_for_each(|child| self.buffers(cur, child));
        }
        let slots = self.layout.slots(node.level);
        let mask = Mask::read(cur, slots, "leaf value mask (data section)")?;
        if mask != node.value_mask {
            return Err(cur.corrupt(format!(
                "leaf at {} has a value mask in its data that differs from its topology",
                node.origin
            )));
        }
        let mut buffer_count = 1;
        if self.values.version < VERSION_NODE_MASK_COMPRESSION {
            cur.take(12, "leaf origin")?;
            buffer_count = cur.u8("leaf buffer count")? as i8;
        }
        node.values = self
            .values
            .read_compressed(cur, slots, &node.value_mask, "leaf values")?;
        // Old files may carry auxiliary buffers: zip-compressed at most, never mask-compressed.
        for _ in 1..buffer_count {
            let compression = self.values.compression & COMPRESS_ZIP;
            self.values
                .read_data(cur, slots, compression, "auxiliary leaf buffer")?;
        }
        Ok(())
    }
}

impl<T: Value> Tree<T> {
    /// Visits every constant region: `tile(min corner, log2 extent, value, active)` for each root
    /// tile and each internal-node tile that is active or differs from the background (the
    /// others are indistinguishable from empty space), and `leaf(node)` for every leaf.
    pub fn visit<'t>(
        &'t self,
        mut tile: impl FnMut(IVec3, u32, T, bool),
        mut leaf: impl FnMut(&'t Node<T>),
    ) {
        let top = self.layout.extent_log2(0);
        for t in &self.tiles {
            tile(t.origin, top, t.value, t.active);
        }
        let mut stack: Vec<&'t Node<T>> = self.children.iter().rev().collect();
        while let Some(node) = stack.pop() {
            if self.layout.is_leaf(node.level) {
                leaf(node);
                continue;
            }
            let d = self.layout.node_log2(node.level);
            let child_log2 = self.layout.extent_log2(node.level + 1);
            for (n, &value) in node.values.iter().enumerate() {
                let active = node.value_mask.is_on(n);
                if (active || value != self.background) && !node.child_mask.is_on(n) {
                    let origin = node
                        .origin
                        .wrapping_add(Layout::local(n, d) << child_log2 as i32);
                    tile(origin, child_log2, value, active);
                }
            }
            stack.extend(node.children.iter().rev());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slot_order_is_z_fastest() {
        assert_eq!(Layout::local(1, 3), IVec3::new(0, 0, 1));
        assert_eq!(Layout::local(8, 3), IVec3::new(0, 1, 0));
        assert_eq!(Layout::local(64, 3), IVec3::new(1, 0, 0));
        assert_eq!(Layout::local(511, 3), IVec3::splat(7));
        let l = Layout::new(vec![5, 4, 3]).unwrap();
        assert_eq!(
            (
                l.extent_log2(0),
                l.extent_log2(1),
                l.extent_log2(2),
                l.extent_log2(3)
            ),
            (12, 7, 3, 0)
        );
        assert!(Layout::new(vec![8, 4, 3]).is_none() && Layout::new(vec![]).is_none());
    }
}
