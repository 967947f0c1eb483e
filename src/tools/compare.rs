//! `rocksph compare`: the CPU reference (f64) and the GPU path (f32) side by side
//! on one case, with identical `StepControl`s, and per field and per history
//! column the max and RMS differences relative to the field's largest CPU
//! magnitude (so that near-zero entries do not blow up).
//!
//! Both paths run through the driver as one [`Lockstep`] stepper: the driver's
//! schedule and adaptive Δt come from the CPU's diagnostics (every `dt_every`
//! steps, as in any run), the GPU steps the very same controls.

use crate::case::Case;
use crate::cpu::CpuStepper;
use crate::driver::{DriverError, RunOptions};
use crate::gpu::{GpuContext, GpuStepper};
use crate::state::{
    BackendInfo, Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper,
};

/// One compared quantity.
#[derive(Debug, Clone, PartialEq)]
pub struct Difference {
    pub name: String,
    /// max_i |gpu_i − cpu_i| / max_i |cpu_i|
    pub max_rel: f64,
    /// sqrt(mean_i |gpu_i − cpu_i|²) / max_i |cpu_i|
    pub rms_rel: f64,
    /// max_i |cpu_i| (the normalisation), SI units.
    pub scale: f64,
}

/// Everything `compare` measured.
#[derive(Debug, Clone)]
pub struct Comparison {
    pub steps: u64,
    pub particles: usize,
    pub fields: Vec<Difference>,
    pub history: Vec<Difference>,
}

impl Comparison {
    /// The largest RMS relative difference over fields and history columns.
    pub fn worst_rms(&self) -> f64 {
        self.fields
            .iter()
            .chain(&self.history)
            .map(|d| d.rms_rel)
            .fold(0.0, f64::max)
    }
}

/// Differences of vectors (each entry a small vector; its Euclidean norm).
pub fn difference(name: &str, gpu: &[Vec<f64>], cpu: &[Vec<f64>]) -> Difference {
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let scale = cpu.iter().map(|c| norm(c)).fold(0.0, f64::max);
    let mut max = 0.0f64;
    let mut sum2 = 0.0;
    for (g, c) in gpu.iter().zip(cpu) {
        let d: Vec<f64> = g.iter().zip(c).map(|(a, b)| a - b).collect();
        let e = norm(&d);
        max = max.max(e);
        sum2 += e * e;
    }
    let n = cpu.len().max(1) as f64;
    let s = if scale > 0.0 { scale } else { 1.0 };
    Difference {
        name: name.into(),
        max_rel: max / s,
        rms_rel: (sum2 / n).sqrt() / s,
        scale,
    }
}

/// Per-field differences of two states of the same scene: displacement x − x0,
/// velocity, density change ρ − ρ_initial, stress tensor (σm I + S).
pub fn field_differences(
    gpu: &ParticleState,
    cpu: &ParticleState,
    rho0: &[f64],
) -> Vec<Difference> {
    let n = cpu.len();
    let disp = |s: &ParticleState| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| (0..3).map(|k| s.x[i][k] - s.x0[i][k]).collect())
            .collect()
    };
    let vel = |s: &ParticleState| -> Vec<Vec<f64>> { s.v.iter().map(|v| v.to_vec()).collect() };
    let drho =
        |s: &ParticleState| -> Vec<Vec<f64>> { (0..n).map(|i| vec![s.rho[i] - rho0[i]]).collect() };
    let stress = |s: &ParticleState| -> Vec<Vec<f64>> {
        (0..n)
            .map(|i| {
                let t = s.stress(i);
                // Off-diagonals count twice in the Frobenius norm.
                let r2 = std::f64::consts::SQRT_2;
                vec![t[0], t[1], t[2], r2 * t[3], r2 * t[4], r2 * t[5]]
            })
            .collect()
    };
    vec![
        difference("displacement", &disp(gpu), &disp(cpu)),
        difference("velocity", &vel(gpu), &vel(cpu)),
        difference("density change", &drho(gpu), &drho(cpu)),
        difference("stress", &stress(gpu), &stress(cpu)),
    ]
}

/// The history columns compared (from [`Diagnostics`], per sample).
fn columns(scene: &Scene, d: &Diagnostics) -> Vec<(&'static str, f64)> {
    let ax = scene.load_axis;
    let a = scene.cross_section;
    let top = d.force_top[ax];
    let bottom = -d.force_bottom[ax];
    vec![
        ("force_top", top),
        ("force_bottom", bottom),
        ("stress_avg", 0.5 * (top + bottom) / a),
        ("mean_pressure", d.mean_pressure),
        ("kinetic_energy", d.kinetic_energy),
        ("strain_energy", d.strain_energy),
        ("boundary_power", d.boundary_power),
        ("max_signal", d.max_signal),
    ]
}

/// Errors of [`compare`]: the particles cannot be built, or a path failed.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("building the particles: {0}")]
    Build(crate::setup::SetupError),
    #[error(transparent)]
    Solver(#[from] SolverError),
    #[error(transparent)]
    Run(#[from] DriverError),
}

/// Two steppers as one: every call goes to both, the lead's diagnostics and
/// state are the ones the driver sees; at each sample step (every `every` steps
/// and the last) both paths' diagnostics are kept.
pub struct Lockstep<'a> {
    pub lead: &'a mut dyn Stepper,
    pub follow: &'a mut dyn Stepper,
    /// Steps taken.
    pub steps: u64,
    /// Steps between samples.
    pub every: u64,
    /// The last step (always sampled).
    pub last: u64,
    /// (lead, follower) diagnostics at the sample steps.
    pub samples: Vec<(Diagnostics, Diagnostics)>,
}

impl Stepper for Lockstep<'_> {
    fn info(&self) -> BackendInfo {
        self.lead.info()
    }
    fn upload(&mut self, state: &ParticleState) -> Result<(), SolverError> {
        self.lead.upload(state)?;
        self.follow.upload(state)
    }
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        self.lead.advance(steps)?;
        self.follow.advance(steps)?;
        self.steps += steps.len() as u64;
        Ok(())
    }
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        let d = self.lead.diagnostics()?;
        let due = self.steps % self.every == 0 || self.steps == self.last;
        if self.steps > 0 && due {
            self.samples.push((d, self.follow.diagnostics()?));
        }
        Ok(d)
    }
    fn download(&mut self) -> Result<ParticleState, SolverError> {
        self.lead.download()
    }
    fn set_steps_done(&mut self, steps: u64) {
        self.lead.set_steps_done(steps);
        self.follow.set_steps_done(steps);
    }
}

/// Run `steps` steps of `case` on both paths and compare. `sample_every`: steps
/// between history samples (0: the case's `history_every`).
pub fn compare(
    case: &Case,
    ctx: &GpuContext,
    steps: u64,
    sample_every: u64,
) -> Result<Comparison, CompareError> {
    let scene = Scene::new(case);
    let state = crate::setup::try_build(case).map_err(CompareError::Build)?;
    compare_from(&scene, &state, ctx, steps, sample_every)
}

/// [`compare`] from a given initial state: `steps` steps whatever the case's
/// end time and stop criteria, history samples every `sample_every` steps (0:
/// the case's `history_every`) and at the last.
pub fn compare_from(
    scene: &Scene,
    state: &ParticleState,
    ctx: &GpuContext,
    steps: u64,
    sample_every: u64,
) -> Result<Comparison, CompareError> {
    let every = if sample_every > 0 {
        sample_every
    } else {
        scene.case.output.history_every.max(1) as u64
    };
    // The run the comparison makes: `steps` steps, nothing else stops it.
    let mut lockstep_scene = scene.clone();
    let run = &mut lockstep_scene.case.run;
    run.end_time = Some(f64::INFINITY);
    run.max_steps = Some(steps);
    run.end_strain = None;
    run.stop_after_peak_fraction = None;
    lockstep_scene.case.output.history_every = every.min(u32::MAX as u64) as u32;
    let mut cpu = CpuStepper::new(scene);
    let mut gpu = GpuStepper::new(ctx, scene)?;
    let mut both = Lockstep {
        lead: &mut cpu,
        follow: &mut gpu,
        steps: 0,
        every,
        last: steps,
        samples: Vec::new(),
    };
    let r = crate::driver::run_from(
        &lockstep_scene,
        state.clone(),
        &mut both,
        &RunOptions::default(),
    )?;
    let series_cpu: Vec<_> = both.samples.iter().map(|s| columns(scene, &s.0)).collect();
    let series_gpu: Vec<_> = both.samples.iter().map(|s| columns(scene, &s.1)).collect();
    let sc = r.final_state;
    let sg = gpu.download()?;
    let fields = field_differences(&sg, &sc, &state.rho);
    let mut history = Vec::new();
    if let Some(first) = series_cpu.first() {
        for (k, (name, _)) in first.iter().enumerate() {
            let c: Vec<Vec<f64>> = series_cpu.iter().map(|r| vec![r[k].1]).collect();
            let g: Vec<Vec<f64>> = series_gpu.iter().map(|r| vec![r[k].1]).collect();
            history.push(difference(name, &g, &c));
        }
    }
    Ok(Comparison {
        steps: r.summary.steps,
        particles: state.len(),
        fields,
        history,
    })
}

/// The comparison as a table.
pub fn format(c: &Comparison) -> String {
    let mut s = format!(
        "{} particles, {} steps; differences relative to the CPU field's largest magnitude\n{:<16} {:>12} {:>12} {:>12}\n",
        c.particles, c.steps, "field", "max rel", "rms rel", "scale"
    );
    for d in &c.fields {
        s.push_str(&format!(
            "{:<16} {:>12.3e} {:>12.3e} {:>12.4e}\n",
            d.name, d.max_rel, d.rms_rel, d.scale
        ));
    }
    s.push_str(&format!(
        "{:<16} {:>12} {:>12} {:>12}\n",
        "history", "max rel", "rms rel", "scale"
    ));
    for d in &c.history {
        s.push_str(&format!(
            "{:<16} {:>12.3e} {:>12.3e} {:>12.4e}\n",
            d.name, d.max_rel, d.rms_rel, d.scale
        ));
    }
    s
}

#[derive(clap::Args)]
pub struct Args {
    case: Option<std::path::PathBuf>,
    /// Steps to run.
    #[arg(long, default_value = "200")]
    steps: u64,
    #[arg(long = "set", value_name = "PATH=VALUE")]
    sets: Vec<String>,
    /// Largest RMS relative difference accepted (fields and history columns).
    #[arg(long, default_value = "5e-3")]
    tolerance: f64,
    /// Steps between history samples (default: the case's history_every).
    #[arg(long, default_value = "0")]
    every: u64,
}

/// `rocksph compare`: print the table; an error when the largest RMS
/// difference exceeds the tolerance.
pub fn execute(args: Args) -> anyhow::Result<()> {
    let case = super::load_case(&args.case, &args.sets)?;
    let ctx = GpuContext::new()?.ok_or_else(|| {
        anyhow::anyhow!(
            "compare: no GPU adapter found (install a Vulkan driver, e.g. mesa-vulkan-drivers)"
        )
    })?;
    let info = ctx.backend_info();
    println!(
        "{}: CPU reference (f64) against {} ({})",
        case.name, info.adapter, info.driver
    );
    let c = compare(&case, &ctx, args.steps, args.every)?;
    print!("{}", format(&c));
    let worst = c.worst_rms();
    let tolerance = args.tolerance;
    if worst > tolerance {
        anyhow::bail!(
            "largest RMS relative difference {worst:.3e} exceeds the tolerance {tolerance:.3e}"
        );
    }
    println!("largest RMS relative difference {worst:.3e} within the tolerance {tolerance:.3e}");
    Ok(())
}
