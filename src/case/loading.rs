//! Loading (`loading`: platens, arcs, confinement, direction) and the initial velocity field (`initial`).

use serde::{Deserialize, Serialize};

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
