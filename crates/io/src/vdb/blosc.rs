//! c-blosc decompression, the only foreign code the reader calls.
//!
//! A blosc buffer starts with a 16-byte header (format version, compressor version, flags,
//! type size, then `u32` uncompressed size, block size and compressed size). We let
//! `blosc_cbuffer_validate` check that header against the slice we hold and compare the declared
//! uncompressed size with the size the tree structure dictates *before* allocating anything;
//! only then is `blosc_decompress_ctx` (thread-safe, no global state) run into a buffer of exactly
//! that size.
#![allow(
    unsafe_code,
    reason = "FFI calls into c-blosc; each call has a SAFETY comment"
)]

use std::ffi::c_void;

/// Decompresses a blosc buffer that must expand to exactly `expected` bytes.
pub(crate) fn decompress(src: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let mut declared: usize = 0;
    // SAFETY: `src` is a live slice and we pass its true length; blosc_cbuffer_validate returns
    // -1 without reading when that length is under the 16-byte header, and otherwise reads only
    // the header. `declared` is a valid, writable usize.
    let status = unsafe {
        blosc_src::blosc_cbuffer_validate(src.as_ptr().cast::<c_void>(), src.len(), &mut declared)
    };
    if status != 0 {
        return Err(format!(
            "invalid blosc header in a {}-byte buffer",
            src.len()
        ));
    }
    if declared != expected {
        return Err(format!(
            "blosc buffer expands to {declared} bytes, expected {expected}"
        ));
    }
    let mut out = vec![0u8; expected];
    if expected == 0 {
        return Ok(out);
    }
    // SAFETY: validation above established that the header's compressed size equals
    // `src.len()`; c-blosc (1.21) checks every block offset and length against that size, so it
    // reads only within `src`. It writes at most `out.len()` bytes (the `destsize` argument) into
    // `out`, which is live and does not overlap `src`. One internal thread: no thread pool.
    let written = unsafe {
        blosc_src::blosc_decompress_ctx(
            src.as_ptr().cast::<c_void>(),
            out.as_mut_ptr().cast::<c_void>(),
            out.len(),
            1,
        )
    };
    if usize::try_from(written).ok() != Some(expected) {
        return Err(format!("blosc decompression failed (code {written})"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn garbage_and_short_buffers_are_errors() {
        assert!(decompress(&[], 16).is_err());
        assert!(decompress(&[0; 8], 16).is_err());
        assert!(decompress(&[0xff; 64], 16).is_err());
    }

    #[test]
    fn a_memcpy_buffer_round_trips() {
        // A hand-made "memcpyed" buffer: version 2, compressor version 1, flags 0x02 (memcpy),
        // type size 4, nbytes 8, block size 8, cbytes 16 + 8.
        let mut b = vec![2, 1, 0x02, 4];
        for v in [8u32, 8, 24] {
            b.extend_from_slice(&v.to_le_bytes());
        }
        b.extend_from_slice(&[1, 2, 3, 4, 5, 6, 7, 8]);
        assert_eq!(decompress(&b, 8).unwrap(), [1, 2, 3, 4, 5, 6, 7, 8]);
        assert!(decompress(&b, 12).is_err());
    }
}
