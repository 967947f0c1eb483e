//! `summary.json`: the run's headline numbers.

use crate::case::{Case, Heterogeneity};
use crate::state::{BackendInfo, DeviceCounts};
use serde::{Deserialize, Serialize};

/// What a run reports at its end (DESIGN.md). Units: SI.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    pub case: String,
    pub description: String,
    pub dimension: String,
    pub backend: String,
    pub adapter: String,
    pub adapter_driver: String,
    pub adapter_api: String,
    pub particles: usize,
    pub specimen_particles: usize,
    pub steps: u64,
    /// s
    pub end_time: f64,
    /// why the run stopped
    pub stop_reason: String,
    pub wall_seconds: f64,
    pub particle_steps_per_second: f64,
    /// Pa, peak of stress_avg in the loading sense, in the history's convention
    /// (compression positive: negative in direct tension). In summary.json
    /// `max_stress_reached` where `strength_reached` is false.
    #[serde(alias = "max_stress_reached")]
    pub peak_stress: f64,
    /// `strain_at_max_stress` in summary.json where `strength_reached` is false
    #[serde(alias = "strain_at_max_stress")]
    pub strain_at_peak: f64,
    /// N, peak of the average boundary force (the same convention);
    /// `max_force_reached` in summary.json where `strength_reached` is false
    #[serde(alias = "max_force_reached")]
    pub peak_force: f64,
    /// Damage runs of a loaded specimen only: whether the stress fell after its
    /// peak to the post-peak criterion (`run.stop_after_peak_fraction`, else 0.9
    /// of the peak), so that the peak is the specimen's strength
    /// (`driver::strength_reached`). Where false, no strength is reported
    /// ([`Summary::withhold_unreached_strength`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub strength_reached: Option<bool>,
    /// Pa, direct tension only (`loading.direction = "tension"`): the peak tensile
    /// stress, the largest −stress_avg, as a positive number
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_tensile_stress: Option<f64>,
    /// Pa, mean pressure over the specimen at the peak of stress_avg (the
    /// thesis' DIFp is its ratio between strain rates)
    #[serde(default)]
    pub pressure_at_peak: f64,
    /// specimen particles with D > 0 at the history row of the peak force
    #[serde(default)]
    pub damaged_at_peak: u64,
    /// specimen particles with D = 1 at the history row of the peak force
    #[serde(default)]
    pub failed_at_peak: u64,
    /// 1, the average boundary force at the first history row with a failed
    /// particle (D = 1) over the peak force; absent when none failed (resolution:
    /// `output.history_every` steps)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_failure_fraction: Option<f64>,
    /// Pa, 2 P_max / (π D t), Brazilian scenes whose material can fail only
    /// (`MaterialModel::can_fail`)
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tensile_strength: Option<f64>,
    /// Pa, 2 P_max / (π D t), Brazilian scenes: the nominal stress at the peak
    /// force, a strength only where `tensile_strength` (the same value) is given
    /// too; an elastic disc has this one alone
    /// (`max_nominal_stress_reached` in summary.json where `strength_reached` is
    /// false)
    #[serde(
        skip_serializing_if = "Option::is_none",
        alias = "max_nominal_stress_reached"
    )]
    pub peak_nominal_stress: Option<f64>,
    /// m
    pub spacing: f64,
    /// m
    pub smoothing_length: f64,
    /// m/s, the largest longitudinal wave speed of the materials
    pub sound_speed: f64,
    /// Voronoi microstructure only: realised fraction of each mineral by specimen
    /// particle count, by mineral name
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mineral_fractions: Option<std::collections::BTreeMap<String, f64>>,
    /// Heterogeneous cases only: every material by its id (the snapshots'
    /// `material` field) with its name and the Weibull law of its strength
    /// factors, for `rocksph plot`'s mineral map and histograms
    #[serde(skip_serializing_if = "Option::is_none")]
    pub materials: Option<Vec<MaterialEntry>>,
    /// GPU runs only: command buffers the run submitted to the device (from the
    /// upload of this session of the run: a resumed run counts its own). The
    /// CPU path has no device and writes neither count.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_submissions: Option<u64>,
    /// GPU runs only: the times the host waited on the device for a read-back
    /// (the same span as `gpu_submissions`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_blocking_readbacks: Option<u64>,
    /// GPU runs only, where it is not 0: history rows recorded after the row at
    /// which a stop criterion (`run.stop_after_peak_fraction`, `run.end_strain`)
    /// was met. The device runs several rows per submission, and the rows it
    /// had run past the stop are kept (the steps, the end time and the last
    /// snapshot are theirs). Before the peak the stepper batches up to 128
    /// steps; after it, one row per submission, so this is 0 unless the stress
    /// fell past the criterion within one batch of the peak.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rows_after_stop: Option<u64>,
    /// Specimens cut from a parent block only (`heterogeneity.parent`): realised
    /// fraction of each mineral in the whole parent, by parent particle count
    #[serde(skip_serializing_if = "Option::is_none")]
    pub parent_mineral_fractions: Option<std::collections::BTreeMap<String, f64>>,
}

/// One material of a heterogeneous scene: its id, name, target fraction and the
/// Weibull law of its particles' strength factors w (MODEL.md 10: density
/// (m/λ) (w/λ)^(m−1) exp(−(w/λ)^m)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialEntry {
    /// index into the scene's materials, as in the snapshots' `material` field
    pub id: u32,
    /// mineral name (Voronoi) or the material preset's (Weibull model I)
    pub name: String,
    /// target fraction of the specimen (Voronoi only), 1
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_fraction: Option<f64>,
    /// Weibull shape m, 1
    pub weibull_shape: f64,
    /// Weibull scale λ, 1
    pub weibull_scale: f64,
}

/// The [`MaterialEntry`]s of a case: one per mineral of a Voronoi
/// microstructure (scale λ = 1, `setup::microstructure`), one for Weibull model I
/// (λ from the normalisation, `setup::heterogeneity`), each times its
/// weakest-link factor where `heterogeneity.reference_spacing` is set, none for a homogeneous
/// case.
pub fn materials(case: &Case) -> Option<Vec<MaterialEntry>> {
    // The weakest-link factor multiplies every factor of a shape, so the law in
    // force is Weibull(m, λ·factor) (`heterogeneity.reference_spacing`).
    let weakest_link = |shape: f64| {
        case.heterogeneity.reference_spacing().map_or(1.0, |r| {
            crate::setup::heterogeneity::weakest_link_scale(
                r,
                case.particles.spacing,
                case.dimension.dims(),
                shape,
            )
        })
    };
    match &case.heterogeneity {
        Heterogeneity::None => None,
        Heterogeneity::Weibull {
            shape,
            normalisation,
            ..
        } => {
            let name = case
                .material
                .preset
                .and_then(|p| serde_json::to_value(p).ok())
                .and_then(|v| v.as_str().map(str::to_string))
                .unwrap_or_else(|| "material".into());
            let scale = crate::setup::heterogeneity::weibull_scale(*shape, *normalisation)
                * weakest_link(*shape);
            Some(vec![MaterialEntry {
                id: 0,
                name,
                target_fraction: None,
                weibull_shape: *shape,
                weibull_scale: scale,
            }])
        }
        Heterogeneity::Voronoi { minerals, .. } => Some(
            minerals
                .iter()
                .enumerate()
                .map(|(k, m)| MaterialEntry {
                    id: k as u32,
                    name: m.mineral.name().to_string(),
                    target_fraction: Some(m.fraction),
                    weibull_shape: m.weibull_shape,
                    weibull_scale: weakest_link(m.weibull_shape),
                })
                .collect(),
        ),
    }
}

/// The summary's entries that only the set-up knows (the realised mineral
/// fractions of the specimen and of its parent block, the material table): the
/// caller of the driver computes them (`tools::run::summary_extras`) and hands
/// them over in `driver::RunOptions`, so the driver does not depend on `setup`.
/// None of them changes during a run (materials and groups are fixed at set-up).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SummaryExtras {
    /// [`Summary::mineral_fractions`].
    pub mineral_fractions: Option<std::collections::BTreeMap<String, f64>>,
    /// [`Summary::materials`].
    pub materials: Option<Vec<MaterialEntry>>,
    /// [`Summary::parent_mineral_fractions`].
    pub parent_mineral_fractions: Option<std::collections::BTreeMap<String, f64>>,
}

/// The summary.json names of the peak entries of a run that did not reach its
/// strength: (name where the peak is the strength, name that claims none).
const UNREACHED_NAMES: [(&str, &str); 4] = [
    ("peak_stress", "max_stress_reached"),
    ("peak_force", "max_force_reached"),
    ("strain_at_peak", "strain_at_max_stress"),
    ("peak_nominal_stress", "max_nominal_stress_reached"),
];

impl Summary {
    /// The backend as the study tables show it: `cpu`, or `gpu (<adapter>)`.
    pub fn backend_label(&self) -> String {
        if self.adapter.is_empty() {
            self.backend.clone()
        } else {
            format!("{} ({})", self.backend, self.adapter)
        }
    }

    /// A damage run that stopped before its post-peak criterion
    /// (`strength_reached: false`) has no strength: no Brazilian
    /// `tensile_strength`, no direct-tension `peak_tensile_stress`; its largest
    /// stress and force stay, under names that claim no strength in
    /// summary.json ([`Summary::to_json`]).
    pub fn withhold_unreached_strength(&mut self) {
        if self.strength_reached == Some(false) {
            self.tensile_strength = None;
            self.peak_tensile_stress = None;
        }
    }

    /// summary.json's text: the fields as named, except that a run with
    /// `strength_reached: false` has `max_stress_reached`, `max_force_reached`,
    /// `strain_at_max_stress` and `max_nominal_stress_reached` in place of
    /// `peak_stress`, `peak_force`, `strain_at_peak` and `peak_nominal_stress`
    /// (they read back into those fields).
    pub fn to_json(&self) -> serde_json::Result<Vec<u8>> {
        if self.strength_reached != Some(false) {
            return serde_json::to_vec_pretty(self);
        }
        // Through a map (whose keys come out sorted) only here.
        let mut v = serde_json::to_value(self)?;
        if let Some(map) = v.as_object_mut() {
            for (strength, reached) in UNREACHED_NAMES {
                if let Some(x) = map.remove(strength) {
                    map.insert(reached.to_string(), x);
                }
            }
        }
        serde_json::to_vec_pretty(&v)
    }

    /// Fill in the set-up's entries.
    pub fn extras(&mut self, e: &SummaryExtras) {
        self.mineral_fractions = e.mineral_fractions.clone();
        self.materials = e.materials.clone();
        self.parent_mineral_fractions = e.parent_mineral_fractions.clone();
    }

    /// Fill in a device stepper's counts (none: a CPU run).
    pub fn device_counts(&mut self, c: Option<DeviceCounts>) {
        self.gpu_submissions = c.map(|c| c.submissions);
        self.gpu_blocking_readbacks = c.map(|c| c.blocking_readbacks);
    }

    pub fn backend_info(&mut self, info: &BackendInfo) {
        self.backend = info.backend.clone();
        self.adapter = info.adapter.clone();
        self.adapter_driver = info.driver.clone();
        self.adapter_api = info.api.clone();
    }
}
