//! Perlin's improved noise in 3 and 4 dimensions on one shuffled lattice table: what Maya's
//! Perlin, Wispy and Space Time textures are made of (crate::texture). The GPU reads the same
//! table, which Rust emits into the shader prelude ([`PERMUTATION`]).

use glam::{Vec3, Vec4};

/// The 256-entry permutation of the noise lattice (doubled to 512 so indices never wrap),
/// shuffled once from a fixed seed. Both renderers use this table.
pub static PERMUTATION: std::sync::LazyLock<[u32; 512]> = std::sync::LazyLock::new(|| {
    let mut p: [u32; 256] = std::array::from_fn(|i| i as u32);
    // Fisher–Yates with the lowbias32 hash as the random source
    for i in (1..256).rev() {
        let j = (crate::generate::lowbias32(0x6e69_6d62 ^ i as u32) % (i as u32 + 1)) as usize;
        p.swap(i, j);
    }
    std::array::from_fn(|i| p[i & 255])
});

fn perm(i: i32) -> i32 {
    PERMUTATION[(i & 511) as usize] as i32
}

/// Perlin's quintic fade.
fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + t * (b - a)
}

/// The gradient of lattice hash `h` dotted with (x, y, z): 12 edge directions (Perlin 2002).
fn grad3(h: i32, x: f32, y: f32, z: f32) -> f32 {
    let h = h & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// The gradient of lattice hash `h` dotted with (x, y, z, w): 32 directions (three of the four
/// axes, signs from the hash).
fn grad4(h: i32, x: f32, y: f32, z: f32, w: f32) -> f32 {
    let h = h & 31;
    let a = if h < 24 { x } else { y };
    let b = if h < 16 { y } else { z };
    let c = if h < 8 { z } else { w };
    (if h & 1 == 0 { a } else { -a })
        + (if h & 2 == 0 { b } else { -b })
        + (if h & 4 == 0 { c } else { -c })
}

/// Improved Perlin noise in 3D, in about [−1, 1].
pub fn perlin3(p: Vec3) -> f32 {
    let f = p.floor();
    let (xi, yi, zi) = (f.x as i32 & 255, f.y as i32 & 255, f.z as i32 & 255);
    let (x, y, z) = (p.x - f.x, p.y - f.y, p.z - f.z);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = perm(xi) + yi;
    let (aa, ab) = (perm(a) + zi, perm(a + 1) + zi);
    let b = perm(xi + 1) + yi;
    let (ba, bb) = (perm(b) + zi, perm(b + 1) + zi);
    lerp(
        lerp(
            lerp(grad3(perm(aa), x, y, z), grad3(perm(ba), x - 1.0, y, z), u),
            lerp(
                grad3(perm(ab), x, y - 1.0, z),
                grad3(perm(bb), x - 1.0, y - 1.0, z),
                u,
            ),
            v,
        ),
        lerp(
            lerp(
                grad3(perm(aa + 1), x, y, z - 1.0),
                grad3(perm(ba + 1), x - 1.0, y, z - 1.0),
                u,
            ),
            lerp(
                grad3(perm(ab + 1), x, y - 1.0, z - 1.0),
                grad3(perm(bb + 1), x - 1.0, y - 1.0, z - 1.0),
                u,
            ),
            v,
        ),
        w,
    )
}

/// Perlin noise in 4D, in about [−1, 1] (Space Time).
pub fn perlin4(p: Vec4) -> f32 {
    let f = p.floor();
    let i = [
        f.x as i32 & 255,
        f.y as i32 & 255,
        f.z as i32 & 255,
        f.w as i32 & 255,
    ];
    let r = p - f;
    let s = [fade(r.x), fade(r.y), fade(r.z), fade(r.w)];
    // the 16 corners, blended w-major like the 3D case
    let corner = |cx: i32, cy: i32, cz: i32, cw: i32| {
        let h = perm(perm(perm(perm(i[0] + cx) + i[1] + cy) + i[2] + cz) + i[3] + cw);
        grad4(
            h,
            r.x - cx as f32,
            r.y - cy as f32,
            r.z - cz as f32,
            r.w - cw as f32,
        )
    };
    let cube = |cw: i32| {
        lerp(
            lerp(
                lerp(corner(0, 0, 0, cw), corner(1, 0, 0, cw), s[0]),
                lerp(corner(0, 1, 0, cw), corner(1, 1, 0, cw), s[0]),
                s[1],
            ),
            lerp(
                lerp(corner(0, 0, 1, cw), corner(1, 0, 1, cw), s[0]),
                lerp(corner(0, 1, 1, cw), corner(1, 1, 1, cw), s[0]),
                s[1],
            ),
            s[2],
        )
    };
    lerp(cube(0), cube(1), s[3])
}
