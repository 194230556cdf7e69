//! The reader's one error type: a file path and what went wrong in it.
//!
//! Parsing code returns a bare [`ErrorKind`]; the public entry points attach the path, so every
//! message reads `"{path}: {what}"`, e.g.
//! `"smoke.vdb: truncated: grid `density` leaf values need 4096 bytes at offset 123, 17 left"`.

use std::path::PathBuf;

/// An OpenVDB file that could not be read or used: the file and the reason.
#[derive(Debug, thiserror::Error)]
#[error("{}: {kind}", .path.display())]
pub struct Error {
    /// The file (as given to [`open`](super::open) or [`parse`](super::parse)).
    pub path: PathBuf,
    /// What went wrong.
    pub kind: ErrorKind,
}

/// What went wrong in an OpenVDB file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The file could not be read from disk.
    #[error("cannot read the file: {0}")]
    Io(#[source] std::io::Error),
    /// The first eight bytes are not the OpenVDB magic number.
    #[error("not an OpenVDB file (magic {0:#018x}, expected 0x0000000056444220)")]
    NotVdb(u64),
    /// A file format version outside 220–224.
    #[error("file version {0} is not supported (220–224 are)")]
    Version(u32),
    /// The file ends (or a declared size runs) past the bytes that are there.
    #[error("truncated: {what} needs {needed} bytes at offset {offset}, {left} left")]
    Truncated {
        /// What was being read, e.g. "grid `density` leaf values".
        what: String,
        /// Bytes it needs.
        needed: u64,
        /// Where it starts.
        offset: u64,
        /// Bytes left in the file from there.
        left: u64,
    },
    /// A value in the file is impossible (bad offset, bad flag, failed decompression, ...).
    #[error("corrupt: {0}")]
    Corrupt(String),
    /// Valid OpenVDB, but something this reader does not implement.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// A grid that exists but is not a fog volume nimbus can render.
    #[error("grid `{grid}` is {what}; nimbus renders fog volumes")]
    Refused {
        /// The grid's name.
        grid: String,
        /// What it is, e.g. "a level set".
        what: &'static str,
    },
    /// A grid of the wrong value type for the role it was asked to fill.
    #[error("grid `{grid}` holds {found} values, but {expected} are needed for {purpose}")]
    ValueType {
        /// The grid's name.
        grid: String,
        /// Its value kind, e.g. "vec3".
        found: &'static str,
        /// What the role needs, e.g. "scalar".
        expected: &'static str,
        /// The role or use, e.g. "density".
        purpose: &'static str,
    },
    /// The dense box is larger than the allowed voxel count.
    #[error(
        "grid {grids}: the active box {min:?}..={max:?} is {} per grid, over the limit of \
         {limit} values for all these grids together (LoadOptions::max_dense_voxels)",
        box_size(.min, .max)
    )]
    TooLarge {
        /// The grid(s) sharing the box, quoted and comma-separated.
        grids: String,
        /// Inclusive index minimum of the box.
        min: [i32; 3],
        /// Inclusive index maximum of the box.
        max: [i32; 3],
        /// The limit.
        limit: u64,
    },
    /// The dense box fits the limit but the memory for it could not be allocated.
    #[error("grid {grids}: cannot allocate {bytes} bytes for the dense box")]
    OutOfMemory {
        /// The grid(s) sharing the box.
        grids: String,
        /// Bytes requested (saturated at `u64::MAX`).
        bytes: u64,
    },
    /// A grid (or every requested grid) has no active voxels, so there is nothing to render.
    #[error("grid {0} has no active voxels")]
    NoActiveVoxels(String),
    /// A grid requested by name is not in the file.
    #[error("no grid named `{name}` (the file has: {available})")]
    NoSuchGrid {
        /// The requested name.
        name: String,
        /// The grids that are there.
        available: String,
    },
    /// No grid in the file maps to a role and none was requested by name.
    #[error(
        "no grid maps to a role (density, temperature/heat, fuel/flame, vel/velocity, pressure) \
         and none was requested; the file has: {0}"
    )]
    NoRoleGrid(String),
    /// Grids loaded into one box do not share their index-to-world transform.
    #[error("grids `{0}` and `{1}` have different transforms, so they cannot share one dense box")]
    TransformMismatch(String, String),
}

/// Voxels per axis of an inclusive box.
pub(crate) fn box_dims(min: &[i32; 3], max: &[i32; 3]) -> [u64; 3] {
    std::array::from_fn(|a| {
        let (lo, hi) = (
            min.get(a).copied().unwrap_or(0),
            max.get(a).copied().unwrap_or(0),
        );
        (i64::from(hi) - i64::from(lo) + 1).max(0) as u64
    })
}

/// "nx × ny × nz = n voxels" for an inclusive box.
fn box_size(min: &[i32; 3], max: &[i32; 3]) -> String {
    let [x, y, z] = box_dims(min, max);
    let voxels = u128::from(x) * u128::from(y) * u128::from(z);
    format!("{x} × {y} × {z} = {voxels} voxels")
}

impl ErrorKind {
    /// For [`ErrorKind::TooLarge`], the voxels of the box.
    pub fn box_voxels(&self) -> Option<u128> {
        match self {
            Self::TooLarge { min, max, .. } => {
                Some(box_dims(min, max).iter().map(|&n| u128::from(n)).product())
            }
            _ => None,
        }
    }
}

impl Error {
    /// An error in the file at `path`.
    pub fn new(path: impl Into<PathBuf>, kind: ErrorKind) -> Self {
        Self {
            path: path.into(),
            kind,
        }
    }
}
