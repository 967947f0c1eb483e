//! The material (`material`): preset, constitutive model, damage update and regularisation.

use super::presets::{self, MaterialPreset};
use serde::{Deserialize, Serialize};

/// The material: a preset, the constitutive model, and any overridden constants.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSpec {
    /// Named preset whose constants are the starting point (`granite`).
    #[serde(default)]
    pub preset: Option<MaterialPreset>,
    /// Constitutive model.
    pub model: MaterialModel,
    /// How the return of `utss-damage` integrates the damage (default
    /// `implicit`); see [`DamageUpdate`].
    #[serde(default)]
    pub damage_update: DamageUpdate,
    /// Regularisation of the softening of `utss-damage` (default `none`); see
    /// [`Regularisation`].
    #[serde(default)]
    pub regularisation: Regularisation,
    /// What `utss-damage` does to a particle beyond its hydrostatic tensile limit
    /// `σm > pT (1 − D)` (default `cutoff`); see [`TensileFailure`].
    #[serde(default)]
    pub tensile_failure: TensileFailure,
    /// Any preset constant may be overridden here (SI units).
    #[serde(flatten)]
    pub overrides: presets::MaterialOverrides,
}

/// How the radial return of `utss-damage` integrates the damage D over a step
/// (MODEL.md 5.3-5.4; `physics::strength::Strength::return_map`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DamageUpdate {
    /// Backward Euler in D: find Δεp with
    /// `σeff_tr − 3G Δεp = sqrt(3/2) r(σm, θ, D_old + Δεp/εpf)`, so the returned
    /// state lies on the surface of the updated damage.
    #[default]
    Implicit,
    /// The thesis' scheme (3.79-3.80): the return is perfectly plastic onto the
    /// surface at D_old, `Δεp = (σeff_tr − sqrt(3/2) r(σm, θ, D_old))/(3G)`, then
    /// `D = min(D_old + Δεp/εpf, 1)`.
    Explicit,
}

/// What `utss-damage` does to a particle whose trial mean stress exceeds its
/// hydrostatic tensile limit `pT (1 − D)` (MODEL.md 5.5;
/// `physics::strength::Strength::tension_return`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum TensileFailure {
    /// The pressure cutoff of the thesis: `D = 1`, `σm = 0`, `S = 0` in one step.
    #[default]
    Cutoff,
    /// Linear tension softening of the limit, a smeared (crack-band) tensile
    /// crack after Bažant & Oh 1983 ("Crack band theory for fracture of
    /// concrete", Matériaux et Constructions 16, 155-177), here on the
    /// hydrostatic limit of the UTSS surface: the volumetric strain beyond the
    /// limit is inelastic, `Δεv` with `σm = σm_tr − K Δεv`, and drives the damage,
    /// `D += Δεv/εtf`, so that the limit `pT (1 − D)` falls linearly to zero over
    /// the tensile fracture strain `εtf`, taken as the shear law's fracture
    /// strain at `σm = 0` (`D1`, times the crack band's `l_c/dx` where
    /// `material.regularisation` is `crack-band`: the energy per unit crack area
    /// `dx pT εtf / 2 = l_c pT D1 / 2` then does not depend on dx). Implicit in D
    /// (closed form; under either `damage_update`) and capped by the damage-rate
    /// limit. Where `pT/εtf ≥ K` the softening branch snaps back (Bažant & Oh's
    /// limit on the band width) and the particle fails in one step, as with
    /// `cutoff`.
    Softening,
}

/// Regularisation of the softening of `utss-damage`, so that the result does not
/// depend on the particle spacing dx in the way a local softening law does.
///
/// - `none`: the local law (εpf = D1 (1 − p*)^D2, 3.59).
/// - `crack-band` (Bažant & Oh 1983, "Crack band theory for fracture of
///   concrete", Matériaux et Constructions 16, 155-177): the fracture strain is
///   scaled by `length / dx`, εpf = (l_c/dx) D1 (1 − p*)^D2, taking the band in
///   which a crack localises as one particle row, h_band = dx. Along any strain
///   path the softening stress is a function of D alone, so the energy per unit
///   volume dissipated to D = 1, ∫σ:dεp = ∫σeff εpf dD, scales with εpf and the
///   energy per unit crack area G_f = h_band ∫σ:dεp does not depend on dx: it is
///   that of the local law in a band of width l_c. The softening modulus
///   H = σc (r/rc)(σi* − σf*)/εpf is multiplied by dx/l_c. Where H > 3G (the
///   snap-back of a brittle particle: with D1 = 1.748e-4 at low confinement, and
///   for the calibrated minerals by far) no strain-driven return can follow the
///   softening and the particle fails in one step whatever the law, with less
///   energy than G_f; the band length flattens the slope below 3G where
///   l_c/dx > H/(3G) (Bažant & Oh's limit on the element size), which is what a
///   regularised brittle run needs.
/// - `damage-rate` (delay damage: Allix & Deü 1997, "Delayed-damage modelling for
///   fracture prediction of laminated composites under dynamic loading",
///   Engineering Transactions 45; Suffis, Lubrecht & Combescure 2003,
///   "Damage model with delay effect: analytical and numerical studies of the
///   evolution of the characteristic damage length", Int. J. Solids Struct. 40,
///   3463-3476): the damage rate is bounded, dD/dt ≤ 1/τc, i.e. ΔD ≤ Δt/τc in
///   every return (implicit or explicit); the return then lands on the surface at
///   the capped damage. In the snap-back regime this bounds ΔD per step (a
///   particle needs at least τc to fail), and it gives a rate effect of its own:
///   the strain added while D grows scales with ε̇ τc. It regularises through a
///   length c τc (c the wave speed) in a structure, not at a stress point: a
///   stress point's dissipated energy per volume is independent of dx, so its
///   G_f = dx ∫σ:dεp is not. The tensile cutoff (σm > pT (1 − D) sets D = 1)
///   is not rate limited.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Regularisation {
    /// The local law.
    #[default]
    None,
    /// Crack band: εpf scaled by `length / dx`.
    CrackBand {
        /// Band length l_c, m, in (0, 10].
        length: f64,
    },
    /// Delay damage: ΔD ≤ Δt / `time` per step.
    DamageRate {
        /// Characteristic time τc, s, in (0, 1].
        time: f64,
        /// Where the limit acts (default `all`); see [`DamageRateScope`].
        #[serde(default)]
        scope: DamageRateScope,
    },
}

/// Where the damage-rate limit of `material.regularisation` acts.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DamageRateScope {
    /// Every return.
    #[default]
    All,
    /// Only returns whose trial state has a tensile major principal stress,
    /// `σ1 = σm + (2/3) σeff cos θ > 0` (θ the Lode angle, 0 on the tensile
    /// meridian), and the hydrostatic tension branch: damage by tensile
    /// cracking is delayed, damage under all-compressive stress is not. The
    /// reading behind it: a tensile crack grows at a bounded speed, so its
    /// damage takes a time (the delay-damage models' τc; Denoual & Hild 2000,
    /// "A damage model for the dynamic fragmentation of brittle solids",
    /// Comput. Methods Appl. Mech. Engrg. 183, 247-258, make the tensile
    /// damage rate follow from the crack speed), while the compressive rate
    /// effect at these rates is carried by inertia and confinement, as the
    /// thesis' rate-independent law shows for its compressive DIF.
    Tension,
}

impl MaterialSpec {
    /// The resolved damage law at lattice spacing `dx` (what `particle_strength`
    /// reads from [`MaterialProperties`]).
    pub fn damage_law(&self, dx: f64) -> presets::DamageLaw {
        let (scale, time, scope) = match self.regularisation {
            Regularisation::None => (1.0, 0.0, DamageRateScope::All),
            Regularisation::CrackBand { length } => (length / dx, 0.0, DamageRateScope::All),
            Regularisation::DamageRate { time, scope } => (1.0, time, scope),
        };
        presets::DamageLaw {
            update: self.damage_update,
            fracture_strain_scale: scale,
            damage_rate_time: time,
            damage_rate_tension_only: scope == DamageRateScope::Tension,
            tension_softening: self.tensile_failure == TensileFailure::Softening,
        }
    }
}

/// Constitutive model.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum MaterialModel {
    /// Linear elastic: rate-form linear EOS for the mean stress, Hooke/Jaumann for
    /// the deviator (MODEL.md 4).
    Elastic,
    /// UTSS elasto-plastic damage model with the pressure cutoff (MODEL.md 5).
    UtssDamage,
}

impl MaterialModel {
    /// Whether a material of this model can fail (carry damage up to D = 1), so
    /// that a run has a strength to report: the one place that decides it (the
    /// strength model's passes, the summary's `tensile_strength` and the run
    /// line's labels). An elastic material only has a peak force and a nominal
    /// stress.
    pub fn can_fail(self) -> bool {
        match self {
            MaterialModel::Elastic => false,
            MaterialModel::UtssDamage => true,
        }
    }
}
