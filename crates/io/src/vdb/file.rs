//! The file header and the grid descriptors (`io::File`, `io::GridDescriptor`).
//!
//! Layout:
//! - `i64` magic `0x56444220` ("VDB "), `u32` file version, `u32` library major and minor,
//!   `u8` "has grid offsets", (versions 220–221: `u8` zip flag for the whole file), 36 ASCII bytes
//!   of UUID, the file metadata map, `i32` grid count;
//! - per grid: unique name (a duplicate name gets a `"\x1e"` + number suffix), grid type (e.g.
//!   `Tree_float_5_4_3`, with `_HalfFloat` appended when values are stored as binary16), instance
//!   parent name (empty unless the grid shares another grid's tree), then `i64` offsets of the
//!   grid, of its leaf buffers and of its end;
//! - at the grid offset: `u32` compression flags (version ≥ 222), the grid metadata map, the
//!   transform, then (unless it is an instance) the tree, read in `tree`.
//!
//! With grid offsets the next descriptor starts at the grid's end offset; without them (files
//! written to a stream) the tree has to be read to find its end.

use std::path::PathBuf;

use glam::{DMat4, DVec3};

use super::compression::{COMPRESS_ACTIVE_MASK, COMPRESS_ZIP, VERSION_NODE_MASK_COMPRESSION};
use super::cursor::Cursor;
use super::error::ErrorKind;
use super::metadata::{self, MetaValue, read_meta_map};
use super::transform::{FRUSTUM_MAP, read_transform, voxel_size};
use super::tree::{Layout, Tree, TreeFormat, read_tree};
use super::values::{Codec, Precision};

const MAGIC: u64 = 0x5644_4220;
/// Oldest and newest file format versions read.
const VERSIONS: std::ops::RangeInclusive<u32> = 220..=224;
const HALF_SUFFIX: &str = "_HalfFloat";
const NAME_SUFFIX_SEPARATOR: char = '\u{1e}';

/// An opened OpenVDB file: its header and grid descriptors, with the bytes kept for reading trees.
#[derive(Clone)]
pub struct VdbFile {
    /// The file, as given (used in error messages).
    pub path: PathBuf,
    /// File format version (220–224).
    pub file_version: u32,
    /// Version (major, minor) of the OpenVDB library that wrote the file.
    pub library_version: (u32, u32),
    /// The file's UUID.
    pub uuid: String,
    /// File-level metadata (e.g. `creator`).
    pub metadata: Vec<(String, MetaValue)>,
    /// The grids, in file order.
    pub grids: Vec<GridDescriptor>,
    pub(crate) data: Vec<u8>,
}

/// What a grid's voxels hold.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ValueType {
    /// `float`.
    Float,
    /// `double` (read as `f32`).
    Double,
    /// `float` or `double` stored as binary16 (read as `f32`).
    Half,
    /// `vec3s`.
    Vec3Float,
    /// `vec3d` (read as `[f32; 3]`).
    Vec3Double,
    /// `vec3s` or `vec3d` stored as binary16 (read as `[f32; 3]`).
    Vec3Half,
    /// `bool` or `mask` (a mask grid).
    Bool,
    /// Point data or point index grids (`ptdataidx32`, `ptidx32`, ...).
    Points,
    /// Anything else (`int32`, `vec3i`, `string`, ...), or a tree configuration this reader does
    /// not handle: the grid type as written.
    Other(String),
}

impl ValueType {
    /// Whether values are 3-vectors.
    pub fn is_vector(&self) -> bool {
        matches!(self, Self::Vec3Float | Self::Vec3Double | Self::Vec3Half)
    }

    /// A short name for messages: "scalar", "vec3", "bool", "point" or "other".
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Float | Self::Double | Self::Half => "scalar",
            Self::Vec3Float | Self::Vec3Double | Self::Vec3Half => "vec3",
            Self::Bool => "bool",
            Self::Points => "point",
            Self::Other(_) => "other",
        }
    }
}

/// The grid class (grid metadata `class`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GridClass {
    /// `fog volume`: densities, temperatures, ...
    FogVolume,
    /// `level set`: a narrow-band signed distance field.
    LevelSet,
    /// `staggered`: a vector grid on cell faces (MAC), component i at the min face of axis i.
    Staggered,
    /// `unknown`, absent, or anything else.
    #[default]
    Unknown,
}

impl GridClass {
    fn from_metadata(meta: &[(String, MetaValue)]) -> Self {
        match metadata::find(meta, "class") {
            Some(MetaValue::String(s)) => match s.to_ascii_lowercase().as_str() {
                "fog volume" => Self::FogVolume,
                "level set" => Self::LevelSet,
                "staggered" => Self::Staggered,
                _ => Self::Unknown,
            },
            _ => Self::Unknown,
        }
    }
}

/// One grid's descriptor and header (everything but its tree).
#[derive(Clone, Debug)]
pub struct GridDescriptor {
    /// The grid's name (without the suffix OpenVDB adds to duplicate names).
    pub name: String,
    /// The name as stored, unique within the file.
    pub unique_name: String,
    /// The grid type as stored, e.g. `Tree_float_5_4_3_HalfFloat`.
    pub type_name: String,
    /// What the voxels hold.
    pub value_type: ValueType,
    /// Grid class from the metadata.
    pub class: GridClass,
    /// Compression flags: 0x1 zip, 0x2 active mask, 0x4 blosc.
    pub compression: u32,
    /// The unique name of the grid whose tree this one shares, for instanced grids.
    pub instance_parent: Option<String>,
    /// Grid metadata.
    pub metadata: Vec<(String, MetaValue)>,
    /// The transform's map type, e.g. `ScaleTranslateMap`.
    pub map_type: String,
    /// Index-to-world transform (voxel centres at integer index coordinates); `None` for a
    /// frustum transform, which this reader does not use.
    pub index_to_world: Option<DMat4>,
    /// Byte offset of the tree in the file (for diagnostics).
    pub tree_offset: u64,
    /// Where the grid's data ends (the next descriptor starts).
    pub(crate) end_offset: u64,
    pub(crate) format: Option<TreeFormat>,
}

impl GridDescriptor {
    /// World-space voxel size along each index axis, for linear transforms.
    pub fn voxel_size(&self) -> Option<DVec3> {
        self.index_to_world.as_ref().map(voxel_size)
    }
}

/// A tree of either value kind.
pub(crate) enum AnyTree {
    Scalar(Tree<f32>),
    Vector(Tree<[f32; 3]>),
}

/// Reads the tree at `cur` in the given format.
pub(crate) fn read_any_tree(cur: &mut Cursor<'_>, f: &TreeFormat) -> Result<AnyTree, ErrorKind> {
    Ok(if f.vector {
        AnyTree::Vector(read_tree(cur, f)?)
    } else {
        AnyTree::Scalar(read_tree(cur, f)?)
    })
}

/// Parses the header and every grid descriptor of a file held in memory.
pub(crate) fn parse(path: PathBuf, data: Vec<u8>) -> Result<VdbFile, ErrorKind> {
    let mut cur = Cursor::at(&data, 0, "file header")?;
    let magic = cur.u64("magic number")?;
    if magic != MAGIC {
        return Err(ErrorKind::NotVdb(magic));
    }
    let file_version = cur.u32("file version")?;
    if !VERSIONS.contains(&file_version) {
        return Err(ErrorKind::Version(file_version));
    }
    let library_version = (
        cur.u32("library major version")?,
        cur.u32("library minor version")?,
    );
    let has_offsets = cur.u8("grid offsets flag")? != 0;
    // Before per-grid flags, a file-wide byte said whether everything was zipped.
    let mut file_compression = COMPRESS_ZIP | COMPRESS_ACTIVE_MASK;
    if file_version < VERSION_NODE_MASK_COMPRESSION {
        file_compression = if cur.u8("compression flag")? != 0 {
            COMPRESS_ZIP
        } else {
            0
        };
    }
    let uuid = String::from_utf8_lossy(cur.take(36, "UUID")?).into_owned();
    let metadata = read_meta_map(&mut cur)?;
    let grid_count = cur.i32("grid count")?;
    let grid_count =
        u32::try_from(grid_count).map_err(|_| cur.corrupt(format!("grid count {grid_count}")))?;
    // A descriptor is at least three empty strings and three offsets.
    cur.ensure(
        u64::from(grid_count) * 36,
        &format!("{grid_count} grid descriptors"),
    )?;

    let header = Header {
        version: file_version,
        has_offsets,
        file_compression,
    };
    let mut grids = Vec::new();
    for _ in 0..grid_count {
        let grid = read_grid(&mut cur, &data, &header)?;
        cur = Cursor::at(&data, grid.end_offset, "file header")?;
        grids.push(grid);
    }
    Ok(VdbFile {
        path,
        file_version,
        library_version,
        uuid,
        metadata,
        grids,
        data,
    })
}

/// What the file header says about how grids are stored.
struct Header {
    version: u32,
    has_offsets: bool,
    /// The compression of every grid, before per-grid flags (version 222).
    file_compression: u32,
}

/// Reads one grid descriptor at `cur` and the grid header it points to; the descriptor's
/// `end_offset` is where the next one starts.
fn read_grid(
    cur: &mut Cursor<'_>,
    data: &[u8],
    header: &Header,
) -> Result<GridDescriptor, ErrorKind> {
    let unique_name = cur.string("grid name")?;
    let name = unique_name
        .split(NAME_SUFFIX_SEPARATOR)
        .next()
        .unwrap_or_default()
        .to_owned();
    let context = format!("grid `{name}`");
    let type_name = cur.string(&format!("{context} type name"))?;
    let parent = cur.string(&format!("{context} instance parent name"))?;
    let grid_pos = cur.i64(&format!("{context} offset"))?;
    let _block_pos = cur.i64(&format!("{context} data offset"))?;
    let end_pos = cur.i64(&format!("{context} end offset"))?;

    let start = if header.has_offsets {
        offset(cur, grid_pos, &context, "grid")?
    } else {
        cur.pos() as u64
    };
    let mut g = Cursor::at(data, start, context.clone())?;
    let compression = if header.version >= VERSION_NODE_MASK_COMPRESSION {
        g.u32("compression flags")?
    } else {
        header.file_compression
    };
    let metadata = read_meta_map(&mut g)?;
    let transform = read_transform(&mut g)?;
    let half = matches!(
        metadata::find(&metadata, "is_saved_as_half_float"),
        Some(MetaValue::Bool(true))
    );
    let (value_type, format) = grid_type(&type_name, half, header.version, compression);
    let instance_parent = (!parent.is_empty()).then_some(parent);
    let tree_offset = g.pos() as u64;

    let end_offset = if header.has_offsets {
        let end = offset(cur, end_pos, &context, "end")?;
        if end < tree_offset {
            return Err(g.corrupt(format!(
                "end offset {end} lies before the tree at {tree_offset}"
            )));
        }
        end
    } else if instance_parent.is_some() {
        tree_offset
    } else {
        // Without offsets the only way past a tree is to read it.
        match (&format, transform.index_to_world) {
            (Some(f), Some(_)) => {
                read_any_tree(&mut g, f)?;
                g.pos() as u64
            }
            _ => {
                return Err(ErrorKind::Unsupported(format!(
                    "{context} (type `{type_name}`, map `{}`) cannot be skipped in a file without grid offsets",
                    transform.map_type
                )));
            }
        }
    };
    Ok(GridDescriptor {
        name,
        unique_name,
        type_name,
        value_type,
        class: GridClass::from_metadata(&metadata),
        compression,
        instance_parent,
        metadata,
        map_type: transform.map_type,
        index_to_world: transform.index_to_world,
        tree_offset,
        end_offset,
        format,
    })
}

/// A stored offset, checked to lie within the file.
fn offset(cur: &Cursor<'_>, pos: i64, context: &str, which: &str) -> Result<u64, ErrorKind> {
    let len = (cur.pos() + cur.remaining()) as u64;
    match u64::try_from(pos) {
        Ok(p) if p <= len => Ok(p),
        _ => Err(ErrorKind::Corrupt(format!(
            "{context} {which} offset {pos} lies outside the file ({len} bytes)"
        ))),
    }
}

/// The value type named by a grid type, and how to read its tree when this reader can.
fn grid_type(
    type_name: &str,
    half_meta: bool,
    version: u32,
    compression: u32,
) -> (ValueType, Option<TreeFormat>) {
    let (base, half_suffix) = match type_name.strip_suffix(HALF_SUFFIX) {
        Some(base) => (base, true),
        None => (type_name, false),
    };
    let half = half_suffix || half_meta;
    let other = || (ValueType::Other(type_name.to_owned()), None);
    let Some(rest) = base.strip_prefix("Tree_") else {
        return other();
    };
    // `Tree_<value type>_<d1>_..._<dn>`; the value type may itself contain underscores.
    let parts: Vec<&str> = rest.split('_').collect();
    let digits = parts
        .iter()
        .rev()
        .take_while(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()))
        .count();
    let value = parts
        .get(..parts.len() - digits)
        .unwrap_or_default()
        .join("_");
    let (scalar, vector) = match value.as_str() {
        "float" => (ValueType::Float, false),
        "double" => (ValueType::Double, false),
        "vec3s" => (ValueType::Vec3Float, true),
        "vec3d" => (ValueType::Vec3Double, true),
        "bool" | "mask" => return (ValueType::Bool, None),
        v if v.starts_with("ptdataidx") || v.starts_with("ptidx") => {
            return (ValueType::Points, None);
        }
        _ => return other(),
    };
    let precision = if matches!(value.as_str(), "double" | "vec3d") {
        Precision::F64
    } else {
        Precision::F32
    };
    let dims = parts
        .get(parts.len() - digits..)
        .unwrap_or_default()
        .iter()
        .map(|d| d.parse::<u32>().ok());
    let Some(layout) = dims.collect::<Option<Vec<u32>>>().and_then(Layout::new) else {
        return other();
    };
    let value_type = match (half, vector) {
        (true, false) => ValueType::Half,
        (true, true) => ValueType::Vec3Half,
        (false, _) => scalar,
    };
    let format = TreeFormat {
        layout,
        codec: Codec { precision, half },
        vector,
        version,
        compression,
    };
    (value_type, Some(format))
}

impl std::fmt::Debug for VdbFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VdbFile")
            .field("path", &self.path)
            .field("file_version", &self.file_version)
            .field("library_version", &self.library_version)
            .field("uuid", &self.uuid)
            .field("metadata", &self.metadata)
            .field("grids", &self.grids)
            .field("bytes", &self.data.len())
            .finish()
    }
}

impl VdbFile {
    /// The grid with this unique name, or else the first grid with this name.
    pub fn grid(&self, name: &str) -> Option<&GridDescriptor> {
        self.grids
            .iter()
            .find(|g| g.unique_name == name)
            .or_else(|| self.grids.iter().find(|g| g.name == name))
    }

    /// The names of all grids, for messages.
    pub(crate) fn grid_names(&self) -> String {
        let names: Vec<String> = self.grids.iter().map(|g| format!("`{}`", g.name)).collect();
        if names.is_empty() {
            "no grids".to_owned()
        } else {
            names.join(", ")
        }
    }

    /// Reads a grid's tree (its parent's, for an instance); `None` for value types this reader
    /// does not handle and for frustum grids.
    pub(crate) fn read_tree(&self, grid: &GridDescriptor) -> Result<Option<AnyTree>, ErrorKind> {
        let Some(format) = &grid.format else {
            return Ok(None);
        };
        if grid.map_type == FRUSTUM_MAP {
            return Ok(None);
        }
        // Follow instance links (bounded, in case a corrupt file makes a cycle).
        let mut source = grid;
        for _ in 0..=self.grids.len() {
            let Some(parent) = &source.instance_parent else {
                let mut cur = Cursor::at(
                    &self.data,
                    source.tree_offset,
                    format!("grid `{}`", grid.name),
                )?;
                let tree = read_any_tree(&mut cur, format)?;
                if cur.pos() as u64 > source.end_offset {
                    return Err(cur.corrupt(format!(
                        "tree runs past the grid's end offset {}",
                        source.end_offset
                    )));
                }
                return Ok(Some(tree));
            };
            source = self
                .grids
                .iter()
                .find(|g| &g.unique_name == parent)
                .ok_or_else(|| {
                    ErrorKind::Corrupt(format!(
                        "grid `{}` is an instance of `{parent}`, which is not in the file",
                        grid.name
                    ))
                })?;
            if source.format.as_ref() != Some(format) {
                return Err(ErrorKind::Corrupt(format!(
                    "grid `{}` is an instance of `{parent}`, which has another type",
                    grid.name
                )));
            }
        }
        Err(ErrorKind::Corrupt(format!(
            "grid `{}` has a cycle of instance parents",
            grid.name
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_type_names() {
        let (t, f) = grid_type("Tree_float_5_4_3_HalfFloat", false, 224, 2);
        assert_eq!(t, ValueType::Half);
        let f = f.unwrap();
        assert!(f.codec.half && !f.vector && f.layout == Layout::new(vec![5, 4, 3]).unwrap());
        assert_eq!(
            grid_type("Tree_vec3s_5_4_3", false, 224, 2).0,
            ValueType::Vec3Float
        );
        assert_eq!(
            grid_type("Tree_vec3s_5_4_3", true, 224, 2).0,
            ValueType::Vec3Half
        );
        assert_eq!(
            grid_type("Tree_double_5_4_3", false, 224, 2).0,
            ValueType::Double
        );
        assert_eq!(
            grid_type("Tree_bool_5_4_3", false, 224, 2).0,
            ValueType::Bool
        );
        assert_eq!(
            grid_type("Tree_ptdataidx32_5_4_3", false, 224, 2).0,
            ValueType::Points
        );
        assert!(matches!(
            grid_type("Tree_int32_5_4_3", false, 224, 2).0,
            ValueType::Other(_)
        ));
        assert!(matches!(
            grid_type("Tree_float_9_4_3", false, 224, 2),
            (ValueType::Other(_), None)
        ));
        assert!(matches!(
            grid_type("Tree_float", false, 224, 2),
            (ValueType::Other(_), None)
        ));
        assert!(matches!(
            grid_type("", false, 224, 2),
            (ValueType::Other(_), None)
        ));
    }
}
