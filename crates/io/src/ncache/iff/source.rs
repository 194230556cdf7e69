//! Byte sources: a slice in memory or a file read piece by piece, every range checked first.

use super::*;

/// Where the bytes of a data file come from.
pub(crate) trait Source {
    /// The length of the file.
    fn len(&self) -> u64;
    /// `n` bytes at `offset`, checked against the length first.
    fn read(&mut self, path: &Path, offset: u64, n: u64, what: &str) -> Result<Cow<'_, [u8]>>;
}

pub(super) fn check_range(path: &Path, len: u64, offset: u64, n: u64, what: &str) -> Result<()> {
    let left = len.saturating_sub(offset);
    if n > left {
        return Err(Error::Truncated {
            path: path.to_path_buf(),
            what: what.to_owned(),
            needed: n,
            offset,
            left,
        });
    }
    Ok(())
}

/// A data file held in memory.
pub(crate) struct SliceSource<'a>(pub &'a [u8]);

impl Source for SliceSource<'_> {
    fn len(&self) -> u64 {
        self.0.len() as u64
    }

    fn read(&mut self, path: &Path, offset: u64, n: u64, what: &str) -> Result<Cow<'_, [u8]>> {
        check_range(path, self.len(), offset, n, what)?;
        let start = usize::try_from(offset).unwrap_or(usize::MAX);
        let end = usize::try_from(offset + n).unwrap_or(usize::MAX);
        match self.0.get(start..end) {
            Some(bytes) => Ok(Cow::Borrowed(bytes)),
            None => Err(Error::Truncated {
                path: path.to_path_buf(),
                what: what.to_owned(),
                needed: n,
                offset,
                left: self.len().saturating_sub(offset),
            }),
        }
    }
}

/// A data file on disk, read one group at a time (a one-file cache may be far larger than one
/// frame).
pub(crate) struct FileSource {
    file: File,
    len: u64,
}

impl FileSource {
    /// Opens `path`.
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = File::open(path).map_err(io)?;
        let len = file.metadata().map_err(io)?.len();
        Ok(Self { file, len })
    }
}

impl Source for FileSource {
    fn len(&self) -> u64 {
        self.len
    }

    fn read(&mut self, path: &Path, offset: u64, n: u64, what: &str) -> Result<Cow<'_, [u8]>> {
        check_range(path, self.len, offset, n, what)?;
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut buf = Vec::new();
        let wanted = usize::try_from(n).map_err(|_| Error::Corrupt {
            path: path.to_path_buf(),
            message: format!("{what} of {n} bytes does not fit in memory"),
        })?;
        buf.try_reserve_exact(wanted).map_err(|_| Error::Corrupt {
            path: path.to_path_buf(),
            message: format!("cannot allocate {n} bytes for {what}"),
        })?;
        self.file.seek(SeekFrom::Start(offset)).map_err(io)?;
        (&mut self.file).take(n).read_to_end(&mut buf).map_err(io)?;
        if (buf.len() as u64) < n {
            return Err(Error::Truncated {
                path: path.to_path_buf(),
                what: what.to_owned(),
                needed: n,
                offset,
                left: buf.len() as u64,
            });
        }
        Ok(Cow::Owned(buf))
    }
}
