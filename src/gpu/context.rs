//! The wgpu context: instance, adapter selection (hardware first, then software),
//! device with the adapter's own limits, queue. Built once and passed in, so that
//! tests and tools share one adapter.

use crate::state::{BackendInfo, SolverError};

/// A device and queue on one adapter, with what the log reports about it.
#[derive(Debug, Clone)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub features: wgpu::Features,
}

/// Preference order of adapter types: discrete, integrated, virtual, other, then
/// software (CPU) adapters such as lavapipe.
fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

impl GpuContext {
    /// Open the best adapter (`WGPU_BACKEND` is honoured through
    /// `Backends::with_env()`). `Ok(None)` when there is no adapter at all.
    pub fn new() -> Result<Option<GpuContext>, SolverError> {
        pollster::block_on(Self::new_async())
    }

    async fn new_async() -> Result<Option<GpuContext>, SolverError> {
        let backends = wgpu::Backends::all().with_env();
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let mut adapters = instance.enumerate_adapters(backends).await;
        // Hardware before software; among equals, the native APIs before GL.
        adapters.sort_by_key(|a| {
            let i = a.get_info();
            (rank(i.device_type), i.backend == wgpu::Backend::Gl)
        });
        let Some(adapter) = adapters.into_iter().next() else {
            return Ok(None);
        };
        let limits = adapter.limits();
        let adapter_features = adapter.features();
        let features = adapter_features & wgpu::Features::TIMESTAMP_QUERY;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("rocksph"),
                required_features: features,
                required_limits: limits.clone(),
                experimental_features: wgpu::ExperimentalFeatures::disabled(),
                memory_hints: wgpu::MemoryHints::Performance,
                trace: wgpu::Trace::Off,
            })
            .await
            .map_err(|e| SolverError::Gpu(format!("requesting a device: {e}")))?;
        Ok(Some(GpuContext {
            device,
            queue,
            adapter_info: adapter.get_info(),
            limits,
            features,
        }))
    }

    /// Adapter name, driver and API for the log and `summary.json`.
    pub fn backend_info(&self) -> BackendInfo {
        let i = &self.adapter_info;
        let driver = [i.driver.as_str(), i.driver_info.as_str()]
            .iter()
            .filter(|s| !s.is_empty())
            .cloned()
            .collect::<Vec<_>>()
            .join(" ");
        BackendInfo {
            backend: "gpu".into(),
            adapter: format!("{} ({:?})", i.name, i.device_type),
            driver,
            api: format!("{:?}", i.backend),
        }
    }

    /// Whether the adapter is a software rasteriser (lavapipe, WARP, ...).
    pub fn is_software(&self) -> bool {
        self.adapter_info.device_type == wgpu::DeviceType::Cpu
    }
}
