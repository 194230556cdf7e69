//! `nimbus bench`: the GPU renderer and the CPU reference side by side on the benchmark scenes.
//!
//! GPU rows: the median over `--frames` frames (after warm-up) of one 1-spp march, wall time from
//! submit to done, plus the pass's GPU time from timestamp queries where the adapter has them;
//! "prepare" is the first frame's cost (upload, Fourier opacity maps, pipeline compiles). Reference
//! rows: wall-clock seconds of one render on all cores. Every image's PSNR is measured against the
//! reference at `--ground-truth-spp`, and S1b's RMSE against the Mitsuba 3 image in ../shared/bench.
//! The scenes are the repository's examples, compiled in, so the command runs from anywhere.

use anyhow::{Context, Result};
use nimbus_reference::Options;
use nimbus_scene::image::Image;
use nimbus_scene::scene::SceneFile;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The benchmark scenes: name, scene TOML, and whether the Mitsuba S1b image is its reference.
pub const SCENES: [(&str, &str, bool); 3] = [
    (
        "s1a",
        include_str!("../../../../examples/s1a-emission/scene.toml"),
        false,
    ),
    (
        "s1b",
        include_str!("../../../../examples/s1-smoke/scene.toml"),
        true,
    ),
    (
        "fire",
        include_str!("../../../../examples/fire/scene.toml"),
        false,
    ),
];

/// What `s1b-perlin4` adds to S1b: a 4-octave Perlin texture on opacity (the measure of
/// what noise costs; the paper's ratio was 96 ms / 36 ms).
const PERLIN4: &str = "
[container.shading.texture]
texture_type = \"perlin\"
opacity_texture = true
depth_max = 4
frequency = 4.0
";

/// Arguments of `nimbus bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Reference sample counts to time, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,16,64")]
    spp: Vec<u32>,
    /// Which scenes (s1a, s1b, fire, s1b-perlin4: S1b with a 4-octave Perlin texture on
    /// opacity; sphere-10k, sphere-1m: a sphere mesh of 10,000 or 1,000,000 triangles in S1b's
    /// camera and light, no fluid; s1b-sphere-12k: S1b with a 12,000-triangle sphere half inside
    /// it), comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "s1a,s1b,fire,s1b-perlin4"
    )]
    scenes: Vec<String>,
    /// Folder with s1b_mitsuba_256spp.exr (default: $NIMBUS_SHARED_DATA/../bench).
    #[arg(long)]
    bench_dir: Option<PathBuf>,
    /// Image size WxH.
    #[arg(long, default_value = "800x600")]
    res: String,
    /// Write each image here as <scene>-<renderer>-<spp>spp.exr.
    #[arg(long)]
    out_dir: Option<PathBuf>,
    /// Which renderers: gpu, reference or both, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "gpu,reference")]
    renderers: Vec<String>,
    /// GPU: timed frames per configuration (after 3 warm-up frames); the median is reported.
    #[arg(long, default_value_t = 21)]
    frames: u32,
    /// GPU: volume-pass scales to time, comma-separated (1 = full resolution).
    #[arg(long, value_delimiter = ',', default_value = "1,0.5")]
    fluid_scale: Vec<f32>,
    /// The reference image each GPU frame's PSNR is measured against is the reference at this
    /// many samples per pixel (it is rendered, or read from --cache-dir when it is there).
    #[arg(long, default_value_t = 64)]
    ground_truth_spp: u32,
    /// Keep the ground-truth reference images here and reuse them on later runs.
    #[arg(long)]
    cache_dir: Option<PathBuf>,
    /// The paper's Table 1 instead: the percolator without shadows, with shadows, with shadows
    /// and noise, and the fire over logs, GPU and reference side by side with the paper's
    /// figures; then what each kind of depth map costs a light.
    #[arg(long)]
    table1: bool,
}

/// Runs `nimbus bench`.
pub fn run(args: Args) -> Result<()> {
    let (w, h) = args.res.split_once('x').context("--res must be WxH")?;
    let resolution = [
        w.parse().context("--res width")?,
        h.parse().context("--res height")?,
    ];
    let bench_dir = args
        .bench_dir
        .clone()
        .or_else(|| std::env::var_os("NIMBUS_SHARED_DATA").map(|d| Path::new(&d).join("../bench")));
    let mitsuba = match &bench_dir {
        Some(dir) => Some(
            nimbus_io::image::read(&dir.join("s1b_mitsuba_256spp.exr"))
                .context("reading the Mitsuba reference")?,
        ),
        None => {
            eprintln!("NIMBUS_SHARED_DATA unset and no --bench-dir: no RMSE against Mitsuba");
            None
        }
    };
    let wants = |r: &str| args.renderers.iter().any(|x| x == r);
    let gpu = if wants("gpu") {
        Some(nimbus_gpu::Gpu::new().context("nimbus bench: the GPU rows need an adapter")?)
    } else {
        None
    };
    let threads = rayon_threads();
    if args.table1 {
        return table1(&args, resolution, gpu.as_ref(), wants("reference"));
    }
    println!(
        "{}x{}; reference on {threads} threads{}",
        resolution[0],
        resolution[1],
        gpu.as_ref()
            .map_or(String::new(), |g| format!("; GPU: {}", g.describe()))
    );
    println!(
        "| scene | renderer | spp / fluid scale | frame (median) | GPU time | prepare | edit → frame | speed-up vs reference 1 spp | PSNR vs reference {} spp | RMSE vs Mitsuba |",
        args.ground_truth_spp
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let textured = format!("{}{PERLIN4}", SCENES[1].1);
    let scenes = SCENES
        .iter()
        .map(|&(name, text, mitsuba)| (name, text, mitsuba))
        .chain([("s1b-perlin4", textured.as_str(), false)])
        .chain(MESH_SCENES.iter().map(|&name| (name, SCENES[1].1, false)));
    for (name, text, against_mitsuba) in scenes {
        if !args.scenes.iter().any(|s| s == name) {
            continue;
        }
        let path = Path::new(name);
        let mut file = SceneFile::parse(text, path)?;
        file.render.resolution = resolution;
        let scene_at = |spp: u32| -> Result<nimbus_scene::scene::Scene> {
            let mut f = file.clone();
            f.render.spp = spp.max(1);
            let mut scene = f.resolve(path, &nimbus_io::scene::FileLoader::default())?;
            with_meshes(name, &mut scene);
            Ok(scene)
        };
        let truth = ground_truth(&args, name, &scene_at(args.ground_truth_spp)?)?;
        let mitsuba_rmse = |image: &Image| match (&mitsuba, against_mitsuba) {
            (Some(m), true) => image
                .difference(m)
                .map_or("size differs".into(), |d| format!("{:.4}", d.rmse)),
            _ => "–".into(),
        };
        let psnr = |image: &Image| {
            image
                .difference(&truth)
                .map_or("size differs".into(), |d| format!("{:.1} dB", d.psnr))
        };
        let mut reference_1spp = None;
        if wants("reference") {
            for &spp in &args.spp {
                let scene = scene_at(spp)?;
                let start = Instant::now();
                let image = nimbus_reference::render(&scene, &Options::default(), &|_| {});
                let seconds = start.elapsed().as_secs_f64();
                if spp == 1 {
                    reference_1spp = Some(seconds);
                }
                println!(
                    "| {name} | reference | {spp} spp | {seconds:.3} s | – | – | – | – | {} | {} |",
                    psnr(&image),
                    mitsuba_rmse(&image)
                );
                save(&args, &format!("{name}-reference-{spp}spp"), &image, &scene)?;
            }
        }
        let Some(gpu) = &gpu else { continue };
        let scene = scene_at(1)?;
        // with meshes, a reduced pass both ways: depth-aware (the default) and bilinear
        use nimbus_gpu::frame::Upsampling;
        // without a fluid a reduced scale is the full one (frame.rs): not run twice
        let fluid = !scene.containers.is_empty();
        let scales = args.fluid_scale.iter().filter(|&&s| fluid || s >= 1.0);
        let runs = scales.flat_map(|&scale| {
            let both = scale < 1.0 && !scene.meshes.is_empty();
            let ways: &[Upsampling] = if both {
                &[Upsampling::DepthAware, Upsampling::Bilinear]
            } else {
                &[Upsampling::DepthAware]
            };
            ways.iter().map(move |&way| (scale, way))
        });
        for (fluid_scale, upsampling) in runs {
            let start = Instant::now();
            let options = nimbus_gpu::frame::Options {
                fluid_scale,
                upsampling,
                ..Default::default()
            };
            let how = match (upsampling, fluid_scale < 1.0 && !scene.meshes.is_empty()) {
                (Upsampling::Bilinear, true) => " bilinear",
                (Upsampling::DepthAware, true) => " depth-aware",
                _ => "",
            };
            let mut prepared = nimbus_gpu::frame::Prepared::new(gpu, &scene, &options)
                .with_context(|| format!("{name} on the GPU"))?;
            prepared.march(0)?;
            let prepare = start.elapsed().as_secs_f64();
            let image = prepared.read(1)?;
            for sample in 1..4 {
                prepared.march(sample)?;
            }
            let mut walls = Vec::new();
            let mut gpus = Vec::new();
            for sample in 0..args.frames.max(1) {
                let (wall, gpu_time) = prepared.march_timed(4 + sample)?;
                walls.push(wall);
                gpus.extend(gpu_time);
            }
            let wall = median(&mut walls);
            let gpu_time = (!gpus.is_empty()).then(|| median(&mut gpus));
            let shadows = prepared.timings.light_cache();
            let edit = edit_to_frame(gpu, &mut prepared, &scene)?;
            let speed_up = reference_1spp.map_or("–".into(), |r| format!("{:.0}×", r / wall));
            println!(
                "| {name} | gpu | 1 spp, scale {fluid_scale}{how} | {:.1} ms | {} | {:.2} s (shadows {:.2} s) | {edit} | {speed_up} | {} | {} |",
                wall * 1e3,
                gpu_time.map_or("–".into(), |t| format!("{:.1} ms", t * 1e3)),
                prepare,
                shadows,
                psnr(&image),
                mitsuba_rmse(&image)
            );
            save(
                &args,
                &format!("{name}-gpu-scale{fluid_scale}{}", how.replace(' ', "-")),
                &image,
                &scene,
            )?;
        }
    }
    Ok(())
}

/// Table 1's scenes: name, the example, how it is changed, the paper's GPU milliseconds and
/// Mental Ray seconds.
const TABLE1: [(&str, &str, Table1, f64, f64); 4] = [
    (
        "percolator, no shadows",
        include_str!("../../../../examples/percolator/scene.toml"),
        Table1::NoShadows,
        11.0,
        12.0,
    ),
    (
        "percolator, shadows",
        include_str!("../../../../examples/percolator/scene.toml"),
        Table1::Shadows,
        36.0,
        18.0,
    ),
    (
        "percolator, shadows and noise",
        include_str!("../../../../examples/percolator/scene.toml"),
        Table1::Noise,
        96.0,
        26.0,
    ),
    (
        "fire over logs",
        include_str!("../../../../examples/log-fire/scene.toml"),
        Table1::Noise,
        96.0,
        6.0,
    ),
];

/// How a Table 1 row changes its example.
#[derive(Clone, Copy, PartialEq)]
enum Table1 {
    /// No light casts shadows, no fluid shadows itself, no texture.
    NoShadows,
    /// Shadows, no texture.
    Shadows,
    /// The example as it is.
    Noise,
}

/// `nimbus bench --table1`.
fn table1(
    args: &Args,
    resolution: [u32; 2],
    gpu: Option<&nimbus_gpu::Gpu>,
    reference: bool,
) -> Result<()> {
    use nimbus_scene::light::{DepthMap, LightKind};
    println!(
        "{}x{}, 1 spp; reference on {} threads{}",
        resolution[0],
        resolution[1],
        rayon_threads(),
        gpu.map_or(String::new(), |g| format!("; GPU: {}", g.describe()))
    );
    println!(
        "| scene | triangles | nimbus GPU frame (median) | GPU prepare | nimbus reference | paper GPU | paper Mental Ray |"
    );
    println!("|---|---|---|---|---|---|---|");
    let load = |text: &str, how: Table1| -> Result<nimbus_scene::scene::Scene> {
        let path = Path::new("table1.toml");
        let mut file = SceneFile::parse(text, path)?;
        file.render.resolution = resolution;
        file.render.spp = 1;
        let mut scene = file.resolve(path, &nimbus_io::scene::FileLoader::default())?;
        if how != Table1::Noise {
            for c in &mut scene.containers {
                c.shading.texture.opacity_texture = false;
                c.shading.texture.color_texture = false;
                c.shading.texture.incand_texture = false;
            }
        }
        if how == Table1::NoShadows {
            for l in &mut scene.lights {
                l.shadows = false;
                l.depth_map = None;
            }
            for c in &mut scene.containers {
                c.shading.self_shadowing = false;
            }
        }
        Ok(scene)
    };
    let mut percolator = None;
    for (name, text, how, paper_ms, mental_ray_s) in TABLE1 {
        let scene = load(text, how)?;
        if how == Table1::Shadows {
            percolator = Some(scene.clone());
        }
        let triangles: usize = scene.meshes.iter().map(|m| m.triangles.len()).sum();
        let (frame, prepare) = match gpu {
            Some(gpu) => {
                let (frame, prepare) = gpu_frame(gpu, &scene, args.frames)?;
                (format!("{:.1} ms", frame * 1e3), format!("{prepare:.2} s"))
            }
            None => ("–".into(), "–".into()),
        };
        let reference = if reference {
            let start = Instant::now();
            nimbus_reference::render(&scene, &Options::default(), &|_| {});
            format!("{:.2} s", start.elapsed().as_secs_f64())
        } else {
            "–".into()
        };
        println!(
            "| {name} | {triangles} | {frame} | {prepare} | {reference} | {paper_ms} ms | {mental_ray_s} s |"
        );
    }
    // what each kind of depth map costs a light: the percolator's spot as each kind
    let (Some(gpu), Some(base)) = (gpu, percolator) else {
        return Ok(());
    };
    println!();
    println!("| the percolator's key light | maps | GPU frame (median) | GPU prepare |");
    println!("|---|---|---|---|");
    let key = base
        .lights
        .iter()
        .position(|l| l.kind == LightKind::Spot)
        .context("the percolator scene has a spot light")?;
    let map = base.lights[key].depth_map.unwrap_or_default();
    let kinds: [(&str, LightKind, Option<DepthMap>, bool); 5] = [
        ("no shadows", LightKind::Spot, None, false),
        ("shadow rays", LightKind::Spot, None, true),
        ("spot depth map", LightKind::Spot, Some(map), true),
        ("point cube map", LightKind::Point, Some(map), true),
        (
            "directional cascades",
            LightKind::Directional,
            Some(map),
            true,
        ),
    ];
    for (what, kind, depth_map, shadows) in kinds {
        let mut scene = base.clone();
        let l = &mut scene.lights[key];
        l.kind = kind;
        l.depth_map = depth_map;
        l.shadows = shadows;
        let views = match (depth_map, kind) {
            (None, _) => "–".to_owned(),
            (Some(_), LightKind::Spot) => format!("1 × {}²", map.resolution),
            (Some(_), LightKind::Point) => format!("6 × {}²", map.resolution),
            (Some(_), _) => format!("5 × {}²", map.resolution),
        };
        let (frame, prepare) = gpu_frame(gpu, &scene, args.frames)?;
        println!(
            "| {what} | {views} | {:.1} ms | {prepare:.2} s |",
            frame * 1e3
        );
    }
    Ok(())
}

/// A scene's GPU frame: the median wall time of `frames` 1-spp marches after three warm-up
/// frames, and the seconds to prepare it (upload, depth maps, light cache, compiles, first
/// frame).
fn gpu_frame(
    gpu: &nimbus_gpu::Gpu,
    scene: &nimbus_scene::scene::Scene,
    frames: u32,
) -> Result<(f64, f64)> {
    let start = Instant::now();
    let mut prepared = nimbus_gpu::frame::Prepared::new(gpu, scene, &Default::default())?;
    prepared.march(0)?;
    let prepare = start.elapsed().as_secs_f64();
    for sample in 1..4 {
        prepared.march(sample)?;
    }
    let mut walls = Vec::new();
    for sample in 0..frames.max(1) {
        walls.push(prepared.march_timed(4 + sample)?.0);
    }
    Ok((median(&mut walls), prepare))
}

/// The mesh scenes: S1b's camera and light with a sphere mesh.
const MESH_SCENES: [&str; 3] = ["sphere-10k", "sphere-1m", "s1b-sphere-12k"];

/// Puts the named scene's sphere in `scene` (and, without fluid, takes S1b's container out).
fn with_meshes(name: &str, scene: &mut nimbus_scene::scene::Scene) {
    use nimbus_scene::mesh::{Material, uv_sphere};
    let material = Material {
        color: glam::Vec3::new(0.7, 0.5, 0.3),
        diffuse: 0.9,
        specular: glam::Vec3::splat(0.3),
        shininess: 40.0,
        ..Material::default()
    };
    let (rings, segments, centre, radius, fluid) = match name {
        "sphere-10k" => (50, 100, glam::Vec3::ZERO, 0.4, false),
        "sphere-1m" => (500, 1000, glam::Vec3::ZERO, 0.4, false),
        "s1b-sphere-12k" => (60, 100, glam::Vec3::new(0.3, -0.2, 0.2), 0.3, true),
        _ => return,
    };
    scene
        .meshes
        .push(uv_sphere(centre, radius, rings, segments, material));
    if !fluid {
        scene.containers.clear();
    }
}

/// What a viewer's slider costs: the colour and incandescence ramps and every light made 10 %
/// brighter, written into the prepared scene, one sample marched and read back; with the
/// shader modules and pipelines that compiled (0 for a change of values).
fn edit_to_frame(
    gpu: &nimbus_gpu::Gpu,
    prepared: &mut nimbus_gpu::frame::Prepared,
    scene: &nimbus_scene::scene::Scene,
) -> Result<String> {
    use nimbus_scene::ramp::Ramp;
    fn brighter(r: &Ramp<glam::Vec3>) -> Ramp<glam::Vec3> {
        let entries: Vec<_> = Vec::from(r.clone())
            .into_iter()
            .map(|mut e| {
                e.value *= 1.1;
                e
            })
            .collect();
        Ramp::new(entries)
    }
    let mut edited = scene.clone();
    for c in &mut edited.containers {
        c.shading.color = brighter(&c.shading.color);
        c.shading.incandescence = brighter(&c.shading.incandescence);
    }
    for l in &mut edited.lights {
        l.intensity *= 1.1;
    }
    let compiles = gpu.compiles();
    let start = Instant::now();
    if !prepared.edit_values(&edited)? {
        return Ok("re-prepared".into());
    }
    prepared.march(0)?;
    prepared.read(1)?;
    let seconds = start.elapsed().as_secs_f64();
    Ok(format!(
        "{:.1} ms ({} compiles)",
        seconds * 1e3,
        gpu.compiles() - compiles
    ))
}

/// The reference at the ground-truth sample count: read from the cache or rendered (and cached).
fn ground_truth(args: &Args, name: &str, scene: &nimbus_scene::scene::Scene) -> Result<Image> {
    let cached = args.cache_dir.as_ref().map(|d| {
        d.join(format!(
            "{name}-{}x{}-{}spp.exr",
            scene.render.width, scene.render.height, scene.render.spp
        ))
    });
    if let Some(path) = cached.as_ref().filter(|p| p.exists()) {
        return nimbus_io::image::read(path)
            .with_context(|| format!("reading the cached reference {}", path.display()));
    }
    eprintln!(
        "{name}: rendering the {}-spp reference (the ground truth)…",
        scene.render.spp
    );
    let image = nimbus_reference::render(scene, &Options::default(), &|_| {});
    if let Some(path) = &cached {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        nimbus_io::image::write(path, &image, scene.render.background, None)?;
    }
    Ok(image)
}

fn save(args: &Args, stem: &str, image: &Image, scene: &nimbus_scene::scene::Scene) -> Result<()> {
    if let Some(dir) = &args.out_dir {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let out = dir.join(format!("{stem}.exr"));
        nimbus_io::image::write(&out, image, scene.render.background, None)?;
    }
    Ok(())
}

fn median(values: &mut [f64]) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
