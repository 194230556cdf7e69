//! The viewer's render loop, without a window: what each tick draws. While the scene changes
//! (navigation, an edit, playback) a frame is one sample at the fluid scale [`Pace`] keeps near
//! the target frame time; once it has been still for [`SETTLE`], samples accumulate at full scale
//! up to the scene's samples per pixel. Stereo renders one session per eye; the splat preview
//! draws the voxels as billboards instead.

use nimbus_render::interactive::Pace;
use nimbus_render::{Engine, RenderOptions, Session};
use nimbus_scene::camera::{Eye, Stereo};
use nimbus_scene::image::Image;
use nimbus_scene::scene::Scene;
use std::time::{Duration, Instant};

/// How long the scene must stay unchanged before samples accumulate at full scale.
pub const SETTLE: Duration = Duration::from_millis(200);

/// What the viewer draws.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mode {
    /// The ray march (the renderers' image).
    #[default]
    March,
    /// The splat preview: one shaded billboard a voxel, unshadowed (GPU only).
    Splat,
}

/// How a stereo pair is shown (`--stereo`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum StereoView {
    /// Red from the left eye, green and blue from the right.
    Anaglyph,
    /// The eyes side by side, left on the left.
    SideBySide,
}

/// The render loop's state.
pub struct View<'e> {
    engine: &'e Engine,
    options: RenderOptions,
    /// One session, or the left and right eyes'.
    sessions: Vec<Session<'e>>,
    pace: Pace,
    changed_at: Option<Instant>,
    /// A change not yet in the sessions.
    dirty: bool,
    /// Whether that change is more than the camera.
    values_changed: bool,
    /// What is drawn.
    pub mode: Mode,
    /// Stereo, and how it is shown.
    pub stereo: Option<(Stereo, StereoView)>,
    /// The scale while still (the panel's fluid scale).
    pub still_scale: f32,
    /// The last image made, as shown.
    pub image: Option<Image>,
    /// Seconds the last tick that drew took (render and readback).
    pub frame_seconds: f64,
    /// The GPU time of the last march (where the device has timestamps).
    pub gpu_seconds: Option<f64>,
    /// Seconds a frame costs beyond the tick (the window's paint): counted in the pace.
    pub overhead: f64,
    /// The moving frames' time, smoothed.
    smoothed: f64,
    /// When the last frame after a change started.
    last_paced: Option<Instant>,
    /// Whether the pace has seen a frame's cost.
    learned: bool,
    /// Why the reference draws, or what the splat preview cannot do.
    pub notice: Option<String>,
}

impl<'e> View<'e> {
    /// A view drawing with `engine`; nothing is prepared until the first tick.
    pub fn new(engine: &'e Engine, options: RenderOptions, fps: f64) -> Self {
        Self {
            engine,
            options,
            sessions: Vec::new(),
            pace: Pace::new(fps),
            changed_at: None,
            dirty: false,
            values_changed: false,
            mode: Mode::March,
            stereo: None,
            still_scale: options.fluid_scale,
            image: None,
            frame_seconds: 0.0,
            gpu_seconds: None,
            overhead: 0.0,
            smoothed: 0.0,
            last_paced: None,
            learned: false,
            notice: None,
        }
    }

    /// Whether the scene changed within [`SETTLE`] (frames are reduced and not accumulated).
    pub fn moving(&self) -> bool {
        self.changed_at.is_some_and(|t| t.elapsed() < SETTLE)
    }

    /// The samples per pixel of the image shown, and of a converged one.
    pub fn samples(&self, scene: &Scene) -> (u32, u32) {
        let done = self.sessions.first().map_or(0, |s| s.samples());
        (done, scene.render.spp.max(1))
    }

    /// Shader modules and pipelines the GPU has created so far (0 on the reference).
    pub fn compiles(&self) -> usize {
        self.engine.gpu().map_or(0, |g| g.compiles())
    }

    /// The adapter drawing ("CPU reference" without one).
    pub fn adapter(&self) -> String {
        self.engine
            .gpu()
            .map_or_else(|| "the CPU reference".to_owned(), |g| g.info.name.clone())
    }

    /// The scale the next moving frame marches at.
    pub fn moving_scale(&self) -> f32 {
        self.pace.moving_scale()
    }

    /// The fluid scale of the image shown.
    pub fn scale(&self) -> f32 {
        self.sessions.first().map_or(1.0, |s| s.fluid_scale())
    }

    /// Whether another tick would draw something (the image is not converged, or the scene
    /// has not settled yet).
    pub fn busy(&self, scene: &Scene) -> bool {
        if self.mode == Mode::Splat {
            return self.image.is_none();
        }
        let (done, target) = self.samples(scene);
        self.changed_at.is_some() || done < target || self.sessions.is_empty()
    }

    /// Says the scene changed (its values or the frame): the next frames move.
    pub fn touch(&mut self) {
        self.values_changed = true;
        self.touch_camera();
    }

    /// Says only the camera moved (navigation): the next frames move, and the sessions only
    /// look through the new camera.
    pub fn touch_camera(&mut self) {
        self.changed_at = Some(Instant::now());
        self.dirty = true;
        if self.mode == Mode::Splat {
            self.image = None;
        }
    }

    /// Drops what was prepared: the next tick prepares `scene` anew (a mode or stereo change).
    pub fn reset(&mut self) {
        self.sessions.clear();
        self.image = None;
        self.touch();
    }

    /// Draws what `scene` needs next: one sample (reduced while moving), a splat preview, or
    /// nothing where the image has converged. True where [`View::image`] is new.
    pub fn tick(&mut self, scene: &Scene) -> Result<bool, nimbus_render::Error> {
        let start = Instant::now();
        if self.mode == Mode::Splat {
            if self.image.is_some() {
                self.changed_at = None;
                return Ok(false);
            }
            let Some(gpu) = self.engine.gpu() else {
                self.notice = Some("the splat preview draws on the GPU; there is none".into());
                self.mode = Mode::March;
                return Ok(false);
            };
            self.image = Some(nimbus_render::splat::preview(gpu, scene)?);
            self.changed_at = None;
            self.frame_seconds = start.elapsed().as_secs_f64();
            return Ok(true);
        }
        let moving = self.moving();
        // a frame after a change is one the user waits for: the time since the last such
        // frame (everything the window did in between) sets the pace
        let paced = moving && self.dirty;
        if paced {
            if let Some(last) = self
                .last_paced
                .filter(|t| start.duration_since(*t) < SETTLE)
            {
                let t = start.duration_since(last).as_secs_f64();
                // smoothed: one slow frame (the panel drawn again) does not move the scale
                self.smoothed = if self.smoothed > 0.0 {
                    0.7 * self.smoothed + 0.3 * t
                } else {
                    t
                };
                self.pace.moved(self.smoothed);
            }
            self.last_paced = Some(start);
            self.prepare(scene, self.pace.moving_scale())?;
        } else if self.sessions.is_empty() {
            self.prepare(scene, self.still_scale)?;
        } else if !moving && self.changed_at.take().is_some() && self.scale() != self.still_scale {
            // settled: accumulate at full scale from here (a moving frame at full scale goes on)
            self.prepare(scene, self.still_scale)?;
        }
        self.dirty = false;
        let (done, target) = self.samples(scene);
        if done >= target {
            self.changed_at = self.changed_at.filter(|_| moving);
            return Ok(false);
        }
        for s in &mut self.sessions {
            s.add_samples(1, &|_| {})?;
        }
        self.gpu_seconds = self
            .sessions
            .iter()
            .filter_map(|s| s.gpu_seconds())
            .reduce(|a, b| a + b);
        let images: Vec<Image> = self
            .sessions
            .iter()
            .map(|s| s.image())
            .collect::<Result<_, _>>()?;
        self.image = Some(match (&self.stereo, images.as_slice()) {
            (Some((_, StereoView::Anaglyph)), [l, r]) => Image::anaglyph(l, r),
            (Some((_, StereoView::SideBySide)), [l, r]) => Image::side_by_side(l, r),
            _ => images
                .into_iter()
                .next()
                .ok_or(nimbus_render::Error::NoSamples)?,
        });
        self.frame_seconds = start.elapsed().as_secs_f64();
        if paced && self.smoothed == 0.0 || !moving && !self.learned && self.scale() == 1.0 {
            // the first moving frame's own cost, or before any move a still frame's at full
            // scale (so a heavy scene's first move does not wait for a full-size frame)
            self.pace.moved(self.frame_seconds + self.overhead);
            self.learned = true;
        }
        Ok(true)
    }

    /// Puts `scene` (each eye's camera for stereo) into the sessions at `scale`: edited in place
    /// where they exist, prepared where they do not.
    fn prepare(&mut self, scene: &Scene, scale: f32) -> Result<(), nimbus_render::Error> {
        let scenes: Vec<Scene> = match &self.stereo {
            None => vec![scene.clone()],
            Some((rig, _)) => [Eye::Left, Eye::Right]
                .map(|eye| {
                    let mut s = scene.clone();
                    s.camera = scene.camera.eye(rig, eye);
                    s
                })
                .to_vec(),
        };
        if self.sessions.len() != scenes.len() {
            self.values_changed = false;
            let options = RenderOptions {
                fluid_scale: scale,
                ..self.options
            };
            self.sessions = scenes
                .into_iter()
                .map(|s| Session::new(self.engine, s, &options))
                .collect::<Result<_, _>>()?;
            self.notice = self.sessions[0].notice().map(str::to_owned);
            return Ok(());
        }
        let camera_only = !std::mem::take(&mut self.values_changed);
        for (session, s) in self.sessions.iter_mut().zip(scenes) {
            if camera_only && session.fluid_scale() == scale {
                session.set_camera(s.camera)?;
            } else {
                session.set_scene_at(s, scale)?;
            }
        }
        Ok(())
    }
}

/// An image as the window shows it: sRGB bytes (the image's colour is already over its
/// background), opaque.
pub fn display_bytes(image: &Image) -> Vec<u8> {
    // 4096 steps over [0, 1] is finer than 8 bits anywhere on the sRGB curve
    const STEPS: usize = 4096;
    static TABLE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    let table = TABLE.get_or_init(|| {
        (0..=STEPS)
            .map(|i| {
                let v = nimbus_io::image::srgb_encode(i as f32 / STEPS as f32);
                (v * 255.0 + 0.5) as u8
            })
            .collect()
    });
    let encode = |v: f32| table[(v.clamp(0.0, 1.0) * STEPS as f32 + 0.5) as usize];
    let mut bytes = Vec::with_capacity(image.pixels.len() * 4);
    for p in &image.pixels {
        bytes.extend_from_slice(&[encode(p[0]), encode(p[1]), encode(p[2]), 255]);
    }
    bytes
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_bytes_follow_the_srgb_curve() {
        let image = Image {
            width: 3,
            height: 1,
            pixels: vec![
                [0.0, 0.5, 1.0, 1.0],
                [0.2, 2.0, -1.0, 0.0],
                [0.01, 0.0031, 0.9, 1.0],
            ],
        };
        let bytes = display_bytes(&image);
        for (i, p) in image.pixels.iter().enumerate() {
            for c in 0..3 {
                let exact = nimbus_io::image::srgb_encode(p[c]) * 255.0;
                let got = f32::from(bytes[4 * i + c]);
                assert!(
                    (got - exact).abs() <= 0.6,
                    "{p:?} channel {c}: {got} vs {exact}"
                );
            }
            assert_eq!(bytes[4 * i + 3], 255);
        }
    }

    #[test]
    fn a_still_scene_converges_to_its_samples_and_then_idles() {
        let engine = Engine::Reference;
        let mut scene = nimbus_scene::scene::SceneFile::parse(
            "[render]\nresolution = [8, 6]\nspp = 3\n[[container]]\ngenerator = { kind = \"s1_smoke\", resolution = 8 }\n",
            std::path::Path::new("test.toml"),
        )
        .unwrap()
        .resolve(std::path::Path::new("test.toml"), &nimbus_io::scene::FileLoader::default())
        .unwrap();
        scene.render.jitter = true;
        let mut view = View::new(&engine, RenderOptions::default(), 15.0);
        assert!(view.busy(&scene));
        let mut drawn = 0;
        while view.tick(&scene).unwrap() {
            drawn += 1;
            assert!(drawn <= 3);
        }
        assert_eq!(drawn, 3);
        assert_eq!(view.samples(&scene), (3, 3));
        assert!(!view.busy(&scene));
        // an edit moves: one sample a tick, not accumulated, until it settles
        scene.containers[0].shading.density_scale = 2.0;
        view.touch();
        assert!(view.moving() && view.busy(&scene));
        assert!(view.tick(&scene).unwrap());
        assert_eq!(
            view.samples(&scene).0,
            1,
            "an edit starts the samples again"
        );
        std::thread::sleep(SETTLE);
        let expected = nimbus_render::render(&engine, &scene, &RenderOptions::default()).unwrap();
        while view.tick(&scene).unwrap() {}
        let image = view.image.as_ref().unwrap();
        // the same samples, summed one at a time instead of all at once
        let d = image.difference(&expected.image).unwrap();
        assert!(
            d.max_abs < 1e-5 && d.max_alpha < 1e-5,
            "the converged view is the batch render: {d:?}"
        );
    }
}
