// Maya's built-in fluid textures, mirroring nimbus_scene::texture operation for operation (the CPU
// version is the definition; crates/gpu/tests/agreement.rs holds them together). TIME_DIRECTION
// and WISPY_* come from the prelude Rust emits, perm and perm2 (the noise table) from
// shaders::permutation. No entry points.

// TextureParams is generated from nimbus_scene::texture::TextureParams (scene_block::records);
// TEXTURE_* come from the prelude.

fn fade(t: f32) -> f32 {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

fn lerp1(a: f32, b: f32, t: f32) -> f32 {
    return a + t * (b - a);
}

fn grad3(hash: i32, x: f32, y: f32, z: f32) -> f32 {
    let h = hash & 15;
    let u = select(y, x, h < 8);
    let v = select(select(z, x, h == 12 || h == 14), y, h < 4);
    return select(-u, u, (h & 1) == 0) + select(-v, v, (h & 2) == 0);
}

fn grad4(hash: i32, x: f32, y: f32, z: f32, w: f32) -> f32 {
    let h = hash & 31;
    let a = select(y, x, h < 24);
    let b = select(z, y, h < 16);
    let c = select(w, z, h < 8);
    return select(-a, a, (h & 1) == 0) + select(-b, b, (h & 2) == 0) + select(-c, c, (h & 4) == 0);
}

// mirrors texture::perlin3
fn perlin3(p: vec3<f32>) -> f32 {
    let f = floor(p);
    let xi = i32(f.x) & 255;
    let yi = i32(f.y) & 255;
    let zi = i32(f.z) & 255;
    let x = p.x - f.x;
    let y = p.y - f.y;
    let z = p.z - f.z;
    let u = fade(x);
    let v = fade(y);
    let w = fade(z);
    // the permutation in pairs (p[i], p[i + 1]): 7 lookups instead of 14, the same values
    let px = perm2(xi);
    let pa = perm2(px.x + yi);
    let pb = perm2(px.y + yi);
    let haa = perm2(pa.x + zi);
    let hab = perm2(pa.y + zi);
    let hba = perm2(pb.x + zi);
    let hbb = perm2(pb.y + zi);
    return lerp1(
        lerp1(
            lerp1(grad3(haa.x, x, y, z), grad3(hba.x, x - 1.0, y, z), u),
            lerp1(grad3(hab.x, x, y - 1.0, z), grad3(hbb.x, x - 1.0, y - 1.0, z), u),
            v,
        ),
        lerp1(
            lerp1(grad3(haa.y, x, y, z - 1.0), grad3(hba.y, x - 1.0, y, z - 1.0), u),
            lerp1(grad3(hab.y, x, y - 1.0, z - 1.0), grad3(hbb.y, x - 1.0, y - 1.0, z - 1.0), u),
            v,
        ),
        w,
    );
}

fn corner4(i: vec4<i32>, r: vec4<f32>, c: vec4<i32>) -> f32 {
    let h = perm(perm(perm(perm(i.x + c.x) + i.y + c.y) + i.z + c.z) + i.w + c.w);
    let o = r - vec4<f32>(c);
    return grad4(h, o.x, o.y, o.z, o.w);
}

fn cube4(i: vec4<i32>, r: vec4<f32>, s: vec4<f32>, cw: i32) -> f32 {
    return lerp1(
        lerp1(
            lerp1(corner4(i, r, vec4<i32>(0, 0, 0, cw)), corner4(i, r, vec4<i32>(1, 0, 0, cw)), s.x),
            lerp1(corner4(i, r, vec4<i32>(0, 1, 0, cw)), corner4(i, r, vec4<i32>(1, 1, 0, cw)), s.x),
            s.y,
        ),
        lerp1(
            lerp1(corner4(i, r, vec4<i32>(0, 0, 1, cw)), corner4(i, r, vec4<i32>(1, 0, 1, cw)), s.x),
            lerp1(corner4(i, r, vec4<i32>(0, 1, 1, cw)), corner4(i, r, vec4<i32>(1, 1, 1, cw)), s.x),
            s.y,
        ),
        s.z,
    );
}

// mirrors texture::perlin4
fn perlin4(p: vec4<f32>) -> f32 {
    let f = floor(p);
    let i = vec4<i32>(i32(f.x) & 255, i32(f.y) & 255, i32(f.z) & 255, i32(f.w) & 255);
    let r = p - f;
    let s = vec4<f32>(fade(r.x), fade(r.y), fade(r.z), fade(r.w));
    return lerp1(cube4(i, r, s, 0), cube4(i, r, s, 1), s.w);
}

fn unit(h: u32) -> f32 {
    return f32(h >> 8u) / 16777216.0;
}

fn cell_hash(c: vec3<i32>, octave: u32) -> u32 {
    let h = (u32(c.x) * 0x8da6b343u) ^ (u32(c.y) * 0xd8163841u) ^ (u32(c.z) * 0xcb1ab31fu) ^ (octave * 0x9e3779b9u);
    return hash(h);
}

// mirrors texture::billow_octave
fn billow_octave(q: vec3<f32>, t: TextureParams, octave: u32) -> f32 {
    let base = floor(q);
    var sum = 0.0;
    for (var n = 0; n < 27; n++) {
        let d3 = vec3<i32>(n % 3 - 1, (n / 3) % 3 - 1, n / 9 - 1);
        let c = vec3<i32>(i32(base.x) + d3.x, i32(base.y) + d3.y, i32(base.z) + d3.z);
        let h = cell_hash(c, octave);
        let h1 = hash(h ^ 0x68e31da4u);
        let h2 = hash(h1 ^ 0xb5297a4du);
        let h3 = hash(h2 ^ 0x1b56c4e9u);
        let h4 = hash(h3 ^ 0x7f4a7c15u);
        let h5 = hash(h4 ^ 0x2545f491u);
        let present = select(0.0, 1.0, unit(h) < t.billow.x);
        let jitter = vec3<f32>(unit(h1), unit(h2), unit(h3)) - 0.5;
        let centre = vec3<f32>(c) + 0.5 + jitter * t.billow.w;
        let radius = max(1.0 - t.billow.z * unit(h4), 0.05);
        let d = min(length(q - centre) / radius, 1.0);
        var profile = (1.0 - d) * (1.0 - d);
        switch t.falloff {
            case 0u: { profile = 1.0 - d; }
            case 1u: { profile = 1.0 - d * d * (3.0 - 2.0 * d); }
            case 3u: { profile = 4.0 * d * (1.0 - d); }
            default: {}
        }
        sum += present * profile * (1.0 - t.billow.y * unit(h5));
    }
    return sum;
}

// mirrors texture::wave_octave
fn wave_octave(q: vec3<f32>, t: TextureParams) -> f32 {
    let n = t.waves;
    var sum = 0.0;
    for (var k = 0u; k < n; k++) {
        let z = 1.0 - (2.0 * f32(k) + 1.0) / f32(n);
        let r = sqrt(max(1.0 - z * z, 0.0));
        let phi = 2.399963 * f32(k);
        let d = vec3<f32>(r * cos(phi), r * sin(phi), z);
        sum += cos(TAU * dot(q, d) + t.time);
    }
    return sum / f32(n);
}

// mirrors texture::lookup_point
fn texture_point(t: TextureParams, local: vec3<f32>, velocity: vec3<f32>) -> vec3<f32> {
    var l = local;
    if t.grid_coordinates != 0u {
        l -= velocity * (t.coordinate_speed * t.time);
    }
    var p = t.lookup * (l - t.origin);
    if t.implode != 0.0 {
        let r = p - t.implode_center;
        let len = length(r);
        if len > 1e-6 {
            p = t.implode_center + r * pow(len, -t.implode);
        }
    }
    return p;
}

// mirrors texture::evaluate
fn texture_value(t: TextureParams, p: vec3<f32>) -> f32 {
    var q = p;
    if t.kind == TEXTURE_WISPY {
        let h = p * 0.5;
        q += WISPY_WARP * vec3<f32>(perlin3(h + WISPY_OFFSET_0), perlin3(h + WISPY_OFFSET_1), perlin3(h + WISPY_OFFSET_2));
    }
    if t.kind != TEXTURE_SPACE_TIME && t.kind != TEXTURE_VOLUME_WAVE {
        q += TIME_DIRECTION * t.time;
    }
    var sum = 0.0;
    var a = 1.0;
    var f = t.shape.w;
    for (var octave = 0u; octave < t.octaves; octave++) {
        let x = q * f;
        var n: f32;
        switch t.kind {
            case 1u: { n = billow_octave(x, t, octave); }
            case 2u: { n = wave_octave(x, t); }
            case 4u: { n = perlin4(vec4<f32>(x, t.time * f)); }
            default: { n = perlin3(x); }
        }
        if t.inflection != 0u {
            n = abs(n);
        }
        sum += a * n;
        a *= t.shape.y;
        f *= t.frequency_ratio;
    }
    var v: f32;
    if t.inflection != 0u || t.kind == TEXTURE_BILLOW {
        v = t.shape.z + t.shape.x * sum;
    } else {
        v = t.shape.z + 0.5 + 0.5 * t.shape.x * sum;
    }
    v = clamp(v, 0.0, 1.0);
    return select(v, 1.0 - v, t.invert != 0u);
}
