//! The elastic benchmarks, each measured on any [`Stepper`] and compared with its
//! analytic value (the elastic validation and the convergence study): the
//! longitudinal wave speed, the elastic modulus, the Brazilian-disc centre
//! stress (Hondros) and the period of the oscillating plate of Gray, Monaghan &
//! Swift (2001). The validation tests
//! (tests/validation_elastic.rs, tests/gpu_validation.rs) and
//! `rocksph study convergence` share these measurements.

use crate::case::{Case, Dimension, Geometry, Loading};
use crate::driver::{run_from, DtRule, Run, RunOptions, RunResult, Start};
use crate::state::{Group, ParticleState, Scene, SolverError, Stepper};
use anyhow::{bail, Context, Result};
use std::time::Instant;

/// Makes the stepper under test for a scene.
pub type Make<'a> = &'a dyn Fn(&Scene) -> std::result::Result<Box<dyn Stepper>, SolverError>;

/// Which benchmark a case is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Benchmark {
    /// Longitudinal wave speed against `c = sqrt((K + 4G/3)/ρ)`.
    Wave,
    /// Apparent modulus against E (plane stress, 3-D) or E/(1−ν²) (plane strain).
    Modulus,
    /// Disc centre σ_xx against Hondros' value.
    Hondros,
    /// Period of the clamped plate's first mode against thin-plate theory.
    Plate,
}

impl std::str::FromStr for Benchmark {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "wave" => Ok(Benchmark::Wave),
            "modulus" => Ok(Benchmark::Modulus),
            "hondros" => Ok(Benchmark::Hondros),
            "plate" => Ok(Benchmark::Plate),
            o => Err(format!(
                "unknown benchmark '{o}': use wave, modulus, hondros or plate"
            )),
        }
    }
}

impl Benchmark {
    pub fn name(self) -> &'static str {
        match self {
            Benchmark::Wave => "wave",
            Benchmark::Modulus => "modulus",
            Benchmark::Hondros => "hondros",
            Benchmark::Plate => "plate",
        }
    }

    /// The measured quantity and its unit.
    pub fn quantity(self) -> (&'static str, &'static str) {
        match self {
            Benchmark::Wave => ("wave_speed", "m/s"),
            Benchmark::Modulus => ("modulus", "Pa"),
            Benchmark::Hondros => ("centre_sxx", "Pa"),
            Benchmark::Plate => ("period", "s"),
        }
    }

    /// The benchmark a case is, from its loading and geometry: a clamped box is
    /// the plate, a diametral disc Hondros, platens with no ramp the wave, platens
    /// with a ramp the modulus; `None` unless `material.model` is elastic (the
    /// analytic values are elastic ones).
    pub fn infer(case: &Case) -> Option<Benchmark> {
        if case.material.model != crate::case::MaterialModel::Elastic {
            return None;
        }
        match (&case.loading, &case.geometry) {
            (Loading::Clamped { .. }, _) => Some(Benchmark::Plate),
            (Loading::Diametral { .. }, Geometry::Disc { .. }) => Some(Benchmark::Hondros),
            (Loading::Platens { ramp_time, .. }, Geometry::Box { .. }) => {
                Some(if *ramp_time > 0.0 {
                    Benchmark::Modulus
                } else {
                    Benchmark::Wave
                })
            }
            _ => None,
        }
    }
}

/// One benchmark run: the measured and analytic values and what it cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurement {
    pub value: f64,
    pub analytic: f64,
    /// Wall time of the run (upload to the last download; the stepper's creation,
    /// e.g. GPU pipeline compilation, excluded), s.
    pub wall_seconds: f64,
    pub particles: usize,
    pub steps: u64,
}

impl Measurement {
    /// Relative error `|value / analytic − 1|`.
    pub fn error(&self) -> f64 {
        (self.value / self.analytic - 1.0).abs()
    }
}

/// Run benchmark `b` of `case` on a stepper from `make`.
pub fn measure(b: Benchmark, make: Make, case: &Case) -> Result<Measurement> {
    match b {
        Benchmark::Wave => {
            let w = wave(make, case)?;
            Ok(Measurement {
                value: w.speed,
                analytic: Scene::new(case).materials[0].sound_speed,
                ..w.cost
            })
        }
        Benchmark::Modulus => {
            let m = modulus(make, case)?;
            Ok(Measurement {
                value: m.modulus,
                analytic: analytic_modulus(case),
                ..m.cost
            })
        }
        Benchmark::Hondros => {
            let d = disc_centre(make, case)?;
            Ok(Measurement {
                value: d.sxx,
                analytic: d.hondros_sxx,
                ..d.cost
            })
        }
        Benchmark::Plate => {
            let p = plate(make, case)?;
            Ok(Measurement {
                value: p.period,
                analytic: p.analytic_period,
                ..p.cost
            })
        }
    }
}

/// The modulus a platen compression of a free-sided block measures: E in plane
/// stress and 3-D, E/(1−ν²) in plane strain (MODEL.md 4).
pub fn analytic_modulus(case: &Case) -> f64 {
    let m = case.material_properties();
    match case.dimension {
        Dimension::PlaneStrain => m.youngs_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio),
        _ => m.youngs_modulus,
    }
}

/// A measurement with no values yet, costed from its start time and result.
fn cost(start: Instant, particles: usize, steps: u64) -> Measurement {
    Measurement {
        value: f64::NAN,
        analytic: f64::NAN,
        wall_seconds: start.elapsed().as_secs_f64(),
        particles,
        steps,
    }
}

fn run_with(make: Make, case: &Case) -> Result<(RunResult, Measurement)> {
    let scene = Scene::new(case);
    let state = crate::setup::try_build(case).map_err(anyhow::Error::msg)?;
    let mut st = make(&scene).context("creating the stepper")?;
    let start = Instant::now();
    let r = run_from(&scene, state, st.as_mut(), &RunOptions::default())?;
    let c = cost(start, r.final_state.len(), r.summary.steps);
    Ok((r, c))
}

/// Run `stepper` from `state` through the driver at the fixed at-rest Δt
/// ([`Scene::at_rest_dt_of`] the state), `every` steps per chunk, until t ≥ `end`; after each
/// chunk `sample(t, stepper)` observes it. The benchmark's `end` is its stop: the
/// case's end time is lifted so that the last chunk runs whole. Returns the
/// number of steps.
fn march(
    scene: &Scene,
    stepper: &mut dyn Stepper,
    state: ParticleState,
    end: f64,
    every: u64,
    mut sample: impl FnMut(f64, &mut dyn Stepper) -> Result<()>,
) -> Result<u64> {
    let mut scene = scene.clone();
    scene.case.run.end_time = Some(f64::INFINITY);
    let opts = RunOptions {
        dt: DtRule::Fixed(scene.at_rest_dt_of(&state)),
        ..Default::default()
    };
    let mut run = Run::start(&scene, stepper, &opts, Start::Fresh(state))?;
    while run.time() < end {
        run.advance(every.max(1))?;
        let t = run.time();
        sample(t, run.stepper())?;
    }
    Ok(run.steps())
}

/// Measured wave speed and first platen stress.
pub struct Wave {
    pub speed: f64,
    pub first_stress: f64,
    pub cost: Measurement,
}

/// Run the wave scene (platens starting at once at v0): time the middle of the
/// front (axial particle speed crossing v0/2) at every lattice row on the centre
/// line from L/8 to 3L/8 below the top face, and average `stress_avg` over
/// t ∈ [0.3, 0.8] L/c, before the opposite front arrives at t = L/c. The speed
/// is the inverse least-squares slope of crossing time against depth (timing the
/// front's middle cancels its smearing over a few h to first order; the fit over
/// all rows averages the lattice's row-to-row scatter). The deepest probe stays
/// L/4 ahead of the front coming from the bottom platen, which by then is at
/// 5L/8: a probe near the centre (an earlier version used L/2 − 4 dx) sees that
/// front's precursor, which slows the measured crossing more the finer the
/// lattice, so the error grew under refinement.
pub fn wave(make: Make, case: &Case) -> Result<Wave> {
    let scene = Scene::new(case);
    let mut boxed = make(&scene).context("creating the stepper")?;
    let stepper = boxed.as_mut();
    let state = crate::setup::try_build(case).map_err(anyhow::Error::msg)?;
    let dx = scene.dx;
    let l = scene.specimen_length;
    let v0 = case.loading.v0();
    let c_l = scene.materials[0].sound_speed;
    let ax = scene.load_axis;
    let top = l / 2.0;
    // Probes: the specimen particles of one lattice row within 2 dx of the centre
    // line, for every row between the depths L/8 and 3L/8.
    let mut depths: Vec<f64> = Vec::new();
    let mut probes: Vec<Vec<usize>> = Vec::new();
    for i in 0..state.len() {
        let x = state.x0[i];
        let d = top - x[ax];
        if state.group[i] != Group::Specimen || x[0].abs() >= 2.0 * dx {
            continue;
        }
        if !(l / 8.0..=3.0 * l / 8.0).contains(&d) {
            continue;
        }
        match depths.iter().position(|&e| (e - d).abs() < 0.49 * dx) {
            Some(k) => probes[k].push(i),
            None => {
                depths.push(d);
                probes.push(vec![i]);
            }
        }
    }
    if depths.len() < 2 {
        bail!(
            "the wave scene has {} lattice rows between L/8 and 3L/8 below the top face;              at least 2 are needed (refine particles.spacing)",
            depths.len()
        );
    }
    let start = Instant::now();
    let dt = scene.at_rest_dt_of(&state);
    let mut crossing = vec![f64::NAN; depths.len()];
    let mut prev = vec![0.0f64; depths.len()];
    let (mut s_sum, mut s_n) = (0.0, 0.0);
    let particles = state.len();
    let steps = march(&scene, stepper, state, 0.9 * l / c_l, 1, |t, st| {
        let s = st.download()?;
        for k in 0..depths.len() {
            let v = -mean_of(&probes[k], |i| s.v[i][ax]);
            if crossing[k].is_nan() && v >= 0.5 * v0 {
                // Linear interpolation of the crossing time within the step.
                crossing[k] = t - dt * (v - 0.5 * v0) / (v - prev[k]);
            }
            prev[k] = v;
        }
        if t > 0.3 * l / c_l && t < 0.8 * l / c_l {
            let d = st.diagnostics()?;
            s_sum += 0.5 * (d.force_top[ax] - d.force_bottom[ax]) / scene.cross_section;
            s_n += 1.0;
        }
        Ok(())
    })?;
    if let Some(k) = crossing.iter().position(|c| c.is_nan()) {
        bail!(
            "the wave front never reached the probe {:.3e} m below the top face",
            depths[k]
        );
    }
    Ok(Wave {
        speed: 1.0 / slope(&depths, &crossing),
        first_stress: s_sum / s_n,
        cost: cost(start, particles, steps),
    })
}

/// Specimen particles whose reference position satisfies `keep`.
fn select(s: &ParticleState, keep: impl Fn(&[f64; 3]) -> bool) -> Vec<usize> {
    (0..s.len())
        .filter(|&i| s.group[i] == Group::Specimen && keep(&s.x0[i]))
        .collect()
}

fn mean_of(sel: &[usize], f: impl Fn(usize) -> f64) -> f64 {
    sel.iter().map(|&i| f(i)).sum::<f64>() / sel.len() as f64
}

/// Least-squares slope of y against x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Measured apparent modulus and strain ratio.
pub struct Modulus {
    pub modulus: f64,
    pub strain_ratio: f64,
    pub cost: Measurement,
}

/// Apparent modulus (slope of `stress_avg` against `strain` after 2.4 ramp
/// times) and lateral-to-axial strain ratio (from the mean lateral displacement
/// of the outermost columns in the middle half of the height) of a slow platen
/// compression of a free-sided box.
pub fn modulus(make: Make, case: &Case) -> Result<Modulus> {
    let Geometry::Box { size } = &case.geometry else {
        bail!("the modulus benchmark needs a box");
    };
    let (r, cost) = run_with(make, case)?;
    let scene = Scene::new(case);
    let t_fit = 2.4 * case.loading.ramp_time();
    let h: Vec<_> = r.history.iter().filter(|h| h.time > t_fit).collect();
    if h.len() < 2 {
        bail!("the modulus run ends before 2.4 ramp times: nothing to fit");
    }
    let e = slope(
        &h.iter().map(|h| h.strain).collect::<Vec<_>>(),
        &h.iter().map(|h| h.stress_avg).collect::<Vec<_>>(),
    );
    let s = &r.final_state;
    let ax = scene.load_axis;
    let half_w = 0.5 * size[0];
    let mid = 0.25 * scene.specimen_length;
    let mean_dx = |side: f64| {
        let sel = select(s, |x| x[ax].abs() < mid && side * x[0] > half_w - scene.dx);
        mean_of(&sel, |i| s.x[i][0] - s.x0[i][0])
    };
    let lateral = (mean_dx(1.0) - mean_dx(-1.0)) / (2.0 * half_w - scene.dx);
    let last = r.history.last().context("empty history")?;
    Ok(Modulus {
        modulus: e,
        strain_ratio: lateral / last.strain,
        cost,
    })
}

/// Measured disc centre stress, the platen force P and Hondros' values for it.
pub struct DiscCentre {
    /// Mean of the two loaded arcs' forces at the end, N.
    pub force: f64,
    pub sxx: f64,
    pub syy: f64,
    /// Hondros: `σ_xx = 2P/(πDt) (sin 2α/α − 1)` (tension), 2α the loaded arc.
    pub hondros_sxx: f64,
    /// Hondros: `σ_yy = −2P/(πDt) (sin 2α/α + 1)`.
    pub hondros_syy: f64,
    pub cost: Measurement,
}

/// Hondros' stresses on the loaded diameter of a disc loaded by a uniform
/// pressure over two opposite arcs of 2α (Hondros 1959; MODEL.md 8), at
/// ρ = r/R from the centre along the load axis, each over the nominal stress
/// 2P/(πDt) (P the force on one arc):
///
/// `σ_xx = (1/α) [ (1 − ρ²) sin 2α / (1 − 2ρ² cos 2α + ρ⁴) − atan((1 + ρ²)/(1 − ρ²) tan α) ]`,
/// `σ_yy = −(1/α) [ (1 − ρ²) sin 2α / (1 − 2ρ² cos 2α + ρ⁴) + atan((1 + ρ²)/(1 − ρ²) tan α) ]`,
///
/// tension positive, x across the load, y along it. At the centre they are
/// sin 2α/α ∓ 1; as α → 0 they tend to the point-load values 1 and
/// −(3 + ρ²)/(1 − ρ²). Returns `(σ_xx, σ_yy)` over the nominal stress, for
/// |ρ| < 1.
pub fn hondros_loaded_diameter(rho: f64, alpha: f64) -> (f64, f64) {
    let r2 = rho * rho;
    let first = (1.0 - r2) * (2.0 * alpha).sin() / (1.0 - 2.0 * r2 * (2.0 * alpha).cos() + r2 * r2);
    let second = ((1.0 + r2) / (1.0 - r2) * alpha.tan()).atan();
    ((first - second) / alpha, -(first + second) / alpha)
}

/// An elastic Brazilian disc run to its end time: the final state, the run's
/// cost and what Hondros' solution needs.
struct DiscRun {
    result: RunResult,
    cost: Measurement,
    /// Mean of the two loaded arcs' forces in the last history row, N.
    force: f64,
    /// 2P/(πDt), Pa.
    nominal: f64,
    /// Half the loaded arc, rad.
    alpha: f64,
    diameter: f64,
}

fn disc_run(make: Make, case: &Case) -> Result<DiscRun> {
    let (Geometry::Disc { diameter }, Loading::Diametral { arc_degrees, .. }) =
        (&case.geometry, &case.loading)
    else {
        bail!("the Hondros benchmark needs a diametrally loaded disc");
    };
    let (result, cost) = run_with(make, case)?;
    let last = result.history.last().context("empty history")?;
    let force = 0.5 * (last.force_top + last.force_bottom);
    Ok(DiscRun {
        force,
        nominal: 2.0 * force / (std::f64::consts::PI * diameter * case.thickness),
        alpha: 0.5 * arc_degrees.to_radians(),
        diameter: *diameter,
        result,
        cost,
    })
}

/// Centre stress of an elastic Brazilian disc at the end of its run, against
/// Hondros' solution for a load spread over arcs of 2α (Hondros 1959; MODEL.md 8;
/// for 2α = 10°, σ_xx = 0.990 · 2P/(πDt) and σ_yy/σ_xx = −3.020), with P the
/// measured arc force at the same time.
pub fn disc_centre(make: Make, case: &Case) -> Result<DiscCentre> {
    let d = disc_run(make, case)?;
    let s = &d.result.final_state;
    let i = (0..s.len())
        .min_by(|&a, &b| {
            let ra = s.x0[a][0].hypot(s.x0[a][1]);
            let rb = s.x0[b][0].hypot(s.x0[b][1]);
            ra.total_cmp(&rb)
        })
        .context("no particles")?;
    let st = s.stress(i);
    let (hxx, hyy) = hondros_loaded_diameter(0.0, d.alpha);
    Ok(DiscCentre {
        force: d.force,
        sxx: st[0],
        syy: st[1],
        hondros_sxx: d.nominal * hxx,
        hondros_syy: d.nominal * hyy,
        cost: d.cost,
    })
}

/// One particle on the loaded diameter: where it started and its stresses
/// beside Hondros' at the same place, Pa.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfilePoint {
    /// Initial position along the load axis, m (x0 within half a spacing of the axis).
    pub y: f64,
    /// y / R.
    pub rho: f64,
    pub sxx: f64,
    pub syy: f64,
    pub hondros_sxx: f64,
    pub hondros_syy: f64,
    /// The particle is on a loaded arc (its motion prescribed).
    pub loaded: bool,
}

/// σ_xx and σ_yy along the loaded diameter of an elastic disc against Hondros.
pub struct DiameterProfile {
    /// Mean arc force P at the end, N.
    pub force: f64,
    /// 2P/(πDt), Pa.
    pub nominal: f64,
    /// Loaded arc 2α, degrees.
    pub arc_degrees: f64,
    pub diameter: f64,
    /// The particles of the column through the centre, by y.
    pub points: Vec<ProfilePoint>,
    /// Particles of the whole disc with D > 0 at the end: Hondros' solution is
    /// elastic, so a profile with damage is not a comparison.
    pub damaged: usize,
    pub cost: Measurement,
}

impl DiameterProfile {
    /// Root-mean-square differences of σ_xx and σ_yy from Hondros over the
    /// specimen particles with |ρ| ≤ `rho_max`, each over the nominal stress,
    /// and the number of particles they cover.
    pub fn rms_over_nominal(&self, rho_max: f64) -> (f64, f64, usize) {
        let pts: Vec<&ProfilePoint> = self
            .points
            .iter()
            .filter(|p| !p.loaded && p.rho.abs() <= rho_max)
            .collect();
        let n = pts.len().max(1) as f64;
        let rms = |f: &dyn Fn(&ProfilePoint) -> f64| {
            (pts.iter().map(|p| f(p).powi(2)).sum::<f64>() / n).sqrt() / self.nominal.abs()
        };
        (
            rms(&|p| p.sxx - p.hondros_sxx),
            rms(&|p| p.syy - p.hondros_syy),
            pts.len(),
        )
    }
}

/// Run the elastic disc and take σ_xx, σ_yy of the particles that start within
/// half a spacing of the loaded diameter (x0 ≈ 0), with Hondros' values at
/// their ρ = y0/R for the measured force (Hondros 1959, [`hondros_loaded_diameter`]).
pub fn diameter_profile(make: Make, case: &Case) -> Result<DiameterProfile> {
    let d = disc_run(make, case)?;
    let s = &d.result.final_state;
    let radius = 0.5 * d.diameter;
    let half = 0.5 * case.particles.spacing * (1.0 + 1e-6);
    let mut points: Vec<ProfilePoint> = (0..s.len())
        .filter(|&i| s.x0[i][0].abs() <= half && s.x0[i][1].abs() < radius)
        .map(|i| {
            let st = s.stress(i);
            let rho = s.x0[i][1] / radius;
            let (hxx, hyy) = hondros_loaded_diameter(rho, d.alpha);
            ProfilePoint {
                y: s.x0[i][1],
                rho,
                sxx: st[0],
                syy: st[1],
                hondros_sxx: d.nominal * hxx,
                hondros_syy: d.nominal * hyy,
                loaded: s.group[i].is_prescribed(),
            }
        })
        .collect();
    if points.is_empty() {
        bail!("no particle starts within half a spacing of the loaded diameter");
    }
    points.sort_by(|a, b| a.y.total_cmp(&b.y));
    Ok(DiameterProfile {
        force: d.force,
        nominal: d.nominal,
        arc_degrees: (2.0 * d.alpha).to_degrees(),
        diameter: d.diameter,
        points,
        damaged: s.damage.iter().filter(|&&x| x > 0.0).count(),
        cost: d.cost,
    })
}

/// Measured and analytic period of the oscillating plate.
pub struct Plate {
    pub period: f64,
    pub analytic_period: f64,
    /// Largest transverse displacement of the tip over the run, m.
    pub tip_amplitude: f64,
    pub cost: Measurement,
}

/// First-mode angular frequency of a clamped-free plate of free length L and
/// thickness H (thin-plate bending, plane strain across the width):
/// `ω² = E H² k⁴ / (12 ρ (1 − ν²))` with `k = kl / L` (Gray, Monaghan & Swift
/// 2001, the oscillating plate; Euler-Bernoulli with the plate modulus).
pub fn plate_omega(e: f64, nu: f64, rho: f64, h: f64, l: f64, kl: f64) -> f64 {
    let k = kl / l;
    (e * h * h * k.powi(4) / (12.0 * rho * (1.0 - nu * nu))).sqrt()
}

/// The oscillating plate (Gray, Monaghan & Swift 2001): a box clamped at its −x
/// end (`loading.kind = "clamped"`), started with the first mode's velocity
/// (`initial.mode`), run at the fixed Δt = cfl h/c to `run.end_time`. The tip's
/// transverse displacement (mean over the free end's column) is sampled about
/// 100 times per analytic period; its zero crossings after t = 0 (linearly
/// interpolated) are half a period apart, and the period is twice their mean
/// spacing (at least two crossings, so the end time must exceed one period).
pub fn plate(make: Make, case: &Case) -> Result<Plate> {
    let (
        Some((_, free)),
        Geometry::Box { size },
        Some(crate::case::InitialMode::Cantilever { kl, .. }),
    ) = (case.clamp(), &case.geometry, &case.initial.mode)
    else {
        bail!("the plate benchmark needs a clamped box with initial.mode = cantilever");
    };
    let scene = Scene::new(case);
    let m = &scene.materials[0];
    let thickness = size[scene.load_axis];
    let omega = plate_omega(
        m.youngs_modulus,
        m.poisson_ratio,
        m.density,
        thickness,
        free,
        *kl,
    );
    let analytic_period = 2.0 * std::f64::consts::PI / omega;
    let state = crate::setup::try_build(case).map_err(anyhow::Error::msg)?;
    let tip_x = 0.5 * size[0] - scene.dx;
    let tip = select(&state, |x| x[0] > tip_x);
    if tip.is_empty() {
        bail!("the plate has no particles at its free end");
    }
    let mut boxed = make(&scene).context("creating the stepper")?;
    let stepper = boxed.as_mut();
    let start = Instant::now();
    let dt = scene.at_rest_dt_of(&state);
    let every = ((analytic_period / 100.0 / dt).floor() as u64).max(1);
    let ax = scene.load_axis;
    let (mut prev, mut prev_t) = (0.0f64, 0.0f64);
    let mut crossings = Vec::new();
    let mut amplitude = 0.0f64;
    let particles = state.len();
    let steps = march(&scene, stepper, state, case.end_time(), every, |t, st| {
        let s = st.download()?;
        let y = mean_of(&tip, |i| s.x[i][ax] - s.x0[i][ax]);
        if !y.is_finite() {
            bail!("the plate's tip displacement is not finite at t = {t:.4e} s");
        }
        amplitude = amplitude.max(y.abs());
        if prev != 0.0 && y.signum() != prev.signum() {
            crossings.push(prev_t + (t - prev_t) * prev / (prev - y));
        }
        (prev, prev_t) = (y, t);
        Ok(())
    })?;
    if crossings.len() < 2 {
        bail!(
            "the plate's tip crossed zero {} times by run.end_time = {} s; run it past one period (analytic {analytic_period:.4e} s)",
            crossings.len(),
            case.end_time()
        );
    }
    let n = crossings.len();
    let period = 2.0 * (crossings[n - 1] - crossings[0]) / (n - 1) as f64;
    Ok(Plate {
        period,
        analytic_period,
        tip_amplitude: amplitude,
        cost: cost(start, particles, steps),
    })
}

#[cfg(test)]
mod tests {
    use super::hondros_loaded_diameter;

    /// Hondros' loaded-diameter stresses: at the centre the MODEL.md 8 values for
    /// 2α = 10° (σ_xx = 0.990 and σ_yy/σ_xx = −3.020, to their digits); under the
    /// arc (ρ → 1) both tend to −p, the arc pressure p = P/(αDt), i.e. −π/(2α)
    /// over 2P/(πDt); and for a narrow arc they tend to the point-load solution
    /// (σ_xx = 1, σ_yy = −(3 + ρ²)/(1 − ρ²); Timoshenko & Goodier's diametral
    /// compression of a disc) away from the load.
    #[test]
    fn hondros_loaded_diameter_limits() {
        let alpha = 5f64.to_radians();
        let (sxx, syy) = hondros_loaded_diameter(0.0, alpha);
        assert!((sxx - 0.990).abs() < 5e-4, "{sxx}");
        assert!((syy / sxx + 3.020).abs() < 5e-4, "{}", syy / sxx);
        let (sxx, syy) = hondros_loaded_diameter(1.0 - 1e-9, alpha);
        let p = -std::f64::consts::FRAC_PI_2 / alpha;
        assert!(
            (sxx / p - 1.0).abs() < 1e-6 && (syy / p - 1.0).abs() < 1e-6,
            "{sxx} {syy} {p}"
        );
        let narrow = 1e-5;
        for rho in [0.0, 0.3, 0.6, 0.9] {
            let (sxx, syy) = hondros_loaded_diameter(rho, narrow);
            let point = -(3.0 + rho * rho) / (1.0 - rho * rho);
            assert!((sxx - 1.0).abs() < 1e-6, "ρ {rho}: {sxx}");
            assert!(
                (syy / point - 1.0).abs() < 1e-6,
                "ρ {rho}: {syy} against {point}"
            );
        }
    }
}
