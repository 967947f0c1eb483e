//! rocksph: SPH for the failure of brittle, heterogeneous solids, with a GPU path
//! (wgpu/WGSL) held against a CPU reference path (f64).
//!
//! The physics is restated in `MODEL.md` (shared with the project); the layout in
//! `DESIGN.md`.

pub mod case;
pub mod cpu;
pub mod driver;
pub mod gpu;
pub mod output;
pub mod physics;
pub mod setup;
pub mod state;
pub mod tools;
