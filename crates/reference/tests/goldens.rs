//! Exact goldens: the deterministic reference (no jitter: pixel centres, fixed march offsets, every
//! shadow ray traced) on small scenes that between them touch every part of the model, held to
//! images kept in tests/goldens/. A change that moves any pixel by more than float noise fails and
//! writes the new image and a heat map of the difference to target/test-output/goldens/; when the
//! change is meant, `NIMBUS_BLESS=1 cargo test -p nimbus-reference --test goldens` rewrites them.

use nimbus_reference::{Options, render};
use nimbus_scene::scene::{NoFiles, Scene, SceneFile};
use std::path::{Path, PathBuf};

/// Largest difference a golden allows per channel: float noise (libm's transcendentals may differ
/// in their last bit between platforms), nothing a change to the model would stay under.
const TOLERANCE: f64 = 2e-5;

const LIGHTS: &str = r#"
[camera]
focal_length = 50.0
eye = [0.0, 0.3, 2.2]
target = [0.0, 0.0, 0.0]
[[container]]
generator = { kind = "s1_smoke", resolution = 16, seed = 2 }
[container.shading]
density_scale = 6.0
self_shadowing = true
color_input = "density"
color = [{ position = 0.0, value = [0.9, 0.8, 0.7] }, { position = 1.0, value = [0.3, 0.4, 0.9], interp = "smooth" }]
dropoff_shape = "cone"
edge_dropoff = 0.3
[[light]]
type = "point"
position = [1.5, 1.0, 1.0]
intensity = 3.0
decay_rate = "quadratic"
[[light]]
type = "spot"
position = [-1.5, 1.5, 0.5]
direction = [1.0, -1.0, -0.3]
cone_angle = 40.0
penumbra_angle = 10.0
intensity = 2.0
[[light]]
type = "ambient"
intensity = 0.2
"#;

const TEXTURED: &str = r#"
[camera]
focal_length = 50.0
eye = [0.0, 0.3, 2.2]
target = [0.0, 0.0, 0.0]
[[container]]
generator = { kind = "fire_ball", resolution = 16, seed = 4 }
[container.shading]
render_interpolator = "smooth"
quality = 2
opacity_input = "density"
incandescence_input = "temperature"
incandescence_input_bias = 0.3
self_shadowing = true
[container.shading.texture]
texture_type = "wispy"
opacity_texture = true
incand_texture = true
depth_max = 3
frequency = 3.0
[[light]]
type = "directional"
direction = [-0.5, -1.0, -0.3]
"#;

const TWO_CONTAINERS: &str = r#"
[camera]
focal_length = 50.0
eye = [0.0, 0.3, 2.2]
target = [0.0, 0.0, 0.0]
[[container]]
generator = { kind = "s1_smoke", resolution = 16 }
[container.shading]
self_shadowing = true
transparency = [0.1, 0.2, 0.4]
[[container]]
generator = { kind = "cloud_layer", resolution = 16, seed = 3 }
translate = [0.4, 0.2, -0.2]
rotate = [0.0, 30.0, 10.0]
[container.shading]
self_shadowing = true
shadow_opacity = 0.7
[container.shading.texture]
texture_type = "billow"
opacity_texture = true
depth_max = 2
[[light]]
type = "directional"
direction = [-1.0, -0.5, -0.5]
shadows = true
"#;

fn scenes() -> Vec<(&'static str, String)> {
    let example = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name)
            .join("scene.toml");
        std::fs::read_to_string(path).unwrap()
    };
    vec![
        ("s1a-emission", example("s1a-emission")),
        ("s1-smoke", example("s1-smoke")),
        ("fire", example("fire")),
        ("lights", LIGHTS.into()),
        ("textured", TEXTURED.into()),
        ("two-containers", TWO_CONTAINERS.into()),
    ]
}

fn scene(name: &str, text: &str) -> Scene {
    let path = PathBuf::from(format!("{name}.toml"));
    let mut file = SceneFile::parse(text, &path).unwrap();
    file.render.resolution = [32, 24];
    let mut scene = file.resolve(&path, &NoFiles).unwrap();
    scene.render.jitter = false;
    scene.render.spp = 1;
    scene
}

#[test]
fn the_reference_matches_its_goldens() {
    let goldens = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/goldens");
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-output/goldens");
    let bless = std::env::var_os("NIMBUS_BLESS").is_some();
    let mut failures = Vec::new();
    for (name, text) in scenes() {
        let image = render(&scene(name, &text), &Options::default(), &|_| {});
        // a golden that shows nothing would hold nothing
        let covered = image.pixels.iter().filter(|p| p[3] > 0.01).count();
        assert!(
            covered * 20 > image.pixels.len(),
            "{name}: only {covered} of {} pixels show the fluid",
            image.pixels.len()
        );
        let golden = goldens.join(format!("{name}.exr"));
        if bless {
            nimbus_io::image::write(&golden, &image, [0.0; 3], None).unwrap();
            continue;
        }
        let kept = match nimbus_io::image::read(&golden) {
            Ok(kept) => kept,
            Err(e) => {
                failures.push(format!("{name}: {e} (NIMBUS_BLESS=1 writes it)"));
                continue;
            }
        };
        let d = image.difference(&kept).expect("same size");
        if d.max_abs > TOLERANCE || d.max_alpha > TOLERANCE {
            std::fs::create_dir_all(&out).unwrap();
            let new = out.join(format!("{name}.exr"));
            let heat = out.join(format!("{name}-diff.png"));
            nimbus_io::image::write(&new, &image, [0.0; 3], None).unwrap();
            let map = image.heat_map(&kept, 0.01).expect("same size");
            nimbus_io::image::write(&heat, &map, [0.0; 3], None).unwrap();
            failures.push(format!(
                "{name}: max abs {:.2e} (alpha {:.2e}) > {TOLERANCE:.0e}; the new image is {}, the difference {}",
                d.max_abs,
                d.max_alpha,
                new.display(),
                heat.display()
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
