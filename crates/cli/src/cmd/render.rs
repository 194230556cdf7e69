//! `nimbus render`: a scene file or a grid file to an image.

use anyhow::{Context, Result, bail};
use nimbus_io::scene::{FileLoader, Overrides};
use nimbus_reference::{Options, PixelFilter, ShadowRays};
use nimbus_scene::frames::{FrameRange, has_frame_pattern, substitute_frame};
use nimbus_scene::image::Image;
use nimbus_scene::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Which renderer draws the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    /// The GPU when an adapter exists (and the scene fits it), else the CPU reference.
    Auto,
    /// The GPU renderer (wgpu): an error when there is no adapter.
    Gpu,
    /// The CPU reference renderer: exact, slow.
    Reference,
}

/// The renderer a run settled on.
pub enum Engine {
    /// The GPU, on this device.
    Gpu(Box<nimbus_gpu::Gpu>),
    /// The CPU reference.
    Reference,
}

impl Engine {
    /// Resolves `choice`: `auto` falls back to the reference with a one-line notice.
    pub fn new(choice: Renderer) -> Result<Self> {
        match choice {
            Renderer::Reference => Ok(Self::Reference),
            Renderer::Gpu => Ok(Self::Gpu(Box::new(
                nimbus_gpu::Gpu::new().context("--renderer gpu")?,
            ))),
            Renderer::Auto => match nimbus_gpu::Gpu::new() {
                Ok(gpu) => Ok(Self::Gpu(Box::new(gpu))),
                Err(e) => {
                    eprintln!("notice: {e}; rendering with the CPU reference");
                    Ok(Self::Reference)
                }
            },
        }
    }

    /// "gpu" or "reference".
    pub fn name(&self) -> &'static str {
        match self {
            Self::Gpu(_) => "gpu",
            Self::Reference => "reference",
        }
    }
}

/// Reconstruction filter of the reference.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Filter {
    /// Uniform over the pixel.
    Box,
    /// Gaussian, σ = ½ pixel (Mitsuba's default).
    Gaussian,
}

/// Arguments of `nimbus render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scene file (.toml), OpenVDB file (.vdb), Maya nCache (.xml) or Maya ASCII scene (.ma).
    input: PathBuf,
    /// Output image (.png: 8-bit sRGB, straight alpha; .exr: linear float RGBA).
    /// Default: the input's name with .png, in the current folder.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// Image size WxH (default: the scene's, else 800x600).
    #[arg(long, value_parser = parse_resolution)]
    res: Option<[u32; 2]>,
    /// Samples per pixel (default: the scene's, else 1).
    #[arg(long)]
    spp: Option<u32>,
    /// Which renderer.
    #[arg(long, value_enum, default_value_t = Renderer::Auto)]
    renderer: Renderer,
    /// Seed of the jitter (default: the scene's, else 0).
    #[arg(long)]
    seed: Option<u32>,
    /// Frame to render (enters the jitter hash; selects cache frames, `####` file names and a Maya
    /// scene's animation). Default: a Maya scene's current time, else 1.
    #[arg(long, conflicts_with = "frames")]
    frame: Option<i32>,
    /// A sequence: A-B or A-BxSTEP. The output name needs a run of `#` for the frame number
    /// (out/frame.####.exr); each frame is written as soon as it is done.
    #[arg(long, value_parser = FrameRange::parse)]
    frames: Option<FrameRange>,
    /// In a sequence, skip frames whose output file already exists (resume an interrupted run).
    #[arg(long)]
    skip_existing: bool,
    /// No jitter: pixel centres and fixed march offsets, for sample-for-sample comparisons.
    #[arg(long)]
    no_jitter: bool,
    /// GPU only: run the volume pass at this fraction of the image size (0.05–1) and upsample it.
    #[arg(long, default_value_t = 1.0)]
    fluid_scale: f32,
    /// Reference only: march this many times finer than the scene's quality asks.
    #[arg(long, default_value_t = Options::default().step_scale)]
    step_scale: f32,
    /// Reference only: shadow rays per camera ray (a number), or `all` for one per step and light.
    #[arg(long, default_value = "16", value_parser = parse_shadow_rays)]
    shadow_rays: ShadowRays,
    /// Reference only: pixel filter.
    #[arg(long, value_enum, default_value_t = Filter::Box)]
    filter: Filter,
    /// Maya scenes (.ma): render through this camera (shape or transform name) instead of the
    /// scene's render camera.
    #[arg(long)]
    camera: Option<String>,
    /// Print the effective settings as TOML.
    #[arg(short, long)]
    verbose: bool,
}

fn parse_resolution(s: &str) -> Result<[u32; 2], String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}` is not WxH, e.g. 800x600"))?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&n| (1..=32768).contains(&n))
    };
    match (parse(w), parse(h)) {
        (Some(w), Some(h)) => Ok([w, h]),
        _ => Err(format!(
            "`{s}`: width and height must be whole numbers in 1..=32768"
        )),
    }
}

fn parse_shadow_rays(s: &str) -> Result<ShadowRays, String> {
    if s == "all" {
        return Ok(ShadowRays::All);
    }
    match s.parse::<u32>() {
        Ok(n) if n > 0 => Ok(ShadowRays::PerRay(n)),
        _ => Err(format!("`{s}`: give a positive number or `all`")),
    }
}

/// Runs `nimbus render`.
pub fn run(args: Args) -> Result<()> {
    if args.spp == Some(0) {
        bail!("--spp must be at least 1");
    }
    if !(args.fluid_scale >= 0.05 && args.fluid_scale <= 1.0) {
        bail!("--fluid-scale {} is outside [0.05, 1]", args.fluid_scale);
    }
    if !(args.step_scale > 0.0 && args.step_scale <= 64.0) {
        bail!("--step-scale {} is outside (0, 64]", args.step_scale);
    }
    let output = match &args.output {
        Some(p) => p.clone(),
        None => default_output(&args.input, args.frames.is_some())?,
    };
    // Fail on a bad output name before spending time on the render.
    nimbus_io::image::Kind::of(&output)?;
    let pattern = output.to_string_lossy().into_owned();
    if args.frames.is_some_and(|f| f.len() > 1) && !has_frame_pattern(&pattern) {
        bail!(
            "{pattern}: a sequence needs `#` in the output name for the frame number (e.g. out/frame.####.exr)"
        );
    }
    let input = nimbus_io::scene::open(&args.input)?;
    let frames = args.frames.unwrap_or_else(|| {
        let frame = args.frame.unwrap_or_else(|| input.default_frame());
        FrameRange {
            first: frame,
            last: frame,
            step: 1,
        }
    });
    for warning in input.warnings() {
        eprintln!("warning: {warning}");
    }
    let overrides = Overrides {
        resolution: args.res,
        spp: args.spp,
        seed: args.seed,
        camera: args.camera.clone(),
    };
    let loader = FileLoader::default();
    let options = Options {
        step_scale: args.step_scale,
        shadow_rays: args.shadow_rays,
        filter: match args.filter {
            Filter::Box => PixelFilter::Box,
            Filter::Gaussian => PixelFilter::Gaussian,
        },
    };
    let sequence = frames.len() > 1;
    let mut engine = Engine::new(args.renderer)?;
    let bar = progress_bar(frames.len() as u64, "frames");
    for frame in frames.frames() {
        let out = PathBuf::from(substitute_frame(&pattern, frame));
        if args.skip_existing && out.exists() {
            bar.inc(1);
            continue;
        }
        let mut scene = input
            .resolve(frame, &overrides, &loader)
            .with_context(|| format!("frame {frame}"))?;
        scene.render.jitter = !args.no_jitter;
        let start = Instant::now();
        let mut image = None;
        if let Engine::Gpu(gpu) = &engine {
            let gpu_options = nimbus_gpu::march::Options {
                fluid_scale: args.fluid_scale,
                ..Default::default()
            };
            let rendered = if nimbus_gpu::march::renders_empty(&scene) {
                nimbus_gpu::march::render(gpu, &scene, &gpu_options)
            } else {
                nimbus_gpu::march::Prepared::new(gpu, &scene, &gpu_options).and_then(|mut p| {
                    let prepared = start.elapsed().as_secs_f64();
                    let i = p.render(scene.render.spp)?;
                    if args.verbose {
                        bar.suspend(|| {
                            eprintln!(
                                "gpu: prepare {prepared:.2} s ({}), {} frame(s) {:.2} s",
                                p.timings,
                                scene.render.spp,
                                start.elapsed().as_secs_f64() - prepared
                            )
                        });
                    }
                    Ok(i)
                })
            };
            match rendered {
                Ok(i) => image = Some(i),
                Err(e) if args.renderer == Renderer::Gpu => {
                    return Err(e).with_context(|| format!("frame {frame} on {}", gpu.info.name));
                }
                Err(e) => {
                    bar.suspend(|| {
                        eprintln!(
                            "notice: the GPU cannot render this scene ({e}); rendering with the CPU reference"
                        )
                    });
                    engine = Engine::Reference;
                }
            }
        }
        let image = match image {
            Some(i) => i,
            None if sequence => nimbus_reference::render(&scene, &options, &|_| {}),
            None => render_reference(&scene, &options),
        };
        let seconds = start.elapsed().as_secs_f64();
        let settings = settings_toml(&scene, &options, engine.name());
        if args.verbose {
            bar.suspend(|| print!("{settings}"));
        }
        nimbus_io::image::write(&out, &image, scene.render.background, Some(&settings))
            .with_context(|| format!("writing {}", out.display()))?;
        let r = &scene.render;
        bar.suspend(|| {
            eprintln!(
                "{}: {}x{} at {} spp in {seconds:.2} s ({})",
                out.display(),
                r.width,
                r.height,
                r.spp,
                match &engine {
                    Engine::Gpu(gpu) => format!("gpu: {}", gpu.info.name),
                    Engine::Reference => "reference".into(),
                }
            )
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

fn default_output(input: &Path, sequence: bool) -> Result<PathBuf> {
    let stem = input
        .file_stem()
        .with_context(|| format!("{}: no file name to name the output after", input.display()))?;
    let mut name = stem.to_os_string();
    name.push(if sequence { ".####.png" } else { ".png" });
    Ok(PathBuf::from(name))
}

/// A progress bar on stderr (drawn only on a terminal) counting `len` `unit`.
fn progress_bar(len: u64, unit: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    let template = format!("{{elapsed_precise}} [{{bar:40}}] {{pos}}/{{len}} {unit}, eta {{eta}}");
    bar.set_style(
        indicatif::ProgressStyle::with_template(&template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

/// Renders with the reference, with a progress bar over rows on a terminal.
pub fn render_reference(scene: &Scene, options: &Options) -> Image {
    let bar = progress_bar(u64::from(scene.render.height), "rows");
    let image = nimbus_reference::render(scene, options, &|rows| bar.set_position(u64::from(rows)));
    bar.finish_and_clear();
    image
}

/// The effective settings, as TOML: printed by --verbose and stored in EXR headers.
pub fn settings_toml(scene: &Scene, options: &Options, renderer: &str) -> String {
    use toml::{Table, Value};
    let floats = |v: &[f64]| Value::Array(v.iter().map(|&x| Value::Float(x)).collect());
    let r = &scene.render;
    let mut render = Table::new();
    render.insert("renderer".into(), Value::String(renderer.into()));
    render.insert(
        "resolution".into(),
        Value::Array(vec![i64::from(r.width).into(), i64::from(r.height).into()]),
    );
    render.insert("spp".into(), i64::from(r.spp).into());
    render.insert("seed".into(), i64::from(r.seed).into());
    render.insert("frame".into(), i64::from(r.frame).into());
    render.insert("jitter".into(), r.jitter.into());
    render.insert("background".into(), floats(&r.background.map(f64::from)));
    let mut reference = Table::new();
    reference.insert("step_scale".into(), f64::from(options.step_scale).into());
    let shadow_rays = match options.shadow_rays {
        ShadowRays::All => Value::String("all".into()),
        ShadowRays::PerRay(n) => i64::from(n).into(),
    };
    reference.insert("shadow_rays".into(), shadow_rays);
    reference.insert(
        "filter".into(),
        Value::String(format!("{:?}", options.filter).to_lowercase()),
    );
    let c = &scene.camera;
    let mut camera = Table::new();
    camera.insert("focal_length".into(), c.focal_length.into());
    camera.insert(
        "horizontal_film_aperture".into(),
        c.horizontal_film_aperture.into(),
    );
    camera.insert(
        "vertical_film_aperture".into(),
        c.vertical_film_aperture.into(),
    );
    camera.insert(
        "film_fit".into(),
        Value::String(format!("{:?}", c.film_fit).to_lowercase()),
    );
    camera.insert("near_clip".into(), c.near_clip.into());
    camera.insert("far_clip".into(), c.far_clip.into());
    camera.insert("orthographic".into(), c.orthographic.into());
    camera.insert("eye".into(), floats(&c.position().to_array()));
    let forward = c.world_from_view.transform_vector3(glam::DVec3::NEG_Z);
    camera.insert("forward".into(), floats(&forward.to_array()));
    let containers = scene
        .containers
        .iter()
        .map(|k| {
            let mut t = Table::new();
            t.insert("name".into(), Value::String(k.name.clone()));
            t.insert(
                "resolution".into(),
                Value::Array(
                    k.resolution
                        .to_array()
                        .map(|v| i64::from(v).into())
                        .to_vec(),
                ),
            );
            t.insert("dimensions".into(), floats(&k.dimensions.to_array()));
            t.insert("step_local".into(), k.step_local().into());
            Value::Table(t)
        })
        .collect();
    let mut top = Table::new();
    top.insert("render".into(), Value::Table(render));
    top.insert("reference".into(), Value::Table(reference));
    top.insert("camera".into(), Value::Table(camera));
    top.insert("container".into(), Value::Array(containers));
    top.insert(
        "lights".into(),
        i64::try_from(scene.lights.len()).unwrap_or(i64::MAX).into(),
    );
    toml::to_string(&top).unwrap_or_default()
}
