//! Surface textures: PNG (every colour type and bit depth) and baseline or progressive JPEG, by
//! their signatures, decoded to 8-bit RGBA. The declared size is checked against
//! [`MAX_TEXELS`] before a texel is allocated.

use nimbus_scene::mesh::Texture;

/// The most texels a texture may have (16384 × 16384 would be four times this): 256 MiB as RGBA8.
pub const MAX_TEXELS: u64 = 64 << 20;

/// The texture in `bytes` (PNG or JPEG, told apart by their first bytes), named `name`.
pub fn decode(name: &str, bytes: &[u8]) -> Result<Texture, String> {
    let (width, height, texels) = if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        png(bytes)?
    } else if bytes.starts_with(&[0xFF, 0xD8]) {
        jpeg(bytes)?
    } else {
        return Err("not a PNG or JPEG image".into());
    };
    Ok(Texture {
        name: name.to_owned(),
        width,
        height,
        texels,
    })
}

fn check_size(width: u64, height: u64) -> Result<(), String> {
    if width == 0 || height == 0 {
        return Err(format!("the image is {width}×{height}"));
    }
    if width * height > MAX_TEXELS {
        return Err(format!(
            "the image declares {width}×{height} texels, more than the {MAX_TEXELS} nimbus reads"
        ));
    }
    Ok(())
}

type Decoded = (u32, u32, Vec<[u8; 4]>);

fn png(bytes: &[u8]) -> Result<Decoded, String> {
    let bad = |e: png::DecodingError| format!("a bad PNG image: {e}");
    let mut decoder = png::Decoder::new_with_limits(
        std::io::Cursor::new(bytes),
        png::Limits {
            bytes: (MAX_TEXELS * 8) as usize,
        },
    );
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let header = decoder.read_header_info().map_err(bad)?;
    check_size(header.width.into(), header.height.into())?;
    let mut reader = decoder.read_info().map_err(bad)?;
    let size = reader
        .output_buffer_size()
        .ok_or("a PNG image too large to decode")?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(bad)?;
    let channels = info.color_type.samples();
    let texels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| match channels {
            1 => [p[0], p[0], p[0], 255],
            2 => [p[0], p[0], p[0], p[1]],
            3 => [p[0], p[1], p[2], 255],
            _ => [p[0], p[1], p[2], p[3]],
        })
        .collect();
    Ok((info.width, info.height, texels))
}

fn jpeg(bytes: &[u8]) -> Result<Decoded, String> {
    use zune_jpeg::zune_core::bytestream::ZCursor;
    use zune_jpeg::zune_core::colorspace::ColorSpace;
    use zune_jpeg::zune_core::options::DecoderOptions;
    let bad = |e: zune_jpeg::errors::DecodeErrors| format!("a bad JPEG image: {e:?}");
    let options = DecoderOptions::new_safe().jpeg_set_out_colorspace(ColorSpace::RGBA);
    let mut decoder = zune_jpeg::JpegDecoder::new_with_options(ZCursor::new(bytes), options);
    decoder.decode_headers().map_err(bad)?;
    let info = decoder.info().ok_or("a JPEG image without a size")?;
    let (width, height) = (usize::from(info.width), usize::from(info.height));
    check_size(width as u64, height as u64)?;
    let rgba = decoder.decode().map_err(bad)?;
    if rgba.len() != width * height * 4 {
        return Err("a JPEG image that decoded to the wrong size".into());
    }
    let texels = rgba
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    Ok((width as u32, height as u32, texels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_images_are_errors() {
        assert!(
            decode("x", b"GIF89a")
                .unwrap_err()
                .contains("not a PNG or JPEG")
        );
        assert!(
            decode("x", b"\x89PNG\r\n\x1a\n\0\0")
                .unwrap_err()
                .contains("PNG")
        );
        assert!(
            decode("x", &[0xFF, 0xD8, 0xFF])
                .unwrap_err()
                .contains("JPEG")
        );
        // a PNG header declaring 65536 × 65536
        let mut png = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec();
        png.extend(65536u32.to_be_bytes());
        png.extend(65536u32.to_be_bytes());
        png.extend([8, 6, 0, 0, 0]);
        let crc = !png[12..].iter().fold(!0u32, |c, &b| {
            (0..8).fold(c ^ u32::from(b), |c, _| {
                if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                }
            })
        });
        png.extend(crc.to_be_bytes());
        let e = decode("x", &png).unwrap_err();
        assert!(e.contains("65536×65536"), "{e}");
    }
}
