// Pixel centres aligned, edges clamped: output pixel i of `out` along an axis lies between source
// pixels x (returned first) and y of `src`, with weight z on y. The upsample pass and the split
// march's silhouette test both read the reduced image through it (Image::upsample's twin).
fn resample_axis(out: u32, src: u32, i: u32) -> vec3<f32> {
    let x = max((f32(i) + 0.5) * f32(src) / f32(out) - 0.5, 0.0);
    let i0 = min(u32(x), src - 1u);
    return vec3<f32>(f32(i0), f32(min(i0 + 1u, src - 1u)), x - f32(i0));
}
