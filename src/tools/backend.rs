//! `--backend`: which path runs a scene (the CPU reference, the GPU, or the GPU
//! when there is a hardware adapter), which adapter, and the memory check that comes
//! before anything scene-sized is allocated.

use super::memory::{self, MemoryEstimate};
use crate::case::{Case, VtkPrecision};
use crate::cpu::CpuStepper;
use crate::gpu::{GpuContext, GpuStepper};
use crate::state::{BackendInfo, Scene, SolverError, Stepper};
use anyhow::Result;

/// The path a command runs its scenes on.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum Backend {
    /// A hardware GPU adapter if there is one, else the CPU reference path
    /// (a software adapter such as llvmpipe is not taken; the reason is printed).
    Auto,
    /// The GPU path on the best adapter, software ones (llvmpipe) included; an
    /// error when no adapter exists.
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

/// What `--backend auto` runs on: a hardware adapter (discrete, integrated,
/// virtual or other) when there is one; otherwise the CPU reference, with the
/// reason in one line. A CPU-type adapter (llvmpipe/lavapipe, WARP,
/// SwiftShader) is not taken: it runs the f32 GPU path on the same cores that
/// the CPU reference uses, several times slower (`--backend gpu` still takes it).
pub enum AutoChoice {
    /// The hardware adapter, opened.
    Gpu(Box<GpuContext>),
    /// The CPU reference path, and why (one line).
    Cpu(String),
}

impl AutoChoice {
    /// Probe the adapters (the best is opened: `GpuContext::new` ranks hardware
    /// before software, so a software best means there is no hardware one).
    pub fn probe() -> AutoChoice {
        match GpuContext::new() {
            Ok(Some(ctx)) if !ctx.is_software() => AutoChoice::Gpu(Box::new(ctx)),
            Ok(Some(ctx)) => AutoChoice::Cpu(format!(
                "the only GPU adapter, {} ({:?}), is a software (CPU-type) one, slower than the CPU reference (--backend gpu runs on it)",
                ctx.adapter_info.name, ctx.adapter_info.device_type
            )),
            Ok(None) => AutoChoice::Cpu("no GPU adapter found".into()),
            Err(e) => AutoChoice::Cpu(format!("the GPU is unavailable ({e})")),
        }
    }

    /// The one line `run` prints and `check` shows: the choice and why.
    pub fn describe(&self) -> String {
        match self {
            AutoChoice::Gpu(ctx) => {
                let i = &ctx.adapter_info;
                format!(
                    "gpu, on {} ({:?}, {:?}): a hardware adapter",
                    i.name, i.device_type, i.backend
                )
            }
            AutoChoice::Cpu(reason) => format!("cpu (the f64 reference path): {reason}"),
        }
    }
}

/// The stepper for `backend`: `cpu` the reference; `gpu` the best adapter
/// (hardware first, then software) or an error; `auto` as [`AutoChoice`] says.
/// Scenes over the adapter's limits are refused up front, from the memory
/// estimate and before any buffer exists (for `auto`: with a warning, on the
/// CPU).
pub fn make_stepper(
    backend: Backend,
    scene: &Scene,
    estimate: &MemoryEstimate,
) -> Result<Box<dyn Stepper>> {
    let cpu = || -> Result<Box<dyn Stepper>> { Ok(Box::new(CpuStepper::new(scene))) };
    let ctx = match backend {
        Backend::Cpu => return cpu(),
        Backend::Gpu => match GpuContext::new() {
            Ok(Some(ctx)) => ctx,
            Ok(None) => anyhow::bail!(
                "--backend gpu: no GPU adapter found (neither hardware nor software such as lavapipe); install a Vulkan driver or use --backend cpu"
            ),
            Err(e) => return Err(anyhow::Error::new(e).context("--backend gpu")),
        },
        Backend::Auto => match AutoChoice::probe() {
            AutoChoice::Gpu(ctx) => *ctx,
            choice @ AutoChoice::Cpu(_) => {
                eprintln!("backend auto: {}", choice.describe());
                return cpu();
            }
        },
    };
    let gpu = (|| {
        let memory = memory::gpu_memory(ctx.is_software())
            .map_err(|e| SolverError::Limits(e.to_string()))?;
        estimate.check_gpu(&ctx.limits, &memory)?;
        let s = GpuStepper::new(&ctx, scene)?;
        s.check_limits(estimate.particles as usize)?;
        Ok::<_, SolverError>(s)
    })();
    match gpu {
        Ok(s) => Ok(Box::new(s)),
        Err(e) if backend == Backend::Gpu => Err(anyhow::Error::new(e).context("--backend gpu")),
        Err(e) => {
            eprintln!("warning: GPU path unavailable ({e}); running the CPU reference path");
            cpu()
        }
    }
}

/// The snapshot precision of a run on `info`'s backend where the case leaves
/// `output.vtk_precision` unset: f32 on the GPU (its state is f32), f64 on the
/// CPU reference.
pub fn default_vtk_precision(info: &BackendInfo) -> VtkPrecision {
    if info.backend == "gpu" {
        VtkPrecision::F32
    } else {
        VtkPrecision::F64
    }
}

/// Fill in the backend's defaults of `case` before a run starts (so that the
/// checkpoint and the outputs record the value used): the snapshot precision.
pub fn resolve_output_defaults(case: &mut Case, info: &BackendInfo) {
    case.output
        .vtk_precision
        .get_or_insert(default_vtk_precision(info));
}

/// A case given to `--resume` leaves the backend's defaults to the run it
/// continues: take them from the checkpoint's case `recorded`.
pub fn resume_output_defaults(given: &mut Case, recorded: &Case) {
    if given.output.vtk_precision.is_none() {
        given.output.vtk_precision = recorded.output.vtk_precision;
    }
}
