//! The particle state shared by both steppers, the static scene derived from a
//! case, and the [`Stepper`] trait that the driver runs.

use crate::case::{
    Case, Dimension, KernelCorrection, Lateral, Loading, MaterialProperties, Numerics,
};
use crate::physics::kernel::CubicSpline;
pub use crate::physics::tensor::{Sym6, Vec3};
use thiserror::Error;

/// Which boundary a particle belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[repr(u32)]
pub enum Group {
    /// A free specimen particle.
    Specimen = 0,
    /// Moves with `-v(t)` along the load axis (top platen or top loaded arc).
    Top = 1,
    /// Moves with `+v(t)` along the load axis (bottom platen or bottom loaded arc).
    Bottom = 2,
}

impl Group {
    pub fn is_prescribed(self) -> bool {
        self != Group::Specimen
    }
}

/// Every per-particle quantity, in f64 (the GPU converts on upload/download).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParticleState {
    /// Reference (initial) position, m.
    pub x0: Vec<Vec3>,
    /// Current position, m.
    pub x: Vec<Vec3>,
    /// Velocity, m/s (at the half step of the leap-frog).
    pub v: Vec<Vec3>,
    /// Kinematic density used in the sums, kg/m³.
    pub rho: Vec<f64>,
    /// Mass, kg (2-D: per thickness `t`).
    pub mass: Vec<f64>,
    /// Specific internal energy, J/kg.
    pub energy: Vec<f64>,
    /// Mean stress σm = tr σ / 3, Pa, positive in tension (its own state, MODEL.md 4).
    pub mean_stress: Vec<f64>,
    /// Deviatoric stress S, Pa.
    pub dev_stress: Vec<Sym6>,
    pub group: Vec<Group>,
    /// Index into [`Scene::materials`].
    pub material: Vec<u32>,
    /// Damage D ∈ [0, 1].
    pub damage: Vec<f64>,
    /// Effective plastic strain.
    pub plastic_strain: Vec<f64>,
    /// Strength factor w_i (heterogeneity; 1 when homogeneous).
    pub strength_factor: Vec<f64>,
    /// Elastic-modulus factor f_i: K and G of particle i are its material's times
    /// f_i (heterogeneity model I's optional moduli scatter; 1 otherwise).
    pub modulus_factor: Vec<f64>,
    /// Outward area vector of a confined side-surface particle, m² (else zero).
    pub surface: Vec<Vec3>,
}

impl ParticleState {
    pub fn len(&self) -> usize {
        self.x.len()
    }
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }
    /// Full stress tensor σ = σm I + S of particle `i`.
    pub fn stress(&self, i: usize) -> Sym6 {
        let s = self.dev_stress[i];
        let m = self.mean_stress[i];
        [s[0] + m, s[1] + m, s[2] + m, s[3], s[4], s[5]]
    }
}

/// The static description of a scene that both steppers are built from.
#[derive(Debug, Clone)]
pub struct Scene {
    pub case: Case,
    pub dimension: Dimension,
    /// 2 or 3.
    pub dims: usize,
    /// Lattice spacing, m.
    pub dx: f64,
    /// Smoothing length, m.
    pub h: f64,
    pub kernel: CubicSpline,
    pub materials: Vec<MaterialProperties>,
    pub numerics: Numerics,
    pub correction: bool,
    /// Load axis (1 in 2-D, 2 in 3-D).
    pub load_axis: usize,
    pub lateral_fixed: bool,
    /// Whether the prescribed particles are platen layers (their stress is then
    /// extrapolated from the specimen, `cpu::boundary`), rather than loaded
    /// specimen particles (diametral arcs), whose stress evolves as usual.
    pub platens: bool,
    /// Whether any particle carries a confining traction.
    pub confined: bool,
    /// The strength model is on (`material.model = "utss-damage"`): the
    /// constitutive pass returns onto the UTSS surface and carries damage.
    pub damage: bool,
    /// Specimen length along the load axis, m.
    pub specimen_length: f64,
    /// Initial cross-section normal to the load axis, m².
    pub cross_section: f64,
    /// The per-step guard's limits, resolved (`run.limits`).
    pub guard: GuardLimits,
    /// The elastic moduli vary per particle (`ParticleState::modulus_factor`).
    pub moduli_vary: bool,
    /// Monaghan's artificial stress: ε and `1/W(Δp)` with Δp = dx
    /// (`physics::artificial_stress`); `None` when off.
    pub artificial_stress: Option<(f64, f64)>,
}

/// The per-step guard's limits with the defaults resolved (`case::RunLimits`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GuardLimits {
    /// Largest particle speed, m/s.
    pub max_speed: f64,
    /// Smallest and largest `ρ/ρ0`.
    pub density_ratio: [f64; 2],
    /// Smallest Δt, s (`min_dt_fraction` of the at-rest Δt).
    pub min_dt: f64,
}

impl Scene {
    pub fn new(case: &Case) -> Scene {
        let dims = case.dimension.dims();
        let dx = case.particles.spacing;
        let h = case.h();
        let confined =
            matches!(case.loading, Loading::Platens { confinement, .. } if confinement > 0.0);
        // A clamp holds its particles still laterally too.
        let lateral_fixed = matches!(
            case.loading,
            Loading::Platens {
                lateral: Lateral::Fixed,
                ..
            } | Loading::Clamped { .. }
        );
        let kernel = CubicSpline::new(dims, h);
        let eps = case.numerics.artificial_stress;
        let artificial_stress = (eps > 0.0).then(|| (eps, 1.0 / kernel.w(dx)));
        Scene {
            artificial_stress,
            case: case.clone(),
            dimension: case.dimension,
            dims,
            dx,
            h,
            kernel,
            materials: case.materials(),
            numerics: case.numerics.clone(),
            correction: case.numerics.kernel_correction == KernelCorrection::Full,
            load_axis: case.dimension.load_axis(),
            lateral_fixed,
            platens: matches!(case.loading, Loading::Platens { .. }),
            confined,
            damage: case.material.model.can_fail(),
            specimen_length: case.specimen_length(),
            cross_section: case.cross_section(),
            guard: GuardLimits::default(),
            moduli_vary: matches!(
                case.heterogeneity,
                crate::case::Heterogeneity::Weibull {
                    moduli: Some(_),
                    ..
                }
            ),
        }
        .with_guard()
    }

    fn with_guard(mut self) -> Scene {
        let l = &self.case.run.limits;
        let c0 = self.max_sound_speed();
        self.guard = GuardLimits {
            max_speed: l.max_speed.unwrap_or(c0),
            density_ratio: l.density_ratio,
            min_dt: l.min_dt_fraction * self.at_rest_dt(),
        };
        self
    }

    /// The elastic-modulus factor f_i of particle `i` from the state's
    /// `modulus_factor` array (1 unless the moduli vary).
    #[inline]
    pub fn modulus_factor(&self, factors: &[f64], i: usize) -> f64 {
        if self.moduli_vary {
            factors[i]
        } else {
            1.0
        }
    }

    /// Sound speed of particle `i`, m/s: its material's √(K/ρ0)-type speed times
    /// √f_i (the moduli scale by f_i, the density does not).
    #[inline]
    pub fn sound_speed(&self, s: &ParticleState, i: usize) -> f64 {
        let c = self.materials[s.material[i] as usize].sound_speed;
        if self.moduli_vary {
            c * s.modulus_factor[i].sqrt()
        } else {
            c
        }
    }

    /// Largest sound speed of any material, m/s (at unit modulus factor).
    pub fn max_sound_speed(&self) -> f64 {
        self.materials
            .iter()
            .map(|m| m.sound_speed)
            .fold(0.0, f64::max)
    }

    /// The at-rest Δt, s: `Δt = ξ h / c_max` (MODEL.md 7), the CFL bound of a
    /// state with no velocity at unit modulus factors. The benchmarks that need
    /// one Δt for a whole run (and on both backends) run at it, the guard's Δt
    /// floor is a fraction of it, `rocksph check` prints it, and the driver falls
    /// back to it where a stepper reports no signal speed.
    pub fn at_rest_dt(&self) -> f64 {
        self.numerics.cfl * self.h / self.max_sound_speed()
    }

    /// The at-rest Δt of the particles of `s`: `Δt = ξ h / max_i c_i` with each
    /// particle's sound speed at its modulus factor ([`Scene::sound_speed`]), so
    /// that a scene whose moduli vary is stepped within the CPU bound of its
    /// stiffest particle; [`Scene::at_rest_dt`] for an empty state.
    pub fn at_rest_dt_of(&self, s: &ParticleState) -> f64 {
        let c = (0..s.len())
            .map(|i| self.sound_speed(s, i))
            .fold(0.0, f64::max);
        if c > 0.0 {
            self.numerics.cfl * self.h / c
        } else {
            self.at_rest_dt()
        }
    }
}

/// What the driver tells a stepper about one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepControl {
    /// Time step Δt, s.
    pub dt: f64,
    /// Time at the start of the step, s.
    pub time: f64,
    /// Boundary speed v at the half step, m/s: the top group moves with `-v`, the
    /// bottom with `+v`, along the load axis (signed: negative in direct tension,
    /// `Loading::speed_at`).
    pub boundary_speed: f64,
    /// Confining traction at the start of the step, Pa (compression positive).
    pub confinement: f64,
}

/// Diagnostics reduced over the particles after the last step (MODEL.md 9).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    /// Σ m a over the top group: the force the specimen exerts on it, N.
    pub force_top: Vec3,
    /// Σ m a over the bottom group, N.
    pub force_bottom: Vec3,
    /// Power delivered to the specimen by the boundaries (platens, loaded arcs,
    /// confinement), W.
    pub boundary_power: f64,
    /// Kinetic energy of the specimen (free) particles, J.
    pub kinetic_energy: f64,
    /// Σ m e (meaningful with the energy equation on), J.
    pub thermal_energy: f64,
    /// Elastic strain energy Σ V (σm²/(2K) + S:S/(4G)), J.
    pub strain_energy: f64,
    /// Volume-weighted mean pressure -σm over the specimen, Pa.
    pub mean_pressure: f64,
    /// Particles with D > 0.
    pub damaged: u64,
    /// Particles with D = 1.
    pub failed: u64,
    /// Total linear momentum of the material particles (platen particles, whose
    /// velocity is a ghost velocity, left out), kg m/s.
    pub momentum: Vec3,
    /// max over particles of (c_i + |v_i|) / h, 1/s; Δt = cfl / max_signal.
    pub max_signal: f64,
}

/// Which backend a stepper runs on, for the log and `summary.json`.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct BackendInfo {
    /// "cpu" or "gpu".
    pub backend: String,
    /// Adapter name ("cpu reference (f64)" on the CPU).
    pub adapter: String,
    /// Driver and its version, where known.
    pub driver: String,
    /// Graphics API (Vulkan, Metal, ...), where known.
    pub api: String,
}

/// How often a device stepper talked to its device (`summary.json` and the
/// bench rows: `gpu_submissions`, `gpu_blocking_readbacks`). The CPU path has
/// no device and reports none ([`Stepper::device_counts`] is `None`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct DeviceCounts {
    /// Command buffers submitted to the queue.
    pub submissions: u64,
    /// Waits of the host on the device for a read-back (each one a stall of
    /// the host until the work before it has finished).
    pub blocking_readbacks: u64,
}

impl DeviceCounts {
    /// The counts from `earlier` to `self`.
    pub fn since(self, earlier: DeviceCounts) -> DeviceCounts {
        DeviceCounts {
            submissions: self.submissions - earlier.submissions,
            blocking_readbacks: self.blocking_readbacks - earlier.blocking_readbacks,
        }
    }
}

/// What a device clock starts from (`Stepper::advance_clocked`): where the
/// driver stands (time, Δt in force, steps taken) and the schedule's rules
/// (`driver::schedule::ClockStart::of`: the Δt rule and its update interval,
/// the end time, the loading's ramps).
#[derive(Debug, Clone, PartialEq)]
pub struct ClockStart {
    /// Simulated time, s.
    pub time: f64,
    /// The Δt in force, s (kept until the next update).
    pub dt: f64,
    /// Steps taken (the Δt updates at the multiples of `dt_every`).
    pub step: u64,
    /// The end time in force, s (`Case::end_time`).
    pub end_time: f64,
    pub dt_every: u64,
    /// The adaptive rule `Δt = cfl / max_signal` at each update (else `dt` stays).
    pub adaptive: bool,
    pub cfl: f64,
    /// Δt where the diagnostics report no signal speed, s.
    pub at_rest_dt: f64,
    /// A Δt below this stops the run (time step collapse), s.
    pub min_dt: f64,
    /// The boundary speed and confinement ramps (`Loading::speed_at`,
    /// `confinement_at`).
    pub loading: crate::case::Loading,
}

/// Why a device clock stopped before the steps it was asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum ClockStop {
    /// The end time is reached.
    EndTime,
    /// A Δt update gave this Δt, s, below `ClockStart::min_dt`.
    DtCollapse(f64),
    /// The per-step guard tripped in the last step taken (as
    /// [`SolverError::Guard`]).
    Guard { particle: usize, reason: String },
}

/// What `Stepper::advance_clocked` did: the Δt in force at each step taken
/// (before the clip to the end time), as the device took it, and why it
/// stopped early, if it did. `driver::schedule::follow` makes the steps'
/// controls of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Clocked {
    pub dts: Vec<f64>,
    pub stop: Option<ClockStop>,
}

/// One history row of [`Stepper::advance_rows`]: the Δt in force at each of
/// its steps (as [`Clocked::dts`]) and the diagnostics of the state at its end,
/// reduced on the device in the same submission (`None` where the row ended at
/// a stop of the clock: the caller asks [`Stepper::diagnostics`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClockedRow {
    pub dts: Vec<f64>,
    pub diagnostics: Option<Diagnostics>,
}

/// What `Stepper::advance_rows` did: the rows taken, in order (the last one
/// short where the clock stopped inside it), and why it stopped early.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ClockedRows {
    pub rows: Vec<ClockedRow>,
    pub stop: Option<ClockStop>,
}

/// Errors from a stepper.
#[derive(Debug, Error)]
pub enum SolverError {
    /// The per-step guard stopped the run: `taken` of the steps asked for ran (the
    /// last of them is the one that produced the bad value; 0: the state the call
    /// started from is bad), `particle` is the first bad particle (its index in
    /// the uploaded state).
    #[error("particle {particle}: {reason}")]
    Guard {
        taken: usize,
        particle: usize,
        reason: String,
    },
    #[error("state has {got} particles, the stepper was built for {expected}")]
    SizeMismatch { expected: usize, got: usize },
    #[error("GPU error: {0}")]
    Gpu(String),
    #[error("scene does not fit the adapter: {0}")]
    Limits(String),
    /// The GPU device was lost (driver reset, removed card, `destroy`): nothing
    /// on it can be used any more.
    #[error("the GPU device was lost ({0}); the state on it is gone")]
    DeviceLost(String),
}

/// One solver: upload a state, advance steps under given boundary conditions,
/// reduce diagnostics, download the state (DESIGN.md).
pub trait Stepper {
    fn info(&self) -> BackendInfo;
    fn upload(&mut self, state: &ParticleState) -> Result<(), SolverError>;
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError>;
    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError>;
    fn download(&mut self) -> Result<ParticleState, SolverError>;
    /// Tell the stepper how many steps the run has taken before the state it was
    /// given (after a restart), so step-counted schedules (Shepard) continue.
    fn set_steps_done(&mut self, _steps: u64) {}
    /// Submissions and blocking read-backs since the stepper was made (a
    /// device stepper; `None` on the CPU, which has no device).
    fn device_counts(&self) -> Option<DeviceCounts> {
        None
    }
    /// Whether the stepper controls its steps itself ([`Stepper::advance_clocked`]).
    fn has_clock(&self) -> bool {
        false
    }
    /// Up to `n` steps under the stepper's own clock from `start` (Δt, time,
    /// ramps and end time as `driver::schedule` makes them), without the host
    /// between steps. Only where [`Stepper::has_clock`].
    fn advance_clocked(&mut self, _start: &ClockStart, _n: u64) -> Result<Clocked, SolverError> {
        Err(SolverError::Gpu("this stepper has no clock".into()))
    }
    /// Submit the rows of [`Stepper::advance_rows`] without waiting for them,
    /// from `start` (`None`: behind the batch in flight, where the clock goes
    /// on from its end); [`Stepper::collect_rows`] reads them, oldest batch
    /// first. `Ok(false)`: not submitted (the default: the stepper cannot;
    /// the GPU where the batch would not fit its read-back ring beside the
    /// one in flight): the caller collects first.
    fn submit_rows(
        &mut self,
        _start: Option<&ClockStart>,
        _lens: &[u64],
    ) -> Result<bool, SolverError> {
        Ok(false)
    }
    /// The rows of the oldest batch [`Stepper::submit_rows`] queued. A stop
    /// in it (the end time, a trip, a Δt collapse) drops the batches queued
    /// behind it, which did nothing ([`Stepper::rows_in_flight`] is then 0).
    fn collect_rows(&mut self) -> Result<ClockedRows, SolverError> {
        Err(SolverError::Gpu("this stepper queues no rows".into()))
    }
    /// Batches submitted and not yet collected.
    fn rows_in_flight(&self) -> usize {
        0
    }
    /// Several history rows of `lens` steps each under the stepper's clock from
    /// `start`, with the diagnostics of each row's end state, in as few
    /// submissions and read-backs as the stepper can (the GPU: one of each for
    /// up to `gpu::buffers::MAX_BATCH` steps): [`Stepper::submit_rows`], then
    /// [`Stepper::collect_rows`]. An error where nothing is in flight and the
    /// stepper takes no rows (one without a clock).
    fn advance_rows(
        &mut self,
        start: &ClockStart,
        lens: &[u64],
    ) -> Result<ClockedRows, SolverError> {
        if !self.submit_rows(Some(start), lens)? {
            return Err(SolverError::Gpu("this stepper takes no rows".into()));
        }
        self.collect_rows()
    }
}
