//! Headless device setup: any adapter wgpu finds (a discrete or integrated GPU first; a CPU
//! adapter such as Mesa's lavapipe is accepted), no window.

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
}

impl Gpu {
    /// The best adapter there is, with its own limits.
    pub fn new() -> Result<Self, Error> {
        pollster::block_on(Self::request())
    }

    async fn request() -> Result<Self, Error> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle());
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|_| Error::NoAdapter)?;
        let info = adapter.get_info();
        let limits = adapter.limits();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("nimbus"),
                required_limits: limits.clone(),
                ..wgpu::DeviceDescriptor::default()
            })
            .await
            .map_err(|e| Error::Device {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        Ok(Self {
            device,
            queue,
            info,
            limits,
        })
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
