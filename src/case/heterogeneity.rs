//! Per-particle heterogeneity (`heterogeneity`): Weibull strength factors, Voronoi minerals, parent blocks, varying moduli.

use super::presets::{self, Mineral};
use serde::{Deserialize, Serialize};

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
