//! `nimbus bench`: times the reference renderer on the benchmark scenes at several sample counts
//! and measures its error against the Mitsuba 3 image of S1b (../shared/bench).
//!
//! The scenes are the repository's examples, compiled in, so the command runs from anywhere. Times
//! are wall-clock seconds of the render alone (no file output), one run each, on all cores rayon uses.

use anyhow::{Context, Result};
use nimbus_reference::Options;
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

/// Arguments of `nimbus bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Samples per pixel to time, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,16,64")]
    spp: Vec<u32>,
    /// Which scenes (s1a, s1b, fire), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "s1a,s1b,fire")]
    scenes: Vec<String>,
    /// Folder with s1b_mitsuba_256spp.exr (default: $NIMBUS_SHARED_DATA/../bench).
    #[arg(long)]
    bench_dir: Option<PathBuf>,
    /// Image size WxH.
    #[arg(long, default_value = "800x600")]
    res: String,
    /// Write each image here as <scene>-<spp>spp.exr.
    #[arg(long)]
    out_dir: Option<PathBuf>,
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
    let threads = rayon_threads();
    println!(
        "reference renderer, {}x{}, {threads} threads",
        resolution[0], resolution[1]
    );
    println!("| scene | spp | seconds | Msamples/s/core | RMSE vs Mitsuba |");
    println!("|---|---|---|---|---|");
    for (name, text, against_mitsuba) in SCENES {
        if !args.scenes.iter().any(|s| s == name) {
            continue;
        }
        let path = Path::new(name);
        let mut file = SceneFile::parse(text, path)?;
        file.render.resolution = resolution;
        for &spp in &args.spp {
            file.render.spp = spp.max(1);
            let scene = file.resolve(path, &nimbus_io::scene::FileLoader::default())?;
            let start = Instant::now();
            let image = nimbus_reference::render(&scene, &Options::default(), &|_| {});
            let seconds = start.elapsed().as_secs_f64();
            let samples = f64::from(resolution[0]) * f64::from(resolution[1]) * f64::from(spp);
            let rmse = match (&mitsuba, against_mitsuba) {
                (Some(m), true) => image
                    .difference(m)
                    .map_or("size differs".into(), |d| format!("{:.4}", d.rmse)),
                _ => "–".into(),
            };
            println!(
                "| {name} | {spp} | {seconds:.2} | {:.3} | {rmse} |",
                samples / seconds / 1e6 / threads as f64
            );
            if let Some(dir) = &args.out_dir {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("creating {}", dir.display()))?;
                let out = dir.join(format!("{name}-{spp}spp.exr"));
                nimbus_io::image::write(&out, &image, scene.render.background, None)?;
            }
        }
    }
    Ok(())
}

fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}
