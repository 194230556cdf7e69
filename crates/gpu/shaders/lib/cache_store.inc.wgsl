// Writes texel v of the light cache that `light_cache` (the includer's storage buffer binding)
// holds as rgba16float texels, `row` texels a row and `rows` rows a z slice; shadow.rs CacheTarget
// copies them into the 3D texture the march samples.
fn store_cache(v: vec3<u32>, row: u32, rows: u32, value: vec4<f32>) {
    light_cache[(v.z * rows + v.y) * row + v.x] = vec2<u32>(pack2x16float(value.xy), pack2x16float(value.zw));
}
