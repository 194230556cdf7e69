//! Tables the shaders index (the brick flags, the meshes' records and words) as 2D textures read
//! as one long row: texel k at (k mod 2^ROW_SHIFT, k / 2^ROW_SHIFT), through the prelude's
//! `linear_texel`. Textures, not storage buffers: lavapipe loads a storage buffer lane by lane,
//! where a texel fetch gathers all lanes at once (Box.glb, 8 frames at 800×600: 1.06–1.51 s with
//! its records in buffers, 1.00–1.07 s in textures; TransmissionTest.glb 9.9–10.9 → 5.2–6.5 s;
//! docs/performance.md §"Tables in textures").

use crate::device::Gpu;

/// A row holds 2^ROW_SHIFT texels (4096: every Vulkan adapter's 2D textures are at least that
/// wide); a record's texels run on across rows.
pub(crate) const ROW_SHIFT: u32 = 12;

/// The size of the texture holding `texels` texels: full rows, or one shorter row where they
/// fill less.
fn size(texels: usize) -> (u32, u32) {
    let row = 1usize << ROW_SHIFT;
    (
        texels.clamp(1, row) as u32,
        texels.div_ceil(row).max(1) as u32,
    )
}

/// The most bytes a table of `texel`-byte texels may hold on `gpu` (its tallest 2D texture).
pub(crate) fn limit(gpu: &Gpu, texel: usize) -> u64 {
    (u64::from(gpu.limits.max_texture_dimension_2d) << ROW_SHIFT) * texel as u64
}

/// `bytes` as a texture of `format` texels of `texel` bytes (the last row zero past the end);
/// None where it would be taller than `gpu`'s 2D textures ([`limit`]).
pub(crate) fn texture(
    gpu: &Gpu,
    label: &str,
    bytes: &[u8],
    format: wgpu::TextureFormat,
    texel: usize,
) -> Option<wgpu::Texture> {
    use wgpu::util::DeviceExt;
    if bytes.len() as u64 > limit(gpu, texel) {
        return None;
    }
    let (width, height) = size(bytes.len().div_ceil(texel));
    let mut data = bytes.to_vec();
    data.resize(width as usize * height as usize * texel, 0);
    Some(gpu.device.create_texture_with_data(
        &gpu.queue,
        &wgpu::TextureDescriptor {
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
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    ))
}

/// Writes `bytes` over the start of `texture` (made by [`texture`] from as many bytes or more).
pub(crate) fn write(gpu: &Gpu, texture: &wgpu::Texture, bytes: &[u8], texel: usize) {
    let texels = bytes.len() / texel;
    let row = 1usize << ROW_SHIFT;
    let full = texels / row;
    let layout = |rows: usize| wgpu::TexelCopyBufferLayout {
        offset: 0,
        bytes_per_row: Some((row.min(texels) * texel) as u32),
        rows_per_image: Some(rows as u32),
    };
    let extent = |width: usize, rows: usize| wgpu::Extent3d {
        width: width as u32,
        height: rows as u32,
        depth_or_array_layers: 1,
    };
    if full > 0 {
        gpu.queue.write_texture(
            texture.as_image_copy(),
            &bytes[..full * row * texel],
            layout(full),
            extent(row, full),
        );
    }
    let rest = texels - full * row;
    if rest > 0 {
        let mut at = texture.as_image_copy();
        at.origin.y = full as u32;
        gpu.queue.write_texture(
            at,
            &bytes[full * row * texel..texels * texel],
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some((rest * texel) as u32),
                rows_per_image: Some(1),
            },
            extent(rest, 1),
        );
    }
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
pub(crate) fn wgsl() -> String {
    format!(
        "const LINEAR_ROW_SHIFT: u32 = {ROW_SHIFT}u;\n\
         // texel k of a table (nimbus_gpu::linear)\n\
         fn linear_texel(t: texture_2d<u32>, k: u32) -> vec4<u32> {{\n    \
         return textureLoad(t, vec2<u32>(k & ((1u << LINEAR_ROW_SHIFT) - 1u), k >> LINEAR_ROW_SHIFT), 0);\n}}\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_table_fills_whole_rows_but_its_last() {
        assert_eq!(size(0), (1, 1));
        assert_eq!(size(72), (72, 1));
        assert_eq!(size(4096), (4096, 1));
        assert_eq!(size(4097), (4096, 2));
    }
}
