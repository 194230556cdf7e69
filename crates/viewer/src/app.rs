//! The window: winit's event loop, the panel (egui) and the render loop's image drawn by
//! [`crate::gfx`]. Each redraw draws what the view needs next (one sample), then the panel,
//! whose edits reach the render in the next frame.

use crate::Args;
use crate::document::Document;
use crate::gfx::{Blit, Gfx};
use crate::panel::{Actions, Handles, Settings, panel};
use crate::view::{Mode, View, display_bytes};
use anyhow::{Context, Result, anyhow};
use egui::{Color32, Pos2, Rect, Sense, Vec2};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::WindowId;

/// The side panel's width, in points.
const PANEL_WIDTH: f32 = 380.0;

/// How often a still viewer looks at the scene file on disk.
const WATCH_EVERY: Duration = Duration::from_millis(300);

/// What the window starts from.
pub struct Launch<'e> {
    /// The command line.
    pub args: Args,
    /// The document.
    pub doc: Document,
    /// The render loop.
    pub view: View<'e>,
    /// Notices to show in the panel.
    pub notices: Vec<String>,
}

struct App<'e> {
    args: Args,
    doc: Document,
    view: View<'e>,
    settings: Settings,
    ctx: egui::Context,
    gfx: Option<Gfx>,
    /// The image as egui draws it, where the window cannot take copies.
    texture: Option<egui::TextureHandle>,
    /// The image's bytes as the window shows them.
    display: Option<(Vec<u8>, u32, u32)>,
    /// The stats line and when it was made (a new text draws the panel again).
    stats: (String, Instant),
    handles: Handles,
    image_rect: Rect,
    /// When the images of the last second were shown, for the fps figure.
    frames: Vec<Instant>,
    saved_scenes: u32,
    saved_images: u32,
    /// An error that ends the viewer.
    fatal: Option<anyhow::Error>,
    /// A render error since the last edit: nothing renders until the next one.
    stalled: bool,
    last_watch: Instant,
    /// `--bench-tumble`: where the measurement is.
    bench: Option<Bench>,
}

/// A `--bench-tumble` measurement.
#[derive(Clone, Copy, Debug)]
enum Bench {
    /// Waiting for the first converged image.
    Starting { opened: Instant },
    /// Tumbling until `until`: `frames` new images since `since`, and since halfway (the
    /// steady pace, once the scale has settled).
    Tumbling {
        since: Instant,
        until: Instant,
        frames: u32,
        late: u32,
        first: f64,
    },
    /// Stopped at `since`, `fps` while moving (all, and the second half); waiting for the
    /// image to converge.
    Converging {
        since: Instant,
        fps: (f64, f64),
        first: f64,
    },
}

/// Runs the window until it closes.
pub fn run(launch: Launch<'_>) -> Result<()> {
    let display = ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"];
    if cfg!(target_os = "linux") && display.iter().all(|v| std::env::var_os(v).is_none()) {
        anyhow::bail!(
            "no display to open a window on (DISPLAY is not set): `nimbus view` needs one; \
             `nimbus render` renders without"
        );
    }
    let event_loop = EventLoop::new().map_err(|e| {
        anyhow!(
            "cannot open a window ({e}): nimbus view needs a display (DISPLAY); \
             `nimbus render` renders without one"
        )
    })?;
    let Launch {
        args,
        doc,
        mut view,
        notices,
    } = launch;
    let rig = nimbus_scene::scene::default_stereo(&doc.render_scene(), Default::default());
    view.stereo = args.stereo.map(|s| (rig, s));
    let settings = Settings {
        mode: view.mode,
        stereo: args.stereo,
        rig,
        still_scale: view.still_scale,
        playing: false,
        status: notices.join("\n"),
    };
    let mut app = App {
        args,
        doc,
        view,
        settings,
        ctx: egui::Context::default(),
        gfx: None,
        texture: None,
        display: None,
        stats: (String::new(), Instant::now()),
        handles: Vec::new(),
        image_rect: Rect::NOTHING,
        frames: Vec::new(),
        saved_scenes: 0,
        saved_images: 0,
        fatal: None,
        stalled: false,
        last_watch: Instant::now(),
        bench: None,
    };
    if app.args.bench_tumble.is_some() {
        app.bench = Some(Bench::Starting {
            opened: Instant::now(),
        });
    }
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    match app.fatal {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl App<'_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.fatal = Some(e);
        event_loop.exit();
    }

    /// One frame: the render loop's next sample, then the panel.
    fn redraw(&mut self) -> Result<()> {
        if let Some(Bench::Tumbling { until, .. }) = self.bench
            && Instant::now() < until
        {
            // a steady drag: 4 pixels a frame
            self.doc.orbit.tumble(4.0, 0.0);
            self.view.touch_camera();
        }
        if !self.stalled && self.view.busy(&self.doc.scene) {
            let first = self.display.is_none();
            match self.view.tick(&self.doc.render_scene()) {
                Ok(true) => {
                    self.upload();
                    self.frames.push(Instant::now());
                    if let Some(Bench::Tumbling {
                        frames,
                        late,
                        since,
                        until,
                        ..
                    }) = &mut self.bench
                    {
                        *frames += 1;
                        if Instant::now() >= *since + (*until - *since) / 2 {
                            *late += 1;
                        }
                    }
                }
                Ok(false) => {}
                // the first image failing (no GPU memory for the scene, ...) ends the viewer
                Err(e) if first => {
                    return Err(anyhow!("{}: {e}", self.doc.path.display()));
                }
                Err(e) => {
                    self.settings.status = format!("render failed: {e}");
                    self.stalled = true;
                }
            }
        }
        // the view may have left the splat preview (no GPU): the panel shows what it draws
        self.settings.mode = self.view.mode;
        // playing: the next frame once this one has been shown
        if self.settings.playing
            && self.display.is_some()
            && let Some(range) = self.doc.frames
        {
            let next = if self.doc.frame + range.step > range.last {
                range.first
            } else {
                self.doc.frame + range.step
            };
            self.set_frame(next);
        }
        let gfx = self.gfx.as_mut().context("no window")?;
        let input = gfx.egui.take_egui_input(&gfx.window);
        let ctx = self.ctx.clone();
        let mut actions = Actions::default();
        let output = ctx.run_ui(input, |ui| actions = self.ui(ui));
        let painting = Instant::now();
        let ppp = f64::from(ctx.pixels_per_point());
        let area = self.image_rect;
        let blit = self.display.as_ref().map(|(rgba, width, height)| {
            let px = |v: f32| (f64::from(v) * ppp).round() as i64;
            let room = [
                px(area.left()),
                px(area.top()),
                px(area.right()),
                px(area.bottom()),
            ];
            // 1:1, centred in the room
            let at = [
                (room[0] + room[2] - i64::from(*width)) / 2,
                (room[1] + room[3] - i64::from(*height)) / 2,
            ];
            Blit {
                rgba,
                width: *width,
                height: *height,
                at,
                room,
            }
        });
        let gfx = self.gfx.as_mut().context("no window")?;
        gfx.paint(&ctx, output, blit)?;
        self.view.overhead = painting.elapsed().as_secs_f64();
        self.apply(actions);
        self.report();
        self.bench_step();
        Ok(())
    }

    /// Moves a `--bench-tumble` measurement on (None once it is done).
    fn bench_step(&mut self) {
        let Some(bench) = self.bench else {
            return;
        };
        let scene = &self.doc.scene;
        let converged = !self.view.busy(scene);
        let seconds = self.args.bench_tumble.unwrap_or(1.0);
        let now = Instant::now();
        self.bench = Some(match bench {
            Bench::Starting { opened } if converged => {
                let first = opened.elapsed().as_secs_f64();
                Bench::Tumbling {
                    since: now,
                    until: now + Duration::from_secs_f64(seconds),
                    frames: 0,
                    late: 0,
                    first,
                }
            }
            Bench::Tumbling {
                since,
                until,
                frames,
                late,
                first,
            } if now >= until => {
                let all = since.elapsed().as_secs_f64();
                Bench::Converging {
                    since: now,
                    fps: (f64::from(frames) / all, f64::from(late) / (0.5 * all)),
                    first,
                }
            }
            Bench::Converging { since, fps, first } if converged => {
                let (spp, _) = self.view.samples(scene);
                let r = &scene.render;
                println!(
                    "{}: {}x{} on {}: first converged image {first:.2} s after the window opened; \
                     tumbling {:.1} fps ({:.1} fps over its second half; fluid scale {:.2} at the \
                     end); converged ({spp} spp) {:.2} s after the camera stopped",
                    self.doc.path.display(),
                    r.width,
                    r.height,
                    self.view.adapter(),
                    fps.0,
                    fps.1,
                    self.view.moving_scale(),
                    since.elapsed().as_secs_f64()
                );
                self.bench = None;
                return;
            }
            other => other,
        });
    }

    fn upload(&mut self) {
        let Some(image) = &self.view.image else {
            return;
        };
        let bytes = display_bytes(image);
        let copies = self.gfx.as_ref().is_some_and(Gfx::copies_images);
        if !copies {
            let color = egui::ColorImage::from_rgba_unmultiplied(
                [image.width as usize, image.height as usize],
                &bytes,
            );
            match &mut self.texture {
                Some(t) => t.set(color, egui::TextureOptions::LINEAR),
                None => {
                    self.texture = Some(self.ctx.load_texture(
                        "render",
                        color,
                        egui::TextureOptions::LINEAR,
                    ));
                }
            }
        }
        self.display = Some((bytes, image.width, image.height));
    }

    fn set_frame(&mut self, frame: i32) {
        match self.doc.set_frame(frame) {
            Ok(()) => self.view.touch(),
            Err(e) => {
                self.settings.status = format!("{e:#}");
                self.settings.playing = false;
            }
        }
    }

    /// The panel and the image.
    fn ui(&mut self, ui: &mut egui::Ui) -> Actions {
        let mut actions = Actions::default();
        let stats = self.stats();
        let screen = ui.max_rect();
        egui::Panel::right("panel")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show_separator_line(false)
            .show(ui, |ui| {
                ui.monospace(&stats);
                actions = panel(ui, &mut self.doc, &mut self.settings, &mut self.handles);
            });
        // the image fills what the panel leaves
        let area = Rect::from_min_max(
            screen.min,
            Pos2::new(
                (screen.max.x - PANEL_WIDTH).max(screen.min.x + 1.0),
                screen.max.y,
            ),
        );
        self.image_area(ui, area, &mut actions);
        // keys, where no text field has the keyboard (each key with the modifiers it was
        // pressed with, not those held when the frame is drawn)
        if !ui.ctx().egui_wants_keyboard_input() {
            use egui::{Key, Modifiers};
            let ctx = ui.ctx().clone();
            let key = |mods: Modifiers, key: Key| ctx.input_mut(|i| i.consume_key(mods, key));
            actions.save_image |= key(Modifiers::COMMAND | Modifiers::SHIFT, Key::S);
            actions.save_scene |= key(Modifiers::COMMAND, Key::S);
            actions.frame_all |= key(Modifiers::NONE, Key::F);
            if key(Modifiers::NONE, Key::P) {
                self.settings.mode = match self.settings.mode {
                    Mode::March => Mode::Splat,
                    Mode::Splat => Mode::March,
                };
                actions.reset = true;
            }
            if key(Modifiers::NONE, Key::Space) && self.doc.frames.is_some() {
                self.settings.playing = !self.settings.playing;
            }
        }
        actions
    }

    /// The image, fitted to the central area, with navigation on it and the overlay.
    fn image_area(&mut self, ui: &mut egui::Ui, area: Rect, actions: &mut Actions) {
        let response = ui.interact(area, ui.scope_id().with("image"), Sense::click_and_drag());
        self.image_rect = area;
        let Some((_, width, height)) = &self.display else {
            ui.painter().text(
                area.center(),
                egui::Align2::CENTER_CENTER,
                "rendering…",
                egui::FontId::proportional(16.0),
                Color32::GRAY,
            );
            return;
        };
        // the image 1:1 (the window copies it in), or drawn by egui fitted to the area
        let mut shown = Vec2::new(*width as f32, *height as f32) / ui.ctx().pixels_per_point();
        if let Some(texture) = &self.texture {
            let fit = (area.width() / shown.x)
                .min(area.height() / shown.y)
                .max(1e-3);
            shown *= fit;
            ui.painter().image(
                texture.id(),
                Rect::from_center_size(area.center(), shown),
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        let (delta, alt, wheel) = ui.input(|i| {
            let wheel: f32 = i
                .events
                .iter()
                .filter_map(|e| match e {
                    egui::Event::MouseWheel { unit, delta, .. } => Some(match unit {
                        egui::MouseWheelUnit::Line | egui::MouseWheelUnit::Page => delta.y,
                        egui::MouseWheelUnit::Point => delta.y / 50.0,
                    }),
                    _ => None,
                })
                .sum();
            (i.pointer.delta(), i.modifiers.alt, wheel)
        });
        let orbit = &mut self.doc.orbit;
        let (dx, dy) = (f64::from(delta.x), f64::from(delta.y));
        let mut moved = false;
        if alt && delta != Vec2::ZERO {
            if response.dragged_by(egui::PointerButton::Primary) {
                orbit.tumble(dx, dy);
                moved = true;
            } else if response.dragged_by(egui::PointerButton::Middle) {
                let aspect = f64::from(shown.x / shown.y);
                orbit.track(dx, dy, aspect, shown.y.round() as u32);
                moved = true;
            } else if response.dragged_by(egui::PointerButton::Secondary) {
                orbit.dolly((dx + dy) / 40.0);
                moved = true;
            }
        }
        if response.hovered() && wheel != 0.0 {
            orbit.dolly(f64::from(wheel));
            moved = true;
        }
        actions.moved |= moved;
    }

    /// The stats line: fps, frame and GPU time, samples, scale; refreshed once a second
    /// (each new text redraws the panel).
    fn stats(&mut self) -> String {
        if self.stats.1.elapsed() < Duration::from_secs(1) && !self.stats.0.is_empty() {
            return self.stats.0.clone();
        }
        let (done, target) = self.view.samples(&self.doc.scene);
        // images shown in the last second
        let now = Instant::now();
        self.frames
            .retain(|t| now.duration_since(*t) < Duration::from_secs(1));
        let gpu = self
            .view
            .gpu_seconds
            .map_or_else(|| "—".to_owned(), |s| format!("{:.1} ms", 1e3 * s));
        let mut text = match self.view.mode {
            Mode::Splat => format!("splat preview · {:.1} ms", 1e3 * self.view.frame_seconds),
            Mode::March => format!(
                "{} fps · frame {:.1} ms · GPU {gpu}\n{done}/{target} spp · fluid scale {:.2}",
                self.frames.len(),
                1e3 * self.view.frame_seconds,
                self.view.scale()
            ),
        };
        if let Some(n) = &self.view.notice {
            text.push_str(&format!("\n{n}"));
        }
        self.stats = (text.clone(), Instant::now());
        text
    }

    /// What the panel and the keys asked for.
    fn apply(&mut self, actions: Actions) {
        if actions.frame_all {
            self.doc.frame_all();
        }
        if actions.edited {
            self.view.still_scale = self.settings.still_scale;
            self.stalled = false;
            self.view.touch();
        } else if actions.moved || actions.frame_all {
            self.stalled = false;
            self.view.touch_camera();
        }
        if actions.reset {
            self.view.mode = self.settings.mode;
            self.view.stereo = self.settings.stereo.map(|s| (self.settings.rig, s));
            self.stalled = false;
            self.view.reset();
        }
        if let Some(frame) = actions.frame {
            self.set_frame(frame);
        }
        if actions.save_scene {
            let to = self
                .args
                .save_scene
                .clone()
                .unwrap_or_else(|| self.doc.default_scene_path());
            self.settings.status = match self.doc.save_scene(&to) {
                Ok(()) => {
                    self.saved_scenes += 1;
                    format!("saved {}", to.display())
                }
                Err(e) => format!("{e:#}"),
            };
        }
        if actions.save_image {
            self.settings.status = match self.save_image() {
                Ok(to) => {
                    self.saved_images += 1;
                    format!("saved {}", to.display())
                }
                Err(e) => format!("{e:#}"),
            };
        }
    }

    fn save_image(&self) -> Result<std::path::PathBuf> {
        let image = self.view.image.as_ref().context("no image yet")?;
        let to = self.args.save_image.clone().unwrap_or_else(|| {
            let stem = self
                .doc
                .path
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy();
            self.doc.path.with_file_name(format!("{stem}.view.png"))
        });
        nimbus_io::image::write(&to, image, self.doc.scene.render.background, None)?;
        Ok(to)
    }

    /// The state for scripted input (`--report`): TOML, written whole through a rename.
    fn report(&self) {
        let Some(path) = &self.args.report else {
            return;
        };
        let ppp = self.ctx.pixels_per_point();
        let (done, target) = self.view.samples(&self.doc.scene);
        let compiles = self.view.compiles();
        let r = self.image_rect;
        let mut text = format!(
            "samples = {done}\ntarget = {target}\ncompiles = {compiles}\nmoving = {}\nbusy = {}\nframe = {}\nsaved_scenes = {}\nsaved_images = {}\nimage_rect = [{}, {}, {}, {}]\nstatus = {:?}\n[handles]\n",
            self.view.moving(),
            self.view.busy(&self.doc.scene),
            self.doc.frame,
            self.saved_scenes,
            self.saved_images,
            r.left() * ppp,
            r.top() * ppp,
            r.right() * ppp,
            r.bottom() * ppp,
            self.settings.status,
        );
        for (name, pos) in &self.handles {
            text.push_str(&format!(
                "\"{name}\" = [{}, {}]\n",
                pos.x * ppp,
                pos.y * ppp
            ));
        }
        let tmp = path.with_extension("tmp");
        if std::fs::write(&tmp, text).is_ok() {
            let _ = std::fs::rename(&tmp, path);
        }
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let r = &self.doc.scene.render;
        let size = winit::dpi::LogicalSize::new(
            (r.width as f32).clamp(320.0, 1600.0) + PANEL_WIDTH,
            (r.height as f32).clamp(720.0, 1000.0),
        );
        match Gfx::new(event_loop, &self.ctx, size) {
            Ok(gfx) => {
                gfx.window.request_redraw();
                self.gfx = Some(gfx);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else { return };
        let response = gfx.egui.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => gfx.resize(size.width, size.height),
            WindowEvent::RedrawRequested => {
                let benching = self.bench.is_some();
                if let Err(e) = self.redraw() {
                    self.fail(event_loop, e);
                } else if benching && self.bench.is_none() {
                    event_loop.exit();
                }
            }
            _ => {}
        }
        if response.repaint
            && let Some(gfx) = &self.gfx
        {
            gfx.window.request_redraw();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let Some(gfx) = &self.gfx else { return };
        if self.last_watch.elapsed() >= WATCH_EVERY {
            self.last_watch = Instant::now();
            match self.doc.reload_if_changed() {
                Ok(true) => {
                    self.settings.status = format!("reloaded {}", self.doc.path.display());
                    self.view.touch();
                }
                Ok(false) => {}
                Err(e) => self.settings.status = format!("not reloaded: {e:#}"),
            }
        }
        if (!self.stalled && self.view.busy(&self.doc.scene))
            || self.settings.playing
            || self.bench.is_some()
        {
            gfx.window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Poll);
        } else {
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + WATCH_EVERY));
        }
    }
}
