//! Node bit masks (`util::NodeMask`): one bit per slot of a node, stored as `SIZE / 8` bytes,
//! least significant bit first (little-endian 64-bit words). Slot `n` of a node of dimension
//! `2^d` is local coordinate `(x, y, z)` with `n = x·2^2d + y·2^d + z` (z fastest).

use super::cursor::Cursor;
use super::error::ErrorKind;

/// A set of node slots.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Mask {
    words: Vec<u64>,
    bits: usize,
}

impl Mask {
    /// An empty mask of no slots (a leaf's child mask).
    pub fn none() -> Self {
        Self {
            words: Vec::new(),
            bits: 0,
        }
    }

    /// Reads a mask of `bits` slots (`bits` a multiple of 8).
    pub fn read(cur: &mut Cursor<'_>, bits: usize, what: &str) -> Result<Self, ErrorKind> {
        let bytes = cur.take(bits / 8, what)?;
        let words = bytes
            .chunks(8)
            .map(|chunk| {
                let mut w = [0u8; 8];
                w.iter_mut().zip(chunk).for_each(|(d, s)| *d = *s);
                u64::from_le_bytes(w)
            })
            .collect();
        Ok(Self { words, bits })
    }

    /// Slots in the node.
    pub fn len(&self) -> usize {
        self.bits
    }

    /// Whether slot `n` is set.
    #[inline]
    pub fn is_on(&self, n: usize) -> bool {
        self.words
            .get(n / 64)
            .is_some_and(|w| (w >> (n % 64)) & 1 == 1)
    }

    /// Set slots.
    pub fn count_on(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The set slots, ascending.
    pub fn iter_on(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(i, &word)| {
            let mut w = word;
            std::iter::from_fn(move || {
                if w == 0 {
                    return None;
                }
                let bit = w.trailing_zeros() as usize;
                w &= w - 1;
                Some(i * 64 + bit)
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_are_lsb_first() {
        let mut data = vec![0u8; 64];
        data[0] = 0b0000_0101;
        data[63] = 0x80;
        let m = Mask::read(&mut Cursor::at(&data, 0, "t").unwrap(), 512, "mask").unwrap();
        assert!(m.is_on(0) && !m.is_on(1) && m.is_on(2) && m.is_on(511));
        assert_eq!(m.iter_on().collect::<Vec<_>>(), vec![0, 2, 511]);
        assert_eq!(m.count_on(), 3);
        assert!(!m.is_on(512));
    }
}
