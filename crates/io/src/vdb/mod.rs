//! OpenVDB (`.vdb`) reader, written for nimbus from the file format (versions 220–224).
//!
//! A file is read whole into memory and parsed with a bounds-checked cursor: every size the file
//! declares is checked against the bytes that are there before anything is allocated for it, and
//! nothing in the file can make the reader panic. Errors name the file and what was wrong.
//!
//! - [`open`] / [`parse`]: the header and grid descriptors ([`VdbFile`]);
//! - [`info`] / [`VdbFile::info`]: per-grid summaries ([`GridInfo`]), like `vdb_print`;
//! - [`load_volume`] / [`VdbFile::load_volume`]: the grids nimbus renders (density, temperature,
//!   fuel, velocity, pressure, found by name) made dense over one common box ([`DenseVolume`]);
//! - [`VdbFile::load_dense`]: any set of float grids made dense over one common box.
//!
//! Read: `float`, `double`, `vec3s`, `vec3d` trees of any node configuration (normally 5-4-3),
//! full or half precision, uncompressed, zip, blosc and active-mask compressed, instanced grids,
//! linear transforms. Listed but not read: bool/mask and point grids, other value types, frustum
//! transforms. Refused for rendering: level sets, bool/mask and point grids.
//!
//! Files: `file` (header, descriptors), `metadata`, `transform`, `tree` (topology and leaf
//! buffers), `compression` (value arrays), `values`, `mask`, `blosc` (the FFI), `info`
//! (summaries), `dense` (dense conversion), `volume` (roles).

// No file data may make the reader panic: no unchecked indexing or unwrapping outside tests.
#![cfg_attr(
    not(test),
    warn(
        clippy::indexing_slicing,
        clippy::unwrap_used,
        clippy::expect_used,
        clippy::panic
    )
)]

mod blosc;
mod compression;
mod cursor;
mod dense;
mod error;
mod file;
mod info;
mod mask;
mod metadata;
mod transform;
mod tree;
mod values;
mod volume;

use std::path::Path;

pub use dense::{DEFAULT_MAX_DENSE_VOXELS, DenseGrid, DenseSet};
pub use error::{Error, ErrorKind};
pub use file::{GridClass, GridDescriptor, ValueType, VdbFile};
pub use info::GridInfo;
pub use metadata::MetaValue;
pub use volume::{DenseVolume, LoadOptions, Role};

/// The result of reading an OpenVDB file.
pub type Result<T> = std::result::Result<T, Error>;

/// Reads the file at `path` and parses its header and grid descriptors (trees are read on
/// demand by [`VdbFile::info`] and the loaders).
pub fn open(path: &Path) -> Result<VdbFile> {
    let data = std::fs::read(path).map_err(|e| Error::new(path, ErrorKind::Io(e)))?;
    parse(path, data)
}

/// Parses a file already in memory; `path` is only used in error messages.
pub fn parse(path: &Path, data: Vec<u8>) -> Result<VdbFile> {
    file::parse(path.to_path_buf(), data).map_err(|kind| Error::new(path, kind))
}

/// Summaries of every grid in the file at `path`.
pub fn info(path: &Path) -> Result<Vec<GridInfo>> {
    open(path)?.info()
}

/// Loads the file at `path` for rendering (see [`VdbFile::load_volume`]).
pub fn load_volume(path: &Path, options: &LoadOptions) -> Result<DenseVolume> {
    open(path)?.load_volume(options)
}
