//! `nimbus view`: a window that renders a scene as it is edited. The image is the render
//! library's progressive session (the GPU, or the CPU reference at a low resolution where there is
//! no adapter); the window is winit with egui on its own wgpu surface. Navigation is Maya's
//! (Alt+LMB tumble, Alt+MMB track, Alt+RMB or the wheel dolly, F frames everything); the side
//! panel edits the containers' shading and the lights live; `Save scene` writes the edits and the
//! view back as a scene file, `Save image` the picture (docs/viewer.md).

mod app;
pub mod document;
mod gfx;
mod panel;
mod ramp_editor;
pub mod view;

use anyhow::{Context, Result, bail};
use nimbus_render::{Engine, RenderOptions};
use nimbus_scene::frames::FrameRange;
use std::path::PathBuf;

/// Which renderer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum)]
pub enum RendererArg {
    /// The GPU where an adapter exists, else the reference (at a low resolution).
    #[default]
    Auto,
    /// The GPU; an error without an adapter.
    Gpu,
    /// The CPU reference, at a low resolution.
    Reference,
}

/// `nimbus view`'s arguments.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The file to view: a scene file (.toml), a grid file (.vdb, nCache .xml), a Maya scene
    /// (.ma) or a mesh file (.gltf, .glb, .obj).
    pub input: PathBuf,
    /// Which renderer draws.
    #[arg(long, value_enum, default_value_t = RendererArg::Auto)]
    pub renderer: RendererArg,
    /// Image size WIDTHxHEIGHT (default: the file's).
    #[arg(long, value_parser = parse_resolution)]
    pub res: Option<[u32; 2]>,
    /// Samples per pixel the still image accumulates to (default: the file's, at least 16);
    /// `Save scene` writes it as the scene's.
    #[arg(long)]
    pub spp: Option<u32>,
    /// The frame to open at (default: the file's own).
    #[arg(long, allow_negative_numbers = true)]
    pub frame: Option<i32>,
    /// A sequence's frames for the time slider and Play: N, A-B or A-BxSTEP.
    #[arg(long, value_parser = FrameRange::parse)]
    pub frames: Option<FrameRange>,
    /// The camera to look through (Maya scenes).
    #[arg(long)]
    pub camera: Option<String>,
    /// Frames a second to keep while the view moves (the fluid scale drops to keep it).
    #[arg(long, default_value_t = 15.0)]
    pub fps: f64,
    /// Where `Save scene` writes (default: the scene file itself; beside a grid or mesh file as
    /// .toml).
    #[arg(long)]
    pub save_scene: Option<PathBuf>,
    /// Where `Save image` writes, PNG or EXR (default: <input>.view.png).
    #[arg(long)]
    pub save_image: Option<PathBuf>,
    /// Start in the splat preview.
    #[arg(long)]
    pub splat: bool,
    /// Start in stereo, shown this way.
    #[arg(long, value_enum)]
    pub stereo: Option<view::StereoView>,
    /// Measure: tumble the camera by itself for this many seconds (as a steady Alt+drag would),
    /// then let the image converge, print the frames a second while moving and the time to
    /// converge, and close (docs/performance.md).
    #[arg(long, value_name = "SECONDS")]
    pub bench_tumble: Option<f64>,
    /// Write the viewer's state (samples, compiles, the ramp handles' positions) to this TOML
    /// file every frame: for scripted input and tests.
    #[arg(long, hide = true)]
    pub report: Option<PathBuf>,
}

fn parse_resolution(s: &str) -> Result<[u32; 2], String> {
    let bad = || format!("`{s}` is not WIDTHxHEIGHT (e.g. 800x600)");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!("{s}: each side must be in 1..=16384"));
    }
    Ok([w, h])
}

/// The most pixels the reference renders a view at (320×240): it draws a sample of that in
/// about a second on two cores.
const REFERENCE_PIXELS: u64 = 320 * 240;

/// Opens the window and runs until it is closed.
pub fn run(args: Args) -> Result<()> {
    if args.spp == Some(0) {
        bail!("--spp must be at least 1");
    }
    if args
        .bench_tumble
        .is_some_and(|s| !(s.is_finite() && s > 0.0))
    {
        bail!("--bench-tumble must be a positive number of seconds");
    }
    if !(args.fps.is_finite() && args.fps > 0.0) {
        bail!("--fps {} must be a positive number", args.fps);
    }
    let choice = match args.renderer {
        RendererArg::Auto => nimbus_render::Renderer::Auto,
        RendererArg::Gpu => nimbus_render::Renderer::Gpu,
        RendererArg::Reference => nimbus_render::Renderer::Reference,
    };
    let (mut engine, notice) = Engine::new(choice).context("--renderer gpu")?;
    // with a GPU, a scene it cannot take is an error here: the reference would stand in at the
    // full size, far too slow to look at
    if let Engine::Gpu { auto, .. } = &mut engine {
        *auto = false;
    }
    let mut overrides = nimbus_io::scene::Overrides {
        resolution: args.res,
        spp: args.spp,
        seed: None,
        camera: args.camera.clone(),
    };
    let mut doc =
        document::Document::open(&args.input, overrides.clone(), args.frames, args.frame)?;
    let mut notices: Vec<String> = notice.into_iter().collect();
    if engine.gpu().is_none() {
        let r = &doc.scene.render;
        let pixels = u64::from(r.width) * u64::from(r.height);
        if pixels > REFERENCE_PIXELS {
            let k = (REFERENCE_PIXELS as f64 / pixels as f64).sqrt();
            let size = [
                ((f64::from(r.width) * k) as u32).max(1),
                ((f64::from(r.height) * k) as u32).max(1),
            ];
            notices.push(format!(
                "the CPU reference draws the view at {}x{} (the file's {}x{} with a GPU)",
                size[0], size[1], r.width, r.height
            ));
            overrides.resolution = Some(size);
            let camera = doc.orbit.clone();
            doc = document::Document::open(&args.input, overrides, args.frames, args.frame)?;
            doc.orbit = camera;
        }
    }
    for warning in doc.warnings() {
        eprintln!("warning: {warning}");
    }
    for notice in &notices {
        eprintln!("notice: {notice}");
    }
    let options = RenderOptions {
        renderer: choice,
        ..RenderOptions::default()
    };
    let mut view = view::View::new(&engine, options, args.fps);
    if args.splat {
        view.mode = view::Mode::Splat;
    }
    app::run(app::Launch {
        args,
        doc,
        view,
        notices,
    })
}
