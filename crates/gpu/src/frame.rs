//! A GPU frame: the passes in the order they run, as docs/architecture.md lists them — upload
//! ([`crate::atlas`]), light cache ([`crate::shadow`]: exact rays or opacity maps), march
//! ([`crate::march`]), upsample where the volume pass runs smaller ([`crate::upsample`]), readback.
//! A scene is prepared once ([`Prepared::new`]) and renders any number of samples.

use crate::atlas::Uploaded;
use crate::device::Gpu;
use crate::error::Error;
use crate::layout::Layout;
use crate::light_cache;
use crate::march::{self, MAX_CONTAINERS, MarchPass};
use crate::plan::{LightCache, Plan};
use crate::shadow;
use crate::upsample::Upsample;
use nimbus_scene::image::Image;
use nimbus_scene::occupancy::Occupancy;
use nimbus_scene::scene::Scene;

/// How the GPU renders, beyond the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The volume pass runs at this fraction of the output resolution (in (0, 1]) and is
    /// upsampled bilinearly: 0.5 marches a quarter of the rays.
    pub fluid_scale: f32,
    /// Where the light cache comes from.
    pub shadows: shadow::Method,
    /// The Fourier opacity maps' size (with [`shadow::Method::FourierOpacityMaps`]).
    pub maps: shadow::MapOptions,
    /// How a reduced march reaches the output size where the scene has meshes.
    pub upsampling: Upsampling,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            fluid_scale: 1.0,
            shadows: shadow::Method::default(),
            maps: shadow::MapOptions::default(),
            upsampling: Upsampling::default(),
        }
    }
}

/// How the fluid, marched at `fluid_scale` < 1, meets the meshes at the output size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Upsampling {
    /// The surfaces traced and shaded at the output size and the reduced fluid (C and T)
    /// composited over them; pixels whose surroundings see other surfaces (silhouettes)
    /// marched at the output size: no halos (docs/shading.md §surfaces).
    #[default]
    DepthAware,
    /// Surfaces and fluid marched together at the reduced size, upsampled bilinearly (soft
    /// surfaces, halos where they meet fluid): for comparison.
    Bilinear,
}

/// A scene prepared on the GPU: its passes, in order.
pub struct Prepared<'g> {
    gpu: &'g Gpu,
    /// The output size.
    output: (u32, u32),
    /// How it renders.
    options: Options,
    /// 1. The scene's grids, values, ramps and bricks on the GPU.
    atlas: Uploaded,
    /// 2. The light cache the march reads its shadows from.
    cache: LightCache,
    /// What the cache was made from ([`crate::layout::shadow_inputs`]).
    shadow_inputs: Vec<u8>,
    /// 3. The march.
    march: MarchPass,
    /// 4. The pass to the output size, where the march runs smaller.
    upsample: Option<Upsample>,
    /// Where the preparation went.
    pub timings: Timings,
}

/// Seconds each stage of [`Prepared::new`] took, start to finish on the host.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Timings {
    /// Packing the grids, ramps and bricks and creating their textures.
    pub upload: f64,
    /// Compiling the light cache's pipelines (what the preparing thread waits for: they compile
    /// on another thread while the grids upload).
    pub cache_compile: f64,
    /// Running them (the shadow rays or opacity maps), submit to done.
    pub cache_run: f64,
    /// Compiling the march pipeline (what the preparing thread waits for, as above).
    pub march_compile: f64,
}

impl Timings {
    /// Seconds spent filling the light cache (shadow rays or opacity maps, with their compiles).
    pub fn light_cache(&self) -> f64 {
        self.cache_compile + self.cache_run
    }
}

impl std::fmt::Display for Timings {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "upload {:.2} s, light cache {:.2} s (compile {:.2} s), march compile {:.2} s",
            self.upload,
            self.light_cache(),
            self.cache_compile,
            self.march_compile
        )
    }
}

impl<'g> Prepared<'g> {
    /// Uploads `scene`, fills its light cache and builds its march (and upsample) passes.
    pub fn new(gpu: &'g Gpu, scene: &Scene, options: &Options) -> Result<Self, Error> {
        let n = scene.containers.len();
        if n > MAX_CONTAINERS {
            return Err(Error::TooManyContainers(n, MAX_CONTAINERS));
        }
        checked(gpu, || {
            let clock = std::time::Instant::now();
            let layout = Layout::new(scene);
            let plan = Plan::new(&layout);
            let (_, split) = march_size(scene, &layout, options);
            // The pipelines compile on other threads while the grids upload and the light cache
            // fills: the driver compiles on the calling thread (lavapipe, S1b: the compiles this
            // thread waits for 0.29 → 0.16 s). Each thread's errors are its own (wgpu's error
            // scopes are per thread).
            let (atlas, cache, mut timings) = std::thread::scope(|s| {
                let exact = options.shadows == shadow::Method::Exact && !plan.bakes.is_empty();
                let cache_ahead = exact.then(|| {
                    s.spawn(|| {
                        checked(gpu, || {
                            light_cache::compile_pipelines(gpu, scene, &layout, &plan);
                            Ok(())
                        })
                    })
                });
                let march_ahead = s.spawn(|| {
                    checked(gpu, || {
                        march::compile_pipelines(gpu, &layout, &plan.layers, split);
                        Ok(())
                    })
                });
                let atlas = Uploaded::new(gpu, scene, layout.clone())?;
                let upload = clock.elapsed().as_secs_f64();
                let wait = std::time::Instant::now();
                cache_ahead.map_or(Ok(()), joined)?;
                let waited = wait.elapsed().as_secs_f64();
                let start = std::time::Instant::now();
                let cache = shadow::build(gpu, scene, &atlas, options.shadows, &options.maps)?;
                let cache_run = start.elapsed().as_secs_f64() - cache.compile_seconds;
                let wait = std::time::Instant::now();
                joined(march_ahead)?;
                let timings = Timings {
                    upload,
                    cache_compile: waited + cache.compile_seconds,
                    cache_run,
                    march_compile: wait.elapsed().as_secs_f64(),
                };
                Ok::<_, Error>((atlas, cache, timings))
            })?;
            let (march, upsample, compile) = passes(gpu, scene, &atlas, &cache, options)?;
            timings.march_compile += compile;
            Ok(Self {
                gpu,
                output: (scene.render.width, scene.render.height),
                options: *options,
                shadow_inputs: crate::layout::shadow_inputs(&atlas.layout, scene),
                atlas,
                cache,
                march,
                upsample,
                timings,
            })
        })
    }

    /// Takes `scene`, an edit of the prepared scene with the same grids (what a viewer's slider
    /// makes: a ramp, a colour, a bias, a light, a texture amplitude, the camera): its values are
    /// written over the old ones, the light cache is filled again where the edit changes what it
    /// is made from (not for a colour, a light's colour or the camera), and the samples start
    /// over; the meshes' tables (their hierarchy, triangles and materials) are built again from
    /// `scene`. Where the edit changes only values this compiles nothing (the shaders' text is
    /// the same and [`Gpu::program`] has them). False, and nothing changed, where the edit moves
    /// the atlas (containers, lights, which grids are read): prepare it anew.
    pub fn edit_values(&mut self, scene: &Scene) -> Result<bool, Error> {
        self.edit(scene, self.options.fluid_scale)
    }

    /// [`Prepared::edit_values`] with the volume pass at `fluid_scale` from now on (a viewer
    /// marches smaller while the camera moves): the passes are rebuilt at the new size, which
    /// compiles nothing once the upsample pass has been compiled.
    pub fn edit(&mut self, scene: &Scene, fluid_scale: f32) -> Result<bool, Error> {
        let gpu = self.gpu;
        let output = (scene.render.width, scene.render.height);
        let layout = crate::layout::Layout::new(scene);
        let shadow_inputs = crate::layout::shadow_inputs(&layout, scene);
        if output != self.output || !self.atlas.rewrite(gpu, scene, layout)? {
            return Ok(false);
        }
        checked(gpu, || {
            let mut timings = Timings::default();
            if shadow_inputs != self.shadow_inputs {
                let start = std::time::Instant::now();
                self.cache = shadow::build(
                    gpu,
                    scene,
                    &self.atlas,
                    self.options.shadows,
                    &self.options.maps,
                )?;
                self.shadow_inputs = shadow_inputs;
                timings.cache_compile = self.cache.compile_seconds;
                timings.cache_run = start.elapsed().as_secs_f64() - self.cache.compile_seconds;
            }
            let options = Options {
                fluid_scale,
                ..self.options
            };
            let (march, upsample, compile) =
                passes(gpu, scene, &self.atlas, &self.cache, &options)?;
            self.options = options;
            timings.march_compile = compile;
            self.march = march;
            self.upsample = upsample;
            self.timings = timings;
            Ok(true)
        })
    }

    /// Takes `camera` for the next samples, where nothing but the camera changed since the scene
    /// was prepared or edited: the march's view is all that moves (the light cache does not
    /// follow the camera). False, and nothing changed, where the scene has depth-map lights (a
    /// directional light's cascades follow the camera, and the maps are drawn again with any
    /// edit): the edit must go through [`Prepared::edit`].
    pub fn set_camera(&mut self, camera: &nimbus_scene::camera::Camera) -> bool {
        if !self.atlas.layout.depth_lights.is_empty() {
            return false;
        }
        self.march.set_camera(camera);
        true
    }

    /// Records one march of sample `sample` (added to the accumulation unless it is the first).
    pub fn encode(&mut self, encoder: &mut wgpu::CommandEncoder, sample: u32) {
        self.march.encode(self.gpu, encoder, sample);
    }

    /// Marches sample `sample` and waits: the wall time of submit-to-done and, where the device
    /// has timestamp queries, the GPU time of the pass, in seconds.
    pub fn march_timed(&mut self, sample: u32) -> Result<(f64, Option<f64>), Error> {
        self.march.march_timed(self.gpu, sample)
    }

    /// Marches sample `sample` and waits for it.
    pub fn march(&mut self, sample: u32) -> Result<(), Error> {
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        self.encode(&mut encoder, sample);
        self.gpu.queue.submit([encoder.finish()]);
        self.gpu.wait()
    }

    /// The average of `spp` accumulated samples at the output size (upsampled on the GPU where
    /// the march runs smaller).
    pub fn read(&self, spp: u32) -> Result<Image, Error> {
        let Some(upsample) = &self.upsample else {
            return self.read_volume(spp);
        };
        Ok(Image {
            width: self.output.0,
            height: self.output.1,
            pixels: upsample.read(self.gpu, spp)?,
        })
    }

    /// The average of `spp` accumulated samples at the march's own size.
    pub fn read_volume(&self, spp: u32) -> Result<Image, Error> {
        self.march.read(self.gpu, spp)
    }

    /// Marches `spp` jittered samples, accumulating on the GPU, and reads back their average.
    pub fn render(&mut self, spp: u32) -> Result<Image, Error> {
        for sample in 0..spp.max(1) {
            self.march(sample)?;
        }
        self.read(spp)
    }
}

/// Runs `f` with the device's out-of-memory, validation and internal errors caught and returned
/// (an internal one: a backend that cannot translate a shader, e.g. GL and WGSL's `textureLoad`
/// from a depth texture).
fn checked<T>(gpu: &Gpu, f: impl FnOnce() -> Result<T, Error>) -> Result<T, Error> {
    let device = &gpu.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
    let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let result = f();
    for popped in [validation.pop(), internal.pop(), scope.pop()] {
        if let Some(e) = pollster::block_on(popped) {
            return Err(Error::Device(e.to_string()));
        }
    }
    result
}

/// The passes after the light cache: the march and the upsample, with the march's compile
/// seconds.
fn passes(
    gpu: &Gpu,
    scene: &Scene,
    atlas: &Uploaded,
    cache: &LightCache,
    options: &Options,
) -> Result<(MarchPass, Option<Upsample>, f64), Error> {
    let output = (scene.render.width, scene.render.height);
    let (size, split) = march_size(scene, &atlas.layout, options);
    let (march, compile) = MarchPass::new(gpu, scene, atlas, cache, size, output, split)?;
    let upsample = if size == output {
        None
    } else {
        let regions = march.split_regions();
        Some(Upsample::new(
            gpu,
            march.accumulation(),
            size,
            output,
            regions,
        )?)
    };
    Ok((march, upsample, compile))
}

/// The size the march runs at, and whether it is split (the surfaces at the output size).
fn march_size(scene: &Scene, layout: &Layout, options: &Options) -> ((u32, u32), bool) {
    let output = (scene.render.width, scene.render.height);
    // without a fluid there is nothing to march smaller: the surfaces are drawn at full size
    let scale = if scene.containers.is_empty() {
        1.0
    } else {
        options.fluid_scale.clamp(0.05, 1.0)
    };
    let reduce = |n: u32| ((n as f32 * scale).round() as u32).max(1);
    let size = (reduce(output.0), reduce(output.1));
    let split = size != output && layout.has_meshes && options.upsampling == Upsampling::DepthAware;
    (size, split)
}

/// What a thread that compiles ahead returned (its panic goes on here).
fn joined(thread: std::thread::ScopedJoinHandle<'_, Result<(), Error>>) -> Result<(), Error> {
    thread
        .join()
        .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
}

/// Whether `scene` renders as its background alone: no mesh and no container, or none that can
/// hold extinction anywhere (an all-zero grid): nothing to upload, compile or march.
pub fn renders_empty(scene: &Scene) -> bool {
    scene.meshes.is_empty()
        && scene
            .containers
            .iter()
            .all(|c| Occupancy::new(c, c.shading.render_interpolator).holds_nothing())
}

/// The image of a scene that renders empty: its background, alpha 0.
pub fn background(scene: &Scene) -> Image {
    let [r, g, b] = scene.render.background;
    Image::filled(scene.render.width, scene.render.height, [r, g, b, 0.0])
}

/// Renders `scene`, averaging `scene.render.spp` jittered frames.
pub fn render(gpu: &Gpu, scene: &Scene, options: &Options) -> Result<Image, Error> {
    if renders_empty(scene) {
        return Ok(background(scene));
    }
    Prepared::new(gpu, scene, options)?.render(scene.render.spp)
}
