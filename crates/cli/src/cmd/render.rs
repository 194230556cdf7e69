//! `nimbus render`: a scene file or a grid file to an image. The render itself is
//! nimbus_render's (the renderer choice and its fallback, the options' checks, the samples);
//! this file is the command line around it: arguments, frames, output files, progress.

use anyhow::{Context, Result, bail};
use nimbus_io::scene::{FileLoader, Overrides};
use nimbus_reference::{Options, PixelFilter, ShadowRays};
use nimbus_render::{Engine, RenderOptions, Session, settings_toml};
use nimbus_scene::camera::{Eye, Stereo};
use nimbus_scene::frames::{FrameRange, has_frame_pattern, substitute_frame};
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

impl From<Renderer> for nimbus_render::Renderer {
    fn from(r: Renderer) -> Self {
        match r {
            Renderer::Auto => Self::Auto,
            Renderer::Gpu => Self::Gpu,
            Renderer::Reference => Self::Reference,
        }
    }
}

/// How a reduced volume pass (`--fluid-scale` < 1) meets the meshes at the image size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum Upsampling {
    /// Surfaces at the image size, the fluid composited over them by depth, silhouettes marched
    /// at the image size: no halos.
    #[default]
    DepthAware,
    /// Surfaces and fluid at the reduced size, upsampled bilinearly (halos): for comparison.
    Bilinear,
}

impl From<Upsampling> for nimbus_gpu::frame::Upsampling {
    fn from(u: Upsampling) -> Self {
        match u {
            Upsampling::DepthAware => Self::DepthAware,
            Upsampling::Bilinear => Self::Bilinear,
        }
    }
}

/// How a stereo render is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StereoOutput {
    /// Two images: the output name with `_left` and `_right` before its extension.
    Pair,
    /// One image twice as wide: the left eye, then the right.
    SideBySide,
    /// One red-cyan anaglyph: red from the left eye, green and blue from the right.
    Anaglyph,
}

/// How the stereo eyes look (Maya's stereo rig modes).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StereoMode {
    /// Parallel eyes, film offset to meet at the zero-parallax distance (Maya's default).
    OffAxis,
    /// Eyes turned in to meet there.
    Converged,
    /// Parallel eyes: zero parallax at infinity.
    Parallel,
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
    /// Leave the scene's meshes out: the fluids alone (over the background).
    #[arg(long)]
    no_meshes: bool,
    /// GPU only: run the volume pass at this fraction of the image size (0.05–1) and upsample it.
    #[arg(long, default_value_t = 1.0)]
    fluid_scale: f32,
    /// GPU only, with `--fluid-scale` below 1 and meshes: how the fluid meets the surfaces.
    #[arg(long, value_enum, default_value_t = Upsampling::DepthAware)]
    upsampling: Upsampling,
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
    /// The splat preview instead of the march: each voxel a camera-facing billboard shaded
    /// from the ramps, unshadowed (the GPU; a quick look at a huge grid).
    #[arg(long, conflicts_with = "stereo")]
    splat: bool,
    /// Render a stereo pair around the camera, written as two images, side by side or as an
    /// anaglyph.
    #[arg(long, value_enum)]
    stereo: Option<StereoOutput>,
    /// Stereo: how the eyes look.
    #[arg(long, value_enum, default_value_t = StereoMode::OffAxis)]
    stereo_mode: StereoMode,
    /// Stereo: the distance between the eyes, world units (default: the zero-parallax
    /// distance / 30).
    #[arg(long)]
    interaxial: Option<f64>,
    /// Stereo: where the eyes agree, world units in front of the camera (default: the
    /// distance to the middle of the scene's bounds along the view).
    #[arg(long)]
    zero_parallax: Option<f64>,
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
    let options = RenderOptions {
        renderer: args.renderer.into(),
        fluid_scale: args.fluid_scale,
        upsampling: args.upsampling.into(),
        reference: Options {
            step_scale: args.step_scale,
            shadow_rays: args.shadow_rays,
            filter: match args.filter {
                Filter::Box => PixelFilter::Box,
                Filter::Gaussian => PixelFilter::Gaussian,
            },
        },
    };
    options.validate()?;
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
    let sequence = frames.len() > 1;
    let (engine, notice) = Engine::new(options.renderer).context("--renderer gpu")?;
    if let Some(notice) = notice {
        eprintln!("notice: {notice}");
    }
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
        if args.no_meshes {
            scene.meshes.clear();
            // every warning a scene carries is about its meshes
            scene.warnings.clear();
        }
        if frame == frames.first {
            for warning in &scene.warnings {
                bar.suspend(|| eprintln!("warning: {warning}"));
            }
        }
        let start = Instant::now();
        let file = args.input.display();
        let on = |e: &dyn std::fmt::Display| match engine.gpu() {
            Some(gpu) => format!("{file}: frame {frame} on {}: {e}", gpu.info.name),
            None => format!("{file}: frame {frame}: {e}"),
        };
        // one image, or a stereo pair's two (each eye its own session)
        let cameras = match args.stereo {
            None => vec![scene.camera.clone()],
            Some(_) => {
                let stereo = stereo_rig(&args, &scene)?;
                [Eye::Left, Eye::Right]
                    .map(|e| scene.camera.eye(&stereo, e))
                    .to_vec()
            }
        };
        if args.splat {
            let gpu = engine
                .gpu()
                .context("--splat draws on the GPU: there is no adapter, or --renderer reference asked for the CPU")?;
            if frame == frames.first && !scene.meshes.is_empty() {
                bar.suspend(|| {
                    eprintln!("notice: the splat preview draws the fluids, not the meshes")
                });
            }
            let image =
                nimbus_render::splat::preview(gpu, &scene).map_err(|e| anyhow::anyhow!(on(&e)))?;
            nimbus_io::image::write(&out, &image, scene.render.background, None)
                .with_context(|| format!("writing {}", out.display()))?;
            bar.suspend(|| {
                eprintln!(
                    "{}: splat preview {}x{} in {:.2} s",
                    out.display(),
                    scene.render.width,
                    scene.render.height,
                    start.elapsed().as_secs_f64()
                )
            });
            bar.inc(1);
            continue;
        }
        let mut images = Vec::new();
        let mut last = None;
        for camera in cameras {
            let mut scene = scene.clone();
            scene.camera = camera;
            let (image, session) = render_frame(
                &engine,
                scene,
                &options,
                sequence,
                args.verbose,
                &bar,
                &on,
                start,
            )?;
            images.push(image);
            last = Some(session);
        }
        let session = last.context("no image rendered")?;
        let seconds = start.elapsed().as_secs_f64();
        let scene = session.scene();
        let renderer = session.renderer();
        let settings = settings_toml(scene, &options, renderer);
        if args.verbose {
            bar.suspend(|| print!("{settings}"));
        }
        for (path, image) in stereo_outputs(&out, args.stereo, images)? {
            nimbus_io::image::write(&path, &image, scene.render.background, Some(&settings))
                .with_context(|| format!("writing {}", path.display()))?;
        }
        let r = &scene.render;
        bar.suspend(|| {
            eprintln!(
                "{}: {}x{} at {} spp in {seconds:.2} s ({})",
                out.display(),
                r.width,
                r.height,
                r.spp,
                match engine.gpu() {
                    Some(gpu) if renderer == nimbus_render::Renderer::Gpu =>
                        format!("gpu: {}", gpu.info.name),
                    _ => "reference".into(),
                }
            )
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(())
}

/// Renders one image of `scene` in a session: its samples, the GPU timings where `verbose`.
#[expect(
    clippy::too_many_arguments,
    reason = "the frame loop's state, passed through"
)]
fn render_frame<'e>(
    engine: &'e Engine,
    scene: nimbus_scene::scene::Scene,
    options: &RenderOptions,
    sequence: bool,
    verbose: bool,
    bar: &indicatif::ProgressBar,
    on: &dyn Fn(&dyn std::fmt::Display) -> String,
    start: Instant,
) -> Result<(nimbus_scene::image::Image, Session<'e>)> {
    let spp = scene.render.spp.max(1);
    let mut session = Session::new(engine, scene, options).map_err(|e| anyhow::anyhow!(on(&e)))?;
    if let Some(notice) = session.notice() {
        bar.suspend(|| eprintln!("notice: {notice}"));
    }
    let prepared = start.elapsed().as_secs_f64();
    // a single reference frame shows its rows on a terminal
    let rows = (!sequence && session.renderer() == nimbus_render::Renderer::Reference)
        .then(|| progress_bar(u64::from(session.scene().render.height), "rows"));
    session
        .add_samples(spp, &|done| {
            if let Some(rows) = &rows {
                rows.set_position(u64::from(done));
            }
        })
        .map_err(|e| anyhow::anyhow!(on(&e)))?;
    if let Some(rows) = rows {
        rows.finish_and_clear();
    }
    let image = session.image().map_err(|e| anyhow::anyhow!(on(&e)))?;
    if let (true, Some(t)) = (verbose, session.gpu_timings()) {
        let seconds = start.elapsed().as_secs_f64();
        bar.suspend(|| {
            eprintln!(
                "gpu: prepare {prepared:.2} s ({t}), {spp} frame(s) {:.2} s",
                seconds - prepared
            )
        });
    }
    Ok((image, session))
}

/// The stereo rig the flags ask for around `scene`'s camera: the zero-parallax distance given or
/// the middle of the scene's bounds along the view, the interaxial given or 1/30 of it.
fn stereo_rig(args: &Args, scene: &nimbus_scene::scene::Scene) -> Result<Stereo> {
    let mode = match args.stereo_mode {
        StereoMode::OffAxis => nimbus_scene::camera::StereoMode::OffAxis,
        StereoMode::Converged => nimbus_scene::camera::StereoMode::Converged,
        StereoMode::Parallel => nimbus_scene::camera::StereoMode::Parallel,
    };
    let rig = nimbus_scene::scene::default_stereo(scene, mode);
    let zero_parallax = args.zero_parallax.unwrap_or(rig.zero_parallax);
    let interaxial = args.interaxial.unwrap_or(zero_parallax / 30.0);
    if !(zero_parallax.is_finite() && zero_parallax > 0.0) {
        bail!("--zero-parallax {zero_parallax} must be a distance in front of the camera (> 0)");
    }
    if !(interaxial.is_finite() && interaxial >= 0.0) {
        bail!("--interaxial {interaxial} must be finite and not negative");
    }
    Ok(Stereo {
        mode,
        interaxial,
        zero_parallax,
    })
}

/// What is written for `images` (one, or a stereo pair's left and right): the files and their
/// images.
fn stereo_outputs(
    out: &Path,
    stereo: Option<StereoOutput>,
    mut images: Vec<nimbus_scene::image::Image>,
) -> Result<Vec<(PathBuf, nimbus_scene::image::Image)>> {
    let (Some(how), 2) = (stereo, images.len()) else {
        let image = images.pop().context("no image rendered")?;
        return Ok(vec![(out.to_owned(), image)]);
    };
    let right = images.pop().context("no right eye")?;
    let left = images.pop().context("no left eye")?;
    Ok(match how {
        StereoOutput::Pair => {
            let named = |eye: &str| {
                let stem = out.file_stem().unwrap_or_default().to_string_lossy();
                let ext = out.extension().unwrap_or_default().to_string_lossy();
                out.with_file_name(format!("{stem}_{eye}.{ext}"))
            };
            vec![(named("left"), left), (named("right"), right)]
        }
        StereoOutput::SideBySide => vec![(
            out.to_owned(),
            nimbus_scene::image::Image::side_by_side(&left, &right),
        )],
        StereoOutput::Anaglyph => vec![(
            out.to_owned(),
            nimbus_scene::image::Image::anaglyph(&left, &right),
        )],
    })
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
