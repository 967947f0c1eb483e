//! `rocksph bench`: particle-steps per second, work counts (neighbours kept and
//! candidate pairs tested per particle) and time per pass, for a ladder of
//! scene sizes in 2-D and 3-D, and how the cost per step scales with the
//! particle count.
//!
//! The pieces are backend-neutral so the GPU path plugs in unchanged:
//! - [`scenes`] builds the scene ladder from case JSON (elastic granite under
//!   platen compression: the thesis' 50 x 30 mm UCS block in 2-D, its
//!   D = 50 mm, H = 30 mm cylinder in 3-D, at refining spacings);
//! - [`bench_stepper`] times any [`Benchable`] stepper (a [`Stepper`] that may
//!   also report work counts and per-pass times) on one scene and returns a
//!   [`BenchRow`]; [`bench_with`] runs it over the ladder for any backend
//!   (a GPU stepper needs only `impl Benchable for GpuStepper {}`);
//! - [`scaling`] and [`print_table`] compare rows of one backend and dimension;
//!   [`BenchReport`] is what `--json` writes.
//!
//! Timings are wall clock on the host: `advance` followed by a `diagnostics`
//! read-back, so an asynchronous (GPU) stepper is timed to completion. On Linux
//! the CPU time of the process over the same interval (all threads, from
//! `/proc/self/task/*/schedstat`) is recorded beside it: on a machine shared with
//! other jobs it measures the work done, where the wall time also counts the
//! time other processes held the cores.

mod command;
pub mod features;
pub mod gpu;
pub mod host;
pub mod microstructure;
pub mod model;
pub mod predict;
mod search;
pub mod table;

pub use command::{execute, Args, ModelReport};
pub use features::{feature_scenes, feature_summary, feature_table, FeatureRow};
pub use host::{machine_name, process_cpu_seconds, utc_date};
pub use table::{
    print_model, print_model_check, print_predictions, print_table, print_work, row_line,
    table_header,
};

use crate::case::Case;
use crate::cpu::CpuStepper;
use crate::driver::{DriverError, DtRule, Run, RunOptions, Start};
use crate::state::{Scene, StepControl, Stepper};
use serde::Serialize;
use std::time::Instant;
use thiserror::Error;

/// Errors of a benchmark run.
#[derive(Debug, Error)]
pub enum BenchError {
    #[error("bench scene '{scene}': {source}")]
    Case {
        scene: String,
        #[source]
        source: crate::case::CaseError,
    },
    #[error("bench scene '{scene}': {message}")]
    Build { scene: String, message: String },
    #[error("bench scene '{scene}': {source}")]
    Solver {
        scene: String,
        #[source]
        source: crate::state::SolverError,
    },
    #[error("bench scene '{scene}': {source}")]
    Run {
        scene: String,
        #[source]
        source: DriverError,
    },
}

/// A stepper that `rocksph bench` can time. Both extra methods are optional:
/// a backend that cannot count pairs or time passes leaves them at their
/// defaults and its rows show only throughput.
pub trait Benchable: Stepper {
    /// (candidate pairs tested, pairs kept) by the last neighbour search,
    /// counting each ordered pair (i, j) once, i.e. both directions.
    fn pair_counts(&self) -> Option<(u64, u64)> {
        None
    }
    /// Wall time spent so far in each pass, seconds, accumulated over all steps
    /// (the bench takes differences).
    fn pass_seconds(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// Compute passes (GPU: dispatches) per step, where known.
    fn passes_per_step(&self) -> Option<u32> {
        None
    }
    /// Estimated bytes moved per particle-step, where known (GPU: the sizes of
    /// the buffers each dispatch binds).
    fn bytes_per_particle_step(&self) -> Option<f64> {
        None
    }
    /// For a backend without host pass timers: seconds per step of each pass
    /// from a separate, profiled run of `controls` (GPU timestamp queries); the
    /// state advances by those steps.
    fn profile(&mut self, _controls: &[StepControl]) -> Option<Vec<(String, f64)>> {
        None
    }
    /// How the pass times were taken.
    fn pass_timer(&self) -> &'static str {
        "host timers"
    }
    /// The neighbour search of a GPU stepper, for the work model
    /// (`bench::model`); `None`: no model (the CPU path).
    fn work_search(&self) -> Option<model::Search> {
        None
    }
}

impl Benchable for CpuStepper {
    fn pair_counts(&self) -> Option<(u64, u64)> {
        Some(self.last_counts)
    }
    fn passes_per_step(&self) -> Option<u32> {
        Some(self.times.entries.len() as u32)
    }
    fn pass_seconds(&self) -> Vec<(String, f64)> {
        self.times
            .entries
            .iter()
            .map(|(n, t)| (n.to_string(), t.as_secs_f64()))
            .collect()
    }
}

/// One scene of the ladder.
#[derive(Debug, Clone)]
pub struct BenchScene {
    /// Short label, e.g. `2d-box-dx0.2mm`.
    pub label: String,
    /// 2 or 3.
    pub dims: usize,
    pub case: Case,
}

/// Case JSON of an elastic granite specimen under platen compression at a
/// nominal strain rate of 10 /s (v0 = 0.15 m/s over L = 30 mm), the platens at
/// full speed from the first step (no ramp), with an end time (1 s) no bench
/// reaches: a bench runs a number of steps.
fn bench_case_json(name: &str, dims: usize, dx: f64) -> String {
    let (dimension, geometry) = if dims == 2 {
        (
            "2d-plane-stress",
            r#"{ "shape": "box", "size": [0.05, 0.03] }"#,
        )
    } else {
        (
            "3d",
            r#"{ "shape": "cylinder", "diameter": 0.05, "height": 0.03 }"#,
        )
    };
    format!(
        r#"{{
  "name": "{name}",
  "description": "rocksph bench: elastic Bukit Timah granite (thesis Table 3-2) under platen compression, thesis UCS geometry",
  "dimension": "{dimension}",
  "geometry": {geometry},
  "particles": {{ "spacing": {dx:e}, "h_over_dx": 1.0 }},
  "material": {{ "preset": "granite", "model": "elastic" }},
  "loading": {{ "kind": "platens", "v0": 0.15, "ramp_time": 0.0 }},
  "run": {{ "end_time": 1.0 }},
  "output": {{ "history_every": 10, "vtk_every": 0 }}
}}"#
    )
}

/// The bench scene `label`: [`bench_case_json`] at `dims` and `dx` with the
/// `--set` overrides `sets`.
pub(crate) fn bench_scene(
    label: String,
    dims: usize,
    dx: f64,
    sets: &[String],
) -> Result<BenchScene, BenchError> {
    let case = Case::from_json(&bench_case_json(&label, dims, dx), sets).map_err(|source| {
        BenchError::Case {
            scene: label.clone(),
            source,
        }
    })?;
    Ok(BenchScene { label, dims, case })
}

/// The scene ladder: three sizes in 2-D (the 50 x 30 mm block at dx = 0.4, 0.2,
/// 0.1 mm: about 10 k, 40 k, 150 k particles) and three in 3-D (the
/// D = 50 mm x 30 mm cylinder at dx = 1.6, 1.0, 0.625 mm: about 15 k, 60 k,
/// 250 k). `which` filters by dimension (`None`: both).
pub fn scenes(which: Option<usize>) -> Result<Vec<BenchScene>, BenchError> {
    let ladder: [(usize, f64); 6] = [
        (2, 4.0e-4),
        (2, 2.0e-4),
        (2, 1.0e-4),
        (3, 1.6e-3),
        (3, 1.0e-3),
        (3, 6.25e-4),
    ];
    ladder
        .iter()
        .filter(|(d, _)| which.is_none_or(|w| w == *d))
        .map(|&(dims, dx)| {
            let shape = if dims == 2 { "box" } else { "cyl" };
            let label = format!("{dims}d-{shape}-{}mm", dx * 1e3);
            bench_scene(label, dims, dx, &[])
        })
        .collect()
}

/// Time per step of one pass.
#[derive(Debug, Clone, Serialize)]
pub struct PassTime {
    pub name: String,
    /// s per step
    pub seconds_per_step: f64,
    /// share of the summed pass times
    pub fraction: f64,
}

/// One measured (backend, scene) pair.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// "cpu" or "gpu".
    pub backend: String,
    pub adapter: String,
    pub scene: String,
    pub dims: usize,
    /// All particles, platens included.
    pub particles: usize,
    /// Timed steps (after the warm-up).
    pub steps: u32,
    pub warmup_steps: u32,
    /// Which repeat of the whole set of scenes this row is from (0-based; see
    /// `--repeat`).
    pub round: u32,
    /// s, the timed steps.
    pub wall_seconds: f64,
    pub seconds_per_step: f64,
    pub particle_steps_per_second: f64,
    /// ns per particle-step (the cost that should stay flat as n grows).
    pub ns_per_particle_step: f64,
    /// CPU time of the whole process (all threads) per step, s (Linux only).
    pub cpu_seconds_per_step: Option<f64>,
    /// Mean neighbours kept per particle (pairs with r < 2h).
    pub mean_neighbours: Option<f64>,
    /// Mean candidate pairs tested per particle by the cell search.
    pub candidates_per_particle: Option<f64>,
    pub passes: Vec<PassTime>,
    /// How the pass times were taken ("host timers", "gpu timestamps").
    pub pass_timer: String,
    /// Compute passes (dispatches) per step, where known.
    pub passes_per_step: Option<u32>,
    /// Estimated bytes moved per particle-step, where known.
    pub bytes_per_particle_step: Option<f64>,
    /// The work counts of a GPU step on this scene, counted on the host
    /// (`bench::model`), where the backend has a model.
    pub work_model: Option<model::WorkModel>,
    /// Throughput predicted from `work_model` for hardware GPUs, with the
    /// blocking read-backs of this bench (`gpu_blocking_readbacks` per step).
    pub predictions: Vec<predict::Prediction>,
    /// Device steppers only (absent on the CPU path, which has no device):
    /// command buffers submitted over the timed steps (their `advance` and
    /// the `diagnostics` read-back after them).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_submissions: Option<u64>,
    /// Device steppers only: waits of the host on the device over the timed steps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gpu_blocking_readbacks: Option<u64>,
}

/// Throughput of consecutive sizes of one backend and dimension.
#[derive(Debug, Clone, Serialize)]
pub struct ScalingStep {
    pub backend: String,
    pub dims: usize,
    pub from: String,
    pub to: String,
    /// n_to / n_from
    pub particle_ratio: f64,
    /// (s/step)_to / (s/step)_from
    pub step_time_ratio: f64,
    /// log(step_time_ratio) / log(particle_ratio): 1 is linear.
    pub exponent: f64,
    /// The same ratio and exponent for the process CPU time per step.
    pub cpu_time_ratio: Option<f64>,
    pub cpu_exponent: Option<f64>,
}

/// Everything `rocksph bench --json` writes.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    /// UTC date, YYYY-MM-DD.
    pub date: String,
    /// CPU model name (from /proc/cpuinfo where available).
    pub machine: String,
    /// Worker threads of the CPU path (rayon).
    pub threads: usize,
    pub rows: Vec<BenchRow>,
    pub scaling: Vec<ScalingStep>,
    /// Voronoi microstructure generation for the 10^6-particle granite prism.
    pub microstructure: Vec<microstructure::MicrostructureRow>,
    /// The feature matrix (`--features`), summarised over the rounds.
    pub features: Vec<FeatureRow>,
}

/// How many steps a scene of `n` particles runs by default: about 6 million
/// particle-steps, between 4 and 200 steps, so the whole CPU ladder takes a few
/// minutes on two cores.
pub fn default_steps(n: usize) -> u32 {
    (6.0e6 / n.max(1) as f64).round().clamp(4.0, 200.0) as u32
}

/// Time `steps` steps (after `warmup` untimed ones) of `stepper` on `scene`,
/// from the scene's initial state with its platens at full speed v0, through the
/// driver at the fixed at-rest Δt of the initial state ([`Scene::at_rest_dt_of`]:
/// the same steps on every backend). The timed interval is one `advance` of the driver (one stepper call
/// of all the steps) and a `diagnostics` read-back.
/// `warp`: the SIMT width of the work model (`bench::model`), computed where
/// the stepper has one.
pub fn bench_stepper(
    scene: &BenchScene,
    stepper: &mut dyn Benchable,
    steps: u32,
    warmup: u32,
    warp: usize,
) -> Result<BenchRow, BenchError> {
    let err = |source| BenchError::Solver {
        scene: scene.label.clone(),
        source,
    };
    let run_err = |source| BenchError::Run {
        scene: scene.label.clone(),
        source,
    };
    let sc = Scene::new(&scene.case);
    let state = crate::setup::try_build(&scene.case).map_err(|e| BenchError::Build {
        scene: scene.label.clone(),
        message: e.to_string(),
    })?;
    let n = state.len();
    let work_model = match stepper.work_search() {
        Some(search) => Some(
            model::work_model(&sc, &state, search, warp).map_err(|message| BenchError::Build {
                scene: scene.label.clone(),
                message,
            })?,
        ),
        None => None,
    };
    let opts = RunOptions {
        dt: DtRule::Fixed(sc.at_rest_dt_of(&state)),
        ..Default::default()
    };
    let mut run = Run::start(&sc, stepper, &opts, Start::Fresh(state)).map_err(run_err)?;
    if warmup > 0 {
        run.advance(warmup.into()).map_err(run_err)?;
        run.stepper().diagnostics().map_err(err)?;
    }
    let before = run.stepper().pass_seconds();
    let counts0 = run.stepper().device_counts();
    let cpu0 = process_cpu_seconds();
    let t0 = Instant::now();
    run.advance(steps.into()).map_err(run_err)?;
    run.stepper().diagnostics().map_err(err)?;
    let wall = t0.elapsed().as_secs_f64().max(1e-12);
    let counts = match (counts0, run.stepper().device_counts()) {
        (Some(a), Some(b)) => Some(b.since(a)),
        _ => None,
    };
    let cpu = match (cpu0, process_cpu_seconds()) {
        (Some(a), Some(b)) if b >= a => Some(b - a),
        _ => None,
    };
    let after = run.stepper().pass_seconds();

    let steps_f = steps.max(1) as f64;
    let profiled = if after.is_empty() {
        let controls: Vec<StepControl> = run.controls(steps.clamp(1, 10).into());
        run.stepper().profile(&controls)
    } else {
        None
    };
    let stepper = run.stepper();
    let mut passes: Vec<PassTime> = after
        .iter()
        .map(|(name, t)| {
            let t0 = before
                .iter()
                .find(|(b, _)| b == name)
                .map_or(0.0, |(_, t)| *t);
            PassTime {
                name: name.clone(),
                seconds_per_step: (t - t0) / steps_f,
                fraction: 0.0,
            }
        })
        .collect();
    if let Some(p) = &profiled {
        passes = p
            .iter()
            .map(|(name, t)| PassTime {
                name: name.clone(),
                seconds_per_step: *t,
                fraction: 0.0,
            })
            .collect();
    }
    let total: f64 = passes.iter().map(|p| p.seconds_per_step).sum();
    for p in &mut passes {
        p.fraction = if total > 0.0 {
            p.seconds_per_step / total
        } else {
            0.0
        };
    }
    let pairs = stepper.pair_counts();
    let info = stepper.info();
    let per_step = wall / steps_f;
    // The blocking read-backs per step of the timed steps as counted; without
    // a count, one per 100 steps (a submission ending at each reordering).
    let readbacks = counts.map_or((steps_f / 100.0).ceil().max(1.0), |c| {
        c.blocking_readbacks as f64
    }) / steps_f;
    let predictions = work_model
        .iter()
        .flat_map(|m| {
            predict::DEVICES
                .iter()
                .map(move |d| predict::predict(m, d, readbacks))
        })
        .collect();
    Ok(BenchRow {
        backend: info.backend,
        adapter: info.adapter,
        scene: scene.label.clone(),
        dims: scene.dims,
        particles: n,
        steps,
        warmup_steps: warmup,
        round: 0,
        wall_seconds: wall,
        seconds_per_step: per_step,
        particle_steps_per_second: n as f64 / per_step,
        ns_per_particle_step: per_step / n.max(1) as f64 * 1e9,
        cpu_seconds_per_step: cpu.map(|c| c / steps_f),
        mean_neighbours: pairs.map(|(_, kept)| kept as f64 / n.max(1) as f64),
        candidates_per_particle: pairs.map(|(cand, _)| cand as f64 / n.max(1) as f64),
        passes,
        pass_timer: stepper.pass_timer().to_string(),
        passes_per_step: stepper.passes_per_step(),
        bytes_per_particle_step: stepper.bytes_per_particle_step(),
        work_model,
        predictions,
        gpu_submissions: counts.map(|c| c.submissions),
        gpu_blocking_readbacks: counts.map(|c| c.blocking_readbacks),
    })
}

/// Bench each scene on a fresh stepper from `make` (any backend: the GPU path
/// passes a closure that builds its stepper on a shared context). `steps`: timed
/// steps per scene (`None`: [`default_steps`]); one warm-up step comes first.
/// `on_row` sees each row as it is measured.
pub fn bench_with<'a>(
    scenes: &[BenchScene],
    steps: Option<u32>,
    warp: usize,
    mut make: impl FnMut(&Scene) -> Result<Box<dyn Benchable + 'a>, crate::state::SolverError>,
    mut on_row: impl FnMut(&BenchRow),
) -> Result<Vec<BenchRow>, BenchError> {
    let mut rows = Vec::new();
    for s in scenes {
        let sc = Scene::new(&s.case);
        let n = crate::setup::particle_count(&s.case) as usize;
        let mut stepper = make(&sc).map_err(|source| BenchError::Solver {
            scene: s.label.clone(),
            source,
        })?;
        let row = bench_stepper(
            s,
            stepper.as_mut(),
            steps.unwrap_or_else(|| default_steps(n)),
            1,
            warp,
        )?;
        on_row(&row);
        rows.push(row);
    }
    Ok(rows)
}

/// Bench the CPU reference stepper on each scene (see [`bench_with`]).
pub fn bench_cpu(
    scenes: &[BenchScene],
    steps: Option<u32>,
    on_row: impl FnMut(&BenchRow),
) -> Result<Vec<BenchRow>, BenchError> {
    bench_with(
        scenes,
        steps,
        32,
        |sc| Ok(Box::new(CpuStepper::new(sc)) as Box<dyn Benchable>),
        on_row,
    )
}

/// Step-time ratios between consecutive sizes of each (backend, dimension).
pub fn scaling(rows: &[BenchRow]) -> Vec<ScalingStep> {
    let mut out = Vec::new();
    for (k, b) in rows.iter().enumerate() {
        // The next larger row of the same backend and dimension.
        let next = rows[k + 1..]
            .iter()
            .filter(|r| r.backend == b.backend && r.dims == b.dims && r.particles > b.particles)
            .min_by_key(|r| r.particles);
        if let Some(a) = next {
            let pr = a.particles as f64 / b.particles as f64;
            let tr = a.seconds_per_step / b.seconds_per_step;
            let cr = match (a.cpu_seconds_per_step, b.cpu_seconds_per_step) {
                (Some(x), Some(y)) if y > 0.0 => Some(x / y),
                _ => None,
            };
            out.push(ScalingStep {
                backend: b.backend.clone(),
                dims: b.dims,
                from: b.scene.clone(),
                to: a.scene.clone(),
                particle_ratio: pr,
                step_time_ratio: tr,
                exponent: tr.ln() / pr.ln(),
                cpu_time_ratio: cr,
                cpu_exponent: cr.map(|c| c.ln() / pr.ln()),
            });
        }
    }
    out
}

/// Assemble the report of a set of rows (all rounds); the scaling is taken
/// between the median rounds ([`median_rows`]).
pub fn report(rows: Vec<BenchRow>) -> BenchReport {
    let scaling = scaling(&median_rows(&rows));
    BenchReport {
        date: utc_date(),
        machine: machine_name(),
        threads: rayon::current_num_threads(),
        rows,
        scaling,
        microstructure: Vec::new(),
        features: Vec::new(),
    }
}

/// One row per (backend, scene), in first-seen order: the round with the median
/// wall time per step (the lower middle one of an even count). With one round
/// this is `rows` itself.
pub fn median_rows(rows: &[BenchRow]) -> Vec<BenchRow> {
    let mut out: Vec<BenchRow> = Vec::new();
    for r in rows {
        if out
            .iter()
            .any(|o| o.backend == r.backend && o.scene == r.scene)
        {
            continue;
        }
        let mut same: Vec<&BenchRow> = rows
            .iter()
            .filter(|o| o.backend == r.backend && o.scene == r.scene)
            .collect();
        same.sort_by(|a, b| a.seconds_per_step.total_cmp(&b.seconds_per_step));
        out.push(same[(same.len() - 1) / 2].clone());
    }
    out
}

/// A CPU row of `n` particles at `t` s per step (wall and CPU), for tests.
#[cfg(test)]
pub(crate) fn test_row(scene: &str, n: usize, t: f64) -> BenchRow {
    BenchRow {
        backend: "cpu".into(),
        adapter: String::new(),
        scene: scene.into(),
        dims: 2,
        particles: n,
        steps: 1,
        warmup_steps: 0,
        round: 0,
        wall_seconds: t,
        seconds_per_step: t,
        particle_steps_per_second: n as f64 / t,
        ns_per_particle_step: t / n.max(1) as f64 * 1e9,
        cpu_seconds_per_step: Some(t),
        mean_neighbours: None,
        candidates_per_particle: None,
        passes: vec![],
        pass_timer: "host timers".into(),
        passes_per_step: None,
        bytes_per_particle_step: None,
        work_model: None,
        predictions: Vec::new(),
        gpu_submissions: None,
        gpu_blocking_readbacks: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every scene of the ladder is a valid case, and the sizes grow within
    /// each dimension (the scaling table needs that).
    #[test]
    fn ladder_is_valid_and_grows() {
        let all = scenes(None).expect("valid bench cases");
        assert_eq!(all.len(), 6);
        for d in [2, 3] {
            let n: Vec<f64> = all
                .iter()
                .filter(|s| s.dims == d)
                .map(|s| s.case.particles.spacing)
                .collect();
            assert!(n.windows(2).all(|w| w[1] < w[0]), "spacings refine");
        }
    }

    /// A tiny bench run of the CPU stepper gives finite, positive numbers, work
    /// counts and pass times (no timing assertions: only that they exist).
    #[test]
    fn bench_row_is_complete() {
        let json = bench_case_json("tiny", 2, 2.0e-3);
        let case = Case::from_json(&json, &[]).expect("valid");
        let scene = BenchScene {
            label: "tiny".into(),
            dims: 2,
            case,
        };
        let mut cpu = CpuStepper::new(&Scene::new(&scene.case));
        let row = bench_stepper(&scene, &mut cpu, 3, 1, 32).expect("bench");
        assert!(row.particles > 0 && row.particle_steps_per_second > 0.0);
        assert!(row.mean_neighbours.is_some_and(|m| m > 1.0));
        assert!(row.candidates_per_particle >= row.mean_neighbours);
        assert!(row.passes.iter().any(|p| p.name == "momentum"));
        let fsum: f64 = row.passes.iter().map(|p| p.fraction).sum();
        assert!((fsum - 1.0).abs() < 1e-9);
    }

    /// The exponent of the scaling is 1 for a linear cost and 2 for a quadratic.
    #[test]
    fn scaling_exponent() {
        let row = |n: usize, t: f64| test_row(&format!("n{n}"), n, t);
        let s = scaling(&[row(100, 1.0), row(400, 4.0), row(1600, 64.0)]);
        assert_eq!(s.len(), 2);
        assert!((s[0].exponent - 1.0).abs() < 1e-12);
        assert!((s[1].exponent - 2.0).abs() < 1e-12);
        assert!(s[1].cpu_exponent.is_some_and(|e| (e - 2.0).abs() < 1e-12));
    }

    /// The median round is picked per (backend, scene), first-seen order kept.
    #[test]
    fn median_rows_pick_the_middle_round() {
        let mk = |scene: &str, round: u32, t: f64| {
            let mut r = test_row(scene, 100, t);
            r.round = round;
            r
        };
        let rows = vec![
            mk("a", 0, 3.0),
            mk("b", 0, 1.0),
            mk("a", 1, 1.0),
            mk("b", 1, 5.0),
            mk("a", 2, 2.0),
            mk("b", 2, 4.0),
            mk("a", 3, 9.0),
        ];
        let m = median_rows(&rows);
        assert_eq!(m.len(), 2);
        assert_eq!((m[0].scene.as_str(), m[0].round), ("a", 2));
        assert_eq!((m[1].scene.as_str(), m[1].round), ("b", 2));
    }

    #[test]
    fn date_format() {
        let d = utc_date();
        assert_eq!(d.len(), 10);
        assert!(d.starts_with("20"));
    }
}
