//! Image agreement: the GPU march against the CPU reference on whole scenes, sample for sample
//! (no jitter: pixel centres, the same march offsets; the reference traces every shadow ray, the
//! GPU reads its light cache). On failure the images go to target/test-output/.

use nimbus_gpu::{frame, testing};
use nimbus_reference::Options;
use nimbus_scene::image::Image;
use nimbus_scene::scene::{NoFiles, Scene, SceneFile};
use std::path::Path;

/// Each scene and its PSNR floor (dB) against the reference, in one table: a few dB under what it
/// measures on lavapipe (docs/fidelity.md), 10 % under where agreement is to float rounding
/// (a GPU's own filtering and transcendentals may round differently).
const SCENES: [(&str, &str, f64); 17] = [
    (
        "s1a",
        include_str!("../../../examples/s1a-emission/scene.toml"),
        100.0,
    ),
    ("fire-unshadowed", FIRE, 85.0),
    ("overlap", OVERLAP, 67.0),
    ("inside", INSIDE, 125.0),
    ("rotated-scaled", ROTATED, 103.0),
    ("point-and-spot", LIGHTS, 83.0),
    (
        "s1b-self-shadowed",
        include_str!("../../../examples/s1-smoke/scene.toml"),
        60.0,
    ),
    ("fire-shadowed", FIRE_SHADOWED, 54.0),
    ("cross-shadow", CROSS, 50.0),
    ("point-spot-shadowed", LIGHTS_SHADOWED, 43.0),
    ("builtin-light", BUILTIN, 48.0),
    ("smooth", SMOOTH, 54.0),
    ("texture-perlin", TEXTURE_PERLIN, 67.0),
    ("texture-billow", TEXTURE_BILLOW, 50.0),
    ("texture-volume-wave", TEXTURE_WAVE, 95.0),
    ("texture-wispy", TEXTURE_WISPY, 54.0),
    ("texture-space-time", TEXTURE_SPACE_TIME, 59.0),
];

// Textured clouds: a constant-opacity box whose opacity (and so its self-shadowing) comes from
// the texture, lit by one light.
const TEXTURE_PERLIN: &str = r#"
[camera]
eye = [0.0, 0.4, 2.2]
[[container]]
generator = { kind = "s1_smoke", resolution = 32 }
[container.shading]
opacity_input = "constant"
opacity = [{ position = 0.3, value = 0.0 }, { position = 0.8, value = 0.6, interp = "smooth" }, { position = 1.0, value = 0.7 }]
self_shadowing = true
dropoff_shape = "sphere"
edge_dropoff = 0.3
[container.shading.texture]
texture_type = "perlin"
opacity_texture = true
depth_max = 4
frequency = 3.0
texture_time = 0.4
[[light]]
type = "directional"
direction = [0.3, -1.0, -0.4]
"#;

const TEXTURE_BILLOW: &str = r#"
[camera]
eye = [0.0, 0.4, 2.2]
[[container]]
generator = { kind = "s1_smoke", resolution = 32 }
[container.shading]
opacity_input = "constant"
opacity = [{ position = 0.0, value = 0.0 }, { position = 1.0, value = 1.0 }]
color_input = "constant"
color = [{ position = 0.0, value = [0.2, 0.3, 0.6] }, { position = 1.0, value = [1.0, 0.95, 0.9] }]
self_shadowing = true
dropoff_shape = "cube"
[container.shading.texture]
texture_type = "billow"
opacity_texture = true
color_texture = true
color_tex_gain = 0.5
depth_max = 2
frequency = 2.5
size_rand = 0.4
billow_density = 0.9
falloff = "smooth"
[[light]]
type = "point"
position = [1.0, 1.2, 1.0]
intensity = 3.0
decay_rate = "linear"
"#;

const TEXTURE_WAVE: &str = r#"
[camera]
eye = [0.0, 0.4, 2.2]
[[container]]
generator = { kind = "fire_ball", resolution = 32 }
[container.shading]
density_scale = 2.0
incandescence_input = "temperature"
[container.shading.texture]
texture_type = "volume_wave"
incand_texture = true
opacity_texture = true
opacity_tex_gain = 0.5
num_waves = 7
frequency = 2.0
depth_max = 3
[[light]]
type = "directional"
direction = [0.0, -1.0, -0.2]
"#;

const TEXTURE_WISPY: &str = r#"
[camera]
eye = [0.0, 0.4, 2.2]
[[container]]
generator = { kind = "smoke_plume", resolution = 32 }
[container.shading]
density_scale = 3.0
self_shadowing = true
[container.shading.texture]
texture_type = "wispy"
opacity_texture = true
inflection = true
depth_max = 3
frequency = 4.0
texture_rotate = [20.0, 0.0, 10.0]
[[light]]
type = "spot"
position = [-1.0, 1.5, 1.5]
target = [0.0, 0.0, 0.0]
cone_angle = 50.0
intensity = 2.0
"#;

const TEXTURE_SPACE_TIME: &str = r#"
[camera]
eye = [0.0, 0.4, 2.2]
[[container]]
generator = { kind = "smoke_plume", resolution = 32, seed = 4 }
[container.shading]
density_scale = 3.0
self_shadowing = true
[container.shading.texture]
texture_type = "space_time"
opacity_texture = true
invert_texture = true
depth_max = 3
frequency = 3.0
texture_time = 1.7
coordinate_method = "grid"
[[light]]
type = "directional"
direction = [0.5, -1.0, -0.3]
"#;

const FIRE_SHADOWED: &str = r#"
[camera]
eye = [0.95, 0.55, 1.3]
[[container]]
generator = { kind = "fire_ball", resolution = 48, seed = 3 }
[container.shading]
density_scale = 2.5
self_shadowing = true
shadow_opacity = 0.7
incandescence_input = "temperature"
incandescence = [{ position = 0.0, value = [0.0, 0.0, 0.0] }, { position = 0.5, value = [1.5, 0.3, 0.0], interp = "smooth" }, { position = 1.0, value = [4.0, 2.5, 0.8] }]
transparency = [0.3, 0.4, 0.6]
[[light]]
type = "directional"
direction = [-0.6, -1.0, -0.4]
intensity = 1.5
"#;

// A dense slab between a light and a plume: the plume sits in the slab's shadow.
const CROSS: &str = r#"
[camera]
eye = [0.0, 0.6, 3.0]
[[container]]
name = "slab"
generator = { kind = "s1_smoke", resolution = 40 }
translate = [0.0, 0.9, 0.0]
dimensions = [1.2, 0.3, 1.2]
[container.shading]
density_scale = 6.0
opacity_input = "constant"
opacity = [{ position = 0.0, value = 0.4 }]
self_shadowing = true
[[container]]
name = "plume"
generator = { kind = "smoke_plume", resolution = 40, seed = 2 }
[container.shading]
density_scale = 3.0
self_shadowing = false
[[light]]
type = "directional"
direction = [0.2, -1.0, -0.1]
intensity = 1.5
"#;

const LIGHTS_SHADOWED: &str = r#"
[camera]
eye = [0.0, 0.5, 2.5]
[[container]]
generator = { kind = "smoke_plume", resolution = 40 }
[container.shading]
density_scale = 3.0
self_shadowing = true
[[light]]
type = "point"
position = [1.0, 0.5, 1.0]
intensity = 3.0
decay_rate = "quadratic"
color = [1.0, 0.5, 0.2]
[[light]]
type = "spot"
position = [-1.0, 1.5, 1.0]
target = [0.0, 0.0, 0.0]
cone_angle = 40.0
penumbra_angle = 8.0
dropoff = 2.0
intensity = 2.0
[[light]]
type = "point"
position = [0.05, -0.1, 0.0]
intensity = 0.3
decay_rate = "linear"
"#;

const BUILTIN: &str = r#"
[camera]
eye = [0.9, 0.4, 1.6]
[[container]]
generator = { kind = "smoke_plume", resolution = 40, seed = 5 }
[container.shading]
density_scale = 4.0
real_lights = false
self_shadowing = true
directional_light = [0.5, 0.8, 0.5]
light_brightness = 1.2
ambient_brightness = 0.1
"#;

const SMOOTH: &str = r#"
[camera]
eye = [0.0, 0.3, 1.8]
[[container]]
generator = { kind = "fire_ball", resolution = 24, seed = 7 }
[container.shading]
render_interpolator = "smooth"
density_scale = 3.0
self_shadowing = true
[[light]]
type = "directional"
direction = [0.5, -1.0, -0.3]
"#;

const FIRE: &str = r#"
[camera]
eye = [0.95, 0.55, 1.3]
[[container]]
generator = { kind = "fire_ball", resolution = 48, seed = 3 }
[container.shading]
density_scale = 1.5
opacity = [{ position = 0.0, value = 0.0, interp = "smooth" }, { position = 0.6, value = 0.8 }, { position = 1.0, value = 1.0 }]
color_input = "density"
color = [{ position = 0.0, value = [0.25, 0.22, 0.2] }, { position = 1.0, value = [0.05, 0.045, 0.04] }]
incandescence_input_bias = 0.2
incandescence = [{ position = 0.0, value = [0.0, 0.0, 0.0] }, { position = 0.35, value = [1.2, 0.15, 0.0], interp = "smooth" }, { position = 0.7, value = [3.0, 1.1, 0.1], interp = "spline" }, { position = 1.0, value = [5.0, 4.2, 2.5] }]
dropoff_shape = "sphere"
edge_dropoff = 0.2
[[light]]
type = "directional"
direction = [-0.6, -1.0, -0.4]
"#;

const OVERLAP: &str = r#"
[camera]
eye = [0.0, 0.4, 3.0]
[[container]]
generator = { kind = "s1_smoke", resolution = 48 }
translate = [-0.25, 0.0, 0.0]
[container.shading]
density_scale = 4.0
transparency = [0.2, 0.3, 0.5]
[[container]]
generator = { kind = "smoke_plume", resolution = 40, seed = 2 }
translate = [0.3, 0.0, 0.1]
[container.shading]
density_scale = 3.0
color = [{ position = 0.0, value = [1.0, 0.6, 0.3] }]
dropoff_shape = "double_cone"
"#;

const INSIDE: &str = r#"
[camera]
eye = [0.05, 0.0, 0.1]
target = [0.0, 0.0, -1.0]
[[container]]
generator = { kind = "s1_smoke", resolution = 40 }
dimensions = [2.0, 2.0, 2.0]
[container.shading]
density_scale = 2.0
opacity_input = "center_gradient"
opacity_input_bias = 0.3
dropoff_shape = "off"
"#;

const ROTATED: &str = r#"
[camera]
eye = [1.3, 0.7, 1.7]
[[container]]
generator = { kind = "fire_ball", resolution = 40 }
rotate = [30.0, 45.0, 10.0]
rotate_order = "zxy"
scale = [1.5, 0.6, 1.0]
dimensions = [1.0, 0.8, 1.2]
[container.shading]
density_scale = 6.0
incandescence_input = "fuel"
color_input = "y_gradient"
color = [{ position = 0.0, value = [0.2, 0.4, 1.0] }, { position = 1.0, value = [1.0, 1.0, 0.8], interp = "smooth" }]
dropoff_shape = "cube"
edge_dropoff = 0.3
"#;

const LIGHTS: &str = r#"
[camera]
eye = [0.0, 0.5, 2.5]
[[container]]
generator = { kind = "smoke_plume", resolution = 40 }
[container.shading]
density_scale = 2.0
[[light]]
type = "point"
position = [1.0, 0.5, 1.0]
intensity = 3.0
decay_rate = "quadratic"
color = [1.0, 0.5, 0.2]
[[light]]
type = "spot"
position = [-1.0, 1.5, 1.0]
target = [0.0, 0.0, 0.0]
cone_angle = 30.0
penumbra_angle = 8.0
dropoff = 2.0
intensity = 2.0
[[light]]
type = "ambient"
intensity = 0.1
"#;

fn scene(name: &str, text: &str) -> Scene {
    let path = Path::new(name);
    let mut file = SceneFile::parse(text, path).unwrap();
    file.render.resolution = [160, 120];
    let mut scene = file.resolve(path, &NoFiles).unwrap();
    scene.render.jitter = false;
    scene.render.spp = 1;
    scene
}

fn write_evidence(name: &str, gpu: &Image, reference: &Image) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output");
    std::fs::create_dir_all(&dir).unwrap();
    let write_png = |suffix: &str, image: &Image| {
        let path = dir.join(format!("{name}-{suffix}.ppm"));
        // plain PPM: nimbus-gpu does not depend on the io crate
        let mut bytes = format!("P6\n{} {}\n255\n", image.width, image.height).into_bytes();
        for p in &image.pixels {
            bytes.extend(
                p[..3]
                    .iter()
                    .map(|v| (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0) as u8),
            );
        }
        std::fs::write(&path, bytes).unwrap();
    };
    write_png("gpu", gpu);
    write_png("reference", reference);
    write_png("diff", &gpu.heat_map(reference, 0.05).unwrap());
    dir
}

/// Renders `scene` on the GPU and holds it to `reference` at `floor` dB: the failure, with the
/// images written as evidence, or None.
fn compare(
    gpu: &nimbus_gpu::Gpu,
    name: &str,
    scene: &Scene,
    reference: &Image,
    floor: f64,
) -> Option<String> {
    let image = frame::render(gpu, scene, &frame::Options::default()).unwrap();
    let d = image.difference(reference).unwrap();
    eprintln!(
        "{name}: PSNR {:.2} dB (floor {floor}), max abs {:.4}",
        d.psnr, d.max_abs
    );
    (d.psnr < floor).then(|| {
        let dir = write_evidence(name, &image, reference);
        format!(
            "{name}: {:.2} dB < {floor} dB (images in {})",
            d.psnr,
            dir.display()
        )
    })
}

#[test]
fn gpu_images_agree_with_the_reference() {
    let Some(gpu) = testing::device("gpu_images_agree_with_the_reference") else {
        return;
    };
    let mut failures = Vec::new();
    for (name, text, threshold) in SCENES {
        let scene = scene(name, text);
        let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
        let coverage = reference
            .pixels
            .iter()
            .map(|p| f64::from(p[3]))
            .sum::<f64>()
            / reference.pixels.len() as f64;
        assert!(
            coverage > 0.02,
            "{name}: the scene shows almost nothing (mean alpha {coverage})"
        );
        failures.extend(compare(&gpu, name, &scene, &reference, threshold));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A homogeneous box whose optical depth across is `depth`, lit from off the voxel lattice:
/// the lit faces, the shadowed interior and the terminator.
fn slab(depth: f64) -> String {
    let tau = 1.0 / (1.0 + depth);
    format!(
        r#"
[camera]
eye = [1.6, 0.9, 2.4]
[[container]]
generator = {{ kind = "s1_smoke", resolution = 32 }}
[container.shading]
opacity_input = "constant"
opacity = [{{ position = 0.0, value = 1.0 }}]
transparency = [{tau}, {tau}, {tau}]
dropoff_shape = "off"
self_shadowing = true
shadow_opacity = 0.5
[[light]]
type = "directional"
direction = [-0.7, -1.0, -0.3]
"#
    )
}

/// Shadows held to the reference from thin to opaque: optical depth 1, 10, 100 and 1000 across
/// the container (one step holds 0.03 to 31 of it), each with its own floor a few dB under its
/// measured PSNR (the darkening the light cache used to show in dense media, docs/fidelity.md).
#[test]
fn shadows_agree_across_optical_depth() {
    let Some(gpu) = testing::device("shadows_agree_across_optical_depth") else {
        return;
    };
    let mut failures = Vec::new();
    for (depth, floor) in [(1.0, 57.0), (10.0, 50.0), (100.0, 140.0), (1000.0, 140.0)] {
        let name = format!("slab-depth-{depth}");
        let scene = scene(&name, &slab(depth));
        let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
        failures.extend(compare(&gpu, &name, &scene, &reference, floor));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A finer light cache instead of near samples (nimbus_gpu's cache rules: a dense receiver that
/// fades out towards its faces, lit by a directional light): a 32³ box of opacity 1 inside a
/// sphere dropoff at 0.94 a step (4 cells a voxel; the light lands on the cache's vertices) and
/// at 0.31 a step off the lattice (2 cells a voxel, a ray a vertex), held to the reference.
#[test]
fn a_finer_light_cache_agrees_with_the_reference() {
    let Some(gpu) = testing::device("a_finer_light_cache_agrees_with_the_reference") else {
        return;
    };
    let mut failures = Vec::new();
    for (depth, direction, floor) in [
        (30.0, "[1.0, -1.0, -0.5]", FINER_ALIGNED),
        (10.0, "[-0.7, -1.0, -0.3]", FINER_OFF_LATTICE),
    ] {
        let name = format!("finer-cache-depth-{depth}");
        let text = slab(depth)
            .replace(
                "dropoff_shape = \"off\"",
                "dropoff_shape = \"sphere\"\nedge_dropoff = 0.3",
            )
            .replace("[-0.7, -1.0, -0.3]", direction);
        let scene = scene(&name, &text);
        let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
        failures.extend(compare(&gpu, &name, &scene, &reference, floor));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
/// Measured 64.3 dB (with near samples at one cell a voxel instead: 58.1 dB).
const FINER_ALIGNED: f64 = 61.0;
/// Measured 70.9 dB (near samples: 64.4 dB).
const FINER_OFF_LATTICE: f64 = 67.0;

/// A grid over the adapter's 3D texture limit is refused with an error naming the container, its
/// size and the limit (not a panic or a validation crash).
/// `--fluid-scale`: the volume pass at a fraction of the size, brought to the output size by the
/// GPU's upsample pass exactly as `Image::upsample` does it on the CPU.
#[test]
fn the_upsample_pass_is_image_upsample() {
    let Some(gpu) = testing::device("the_upsample_pass_is_image_upsample") else {
        return;
    };
    let scene = scene("fire-shadowed", FIRE_SHADOWED);
    for scale in [0.5, 0.37] {
        let options = frame::Options {
            fluid_scale: scale,
            ..Default::default()
        };
        let mut p = frame::Prepared::new(&gpu, &scene, &options).unwrap();
        for sample in 0..3 {
            p.march(sample).unwrap();
        }
        let small = p.read_volume(3).unwrap();
        assert!(
            small.width < scene.render.width,
            "{scale}: the pass ran at full size"
        );
        let on_cpu = small.upsample(scene.render.width, scene.render.height);
        let on_gpu = p.read(3).unwrap();
        let d = on_gpu.difference(&on_cpu).expect("the output size");
        assert!(d.max_abs < 1e-6 && d.max_alpha < 1e-6, "{scale}: {d:?}");
        assert!(
            on_gpu.pixels.iter().any(|p| p[3] > 0.1),
            "{scale}: an empty image"
        );
    }
}

/// The speed input and a texture in grid coordinates read the velocity grid scaled by the record's
/// velocity_scale (the atlas holds the velocity as it is): GPU against the reference.
#[test]
fn velocity_scale_reaches_the_speed_input_and_grid_coordinates() {
    let Some(gpu) = testing::device("velocity_scale_reaches_the_speed_input_and_grid_coordinates")
    else {
        return;
    };
    let text = FIRE.replace(
        "incandescence_input_bias = 0.2",
        "incandescence_input = \"speed\"\nvelocity_scale = [3.0, 0.5, 1.5]",
    ) + "[container.shading.texture]\ntexture_type = \"perlin\"\nopacity_texture = true\ncoordinate_method = \"grid\"\ncoordinate_speed = 0.4\ntexture_time = 1.5\n";
    let mut scene = scene("speed", &text);
    let c = &mut scene.containers[0];
    let r = c.resolution;
    let velocity = nimbus_scene::grid::VectorGrid::from_fn(r, |i, j, k| {
        let f = |v: u32, n: u32| v as f32 / n as f32 - 0.5;
        [f(j, r.y), -f(i, r.x), 0.3 * f(k, r.z)]
    })
    .unwrap();
    let mut grids = (*c.grids).clone();
    grids.velocity = Some(velocity);
    c.grids = std::sync::Arc::new(grids);
    let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
    if let Some(failure) = compare(&gpu, "speed", &scene, &reference, 88.0) {
        panic!("{failure}");
    }
}

#[test]
fn a_grid_over_the_texture_limit_is_a_clear_error() {
    let Some(gpu) = testing::device("a_grid_over_the_texture_limit_is_a_clear_error") else {
        return;
    };
    let mut scene = scene("tall", FIRE);
    let limit = gpu.limits.max_texture_dimension_3d;
    let r = glam::UVec3::new(2, 2, limit + 1);
    let grid = nimbus_scene::grid::ScalarGrid::from_fn(r, |_, _, k| (k % 2) as f32).unwrap();
    let c = &mut scene.containers[0];
    c.name = "tall".into();
    c.resolution = r;
    c.grids = std::sync::Arc::new(nimbus_scene::grid::Grids {
        density: Some(grid),
        ..Default::default()
    });
    let message = match frame::render(&gpu, &scene, &frame::Options::default()) {
        Ok(_) => panic!("a {r} grid rendered on a {limit} limit"),
        Err(e) => e.to_string(),
    };
    for part in ["tall", &format!("{}", limit + 1), &format!("{limit}")] {
        assert!(message.contains(part), "`{message}` does not name {part}");
    }
}

/// The visibility pass draws at the output size: an image with meshes past the adapter's 2D
/// texture size is refused by name, not a validation panic.
#[test]
fn an_image_with_meshes_over_the_texture_limit_is_a_clear_error() {
    let Some(gpu) = testing::device("an_image_with_meshes_over_the_texture_limit_is_a_clear_error")
    else {
        return;
    };
    let limit = gpu.limits.max_texture_dimension_2d;
    let mut boxed = box_on_floor(BOX_LIGHTS);
    (boxed.render.width, boxed.render.height, boxed.render.spp) = (limit + 1, 1, 1);
    let message = match frame::render(&gpu, &boxed, &frame::Options::default()) {
        Ok(_) => panic!(
            "a {}x1 image with meshes rendered on a {limit} limit",
            limit + 1
        ),
        Err(e) => e.to_string(),
    };
    for part in [format!("{}x1", limit + 1), format!("{limit} pixels")] {
        assert!(message.contains(&part), "`{message}` does not name {part}");
    }
}

/// How the Fourier opacity map's size and harmonic count trade error for time on the
/// self-shadowed benchmark smoke (run by hand: `cargo test --release -p nimbus-gpu --test images
/// -- --ignored --nocapture`; the table is in docs/performance.md §shadows).
#[test]
#[ignore = "a measurement, not a check"]
fn fourier_opacity_map_sweep() {
    let Some(gpu) = testing::device("fourier_opacity_map_sweep") else {
        return;
    };
    let mut scene = scene("s1b", include_str!("../../../examples/s1-smoke/scene.toml"));
    scene.render.width = 400;
    scene.render.height = 300;
    let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
    eprintln!(
        "| map size | harmonics | PSNR vs exact shadow rays | max abs | maps + cache + compile |"
    );
    eprintln!("|---|---|---|---|---|");
    for size in [128, 256, 512] {
        for harmonics in [2, 4, 8, 12] {
            let options = frame::Options {
                shadows: nimbus_gpu::shadow::Method::FourierOpacityMaps,
                maps: nimbus_gpu::shadow::MapOptions { size, harmonics },
                ..Default::default()
            };
            let mut prepared = frame::Prepared::new(&gpu, &scene, &options).unwrap();
            let image = prepared.render(1).unwrap();
            let d = image.difference(&reference).unwrap();
            eprintln!(
                "| {size} | {harmonics} | {:.2} dB | {:.4} | {:.0} ms |",
                d.psnr,
                d.max_abs,
                prepared.timings.light_cache() * 1e3
            );
        }
    }
}

/// The Fourier opacity maps (`shadow::Method::FourierOpacityMaps`, kept beside the exact cache)
/// still fill the light cache: S1b held to the reference at a floor a few dB under its measured
/// 44.4 dB, and not the exact cache's image (64.5 dB against the reference), so the method is
/// not silently ignored.
#[test]
fn fourier_opacity_maps_fill_the_light_cache() {
    let Some(gpu) = testing::device("fourier_opacity_maps_fill_the_light_cache") else {
        return;
    };
    let scene = scene("s1b", include_str!("../../../examples/s1-smoke/scene.toml"));
    let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
    let maps = frame::Options {
        shadows: nimbus_gpu::shadow::Method::FourierOpacityMaps,
        ..Default::default()
    };
    let image = frame::render(&gpu, &scene, &maps).unwrap();
    let exact = frame::render(&gpu, &scene, &frame::Options::default()).unwrap();
    let d = image.difference(&reference).unwrap();
    let e = image.difference(&exact).unwrap();
    eprintln!(
        "opacity maps: {:.2} dB against the reference, {:.2} dB against the exact cache",
        d.psnr, e.psnr
    );
    assert!(d.psnr > 41.0, "opacity maps against the reference: {d:?}");
    assert!(
        e.psnr < 60.0,
        "the opacity maps made the exact cache's image: {e:?}"
    );
}

/// shadow_diffusion softens the shadow the slab casts on the plume: the image changes, but only
/// near shadow edges (the reference has no diffusion, so this holds the GPU to itself).
#[test]
fn shadow_diffusion_softens_shadows() {
    let Some(gpu) = testing::device("shadow_diffusion_softens_shadows") else {
        return;
    };
    let sharp = scene("cross", CROSS);
    let mut soft = sharp.clone();
    for c in &mut soft.containers {
        c.shading.shadow_diffusion = 1.0;
    }
    let options = frame::Options::default();
    let a = frame::render(&gpu, &sharp, &options).unwrap();
    let b = frame::render(&gpu, &soft, &options).unwrap();
    let d = a.difference(&b).unwrap();
    eprintln!(
        "diffusion 1 vs 0: max abs {:.4}, PSNR {:.1} dB",
        d.max_abs, d.psnr
    );
    assert!(d.max_abs > 0.01, "shadow_diffusion changed nothing: {d:?}");
    assert!(d.psnr > 25.0, "shadow_diffusion changed too much: {d:?}");
}

/// A quad of side `size` at height y, facing up (two triangles), in `material`.
fn floor(y: f32, size: f32, material: nimbus_scene::mesh::Material) -> nimbus_scene::mesh::Mesh {
    let h = 0.5 * size;
    let p = [(-h, -h), (h, -h), (h, h), (-h, h)].map(|(x, z)| glam::Vec3::new(x, y, z));
    nimbus_scene::mesh::Mesh::new(
        "floor".into(),
        p.to_vec(),
        None,
        vec![[0, 2, 1], [0, 3, 2]],
        material,
    )
    .unwrap()
}

/// A box from `lo` to `hi`, faceted (every face its own vertices).
fn cube(
    lo: glam::Vec3,
    hi: glam::Vec3,
    material: nimbus_scene::mesh::Material,
) -> nimbus_scene::mesh::Mesh {
    let corner = |i: u32| {
        glam::Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for f in faces {
        let base = positions.len() as u32;
        positions.extend(f.map(corner));
        triangles.push([base, base + 1, base + 2]);
        triangles.push([base, base + 2, base + 3]);
    }
    nimbus_scene::mesh::Mesh::new("cube".into(), positions, None, triangles, material).unwrap()
}

/// An n × n checker of two colours (sRGB bytes), a texel a square.
fn checker(n: u32, a: [u8; 4], b: [u8; 4]) -> std::sync::Arc<nimbus_scene::mesh::Texture> {
    std::sync::Arc::new(nimbus_scene::mesh::Texture {
        name: "checker".into(),
        width: n,
        height: n,
        texels: (0..n * n)
            .map(|i| {
                if (i % n + i / n).is_multiple_of(2) {
                    a
                } else {
                    b
                }
            })
            .collect(),
    })
}

/// Smoke over a floor with a repeating bilinear checker (texture coordinates past 1), and a box
/// with vertex colours, a nearest mirrored checker and a metallic tint: every texture path.
fn textured_in_smoke() -> Scene {
    use nimbus_scene::mesh::{ColorMap, Material, Wrap};
    let mut smoke = scene("textured meshes in smoke", LIGHTS_SHADOWED);
    let mut ground = floor(
        -0.55,
        3.0,
        Material {
            color: glam::Vec3::splat(0.9),
            diffuse: 1.0,
            color_map: Some(ColorMap {
                texture: checker(8, [230, 220, 200, 255], [40, 60, 120, 255]),
                wrap: [Wrap::Repeat; 2],
                nearest: false,
            }),
            ..Material::default()
        },
    );
    let uvs =
        [(-0.5, -0.5), (2.5, -0.5), (2.5, 2.5), (-0.5, 2.5)].map(|(u, v)| glam::Vec2::new(u, v));
    ground = ground.with_uvs(uvs.to_vec()).unwrap();
    smoke.meshes.push(ground);
    let mut boxed = cube(
        glam::Vec3::new(0.1, -0.55, 0.1),
        glam::Vec3::new(0.45, -0.1, 0.45),
        Material {
            color: glam::Vec3::splat(0.5),
            diffuse: 1.0,
            specular: glam::Vec3::splat(0.02),
            metal: glam::Vec3::splat(0.5),
            shininess: 40.0,
            color_map: Some(ColorMap {
                texture: checker(4, [255, 40, 40, 255], [250, 250, 90, 255]),
                wrap: [Wrap::Mirror, Wrap::Clamp],
                nearest: true,
            }),
            ..Material::default()
        },
    );
    let n = boxed.positions.len();
    let uvs = (0..n)
        .map(|i| glam::Vec2::new([-0.7, 1.6, 1.6, -0.7][i % 4], [-0.2, -0.2, 1.3, 1.3][i % 4]))
        .collect();
    let colors = (0..n)
        .map(|i| glam::Vec3::new(1.0, 0.4 + 0.1 * (i % 6) as f32, 1.0 - 0.15 * (i % 5) as f32))
        .collect();
    boxed = boxed.with_uvs(uvs).unwrap().with_colors(colors).unwrap();
    smoke.meshes.push(boxed);
    smoke
}

/// A pillar standing in smoke on a floor, lit from the side by a spot (the cache's rays) and a
/// sun (its sweep): a shadow shaft through the smoke.
fn pillar_in_smoke(name: &str, grey: &nimbus_scene::mesh::Material) -> Scene {
    let mut pillar = scene(name, LIGHTS_SHADOWED);
    pillar.lights.push(nimbus_scene::light::Light {
        kind: nimbus_scene::light::LightKind::Directional,
        direction: glam::Vec3::new(-1.0, -0.3, -0.2).normalize(),
        intensity: 0.6,
        ..pillar.lights[0]
    });
    pillar.meshes.push(cube(
        glam::Vec3::new(0.25, -0.6, -0.05),
        glam::Vec3::new(0.35, 0.6, 0.05),
        grey.clone(),
    ));
    pillar.meshes.push(floor(-0.6, 3.0, grey.clone()));
    pillar
}

/// Meshes and fluids together, GPU against the reference without jitter: smoke over a floor it
/// shadows, a box half inside the smoke (the march cut at its faces), a box inside fire, the
/// camera inside the smoke looking at a wall. Each its own floor a few dB under its measure.
#[test]
fn meshes_with_fluids_agree_with_the_reference() {
    let Some(gpu) = testing::device("meshes_with_fluids_agree_with_the_reference") else {
        return;
    };
    use nimbus_scene::mesh::Material;
    let grey = Material {
        color: glam::Vec3::new(0.6, 0.6, 0.55),
        diffuse: 1.0,
        ..Material::default()
    };
    let shiny = Material {
        color: glam::Vec3::new(0.7, 0.2, 0.1),
        diffuse: 0.8,
        specular: glam::Vec3::splat(0.5),
        shininess: 30.0,
        ..Material::default()
    };
    let mut cases = Vec::new();
    let mut smoke = scene("mesh smoke floor", LIGHTS_SHADOWED);
    smoke.meshes.push(floor(-0.55, 3.0, grey.clone()));
    smoke.meshes.push(cube(
        glam::Vec3::new(0.1, -0.55, 0.1),
        glam::Vec3::new(0.45, -0.1, 0.45),
        shiny.clone(),
    ));
    // the box shadows the smoke through the light cache: the shadow's edges are blended over a
    // voxel of the cache (47.2 dB before meshes shadowed fluids, 45.6 after)
    cases.push(("mesh smoke floor", smoke, 42.0));
    let mut fire = scene("mesh in fire", FIRE_SHADOWED);
    fire.meshes.push(cube(
        glam::Vec3::new(-0.15, -0.3, -0.15),
        glam::Vec3::new(0.15, 0.0, 0.15),
        grey.clone(),
    ));
    fire.meshes.push(floor(-0.5, 2.0, grey.clone()));
    cases.push(("mesh in fire", fire, 48.0));
    let mut inside = scene("mesh wall from inside", INSIDE);
    let mut wall = floor(0.0, 4.0, shiny);
    wall = wall.transformed(
        glam::DMat4::from_translation(glam::DVec3::new(0.0, 0.0, -0.3))
            * glam::DMat4::from_rotation_x(std::f64::consts::FRAC_PI_2),
    );
    inside.meshes.push(wall);
    cases.push(("mesh wall from inside", inside, 60.0));
    cases.push(("textured meshes in smoke", textured_in_smoke(), 42.0));
    // a pillar in smoke, lit from the side by a spot (the cache's rays) and a sun (its sweep):
    // a shadow shaft through the smoke
    let pillar = pillar_in_smoke("pillar in smoke", &grey);
    cases.push(("pillar in smoke", pillar, 39.0));
    // and alone, where nothing but the surfaces (their maps, vertex colours, tint) can differ
    let mut textured = textured_in_smoke();
    textured.containers.clear();
    cases.push(("textured meshes", textured, 90.0));
    let mut failures = Vec::new();
    for (name, scene, threshold) in cases {
        let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
        // the surfaces are in the picture: opaque pixels, not all of one colour
        let opaque = reference.pixels.iter().filter(|p| p[3] == 1.0).count();
        assert!(
            opaque > reference.pixels.len() / 10,
            "{name}: only {opaque} opaque pixels"
        );
        let lit = reference
            .pixels
            .iter()
            .filter(|p| p[3] == 1.0 && p[0] > 0.02)
            .count();
        assert!(
            lit > opaque / 4,
            "{name}: the surfaces are dark ({lit} of {opaque})"
        );
        failures.extend(compare(&gpu, name, &scene, &reference, threshold));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// `--fluid-scale 0.5` with meshes inside a fluid: the error against the full-size frame in a
/// 3-pixel band around the meshes' silhouettes over the fluid, beside the error elsewhere over
/// the fluid, for bilinear upsampling and for the depth-aware split march. Depth-aware: the
/// band's error at most twice the error elsewhere (bilinear's band is printed beside it).
#[test]
fn depth_aware_upsampling_leaves_no_halos() {
    let Some(gpu) = testing::device("depth_aware_upsampling_leaves_no_halos") else {
        return;
    };
    use nimbus_scene::mesh::Material;
    let mut smoke = scene("halo", LIGHTS_SHADOWED);
    smoke.render.width = 240;
    smoke.render.height = 180;
    let grey = Material {
        color: glam::Vec3::new(0.6, 0.55, 0.5),
        diffuse: 1.0,
        ..Material::default()
    };
    // two thin posts and a box inside the plume: long silhouettes over the smoke
    for (lo, hi) in [
        ([-0.25, -0.5, 0.0], [-0.18, 0.4, 0.07]),
        ([0.12, -0.5, -0.05], [0.2, 0.5, 0.03]),
        ([-0.1, -0.15, 0.05], [0.08, 0.0, 0.2]),
    ] {
        // casting no shadow: the test is of halos, not of the reduced fluid's own detail (a
        // shadow shaft along each post is sharp where the band is)
        let mut post = cube(glam::Vec3::from(lo), glam::Vec3::from(hi), grey.clone());
        post.casts_shadows = false;
        smoke.meshes.push(post);
    }
    let render = |scene: &Scene, scale: f32, upsampling| {
        let options = frame::Options {
            fluid_scale: scale,
            upsampling,
            ..Default::default()
        };
        frame::render(&gpu, scene, &options).unwrap()
    };
    let truth = render(&smoke, 1.0, frame::Upsampling::DepthAware);
    // where the meshes are (no fluid) and where the fluid is (no meshes)
    let mut meshes_only = smoke.clone();
    meshes_only.containers.clear();
    let coverage = render(&meshes_only, 1.0, frame::Upsampling::DepthAware);
    let mut fluid_only = smoke.clone();
    fluid_only.meshes.clear();
    let fluid = render(&fluid_only, 1.0, frame::Upsampling::DepthAware);
    let (w, h) = (truth.width as i32, truth.height as i32);
    let covered = |x: i32, y: i32| coverage.pixels[(y * w + x) as usize][3] > 0.5;
    let silhouette = |x: i32, y: i32| {
        [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().any(|(dx, dy)| {
            let (u, v) = (x + dx, y + dy);
            u >= 0 && v >= 0 && u < w && v < h && covered(u, v) != covered(x, y)
        })
    };
    let edges: Vec<(i32, i32)> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .filter(|&(x, y)| silhouette(x, y))
        .collect();
    let mut band = vec![false; (w * h) as usize];
    for &(x, y) in &edges {
        for dy in -3..=3 {
            for dx in -3..=3 {
                let (u, v) = (x + dx, y + dy);
                if u >= 0 && v >= 0 && u < w && v < h {
                    band[(v * w + u) as usize] = true;
                }
            }
        }
    }
    let over_fluid = |i: usize| fluid.pixels[i][3] > 0.05;
    let rmse = |image: &Image, in_band: bool| {
        let (mut sum, mut n) = (0.0f64, 0usize);
        for (i, &b) in band.iter().enumerate() {
            if b != in_band || !over_fluid(i) {
                continue;
            }
            for c in 0..3 {
                sum += f64::from(image.pixels[i][c] - truth.pixels[i][c]).powi(2);
            }
            n += 3;
        }
        assert!(
            n > 300,
            "only {} band={in_band} pixels over the fluid",
            n / 3
        );
        (sum / n as f64).sqrt()
    };
    let bilinear = render(&smoke, 0.5, frame::Upsampling::Bilinear);
    let aware = render(&smoke, 0.5, frame::Upsampling::DepthAware);
    let (bb, be) = (rmse(&bilinear, true), rmse(&bilinear, false));
    let (ab, ae) = (rmse(&aware, true), rmse(&aware, false));
    eprintln!(
        "fluid scale 0.5, RMSE against the full-size frame over the fluid: bilinear band {bb:.5} / elsewhere {be:.5} ({:.1}×); depth-aware band {ab:.5} / elsewhere {ae:.5} ({:.1}×)",
        bb / be,
        ab / ae
    );
    assert!(
        ab <= 2.0 * ae,
        "depth-aware: band {ab} > 2 × elsewhere {ae}"
    );
    assert!(
        bb > ab,
        "bilinear's band ({bb}) is no worse than depth-aware's ({ab})"
    );
}

/// A matte grey (the mesh shadow tests' material).
fn grey() -> nimbus_scene::mesh::Material {
    nimbus_scene::mesh::Material {
        color: glam::Vec3::splat(0.7),
        diffuse: 1.0,
        ..nimbus_scene::mesh::Material::default()
    }
}

/// A grey box standing on a grey floor under `lights`.
fn box_on_floor(lights: &str) -> Scene {
    let mut boxed = scene("box on a floor", lights);
    boxed.meshes.push(floor(-0.5, 3.0, grey()));
    boxed.meshes.push(cube(
        glam::Vec3::new(-0.2, -0.5, -0.2),
        glam::Vec3::new(0.2, 0.1, 0.2),
        grey(),
    ));
    boxed
}

/// A spot and a sun over a box on a floor, and a little ambient light (the mesh shadow tests).
const BOX_LIGHTS: &str = r#"
[camera]
eye = [1.6, 1.4, 2.2]
target = [0.0, -0.3, 0.0]
[[light]]
type = "spot"
position = [-1.2, 1.8, 0.8]
target = [0.0, -0.5, 0.0]
cone_angle = 60.0
penumbra_angle = 10.0
intensity = 3.0
[[light]]
type = "directional"
direction = [0.6, -1.0, -0.3]
intensity = 0.5
[[light]]
type = "ambient"
intensity = 0.1
"#;

/// Meshes shadow meshes (ray-traced, both renderers): a box standing on a floor under a spot
/// light and a directional one, GPU against the reference; and a lit floor alone is lit the same
/// everywhere (no shadow acne from the floor shadowing itself).
#[test]
fn meshes_shadow_meshes_alike_and_without_acne() {
    let Some(gpu) = testing::device("meshes_shadow_meshes_alike_and_without_acne") else {
        return;
    };
    let grey = grey();
    let boxed = box_on_floor(BOX_LIGHTS);
    let reference = nimbus_reference::render(&boxed, &Options::default(), &|_| {});
    // the box's shadow is in the picture: floor pixels at the ambient level alone
    let ambient = 0.1 * 0.7;
    let dark = reference
        .pixels
        .iter()
        .filter(|p| p[3] == 1.0 && (p[0] - ambient).abs() < 1e-3)
        .count();
    assert!(
        dark > 200,
        "no shadow on the floor ({dark} pixels at the ambient level)"
    );
    let shadowed = dark;
    let mut failures = Vec::new();
    failures.extend(compare(&gpu, "box on a floor", &boxed, &reference, 75.0));
    // a box that casts no shadow, and a floor that receives none: no pixel at the ambient level
    // alone, on both renderers
    for (what, box_casts, floor_receives) in [("no cast", false, true), ("no receive", true, false)]
    {
        let mut scene = boxed.clone();
        scene.meshes[0].receives_shadows = floor_receives;
        scene.meshes[1].casts_shadows = box_casts;
        let reference = nimbus_reference::render(&scene, &Options::default(), &|_| {});
        let dark = reference
            .pixels
            .iter()
            .filter(|p| p[3] == 1.0 && (p[0] - ambient).abs() < 1e-3)
            .count();
        // the box's own unlit sides stay at the ambient level; the floor's shadow goes
        assert!(
            dark + 150 < shadowed,
            "{what}: {dark} pixels at the ambient level, {shadowed} with the shadow"
        );
        failures.extend(compare(&gpu, what, &scene, &reference, 75.0));
    }

    // Maya's shadowColor: the shadow lets it through, on meshes and in smoke alike
    let tinted = BOX_LIGHTS.replace(
        "intensity = 0.5\n",
        "intensity = 0.5\nshadow_color = [0.3, 0.15, 0.6]\n",
    );
    assert_ne!(tinted, BOX_LIGHTS);
    let mut coloured = scene("box with a coloured shadow", &tinted);
    coloured.meshes = boxed.meshes.clone();
    let sun = coloured
        .lights
        .iter()
        .find(|l| l.kind == nimbus_scene::light::LightKind::Directional)
        .unwrap();
    assert_eq!(sun.shadow_color, glam::Vec3::new(0.3, 0.15, 0.6));
    let plain = nimbus_reference::render(&boxed, &Options::default(), &|_| {});
    let reference = nimbus_reference::render(&coloured, &Options::default(), &|_| {});
    // the shadowed floor lets 0.5 · (0.3, 0.15, 0.6) of the sun through, times n·l and colour
    let d = reference.difference(&plain).unwrap();
    assert!(d.max_abs > 0.02, "the shadow colour changed nothing: {d:?}");
    failures.extend(compare(
        &gpu,
        "box with a coloured shadow",
        &coloured,
        &reference,
        75.0,
    ));
    let mut smoke = scene("smoke with coloured shadows", LIGHTS_SHADOWED);
    for l in &mut smoke.lights {
        l.shadow_color = glam::Vec3::new(0.2, 0.05, 0.3);
    }
    let plain = nimbus_reference::render(
        &scene("smoke", LIGHTS_SHADOWED),
        &Options::default(),
        &|_| {},
    );
    let reference = nimbus_reference::render(&smoke, &Options::default(), &|_| {});
    let d = reference.difference(&plain).unwrap();
    assert!(d.max_abs > 0.01, "the shadow colour changed nothing: {d:?}");
    failures.extend(compare(
        &gpu,
        "smoke with coloured shadows",
        &smoke,
        &reference,
        44.0,
    ));

    // the floor alone under the directional light: n·l is the same everywhere, so every floor
    // pixel has one value, on both renderers
    let mut alone = scene("a lit floor", BOX_LIGHTS);
    alone
        .lights
        .retain(|l| l.kind != nimbus_scene::light::LightKind::Spot);
    alone.meshes.push(floor(-0.5, 3.0, grey));
    let d = glam::Vec3::new(0.6, -1.0, -0.3).normalize();
    let expected = 0.7 * (0.5 * -d.y + 0.1);
    for (who, image) in [
        (
            "reference",
            nimbus_reference::render(&alone, &Options::default(), &|_| {}),
        ),
        (
            "gpu",
            frame::render(&gpu, &alone, &frame::Options::default()).unwrap(),
        ),
    ] {
        let lit: Vec<f32> = image
            .pixels
            .iter()
            .filter(|p| p[3] == 1.0)
            .map(|p| p[0])
            .collect();
        assert!(lit.len() > 1000, "{who}: the floor is not in the picture");
        let worst = lit.iter().map(|v| (v - expected).abs()).fold(0.0, f32::max);
        assert!(
            worst < 1e-4,
            "{who}: shadow acne, a floor pixel {worst} off {expected}"
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Light linking: a light lights only what links name; GPU against the reference, and a fluid
/// no light is linked to is dark.
#[test]
fn light_links_decide_what_each_light_lights() {
    let Some(gpu) = testing::device("light_links_decide_what_each_light_lights") else {
        return;
    };
    let grey = grey();
    let mut linked = scene("light links", LIGHTS_SHADOWED);
    linked.meshes.push(floor(-0.55, 3.0, grey.clone()));
    linked.meshes.push(cube(
        glam::Vec3::new(0.1, -0.55, 0.1),
        glam::Vec3::new(0.45, -0.1, 0.45),
        grey,
    ));
    let all = nimbus_reference::render(&linked, &Options::default(), &|_| {});
    // the orange point light does not light the smoke; the spot does not light the floor
    linked.containers[0].unlit_by = vec![0];
    linked.meshes[0].unlit_by = vec![1];
    let reference = nimbus_reference::render(&linked, &Options::default(), &|_| {});
    let d = reference.difference(&all).unwrap();
    assert!(d.max_abs > 0.05, "the links changed nothing: {d:?}");
    let mut failures = Vec::new();
    failures.extend(compare(&gpu, "light links", &linked, &reference, 45.0));
    // no light linked to the smoke: it looks as it does with every light switched off
    let mut dark = scene("unlit smoke", LIGHTS_SHADOWED);
    dark.containers[0].unlit_by = (0..dark.lights.len()).collect();
    let mut off = dark.clone();
    off.containers[0].unlit_by.clear();
    for l in &mut off.lights {
        l.intensity = 0.0;
    }
    let lights_off = nimbus_reference::render(&off, &Options::default(), &|_| {});
    for (who, image) in [
        (
            "reference",
            nimbus_reference::render(&dark, &Options::default(), &|_| {}),
        ),
        (
            "gpu",
            frame::render(&gpu, &dark, &frame::Options::default()).unwrap(),
        ),
    ] {
        let d = image.difference(&lights_off).unwrap();
        assert!(
            d.max_abs < 1e-3,
            "{who}: unlinked lights still light the smoke: {d:?}"
        );
    }
    let lit = nimbus_reference::render(
        &scene("smoke", LIGHTS_SHADOWED),
        &Options::default(),
        &|_| {},
    );
    assert!(
        lit.difference(&lights_off).unwrap().max_abs > 0.05,
        "the lights light nothing"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Every light of `scene` takes its meshes' shadows from depth maps, filtered as `with` says.
fn with_depth_maps(mut scene: Scene, with: nimbus_scene::light::DepthMap) -> Scene {
    for l in &mut scene.lights {
        if l.kind != nimbus_scene::light::LightKind::Ambient {
            l.depth_map = Some(with);
        }
    }
    scene
}

/// Depth-map shadows (spot, point cube, directional cascades; hard, PCF, PCSS) against the
/// reference's exact shadow rays and area lights, each case with its own floor; and the map's
/// own faults: acne on a lit plane, a gap where a box meets the floor, seams between cascades.
#[test]
fn depth_map_shadows_agree_with_the_reference() {
    let Some(gpu) = testing::device("depth_map_shadows_agree_with_the_reference") else {
        return;
    };
    use nimbus_scene::light::{DepthMap, ShadowFilter, ShadowSampling};
    let grey = grey();
    let map = DepthMap {
        resolution: 2048,
        ..DepthMap::default()
    };
    let mut cases: Vec<(&str, Scene, f64)> = Vec::new();
    // a box on a floor under a spot and a sun
    let box_lights = BOX_LIGHTS.replace("intensity = 3.0", "intensity = 1.5");
    let boxed = box_on_floor(&box_lights);
    for (name, filter) in [
        ("box on a floor, hard", ShadowFilter::Hard),
        ("box on a floor, PCF", ShadowFilter::Pcf),
    ] {
        let s = with_depth_maps(boxed.clone(), DepthMap { filter, ..map });
        cases.push((
            name,
            s,
            if filter == ShadowFilter::Hard {
                33.0
            } else {
                35.0
            },
        ));
    }
    // a soft spot: PCSS against the reference's area light (its shadowRays over the disk),
    // both jittered; and the GPU's own shadow rays toward the disk
    let mut soft = boxed.clone();
    soft.render.jitter = true;
    soft.render.spp = 64;
    soft.lights[0].size = 0.15;
    soft.lights[0].shadow_rays = 8;
    soft.lights[1].intensity = 0.0;
    let mut pcss = soft.clone();
    pcss.lights[0].depth_map = Some(DepthMap {
        filter: ShadowFilter::Pcss,
        sampling: ShadowSampling::Rotated,
        ..map
    });
    cases.push(("soft spot, PCSS", pcss, 35.0));
    cases.push(("soft spot, shadow rays", soft, 40.0));
    // a point light inside a room: the cube map
    let mut room = scene(
        "point light in a room",
        r#"
[camera]
eye = [0.85, 0.6, 0.9]
target = [-0.3, -0.4, -0.3]
[[light]]
type = "point"
position = [0.3, 0.5, 0.2]
intensity = 1.5
decay_rate = "linear"
"#,
    );
    let inside = |mut m: nimbus_scene::mesh::Mesh| {
        m.name = "room".into();
        m
    };
    room.meshes.push(inside(cube(
        glam::Vec3::splat(-1.0),
        glam::Vec3::splat(1.0),
        grey.clone(),
    )));
    room.meshes.push(cube(
        glam::Vec3::new(-0.5, -1.0, -0.5),
        glam::Vec3::new(-0.1, -0.3, -0.1),
        grey.clone(),
    ));
    room.meshes.push(cube(
        glam::Vec3::new(0.5, -0.2, -0.6),
        glam::Vec3::new(0.7, 0.0, -0.4),
        grey.clone(),
    ));
    cases.push(("point light in a room", with_depth_maps(room, map), 44.0));
    // a sun over a long floor with posts: the cascades
    let mut long = scene(
        "sun over a long floor",
        r#"
[camera]
eye = [0.0, 1.2, 6.0]
target = [0.0, 0.0, -6.0]
[[light]]
type = "directional"
direction = [0.7, -0.6, -0.2]
[[light]]
type = "ambient"
intensity = 0.1
"#,
    );
    long.meshes.push(floor(0.0, 40.0, grey.clone()));
    for i in 0..8 {
        let z = 4.0 - 3.0 * i as f32;
        long.meshes.push(cube(
            glam::Vec3::new(-1.0, 0.0, z - 0.15),
            glam::Vec3::new(-0.7, 1.5, z + 0.15),
            grey.clone(),
        ));
    }
    cases.push((
        "sun over a long floor",
        with_depth_maps(long.clone(), map),
        40.0,
    ));
    // fluids and depth maps: smoke over a floor it shadows (the march toward each light from
    // the floor), and a pillar whose maps the light cache reads to shadow the smoke
    let mut smoke = scene("smoke over a floor, depth maps", LIGHTS_SHADOWED);
    smoke.meshes.push(floor(-0.55, 3.0, grey.clone()));
    smoke.meshes.push(cube(
        glam::Vec3::new(0.1, -0.55, 0.1),
        glam::Vec3::new(0.45, -0.1, 0.45),
        grey.clone(),
    ));
    cases.push((
        "smoke over a floor, depth maps",
        with_depth_maps(smoke, map),
        38.0,
    ));
    let pillar = pillar_in_smoke("pillar in smoke, depth maps", &grey);
    cases.push((
        "pillar in smoke, depth maps",
        with_depth_maps(pillar, map),
        37.0,
    ));
    // maps past what the device may hold: a clear error naming them, not a crash
    let huge = with_depth_maps(
        boxed.clone(),
        DepthMap {
            resolution: nimbus_scene::light::MAX_DEPTH_MAP,
            ..map
        },
    );
    let e = frame::render(&gpu, &huge, &frame::Options::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("depth maps") && e.contains("dmapResolution"),
        "{e}"
    );
    let mut failures = Vec::new();
    for (name, s, floor_db) in &cases {
        let reference = nimbus_reference::render(s, &Options::default(), &|_| {});
        failures.extend(compare(&gpu, name, s, &reference, *floor_db));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Where each pixel's ray through `scene`'s camera meets the plane y = `height` (None: it does
/// not), row by row.
fn floor_points(scene: &Scene, height: f32) -> Vec<Option<glam::Vec3>> {
    let (w, h) = (scene.render.width, scene.render.height);
    let rays = nimbus_scene::camera::RayGenerator::new(&scene.camera, w, h);
    (0..w * h)
        .map(|i| {
            let r = rays.ray(f64::from(i % w) + 0.5, f64::from(i / w) + 0.5);
            let t = (height - r.origin.y) / r.direction.y;
            (t > 0.0 && t < r.t_far).then(|| r.origin + t * r.direction)
        })
        .collect()
}

/// A light's shadow term per pixel: (I − I without the light) / (I unshadowed − I without it),
/// on the GPU, where the light adds something.
fn shadow_term(gpu: &nimbus_gpu::Gpu, scene: &Scene, light: usize) -> Vec<Option<f32>> {
    let render = |s: &Scene| frame::render(gpu, s, &frame::Options::default()).unwrap();
    let image = render(scene);
    let mut off = scene.clone();
    off.lights[light].intensity = 0.0;
    let mut unshadowed = scene.clone();
    unshadowed.lights[light].shadows = false;
    unshadowed.lights[light].depth_map = None;
    let (dark, lit) = (render(&off), render(&unshadowed));
    (0..image.pixels.len())
        .map(|i| {
            let add = lit.pixels[i][0] - dark.pixels[i][0];
            (add > 1e-3).then(|| (image.pixels[i][0] - dark.pixels[i][0]) / add)
        })
        .collect()
}

/// Depth maps' own faults, measured: a lit plane's shadow term is 1 everywhere (no acne), a box
/// standing on the floor casts a shadow that starts within a texel of its base (no
/// peter-panning), and the cascades meet without a seam.
#[test]
fn depth_maps_show_no_acne_gaps_or_seams() {
    let Some(gpu) = testing::device("depth_maps_show_no_acne_gaps_or_seams") else {
        return;
    };
    use nimbus_scene::light::{DepthMap, LightKind, ShadowFilter};
    let grey = grey();
    // acne: a floor alone (it casts, so it is in its own maps) under a low sun, a spot and a
    // point light, each filter
    for filter in [ShadowFilter::Hard, ShadowFilter::Pcf, ShadowFilter::Pcss] {
        let mut lit = scene(
            "a lit floor with depth maps",
            r#"
[camera]
eye = [0.0, 2.0, 4.0]
target = [0.0, 0.0, -2.0]
[[light]]
type = "directional"
direction = [0.8, -0.25, -0.3]
light_angle = 2.0
[[light]]
type = "spot"
position = [-2.0, 0.6, 1.0]
target = [1.0, 0.0, -2.0]
cone_angle = 70.0
light_radius = 0.05
[[light]]
type = "point"
position = [1.0, 0.3, 0.0]
decay_rate = "linear"
"#,
        );
        lit.meshes.push(floor(0.0, 12.0, grey.clone()));
        let lit = with_depth_maps(
            lit,
            DepthMap {
                filter,
                ..DepthMap::default()
            },
        );
        for light in 0..3 {
            let term = shadow_term(&gpu, &lit, light);
            let seen: Vec<f32> = term.iter().flatten().copied().collect();
            assert!(
                seen.len() > 2000,
                "{filter:?}, light {light}: too little floor lit"
            );
            let worst = seen.iter().map(|t| (t - 1.0).abs()).fold(0.0, f32::max);
            assert!(
                worst < 1e-4,
                "{filter:?}, light {light}: acne, a lit floor's shadow term {worst} off 1"
            );
        }
    }

    // a contact shadow: a thin card on the floor under a low spot, seen from above; along the
    // row through its middle the shadow starts where the reference's does, within a texel
    let mut contact = scene(
        "a box's contact shadow",
        r#"
[render]
resolution = [400, 200]
[camera]
eye = [0.6, 6.0, 0.6]
target = [0.6, 0.0, 0.0]
orthographic = true
orthographic_width = 2.4
[[light]]
type = "spot"
position = [-2.5, 1.0, 0.0]
target = [0.5, 0.0, 0.0]
cone_angle = 40.0
[[light]]
type = "ambient"
intensity = 0.2
"#,
    );
    contact.render.width = 400;
    contact.render.height = 200;
    contact.meshes.push(floor(0.0, 6.0, grey.clone()));
    // a card 0.02 thick: a bias past its thickness would open a gap behind it
    contact.meshes.push(cube(
        glam::Vec3::new(0.23, 0.0, -0.25),
        glam::Vec3::new(0.25, 0.5, 0.25),
        grey.clone(),
    ));
    let resolution = 256;
    let contact = with_depth_maps(
        contact,
        DepthMap {
            resolution,
            filter: ShadowFilter::Hard,
            ..DepthMap::default()
        },
    );
    let points = floor_points(&contact, 0.0);
    let reference = nimbus_reference::render(&contact, &Options::default(), &|_| {});
    let image = frame::render(&gpu, &contact, &frame::Options::default()).unwrap();
    // the row whose floor points pass nearest z = 0
    let w = contact.render.width as usize;
    let row = (0..contact.render.height as usize)
        .min_by_key(|&y| points[y * w + w / 2].map_or(u32::MAX, |p| (p.z.abs() * 1e6) as u32))
        .unwrap();
    // the floor beyond the box's +x face (x > 0.25): its first shadowed pixel on each image
    let first_dark = |img: &Image| {
        (0..w)
            .filter_map(|x| {
                let p = points[row * w + x]?;
                (p.x > 0.25 && img.pixels[row * w + x][0] < 0.7 * 0.2 * 1.5).then_some(p.x)
            })
            .fold(f32::MAX, f32::min)
    };
    let (truth, ours) = (first_dark(&reference), first_dark(&image));
    assert!(truth < 0.26, "the reference's shadow starts at x = {truth}");
    // a texel of the spot's map at the box's base, and a pixel of the image, in world units
    let spot = &contact.lights[0];
    let half = 0.5 * spot.cone_angle;
    let texel = 2.0 * half.tan() / resolution as f32
        * (spot.position - glam::Vec3::new(0.25, 0.0, 0.0)).length();
    let pixel = 2.4 / w as f32;
    eprintln!(
        "contact: the shadow starts at x = {ours} (reference {truth}); a texel {texel}, a pixel {pixel}"
    );
    assert!(
        ours - truth <= texel + pixel,
        "a gap between the box and its shadow: {} world units (a texel {texel})",
        ours - truth
    );

    // cascades: a long wall's shadow edge across the floor, receding through every cascade;
    // its shadow term a fixed distance inside the lit side and the shadowed side of the edge,
    // along lines that cross every cascade boundary (at 512 texels the far cascades' texels,
    // ~0.12 units, blur the 0.25 units inside the edge to 0.5: measured, the resolution the
    // scene needs is the user's dmapResolution)
    let mut long = scene(
        "a wall's shadow across the cascades",
        r#"
[render]
resolution = [240, 320]
[camera]
eye = [0.3, 1.0, 6.0]
target = [0.3, 0.0, -4.0]
[[light]]
type = "directional"
direction = [0.7, -0.6, 0.0]
[[light]]
type = "ambient"
intensity = 0.1
"#,
    );
    long.render.width = 240;
    long.render.height = 320;
    long.meshes.push(floor(0.0, 80.0, grey.clone()));
    long.meshes.push(cube(
        glam::Vec3::new(-1.05, 0.0, -40.0),
        glam::Vec3::new(-0.95, 1.0, 5.0),
        grey.clone(),
    ));
    let long = with_depth_maps(
        long,
        DepthMap {
            filter: ShadowFilter::Pcf,
            resolution: 2048,
            ..DepthMap::default()
        },
    );
    assert_eq!(long.lights[0].kind, LightKind::Directional);
    let term = shadow_term(&gpu, &long, 0);
    let points = floor_points(&long, 0.0);
    // the edge: x = −0.95 + 1·0.7/0.6
    let edge = -0.95 + 0.7 / 0.6;
    let w = long.render.width as usize;
    for (side, offset, expected, tolerance) in [
        ("lit", 0.25f32, 1.0f32, 0.01),
        ("shadowed", -0.25, 0.0, 0.01),
    ] {
        let mut along = Vec::new();
        for y in 0..long.render.height as usize {
            let nearest = (0..w)
                .filter_map(|x| Some((x, points[y * w + x]?)))
                .min_by(|a, b| {
                    (a.1.x - edge - offset)
                        .abs()
                        .total_cmp(&(b.1.x - edge - offset).abs())
                });
            if let Some((x, p)) = nearest
                && (p.x - edge - offset).abs() < 0.02
                && p.z < 5.0
                && let Some(t) = term[y * w + x]
            {
                along.push((p.z, t));
            }
        }
        assert!(along.len() > 50, "{side}: the edge is not in the picture");
        let far = along.iter().map(|a| a.0).fold(f32::MAX, f32::min);
        assert!(far < -20.0, "{side}: the line reaches only z = {far}");
        let worst = along
            .iter()
            .map(|a| (a.1 - expected).abs())
            .fold(0.0, f32::max);
        let jump = along
            .windows(2)
            .map(|p| (p[1].1 - p[0].1).abs())
            .fold(0.0, f32::max);
        eprintln!(
            "cascades, {side} side: {} points to z = {far:.1}, term off {expected} by at most {worst:.4}, largest step {jump:.4}",
            along.len()
        );
        assert!(worst <= tolerance && jump <= tolerance, "{side}: a seam");
    }

    // stable as the camera moves: an orthographic camera over the wall's soft shadow edge,
    // moved sideways by whole pixels, sees the same shadow term at the same world points (the
    // cascades' texels stay put in the world)
    let mut above = scene(
        "a wall's shadow seen from above",
        r#"
[render]
resolution = [200, 100]
[camera]
eye = [0.3, 6.0, 2.0]
target = [0.3, 0.0, 0.0]
orthographic = true
orthographic_width = 4.0
[[light]]
type = "directional"
direction = [0.7, -0.6, 0.0]
[[light]]
type = "ambient"
intensity = 0.1
"#,
    );
    above.render.width = 200;
    above.render.height = 100;
    above.meshes = long.meshes.clone();
    let above = with_depth_maps(
        above,
        DepthMap {
            filter: ShadowFilter::Pcf,
            filter_size: 2,
            ..DepthMap::default()
        },
    );
    let shift = 7;
    let pixel = 4.0 / above.render.width as f64;
    let mut moved = above.clone();
    let step = glam::DVec3::new(shift as f64 * pixel, 0.0, 0.0);
    moved.camera.world_from_view =
        glam::DMat4::from_translation(step) * moved.camera.world_from_view;
    let (a, b) = (shadow_term(&gpu, &above, 0), shadow_term(&gpu, &moved, 0));
    let (pa, pb) = (floor_points(&above, 0.0), floor_points(&moved, 0.0));
    let w = above.render.width as usize;
    // pixel x of the moved camera sees what pixel x + shift of the first saw
    let mut compared = 0;
    let mut partial = 0;
    let mut worst = 0.0f32;
    for y in 0..above.render.height as usize {
        for x in 0..w - shift {
            let (i, j) = (y * w + x + shift, y * w + x);
            let (Some(p), Some(q)) = (pa[i], pb[j]) else {
                continue;
            };
            assert!((p - q).length() < 1e-3, "pixels do not line up: {p} {q}");
            if let (Some(ta), Some(tb)) = (a[i], b[j]) {
                compared += 1;
                partial += usize::from(ta > 0.02 && ta < 0.98);
                worst = worst.max((ta - tb).abs());
            }
        }
    }
    eprintln!(
        "cascades under a moving camera: {compared} points ({partial} in the penumbra), the term moved by at most {worst:.5}"
    );
    assert!(partial > 20, "the shadow's soft edge is not in the picture");
    assert!(
        worst < 1e-3,
        "the shadow crawls as the camera moves: {worst}"
    );
}
