// A point light's six faces, shared by its Fourier opacity maps (shadow.wgsl) and its depth maps
// (depth_map.wgsl): both number them +x, −x, +y, −y, +z, −z.

// The cube face whose frustum holds direction w (the major axis: +x −x +y −y +z −z).
fn cube_face(w: vec3<f32>) -> u32 {
    let a = abs(w);
    if a.x >= a.y && a.x >= a.z {
        return select(1u, 0u, w.x > 0.0);
    }
    if a.y >= a.z {
        return select(3u, 2u, w.y > 0.0);
    }
    return select(5u, 4u, w.z > 0.0);
}
