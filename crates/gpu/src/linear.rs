//! Tables the shaders index (the brick flags, the meshes' records and words) as 2D textures read
//! as one long row: rows a power of two wide, texel k at (k mod width, k / width), through the
//! prelude's `linear_texel`, which reads the width from the texture, so a table may be as wide and
//! as tall as the adapter's 2D textures. Textures, not storage buffers: lavapipe loads a storage
//! buffer lane by lane, where a texel fetch gathers all lanes at once (TransmissionTest.glb,
//! 800×600, 16 spp: 19.6 → 10.4 s; docs/performance.md §"Tables in textures").

use crate::device::Gpu;

/// The widest row on an adapter whose 2D textures are at most `max` texels a side: the largest
/// power of two within it.
fn widest(max: u32) -> usize {
    1usize << (31 - max.max(1).leading_zeros())
}

/// The size of the texture holding `texels` texels where 2D textures are at most `max` a side:
/// one row the next power of two wide, or full rows of [`widest`]; None where that is taller than
/// `max`.
fn size(texels: usize, max: u32) -> Option<(u32, u32)> {
    let width = texels.max(1).next_power_of_two().min(widest(max));
    let height = texels.div_ceil(width).max(1);
    (height <= max as usize).then_some((width as u32, height as u32))
}

/// The most bytes a table of `texel`-byte texels may hold on `gpu` (its widest rows, as many as
/// its 2D textures are tall).
pub(crate) fn limit(gpu: &Gpu, texel: usize) -> u64 {
    let max = gpu.limits.max_texture_dimension_2d;
    widest(max) as u64 * u64::from(max) * texel as u64
}

/// `bytes` (whole texels) as a texture of `format` texels of `texel` bytes, zero past their end;
/// None where it would be taller than `gpu`'s 2D textures ([`limit`]).
pub(crate) fn texture(
    gpu: &Gpu,
    label: &str,
    bytes: &[u8],
    format: wgpu::TextureFormat,
    texel: usize,
) -> Option<wgpu::Texture> {
    let (width, height) = size(bytes.len() / texel, gpu.limits.max_texture_dimension_2d)?;
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    write(gpu, &texture, bytes, texel);
    Some(texture)
}

/// Writes `bytes` (whole texels) over the start of `texture` (made by [`texture`] from as many
/// bytes or more): its full rows, then what is left in the next row.
pub(crate) fn write(gpu: &Gpu, texture: &wgpu::Texture, bytes: &[u8], texel: usize) {
    let width = texture.width() as usize;
    let full = bytes.len() / (width * texel);
    let (rows, rest) = bytes.split_at(full * width * texel);
    let put = |y: usize, part: &[u8], texels: usize, height: usize| {
        if part.is_empty() {
            return;
        }
        let mut at = texture.as_image_copy();
        at.origin.y = y as u32;
        gpu.queue.write_texture(
            at,
            part,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some((texels * texel) as u32),
                rows_per_image: Some(height as u32),
            },
            wgpu::Extent3d {
                width: texels as u32,
                height: height as u32,
                depth_or_array_layers: 1,
            },
        );
    };
    put(0, rows, width, full);
    put(full, rest, rest.len() / texel, 1);
}

/// The layout entry of a u32 2D texture a compute pass reads: a table (or the visibility pass's
/// image of triangle indices).
pub(crate) fn entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Uint,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// The WGSL the tables are read with (in the prelude).
pub(crate) const WGSL: &str = "// texel k of a table (nimbus_gpu::linear: rows a power of two wide)
fn linear_texel(t: texture_2d<u32>, k: u32) -> vec4<u32> {
    let width = textureDimensions(t).x;
    return textureLoad(t, vec2<u32>(k & (width - 1u), k >> countTrailingZeros(width)), 0);
}
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_fills_rows_a_power_of_two_wide() {
        assert_eq!(size(0, 8192), Some((1, 1)));
        assert_eq!(size(72, 8192), Some((128, 1)));
        assert_eq!(size(8192, 8192), Some((8192, 1)));
        assert_eq!(size(8193, 8192), Some((8192, 2)));
        // an adapter whose 2D textures are 100 texels a side: rows of 64, 100 of them
        assert_eq!(widest(100), 64);
        assert_eq!(size(6400, 100), Some((64, 100)));
        assert_eq!(size(6401, 100), None);
    }
}
