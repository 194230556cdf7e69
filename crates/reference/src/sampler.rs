//! Per-pixel random numbers from a hash of (pixel, frame, sample, seed, dimension), never a shared
//! RNG, so an image is bit-identical on any number of threads (STYLE §5).

use nimbus_scene::generate::lowbias32;

/// A stream of uniform numbers in [0, 1) for one pixel sample.
#[derive(Clone, Copy, Debug)]
pub struct Sampler {
    key: u32,
    dimension: u32,
}

impl Sampler {
    /// The stream of sample `sample` of pixel (`x`, `y`) in `frame`, for `seed`.
    pub fn new(x: u32, y: u32, frame: i32, sample: u32, seed: u32) -> Self {
        let mut h = lowbias32(x ^ 0x9E37_79B9);
        h = lowbias32(h ^ y.wrapping_mul(0x85EB_CA6B));
        h = lowbias32(h ^ (frame as u32).wrapping_mul(0xC2B2_AE35));
        h = lowbias32(h ^ sample.wrapping_mul(0x27D4_EB2F));
        h = lowbias32(h ^ seed.wrapping_mul(0x1656_67B1));
        Self {
            key: h,
            dimension: 0,
        }
    }

    /// The next number in [0, 1).
    #[inline]
    pub fn uniform(&mut self) -> f32 {
        self.dimension += 1;
        let h = lowbias32(self.key ^ self.dimension.wrapping_mul(0x9E37_79B9));
        (h >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_deterministic_and_roughly_uniform() {
        let mut a = Sampler::new(3, 4, 1, 0, 7);
        let mut b = Sampler::new(3, 4, 1, 0, 7);
        let xs: Vec<f32> = (0..10_000).map(|_| a.uniform()).collect();
        assert!(
            xs.iter()
                .zip((0..10_000).map(|_| b.uniform()))
                .all(|(x, y)| *x == y)
        );
        let mean = xs.iter().sum::<f32>() / xs.len() as f32;
        // the mean of 10⁴ uniforms has σ ≈ 0.0029
        assert!((mean - 0.5).abs() < 0.015, "{mean}");
        assert!(xs.iter().all(|x| (0.0..1.0).contains(x)));
        assert_ne!(
            Sampler::new(3, 4, 1, 1, 7).uniform(),
            Sampler::new(3, 4, 1, 0, 7).uniform()
        );
    }
}
