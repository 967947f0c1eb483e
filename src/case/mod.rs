//! The case format (DESIGN.md "The case format"): serde types with
//! `deny_unknown_fields`, named enums, SI units, defaults, validation and the
//! `--set PATH=VALUE` override.
//!
//! A case is read in three steps: parse the JSON into a `serde_json::Value`,
//! apply the `--set` overrides to that value, then deserialize it into [`Case`]
//! (with `serde_path_to_error`, so a type error names the field's full path) and
//! [`Case::validate`] it (ranges, finiteness, consistency).

mod presets;
mod validate;

pub use presets::{DamageLaw, MaterialOverrides, MaterialPreset, MaterialProperties, Mineral};
pub use validate::CaseError;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// One scene: geometry, material, loading, numerics, run control and output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name, used for the default output folder `out/<name>`.
    pub name: String,
    /// Where the scene and its numbers come from (free text).
    #[serde(default)]
    pub description: String,
    /// Spatial model: `2d-plane-stress`, `2d-plane-strain` or `3d`.
    pub dimension: Dimension,
    /// Out-of-plane thickness of a 2-D model, m (ignored in 3-D).
    #[serde(default = "default_thickness")]
    pub thickness: f64,
    pub geometry: Geometry,
    pub particles: ParticleSpec,
    pub material: MaterialSpec,
    #[serde(default)]
    pub heterogeneity: Heterogeneity,
    pub loading: Loading,
    /// Initial velocity field of the specimen (default: at rest).
    #[serde(default)]
    pub initial: Initial,
    #[serde(default)]
    pub numerics: Numerics,
    pub run: RunSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

fn default_thickness() -> f64 {
    1.0
}

/// The spatial model (MODEL.md 4).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub enum Dimension {
    /// 2-D with `σ_zz = 0`.
    #[serde(rename = "2d-plane-stress")]
    PlaneStress,
    /// 2-D with `ε_zz = 0` (`S_zz` carried).
    #[serde(rename = "2d-plane-strain")]
    PlaneStrain,
    /// Full 3-D.
    #[serde(rename = "3d")]
    Three,
}

impl Dimension {
    /// Number of spatial dimensions the particles move in.
    pub fn dims(self) -> usize {
        match self {
            Dimension::Three => 3,
            _ => 2,
        }
    }
    /// The axis of loading: y in 2-D, z in 3-D (DESIGN.md).
    pub fn load_axis(self) -> usize {
        self.dims() - 1
    }
    pub fn label(self) -> &'static str {
        match self {
            Dimension::PlaneStress => "2d-plane-stress",
            Dimension::PlaneStrain => "2d-plane-strain",
            Dimension::Three => "3d",
        }
    }
}

/// Specimen shape, centred on the origin; the load axis is the last one.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Geometry {
    /// Rectangle (2 sizes) or prism (3 sizes), m.
    Box { size: Vec<f64> },
    /// 2-D disc of the given diameter, m.
    Disc { diameter: f64 },
    /// 3-D cylinder with its axis along z, m.
    Cylinder { diameter: f64, height: f64 },
    /// Several free bodies of one material, each filled on its own copy of the
    /// case's lattice shifted to its centre and given its own initial velocity
    /// (the colliding rubber rings of Monaghan 2000, J. Comput. Phys. 159,
    /// 290-311, and Gray, Monaghan & Swift 2001; a projectile and a target).
    /// 2-D only; `loading.kind` must be `none`.
    Bodies { bodies: Vec<Body> },
}

/// One body of a `bodies` geometry: a shape centred on `centre`, moving with
/// `velocity` (both default to zero, one component per dimension).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "shape", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Body {
    /// Rectangle of edges `size`, m (cell-centred lattice like a `box`).
    Box {
        size: Vec<f64>,
        #[serde(default)]
        centre: Vec<f64>,
        #[serde(default)]
        velocity: Vec<f64>,
    },
    /// Disc of the given diameter, m (node-centred lattice like a `disc`).
    Disc {
        diameter: f64,
        #[serde(default)]
        centre: Vec<f64>,
        #[serde(default)]
        velocity: Vec<f64>,
    },
    /// Ring of radii `inner` < `outer`, m: the disc lattice with `r >= inner`.
    Annulus {
        inner: f64,
        outer: f64,
        #[serde(default)]
        centre: Vec<f64>,
        #[serde(default)]
        velocity: Vec<f64>,
    },
}

impl Body {
    /// The body's centre, m (zero components where not given).
    pub fn centre(&self) -> [f64; 3] {
        let c = match self {
            Body::Box { centre, .. } | Body::Disc { centre, .. } | Body::Annulus { centre, .. } => {
                centre
            }
        };
        padded(c)
    }
    /// The body's initial velocity, m/s (zero components where not given).
    pub fn velocity(&self) -> [f64; 3] {
        let v = match self {
            Body::Box { velocity, .. }
            | Body::Disc { velocity, .. }
            | Body::Annulus { velocity, .. } => velocity,
        };
        padded(v)
    }
    /// Edges of the body's bounding box in x and y, m.
    pub fn extents(&self) -> [f64; 2] {
        match self {
            Body::Box { size, .. } => [
                size.first().copied().unwrap_or(0.0),
                size.get(1).copied().unwrap_or(0.0),
            ],
            Body::Disc { diameter, .. } => [*diameter; 2],
            Body::Annulus { outer, .. } => [2.0 * outer; 2],
        }
    }
    /// Area of the body, m².
    pub fn area(&self) -> f64 {
        let quarter_pi = 0.25 * std::f64::consts::PI;
        match self {
            Body::Box { size, .. } => size.iter().product(),
            Body::Disc { diameter, .. } => quarter_pi * diameter * diameter,
            Body::Annulus { inner, outer, .. } => {
                4.0 * quarter_pi * (outer * outer - inner * inner)
            }
        }
    }
    /// Smallest extent of the body's material, m (an annulus: its wall).
    pub fn smallest_extent(&self) -> f64 {
        match self {
            Body::Annulus { inner, outer, .. } => outer - inner,
            _ => {
                let [a, b] = self.extents();
                a.min(b)
            }
        }
    }
    /// The bounding box `[[xmin, ymin], [xmax, ymax]]`, m.
    pub fn bounds(&self) -> [[f64; 2]; 2] {
        let c = self.centre();
        let [a, b] = self.extents();
        [
            [c[0] - 0.5 * a, c[1] - 0.5 * b],
            [c[0] + 0.5 * a, c[1] + 0.5 * b],
        ]
    }
}

/// Up to three components of `v`, zero-padded.
fn padded(v: &[f64]) -> [f64; 3] {
    let mut out = [0.0; 3];
    for (o, x) in out.iter_mut().zip(v) {
        *o = *x;
    }
    out
}

/// The bounding box `[[xmin, ymin], [xmax, ymax]]` of all bodies, m.
pub fn bodies_bounds(bodies: &[Body]) -> [[f64; 2]; 2] {
    let mut b = [[f64::INFINITY; 2], [f64::NEG_INFINITY; 2]];
    for body in bodies {
        let [lo, hi] = body.bounds();
        for d in 0..2 {
            b[0][d] = b[0][d].min(lo[d]);
            b[1][d] = b[1][d].max(hi[d]);
        }
    }
    b
}

/// Lattice spacing and smoothing length.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Lattice spacing dx, m.
    pub spacing: f64,
    /// Smoothing length over spacing, h/dx (MODEL.md 1; thesis: 1.0).
    #[serde(default = "default_h_over_dx")]
    pub h_over_dx: f64,
}

fn default_h_over_dx() -> f64 {
    1.0
}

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
    },
}

impl MaterialSpec {
    /// The resolved damage law at lattice spacing `dx` (what `particle_strength`
    /// reads from [`MaterialProperties`]).
    pub fn damage_law(&self, dx: f64) -> presets::DamageLaw {
        let (scale, time) = match self.regularisation {
            Regularisation::None => (1.0, 0.0),
            Regularisation::CrackBand { length } => (length / dx, 0.0),
            Regularisation::DamageRate { time } => (1.0, time),
        };
        presets::DamageLaw {
            update: self.damage_update,
            fracture_strain_scale: scale,
            damage_rate_time: time,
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

/// Per-particle heterogeneity of the material (MODEL.md 10).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Heterogeneity {
    /// Homogeneous.
    #[default]
    None,
    /// Model I: a Weibull strength factor per particle (MODEL.md 10.1).
    Weibull {
        /// Weibull shape m (the "homogeneous index"; thesis: 3, 5, 10, 50).
        shape: f64,
        /// Seed of the ChaCha8 stream.
        #[serde(default)]
        seed: u64,
        #[serde(default)]
        normalisation: WeibullNormalisation,
        /// Optional Weibull scatter of the elastic moduli (MODEL.md 10.1
        /// [choice]: off by default, so only the strengths vary).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        moduli: Option<WeibullModuli>,
        /// Weakest-link volume scaling of the strength factors (Weibull 1939,
        /// 1951): the spacing at which the drawn Weibull scale holds, m. A
        /// particle of volume V = dx^D (D = 2 in 2-D: the slab thickness is the
        /// same at every spacing and cancels; D = 3 in 3-D) gets its factor
        /// multiplied by (V_ref/V)^{1/m} = (reference_spacing/dx)^{D/m}, so a
        /// case calibrated at one spacing keeps its strengths at another.
        /// Absent: no scaling (the factors as drawn). Range (0, +inf).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference_spacing: Option<f64>,
    },
    /// Model II: a polycrystalline mineral microstructure (MODEL.md 10.2): grains
    /// are the Voronoi cells of a jittered lattice of generator points, each grain
    /// one mineral with its own elastic constants, density and Weibull shape
    /// (`setup::microstructure`).
    Voronoi {
        /// Lattice edge a of the generator lattice, m (thesis 3-D: 4 mm).
        grain_size: f64,
        /// Jitter δ: each generator coordinate moves uniformly within ±δ, m
        /// (thesis 3-D: 1 mm); δ < a/2.
        jitter: f64,
        /// Seed of the ChaCha8 streams (generators, mineral draw, strengths).
        #[serde(default)]
        seed: u64,
        /// Largest allowed |realised − target| of every mineral's particle-count
        /// fraction (MODEL.md 10.2: e.g. 1 %).
        #[serde(default = "default_fraction_tolerance")]
        fraction_tolerance: f64,
        /// The minerals, each at most once; fractions sum to 1.
        minerals: Vec<MineralSpec>,
        /// Cut the specimen from a larger parent block (thesis ch. 9: the
        /// cylinders cut from the top and bottom of a 50 x 50 x 100 mm prism):
        /// the generators and the mineral draw belong to the parent, and every
        /// specimen particle keeps the grain, mineral and strength factor of the
        /// same point of the parent. Absent: the microstructure is the
        /// specimen's own.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        parent: Option<ParentBlock>,
        /// Weakest-link volume scaling of the strength factors, per mineral (Weibull 1939,
        /// 1951): the spacing at which the drawn Weibull scale holds, m. A
        /// particle of volume V = dx^D (D = 2 in 2-D: the slab thickness is the
        /// same at every spacing and cancels; D = 3 in 3-D) gets its factor
        /// multiplied by (V_ref/V)^{1/m_k} = (reference_spacing/dx)^{D/m_k}, with m_k its
        /// mineral's Weibull shape, so a
        /// case calibrated at one spacing keeps its strengths at another.
        /// Absent: no scaling (the factors as drawn). Range (0, +inf).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference_spacing: Option<f64>,
    },
}

impl Heterogeneity {
    /// `heterogeneity.reference_spacing` of a `weibull` or `voronoi` block (the
    /// weakest-link volume scaling of the strength factors), m; `None` where
    /// absent or homogeneous.
    pub fn reference_spacing(&self) -> Option<f64> {
        match self {
            Heterogeneity::None => None,
            Heterogeneity::Weibull {
                reference_spacing, ..
            }
            | Heterogeneity::Voronoi {
                reference_spacing, ..
            } => *reference_spacing,
        }
    }

    /// The Weibull shape of the strength factors of every particle `material`
    /// index: model I's one shape, or one per mineral; empty where homogeneous.
    pub fn strength_shapes(&self) -> Vec<f64> {
        match self {
            Heterogeneity::None => Vec::new(),
            Heterogeneity::Weibull { shape, .. } => vec![*shape],
            Heterogeneity::Voronoi { minerals, .. } => {
                minerals.iter().map(|m| m.weibull_shape).collect()
            }
        }
    }
}

/// The parent block a specimen is cut from (`heterogeneity.parent`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParentBlock {
    /// Edge lengths of the parent box, one per dimension (the load axis last),
    /// m; filled with the case's particle lattice like a `box` geometry.
    pub size: Vec<f64>,
    /// Where the specimen's centre sits in the parent's frame (origin at the
    /// parent's centre), m, one per dimension; default the centre. Rounded to
    /// the nearest position that puts the specimen's particles on the parent's
    /// particle lattice (a shift below dx/2 per axis; `rocksph check` prints
    /// the offset used).
    #[serde(default)]
    pub offset: Vec<f64>,
}

fn default_fraction_tolerance() -> f64 {
    0.01
}

/// One mineral of a Voronoi microstructure: a preset, its target volume fraction,
/// its Weibull shape, and any constants overridden.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MineralSpec {
    /// Mineral preset (`feldspar`, `quartz`, `biotite`; presets.rs).
    pub mineral: Mineral,
    /// Target volume fraction ∈ (0, 1].
    pub fraction: f64,
    /// Weibull shape m of the strength factors of this mineral's particles.
    pub weibull_shape: f64,
    /// Any material constant may be overridden here (SI units).
    #[serde(flatten)]
    pub overrides: presets::MaterialOverrides,
}

/// The Weibull scatter of the elastic moduli of heterogeneity model I: particle i's
/// bulk and shear moduli K and G are multiplied by its own factor `f_i` (so E
/// scales with it, Poisson's ratio and the density are kept, and the wave speed
/// scales as √f_i). The factors come from their own ChaCha8 stream of the case's
/// seed (stream 1), independent of the strength factors (stream 0).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WeibullModuli {
    /// Weibull shape of the modulus factors.
    pub shape: f64,
    /// Scale of the factors; unit mean by default, so that the mean modulus is
    /// the material's (unlike the strengths, whose thesis default is unit scale).
    #[serde(default = "unit_mean")]
    pub normalisation: WeibullNormalisation,
}

fn unit_mean() -> WeibullNormalisation {
    WeibullNormalisation::UnitMean
}

/// Scale of the Weibull strength factors.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WeibullNormalisation {
    /// Scale 1 (the thesis): mean Γ(1 + 1/m).
    #[default]
    UnitScale,
    /// Mean 1: scale 1/Γ(1 + 1/m).
    UnitMean,
}

/// Side of a platen that may move laterally.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Lateral {
    /// Platen particles' lateral velocity follows the SPH momentum equation
    /// (no lateral restraint from the platen: a frictionless platen).
    #[default]
    Free,
    /// Platen particles' lateral velocity is held at zero (a bonded platen).
    Fixed,
}

/// Which way the loading boundaries move along the load axis (MODEL.md 8).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum LoadDirection {
    /// The boundaries approach: the top moves with `−v(t)`, the bottom with `+v(t)`.
    #[default]
    Compression,
    /// Direct tension: the platens are bonded to the specimen (they transmit the
    /// normal traction whatever its sign, `cpu::boundary`) and pulled apart: the
    /// top moves with `+v(t)`, the bottom with `−v(t)`. Platens only.
    Tension,
}

impl LoadDirection {
    /// The sign of the boundary speed handed to the steppers: +1 when the
    /// boundaries approach, −1 when they separate.
    pub fn sign(self) -> f64 {
        match self {
            LoadDirection::Compression => 1.0,
            LoadDirection::Tension => -1.0,
        }
    }
}

/// How the specimen is loaded (MODEL.md 8).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Loading {
    /// Rigid particle layers added outside the top and bottom faces; the top moves
    /// with `-v(t)`, the bottom with `+v(t)` along the load axis (reversed with
    /// `direction = "tension"`).
    Platens {
        /// Final platen speed v0, m/s (nominal strain rate 2 v0 / L).
        v0: f64,
        /// `"compression"` (default) or `"tension"` (platens bonded and pulled
        /// apart).
        #[serde(default)]
        direction: LoadDirection,
        /// Ramp time t0 of `v(t) = v0 t/t0`, s.
        #[serde(default = "default_ramp_time")]
        ramp_time: f64,
        /// Number of particle layers per platen (default: enough to cover 2h).
        #[serde(default)]
        layers: Option<u32>,
        #[serde(default)]
        lateral: Lateral,
        /// Lateral confining traction on the side faces, Pa, positive in
        /// compression, ramped like the platen velocity.
        #[serde(default)]
        confinement: f64,
    },
    /// A disc loaded along its vertical diameter: the particles within a small arc
    /// at each end move with `∓v(t)` (MODEL.md 8, thesis 3.1.7).
    Diametral {
        v0: f64,
        /// Only `"compression"` (the default): a Brazilian disc is split by
        /// pressing it along a diameter (`case::validate`).
        #[serde(default)]
        direction: LoadDirection,
        #[serde(default = "default_ramp_time")]
        ramp_time: f64,
        /// Full angle 2α of each loaded arc, degrees.
        #[serde(default = "default_arc_degrees")]
        arc_degrees: f64,
        /// Radial depth of the loaded region, in particle layers from the rim.
        #[serde(default = "default_arc_layers")]
        layers: u32,
    },
    /// A cantilever clamp: the specimen particles of a box within `length` of its
    /// −x face are held still in every component (they are the bottom group, at
    /// boundary speed 0); their stress evolves from their free neighbours' motion.
    /// This is the clamp of the oscillating plate of Gray, Monaghan & Swift (2001,
    /// Comput. Methods Appl. Mech. Engrg. 190, 6641-6662, the oscillating plate), whose plate is
    /// held by fixed particles over its first few columns.
    Clamped {
        /// Clamped length along x from the −x face, m; the free length is
        /// `geometry.size[0] − length`.
        length: f64,
    },
    /// No loading: a free body (for conservation and free-vibration scenes).
    None,
}

fn default_ramp_time() -> f64 {
    5.0e-5
}
fn default_arc_degrees() -> f64 {
    10.0
}
fn default_arc_layers() -> u32 {
    2
}

impl Loading {
    /// Whether boundaries load the specimen (platens or loaded arcs), so that a
    /// run has a boundary stress and a peak; a clamp or a free scene has neither.
    pub fn loads_specimen(&self) -> bool {
        matches!(self, Loading::Platens { .. } | Loading::Diametral { .. })
    }
    pub fn v0(&self) -> f64 {
        match self {
            Loading::Platens { v0, .. } | Loading::Diametral { v0, .. } => *v0,
            Loading::Clamped { .. } | Loading::None => 0.0,
        }
    }
    pub fn ramp_time(&self) -> f64 {
        match self {
            Loading::Platens { ramp_time, .. } | Loading::Diametral { ramp_time, .. } => *ramp_time,
            Loading::Clamped { .. } | Loading::None => 0.0,
        }
    }
    /// The case-file name of the kind (`loading.kind`).
    pub fn kind(&self) -> &'static str {
        match self {
            Loading::Platens { .. } => "platens",
            Loading::Diametral { .. } => "diametral",
            Loading::Clamped { .. } => "clamped",
            Loading::None => "none",
        }
    }
    /// Which way the boundaries move (compression for a clamp or a free scene).
    pub fn direction(&self) -> LoadDirection {
        match self {
            Loading::Platens { direction, .. } | Loading::Diametral { direction, .. } => *direction,
            Loading::Clamped { .. } | Loading::None => LoadDirection::Compression,
        }
    }
    /// Signed boundary speed `±v(t)`, `v(t) = v0 min(t/t0, 1)` (MODEL.md 8):
    /// positive when the boundaries approach (compression), negative when they are
    /// pulled apart (tension). The steppers move the top group with minus this
    /// speed and the bottom group with plus it, so the sign alone reverses the
    /// motion on both paths.
    pub fn speed_at(&self, t: f64) -> f64 {
        let v = ramp(self.v0(), self.ramp_time(), t);
        match self.direction() {
            LoadDirection::Compression => v,
            LoadDirection::Tension => -v,
        }
    }
    /// Ramped confining traction, Pa (compression positive).
    pub fn confinement_at(&self, t: f64) -> f64 {
        match self {
            Loading::Platens {
                confinement,
                ramp_time,
                ..
            } => ramp(*confinement, *ramp_time, t),
            _ => 0.0,
        }
    }
}

/// `value · min(t/t0, 1)`, with `t0 = 0` meaning an immediate step.
pub fn ramp(value: f64, t0: f64, t: f64) -> f64 {
    if t0 <= 0.0 || t >= t0 {
        value
    } else {
        value * (t / t0).max(0.0)
    }
}

/// Initial velocity of the specimen particles: `v = velocity + gradient · (x - centre)`
/// with `centre` the specimen's centre (the origin).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Initial {
    /// Uniform velocity, m/s (2 or 3 components).
    #[serde(default)]
    pub velocity: Option<Vec<f64>>,
    /// Velocity gradient ∂v_a/∂x_b, 1/s (rows a; 2x2 or 3x3).
    #[serde(default)]
    pub velocity_gradient: Option<Vec<Vec<f64>>>,
    /// A vibration mode shape added to the velocity (needs `loading.kind =
    /// "clamped"`).
    #[serde(default)]
    pub mode: Option<InitialMode>,
}

/// An initial velocity in the shape of a vibration mode.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum InitialMode {
    /// The first bending mode of a clamped-free beam along x, transverse velocity
    /// along the load axis: `v(x) = tip_speed · F(s)/F(L)` with `s` the distance
    /// from the clamp face, `L` the free length, `k = kl/L` and
    /// `F(s) = (cos kL + cosh kL)(cosh ks − cos ks) + (sin kL − sinh kL)(sinh ks − sin ks)`
    /// (Gray, Monaghan & Swift 2001, the oscillating plate; F(0) = F'(0) = 0, and
    /// F''(L) = 0 where cos kL cosh kL = −1, first root kL = 1.875104).
    Cantilever {
        /// k L of the mode (first mode: 1.875104).
        #[serde(default = "default_kl")]
        kl: f64,
        /// Transverse speed of the free end, m/s (Gray et al. give it as a
        /// fraction V_f of the sound speed).
        tip_speed: f64,
    },
}

fn default_kl() -> f64 {
    1.875104
}

impl InitialMode {
    /// Transverse velocity at distance `s` from the clamp of a free length `l`.
    pub fn velocity(&self, s: f64, l: f64) -> f64 {
        match self {
            InitialMode::Cantilever { kl, tip_speed } => {
                let k = kl / l;
                let f = |s: f64| {
                    (kl.cos() + kl.cosh()) * ((k * s).cosh() - (k * s).cos())
                        + (kl.sin() - kl.sinh()) * ((k * s).sinh() - (k * s).sin())
                };
                tip_speed * f(s) / f(l)
            }
        }
    }
}

/// Kernel-gradient correction (MODEL.md 3a).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelCorrection {
    /// Corrected velocity gradient and momentum (the default).
    #[default]
    Full,
    /// Plain SPH, as in the thesis.
    None,
}

/// Numerical options (MODEL.md 3, 6, 7).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Courant number ξ of `Δt = ξ min h/(c + |v|)`.
    pub cfl: f64,
    /// Re-evaluate Δt every this many steps.
    pub dt_every: u32,
    /// Artificial viscosity α (linear term).
    pub av_alpha: f64,
    /// Artificial viscosity β (quadratic term).
    pub av_beta: f64,
    /// Viscosity singularity guard η/h (η = 0.1 h).
    pub av_eta: f64,
    /// Conservative smoothing coefficient α_cs ∈ [0, 0.5] (0 = off).
    pub smoothing: f64,
    /// Shepard density re-initialisation every this many steps (0 = off).
    pub shepard_every: u32,
    pub kernel_correction: KernelCorrection,
    /// Smallest eigenvalue of M below which a particle falls back to the plain
    /// gradient (MODEL.md 3a).
    pub correction_min_eigenvalue: f64,
    /// Integrate the energy equation (3.39); off for the linear EOS, which does not
    /// use e.
    pub energy: bool,
    /// Jaumann rotation terms in the deviatoric update.
    pub rotation: bool,
    /// Monaghan's artificial stress coefficient ε against the tensile
    /// instability (Gray, Monaghan & Swift 2001: 0.3; `physics::artificial_stress`);
    /// 0 = off. 2-D only.
    pub artificial_stress: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cfl: 0.3,
            dt_every: 10,
            av_alpha: 1.0,
            av_beta: 2.0,
            av_eta: 0.1,
            smoothing: 0.0,
            shepard_every: 0,
            kernel_correction: KernelCorrection::Full,
            correction_min_eigenvalue: 0.05,
            energy: false,
            rotation: true,
            artificial_stress: 0.0,
        }
    }
}

/// Run control and stop criteria.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated end time, s.
    pub end_time: f64,
    /// Stop when the nominal axial strain reaches this value.
    #[serde(default)]
    pub end_strain: Option<f64>,
    /// Stop when, after the peak, `stress_avg` falls below this fraction of it.
    #[serde(default)]
    pub stop_after_peak_fraction: Option<f64>,
    /// Hard cap on the number of steps.
    #[serde(default)]
    pub max_steps: Option<u64>,
    /// Where a run is stopped as numerically failed (failure detection: the per-step guard).
    #[serde(default)]
    pub limits: RunLimits,
}

/// The per-step guard's limits (failure detection): a particle with a non-finite field, a
/// speed over `max_speed` or a density ratio `ρ/ρ0` outside `density_ratio` stops
/// the run at the step where it happens; so does a Δt below `min_dt_fraction` of
/// the at-rest `Δt = ξ h / c0`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RunLimits {
    /// Largest particle speed, m/s; `null`: the largest material sound speed c0
    /// (no particle of a solid outruns its sound speed in a run that is still
    /// sound, and a blow-up passes it within a few steps).
    pub max_speed: Option<f64>,
    /// Allowed range [low, high] of `ρ/ρ0`. The default [0.5, 2] is far outside
    /// what rock reaches (ρ/ρ0 = 1.01 is already p ≈ K/100 ≈ 0.3 GPa). A failed
    /// particle (D = 1) is held only to `high` (`cpu::guard`).
    pub density_ratio: [f64; 2],
    /// Smallest allowed Δt as a fraction of the at-rest Δt.
    pub min_dt_fraction: f64,
}

impl Default for RunLimits {
    fn default() -> Self {
        RunLimits {
            max_speed: None,
            density_ratio: [0.5, 2.0],
            min_dt_fraction: 1.0e-3,
        }
    }
}

/// The region over which the history's `mean_pressure` (and so the summary's
/// `pressure_at_peak`, whose ratio between strain rates is the thesis' DIFp) is
/// averaged. The thesis averages the pressure over a central region of the
/// specimen (its figure 4-30, whose chapter is missing from the extract, so the
/// region's size is a parameter here).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PressureRegion {
    /// Every specimen particle (the default).
    #[default]
    Whole,
    /// The specimen particles whose reference position lies in the central part
    /// of the specimen, scaled by `fraction` about its centre (the origin): for a
    /// box `|x_k| ≤ fraction · size_k / 2` on every axis; for a disc
    /// `r ≤ fraction · D / 2`; for a cylinder both, radially and along the axis.
    Central {
        /// Linear fraction of the specimen's extent, in (0, 1].
        fraction: f64,
    },
}

impl PressureRegion {
    /// Whether a particle at reference position `x` counts in the mean pressure
    /// of a specimen of `geometry` (one rule for both paths: the GPU takes it as a
    /// per-particle flag from the host).
    pub fn contains(&self, geometry: &Geometry, x: &[f64; 3]) -> bool {
        let f = match self {
            PressureRegion::Whole => return true,
            PressureRegion::Central { fraction } => *fraction,
        };
        let radial = |d: f64| x[0] * x[0] + x[1] * x[1] <= (0.5 * f * d).powi(2);
        match geometry {
            Geometry::Box { size } => size
                .iter()
                .enumerate()
                .all(|(k, s)| x[k].abs() <= 0.5 * f * s),
            Geometry::Disc { diameter } => radial(*diameter),
            Geometry::Cylinder { diameter, height } => {
                radial(*diameter) && x[2].abs() <= 0.5 * f * height
            }
            // Refused by validation (free bodies have no specimen centre).
            Geometry::Bodies { .. } => true,
        }
    }
}

/// Output schedule.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// A `history.csv` row every this many steps.
    pub history_every: u32,
    /// A VTK snapshot every this many steps (0 = only the first and last).
    pub vtk_every: u32,
    /// A checkpoint at the first history row at least this many steps after the
    /// last one (0 = by wall time only).
    pub checkpoint_every: u64,
    /// A checkpoint at the first history row at least this many wall-clock minutes
    /// after the last one (0 = by steps only).
    pub checkpoint_minutes: f64,
    /// Where `mean_pressure` is averaged: `{"kind": "whole"}` (default) or
    /// `{"kind": "central", "fraction": f}`.
    pub pressure_region: PressureRegion,
    /// Precision of the snapshots' real-valued fields and points: `"f32"` or
    /// `"f64"`. Unset, it follows the backend when the run starts: f32 on the GPU
    /// (whose state is f32 anyway), f64 on the CPU reference (as before); the run
    /// records the value it used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vtk_precision: Option<VtkPrecision>,
    /// The point fields the snapshots carry, by name (`output::vtk::VTK_FIELDS`);
    /// unset: all of them. Positions are always written.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vtk_fields: Option<Vec<String>>,
}

/// Precision of the real-valued arrays of a VTK snapshot.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum VtkPrecision {
    /// Float32: 4 bytes a value, ~7 significant digits.
    F32,
    /// Float64: 8 bytes a value, the CPU reference's own precision.
    F64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            history_every: 10,
            vtk_every: 1000,
            checkpoint_every: 0,
            checkpoint_minutes: 30.0,
            pressure_region: PressureRegion::Whole,
            vtk_precision: None,
            vtk_fields: None,
        }
    }
}

/// The embedded default scene: a small 2-D elastic Brazilian disc.
pub const DEFAULT_CASE: &str = include_str!("../../cases/default-brazilian-2d.json");

impl Case {
    /// Read a case file, apply `--set` overrides, deserialize and validate.
    pub fn from_file(path: &Path, sets: &[String]) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| CaseError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Case::from_json(&text, sets)
    }

    /// Parse case JSON text, apply `--set PATH=VALUE` overrides, deserialize and
    /// validate.
    pub fn from_json(text: &str, sets: &[String]) -> Result<Case, CaseError> {
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| CaseError::Json {
                message: format!("{e}{}", validate::json_context(text, &e)),
            })?;
        for s in sets {
            validate::apply_set(&mut value, s)?;
        }
        validate::check_direction_field(&value)?;
        let case: Case = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            CaseError::Field {
                field: if path == "." { "(case)".into() } else { path },
                message: e.into_inner().to_string(),
            }
        })?;
        case.validate()?;
        Ok(case)
    }

    /// The resolved material constants (preset, then overrides).
    pub fn material_properties(&self) -> MaterialProperties {
        self.material
            .resolve()
            .with_law(self.material.damage_law(self.particles.spacing))
    }

    /// One resolved material per particle `material` index: the `material` block
    /// alone, or for a Voronoi microstructure one per mineral, in the order of
    /// `heterogeneity.minerals`. A mineral's constants are, by priority: its
    /// entry's overrides, then the mineral preset (density, E, ν from the handbook
    /// K, G, ρ), then the `material` block (preset and overrides) with its σc and
    /// σt multiplied by the mineral's relative strength
    /// ([`Mineral::strength_factor`]: quartz 1.167, feldspar 1, biotite 0.458;
    /// MODEL.md 10.2). The UTSS meridian constants (A, N, B, M, normalised by σc),
    /// b, rt/rc, D1 and D2 are the block's. An entry's own `compressive_strength`
    /// or `tensile_strength` is absolute (no factor): `rocksph calibrate` writes
    /// those.
    pub fn materials(&self) -> Vec<MaterialProperties> {
        match &self.heterogeneity {
            Heterogeneity::Voronoi { minerals, .. } => minerals
                .iter()
                .map(|m| {
                    MaterialProperties::from_constants(&self.mineral_constants(m))
                        .with_law(self.material.damage_law(self.particles.spacing))
                })
                .collect(),
            _ => vec![self.material_properties()],
        }
    }

    /// The merged constants of one mineral entry (see [`Case::materials`]).
    pub fn mineral_constants(&self, m: &MineralSpec) -> MaterialOverrides {
        let block = self
            .material
            .merged()
            .with_strengths_scaled(m.mineral.strength_factor());
        m.overrides.over(&m.mineral.constants().over(&block))
    }

    /// The clamp of a `clamped` box: the x of its face and the free length
    /// beyond it, m.
    pub fn clamp(&self) -> Option<(f64, f64)> {
        match (&self.loading, &self.geometry) {
            (Loading::Clamped { length }, Geometry::Box { size }) => {
                let sx = size.first().copied().unwrap_or(0.0);
                Some((-0.5 * sx + length, sx - length))
            }
            _ => None,
        }
    }

    /// Smoothing length h, m.
    pub fn h(&self) -> f64 {
        self.particles.spacing * self.particles.h_over_dx
    }

    /// Specimen length along the load axis, m (the disc's diameter).
    pub fn specimen_length(&self) -> f64 {
        match &self.geometry {
            Geometry::Box { size } => *size.last().unwrap_or(&0.0),
            Geometry::Disc { diameter } => *diameter,
            Geometry::Cylinder { height, .. } => *height,
            // Free bodies have no specimen length: the extent of the scene along
            // the load axis (the strain column is then only a scale).
            Geometry::Bodies { bodies } => {
                let [lo, hi] = bodies_bounds(bodies);
                hi[1] - lo[1]
            }
        }
    }

    /// Initial cross-section normal to the load axis, m² (2-D: width · thickness).
    pub fn cross_section(&self) -> f64 {
        match &self.geometry {
            Geometry::Box { size } => {
                if self.dimension.dims() == 2 {
                    size.first().copied().unwrap_or(0.0) * self.thickness
                } else {
                    size.first().copied().unwrap_or(0.0) * size.get(1).copied().unwrap_or(0.0)
                }
            }
            Geometry::Disc { diameter } => diameter * self.thickness,
            Geometry::Cylinder { diameter, .. } => std::f64::consts::PI * diameter * diameter / 4.0,
            Geometry::Bodies { bodies } => {
                let [lo, hi] = bodies_bounds(bodies);
                (hi[0] - lo[0]) * self.thickness
            }
        }
    }

    /// Thickness used for 2-D masses and forces (1 in 3-D, where it is unused).
    pub fn thickness_2d(&self) -> f64 {
        if self.dimension.dims() == 2 {
            self.thickness
        } else {
            1.0
        }
    }
}
