//! The wgpu context: instance, adapter selection (hardware first, then software),
//! device with the adapter's own limits, queue. Built once and passed in, so that
//! tests and tools share one adapter.
//!
//! Faults (failure detection): the device gets a device-lost callback and an
//! uncaptured-error handler that record what happened in [`GpuHealth`] instead
//! of wgpu's default (a panic); the stepper asks [`GpuContext::check`] after each
//! submission and read-back, so a lost device, a validation error or an
//! out-of-memory error becomes a [`SolverError`] from the stepper call.

use crate::state::{BackendInfo, SolverError};
use std::sync::{Arc, Mutex};

/// What the device's callbacks recorded: whether it was lost, and the first
/// error nobody captured (validation, out of memory) since the last check.
#[derive(Debug, Default)]
pub struct GpuHealth {
    lost: Mutex<Option<String>>,
    error: Mutex<Option<wgpu::Error>>,
}

/// One line of an error text (wgpu's are several, with a "Caused by" list).
fn one_line(s: &str) -> String {
    s.split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

impl GpuHealth {
    fn set_lost(&self, reason: wgpu::DeviceLostReason, message: &str) {
        let why = match reason {
            wgpu::DeviceLostReason::Destroyed => "destroyed",
            wgpu::DeviceLostReason::Unknown => "reason unknown",
        };
        let message = one_line(message);
        let text = if message.is_empty() {
            why.to_string()
        } else {
            format!("{why}: {message}")
        };
        if let Ok(mut l) = self.lost.lock() {
            l.get_or_insert(text);
        }
    }

    fn record(&self, e: wgpu::Error) {
        if let Ok(mut slot) = self.error.lock() {
            slot.get_or_insert(e);
        }
    }

    /// The device's state as an error: lost (sticky), else the first uncaptured
    /// error since the last check (taken).
    pub fn check(&self) -> Result<(), SolverError> {
        if let Some(l) = self.lost.lock().ok().and_then(|l| l.clone()) {
            return Err(SolverError::DeviceLost(l));
        }
        let taken = self.error.lock().ok().and_then(|mut e| e.take());
        match taken {
            None => Ok(()),
            Some(e @ wgpu::Error::OutOfMemory { .. }) => Err(SolverError::Gpu(format!(
                "the GPU ran out of memory ({}); use a larger particles.spacing or --backend cpu",
                one_line(&e.to_string())
            ))),
            // A submission to a device that is gone is reported as an error
            // before (or instead of) the lost callback.
            Some(e)
                if e.to_string().to_lowercase().contains("device is lost")
                    || e.to_string().to_lowercase().contains("device lost") =>
            {
                Err(SolverError::DeviceLost(one_line(&e.to_string())))
            }
            Some(e) => Err(SolverError::Gpu(format!(
                "the GPU reported an error: {}",
                one_line(&e.to_string())
            ))),
        }
    }
}

/// A device and queue on one adapter, with what the log reports about it.
#[derive(Debug, Clone)]
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    pub limits: wgpu::Limits,
    pub features: wgpu::Features,
    /// What the device-lost callback and the uncaptured-error handler recorded.
    pub health: Arc<GpuHealth>,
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
        let health = Arc::new(GpuHealth::default());
        let h = health.clone();
        device.set_device_lost_callback(move |reason, message| h.set_lost(reason, &message));
        let h = health.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| h.record(e)));
        Ok(Some(GpuContext {
            device,
            queue,
            adapter_info: adapter.get_info(),
            limits,
            features,
            health,
        }))
    }

    /// `Err` when the device was lost or reported an error since the last check
    /// (see [`GpuHealth::check`]).
    pub fn check(&self) -> Result<(), SolverError> {
        self.health.check()
    }

    /// [`check`](Self::check) after letting the device run its callbacks
    /// (a non-blocking poll), for calls that do not wait on the device.
    pub fn poll_check(&self) -> Result<(), SolverError> {
        let polled = self.device.poll(wgpu::PollType::Poll);
        self.check()?;
        polled
            .map(|_| ())
            .map_err(|e| SolverError::Gpu(format!("polling the device: {e}")))
    }

    /// Fault injection for tests: destroy the device, as a driver reset or a
    /// removed card would lose it. Every later use of this context (and of every
    /// stepper on it) fails with [`SolverError::DeviceLost`].
    #[cfg(any(test, feature = "testing"))]
    pub fn destroy_device_for_test(&self) {
        self.device.destroy();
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

fn err(what: &str, e: impl std::fmt::Display) -> SolverError {
    SolverError::Gpu(format!("{what}: {e}"))
}

/// Copy several buffers to the host in one submission.
pub fn read_buffers(
    ctx: &GpuContext,
    srcs: &[(&wgpu::Buffer, u64)],
) -> Result<Vec<Vec<u8>>, SolverError> {
    let device = &ctx.device;
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("read back"),
    });
    let mut stages = Vec::new();
    for (src, size) in srcs {
        let size = size.next_multiple_of(4);
        let st = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        enc.copy_buffer_to_buffer(src, 0, &st, 0, size);
        stages.push(st);
    }
    ctx.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    for (k, st) in stages.iter().enumerate() {
        let tx = tx.clone();
        st.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send((k, r));
        });
    }
    drop(tx);
    let polled = device.poll(wgpu::PollType::wait_indefinitely());
    // A lost device or an error in the work just waited for: say so, rather
    // than what it did to the mapping.
    ctx.check()?;
    polled.map_err(|e| err("waiting for the device", e))?;
    for _ in 0..stages.len() {
        let (_, r) = rx
            .recv()
            .map_err(|e| err("mapping a read-back buffer", e))?;
        r.map_err(|e| err("mapping a read-back buffer", e))?;
    }
    ctx.check()?;
    let mut out = Vec::new();
    for st in &stages {
        let view = st
            .slice(..)
            .get_mapped_range()
            .map_err(|e| err("reading a mapped buffer", e))?;
        out.push(view.to_vec());
        drop(view);
        st.unmap();
    }
    Ok(out)
}
