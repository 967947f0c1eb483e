//! Output schedule (`output`): history rows, VTK snapshots (precision, fields), checkpoints, the pressure region.

use super::Geometry;
use serde::{Deserialize, Serialize};

/// The region over which the history's `mean_pressure` (and so the summary's
/// `pressure_at_peak`, whose ratio between strain rates is the thesis' DIFp) is
/// averaged. The thesis averages the pressure over a central region of the
/// specimen (its figure 4-30, whose chapter is missing from the extract, so the
/// region's size is a parameter here).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PressureRegion {
    /// Every specimen particle (the default).
    #[default]
    Whole,
    /// The specimen particles whose reference position lies in the central part
    /// of the specimen, scaled by `fraction` about its centre (the origin): for a
    /// box `|x_k| ≤ fraction · size_k / 2` on every axis; for a disc
    /// `r ≤ fraction · D / 2`; for a cylinder both, radially and along the axis.
    Central {
        /// Linear fraction of the specimen's extent, in (0, 1].
        fraction: f64,
    },
}

impl PressureRegion {
    /// Whether a particle at reference position `x` counts in the mean pressure
    /// of a specimen of `geometry` (one rule for both paths: the GPU takes it as a
    /// per-particle flag from the host).
    pub fn contains(&self, geometry: &Geometry, x: &[f64; 3]) -> bool {
        let f = match self {
            PressureRegion::Whole => return true,
            PressureRegion::Central { fraction } => *fraction,
        };
        let radial = |d: f64| x[0] * x[0] + x[1] * x[1] <= (0.5 * f * d).powi(2);
        match geometry {
            Geometry::Box { size } => size
                .iter()
                .enumerate()
                .all(|(k, s)| x[k].abs() <= 0.5 * f * s),
            Geometry::Disc { diameter } => radial(*diameter),
            Geometry::Cylinder { diameter, height } => {
                radial(*diameter) && x[2].abs() <= 0.5 * f * height
            }
            // Refused by validation (free bodies have no specimen centre).
            Geometry::Bodies { .. } => true,
        }
    }
}

/// Output schedule.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// A `history.csv` row every this many steps.
    pub history_every: u32,
    /// A VTK snapshot every this many steps (0 = only the first and last).
    pub vtk_every: u32,
    /// A checkpoint at the first history row at least this many steps after the
    /// last one (0 = by wall time only).
    pub checkpoint_every: u64,
    /// A checkpoint at the first history row at least this many wall-clock minutes
    /// after the last one (0 = by steps only).
    pub checkpoint_minutes: f64,
    /// Where `mean_pressure` is averaged: `{"kind": "whole"}` (default) or
    /// `{"kind": "central", "fraction": f}`.
    pub pressure_region: PressureRegion,
    /// Precision of the snapshots' real-valued fields and points: `"f32"` or
    /// `"f64"`. Unset, it follows the backend when the run starts: f32 on the GPU
    /// (whose state is f32 anyway), f64 on the CPU reference (as before); the run
    /// records the value it used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vtk_precision: Option<VtkPrecision>,
    /// The point fields the snapshots carry, by name (`output::vtk::VTK_FIELDS`);
    /// unset: all of them. Positions are always written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vtk_fields: Option<Vec<String>>,
    /// zlib level of the snapshots' arrays, 0 to 9: 0 writes them
    /// uncompressed (the fastest write, the largest file), 1 (default) the
    /// fastest compression, 9 the smallest file (BENCHMARKS.md).
    pub vtk_zlib_level: u32,
}

/// Precision of the real-valued arrays of a VTK snapshot.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VtkPrecision {
    /// Float32: 4 bytes a value, ~7 significant digits.
    F32,
    /// Float64: 8 bytes a value, the CPU reference's own precision.
    F64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            history_every: 10,
            vtk_every: 1000,
            checkpoint_every: 0,
            checkpoint_minutes: 30.0,
            pressure_region: PressureRegion::Whole,
            vtk_precision: None,
            vtk_fields: None,
            vtk_zlib_level: 1,
        }
    }
}
