//! `--backend`: which path runs a scene (the CPU reference, the GPU, or the GPU
//! when there is an adapter), which adapter, and the memory check that comes
//! before anything scene-sized is allocated.

use super::memory::{self, MemoryEstimate};
use crate::cpu::CpuStepper;
use crate::gpu::{GpuContext, GpuStepper};
use crate::state::{Scene, SolverError, Stepper};
use anyhow::Result;

/// The path a command runs its scenes on.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum Backend {
    /// A GPU adapter if there is one, else the CPU path (with a warning).
    Auto,
    /// The GPU path; an error when no adapter exists.
    Gpu,
    /// The CPU reference path (f64).
    Cpu,
}

/// The stepper for `backend` on a scene of `particles` particles, after the
/// memory estimate has been checked against the host (and, in [`make_stepper`],
/// the adapter), before anything scene-sized is allocated.
pub fn sized_stepper(backend: Backend, scene: &Scene, particles: u64) -> Result<Box<dyn Stepper>> {
    let estimate = MemoryEstimate::of(scene, particles);
    let host = memory::host_available()?;
    // Whichever path runs needs at least the smaller host estimate.
    let first = match backend {
        Backend::Cpu => memory::Path::Cpu,
        _ => memory::Path::Gpu,
    };
    estimate.check_host(first, host.as_ref())?;
    // A malformed ROCKSPH_GPU_MEMORY_GIB is an error, not a reason to fall back.
    memory::gpu_memory(false)?;
    let stepper = make_stepper(backend, scene, &estimate)?;
    if stepper.info().backend == "cpu" {
        estimate.check_host(memory::Path::Cpu, host.as_ref())?;
    }
    Ok(stepper)
}

/// The stepper for `backend`: `cpu` the reference; `gpu` the best adapter
/// (hardware first, then software) or an error; `auto` the GPU when there is an
/// adapter, else the CPU with a warning. Scenes over the adapter's limits are
/// refused up front, from the memory estimate and before any buffer exists (for
/// `auto`: with a warning, on the CPU).
pub fn make_stepper(
    backend: Backend,
    scene: &Scene,
    estimate: &MemoryEstimate,
) -> Result<Box<dyn Stepper>> {
    if backend == Backend::Cpu {
        return Ok(Box::new(CpuStepper::new(scene)));
    }
    let gpu = GpuContext::new().and_then(|ctx| match ctx {
        None => Ok(None),
        Some(ctx) => {
            let memory = memory::gpu_memory(ctx.is_software())
                .map_err(|e| SolverError::Limits(e.to_string()))?;
            estimate.check_gpu(&ctx.limits, &memory)?;
            let s = GpuStepper::new(&ctx, scene)?;
            s.check_limits(estimate.particles as usize)?;
            Ok(Some(s))
        }
    });
    match (backend, gpu) {
        (_, Ok(Some(s))) => Ok(Box::new(s)),
        (Backend::Gpu, Ok(None)) => anyhow::bail!(
            "--backend gpu: no GPU adapter found (neither hardware nor software such as lavapipe); install a Vulkan driver or use --backend cpu"
        ),
        (Backend::Gpu, Err(e)) => Err(anyhow::Error::new(e).context("--backend gpu")),
        (_, Ok(None)) => {
            eprintln!("warning: no GPU adapter found; running the CPU reference path");
            Ok(Box::new(CpuStepper::new(scene)))
        }
        (_, Err(e)) => {
            eprintln!("warning: GPU path unavailable ({e}); running the CPU reference path");
            Ok(Box::new(CpuStepper::new(scene)))
        }
    }
}
