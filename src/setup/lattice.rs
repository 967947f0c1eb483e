//! Regular-lattice fill of the specimen shapes (only centres inside the shape).
//!
//! Boxes and cylinders use a cell-centred lattice (`(i + ½) dx` from a face; the
//! thesis' counts 9375 and 241 152); the disc uses a node-centred lattice with a
//! particle at its centre (the thesis' 12 281, and a centre particle for the
//! Hondros check).

use crate::case::Geometry;
use crate::state::Vec3;

/// A tolerance so that centres that fall on a face by construction count inside.
const EPS: f64 = 1e-9;

/// Particle centres filling `geometry` on a lattice of spacing `dx`.
pub fn fill_shape(geometry: &Geometry, dims: usize, dx: f64) -> Vec<Vec3> {
    match geometry {
        Geometry::Box { size } => {
            let n: Vec<usize> = size
                .iter()
                .map(|s| ((s / dx) + EPS).floor() as usize)
                .collect();
            let start: Vec<f64> = size
                .iter()
                .zip(&n)
                .map(|(s, k)| -0.5 * s + 0.5 * (s - *k as f64 * dx) + 0.5 * dx)
                .collect();
            let mut pts = Vec::new();
            if dims == 2 {
                for j in 0..n[1] {
                    for i in 0..n[0] {
                        pts.push([start[0] + i as f64 * dx, start[1] + j as f64 * dx, 0.0]);
                    }
                }
            } else {
                for k in 0..n[2] {
                    for j in 0..n[1] {
                        for i in 0..n[0] {
                            pts.push([
                                start[0] + i as f64 * dx,
                                start[1] + j as f64 * dx,
                                start[2] + k as f64 * dx,
                            ]);
                        }
                    }
                }
            }
            pts
        }
        Geometry::Disc { diameter } => {
            let r = 0.5 * diameter;
            let m = (r / dx).ceil() as i64 + 1;
            let mut pts = Vec::new();
            for j in -m..=m {
                for i in -m..=m {
                    let (x, y) = (i as f64 * dx, j as f64 * dx);
                    if x * x + y * y < r * r * (1.0 - EPS) {
                        pts.push([x, y, 0.0]);
                    }
                }
            }
            pts
        }
        Geometry::Cylinder { diameter, height } => {
            let ring = disc_cells(0.5 * diameter, dx);
            let nz = ((height / dx) + EPS).floor() as usize;
            let z0 = -0.5 * nz as f64 * dx + 0.5 * dx;
            let mut pts = Vec::with_capacity(ring.len() * nz);
            for k in 0..nz {
                for c in &ring {
                    pts.push([c[0], c[1], z0 + k as f64 * dx]);
                }
            }
            pts
        }
    }
}

/// Cell-centred lattice points inside a circle of radius `r` (z = 0).
fn disc_cells(r: f64, dx: f64) -> Vec<Vec3> {
    let m = (r / dx).ceil() as i64 + 1;
    let mut pts = Vec::new();
    for j in -m..m {
        for i in -m..m {
            let (x, y) = ((i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx);
            if x * x + y * y < r * r * (1.0 - EPS) {
                pts.push([x, y, 0.0]);
            }
        }
    }
    pts
}

/// The lateral lattice positions (load-axis coordinate 0) of the specimen's
/// columns: where platen particles go.
pub fn footprint(geometry: &Geometry, dims: usize, dx: f64) -> Vec<Vec3> {
    match geometry {
        Geometry::Box { size } => {
            let mut s = size.clone();
            *s.last_mut().expect("validated") = dx;
            fill_shape(&Geometry::Box { size: s }, dims, dx)
                .into_iter()
                .map(|mut p| {
                    p[dims - 1] = 0.0;
                    p
                })
                .collect()
        }
        Geometry::Disc { diameter } => {
            let r = 0.5 * diameter;
            let m = (r / dx).ceil() as i64;
            (-m..=m)
                .map(|i| [i as f64 * dx, 0.0, 0.0])
                .filter(|p| p[0].abs() < r)
                .collect()
        }
        Geometry::Cylinder { diameter, .. } => disc_cells(0.5 * diameter, dx),
    }
}
