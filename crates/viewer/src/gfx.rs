//! The window's drawing: egui's panel rendered into a texture only when it changes, copied into
//! the window each frame, and the render's image copied in beside it byte for byte. A frame that
//! only brings a new image (a tumble) costs two copies instead of an egui pass over the window
//! (on lavapipe: ~3 ms against ~60 ms at 1180×720).

use anyhow::{Context, Result, anyhow};
use std::hash::{Hash, Hasher};
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// The render's image as the window shows it: sRGB bytes, `width`×`height`, placed with its
/// top-left at `at` (physical pixels; it may reach past the window, which crops it) within
/// `room` (the pixels it may cover, from `at`).
pub struct Blit<'a> {
    /// RGBA bytes, row after row.
    pub rgba: &'a [u8],
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Where its top-left goes.
    pub at: [i64; 2],
    /// The area it may cover: x0, y0, x1, y1 in physical pixels.
    pub room: [i64; 4],
}

/// The window, its surface and egui's renderer.
pub struct Gfx {
    /// The window.
    pub window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    /// egui's input from the window.
    pub egui: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    /// The panel as last drawn, and a hash of what it was drawn from.
    ui_cache: Option<(wgpu::Texture, u64)>,
    /// Whether images are copied in (the surface takes copies and is 8-bit RGBA or BGRA).
    copies: bool,
}

impl Gfx {
    /// Opens a window of `size` (logical pixels) on `event_loop`.
    pub fn new(
        event_loop: &ActiveEventLoop,
        ctx: &egui::Context,
        size: winit::dpi::LogicalSize<f32>,
    ) -> Result<Self> {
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
        let mut config = surface
            .get_default_config(&adapter, inner.width.max(1), inner.height.max(1))
            .context("the window's surface has no format this adapter draws")?;
        let caps = surface.get_capabilities(&adapter);
        // egui writes gamma-encoded colour, and so do the image's bytes: a plain 8-bit surface
        // takes both as they are
        let plain = config.format.remove_srgb_suffix();
        if caps.formats.contains(&plain) {
            config.format = plain;
        }
        let copies = caps.usages.contains(wgpu::TextureUsages::COPY_DST)
            && matches!(
                config.format,
                wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Bgra8Unorm
            );
        if copies {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        // one frame in flight: the next frame is drawn from the newest input, and presenting
        // does not wait on a queued frame (on lavapipe under Xvfb: 16 fps against 11 while
        // tumbling S1b)
        config.desired_maximum_frame_latency = 1;
        surface.configure(&device, &config);
        let egui = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        let options = egui_wgpu::RendererOptions {
            dithering: false,
            ..Default::default()
        };
        let renderer = egui_wgpu::Renderer::new(&device, config.format, options);
        Ok(Self {
            window,
            surface,
            device,
            queue,
            config,
            egui,
            renderer,
            ui_cache: None,
            copies,
        })
    }

    /// Whether the image is copied in (else egui draws it as a texture).
    pub fn copies_images(&self) -> bool {
        self.copies
    }

    /// Follows a resized window.
    pub fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
            self.ui_cache = None;
        }
    }

    /// Paints egui's output and the image into the window.
    pub fn paint(
        &mut self,
        ctx: &egui::Context,
        output: egui::FullOutput,
        image: Option<Blit<'_>>,
    ) -> Result<()> {
        self.egui
            .handle_platform_output(&self.window, output.platform_output);
        let primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut textures = output.textures_delta;
        let textures_changed = !textures.set.is_empty();
        for (id, deltas) in &textures.set {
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
                self.ui_cache = None;
                log_once(&format!("the window's surface: {other:?}"));
                self.free(&mut textures);
                return Ok(());
            }
        };
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: [self.config.width, self.config.height],
            pixels_per_point: output.pixels_per_point,
        };
        let mut encoder = self.device.create_command_encoder(&Default::default());
        let mut buffers = Vec::new();
        if self.copies {
            let hash = ui_hash(&primitives, &screen);
            let stale = textures_changed || self.ui_cache.as_ref().is_none_or(|(_, h)| *h != hash);
            if stale {
                let texture = match self.ui_cache.take() {
                    Some((t, _)) => t,
                    None => self.device.create_texture(&wgpu::TextureDescriptor {
                        label: Some("egui panel"),
                        size: wgpu::Extent3d {
                            width: self.config.width,
                            height: self.config.height,
                            depth_or_array_layers: 1,
                        },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format: self.config.format,
                        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                            | wgpu::TextureUsages::COPY_SRC,
                        view_formats: &[],
                    }),
                };
                let view = texture.create_view(&Default::default());
                buffers = self.draw_ui(&mut encoder, &view, &primitives, &screen);
                self.ui_cache = Some((texture, hash));
            }
            if let Some((texture, _)) = &self.ui_cache {
                encoder.copy_texture_to_texture(
                    texture.as_image_copy(),
                    frame.texture.as_image_copy(),
                    frame.texture.size(),
                );
            }
            if let Some(image) = image {
                self.copy_image(&mut encoder, &frame.texture, &image);
            }
        } else {
            let view = frame.texture.create_view(&Default::default());
            buffers = self.draw_ui(&mut encoder, &view, &primitives, &screen);
        }
        buffers.push(encoder.finish());
        self.queue.submit(buffers);
        self.queue.present(frame);
        self.free(&mut textures);
        Ok(())
    }

    /// Frees the textures egui let go of; the deltas are then all applied (egui checks).
    fn free(&mut self, textures: &mut egui::TexturesDelta) {
        for id in &textures.free {
            self.renderer.free_texture(id);
        }
        textures.clear();
    }

    fn draw_ui(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        primitives: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
    ) -> Vec<wgpu::CommandBuffer> {
        let buffers =
            self.renderer
                .update_buffers(&self.device, &self.queue, encoder, primitives, screen);
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: 30.0 / 255.0,
                            g: 30.0 / 255.0,
                            b: 30.0 / 255.0,
                            a: 1.0,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        self.renderer.render(&mut pass, primitives, screen);
        buffers
    }

    /// Records the copy of the part of `image` that lies inside its room and the window.
    fn copy_image(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::Texture,
        image: &Blit<'_>,
    ) {
        let (w, h) = (i64::from(self.config.width), i64::from(self.config.height));
        let x0 = image.at[0].max(image.room[0]).max(0);
        let y0 = image.at[1].max(image.room[1]).max(0);
        let x1 = (image.at[0] + i64::from(image.width))
            .min(image.room[2])
            .min(w);
        let y1 = (image.at[1] + i64::from(image.height))
            .min(image.room[3])
            .min(h);
        if x1 <= x0 || y1 <= y0 {
            return;
        }
        let (cols, rows) = ((x1 - x0) as usize, (y1 - y0) as usize);
        let (sx, sy) = ((x0 - image.at[0]) as usize, (y0 - image.at[1]) as usize);
        let row_bytes = (4 * cols).next_multiple_of(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT as usize);
        let bgra = self.config.format == wgpu::TextureFormat::Bgra8Unorm;
        let mut bytes = vec![0u8; row_bytes * rows];
        let stride = 4 * image.width as usize;
        for r in 0..rows {
            let src = &image.rgba[(sy + r) * stride + 4 * sx..][..4 * cols];
            let dst = &mut bytes[r * row_bytes..][..4 * cols];
            if bgra {
                for (d, s) in dst.chunks_exact_mut(4).zip(src.chunks_exact(4)) {
                    d.copy_from_slice(&[s[2], s[1], s[0], s[3]]);
                }
            } else {
                dst.copy_from_slice(src);
            }
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("image"),
            size: bytes.len() as u64,
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&staging, 0, &bytes);
        encoder.copy_buffer_to_texture(
            wgpu::TexelCopyBufferInfo {
                buffer: &staging,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(row_bytes as u32),
                    rows_per_image: None,
                },
            },
            wgpu::TexelCopyTextureInfo {
                texture: target,
                mip_level: 0,
                origin: wgpu::Origin3d {
                    x: x0 as u32,
                    y: y0 as u32,
                    z: 0,
                },
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::Extent3d {
                width: cols as u32,
                height: rows as u32,
                depth_or_array_layers: 1,
            },
        );
    }
}

/// What egui's frame was drawn from: the screen, each primitive's clip, texture and geometry.
fn ui_hash(primitives: &[egui::ClippedPrimitive], screen: &egui_wgpu::ScreenDescriptor) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    screen.size_in_pixels.hash(&mut h);
    screen.pixels_per_point.to_bits().hash(&mut h);
    for p in primitives {
        let r = p.clip_rect;
        [r.min.x, r.min.y, r.max.x, r.max.y]
            .map(f32::to_bits)
            .hash(&mut h);
        match &p.primitive {
            egui::epaint::Primitive::Mesh(m) => {
                m.texture_id.hash(&mut h);
                m.indices.hash(&mut h);
                for v in &m.vertices {
                    [v.pos.x, v.pos.y, v.uv.x, v.uv.y]
                        .map(f32::to_bits)
                        .hash(&mut h);
                    v.color.to_array().hash(&mut h);
                }
            }
            egui::epaint::Primitive::Clear(r) => {
                [r.min.x, r.min.y, r.max.x, r.max.y]
                    .map(f32::to_bits)
                    .hash(&mut h);
            }
            // a paint callback draws what it likes: never cached as the same
            egui::epaint::Primitive::Callback(_) => std::ptr::from_ref(p).hash(&mut h),
        }
    }
    h.finish()
}

pub(crate) fn log_once(message: &str) {
    static SEEN: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    if !seen.iter().any(|m| m == message) {
        eprintln!("notice: {message}");
        seen.push(message.to_owned());
    }
}
