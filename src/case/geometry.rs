//! Specimen shape (`geometry`: box, disc, cylinder, free bodies) and the particle lattice (`particles`).

use serde::{Deserialize, Serialize};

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
