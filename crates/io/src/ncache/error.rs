//! The nCache module's one error type.
//!
//! Every variant carries the file it is about (the XML description or a data file) and its
//! message starts with that path, e.g.
//! `"cache/fluidFrame3.mc: channel `fluidShape1_density` holds 999 values, the 10x10x10 grid needs 1000"`.

use std::path::{Path, PathBuf};

/// An nCache description or data file that could not be read, used or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read from disk.
    #[error("{}: cannot read the file: {source}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be written.
    #[error("{}: cannot write the file: {source}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },
    /// A data file named by the description does not exist.
    #[error("{}: data file not found (named by the cache description {})", .path.display(), .xml.display())]
    MissingFile {
        /// The data file expected.
        path: PathBuf,
        /// The description that names it.
        xml: PathBuf,
    },
    /// The XML description is not well-formed or lacks what a cache description must hold.
    #[error("{}: malformed cache description: {message}", .path.display())]
    Xml {
        /// The XML file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A channel in the description has a `ChannelType` this reader does not know.
    #[error(
        "{}: channel `{channel}` has ChannelType `{found}`, expected FloatArray, \
         FloatVectorArray, DoubleArray or DoubleVectorArray",
        .path.display()
    )]
    UnknownChannelType {
        /// The XML file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// The type named.
        found: String,
    },
    /// The file ends, or a declared size runs, past the bytes that are there.
    #[error(
        "{}: truncated: {what} needs {needed} bytes at offset {offset}, {left} left",
        .path.display()
    )]
    Truncated {
        /// The data file.
        path: PathBuf,
        /// What was being read, e.g. "FBCA data of channel `fluidShape1_density`".
        what: String,
        /// Bytes it needs.
        needed: u64,
        /// Where it starts.
        offset: u64,
        /// Bytes left (in the file or the enclosing group) from there.
        left: u64,
    },
    /// A chunk or group tag other than the one the format requires there.
    #[error("{}: wrong tag `{found}` at offset {offset}, expected {expected}", .path.display())]
    WrongTag {
        /// The data file.
        path: PathBuf,
        /// Where the tag starts.
        offset: u64,
        /// The tag found (non-printable bytes escaped).
        found: String,
        /// What may stand there.
        expected: String,
    },
    /// A channel's `SIZE` element count does not match the bytes of its data chunk.
    #[error(
        "{}: channel `{channel}`: SIZE says {count} elements ({expected} bytes of {tag}), \
         but the data chunk holds {bytes} bytes",
        .path.display()
    )]
    SizeMismatch {
        /// The data file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// The data chunk's tag (FBCA, FVCA, DBLA or DVCA).
        tag: String,
        /// The SIZE value.
        count: u64,
        /// The bytes that count needs.
        expected: u128,
        /// The bytes the data chunk declares.
        bytes: u64,
    },
    /// A grid channel's element count does not match the fluid's resolution.
    #[error(
        "{}: channel `{channel}` holds {found} values, the {}x{}x{} grid needs {expected}",
        .path.display(), .resolution[0], .resolution[1], .resolution[2]
    )]
    ResolutionMismatch {
        /// The data file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// Values (scalars; 3 per vector element) the channel holds.
        found: usize,
        /// The fluid's resolution.
        resolution: [u32; 3],
        /// What it needs, e.g. "1000" or "3000 (3 per voxel) or 3300 (face-centred)".
        expected: String,
    },
    /// A channel holds a different element type than the description declares, or one that
    /// cannot serve its role.
    #[error(
        "{}: channel `{channel}` holds {found} data, but {expected} is needed",
        .path.display()
    )]
    ChannelType {
        /// The data file.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// What it holds, e.g. "FloatVectorArray".
        found: String,
        /// What it should hold.
        expected: String,
    },
    /// A frame that the cache does not hold.
    #[error("{}: frame {frame} is not in the cache, which holds {available}", .path.display())]
    NoSuchFrame {
        /// The XML description (or data file).
        path: PathBuf,
        /// The frame asked for.
        frame: f64,
        /// The frames there are, summarised.
        available: String,
    },
    /// A channel (or fluid shape) that is not in the cache.
    #[error("{}: no channel `{channel}`; the cache has: {available}", .path.display())]
    NoSuchChannel {
        /// The file looked in.
        path: PathBuf,
        /// The channel (or shape) asked for.
        channel: String,
        /// The channels there are.
        available: String,
    },
    /// A value in the file that is impossible (a negative size, a non-integer resolution, ...).
    #[error("{}: corrupt: {message}", .path.display())]
    Corrupt {
        /// The data file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// What was handed to the writer cannot be written as a cache.
    #[error("{}: cannot write the cache: {message}", .path.display())]
    InvalidInput {
        /// The description that was to be written.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl Error {
    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            Self::Io { path, .. }
            | Self::Write { path, .. }
            | Self::MissingFile { path, .. }
            | Self::Xml { path, .. }
            | Self::UnknownChannelType { path, .. }
            | Self::Truncated { path, .. }
            | Self::WrongTag { path, .. }
            | Self::SizeMismatch { path, .. }
            | Self::ResolutionMismatch { path, .. }
            | Self::ChannelType { path, .. }
            | Self::NoSuchFrame { path, .. }
            | Self::NoSuchChannel { path, .. }
            | Self::Corrupt { path, .. }
            | Self::InvalidInput { path, .. } => path,
        }
    }
}

/// A result whose error is an nCache [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
