//! Run control (`run`): the end time, the stop criteria and the guard limits,
//! and the time cap in force ([`TimeCap`]: the end time given, or one derived
//! from the loading where only a strain or post-peak criterion is given).

use super::{Case, LoadDirection};
use serde::{Deserialize, Serialize};

/// Run control and stop criteria. Any one of `end_time`, `end_strain` and
/// `stop_after_peak_fraction` is enough ([`Case::time_cap`]).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated end time, s; `null`: derived from the loading ([`Case::time_cap`]).
    #[serde(default)]
    pub end_time: Option<f64>,
    /// Stop when the nominal axial strain, in the loading sense (an extension in
    /// direct tension), reaches this value.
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

/// The nominal strain (in compression, platens or diametral arcs) by which a
/// loaded brittle specimen should have passed its peak: `rocksph check` warns
/// when the end time comes before the loading reaches it, and a case with only
/// `run.stop_after_peak_fraction` runs at most to it. The project's granite
/// runs peak at 0.12-0.35 % (VALIDATION.md: the Brazilian disc 1.2-2.2e-3, the
/// UCS block 2.2-3.5e-3 from 1 to 120 /s), so 1 % leaves a factor of three or
/// more. In direct tension it is scaled by the material's σt/σc
/// ([`Case::peak_strain_bound`]), since a tensile peak comes near σt/E.
pub const PEAK_STRAIN_BOUND: f64 = 0.01;

/// Where the time cap in force comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CapSource {
    /// `run.end_time` as given.
    EndTime,
    /// The time the loading needs to reach `run.end_strain` (no end time given).
    EndStrain,
    /// The time the loading needs to reach [`Case::peak_strain_bound`] (only
    /// `run.stop_after_peak_fraction` given).
    PeakStrainBound(f64),
}

/// The simulated time a run stops at, at the latest (before `run.max_steps`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeCap {
    /// s
    pub seconds: f64,
    pub source: CapSource,
}

impl TimeCap {
    /// What `rocksph check` prints after the value: where the cap comes from.
    pub fn describe(&self, case: &Case) -> String {
        match self.source {
            CapSource::EndTime => "run.end_time".into(),
            CapSource::EndStrain => format!(
                "derived: no run.end_time; the time the loading (v0 = {} m/s, ramp {} s) needs to reach run.end_strain = {}",
                case.loading.v0(),
                case.loading.ramp_time(),
                case.run.end_strain.unwrap_or(0.0)
            ),
            CapSource::PeakStrainBound(strain) => format!(
                "derived: no run.end_time or run.end_strain; the time the loading (v0 = {} m/s, ramp {} s) needs to reach strain {strain:.4e}, by which a brittle specimen has passed its peak",
                case.loading.v0(),
                case.loading.ramp_time(),
            ),
        }
    }
}

impl Case {
    /// The simulated time the loading needs to reach the nominal strain
    /// `strain` (in the loading sense): each boundary travels `strain · L / 2`
    /// (the history's strain is the boundaries' approach over L) at the ramped
    /// speed `v(t) = v0 min(t/t0, 1)`, so with `s = strain L / 2` the time is
    /// `sqrt(2 s t0 / v0)` within the ramp (`s ≤ v0 t0 / 2`) and `s/v0 + t0/2`
    /// after it. `None` where nothing moves (`v0 = 0`, a clamp, a free scene).
    pub fn time_to_strain(&self, strain: f64) -> Option<f64> {
        let v0 = self.loading.v0();
        if !self.loading.loads_specimen() || v0 <= 0.0 || strain < 0.0 {
            return None;
        }
        let s = 0.5 * strain * self.specimen_length();
        let t0 = self.loading.ramp_time();
        Some(if s <= 0.5 * v0 * t0 {
            (2.0 * s * t0 / v0).sqrt()
        } else {
            s / v0 + 0.5 * t0
        })
    }

    /// The strain by which a brittle specimen under this loading should have
    /// passed its peak: [`PEAK_STRAIN_BOUND`] in compression, times σt/σc of
    /// the material in direct tension.
    pub fn peak_strain_bound(&self) -> f64 {
        match self.loading.direction() {
            LoadDirection::Compression => PEAK_STRAIN_BOUND,
            LoadDirection::Tension => {
                let m = self.material_properties();
                let ratio = m.tensile_strength / m.compressive_strength;
                if ratio.is_finite() && ratio > 0.0 {
                    PEAK_STRAIN_BOUND * ratio.min(1.0)
                } else {
                    PEAK_STRAIN_BOUND
                }
            }
        }
    }

    /// The time cap in force: `run.end_time` where given; else the time to
    /// reach `run.end_strain`; else (only `run.stop_after_peak_fraction`) the
    /// time to reach [`Case::peak_strain_bound`]. `None` where none can be had
    /// (no criterion, or a strain criterion with loading that does not move):
    /// [`Case::validate`] refuses those cases.
    pub fn time_cap(&self) -> Option<TimeCap> {
        let r = &self.run;
        if let Some(t) = r.end_time {
            return Some(TimeCap {
                seconds: t,
                source: CapSource::EndTime,
            });
        }
        if let Some(e) = r.end_strain {
            return self.time_to_strain(e).map(|seconds| TimeCap {
                seconds,
                source: CapSource::EndStrain,
            });
        }
        r.stop_after_peak_fraction?;
        let strain = self.peak_strain_bound();
        self.time_to_strain(strain).map(|seconds| TimeCap {
            seconds,
            source: CapSource::PeakStrainBound(strain),
        })
    }

    /// The end time in force, s ([`Case::time_cap`]; infinite for a case that
    /// [`Case::validate`] would refuse).
    pub fn end_time(&self) -> f64 {
        self.time_cap().map_or(f64::INFINITY, |c| c.seconds)
    }

    /// Warnings on the run limits in force (`rocksph check` and `rocksph run`
    /// print them): a failing specimen whose end time comes before the loading
    /// reaches [`Case::peak_strain_bound`] (or `run.end_strain`, if smaller).
    pub fn run_limit_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let (Some(end), true) = (self.run.end_time, self.material.model.can_fail()) else {
            return out;
        };
        let bound = self.peak_strain_bound();
        let wanted = self.run.end_strain.map_or(bound, |e| e.min(bound));
        if let Some(t) = self.time_to_strain(wanted) {
            if end < t {
                let what = if wanted < bound {
                    format!("run.end_strain = {wanted}")
                } else {
                    format!(
                        "{:.3} % strain ({})",
                        100.0 * bound,
                        if self.loading.direction() == LoadDirection::Tension {
                            "1 % scaled by the material's tensile/compressive strength in direct tension"
                        } else {
                            "where a brittle specimen has passed its peak"
                        }
                    )
                };
                out.push(format!(
                    "run.end_time = {end:e} s is shorter than the {t:.4e} s the loading needs to reach {what}; \
                     the run may stop before the specimen fails (it then reports strength_reached: false). \
                     Raise run.end_time, or remove it and give run.end_strain or run.stop_after_peak_fraction alone"
                ));
            }
        }
        out
    }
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
