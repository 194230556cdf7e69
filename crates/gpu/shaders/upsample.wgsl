// The upsample pass: the volume pass's accumulation (run at a fraction of the image size,
// `--fluid-scale`) averaged over its samples and brought to the output size bilinearly, pixel
// centres aligned and edges clamped — nimbus_scene::image::Image::upsample operation for
// operation (crates/gpu/tests/images.rs holds the two together). After the prelude.

// Params comes from its Rust definition (upsample.rs), ahead of this file.

@group(0) @binding(BINDING_UNIFORM) var<uniform> params: Params;
@group(0) @binding(BINDING_UPSAMPLE_SOURCE) var<storage, read> source: array<vec4<f32>>;
@group(0) @binding(BINDING_UPSAMPLE_OUTPUT) var<storage, read_write> output: array<vec4<f32>>;


fn at(x: f32, y: f32) -> vec4<f32> {
    return source[u32(y) * params.sizes.x + u32(x)] * params.scale;
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let dst = params.sizes.zw;
    if id.x >= dst.x || id.y >= dst.y {
        return;
    }
    let ay = resample_axis(dst.y, params.sizes.y, id.y);
    let ax = resample_axis(dst.x, params.sizes.x, id.x);
    let a = at(ax.x, ay.x);
    let b = at(ax.y, ay.x);
    let c = at(ax.x, ay.y);
    let d = at(ax.y, ay.y);
    let top = a + (b - a) * ax.z;
    let bottom = c + (d - c) * ax.z;
    output[id.y * dst.x + id.x] = top + (bottom - top) * ay.z;
}

// The split march's reduced mean C (first) or T (second) at reduced pixel (x, y).
fn reduced(x: f32, y: f32, second: u32) -> vec3<f32> {
    return source[2u * (u32(y) * params.sizes.x + u32(x)) + second].xyz * params.scale;
}

fn reduced_bilinear(ax: vec3<f32>, ay: vec3<f32>, second: u32) -> vec3<f32> {
    let a = reduced(ax.x, ay.x, second);
    let b = reduced(ax.y, ay.x, second);
    let c = reduced(ax.x, ay.y, second);
    let d = reduced(ax.y, ay.y, second);
    let top = a + (b - a) * ax.z;
    let bottom = c + (d - c) * ax.z;
    return top + (bottom - top) * ay.z;
}

// The split march brought together (march.wgsl, split_*): a pixel marched at full size is its
// own mean; any other is the reduced fluid's C and T, bilinearly, over its full-size surface
// radiance (or background) I with coverage h: C + T·I, alpha h + (1 − h)(1 − mean T).
@compute @workgroup_size(8, 8)
fn composite(@builtin(global_invocation_id) id: vec3<u32>) {
    let dst = params.sizes.zw;
    if id.x >= dst.x || id.y >= dst.y {
        return;
    }
    let pixel = id.y * dst.x + id.x;
    let full = source[params.regions.x + pixel] * params.scale;
    if source[params.regions.y + pixel].x != 0.0 {
        output[pixel] = full;
        return;
    }
    let ay = resample_axis(dst.y, params.sizes.y, id.y);
    let ax = resample_axis(dst.x, params.sizes.x, id.x);
    let c = reduced_bilinear(ax, ay, 0u);
    let t = reduced_bilinear(ax, ay, 1u);
    let h = full.w;
    output[pixel] = vec4<f32>(c + t * full.xyz, h + (1.0 - h) * (1.0 - (t.x + t.y + t.z) / 3.0));
}
