//! The window: winit's event loop, egui drawn on the window's own wgpu surface, the render
//! loop's image shown as an egui texture. Each redraw draws what the view needs next (one
//! sample), then the panel, whose edits reach the render in the next frame.

use crate::document::Document;
use crate::panel::{Actions, Handles, Settings, panel};
use crate::view::{Mode, StereoView, View, display_bytes};
use crate::{Args, StereoArg};
use anyhow::{Context, Result, anyhow};
use egui::{Color32, Pos2, Rect, Sense, Vec2};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::window::{Window, WindowId};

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

/// The window's drawing state.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    egui: egui_winit::State,
    renderer: egui_wgpu::Renderer,
}

struct App<'e> {
    args: Args,
    doc: Document,
    view: View<'e>,
    settings: Settings,
    ctx: egui::Context,
    gfx: Option<Gfx>,
    texture: Option<egui::TextureHandle>,
    handles: Handles,
    image_rect: Rect,
    /// Frame times of the last second, for the fps figure.
    frames: Vec<Instant>,
    saved_scenes: u32,
    saved_images: u32,
    /// An error that ends the viewer.
    fatal: Option<anyhow::Error>,
    /// A render error since the last edit: nothing renders until the next one.
    stalled: bool,
    last_watch: Instant,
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
    view.stereo = args.stereo.map(|s| (rig, stereo_view(s)));
    let settings = Settings {
        mode: view.mode,
        stereo: args.stereo.map(stereo_view),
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
        handles: Vec::new(),
        image_rect: Rect::NOTHING,
        frames: Vec::new(),
        saved_scenes: 0,
        saved_images: 0,
        fatal: None,
        stalled: false,
        last_watch: Instant::now(),
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| anyhow!("the window's event loop failed: {e}"))?;
    match app.fatal {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

fn stereo_view(s: StereoArg) -> StereoView {
    match s {
        StereoArg::Anaglyph => StereoView::Anaglyph,
        StereoArg::SideBySide => StereoView::SideBySide,
    }
}

impl Gfx {
    fn new(event_loop: &ActiveEventLoop, ctx: &egui::Context, image: [u32; 2]) -> Result<Self> {
        let size = winit::dpi::LogicalSize::new(
            (image[0] as f32).clamp(320.0, 1600.0) + PANEL_WIDTH,
            (image[1] as f32).clamp(720.0, 1000.0),
        );
        let attributes = Window::default_attributes()
            .with_title("nimbus view")
            .with_inner_size(size);
        let window = Arc::new(
            event_loop
                .create_window(attributes)
                .map_err(|e| anyhow!("cannot create the window: {e}"))?,
        );
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let surface = instance
            .create_surface(window.clone())
            .map_err(|e| anyhow!("cannot draw into the window: {e}"))?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            compatible_surface: Some(&surface),
            ..Default::default()
        }))
        .map_err(|e| anyhow!("no GPU adapter can draw into the window ({e})"))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&Default::default()))
            .context("the window's GPU device")?;
        let inner = window.inner_size();
        let config = surface
            .get_default_config(&adapter, inner.width.max(1), inner.height.max(1))
            .context("the window's surface has no format this adapter draws")?;
        surface.configure(&device, &config);
        let egui = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let renderer = egui_wgpu::Renderer::new(&device, config.format, Default::default());
        Ok(Self {
            window,
            surface,
            device,
            queue,
            config,
            egui,
            renderer,
        })
    }

    fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
        }
    }

    /// Paints egui's output into the window.
    fn paint(&mut self, ctx: &egui::Context, output: egui::FullOutput) -> Result<()> {
        self.egui
            .handle_platform_output(&self.window, output.platform_output);
        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        for (id, deltas) in &output.textures_delta.set {
            for delta in deltas {
                self.renderer
                    .update_texture(&self.device, &self.queue, *id, delta);
            }
        }
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(f)
            | wgpu::CurrentSurfaceTexture::Suboptimal(f) => f,
            other => {
                // lost or outdated: configure again and draw next time
                self.surface.configure(&self.device, &self.config);
                log_once(&format!("the window's surface: {other:?}"));
                return Ok(());
            }
        };
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let view = frame.texture.create_view(&Default::default());
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let mut buffers = self.renderer.update_buffers(
            &self.device,
            &self.queue,
            &mut encoder,
            &primitives,
            &screen,
        );
        {
            let mut pass = encoder
                .begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("egui"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view: &view,
                        resolve_target: None,
                        depth_slice: None,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                            store: wgpu::StoreOp::Store,
                        },
                    })],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                })
                .forget_lifetime();
            self.renderer.render(&mut pass, &primitives, &screen);
        }
        buffers.push(encoder.finish());
        self.queue.submit(buffers);
        self.queue.present(frame);
        for id in &output.textures_delta.free {
            self.renderer.free_texture(id);
        }
        Ok(())
    }
}

fn log_once(message: &str) {
    static SEEN: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    if !seen.iter().any(|m| m == message) {
        eprintln!("notice: {message}");
        seen.push(message.to_owned());
    }
}

impl App<'_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        self.fatal = Some(e);
        event_loop.exit();
    }

    /// One frame: the render loop's next sample, then the panel.
    fn redraw(&mut self) -> Result<()> {
        let scene = self.doc.render_scene();
        if !self.stalled && self.view.busy(&scene) {
            let first = self.texture.is_none();
            match self.view.tick(&scene) {
                Ok(true) => self.upload(),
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
            if self.settings.playing
                && let Some(range) = self.doc.frames
            {
                let next = if self.doc.frame + range.step > range.last {
                    range.first
                } else {
                    self.doc.frame + range.step
                };
                self.set_frame(next);
            }
        }
        let now = Instant::now();
        self.frames
            .retain(|t| now.duration_since(*t) < Duration::from_secs(1));
        self.frames.push(now);
        let gfx = self.gfx.as_mut().context("no window")?;
        let input = gfx.egui.take_egui_input(&gfx.window);
        let ctx = self.ctx.clone();
        let mut actions = Actions::default();
        let output = ctx.run_ui(input, |ui| actions = self.ui(ui));
        let gfx = self.gfx.as_mut().context("no window")?;
        gfx.paint(&ctx, output)?;
        self.apply(actions);
        self.report();
        Ok(())
    }

    fn upload(&mut self) {
        let Some(image) = &self.view.image else {
            return;
        };
        let bytes = display_bytes(image);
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
        let screen = ui.max_rect();
        egui::Panel::right("panel")
            .exact_size(PANEL_WIDTH)
            .resizable(false)
            .show_separator_line(false)
            .show(ui, |ui| {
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
        ui.painter().rect_filled(area, 0.0, Color32::from_gray(30));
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
        let Some(texture) = &self.texture else {
            ui.painter().text(
                area.center(),
                egui::Align2::CENTER_CENTER,
                "rendering…",
                egui::FontId::proportional(16.0),
                Color32::GRAY,
            );
            return;
        };
        let size = texture.resolution_vec2();
        let fit = (area.width() / size.x)
            .min(area.height() / size.y)
            .max(1e-3);
        let rect = Rect::from_center_size(area.center(), size * fit);
        self.image_rect = rect;
        ui.painter().image(
            texture.id(),
            rect,
            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
            Color32::WHITE,
        );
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
                let aspect = f64::from(rect.width() / rect.height());
                orbit.track(dx, dy, aspect, rect.height().round() as u32);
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
        actions.edited |= moved;
        self.overlay(ui, area);
    }

    fn overlay(&self, ui: &egui::Ui, area: Rect) {
        let scene = &self.doc.scene;
        let (done, target) = self.view.samples(scene);
        let fps = self.frames.len();
        let gpu = self
            .view
            .gpu_seconds
            .map_or_else(|| "—".to_owned(), |s| format!("{:.1} ms", 1e3 * s));
        let mut text = format!(
            "{fps} fps · frame {:.1} ms · GPU {gpu} · {done}/{target} spp · scale {:.2}",
            1e3 * self.view.frame_seconds,
            self.view.scale()
        );
        if self.view.mode == Mode::Splat {
            text = format!("splat preview · {:.1} ms", 1e3 * self.view.frame_seconds);
        }
        if let Some(n) = &self.view.notice {
            text.push_str(&format!("\n{n}"));
        }
        let pos = area.left_top() + Vec2::new(6.0, 4.0);
        let galley = ui.painter().layout(
            text,
            egui::FontId::monospace(12.0),
            Color32::WHITE,
            area.width() - 12.0,
        );
        let back = Rect::from_min_size(pos, galley.size()).expand(3.0);
        ui.painter()
            .rect_filled(back, 3.0, Color32::from_black_alpha(150));
        ui.painter().galley(pos, galley, Color32::WHITE);
    }

    /// What the panel and the keys asked for.
    fn apply(&mut self, actions: Actions) {
        if actions.frame_all {
            self.doc.frame_all();
        }
        if actions.edited || actions.frame_all {
            self.view.still_scale = self.settings.still_scale;
            self.stalled = false;
            self.view.touch();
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
        let compiles = self.view_compiles();
        let r = self.image_rect;
        let mut text = format!(
            "samples = {done}\ntarget = {target}\ncompiles = {compiles}\nmoving = {}\nbusy = {}\nframe = {}\nsaved_scenes = {}\nsaved_images = {}\nimage_rect = [{}, {}, {}, {}]\nstatus = {:?}\n[handles]\n",
            self.view.moving(),
            self.view.busy(&self.doc.render_scene()),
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

    fn view_compiles(&self) -> usize {
        self.view.compiles()
    }
}

impl ApplicationHandler for App<'_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        let r = &self.doc.scene.render;
        match Gfx::new(event_loop, &self.ctx, [r.width, r.height]) {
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
                if let Err(e) = self.redraw() {
                    self.fail(event_loop, e);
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
        let scene = self.doc.render_scene();
        if (!self.stalled && self.view.busy(&scene)) || self.settings.playing {
            gfx.window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Poll);
        } else {
            event_loop.set_control_flow(ControlFlow::WaitUntil(Instant::now() + WATCH_EVERY));
        }
    }
}
