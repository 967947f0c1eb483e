//! The feature matrix of `rocksph bench --features` (a scene
//! should pay only for the physics it uses): the smallest ladder scene of each
//! dimension with each physics option switched on, each timed against the plain
//! elastic scene of the same backend and dimension.
//!
//! On a shared machine one timing of a sub-second scene is noise (±30 % was
//! seen between scenes doing identical work), so `--repeat N` runs the whole
//! matrix N times, round after round (interleaved: a slow spell of the machine
//! hits every scene of a round alike). Each scene's cost is divided by the
//! elastic scene's cost *of the same round*, and [`feature_summary`] reports the
//! median of those per-round ratios with their range.

use super::{bench_scene, BenchError, BenchRow, BenchScene};
use serde::Serialize;

/// The physics options of the matrix: (label, `--set` overrides of the bench
/// case). The damage scenes run before any particle yields (the bench's first
/// steps from rest), so they time the pre-peak cost of the strength model: the
/// elastic trial and the yield check of every particle.
///
/// Rows that should cost what their baseline costs, because the option adds no
/// work to the scene's model: `elastic+weibull` (the elastic model never reads
/// strength factors), `damage+weibull` and `damage+voronoi` (the damage model
/// reads a strength factor and a material index per particle in any case). Rows
/// that add work on purpose: energy (an extra pass), damage (the strength
/// model), moduli (a modulus factor per particle); `elastic-nocorr` removes the
/// kernel-correction pass.
const FEATURES: &[(&str, &[&str])] = &[
    ("elastic", &[]),
    ("elastic+energy", &["numerics.energy=true"]),
    (
        "elastic+weibull",
        &[r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1}"#],
    ),
    ("elastic-nocorr", &["numerics.kernel_correction=none"]),
    ("damage", &["material.model=utss-damage"]),
    (
        "damage+weibull",
        &[
            "material.model=utss-damage",
            r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1}"#,
        ],
    ),
    (
        "damage+moduli",
        &[
            "material.model=utss-damage",
            r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1, "moduli": {"shape": 5}}"#,
        ],
    ),
    (
        "damage+voronoi",
        &[
            "material.model=utss-damage",
            r#"heterogeneity={"kind": "voronoi", "grain_size": 0.004, "jitter": 0.001, "seed": 1,
              "minerals": [{"mineral": "feldspar", "fraction": 0.6, "weibull_shape": 50},
                           {"mineral": "quartz", "fraction": 0.3, "weibull_shape": 5},
                           {"mineral": "biotite", "fraction": 0.1, "weibull_shape": 50}]}"#,
        ],
    ),
];

/// The matrix's scenes: the smallest ladder scene of each dimension (the 2-D
/// block at dx = 0.4 mm, the 3-D cylinder at dx = 1.6 mm) with each option of
/// [`FEATURES`]; `which` filters by dimension.
pub fn feature_scenes(which: Option<usize>) -> Result<Vec<BenchScene>, BenchError> {
    let mut out = Vec::new();
    for (dims, dx) in [(2usize, 4.0e-4), (3, 1.6e-3)] {
        if which.is_some_and(|w| w != dims) {
            continue;
        }
        for (name, sets) in FEATURES {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            out.push(bench_scene(format!("{dims}d-{name}"), dims, dx, &sets)?);
        }
    }
    Ok(out)
}

/// A ratio's median and range over the rounds.
#[derive(Debug, Clone, Copy, Serialize, PartialEq)]
pub struct RatioStats {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl RatioStats {
    /// `None` for an empty sample; the median of an even count is the mean of
    /// the two middle values.
    fn of(mut v: Vec<f64>) -> Option<Self> {
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let k = v.len();
        let median = if k % 2 == 1 {
            v[k / 2]
        } else {
            0.5 * (v[k / 2 - 1] + v[k / 2])
        };
        Some(Self {
            median,
            min: v[0],
            max: v[k - 1],
        })
    }
}

/// One (backend, scene) of the matrix over all rounds.
#[derive(Debug, Clone, Serialize)]
pub struct FeatureRow {
    pub backend: String,
    pub scene: String,
    pub dims: usize,
    pub particles: usize,
    /// Rounds measured (with an elastic baseline in the same round).
    pub rounds: usize,
    /// Median wall ns per particle-step over the rounds.
    pub ns_per_particle_step: f64,
    /// Wall time per step over the elastic scene's of the same round.
    pub wall_ratio: Option<RatioStats>,
    /// Process CPU time per step over the elastic scene's of the same round.
    pub cpu_ratio: Option<RatioStats>,
}

/// Group `rows` (all rounds) by (backend, scene), in first-seen order, and
/// summarise each against the `<dims>d-elastic` row of the same backend,
/// dimension and round.
pub fn feature_summary(rows: &[BenchRow]) -> Vec<FeatureRow> {
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in rows {
        if !keys.contains(&(r.backend.as_str(), r.scene.as_str())) {
            keys.push((r.backend.as_str(), r.scene.as_str()));
        }
    }
    keys.into_iter()
        .map(|(backend, scene)| {
            let mine: Vec<&BenchRow> = rows
                .iter()
                .filter(|r| r.backend == backend && r.scene == scene)
                .collect();
            let first = mine[0];
            let base_of = |r: &BenchRow| {
                rows.iter().find(|b| {
                    b.backend == r.backend
                        && b.round == r.round
                        && b.scene == format!("{}d-elastic", r.dims)
                })
            };
            let mut wall = Vec::new();
            let mut cpu = Vec::new();
            for r in &mine {
                let Some(b) = base_of(r) else { continue };
                wall.push(r.seconds_per_step / b.seconds_per_step);
                if let (Some(c), Some(cb)) = (r.cpu_seconds_per_step, b.cpu_seconds_per_step) {
                    if cb > 0.0 {
                        cpu.push(c / cb);
                    }
                }
            }
            let ns = RatioStats::of(mine.iter().map(|r| r.ns_per_particle_step).collect())
                .map_or(f64::NAN, |s| s.median);
            FeatureRow {
                backend: backend.to_string(),
                scene: scene.to_string(),
                dims: first.dims,
                particles: first.particles,
                rounds: wall.len(),
                ns_per_particle_step: ns,
                wall_ratio: RatioStats::of(wall),
                cpu_ratio: RatioStats::of(cpu),
            }
        })
        .collect()
}

/// The summary as a markdown table (it reads in a terminal and pastes into
/// BENCHMARKS.md): median ns per particle-step, and the median [min, max] of
/// the per-round ratios to the elastic scene (1.00 = costs nothing more).
pub fn feature_table(rows: &[FeatureRow]) -> String {
    let cell = |s: &Option<RatioStats>| {
        s.map_or("-".to_string(), |s| {
            format!("{:.2} [{:.2}, {:.2}]", s.median, s.min, s.max)
        })
    };
    let mut t = String::from(
        "| backend | scene | particles | rounds | ns/particle-step (wall, median) \
         | × elastic, wall: median [min, max] | × elastic, CPU time: median [min, max] |\n\
         |---|---|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        t.push_str(&format!(
            "| {} | {} | {} | {} | {:.1} | {} | {} |\n",
            r.backend,
            r.scene,
            r.particles,
            r.rounds,
            r.ns_per_particle_step,
            cell(&r.wall_ratio),
            cell(&r.cpu_ratio)
        ));
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every option parses and validates in 2-D and 3-D, each dimension has its
    /// plain elastic baseline, and the options change what they name (the
    /// damage scenes are utss-damage, the others elastic).
    #[test]
    fn feature_matrix_is_valid() {
        let f = feature_scenes(None).expect("feature scenes");
        assert_eq!(f.len(), 2 * FEATURES.len());
        for dims in [2, 3] {
            assert!(f.iter().any(|s| s.label == format!("{dims}d-elastic")));
        }
        for s in &f {
            let damage = s.case.material.model == crate::case::MaterialModel::UtssDamage;
            assert_eq!(damage, s.label.contains("damage"), "{}", s.label);
        }
    }

    /// What "costs nothing" rests on, independent of any timing: the GPU path
    /// composes its shaders per scene from [`Variant`], so a scene whose option
    /// its model does not use runs exactly the pipelines of the scene without
    /// it, and an option in use selects a variant of its own.
    ///
    /// [`Variant`]: crate::gpu::shaders::Variant
    #[test]
    fn unused_options_select_the_same_gpu_variant() {
        use crate::gpu::shaders::Variant;
        use crate::state::Scene;
        let f = feature_scenes(None).expect("feature scenes");
        for dims in [2, 3] {
            let variant = |name: &str| {
                let s = f
                    .iter()
                    .find(|s| s.label == format!("{dims}d-{name}"))
                    .expect("scene");
                Variant::of(&Scene::new(&s.case))
            };
            // Weibull strengths are not read by the elastic model; the damage
            // model reads a strength factor and a material index per particle
            // either way, so Weibull and Voronoi strengths add no work to it.
            assert_eq!(variant("elastic+weibull"), variant("elastic"));
            assert_eq!(variant("damage+weibull"), variant("damage"));
            assert_eq!(variant("damage+voronoi"), variant("damage"));
            // Options that are used change the variant.
            for used in ["elastic+energy", "elastic-nocorr", "damage"] {
                assert_ne!(variant(used), variant("elastic"), "{used}");
            }
            // A modulus factor per particle is a buffer and a lookup of its own.
            assert_ne!(variant("damage+moduli"), variant("damage"));
        }
    }

    fn row(scene: &str, round: u32, t: f64, cpu: f64) -> BenchRow {
        let mut r = crate::tools::bench::test_row(scene, 100, t);
        r.round = round;
        r.cpu_seconds_per_step = Some(cpu);
        r
    }

    /// Ratios are taken within a round: a round where the machine was twice as
    /// slow for every scene gives the same ratio as a quiet one; the median of
    /// three is the middle value, the range spans all three.
    #[test]
    fn ratios_are_per_round_medians() {
        let rows = vec![
            row("2d-elastic", 0, 1.0, 1.0),
            row("2d-damage", 0, 1.2, 1.1),
            row("2d-elastic", 1, 2.0, 2.0),
            row("2d-damage", 1, 2.6, 2.0),
            row("2d-elastic", 2, 1.0, 1.0),
            row("2d-damage", 2, 1.1, 1.3),
        ];
        let s = feature_summary(&rows);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].scene, "2d-elastic");
        assert_eq!(
            s[0].wall_ratio,
            Some(RatioStats {
                median: 1.0,
                min: 1.0,
                max: 1.0
            })
        );
        let w = s[1].wall_ratio.expect("wall");
        assert!((w.median - 1.2).abs() < 1e-12);
        assert!((w.min - 1.1).abs() < 1e-12 && (w.max - 1.3).abs() < 1e-12);
        let c = s[1].cpu_ratio.expect("cpu");
        assert!((c.median - 1.1).abs() < 1e-12 && (c.max - 1.3).abs() < 1e-12);
        assert_eq!(s[1].rounds, 3);
        // The median ns/particle-step of the damage scene: 1.2 s / 100 particles.
        assert!((s[1].ns_per_particle_step - 1.2e7).abs() < 1e-3);
        let t = feature_table(&s);
        assert!(t.contains("| cpu | 2d-damage | 100 | 3 |"), "{t}");
        assert!(t.contains("1.20 [1.10, 1.30]"), "{t}");
    }

    /// A round without its elastic baseline is left out of the ratios, and an
    /// even count's median is the mean of the middle two.
    #[test]
    fn missing_baseline_and_even_median() {
        let rows = vec![
            row("2d-elastic", 0, 1.0, 1.0),
            row("2d-energy", 0, 2.0, 2.0),
            row("2d-elastic", 1, 1.0, 1.0),
            row("2d-energy", 1, 3.0, 3.0),
            row("2d-energy", 2, 9.0, 9.0),
        ];
        let s = feature_summary(&rows);
        assert_eq!(s[1].rounds, 2);
        assert!((s[1].wall_ratio.expect("wall").median - 2.5).abs() < 1e-12);
    }
}
