//! How the particles of a damage run fail: through the tension branch (MODEL.md 5.5:
//! `σm > pT (1 − D)`; the cutoff sets `D = 1` at once, the tension softening of
//! `material.tensile_failure = "softening"` reaches it gradually; either way with
//! no plastic strain in the failing step) or through the shear return
//! (MODEL.md 5.3: `D` grows by `Δεp/εpf`), and whether they reach `D = 1` in one step
//! from `D = 0`; for each failure also the ratio of the particle's softening modulus
//! `H = σc (r/rc)(σi* − σf*)/εpf` (the slope dσeff/dεp of the damaged surface at
//! its σm and θ before the failing step, `Strength::softening_modulus`) to its
//! elastic `3G`: above 1 the implicit return cannot stop short of `D = 1` (the
//! snap-back of a stress point). A diagnostic for the VALIDATION.md sections "Damage
//! laws" and "Causes of the rate effect"; it reads the particle state after every
//! step of the CPU reference and changes nothing in the physics.
//!
//! Usage: `cargo run --release --example failure_mechanism -- CASE [PATH=VALUE ...]`
//! (the same overrides as `rocksph run --set`). Prints the failures before the peak
//! force (the history row `summary.json`'s `damaged_at_peak` is taken from) and
//! over the whole run, by mechanism, and the damaged particles at that row with
//! their H/3G.

use anyhow::{Context, Result};
use rocksph::physics::elastic::Elastic;
use rocksph::physics::strength::{lode_angle, particle_strength};
use rocksph::state::*;

/// One particle reaching `D = 1`.
struct Failure {
    time: f64,
    /// Through the shear return (`Δεp > 0` in the step), else the tension branch.
    shear: bool,
    /// `D` before the step.
    damage_before: f64,
    /// H / 3G at the state before the step.
    ratio: f64,
}

/// Wraps a stepper and compares the state before and after every step.
struct Watch<'a> {
    inner: &'a mut dyn Stepper,
    scene: &'a Scene,
    prev: Option<ParticleState>,
    time: f64,
    steps: u64,
    failures: Vec<Failure>,
    /// (time, particles with 0 < D < 1) after each step.
    partial: Vec<(f64, usize)>,
    /// The state at the history row of the largest force so far, and that force.
    at_peak: Option<(f64, f64, ParticleState)>,
}

/// H / 3G of particle `i` in state `s` (0 for an elastic or failed particle).
fn softening_ratio(scene: &Scene, s: &ParticleState, i: usize) -> f64 {
    let k = s.material[i] as usize;
    let st = particle_strength(&scene.materials[k], s.strength_factor[i]);
    let g = Elastic::of(&scene.materials[k])
        .scaled(scene.modulus_factor(&s.modulus_factor, i))
        .shear;
    st.softening_modulus(s.mean_stress[i], lode_angle(&s.dev_stress[i])) / (3.0 * g)
}

impl Stepper for Watch<'_> {
    fn info(&self) -> BackendInfo {
        self.inner.info()
    }
    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.prev = Some(s.clone());
        self.inner.upload(s)
    }
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        for st in steps {
            self.inner.advance(std::slice::from_ref(st))?;
            self.time = st.time + st.dt;
            self.steps += 1;
            let now = self.inner.download()?;
            if let Some(prev) = &self.prev {
                for i in 0..now.len() {
                    if prev.damage[i] < 1.0 && now.damage[i] >= 1.0 {
                        self.failures.push(Failure {
                            time: self.time,
                            shear: now.plastic_strain[i] > prev.plastic_strain[i],
                            damage_before: prev.damage[i],
                            ratio: softening_ratio(self.scene, prev, i),
                        });
                    }
                }
            }
            let partial = now.damage.iter().filter(|&&d| d > 0.0 && d < 1.0).count();
            self.partial.push((self.time, partial));
            self.prev = Some(now);
        }
        Ok(())
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        let d = self.inner.diagnostics()?;
        // The driver's history rows: every `history_every` steps, force as its
        // `row()` forms it (compression positive).
        let every = self.scene.case.output.history_every.max(1) as u64;
        if self.steps % every == 0 {
            let ax = self.scene.load_axis;
            let force = 0.5 * (d.force_top[ax] - d.force_bottom[ax]);
            if self.at_peak.as_ref().is_none_or(|p| force > p.1) {
                if let Some(s) = &self.prev {
                    self.at_peak = Some((self.time, force, s.clone()));
                }
            }
        }
        Ok(d)
    }
    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.inner.download()
    }
}

fn count(f: &[&Failure]) -> (usize, usize, usize) {
    let shear = f.iter().filter(|x| x.shear).count();
    let one_step = f.iter().filter(|x| x.damage_before == 0.0).count();
    (f.len() - shear, shear, one_step)
}

/// min / median / max of `v` (NaN when empty).
fn spread(mut v: Vec<f64>) -> (f64, f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    (v[0], v[v.len() / 2], v[v.len() - 1])
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .context("usage: failure_mechanism CASE [PATH=VALUE ...]")?;
    let case = rocksph::case::Case::from_file(std::path::Path::new(path), &args[1..])?;
    let scene = Scene::new(&case);
    let mut cpu = rocksph::cpu::CpuStepper::new(&scene);
    let mut w = Watch {
        inner: &mut cpu,
        scene: &scene,
        prev: None,
        time: 0.0,
        steps: 0,
        failures: Vec::new(),
        partial: Vec::new(),
        at_peak: None,
    };
    let t0 = std::time::Instant::now();
    let r = rocksph::tools::run::run_case(&case, &mut w, &rocksph::driver::RunOptions::default())?;
    let (peak_time, peak_force, state) = w.at_peak.take().context("no history row")?;
    let before: Vec<&Failure> = w.failures.iter().filter(|f| f.time <= peak_time).collect();
    let all: Vec<&Failure> = w.failures.iter().collect();
    let partial_max = w
        .partial
        .iter()
        .filter(|p| p.0 <= peak_time)
        .map(|p| p.1)
        .max()
        .unwrap_or(0);
    let (c0, s0, o0) = count(&before);
    let (c1, s1, o1) = count(&all);
    let s = &r.summary;
    println!(
        "peak force {peak_force:.4e} N at t = {peak_time:.4e} s; σt {:?}; summary damaged/failed at the peak {}/{}, first failure at {:?} of the peak; {} steps, stop: {}; {:.0} s",
        s.tensile_strength,
        s.damaged_at_peak,
        s.failed_at_peak,
        s.first_failure_fraction,
        s.steps,
        s.stop_reason,
        t0.elapsed().as_secs_f64()
    );
    println!(
        "failed up to the peak: {} (tension {c0}, shear {s0}; from D = 0 in one step {o0}); \
         most particles with 0 < D < 1 at once up to the peak: {partial_max}",
        before.len()
    );
    let (lo, med, hi) = spread(before.iter().map(|f| f.ratio).collect());
    println!("  H/3G before the failing step: min {lo:.3}, median {med:.3}, max {hi:.3}");
    let (lo, med, hi) = spread(
        before
            .iter()
            .filter(|f| f.damage_before > 0.0)
            .map(|f| f.damage_before)
            .collect(),
    );
    println!("  D before the failing step where > 0: min {lo:.3}, median {med:.3}, max {hi:.3}");
    println!(
        "failed over the run: {} (tension {c1}, shear {s1}; from D = 0 in one step {o1})",
        all.len()
    );
    // The state at the peak row.
    let spec: Vec<usize> = (0..state.len())
        .filter(|&i| !state.group[i].is_prescribed())
        .collect();
    let damaged: Vec<usize> = spec
        .iter()
        .copied()
        .filter(|&i| state.damage[i] > 0.0)
        .collect();
    let failed = damaged.iter().filter(|&&i| state.damage[i] >= 1.0).count();
    let partial: Vec<usize> = damaged
        .iter()
        .copied()
        .filter(|&i| state.damage[i] < 1.0)
        .collect();
    println!(
        "at the peak row: damaged {} (0 < D < 1: {}), failed {failed}",
        damaged.len(),
        partial.len()
    );
    let (lo, med, hi) = spread(
        spec.iter()
            .map(|&i| softening_ratio(&scene, &state, i))
            .collect(),
    );
    println!("  H/3G of every specimen particle at the peak row: min {lo:.3}, median {med:.3}, max {hi:.3}");
    let below = spec
        .iter()
        .filter(|&&i| softening_ratio(&scene, &state, i) < 1.0)
        .count();
    println!(
        "  specimen particles with H < 3G there: {below} of {}",
        spec.len()
    );
    for &i in &partial {
        println!(
            "  partial: particle {i}, material {}, D {:.4}, H/3G {:.3}",
            state.material[i],
            state.damage[i],
            softening_ratio(&scene, &state, i)
        );
    }
    Ok(())
}
