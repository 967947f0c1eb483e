//! Run control (`run`): end time, stop criteria and the guard limits.

use serde::{Deserialize, Serialize};

/// Run control and stop criteria.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated end time, s.
    pub end_time: f64,
    /// Stop when the nominal axial strain reaches this value.
    #[serde(default)]
    pub end_strain: Option<f64>,
    /// Stop when, after the peak, `stress_avg` falls below this fraction of it.
    #[serde(default)]
    pub stop_after_peak_fraction: Option<f64>,
    /// Hard cap on the number of steps.
    #[serde(default)]
    pub max_steps: Option<u64>,
    /// Where a run is stopped as numerically failed (failure detection: the per-step guard).
    #[serde(default)]
    pub limits: RunLimits,
}

/// The per-step guard's limits (failure detection): a particle with a non-finite field, a
/// speed over `max_speed` or a density ratio `ρ/ρ0` outside `density_ratio` stops
/// the run at the step where it happens; so does a Δt below `min_dt_fraction` of
/// the at-rest `Δt = ξ h / c0`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RunLimits {
    /// Largest particle speed, m/s; `null`: the largest material sound speed c0
    /// (no particle of a solid outruns its sound speed in a run that is still
    /// sound, and a blow-up passes it within a few steps).
    pub max_speed: Option<f64>,
    /// Allowed range [low, high] of `ρ/ρ0`. The default [0.5, 2] is far outside
    /// what rock reaches (ρ/ρ0 = 1.01 is already p ≈ K/100 ≈ 0.3 GPa). A failed
    /// particle (D = 1) is held only to `high` (`guard`).
    pub density_ratio: [f64; 2],
    /// Smallest allowed Δt as a fraction of the at-rest Δt.
    pub min_dt_fraction: f64,
}

impl Default for RunLimits {
    fn default() -> Self {
        RunLimits {
            max_speed: None,
            density_ratio: [0.5, 2.0],
            min_dt_fraction: 1.0e-3,
        }
    }
}
