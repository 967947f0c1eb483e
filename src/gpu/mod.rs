//! The GPU path (wgpu/WGSL): context, shader composition, buffers, pipelines and
//! the [`GpuStepper`], which computes in f32 what the CPU reference (`src/cpu`)
//! computes in f64, pass for pass (DESIGN.md, MODEL.md 13).

pub mod bench;
pub mod context;
pub mod layout;
pub mod shaders;
pub mod stepper;
pub mod strength_points;

pub use context::GpuContext;
pub use stepper::GpuStepper;
