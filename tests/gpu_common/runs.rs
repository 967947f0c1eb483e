//! Whole-run checks shared by the damage tests: the damage invariants checked
//! while a run goes (a [`Stepper`] wrapper), and the GPU-vs-CPU stress-strain
//! curve difference.

use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::{GpuContext, GpuStepper};
use rocksph::state::Scene;

/// Run a case to its stop criterion on the CPU reference, without files.
#[allow(dead_code)]
pub fn run_cpu(c: &rocksph::case::Case) -> RunResult {
    let scene = rocksph::state::Scene::new(c);
    let mut st = rocksph::cpu::CpuStepper::new(&scene);
    rocksph::tools::run::run_case(c, &mut st, &rocksph::driver::RunOptions::default())
        .unwrap_or_else(|e| panic!("CPU run of '{}': {e:#}", c.name))
}
use rocksph::state::{ParticleState, SolverError, StepControl, Stepper};

/// Checks the invariants of the damage model (MODEL.md 5.4: damage is
/// irreversible, Δεp ≥ 0) every `every` steps of the wrapped stepper: D in
/// [0, 1] and never decreasing per particle, the plastic strain finite, ≥ 0 and
/// never decreasing, every field finite.
pub struct Invariants<'a> {
    pub inner: &'a mut dyn Stepper,
    /// Check after every this many steps (1: every step).
    pub every: u64,
    pub steps: u64,
    pub last: Option<ParticleState>,
    pub checks: usize,
    pub max_damaged: usize,
}

impl<'a> Invariants<'a> {
    pub fn new(inner: &'a mut dyn Stepper, every: u64) -> Invariants<'a> {
        Invariants {
            inner,
            every: every.max(1),
            steps: 0,
            last: None,
            checks: 0,
            max_damaged: 0,
        }
    }

    fn check(&mut self) -> Result<(), SolverError> {
        let s = self.inner.download()?;
        for i in 0..s.len() {
            let (d, e) = (s.damage[i], s.plastic_strain[i]);
            assert!((0.0..=1.0).contains(&d), "particle {i}: D = {d}");
            assert!(e.is_finite() && e >= 0.0, "particle {i}: εp = {e}");
            assert!(
                s.v[i]
                    .iter()
                    .chain(&s.x[i])
                    .chain(&s.dev_stress[i])
                    .all(|c| c.is_finite())
                    && s.mean_stress[i].is_finite()
                    && s.rho[i].is_finite(),
                "particle {i}: a non-finite field"
            );
            if let Some(p) = &self.last {
                assert!(
                    d >= p.damage[i],
                    "particle {i}: D fell from {} to {d}",
                    p.damage[i]
                );
                assert!(
                    e >= p.plastic_strain[i],
                    "particle {i}: εp fell from {} to {e}",
                    p.plastic_strain[i]
                );
            }
        }
        self.max_damaged = self
            .max_damaged
            .max(s.damage.iter().filter(|d| **d > 0.0).count());
        self.checks += 1;
        self.last = Some(s);
        Ok(())
    }
}

/// A stepper wrapper that acts after every `every()` steps of its inner stepper.
pub trait Periodic {
    fn inner(&mut self) -> &mut dyn Stepper;
    fn every(&self) -> u64;
    /// Steps taken so far (updated by [`advance_periodic`]).
    fn steps_mut(&mut self) -> &mut u64;
    /// What to do at each multiple of `every()`.
    fn at_every(&mut self) -> Result<(), SolverError>;
}

/// Advance `p`'s inner stepper in pieces that end on the multiples of
/// `every()`, calling `at_every` at each.
pub fn advance_periodic<P: Periodic>(p: &mut P, steps: &[StepControl]) -> Result<(), SolverError> {
    let every = p.every();
    let mut rest = steps;
    while !rest.is_empty() {
        let to_check = (every - *p.steps_mut() % every) as usize;
        let (now, later) = rest.split_at(to_check.min(rest.len()));
        p.inner().advance(now)?;
        *p.steps_mut() += now.len() as u64;
        if *p.steps_mut() % every == 0 {
            p.at_every()?;
        }
        rest = later;
    }
    Ok(())
}

/// `impl Periodic` and `impl Stepper` for a wrapper with the fields `inner:
/// &mut dyn Stepper`, `every: u64` and `steps: u64`, calling its method `$at`
/// every `every` steps: everything delegated, `advance` through
/// [`advance_periodic`].
#[macro_export]
macro_rules! periodic_stepper {
    ($t:ty, $at:ident) => {
        impl $crate::gpu_common::runs::Periodic for $t {
            fn inner(&mut self) -> &mut dyn rocksph::state::Stepper {
                &mut *self.inner
            }
            fn every(&self) -> u64 {
                self.every
            }
            fn steps_mut(&mut self) -> &mut u64 {
                &mut self.steps
            }
            fn at_every(&mut self) -> Result<(), rocksph::state::SolverError> {
                self.$at()
            }
        }
        impl rocksph::state::Stepper for $t {
            fn info(&self) -> rocksph::state::BackendInfo {
                self.inner.info()
            }
            fn upload(
                &mut self,
                s: &rocksph::state::ParticleState,
            ) -> Result<(), rocksph::state::SolverError> {
                self.inner.upload(s)
            }
            fn advance(
                &mut self,
                steps: &[rocksph::state::StepControl],
            ) -> Result<(), rocksph::state::SolverError> {
                $crate::gpu_common::runs::advance_periodic(self, steps)
            }
            fn diagnostics(
                &mut self,
            ) -> Result<rocksph::state::Diagnostics, rocksph::state::SolverError> {
                self.inner.diagnostics()
            }
            fn download(
                &mut self,
            ) -> Result<rocksph::state::ParticleState, rocksph::state::SolverError> {
                self.inner.download()
            }
        }
    };
}

periodic_stepper!(Invariants<'_>, check);

/// RMS over the CPU samples up to the CPU peak (`whole`: all of them) of
/// (GPU − CPU) stress_avg at equal strain (GPU curve linearly interpolated),
/// relative to the CPU peak |stress_avg|, and the sample count.
pub fn curve_rms(cpu: &RunResult, gpu: &RunResult, whole: bool) -> (f64, usize) {
    let gx: Vec<f64> = gpu.history.iter().map(|r| r.strain).collect();
    let gy: Vec<f64> = gpu.history.iter().map(|r| r.stress_avg).collect();
    let interp = |x: f64| -> Option<f64> {
        // Either way along the strain (negative and falling in direct tension).
        let k = gx
            .windows(2)
            .position(|w| (w[0] <= x && x <= w[1]) || (w[1] <= x && x <= w[0]))?;
        let (x0, x1) = (gx[k], gx[k + 1]);
        let t = if x1 > x0 { (x - x0) / (x1 - x0) } else { 0.0 };
        Some(gy[k] + t * (gy[k + 1] - gy[k]))
    };
    let (peak_k, scale) = cpu
        .history
        .iter()
        .enumerate()
        .map(|(k, r)| (k, r.stress_avg.abs()))
        .fold((0, 0.0), |a, b| if b.1 > a.1 { b } else { a });
    let end = if whole { cpu.history.len() - 1 } else { peak_k };
    let mut sum2 = 0.0;
    let mut count = 0;
    for r in &cpu.history[..=end] {
        if let Some(g) = interp(r.strain) {
            sum2 += (g - r.stress_avg).powi(2);
            count += 1;
        }
    }
    assert!(
        whole || count * 10 >= (peak_k + 1) * 9,
        "GPU curve covers too few pre-peak CPU samples ({count} of {})",
        peak_k + 1
    );
    ((sum2 / count.max(1) as f64).sqrt() / scale, count)
}

pub fn run_both(ctx: &GpuContext, c: &Case) -> (RunResult, RunResult) {
    let scene = Scene::new(c);
    let state = rocksph::setup::try_build(c).expect("build");
    let mut cpu = CpuStepper::new(&scene);
    let rc = run_from(&scene, state.clone(), &mut cpu, &RunOptions::default()).expect("CPU run");
    let mut g = GpuStepper::new(ctx, &scene).expect("GPU stepper accepts utss-damage");
    let rg = run_from(&scene, state, &mut g, &RunOptions::default()).expect("GPU run");
    (rc, rg)
}

/// A whole run of case `c` on the GPU against the CPU reference through the same
/// driver (the acceptance figures of the damage model: peak stress within 2 %,
/// pre-peak stress_avg(strain) within 1 % RMS of the CPU peak); returns both.
/// `post_peak`: the CPU run must reach the post-peak stop (else the step cap).
/// `peak_damage`: particles must be damaged at the peak (else only by the end: a
/// homogeneous plane-stress specimen damages none before its peak).
pub fn parity(
    ctx: &GpuContext,
    c: &Case,
    post_peak: bool,
    peak_damage: bool,
) -> (RunResult, RunResult) {
    let (rc, rg) = run_both(ctx, c);
    let (rms, samples) = curve_rms(&rc, &rg, false);
    let (rms_whole, _) = curve_rms(&rc, &rg, true);
    let (pc, pg) = (rc.summary.peak_stress, rg.summary.peak_stress);
    let peak_rel = (pg - pc) / pc;
    let last = |r: &RunResult| r.history.last().map(|h| (h.damaged, h.failed)).unwrap();
    let at_peak = |r: &RunResult| {
        let k = r
            .history
            .iter()
            .enumerate()
            .fold((0, 0.0), |a, (k, h)| {
                if h.stress_avg.abs() > a.1 {
                    (k, h.stress_avg.abs())
                } else {
                    a
                }
            })
            .0;
        (r.history[k].damaged, r.history[k].failed)
    };
    eprintln!(
        "{} ({} particles): CPU {} steps ({}), GPU {} steps ({}); peak CPU {:.6e} at strain {:.4e}, GPU {:.6e} at {:.4e} ({:+.3e}); pre-peak RMS {:.3e} over {samples} samples (whole curve, post-peak included: {:.3e}); damaged/failed at peak CPU {:?} GPU {:?}, at the end CPU {:?} GPU {:?}; CPU {:.1} s, GPU {:.1} s",
        c.name,
        rc.summary.particles,
        rc.summary.steps,
        rc.summary.stop_reason,
        rg.summary.steps,
        rg.summary.stop_reason,
        pc,
        rc.summary.strain_at_peak,
        pg,
        rg.summary.strain_at_peak,
        peak_rel,
        rms,
        rms_whole,
        at_peak(&rc),
        at_peak(&rg),
        last(&rc),
        last(&rg),
        rc.summary.wall_seconds,
        rg.summary.wall_seconds
    );
    assert!(pc.abs() > 0.0);
    if post_peak {
        assert!(
            rc.summary.stop_reason.contains("of the peak"),
            "{}: the CPU run stopped on '{}', not after the peak",
            c.name,
            rc.summary.stop_reason
        );
    }
    assert!(
        (at_peak(&rc).0 > 0 || !peak_damage) && last(&rc).0 > 0 && last(&rg).0 > 0,
        "the runs damage particles"
    );
    if post_peak {
        // The GPU takes its rows in batches before the peak and one at a time
        // after it: it stops at the CPU's row, and any row it ran past the
        // stop is counted in the summary (f32 against f64 may move the stop
        // by a row where the stress crosses the criterion within rounding).
        let past = rg.summary.rows_after_stop.unwrap_or(0) as usize;
        eprintln!(
            "{}: rows CPU {}, GPU {} ({past} after the stop)",
            c.name,
            rc.history.len(),
            rg.history.len()
        );
        assert!(
            rg.summary.stop_reason.contains("of the peak"),
            "{}: the GPU run stopped on '{}'",
            c.name,
            rg.summary.stop_reason
        );
        let stop_row = rg.history.len() - past;
        assert!(
            stop_row.abs_diff(rc.history.len()) <= 1,
            "{}: the GPU met the stop at row {stop_row}, the CPU at row {}",
            c.name,
            rc.history.len()
        );
    }
    assert!(
        peak_rel.abs() < 0.02,
        "{}: GPU/CPU peak stress differ by {peak_rel:+.3e} (> 2 %)",
        c.name
    );
    assert!(
        rms < 0.01,
        "{}: GPU/CPU pre-peak stress_avg RMS difference {rms:.3e} > 1 %",
        c.name
    );
    (rc, rg)
}
