//! How the particles of a damage run fail: through the pressure cutoff (MODEL.md 5.5:
//! `σm > pT (1 − D)` sets `D = 1` with no plastic strain) or through the shear return
//! (MODEL.md 5.3: `D` grows by `Δεp/εpf`), and whether they reach `D = 1` in one step
//! from `D = 0`. A diagnostic for the VALIDATION.md section "Causes of the rate
//! effect"; it reads the particle state after every step of the CPU reference and
//! changes nothing in the physics.
//!
//! Usage: `cargo run --release --example failure_mechanism -- CASE [PATH=VALUE ...]`
//! (the same overrides as `rocksph run --set`). Prints the failures before the peak
//! of the mean boundary stress and over the whole run, by mechanism.

use anyhow::{Context, Result};
use rocksph::state::*;

/// One particle reaching `D = 1`.
struct Failure {
    time: f64,
    /// Through the shear return (`Δεp > 0` in the step), else the pressure cutoff.
    shear: bool,
    /// `D` before the step.
    damage_before: f64,
}

/// Wraps a stepper and compares the state before and after every step.
struct Watch<'a> {
    inner: &'a mut dyn Stepper,
    prev: Option<ParticleState>,
    time: f64,
    failures: Vec<Failure>,
    /// (time, particles with 0 < D < 1) after each step.
    partial: Vec<(f64, usize)>,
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
            let now = self.inner.download()?;
            if let Some(prev) = &self.prev {
                for i in 0..now.len() {
                    if prev.damage[i] < 1.0 && now.damage[i] >= 1.0 {
                        self.failures.push(Failure {
                            time: self.time,
                            shear: now.plastic_strain[i] > prev.plastic_strain[i],
                            damage_before: prev.damage[i],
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
        self.inner.diagnostics()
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
        prev: None,
        time: 0.0,
        failures: Vec::new(),
        partial: Vec::new(),
    };
    let r = rocksph::tools::run::run_case(&case, &mut w, &rocksph::driver::RunOptions::default())?;
    let peak = r
        .history
        .iter()
        .max_by(|a, b| a.stress_avg.total_cmp(&b.stress_avg))
        .context("empty history")?;
    let before: Vec<&Failure> = w.failures.iter().filter(|f| f.time <= peak.time).collect();
    let all: Vec<&Failure> = w.failures.iter().collect();
    let partial_max = w
        .partial
        .iter()
        .filter(|p| p.0 <= peak.time)
        .map(|p| p.1)
        .max()
        .unwrap_or(0);
    let (c0, s0, o0) = count(&before);
    let (c1, s1, o1) = count(&all);
    println!(
        "peak {:.4e} Pa at t = {:.4e} s ({}); stop: {}",
        peak.stress_avg, peak.time, r.summary.steps, r.summary.stop_reason
    );
    println!(
        "failed up to the peak: {} (cutoff {c0}, shear {s0}; from D = 0 in one step {o0}); \
         most particles with 0 < D < 1 at once up to the peak: {partial_max}",
        before.len()
    );
    println!(
        "failed over the run: {} (cutoff {c1}, shear {s1}; from D = 0 in one step {o1})",
        all.len()
    );
    Ok(())
}
