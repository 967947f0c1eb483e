//! The lattice fill of a `bodies` geometry (several free bodies, each with its
//! own centre and initial velocity; `case::Geometry::Bodies`).
//!
//! Each body is filled on its own copy of the case's lattice, centred on the
//! body's centre: a box cell-centred and a disc node-centred exactly as the
//! single-specimen shapes (so a body at the origin gives the same particles), an
//! annulus as the disc lattice with `r >= inner`. Validation keeps the bodies'
//! bounding boxes disjoint, so no two particles overlap.

use super::lattice::{count_shape, fill_shape};
use crate::case::{Body, Geometry};
use crate::state::Vec3;

/// A tolerance so that centres on the inner circle by construction count inside.
const EPS: f64 = 1e-9;

/// The particle centres of one body, in its own frame (centre at the origin).
fn fill_local(body: &Body, dx: f64) -> Vec<Vec3> {
    match body {
        Body::Box { size, .. } => fill_shape(&Geometry::Box { size: size.clone() }, 2, dx),
        Body::Disc { diameter, .. } => fill_shape(
            &Geometry::Disc {
                diameter: *diameter,
            },
            2,
            dx,
        ),
        Body::Annulus { inner, outer, .. } => {
            let r2 = inner * inner * (1.0 - EPS);
            fill_shape(
                &Geometry::Disc {
                    diameter: 2.0 * outer,
                },
                2,
                dx,
            )
            .into_iter()
            .filter(|p| p[0] * p[0] + p[1] * p[1] >= r2)
            .collect()
        }
    }
}

/// The particle centres of all bodies, body after body.
pub fn fill_bodies(bodies: &[Body], dx: f64) -> Vec<Vec3> {
    bodies
        .iter()
        .flat_map(|b| {
            let c = b.centre();
            fill_local(b, dx)
                .into_iter()
                .map(move |p| [p[0] + c[0], p[1] + c[1], 0.0])
        })
        .collect()
}

/// The number of particles of each body, in order (what [`fill_bodies`] makes).
pub fn body_counts(bodies: &[Body], dx: f64) -> Vec<usize> {
    bodies
        .iter()
        .map(|b| match b {
            Body::Box { size, .. } => {
                count_shape(&Geometry::Box { size: size.clone() }, 2, dx) as usize
            }
            _ => fill_local(b, dx).len(),
        })
        .collect()
}

/// The body index of every particle of a `bodies` scene (the particles come
/// body after body; a setup-only array, for tests and diagnostics of
/// colliding bodies); `None` for any other geometry.
pub fn body_index(geometry: &Geometry, dx: f64) -> Option<Vec<u32>> {
    let Geometry::Bodies { bodies } = geometry else {
        return None;
    };
    Some(
        body_counts(bodies, dx)
            .iter()
            .enumerate()
            .flat_map(|(k, n)| std::iter::repeat_n(k as u32, *n))
            .collect(),
    )
}

/// The initial velocity of every particle of a `bodies` scene, body after body.
pub fn body_velocities(bodies: &[Body], dx: f64) -> Vec<Vec3> {
    bodies
        .iter()
        .zip(body_counts(bodies, dx))
        .flat_map(|(b, n)| std::iter::repeat_n(b.velocity(), n))
        .collect()
}

/// The particles cut off from their own body: those outside the largest
/// cluster of their body, two particles of one body being connected when closer
/// than `radius` (e.g. the kernel support 2h). The measure of spurious
/// fragmentation of a colliding elastic body (particles or chunks torn off by
/// the tensile instability, Monaghan 2000; Gray, Monaghan & Swift 2001), which
/// an intact body never has; a particle with no neighbour of its own body is
/// its own cluster. Bins of edge `radius`, union-find: O(n) for bounded
/// neighbour counts.
pub fn detached(x: &[Vec3], body: &[u32], radius: f64) -> Vec<usize> {
    use std::collections::HashMap;
    let mut parent: Vec<usize> = (0..x.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    // Each set's root is its smallest index, whatever the order of the unions.
    for_close_pairs(x, radius, |i, j| {
        if body[j] == body[i] {
            let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
            parent[ri.max(rj)] = ri.min(rj);
        }
    });
    let roots: Vec<usize> = (0..x.len()).map(|i| root(&mut parent, i)).collect();
    let mut size: HashMap<usize, usize> = HashMap::new();
    for r in &roots {
        *size.entry(*r).or_default() += 1;
    }
    // The largest cluster of each body.
    let mut main: HashMap<u32, (usize, usize)> = HashMap::new();
    for (r, n) in &size {
        let e = main.entry(body[*r]).or_insert((*r, 0));
        if *n > e.1 || (*n == e.1 && *r < e.0) {
            *e = (*r, *n);
        }
    }
    (0..x.len())
        .filter(|&i| main[&body[i]].0 != roots[i])
        .collect()
}

/// The bonds of a body that broke: pairs of particles of one body that were
/// within `bond` of each other in the initial positions `x0` (e.g. 1.5 dx: the
/// lattice's nearest and diagonal neighbours) and are now farther apart than
/// `limit` (e.g. the kernel support 2h, beyond which they no longer interact).
/// A crack through an otherwise connected body (a ring that opens) breaks
/// bonds without detaching particles ([`detached`]); an elastic body under
/// strains far below `limit/bond − 1` breaks none.
pub fn broken_bonds(x0: &[Vec3], x: &[Vec3], body: &[u32], bond: f64, limit: f64) -> usize {
    let mut broken = 0;
    for_close_pairs(x0, bond, |i, j| {
        if body[j] == body[i] && dist2(&x[i], &x[j]) > limit * limit {
            broken += 1;
        }
    });
    broken
}

fn dist2(a: &Vec3, b: &Vec3) -> f64 {
    (0..3).map(|e| (a[e] - b[e]).powi(2)).sum()
}

/// Calls `f(i, j)` for every pair `i < j` of points of `x` within `radius` of
/// each other (distance² ≤ radius²), found through bins of edge `radius`: O(n)
/// for bounded neighbour counts.
fn for_close_pairs(x: &[Vec3], radius: f64, mut f: impl FnMut(usize, usize)) {
    use std::collections::HashMap;
    let key = |p: &Vec3| p.map(|c| (c / radius).floor() as i64);
    let mut bins: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in x.iter().enumerate() {
        bins.entry(key(p)).or_default().push(i);
    }
    for i in 0..x.len() {
        let k = key(&x[i]);
        for c in (-1..=1).flat_map(|a| {
            (-1..=1).flat_map(move |b| (-1..=1).map(move |c| [k[0] + a, k[1] + b, k[2] + c]))
        }) {
            for &j in bins.get(&c).map(Vec::as_slice).unwrap_or(&[]) {
                if j > i && dist2(&x[i], &x[j]) <= radius * radius {
                    f(i, j);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;

    /// Two rings of radii 3 and 4 on dx = 0.25: each ring is the node lattice of
    /// its annulus (the same count for both, mirrored), the body index follows
    /// the fill order, the count matches `particle_count`, and at rest no
    /// particle is cut off from its own ring.
    #[test]
    fn rings_fill_and_index() {
        let c = Case::from_json(
            include_str!("../../cases/rubber-rings-2d.json"),
            &["particles.spacing=0.25".into()],
        )
        .expect("valid case");
        let s = super::super::try_build(&c).expect("build");
        let Geometry::Bodies { bodies } = &c.geometry else {
            panic!("bodies")
        };
        let counts = body_counts(bodies, 0.25);
        assert_eq!(counts[0], counts[1]);
        assert_eq!(s.len(), counts[0] + counts[1]);
        assert_eq!(super::super::particle_count(&c) as usize, s.len());
        let body = body_index(&c.geometry, 0.25).expect("bodies");
        for (i, p) in s.x.iter().enumerate() {
            let centre = bodies[body[i] as usize].centre();
            let r = ((p[0] - centre[0]).powi(2) + (p[1] - centre[1]).powi(2)).sqrt();
            assert!((3.0 - 1e-9..4.0).contains(&r), "particle {i} at r = {r}");
            assert_eq!(s.v[i][0], bodies[body[i] as usize].velocity()[0]);
        }
        assert!(detached(&s.x, &body, 2.0 * c.h()).is_empty());
        // A particle moved 5 (≫ 2h) out of the plane is cut off from its ring.
        let mut x = s.x.clone();
        x[0][2] += 5.0;
        assert_eq!(detached(&x, &body, 2.0 * c.h()), vec![0]);
        // All its bonds to its lattice neighbours (within 1.5 dx) broke.
        let dx: f64 = 0.25;
        let near = (1..s.len())
            .filter(|&j| {
                body[j] == body[0] && {
                    let d: f64 = (0..2).map(|e| (s.x[0][e] - s.x[j][e]).powi(2)).sum();
                    d <= (1.5 * dx).powi(2)
                }
            })
            .count();
        assert!(near > 0);
        assert_eq!(broken_bonds(&s.x, &x, &body, 1.5 * dx, 2.0 * c.h()), near);
        assert_eq!(broken_bonds(&s.x, &s.x, &body, 1.5 * dx, 2.0 * c.h()), 0);
    }
    /// Validation names the field and the rule: overlapping bodies, a loading
    /// other than none, a 3-D scene, a bad annulus, the artificial stress in 3-D.
    #[test]
    fn bodies_validation() {
        let rings = include_str!("../../cases/rubber-rings-2d.json");
        for (set, field) in [
            (
                "geometry.bodies.1.centre=[3,0]",
                "geometry.bodies[1].centre",
            ),
            (r#"loading={"kind":"platens","v0":0.1}"#, "loading.kind"),
            ("geometry.bodies.0.inner=5", "geometry.bodies[0].inner"),
            (
                "geometry.bodies.0.velocity=[1,2,3]",
                "geometry.bodies[0].velocity",
            ),
        ] {
            let e = Case::from_json(rings, &[set.into()])
                .expect_err(set)
                .to_string();
            assert!(e.contains(field), "{set}: {e}");
        }
        let e = Case::from_json(rings, &["dimension=3d".into()])
            .expect_err("3d")
            .to_string();
        assert!(e.contains("2-D only"), "{e}");
        let cyl = r#"{"name":"t","dimension":"3d","geometry":{"shape":"box","size":[1,1,1]},
            "particles":{"spacing":0.1},"material":{"preset":"granite","model":"elastic"},
            "loading":{"kind":"none"},"numerics":{"artificial_stress":0.3},"run":{"end_time":1}}"#;
        let e = Case::from_json(cyl, &[])
            .expect_err("3d stress")
            .to_string();
        assert!(e.contains("numerics.artificial_stress"), "{e}");
    }
}
