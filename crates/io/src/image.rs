//! Image files: PNG (8-bit sRGB, straight alpha) and EXR (linear float RGBA) out; both in, for
//! `nimbus compare`. Every output is written to a temporary name beside the target and renamed,
//! so an interrupted or failed render never leaves a half-written frame.

use nimbus_scene::image::Image;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an image could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The extension is neither `.png` nor `.exr`.
    #[error("{path}: unknown image format (use .png or .exr)")]
    Format {
        /// The file.
        path: PathBuf,
    },
    /// Reading or writing failed.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// Image file kinds nimbus reads and writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// 8-bit sRGB PNG with straight alpha.
    Png,
    /// Linear 32-bit float OpenEXR, RGBA.
    Exr,
}

impl Kind {
    /// The kind of `path` by its extension.
    pub fn of(path: &Path) -> Result<Self, Error> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("exr") => Ok(Self::Exr),
            _ => Err(Error::Format {
                path: path.to_owned(),
            }),
        }
    }
}

fn io_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Io {
        path: path.to_owned(),
        message: e.to_string(),
    }
}

/// Linear → sRGB transfer (IEC 61966-2-1).
pub fn srgb_encode(linear: f32) -> f32 {
    let x = linear.clamp(0.0, 1.0);
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// sRGB → linear transfer.
pub fn srgb_decode(encoded: f32) -> f32 {
    if encoded <= 0.040_45 {
        encoded / 12.92
    } else {
        ((encoded + 0.055) / 1.055).powf(2.4)
    }
}

/// Writes `image` to `path` (PNG or EXR by extension) through a temporary file and a rename,
/// creating the folders above it (`-o out/frame.####.exr` makes `out/`). `background` un-composites the PNG's straight alpha; `settings` (TOML) goes into the EXR header.
pub fn write(
    path: &Path,
    image: &Image,
    background: [f32; 3],
    settings: Option<&str>,
) -> Result<(), Error> {
    let kind = Kind::of(path)?;
    let name = path
        .file_name()
        .ok_or_else(|| io_error(path, "not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    }
    let result = match kind {
        Kind::Png => write_png(&tmp, image, background),
        Kind::Exr => write_exr(&tmp, image, settings),
    }
    .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| io_error(path, e)));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The PNG pixel of a final colour `rgb` with alpha `a` over `background`: straight (un-premultiplied)
/// colour, so that compositing the PNG over the background gives `rgb` back.
fn straight(rgb: [f32; 3], a: f32, background: [f32; 3]) -> [f32; 3] {
    if a <= 1e-6 {
        return [0.0; 3];
    }
    std::array::from_fn(|c| (rgb[c] - (1.0 - a) * background[c]) / a)
}

fn write_png(path: &Path, image: &Image, background: [f32; 3]) -> Result<(), Error> {
    let file = std::fs::File::create(path).map_err(|e| io_error(path, e))?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), image.width, image.height);
    encoder.set_color(png::ColorType::Rgba);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual);
    let mut writer = encoder.write_header().map_err(|e| io_error(path, e))?;
    let quantise = |v: f32| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
    let mut bytes = Vec::with_capacity(image.pixels.len() * 4);
    for p in &image.pixels {
        let a = p[3].clamp(0.0, 1.0);
        let rgb = straight([p[0], p[1], p[2]], a, background);
        bytes.extend(rgb.map(|v| quantise(srgb_encode(v))));
        bytes.push(quantise(a));
    }
    writer
        .write_image_data(&bytes)
        .map_err(|e| io_error(path, e))?;
    writer.finish().map_err(|e| io_error(path, e))
}

fn write_exr(path: &Path, image: &Image, settings: Option<&str>) -> Result<(), Error> {
    use exr::prelude::*;
    let (w, h) = (image.width as usize, image.height as usize);
    let mut attributes = LayerAttributes::named("nimbus");
    attributes.software_name = Some(Text::from("nimbus"));
    if let Some(s) = settings {
        attributes.other.insert(
            Text::from("nimbus/settings"),
            exr::meta::attribute::AttributeValue::Text(Text::from(s)),
        );
    }
    let layer = Layer::new(
        (w, h),
        attributes,
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgba(|pos: Vec2<usize>| {
            let p = image.pixels[pos.y() * w + pos.x()];
            (p[0], p[1], p[2], p[3])
        }),
    );
    let file = std::fs::File::create(path).map_err(|e| io_error(path, e))?;
    let mut out = std::io::BufWriter::new(file);
    Image::from_layer(layer)
        .write()
        .to_buffered(&mut out)
        .map_err(|e| io_error(path, e))?;
    out.flush().map_err(|e| io_error(path, e))
}

/// Reads a PNG (decoded to linear) or an EXR (its first RGB(A) layer; alpha 1 when absent).
pub fn read(path: &Path) -> Result<Image, Error> {
    match Kind::of(path)? {
        Kind::Png => read_png(path),
        Kind::Exr => read_exr(path),
    }
}

fn read_png(path: &Path) -> Result<Image, Error> {
    let file = std::fs::File::open(path).map_err(|e| io_error(path, e))?;
    let mut decoder = png::Decoder::new(std::io::BufReader::new(file));
    decoder.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut reader = decoder.read_info().map_err(|e| io_error(path, e))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| io_error(path, "image too large"))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| io_error(path, e))?;
    let channels = info.color_type.samples();
    let bytes = &buf[..info.buffer_size()];
    let pixels = bytes
        .chunks_exact(channels)
        .map(|px| {
            let v = |i: usize| f32::from(px[i]) / 255.0;
            let (rgb, a) = match channels {
                1 => ([v(0); 3], 1.0),
                2 => ([v(0); 3], v(1)),
                3 => ([v(0), v(1), v(2)], 1.0),
                _ => ([v(0), v(1), v(2)], v(3)),
            };
            // straight alpha over black, back to the renderer's convention
            [
                srgb_decode(rgb[0]) * a,
                srgb_decode(rgb[1]) * a,
                srgb_decode(rgb[2]) * a,
                a,
            ]
        })
        .collect();
    Ok(Image {
        width: info.width,
        height: info.height,
        pixels,
    })
}

fn read_exr(path: &Path) -> Result<Image, Error> {
    use exr::prelude::*;
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .specific_channels()
        .required("R")
        .required("G")
        .required("B")
        .optional("A", 1.0f32)
        .collect_pixels(
            |resolution, _| {
                (
                    resolution.width(),
                    vec![[0.0f32; 4]; resolution.width() * resolution.height()],
                )
            },
            |(w, pixels), pos, (r, g, b, a): (f32, f32, f32, f32)| {
                pixels[pos.y() * *w + pos.x()] = [r, g, b, a]
            },
        )
        .first_valid_layer()
        .all_attributes()
        .from_file(path)
        .map_err(|e| io_error(path, e))?;
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    Ok(nimbus_scene::image::Image {
        width: size.width() as u32,
        height: size.height() as u32,
        pixels,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip() {
        for v in [0.0, 0.001, 0.2, 0.5, 1.0] {
            assert!((srgb_decode(srgb_encode(v)) - v).abs() < 1e-5);
        }
    }

    #[test]
    fn straight_alpha_undoes_the_background() {
        // 50 % smoke of colour 0.8 over a 0.2 background shows 0.5·0.8 + 0.5·0.2 = 0.5
        assert_eq!(
            straight([0.5; 3], 0.5, [0.2; 3]),
            [0.8f32; 3].map(|v| v + 0.0)
        );
    }

    #[test]
    fn exr_and_png_round_trip_through_temporary_files() {
        let dir = std::env::temp_dir().join(format!("nimbus-image-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut image = Image::filled(3, 2, [0.25, 0.5, 1.0, 1.0]);
        image.pixels[1] = [0.1, 0.0, 0.0, 0.5];
        let exr_path = dir.join("a.exr");
        write(&exr_path, &image, [0.0; 3], Some("spp = 4")).unwrap();
        assert_eq!(read(&exr_path).unwrap(), image);
        let png_path = dir.join("a.png");
        write(&png_path, &image, [0.0; 3], None).unwrap();
        let back = read(&png_path).unwrap();
        assert!(image.difference(&back).unwrap().max_abs < 0.01);
        // nothing else is left in the folder
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        names.sort();
        assert_eq!(names, ["a.exr", "a.png"]);
        assert!(matches!(
            write(&dir.join("a.jpg"), &image, [0.0; 3], None),
            Err(Error::Format { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
