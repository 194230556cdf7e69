//! Linear RGBA images, as both renderers produce them, and the error metrics `nimbus compare` prints.

/// A linear-light RGBA image, rows top to bottom. `rgb` is the final colour (the volume composited
/// over the background); `a` = 1 − mean transmittance.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row-major from the top-left.
    pub pixels: Vec<[f32; 4]>,
}

/// How two images differ (over RGB; alpha is reported apart).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Difference {
    /// Root-mean-square error over all pixels and RGB channels.
    pub rmse: f64,
    /// Mean absolute error over all pixels and RGB channels.
    pub mean_abs: f64,
    /// Largest absolute error of any channel.
    pub max_abs: f64,
    /// Peak signal-to-noise ratio in dB with peak 1 (∞ for identical images).
    pub psnr: f64,
    /// Largest absolute alpha error.
    pub max_alpha: f64,
}

impl Image {
    /// A `width`×`height` image of one colour.
    pub fn filled(width: u32, height: u32, value: [f32; 4]) -> Self {
        Self {
            width,
            height,
            pixels: vec![value; width as usize * height as usize],
        }
    }

    /// A stereo pair side by side, left eye on the left (the eyes are the same size).
    pub fn side_by_side(left: &Image, right: &Image) -> Self {
        let (w, h) = (left.width as usize, left.height as usize);
        let mut pixels = Vec::with_capacity(2 * w * h);
        for y in 0..h {
            pixels.extend_from_slice(&left.pixels[y * w..(y + 1) * w]);
            pixels.extend_from_slice(&right.pixels[y * w..(y + 1) * w]);
        }
        Self {
            width: 2 * left.width,
            height: left.height,
            pixels,
        }
    }

    /// A red-cyan anaglyph of a stereo pair: red from the left eye, green and blue from the
    /// right.
    pub fn anaglyph(left: &Image, right: &Image) -> Self {
        let pixels = left
            .pixels
            .iter()
            .zip(&right.pixels)
            .map(|(l, r)| [l[0], r[1], r[2], l[3].max(r[3])])
            .collect();
        Self {
            width: left.width,
            height: left.height,
            pixels,
        }
    }

    /// This image resampled bilinearly to `width`×`height` (pixel centres aligned, edges
    /// clamped): how a reduced-resolution volume pass is brought to the output size.
    pub fn upsample(&self, width: u32, height: u32) -> Self {
        let axis = |out: u32, src: u32, i: u32| {
            let x = ((i as f32 + 0.5) * src as f32 / out as f32 - 0.5).max(0.0);
            let i0 = (x as u32).min(src - 1);
            (i0, (i0 + 1).min(src - 1), x - i0 as f32)
        };
        let mut pixels = Vec::with_capacity(width as usize * height as usize);
        for y in 0..height {
            let (y0, y1, fy) = axis(height, self.height, y);
            for x in 0..width {
                let (x0, x1, fx) = axis(width, self.width, x);
                let at = |x: u32, y: u32| self.pixels[(y * self.width + x) as usize];
                let (a, b, c, d) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
                pixels.push(std::array::from_fn(|k| {
                    let top = a[k] + (b[k] - a[k]) * fx;
                    let bottom = c[k] + (d[k] - c[k]) * fx;
                    top + (bottom - top) * fy
                }));
            }
        }
        Self {
            width,
            height,
            pixels,
        }
    }

    /// The pixel at (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// How `self` differs from `other`; `None` when the sizes differ.
    pub fn difference(&self, other: &Image) -> Option<Difference> {
        if (self.width, self.height) != (other.width, other.height) {
            return None;
        }
        let (mut sq, mut abs, mut max, mut max_alpha) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for (a, b) in self.pixels.iter().zip(&other.pixels) {
            for c in 0..3 {
                let d = f64::from(a[c]) - f64::from(b[c]);
                sq += d * d;
                abs += d.abs();
                max = max.max(d.abs());
            }
            max_alpha = max_alpha.max((f64::from(a[3]) - f64::from(b[3])).abs());
        }
        let n = (self.pixels.len() * 3).max(1) as f64;
        let mse = sq / n;
        let psnr = if mse == 0.0 {
            f64::INFINITY
        } else {
            -10.0 * mse.log10()
        };
        Some(Difference {
            rmse: mse.sqrt(),
            mean_abs: abs / n,
            max_abs: max,
            psnr,
            max_alpha,
        })
    }

    /// A heat map of the per-pixel largest RGB difference, scaled so `full` is white-hot.
    pub fn heat_map(&self, other: &Image, full: f32) -> Option<Image> {
        if (self.width, self.height) != (other.width, other.height) {
            return None;
        }
        let pixels = self
            .pixels
            .iter()
            .zip(&other.pixels)
            .map(|(a, b)| {
                let d = (0..3).map(|c| (a[c] - b[c]).abs()).fold(0.0, f32::max);
                let t = (d / full.max(1e-12)).clamp(0.0, 1.0);
                // black → red → yellow → white
                [
                    (3.0 * t).min(1.0),
                    (3.0 * t - 1.0).clamp(0.0, 1.0),
                    (3.0 * t - 2.0).clamp(0.0, 1.0),
                    1.0,
                ]
            })
            .collect();
        Some(Image {
            width: self.width,
            height: self.height,
            pixels,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn upsampling_keeps_constants_and_linear_ramps() {
        let ramp = Image {
            width: 4,
            height: 1,
            pixels: (0..4).map(|i| [i as f32, 1.0, 0.0, 1.0]).collect(),
        };
        let up = ramp.upsample(8, 3);
        assert_eq!((up.width, up.height), (8, 3));
        // output centres 0.5..7.5 map to source 0.25 - 0.5 ..: interior pixels are linear
        assert!((up.pixels[3][0] - 1.25).abs() < 1e-6, "{:?}", up.pixels[3]);
        assert_eq!(up.pixels[0][0], 0.0);
        assert_eq!(up.pixels[7][0], 3.0);
        assert!(up.pixels.iter().all(|p| p[1] == 1.0));
    }

    #[test]
    fn psnr_of_a_uniform_error() {
        let a = Image::filled(4, 4, [0.5, 0.5, 0.5, 1.0]);
        let b = Image::filled(4, 4, [0.6, 0.5, 0.4, 1.0]);
        let d = a.difference(&b).unwrap();
        // mse = (0.01 + 0 + 0.01)/3 → psnr = −10·log10(0.00667) ≈ 21.76 dB
        assert!((d.psnr - 21.760912).abs() < 1e-3, "{d:?}");
        assert!((d.max_abs - 0.1).abs() < 1e-6);
        assert_eq!(a.difference(&a).unwrap().psnr, f64::INFINITY);
        assert!(a.difference(&Image::filled(2, 2, [0.0; 4])).is_none());
    }
}
