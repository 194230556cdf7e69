// A ray against one triangle, as every pass that meets surfaces tests it.

// mirrors mesh::intersect (Möller–Trumbore, both faces): (t, b1, b2), t = FAR for a miss
fn intersect_triangle(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>, o: vec3<f32>, d: vec3<f32>, t_max: f32) -> vec3<f32> {
    let miss = vec3<f32>(FAR, 0.0, 0.0);
    let e1 = b - a;
    let e2 = c - a;
    let p = cross(d, e2);
    let det = dot(e1, p);
    if abs(det) < 1.17549435e-38 {
        return miss;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let b1 = dot(s, p) * inv;
    if b1 < 0.0 || b1 > 1.0 {
        return miss;
    }
    let q = cross(s, e1);
    let b2 = dot(d, q) * inv;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return miss;
    }
    let t = dot(e2, q) * inv;
    if t > 0.0 && t < t_max {
        return vec3<f32>(t, b1, b2);
    }
    return miss;
}
