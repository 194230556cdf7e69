//! One render library for every front end (the CLI now; the viewer and the Python bindings next):
//! which renderer draws — `auto` is the GPU where an adapter exists and the scene fits it, else
//! the CPU reference, with a notice saying why — one validated [`RenderOptions`] for both back
//! ends, a one-shot [`render`], and a progressive [`Session`]: prepare a scene, add samples, read
//! the image so far, swap in an edited scene.

pub mod interactive;
mod settings;
pub mod splat;

pub use settings::settings_toml;

use nimbus_gpu::Gpu;
use nimbus_gpu::frame::{Prepared, Timings};
use nimbus_scene::image::Image;
use nimbus_scene::scene::Scene;
use std::sync::Arc;

/// Which renderer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Renderer {
    /// The GPU where an adapter exists and the scene fits it, else the CPU reference.
    #[default]
    Auto,
    /// The GPU renderer (wgpu): an error when there is no adapter or the scene does not fit.
    Gpu,
    /// The CPU reference renderer: exact, slow.
    Reference,
}

impl Renderer {
    /// Its name on the command line and in a render's settings: `auto`, `gpu`, `reference`.
    pub fn name(self) -> &'static str {
        match self {
            Renderer::Auto => "auto",
            Renderer::Gpu => "gpu",
            Renderer::Reference => "reference",
        }
    }
}

impl std::fmt::Display for Renderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How a scene is rendered, beyond what the scene itself says (size, samples, seed, camera).
/// [`RenderOptions::validate`] is the one place its ranges are checked.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Which renderer draws.
    pub renderer: Renderer,
    /// GPU only: the volume pass runs at this fraction of the image size, in [0.05, 1], and is
    /// upsampled.
    pub fluid_scale: f32,
    /// GPU only: how a reduced volume pass meets the meshes at the output size.
    pub upsampling: nimbus_gpu::frame::Upsampling,
    /// The reference's own settings (its step scale must be in (0, 64]).
    pub reference: nimbus_reference::Options,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            renderer: Renderer::Auto,
            fluid_scale: 1.0,
            upsampling: nimbus_gpu::frame::Upsampling::default(),
            reference: nimbus_reference::Options::default(),
        }
    }
}

impl RenderOptions {
    /// Checks every range: the fluid scale in [0.05, 1], the reference's step scale in (0, 64]
    /// and a positive shadow-ray count.
    pub fn validate(&self) -> Result<(), Error> {
        let scale = self.fluid_scale;
        if !(0.05..=1.0).contains(&scale) {
            return Err(Error::Options(format!(
                "the fluid scale {scale} is outside [0.05, 1]"
            )));
        }
        let step = self.reference.step_scale;
        if !(step > 0.0 && step <= 64.0) {
            return Err(Error::Options(format!(
                "the step scale {step} is outside (0, 64]"
            )));
        }
        if self.reference.shadow_rays == nimbus_reference::ShadowRays::PerRay(0) {
            return Err(Error::Options("0 shadow rays per camera ray".into()));
        }
        Ok(())
    }

    fn gpu(&self) -> nimbus_gpu::frame::Options {
        nimbus_gpu::frame::Options {
            fluid_scale: self.fluid_scale,
            upsampling: self.upsampling,
            ..Default::default()
        }
    }
}

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
    /// The GPU renderer was asked for and there is no adapter.
    #[error("{0}")]
    NoGpu(#[source] nimbus_gpu::device::Error),
    /// The GPU renderer was asked for and it cannot render the scene (or it failed).
    #[error(transparent)]
    Gpu(#[from] nimbus_gpu::Error),
    /// An image was asked for before any sample was rendered.
    #[error("no samples rendered yet")]
    NoSamples,
}

/// The renderer a run settled on. A GPU engine keeps its device, and with it the programs it
/// compiled, from one frame of a sequence to the next.
pub enum Engine {
    /// The GPU, on this device; `auto` says whether the reference may stand in.
    Gpu {
        /// The device.
        gpu: Box<Gpu>,
        /// Whether a scene the GPU refuses falls back to the reference (`auto`).
        auto: bool,
    },
    /// The CPU reference.
    Reference,
}

impl Engine {
    /// Resolves `choice`; with `auto` and no adapter, the reference and a notice saying why.
    pub fn new(choice: Renderer) -> Result<(Self, Option<String>), Error> {
        match choice {
            Renderer::Reference => Ok((Self::Reference, None)),
            Renderer::Gpu => {
                let gpu = Gpu::new().map_err(Error::NoGpu)?;
                Ok((
                    Self::Gpu {
                        gpu: Box::new(gpu),
                        auto: false,
                    },
                    None,
                ))
            }
            Renderer::Auto => match Gpu::new() {
                Ok(gpu) => Ok((
                    Self::Gpu {
                        gpu: Box::new(gpu),
                        auto: true,
                    },
                    None,
                )),
                Err(e) => Ok((
                    Self::Reference,
                    Some(format!("{e}; rendering with the CPU reference")),
                )),
            },
        }
    }

    /// The GPU device, if this engine has one.
    pub fn gpu(&self) -> Option<&Gpu> {
        match self {
            Self::Gpu { gpu, .. } => Some(gpu),
            Self::Reference => None,
        }
    }
}

/// What a session draws with.
enum State<'e> {
    /// A scene that can hold no extinction anywhere: its background, nothing prepared.
    Empty,
    /// Prepared on the GPU; samples accumulate there.
    Gpu(Box<Prepared<'e>>),
    /// The reference; the sum of the samples so far, per pixel.
    Reference(Vec<[f32; 4]>),
}

/// A render in progress: the scene prepared once, samples added as they are wanted, the image so
/// far readable at any point (a viewer's loop), the scene swappable for an edited one.
pub struct Session<'e> {
    engine: &'e Engine,
    options: RenderOptions,
    scene: Scene,
    state: State<'e>,
    samples: u32,
    notice: Option<String>,
    /// The GPU time of the last sample's march, where the device has timestamp queries.
    gpu_seconds: Option<f64>,
}

impl<'e> Session<'e> {
    /// Prepares `scene` on `engine` (on the GPU: upload, light cache, pipelines). Where the GPU
    /// refuses the scene and the choice was `auto`, the reference takes over and [`Session::notice`]
    /// says why.
    pub fn new(engine: &'e Engine, scene: Scene, options: &RenderOptions) -> Result<Self, Error> {
        options.validate()?;
        let mut session = Self {
            engine,
            options: *options,
            scene,
            state: State::Empty,
            samples: 0,
            notice: None,
            gpu_seconds: None,
        };
        session.prepare()?;
        Ok(session)
    }

    fn prepare(&mut self) -> Result<(), Error> {
        self.samples = 0;
        self.state = match self.engine {
            Engine::Reference => State::Reference(Vec::new()),
            Engine::Gpu { .. } if nimbus_gpu::frame::renders_empty(&self.scene) => State::Empty,
            Engine::Gpu { gpu, auto } => {
                match Prepared::new(gpu, &self.scene, &self.options.gpu()) {
                    Ok(p) => State::Gpu(Box::new(p)),
                    Err(e) if *auto => {
                        self.notice = Some(format!(
                            "the GPU cannot render this scene ({e}); rendering with the CPU reference"
                        ));
                        State::Reference(Vec::new())
                    }
                    Err(e) => return Err(e.into()),
                }
            }
        };
        Ok(())
    }

    /// Why the reference draws although a GPU was there (`auto` only).
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// What draws this session's samples: [`Renderer::Gpu`] or [`Renderer::Reference`].
    pub fn renderer(&self) -> Renderer {
        match self.state {
            State::Reference(_) => Renderer::Reference,
            State::Empty | State::Gpu(_) => Renderer::Gpu,
        }
    }

    /// Where the GPU's preparation went (None off the GPU).
    pub fn gpu_timings(&self) -> Option<Timings> {
        match &self.state {
            State::Gpu(p) => Some(p.timings),
            _ => None,
        }
    }

    /// The GPU time of the last sample's march (None off the GPU, or where the device has no
    /// timestamp queries).
    pub fn gpu_seconds(&self) -> Option<f64> {
        self.gpu_seconds
    }

    /// The fluid scale the GPU marches at.
    pub fn fluid_scale(&self) -> f32 {
        self.options.fluid_scale
    }

    /// The samples per pixel rendered so far.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The scene being rendered.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Renders `n` more samples per pixel; `progress` hears of the reference's finished rows.
    pub fn add_samples(&mut self, n: u32, progress: &(dyn Fn(u32) + Sync)) -> Result<(), Error> {
        let range = self.samples..self.samples + n;
        match &mut self.state {
            State::Empty => {}
            State::Gpu(p) => {
                // only the last sample is timed: reading its timestamps back is one more wait
                let last = range.end.saturating_sub(1);
                for sample in range {
                    if sample == last {
                        self.gpu_seconds = p.march_timed(sample)?.1;
                    } else {
                        p.march(sample)?;
                    }
                }
            }
            State::Reference(sum) => {
                let image = nimbus_reference::render_samples(
                    &self.scene,
                    &self.options.reference,
                    range,
                    progress,
                );
                if sum.is_empty() {
                    sum.resize(image.pixels.len(), [0.0; 4]);
                }
                for (s, p) in sum.iter_mut().zip(&image.pixels) {
                    for c in 0..4 {
                        s[c] += p[c] * n as f32;
                    }
                }
            }
        }
        self.samples += n;
        Ok(())
    }

    /// The average of the samples so far.
    pub fn image(&self) -> Result<Image, Error> {
        if self.samples == 0 {
            return Err(Error::NoSamples);
        }
        let r = &self.scene.render;
        Ok(match &self.state {
            State::Empty => nimbus_gpu::frame::background(&self.scene),
            State::Gpu(p) => p.read(self.samples)?,
            State::Reference(sum) => {
                let n = self.samples as f32;
                Image {
                    width: r.width,
                    height: r.height,
                    pixels: sum.iter().map(|p| p.map(|v| v / n)).collect(),
                }
            }
        })
    }

    /// Swaps in an edited scene and starts its samples again. On the GPU, an edit that keeps the
    /// grids (a ramp, a colour, a light, the camera) rewrites the prepared scene's values in place
    /// and compiles nothing where only values changed; any other edit prepares it anew.
    pub fn set_scene(&mut self, scene: Scene) -> Result<(), Error> {
        let same_grids = self.scene.containers.len() == scene.containers.len()
            && self
                .scene
                .containers
                .iter()
                .zip(&scene.containers)
                .all(|(a, b)| {
                    a.resolution == b.resolution
                        && (Arc::ptr_eq(&a.grids, &b.grids) || a.grids == b.grids)
                });
        self.scene = scene;
        if let State::Gpu(p) = &mut self.state
            && same_grids
            && p.edit(&self.scene, self.options.fluid_scale)?
        {
            self.samples = 0;
            return Ok(());
        }
        self.notice = None;
        self.prepare()
    }

    /// Looks through `camera` from the next sample on, the scene otherwise as it is (a viewer's
    /// navigation): on the GPU only the march's view moves — nothing is uploaded, compiled or
    /// allocated — unless a depth map follows the camera, where the scene is edited as by
    /// [`Session::set_scene`].
    pub fn set_camera(&mut self, camera: nimbus_scene::camera::Camera) -> Result<(), Error> {
        if let State::Gpu(p) = &mut self.state
            && p.set_camera(&camera)
        {
            self.scene.camera = camera;
            self.samples = 0;
            return Ok(());
        }
        let mut scene = self.scene.clone();
        scene.camera = camera;
        self.set_scene(scene)
    }

    /// [`Session::set_scene`] with the volume pass at `fluid_scale` from now on (GPU only, in
    /// [0.05, 1]): a viewer marches smaller while the camera moves and at full size once it
    /// stops. A change of scale alone compiles nothing once each size's passes exist.
    pub fn set_scene_at(&mut self, scene: Scene, fluid_scale: f32) -> Result<(), Error> {
        let options = RenderOptions {
            fluid_scale,
            ..self.options
        };
        options.validate()?;
        self.options = options;
        self.set_scene(scene)
    }
}

/// A finished render.
#[derive(Debug)]
pub struct Rendered {
    /// The image, the average of the scene's samples per pixel.
    pub image: Image,
    /// What drew it: [`Renderer::Gpu`] or [`Renderer::Reference`].
    pub renderer: Renderer,
    /// Why the reference drew it although a GPU was there (`auto` only).
    pub notice: Option<String>,
}

/// Renders `scene` at its own samples per pixel.
pub fn render(engine: &Engine, scene: &Scene, options: &RenderOptions) -> Result<Rendered, Error> {
    let mut session = Session::new(engine, scene.clone(), options)?;
    session.add_samples(scene.render.spp.max(1), &|_| {})?;
    Ok(Rendered {
        image: session.image()?,
        renderer: session.renderer(),
        notice: session.notice.take(),
    })
}
