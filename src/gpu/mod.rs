//! The GPU path (wgpu/WGSL): context, shader composition, buffers, pipelines and
//! the [`GpuStepper`], which computes in f32 what the CPU reference (`src/cpu`)
//! computes in f64, pass for pass (DESIGN.md, MODEL.md 13).
//!
//! One step is the scene's pass list (`src/passes.rs`), each pass mapped to its
//! dispatches by [`dispatch::entry_points`], starting with the binning
//! (`shaders/neighbours.wgsl` + `scan.wgsl`: per-slot atomic counts of a hashed
//! cell grid, an exclusive prefix sum, a scatter into slot order), each pass a
//! gather loop over the 9 (2-D) or 27 (3-D) neighbour cells with no
//! atomics in the physics. `advance` encodes up to 256 steps per submission,
//! queues all the submissions of a call and waits once (`readback`); per-step
//! values (Δt, boundary speed, confinement) sit in 256-byte slots of a uniform
//! buffer bound with a dynamic offset, written by the host or by the device
//! clock (`shaders/clock.wgsl`, `advance_clocked`: the driver's schedule on the
//! GPU, so that a run needs the host once per history row). Every 100 steps the
//! state arrays are permuted into cell order (`reorder.wgsl`), with the
//! permutation kept so that `download` returns the original order.
//!
//! Precision (MODEL.md 13): positions are x0 + u (pair vectors
//! (x0_i − x0_j) + (u_i − u_j)), density is ρ_ref + δρ, and the accumulated
//! displacement and stresses carry Kahan compensation terms, so that increments
//! far below an f32 ulp of the value (slow strain rates, fragments far away)
//! still add up. The diagnostics are reduced per workgroup on the GPU and the
//! partials added in f64 on the host.

pub mod buffers;
pub mod context;
#[cfg(any(test, feature = "testing"))]
mod debug;
pub mod dispatch;
pub mod layout;
pub mod pack;
pub mod pipelines;
pub mod profile;
pub mod readback;
pub mod shaders;
pub mod stepper;
pub mod strength_points;

pub use context::GpuContext;
pub use stepper::GpuStepper;
