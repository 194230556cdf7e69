//! The binary container of nCache data files: big-endian IFF.
//!
//! A chunk is a 4-byte tag, a size (u32 in `FOR4` files, `.mc`; in `FOR8` files, `.mcx`, 4 unused
//! bytes and then a u64) and that many bytes of data, followed by zero padding to a multiple of 4
//! (`FOR4`) or 8 (`FOR8`) bytes of data; the padding is not counted in the size. A group is a chunk
//! tagged `FOR4`/`FOR8` whose data is a 4-byte group type and then chunks; groups themselves are not
//! padded. A data file is a `CACH` group (`VRSN`, `STIM`, `ETIM`) and then one `MYCH` group per time
//! sample: an optional `TIME` and then, per channel, `CHNM` (NUL-terminated name), `SIZE` (u32
//! element count) and the data (`FBCA` f32, `FVCA` 3×f32, `DBLA` f64, `DVCA` 3×f64).
//!
//! Every size read from a file is checked against the bytes left in the file and in the enclosing
//! group before anything is read or allocated for it; the parser never indexes past a slice.

use std::borrow::Cow;
use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

use super::error::{Error, Result};
use super::{Channel, ChannelData, DataFile, Format, Frame};

impl Format {
    /// The group tag: `FOR4` or `FOR8`.
    pub(crate) fn group_tag(self) -> [u8; 4] {
        match self {
            Self::Mcc => *b"FOR4",
            Self::Mcx => *b"FOR8",
        }
    }

    /// Chunk data is padded to a multiple of this.
    fn align(self) -> u64 {
        match self {
            Self::Mcc => 4,
            Self::Mcx => 8,
        }
    }

    /// Bytes of a chunk header: tag, (padding,) size.
    pub(crate) fn chunk_header_len(self) -> u64 {
        match self {
            Self::Mcc => 8,
            Self::Mcx => 16,
        }
    }

    /// Zero bytes that follow `size` bytes of chunk data.
    pub(crate) fn padding(self, size: u64) -> u64 {
        (self.align() - size % self.align()) % self.align()
    }
}

/// A tag as text, bytes outside printable ASCII escaped.
pub(crate) fn tag_text(tag: &[u8]) -> String {
    tag.iter()
        .map(|&b| {
            if b.is_ascii_graphic() || b == b' ' {
                char::from(b).to_string()
            } else {
                format!("\\x{b:02x}")
            }
        })
        .collect()
}

mod cursor;
mod source;
mod structure;

use cursor::*;
pub(crate) use source::*;
pub(crate) use structure::*;
