//! The nimbus CPU reference renderer: the ground truth the GPU path is measured against, and the
//! fallback where no GPU adapter exists.
//!
//! It evaluates the shading model of docs/shading.md exactly — exact ramps, exact shadow rays marched
//! towards every light at a fine step — with jittered samples per pixel. Rows are rendered in parallel
//! with rayon; every random number is a hash of (pixel, frame, sample, seed), so an image is
//! bit-identical on any number of threads.

mod march;
mod sampler;
mod surface;
mod volume;

pub use march::ShadowRays;
pub use sampler::Sampler;
pub use volume::{Sample, Volume};

use glam::Vec3;
use march::{Integrator, Scratch};
use nimbus_scene::camera::RayGenerator;
use nimbus_scene::image::Image;
use nimbus_scene::light::Light;
use nimbus_scene::params::LightParams;
use nimbus_scene::scene::Scene;
use rayon::prelude::*;

/// How the reconstruction filter weighs positions within and around a pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PixelFilter {
    /// Uniform over the pixel's square.
    #[default]
    Box,
    /// Gaussian of standard deviation ½ pixel, truncated at 2 pixels (Mitsuba's default).
    Gaussian,
}

/// Reference-only settings (the scene's [`nimbus_scene::scene::RenderSettings`] give size, spp,
/// seed). The defaults were chosen on S1b (docs/performance.md): marching finer than one sample per
/// voxel changed nothing measurable, while 16 shadow rays per camera ray cut the noise more per
/// second than more camera rays do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// March this many times finer than the scene's quality asks (1 = the scene's step).
    pub step_scale: f32,
    /// Shadow-ray strategy.
    pub shadow_rays: ShadowRays,
    /// Pixel filter.
    pub filter: PixelFilter,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            step_scale: 1.0,
            shadow_rays: ShadowRays::PerRay(16),
            filter: PixelFilter::Box,
        }
    }
}

/// Renders `scene`; `progress` is told how many rows are done.
pub fn render(scene: &Scene, options: &Options, progress: &(dyn Fn(u32) + Sync)) -> Image {
    render_samples(scene, options, 0..scene.render.spp.max(1), progress)
}

/// Renders samples `samples` of every pixel of `scene` and averages them: sample `s` is the same
/// whichever range holds it, so the samples of a progressive render add up to [`render`]'s.
pub fn render_samples(
    scene: &Scene,
    options: &Options,
    samples: std::ops::Range<u32>,
    progress: &(dyn Fn(u32) + Sync),
) -> Image {
    let r = &scene.render;
    let (width, height) = (r.width, r.height);
    let rays = RayGenerator::new(&scene.camera, width, height);
    let volumes: Vec<Volume> = scene.containers.iter().map(Volume::new).collect();
    let integrator = Integrator {
        params: volumes.iter().map(|v| v.params).collect(),
        volumes,
        surfaces: crate::surface::Surfaces::new(&scene.meshes),
        lights: scene
            .lights
            .iter()
            .map(|l| Light {
                depth_map: l.depth_map,
                shadow_rays: l.shadow_rays,
                ..LightParams::new(l).light()
            })
            .collect(),
        step_scale: options.step_scale.max(1e-3),
        shadow_rays: if r.jitter {
            options.shadow_rays
        } else {
            ShadowRays::All
        },
    };
    let background = Vec3::from(r.background);
    let done = std::sync::atomic::AtomicU32::new(0);
    let mut pixels = vec![[0.0f32; 4]; width as usize * height as usize];
    pixels
        .par_chunks_mut(width as usize)
        .enumerate()
        .for_each_init(Scratch::default, |scratch, (y, row)| {
            let y = y as u32;
            for (x, out) in row.iter_mut().enumerate() {
                let x = x as u32;
                let (mut c_sum, mut t_sum) = (Vec3::ZERO, Vec3::ZERO);
                for sample in samples.clone() {
                    let mut sampler = Sampler::new(x, y, r.frame, sample, r.seed);
                    let (dx, dy) = if r.jitter {
                        pixel_offset(options.filter, &mut sampler)
                    } else {
                        (0.5, 0.5)
                    };
                    let ray = rays.ray(f64::from(x) + dx, f64::from(y) + dy);
                    let (c, t) = integrator.trace(&ray, &mut sampler, r.jitter, scratch);
                    c_sum += c;
                    t_sum += t;
                }
                let n = samples.len().max(1) as f32;
                let (c, t) = (c_sum / n, t_sum / n);
                let rgb = c + t * background;
                *out = [rgb.x, rgb.y, rgb.z, 1.0 - t.element_sum() / 3.0];
            }
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
        });
    Image {
        width,
        height,
        pixels,
    }
}

/// A jittered position inside (or around, for the Gaussian) the pixel, from its top-left corner.
fn pixel_offset(filter: PixelFilter, sampler: &mut Sampler) -> (f64, f64) {
    match filter {
        PixelFilter::Box => (f64::from(sampler.uniform()), f64::from(sampler.uniform())),
        PixelFilter::Gaussian => loop {
            // Box–Muller, σ = ½, rejected beyond 2 pixels
            let (u1, u2) = (
                f64::from(sampler.uniform()).max(1e-12),
                f64::from(sampler.uniform()),
            );
            let r = 0.5 * (-2.0 * u1.ln()).sqrt();
            let (dx, dy) = (
                r * (std::f64::consts::TAU * u2).cos(),
                r * (std::f64::consts::TAU * u2).sin(),
            );
            if dx.abs() <= 2.0 && dy.abs() <= 2.0 {
                break (0.5 + dx, 0.5 + dy);
            }
        },
    }
}
