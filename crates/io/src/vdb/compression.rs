//! Node value arrays and their compression (`io::readCompressedValues`, `io::readData`).
//!
//! Each array of node values (the voxels of a leaf, the tiles of an internal node) is stored as:
//! 1. (file version ≥ 222) a "metadata" byte saying which inactive values were left out:
//!    `0` NO_MASK_OR_INACTIVE_VALS (inactive values are +background), `1` NO_MASK_AND_MINUS_BG
//!    (−background), `2` NO_MASK_AND_ONE_INACTIVE_VAL (one other value), `3`
//!    MASK_AND_NO_INACTIVE_VALS (a selection mask picks −background or +background), `4`
//!    MASK_AND_ONE_INACTIVE_VAL (the mask picks background or one other value), `5`
//!    MASK_AND_TWO_INACTIVE_VALS (the mask picks between two other values), `6`
//!    NO_MASK_AND_ALL_VALS (every value is stored);
//! 2. for `2`, `4`, `5`: one inactive value, for `5` a second one (full precision);
//! 3. for `3`, `4`, `5`: the selection mask (one bit per slot; set = the second value);
//! 4. the values: with active-mask compression (flag 0x2) and metadata ≠ 6 only the active ones,
//!    else all of them; as raw bytes, or, with zip (0x1), an `i64` byte count and zlib data, or,
//!    with blosc (0x4, which wins over zip), an `i64` byte count and a blosc buffer. A count ≤ 0
//!    means the `|count|` bytes that follow are stored uncompressed. Half-float arrays with no
//!    values to store are left out altogether, byte count included.

use std::borrow::Cow;

use flate2::{Decompress, FlushDecompress, Status};

use super::blosc;
use super::cursor::Cursor;
use super::error::ErrorKind;
use super::mask::Mask;
use super::values::{Codec, Value};

/// Values are zlib-compressed.
pub(crate) const COMPRESS_ZIP: u32 = 0x1;
/// Only active values (and the inactive ones the metadata byte names) are stored.
pub(crate) const COMPRESS_ACTIVE_MASK: u32 = 0x2;
/// Values are blosc-compressed.
pub(crate) const COMPRESS_BLOSC: u32 = 0x4;

/// The first file version with per-node metadata bytes and per-grid compression flags.
pub(crate) const VERSION_NODE_MASK_COMPRESSION: u32 = 222;

const NO_MASK_OR_INACTIVE_VALS: u8 = 0;
const NO_MASK_AND_ONE_INACTIVE_VAL: u8 = 2;
const MASK_AND_NO_INACTIVE_VALS: u8 = 3;
const MASK_AND_ONE_INACTIVE_VAL: u8 = 4;
const MASK_AND_TWO_INACTIVE_VALS: u8 = 5;
const NO_MASK_AND_ALL_VALS: u8 = 6;

/// Reads the value arrays of one grid's nodes.
pub(crate) struct ValueReader<T> {
    pub version: u32,
    pub compression: u32,
    pub codec: Codec,
    pub background: T,
}

impl<T: Value> ValueReader<T> {
    /// Reads `count` slots of a node whose value mask is `mask` (`readCompressedValues`).
    pub fn read_compressed(
        &self,
        cur: &mut Cursor<'_>,
        count: usize,
        mask: &Mask,
        what: &str,
    ) -> Result<Vec<T>, ErrorKind> {
        let mut metadata = NO_MASK_AND_ALL_VALS;
        if self.version >= VERSION_NODE_MASK_COMPRESSION {
            metadata = cur.u8(&format!("{what} compression byte"))?;
            if metadata > NO_MASK_AND_ALL_VALS {
                return Err(cur.corrupt(format!(
                    "{what}: value compression byte {metadata} (0–6 are valid)"
                )));
            }
        }
        let bg = self.background;
        let mut inactive0 = if metadata == NO_MASK_OR_INACTIVE_VALS {
            bg
        } else {
            bg.negated()
        };
        let mut inactive1 = bg;
        if matches!(
            metadata,
            NO_MASK_AND_ONE_INACTIVE_VAL | MASK_AND_ONE_INACTIVE_VAL | MASK_AND_TWO_INACTIVE_VALS
        ) {
            inactive0 = self
                .codec
                .read_full(cur, &format!("{what} inactive value"))?;
        }
        if metadata == MASK_AND_TWO_INACTIVE_VALS {
            inactive1 = self
                .codec
                .read_full(cur, &format!("{what} second inactive value"))?;
        }
        let selection = if matches!(
            metadata,
            MASK_AND_NO_INACTIVE_VALS | MASK_AND_ONE_INACTIVE_VAL | MASK_AND_TWO_INACTIVE_VALS
        ) {
            Mask::read(cur, mask.len(), &format!("{what} selection mask"))?
        } else {
            Mask::none()
        };

        let only_active = self.compression & COMPRESS_ACTIVE_MASK != 0
            && metadata != NO_MASK_AND_ALL_VALS
            && self.version >= VERSION_NODE_MASK_COMPRESSION;
        let stored = if only_active { mask.count_on() } else { count };
        let values = self.read_data(cur, stored, self.compression, what)?;
        if stored == count {
            return Ok(values);
        }
        if count != mask.len() {
            return Err(cur.corrupt(format!(
                "{what}: {count} values for a mask of {}",
                mask.len()
            )));
        }
        // Put the stored active values in their slots and rebuild the inactive ones.
        let mut active = values.into_iter();
        Ok((0..count)
            .map(|n| {
                if mask.is_on(n) {
                    active.next().unwrap_or(bg)
                } else if selection.is_on(n) {
                    inactive1
                } else {
                    inactive0
                }
            })
            .collect())
    }

    /// Reads `count` node-buffer values under the compression flags `compression` (`readData`).
    pub fn read_data(
        &self,
        cur: &mut Cursor<'_>,
        count: usize,
        compression: u32,
        what: &str,
    ) -> Result<Vec<T>, ErrorKind> {
        // OpenVDB's half-float writer and reader skip empty arrays entirely (no byte count).
        if self.codec.half && count == 0 {
            return Ok(Vec::new());
        }
        let bytes = count
            .checked_mul(self.codec.stored_size::<T>())
            .ok_or_else(|| cur.corrupt(format!("{what}: {count} values overflow")))?;
        let raw = if compression & COMPRESS_BLOSC != 0 {
            self.read_chunk(cur, bytes, what, "blosc", blosc::decompress)?
        } else if compression & COMPRESS_ZIP != 0 {
            self.read_chunk(cur, bytes, what, "zlib", inflate)?
        } else {
            Cow::Borrowed(cur.take(bytes, what)?)
        };
        Ok(self.codec.decode_stored(&raw))
    }

    /// An `i64` byte count, then that many compressed bytes (or, for a count ≤ 0, `|count|`
    /// uncompressed bytes), which must expand to exactly `bytes`.
    fn read_chunk<'a>(
        &self,
        cur: &mut Cursor<'a>,
        bytes: usize,
        what: &str,
        codec: &str,
        decompress: fn(&[u8], usize) -> Result<Vec<u8>, String>,
    ) -> Result<Cow<'a, [u8]>, ErrorKind> {
        let n = cur.i64(&format!("{what} {codec} byte count"))?;
        if n <= 0 {
            let len = n.unsigned_abs();
            if len != bytes as u64 {
                return Err(cur.corrupt(format!(
                    "{what}: {len} uncompressed bytes, expected {bytes}"
                )));
            }
            return Ok(Cow::Borrowed(cur.take(bytes, what)?));
        }
        let start = cur.clone();
        let src = cur.take_u64(n.unsigned_abs(), &format!("{what} ({codec} data)"))?;
        decompress(src, bytes)
            .map(Cow::Owned)
            .map_err(|e| start.corrupt(format!("{what}: {codec}: {e}")))
    }
}

/// Inflates a zlib stream that must expand to exactly `expected` bytes.
fn inflate(src: &[u8], expected: usize) -> Result<Vec<u8>, String> {
    let mut out = vec![0u8; expected];
    let mut z = Decompress::new(true);
    let status = z
        .decompress(src, &mut out, FlushDecompress::Finish)
        .map_err(|e| e.to_string())?;
    if status != Status::StreamEnd || z.total_out() != expected as u64 {
        return Err(format!(
            "stream does not expand to exactly {expected} bytes ({} written)",
            z.total_out()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vdb::values::Precision;
    use flate2::{Compression, write::ZlibEncoder};
    use std::io::Write;

    fn reader(compression: u32) -> ValueReader<f32> {
        ValueReader {
            version: 224,
            compression,
            codec: Codec {
                precision: Precision::F32,
                half: false,
            },
            background: 0.5,
        }
    }

    fn mask_bytes(on: &[usize]) -> Vec<u8> {
        let mut b = vec![0u8; 64];
        for &n in on {
            b[n / 8] |= 1 << (n % 8);
        }
        b
    }

    fn floats(v: &[f32]) -> Vec<u8> {
        v.iter().flat_map(|x| x.to_le_bytes()).collect()
    }

    #[test]
    fn mask_and_one_inactive_value() {
        let mask_b = mask_bytes(&[1, 3]);
        let mask = Mask::read(&mut Cursor::at(&mask_b, 0, "t").unwrap(), 512, "m").unwrap();
        let mut b = vec![MASK_AND_ONE_INACTIVE_VAL];
        b.extend(floats(&[7.0])); // inactive value 0
        b.extend(mask_bytes(&[2])); // selection: slot 2 takes inactive value 1 = background
        b.extend(floats(&[10.0, 30.0])); // the active values
        let v = reader(COMPRESS_ACTIVE_MASK)
            .read_compressed(&mut Cursor::at(&b, 0, "t").unwrap(), 512, &mask, "leaf")
            .unwrap();
        assert_eq!(&v[..5], &[7.0, 10.0, 0.5, 30.0, 7.0]);
        assert_eq!(v.len(), 512);
    }

    #[test]
    fn zip_and_negative_counts() {
        let values = floats(&[1.0, 2.0]);
        let mut z = ZlibEncoder::new(Vec::new(), Compression::default());
        z.write_all(&values).unwrap();
        let zipped = z.finish().unwrap();
        let mut b = (zipped.len() as i64).to_le_bytes().to_vec();
        b.extend(&zipped);
        b.extend((-8i64).to_le_bytes());
        b.extend(&values);
        let r = reader(COMPRESS_ZIP);
        let mut c = Cursor::at(&b, 0, "t").unwrap();
        assert_eq!(
            r.read_data(&mut c, 2, COMPRESS_ZIP, "v").unwrap(),
            vec![1.0, 2.0]
        );
        assert_eq!(
            r.read_data(&mut c, 2, COMPRESS_ZIP, "v").unwrap(),
            vec![1.0, 2.0]
        );
        // A count of the wrong size, and a zlib stream that is too short, are errors.
        assert!(
            r.read_data(&mut Cursor::at(&b, 0, "t").unwrap(), 3, COMPRESS_ZIP, "v")
                .is_err()
        );
        let huge = (1i64 << 60).to_le_bytes();
        assert!(matches!(
            r.read_data(
                &mut Cursor::at(&huge, 0, "t").unwrap(),
                2,
                COMPRESS_ZIP,
                "v"
            ),
            Err(ErrorKind::Truncated { .. })
        ));
    }
}
