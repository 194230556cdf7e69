//! Headless device setup: any adapter wgpu finds (a discrete or integrated GPU first; a CPU
//! adapter such as Mesa's lavapipe is accepted), no window.

use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

/// Why no device could be made.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No adapter on any backend.
    #[error(
        "no GPU adapter found (Vulkan, Metal, DX12 or GL); install a driver, e.g. Mesa's lavapipe (`mesa-vulkan-drivers`)"
    )]
    NoAdapter,
    /// The adapter refused the device.
    #[error("the adapter `{adapter}` refused a device: {message}")]
    Device {
        /// The adapter's name.
        adapter: String,
        /// What wgpu said.
        message: String,
    },
}

/// A device and its queue, with what the adapter is.
#[derive(Debug)]
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend, type and driver.
    pub info: wgpu::AdapterInfo,
    /// The adapter's limits (what `nimbus info --gpu` prints).
    pub limits: wgpu::Limits,
    /// The features the device was created with (timestamp queries where the adapter has them).
    pub features: wgpu::Features,
    /// Why the device was lost, once it has been.
    lost: Arc<Mutex<Option<String>>>,
    /// The programs compiled so far ([`Gpu::program`]), each made once by whichever thread asks
    /// first while other threads make others.
    programs: Mutex<HashMap<ProgramKey, Made<Arc<Program>>>>,
    /// Shader modules and pipelines created so far ([`Gpu::compiles`]).
    compiles: Arc<AtomicUsize>,
    /// The depth-map pass (crate::depth_maps), made on first use.
    depth_pipeline: std::sync::OnceLock<(wgpu::BindGroupLayout, wgpu::RenderPipeline)>,
    /// The visibility pass (crate::visibility), made on first use.
    visibility_pipeline: std::sync::OnceLock<(wgpu::BindGroupLayout, wgpu::RenderPipeline)>,
}

/// Programs a [`Gpu`] keeps: a sequence's frames usually compose the same few shaders.
const KEPT_PROGRAMS: usize = 16;

type ProgramKey = (&'static str, String, Vec<wgpu::BindGroupLayoutEntry>);

/// A thing made once, outside the lock of the map that keeps it.
type Made<T> = Arc<OnceLock<T>>;

/// The cell of `key` in `map`, new where it has none (the map stays locked only for that).
fn cell<K: Eq + std::hash::Hash, T>(
    map: &Mutex<HashMap<K, Made<T>>>,
    key: K,
    keep: usize,
) -> Made<T> {
    let mut map = map.lock().unwrap_or_else(|e| e.into_inner());
    if !map.contains_key(&key) && map.len() >= keep {
        map.clear();
    }
    map.entry(key).or_default().clone()
}

/// A pipeline of a program: its entry point and override constants (as bits).
type PipelineKey = (&'static str, Vec<(&'static str, u64)>);

/// A compiled compute program: one WGSL module, the layout of its one bind group, and its
/// pipelines, one per entry point and override values. The [`Gpu`] keeps it, so the frames of a
/// sequence whose shaders come out the same (the grid changed, not the shading) compile nothing.
#[derive(Debug)]
pub struct Program {
    /// The layout of its bind group.
    pub layout: wgpu::BindGroupLayout,
    label: &'static str,
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: Mutex<HashMap<PipelineKey, Made<wgpu::ComputePipeline>>>,
    compiles: Arc<AtomicUsize>,
}

impl Program {
    /// The pipeline of `entry` with these override constants (compiled once).
    pub fn pipeline(
        &self,
        device: &wgpu::Device,
        entry: &'static str,
        constants: &[(&'static str, f64)],
    ) -> wgpu::ComputePipeline {
        let key = (
            entry,
            constants.iter().map(|&(n, v)| (n, v.to_bits())).collect(),
        );
        cell(&self.pipelines, key, usize::MAX)
            .get_or_init(|| {
                self.compiles.fetch_add(1, Ordering::Relaxed);
                device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(self.label),
                    layout: Some(&self.pipeline_layout),
                    module: &self.module,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants,
                        ..Default::default()
                    },
                    cache: None,
                })
            })
            .clone()
    }
}

/// The memory the machine has available now (Linux: `MemAvailable` of /proc/meminfo), in
/// bytes; `None` where it cannot tell.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

/// How long one submission may run before nimbus calls the device hung.
pub const SUBMISSION_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(600);

impl Gpu {
    /// The best adapter there is, with its own limits.
    pub fn new() -> Result<Self, Error> {
        pollster::block_on(Self::request())
    }

    async fn request() -> Result<Self, Error> {
        // Vulkan, Metal or DX12 first; GL only where none of those has an adapter (probing GL's
        // EGL platforms prints errors of its own on a headless machine)
        let mut adapter = None;
        for backends in [wgpu::Backends::PRIMARY, wgpu::Backends::SECONDARY] {
            let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
            descriptor.backends = backends;
            let instance = wgpu::Instance::new(descriptor);
            if let Ok(a) = instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    power_preference: wgpu::PowerPreference::HighPerformance,
                    force_fallback_adapter: false,
                    compatible_surface: None,
                    apply_limit_buckets: false,
                })
                .await
            {
                adapter = Some(a);
                break;
            }
        }
        let adapter = adapter.ok_or(Error::NoAdapter)?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let features = adapter.features() & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("nimbus"),
                required_limits: limits.clone(),
                required_features: features,
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .map_err(|e| Error::Device {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        let lost = Arc::new(Mutex::new(None));
        let record = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut slot) = record.lock() {
                *slot = Some(format!("{reason:?}: {message}"));
            }
        });
        Ok(Self {
            device,
            queue,
            info,
            limits,
            features,
            lost,
            programs: Mutex::default(),
            compiles: Arc::default(),
            depth_pipeline: std::sync::OnceLock::new(),
            visibility_pipeline: std::sync::OnceLock::new(),
        })
    }

    /// Waits for every submission, failing (not hanging) on a lost or hung device.
    pub fn wait(&self) -> Result<(), crate::error::Error> {
        let status = self.device.poll(wgpu::PollType::Wait {
            submission_index: None,
            timeout: Some(SUBMISSION_TIMEOUT),
        });
        if let Some(reason) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(crate::error::Error::Device(format!(
                "the device was lost ({reason})"
            )));
        }
        status
            .map(|_| ())
            .map_err(|e| crate::error::Error::Device(format!("waiting for the GPU: {e}")))
    }

    /// Copies a MAP_READ buffer's contents back.
    pub fn read(&self, buffer: &wgpu::Buffer) -> Result<Vec<u8>, crate::error::Error> {
        let slice = buffer.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        let fail = |e: String| crate::error::Error::Device(format!("reading back: {e}"));
        rx.recv()
            .map_err(|e| fail(e.to_string()))?
            .map_err(|e| fail(e.to_string()))?;
        let data = slice
            .get_mapped_range()
            .map_err(|e| fail(e.to_string()))?
            .to_vec();
        buffer.unmap();
        Ok(data)
    }

    /// The program of WGSL `source` whose bind group has `entries`: compiled on first use, then
    /// kept (up to [`KEPT_PROGRAMS`]; past that the store starts over).
    pub fn program(
        &self,
        label: &'static str,
        source: String,
        entries: &[wgpu::BindGroupLayoutEntry],
    ) -> Arc<Program> {
        let made = cell(
            &self.programs,
            (label, source.clone(), entries.to_vec()),
            KEPT_PROGRAMS,
        );
        made.get_or_init(|| self.compile(label, &source, entries))
            .clone()
    }

    fn compile(
        &self,
        label: &'static str,
        source: &str,
        entries: &[wgpu::BindGroupLayoutEntry],
    ) -> Arc<Program> {
        let device = &self.device;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries,
        });
        self.compiles.fetch_add(1, Ordering::Relaxed);
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(label),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        Arc::new(Program {
            layout,
            label,
            module,
            pipeline_layout,
            pipelines: Mutex::default(),
            compiles: self.compiles.clone(),
        })
    }

    /// The depth-map pass's bind group layout and pipeline (one for every scene).
    pub(crate) fn depth_pipeline(&self) -> &(wgpu::BindGroupLayout, wgpu::RenderPipeline) {
        self.depth_pipeline.get_or_init(|| {
            self.compiles.fetch_add(2, Ordering::Relaxed);
            crate::depth_maps::pipeline(&self.device)
        })
    }

    /// The visibility pass's bind group layout and pipeline (one for every scene).
    pub(crate) fn visibility_pipeline(&self) -> &(wgpu::BindGroupLayout, wgpu::RenderPipeline) {
        self.visibility_pipeline.get_or_init(|| {
            self.compiles.fetch_add(2, Ordering::Relaxed);
            crate::visibility::pipeline(&self.device)
        })
    }

    /// How many shader modules and pipelines this device has created: what an edit that changes
    /// only values must leave as it is.
    pub fn compiles(&self) -> usize {
        self.compiles.load(Ordering::Relaxed)
    }

    /// One line naming the adapter: name, backend, device type, driver.
    pub fn describe(&self) -> String {
        let i = &self.info;
        format!(
            "{} ({:?}, {:?}, driver {} {})",
            i.name, i.backend, i.device_type, i.driver, i.driver_info
        )
    }
}
