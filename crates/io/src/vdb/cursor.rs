//! A bounds-checked little-endian reader over the bytes of a file held in memory.
//!
//! OpenVDB writes every number little-endian with no padding. Each read names what it reads, and
//! the cursor carries a context ("file header", "grid `density`"), so a short file gives
//! "grid `density` leaf values needs 4096 bytes at offset 123, 17 left". Every size read from the
//! file goes through [`Cursor::take`] or [`Cursor::ensure`] before anything is allocated for it.

use super::error::ErrorKind;

/// A position in a byte slice; it never moves past the end.
#[derive(Clone, Debug)]
pub(crate) struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
    context: String,
}

impl<'a> Cursor<'a> {
    /// A cursor at `pos` (which must lie within `data`, or at its end).
    pub fn at(data: &'a [u8], pos: u64, context: impl Into<String>) -> Result<Self, ErrorKind> {
        let context = context.into();
        match usize::try_from(pos) {
            Ok(pos) if pos <= data.len() => Ok(Self { data, pos, context }),
            _ => Err(ErrorKind::Corrupt(format!(
                "{context} starts at offset {pos}, past the end of the file ({} bytes)",
                data.len()
            ))),
        }
    }

    /// The current offset from the start of the file.
    pub fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes left after the current offset.
    pub fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    /// The context named in error messages.
    pub fn context(&self) -> &str {
        &self.context
    }

    /// A "truncated" error for `what` needing `needed` bytes here.
    pub fn truncated(&self, what: &str, needed: u64) -> ErrorKind {
        ErrorKind::Truncated {
            what: format!("{} {what}", self.context),
            needed,
            offset: self.pos as u64,
            left: self.remaining() as u64,
        }
    }

    /// A "corrupt" error about what was found here.
    pub fn corrupt(&self, what: impl std::fmt::Display) -> ErrorKind {
        ErrorKind::Corrupt(format!("{} {what} (at offset {})", self.context, self.pos))
    }

    /// Checks that `needed` bytes are left (without reading them): the guard before trusting a
    /// count read from the file.
    pub fn ensure(&self, needed: u64, what: &str) -> Result<(), ErrorKind> {
        if needed > self.remaining() as u64 {
            return Err(self.truncated(what, needed));
        }
        Ok(())
    }

    /// The next `n` bytes.
    pub fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ErrorKind> {
        let bytes = self
            .pos
            .checked_add(n)
            .and_then(|end| self.data.get(self.pos..end))
            .ok_or_else(|| self.truncated(what, n as u64))?;
        self.pos += n;
        Ok(bytes)
    }

    /// The next `n` bytes, where `n` came from the file as a 64-bit count.
    pub fn take_u64(&mut self, n: u64, what: &str) -> Result<&'a [u8], ErrorKind> {
        let n = usize::try_from(n).map_err(|_| self.truncated(what, n))?;
        self.take(n, what)
    }

    /// The next `N` bytes as an array.
    pub fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N], ErrorKind> {
        let bytes = self.take(N, what)?;
        bytes
            .first_chunk::<N>()
            .copied()
            .ok_or_else(|| self.truncated(what, N as u64))
    }

    /// One byte.
    pub fn u8(&mut self, what: &str) -> Result<u8, ErrorKind> {
        Ok(u8::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `u32`.
    pub fn u32(&mut self, what: &str) -> Result<u32, ErrorKind> {
        Ok(u32::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `i32`.
    pub fn i32(&mut self, what: &str) -> Result<i32, ErrorKind> {
        Ok(i32::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `u64`.
    pub fn u64(&mut self, what: &str) -> Result<u64, ErrorKind> {
        Ok(u64::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `i64`.
    pub fn i64(&mut self, what: &str) -> Result<i64, ErrorKind> {
        Ok(i64::from_le_bytes(self.array(what)?))
    }

    /// A little-endian `f64`.
    pub fn f64(&mut self, what: &str) -> Result<f64, ErrorKind> {
        Ok(f64::from_le_bytes(self.array(what)?))
    }

    /// Three `i32` (a `Coord` or `Vec3i`).
    pub fn ivec3(&mut self, what: &str) -> Result<[i32; 3], ErrorKind> {
        Ok([self.i32(what)?, self.i32(what)?, self.i32(what)?])
    }

    /// Three `f64` (a `Vec3d`).
    pub fn dvec3(&mut self, what: &str) -> Result<[f64; 3], ErrorKind> {
        Ok([self.f64(what)?, self.f64(what)?, self.f64(what)?])
    }

    /// A string: `u32` byte length, then the bytes (not NUL-terminated). Bytes that are not UTF-8
    /// are replaced, since names are only shown and compared.
    pub fn string(&mut self, what: &str) -> Result<String, ErrorKind> {
        let len = self.u32(what)?;
        let bytes = self.take_u64(u64::from(len), what)?;
        Ok(String::from_utf8_lossy(bytes).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_little_endian_and_stops_at_the_end() {
        let data = [1, 0, 0, 0, 2, 0, 0, 0, b'a', b'b'];
        let mut c = Cursor::at(&data, 0, "test").unwrap();
        assert_eq!(c.u32("x").unwrap(), 1);
        assert_eq!(c.string("s").unwrap(), "ab");
        assert_eq!(c.remaining(), 0);
        let e = c.u8("tail").unwrap_err().to_string();
        assert_eq!(e, "truncated: test tail needs 1 bytes at offset 10, 0 left");
    }

    #[test]
    fn an_absurd_string_length_is_an_error_not_an_allocation() {
        let data = [0xff, 0xff, 0xff, 0xff, b'a'];
        let mut c = Cursor::at(&data, 0, "test").unwrap();
        assert!(matches!(
            c.string("name"),
            Err(ErrorKind::Truncated {
                needed: 4294967295,
                ..
            })
        ));
        assert!(Cursor::at(&data, 6, "grid").is_err());
    }
}
