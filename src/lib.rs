//! rocksph: SPH for the failure of brittle, heterogeneous solids, with a GPU path
//! (wgpu/WGSL) held against a CPU reference path (f64).
//!
//! The physics, as the code implements it, is in `docs/MODEL.md`; the layout, the
//! passes, the buffers and the interfaces in `docs/DESIGN.md`.

pub mod case;
pub mod cpu;
pub mod driver;
pub mod gpu;
pub mod guard;
pub mod output;
pub mod passes;
pub mod physics;
pub mod setup;
pub mod state;
pub mod tools;
