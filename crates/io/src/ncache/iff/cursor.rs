//! A cursor over bytes held in memory, and the chunk headers it reads.

use super::*;

/// A position in a byte slice that came from offset `base` of the file at `path`.
pub(super) struct Cursor<'a> {
    pub(super) data: &'a [u8],
    pub(super) pos: usize,
    pub(super) base: u64,
    pub(super) path: &'a Path,
}

impl<'a> Cursor<'a> {
    pub(super) fn new(data: &'a [u8], base: u64, path: &'a Path) -> Self {
        Self {
            data,
            pos: 0,
            base,
            path,
        }
    }

    /// The current offset in the file.
    pub(super) fn offset(&self) -> u64 {
        self.base + self.pos as u64
    }

    pub(super) fn remaining(&self) -> u64 {
        self.data.len().saturating_sub(self.pos) as u64
    }

    pub(super) fn truncated(&self, what: &str, needed: u64) -> Error {
        Error::Truncated {
            path: self.path.to_path_buf(),
            what: what.to_owned(),
            needed,
            offset: self.offset(),
            left: self.remaining(),
        }
    }

    pub(super) fn corrupt(&self, message: String) -> Error {
        Error::Corrupt {
            path: self.path.to_path_buf(),
            message,
        }
    }

    /// The next `n` bytes.
    pub(super) fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8]> {
        let bytes = usize::try_from(n)
            .ok()
            .and_then(|n| Some((n, self.pos.checked_add(n)?)))
            .and_then(|(n, end)| Some((n, self.data.get(self.pos..end)?)));
        match bytes {
            Some((n, bytes)) => {
                self.pos += n;
                Ok(bytes)
            }
            None => Err(self.truncated(what, n)),
        }
    }

    pub(super) fn tag(&mut self, what: &str) -> Result<[u8; 4]> {
        let bytes = self.take(4, what)?;
        bytes
            .first_chunk::<4>()
            .copied()
            .ok_or_else(|| self.truncated(what, 4))
    }

    pub(super) fn peek_tag(&self) -> Option<[u8; 4]> {
        self.data.get(self.pos..)?.first_chunk::<4>().copied()
    }

    /// A big-endian unsigned integer of 4 or 8 bytes.
    pub(super) fn uint(&mut self, len: u64, what: &str) -> Result<u64> {
        let bytes = self.take(len, what)?;
        Ok(be_uint(bytes))
    }
}

/// A big-endian unsigned integer from up to 8 bytes.
pub(super) fn be_uint(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0u64, |acc, &b| (acc << 8) | u64::from(b))
}

/// A `TIME`, `STIM` or `ETIM` value: a big-endian i32 (or i64 for 8 bytes).
pub(super) fn int_value(data: &[u8], what: &str, c: &Cursor<'_>) -> Result<i64> {
    if let Some(b) = data.first_chunk::<4>().filter(|_| data.len() == 4) {
        return Ok(i64::from(i32::from_be_bytes(*b)));
    }
    if let Some(b) = data.first_chunk::<8>().filter(|_| data.len() == 8) {
        return Ok(i64::from_be_bytes(*b));
    }
    Err(c.corrupt(format!(
        "{what} holds {} bytes, expected a 4-byte integer",
        data.len()
    )))
}

/// A chunk header.
pub(super) struct ChunkHeader {
    pub(super) tag: [u8; 4],
    pub(super) size: u64,
    pub(super) offset: u64,
}

pub(super) fn chunk_header(c: &mut Cursor<'_>, format: Format, what: &str) -> Result<ChunkHeader> {
    let offset = c.offset();
    let tag = c.tag(&format!("{what} tag"))?;
    let size = match format {
        Format::Mcc => c.uint(4, &format!("{what} size"))?,
        Format::Mcx => {
            c.take(4, &format!("{what} header padding"))?;
            c.uint(8, &format!("{what} size"))?
        }
    };
    Ok(ChunkHeader { tag, size, offset })
}

pub(super) fn expect_tag(
    c: &Cursor<'_>,
    h: &ChunkHeader,
    tag: &[u8; 4],
    expected: &str,
) -> Result<()> {
    if &h.tag == tag {
        Ok(())
    } else {
        Err(Error::WrongTag {
            path: c.path.to_path_buf(),
            offset: h.offset,
            found: tag_text(&h.tag),
            expected: expected.to_owned(),
        })
    }
}

/// The chunk's data, and its padding skipped (padding missing at the end of a group is tolerated).
pub(super) fn chunk_data<'a>(
    c: &mut Cursor<'a>,
    format: Format,
    h: &ChunkHeader,
    what: &str,
) -> Result<&'a [u8]> {
    let data = c.take(h.size, what)?;
    let pad = format.padding(h.size).min(c.remaining());
    c.take(pad, "chunk padding")?;
    Ok(data)
}
