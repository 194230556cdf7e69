// The visibility pass (nimbus_gpu::visibility; docs/shading.md §surfaces): every triangle drawn
// at the output size, the image shifted by the sample's x, y offset so that each pixel's centre
// looks along the march's camera ray of that pixel (the offset is the same for every pixel:
// camera.inc.wgsl `sample_position`), each fragment at depth t / t_far, t where that ray meets its
// triangle's plane: each pixel keeps the nearest triangle the rasteriser says its ray meets,
// ordered by the ray's own t (surface_shading.wgsl `visible_surface` tests it exactly). After the
// prelude, the shading and camera includes.

struct Corner {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat) a: vec3<f32>,
    @location(1) @interpolate(flat) b: vec3<f32>,
    @location(2) @interpolate(flat) c: vec3<f32>,
    // the triangle's index in the surfaces' triangle table, + 1 (0: none)
    @location(3) @interpolate(flat) id: u32,
}

// Vertex v is corner v mod 3 of triangle v / 3; each vertex carries all three corners.
@vertex
fn vertex(@builtin(vertex_index) v: u32, @location(0) a: vec3<f32>, @location(1) b: vec3<f32>, @location(2) c: vec3<f32>) -> Corner {
    let corner = v % 3u;
    let p = select(select(c, b, corner == 1u), a, corner == 0u);
    var clip = frame.clip_from_world * vec4<f32>(p, 1.0);
    // what the ray through the sample's offset sees lands on the pixel's centre (0.5, 0.5)
    let shift = (vec2<f32>(0.5) - sample_position()) * 2.0 / vec2<f32>(frame.output.xy);
    clip.x += shift.x * clip.w;
    clip.y -= shift.y * clip.w;
    return Corner(clip, a, b, c, v / 3u + 1u);
}

struct Kept {
    @location(0) id: u32,
    @builtin(frag_depth) depth: f32,
}

// Where the ray meets the plane of triangle (a, b, c): its t, FAR where parallel or outside
// (0, t_max).
fn plane_t(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> f32 {
    let n = cross(b - a, c - a);
    let t = dot(n, a - o) / dot(n, d);
    return select(FAR, t, t > 0.0 && t < t_max);
}

@fragment
fn fragment(corner: Corner) -> Kept {
    let pixel = vec2<u32>(corner.clip.xy);
    let ray = camera_ray(pixel, frame.output.xy, sample_position());
    let t = plane_t(corner.a, corner.b, corner.c, ray.origin, ray.dir, ray.t_far);
    if t >= FAR {
        discard;
    }
    return Kept(corner.id, t / ray.t_far);
}
