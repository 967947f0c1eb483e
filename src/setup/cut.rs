//! Specimens cut from a parent block (thesis ch. 9: the D = 50 mm, H = 30 mm
//! cylinders cut from the top and bottom of a 50 × 50 × 100 mm Voronoi granite
//! prism, its samples 1 and 2; MODEL.md 10.2, 11), case key
//! `heterogeneity.parent`.
//!
//! The microstructure belongs to the parent. Its generators cover the parent box
//! (anchored at the parent's centre), and the mineral draw (MODEL.md 10.2,
//! [`draw_minerals`]) counts the points of the parent's whole particle lattice —
//! the lattice a `box` geometry of the parent's size is filled with at the case's
//! spacing — streamed, never stored; the fraction tolerance holds for the parent.
//! A specimen particle at `x` sits at the parent point `x + offset` (the offset
//! rounded by less than dx/2 per axis so that this is a lattice point), and takes
//!
//! - the grain of the generator nearest to that point, and the grain's mineral;
//! - the strength factor of that lattice point: the `l`-th draw of the strength
//!   stream (stream 2, read counter-based) for the point's linear index
//!   `l = i + n_x (j + n_y k)` in the parent's fill order. It does not depend on
//!   which particles are cut, so a sample cut from the parent and the whole
//!   parent (a `box` geometry of the parent's size at offset 0, whose specimen
//!   particles then read the strength stream in the order of model II's
//!   sequential draw in [`build`]) agree at every point they share.
//!
//! Particles outside the parent box (platen layers beyond its faces) take their
//! nearest grain's mineral (for the density) and the strength factor 1: platens
//! are rigid and their strengths are never read.
//!
//! [`build`]: super::microstructure::build

use super::lattice::box_lattice;
use super::microstructure::{
    draw_minerals, generators, stream, GeneratorGrid, Microstructure, MineralDraw, VoronoiParams,
    STREAM_STRENGTH,
};
use super::SetupError;
use crate::case::ParentBlock;
use crate::state::{Group, Vec3};
use rayon::prelude::*;

/// Largest distance of a particle from its parent lattice point, in dx, that
/// still counts as on the lattice (rounding of the coordinates only).
const ON_LATTICE: f64 = 1e-6;

/// The particle lattice of the parent box at spacing `dx` (what `fill_shape`
/// gives for a box of the parent's size), addressed by integer indices; indices
/// outside `0..n` name lattice points beyond the box.
#[derive(Debug, Clone, PartialEq)]
pub struct ParentLattice {
    dims: usize,
    dx: f64,
    n: [i64; 3],
    start: Vec3,
}

impl ParentLattice {
    pub fn new(size: &[f64], dims: usize, dx: f64) -> ParentLattice {
        let (n, start) = box_lattice(&size[..dims], dx);
        let mut l = ParentLattice {
            dims,
            dx,
            n: [1; 3],
            start: [0.0; 3],
        };
        for d in 0..dims {
            l.n[d] = n[d] as i64;
            l.start[d] = start[d];
        }
        l
    }

    /// Number of lattice points inside the parent box.
    pub fn len(&self) -> u64 {
        self.n.iter().map(|n| *n as u64).product()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The lattice point of index `idx` (the same expression as `fill_shape`).
    pub fn point(&self, idx: [i64; 3]) -> Vec3 {
        let mut p = [0.0; 3];
        for d in 0..self.dims {
            p[d] = self.start[d] + idx[d] as f64 * self.dx;
        }
        p
    }

    /// The index of the lattice point nearest to `p`, and the largest distance
    /// of `p` from it along one axis, in dx.
    pub fn index_of(&self, p: &Vec3) -> ([i64; 3], f64) {
        let mut idx = [0i64; 3];
        let mut off: f64 = 0.0;
        for d in 0..self.dims {
            let f = (p[d] - self.start[d]) / self.dx;
            idx[d] = (f + 0.5).floor() as i64;
            off = off.max((f - idx[d] as f64).abs());
        }
        (idx, off)
    }

    /// Linear index `i + n_x (j + n_y k)` (the fill order) of a point inside
    /// the box, `None` outside.
    pub fn linear(&self, idx: [i64; 3]) -> Option<u64> {
        if (0..3).any(|d| idx[d] < 0 || idx[d] >= self.n[d]) {
            return None;
        }
        Some((idx[0] + self.n[0] * (idx[1] + self.n[1] * idx[2])) as u64)
    }

    fn index_at(&self, l: u64) -> [i64; 3] {
        let l = l as i64;
        [
            l % self.n[0],
            (l / self.n[0]) % self.n[1],
            l / (self.n[0] * self.n[1]),
        ]
    }
}

/// The microstructure of a parent block: its lattice, generators and mineral
/// draw (realised fractions by parent particle count).
#[derive(Debug, Clone, PartialEq)]
pub struct Parent {
    pub lattice: ParentLattice,
    pub generators: Vec<Vec3>,
    pub draw: MineralDraw,
}

/// Generate the parent block's microstructure: generators over its lattice
/// (plus the margin of [`generators`]), every lattice point assigned to its
/// nearest generator and counted (in parallel, nothing stored per point), and
/// the mineral draw against those counts.
pub fn parent(
    dims: usize,
    dx: f64,
    block: &ParentBlock,
    p: &VoronoiParams,
) -> Result<Parent, SetupError> {
    let lattice = ParentLattice::new(&block.size, dims, dx);
    if lattice.is_empty() {
        return Err(SetupError::EmptyParent {
            size: block.size.clone(),
            dx,
        });
    }
    let last = [lattice.n[0] - 1, lattice.n[1] - 1, lattice.n[2] - 1];
    let (lo, hi) = (lattice.point([0; 3]), lattice.point(last));
    let a = p.grain_size;
    let gens = generators(dims, lo, hi, a, p.jitter, p.seed);
    let grid = GeneratorGrid::new(&gens, dims, a);
    let g = gens.len();
    let count = (0..lattice.len() as usize)
        .into_par_iter()
        .with_min_len(1 << 14)
        .fold(
            || vec![0u64; g],
            |mut c, l| {
                c[grid.nearest(&lattice.point(lattice.index_at(l as u64))) as usize] += 1;
                c
            },
        )
        .reduce(
            || vec![0u64; g],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        );
    let draw = draw_minerals(&count, &p.fractions, p.fraction_tolerance, p.seed)
        .map_err(SetupError::in_parent)?;
    Ok(Parent {
        lattice,
        generators: gens,
        draw,
    })
}

/// The offset in force: `block.offset` (zeros where absent) moved by less than
/// dx/2 per axis so that the specimen point `first` lands on a parent lattice
/// point.
pub fn offset_used(lattice: &ParentLattice, block: &ParentBlock, first: &Vec3) -> Vec3 {
    let mut off = [0.0; 3];
    for (d, o) in block.offset.iter().enumerate().take(lattice.dims) {
        off[d] = *o;
    }
    let q = add(first, &off);
    let (idx, _) = lattice.index_of(&q);
    let p = lattice.point(idx);
    for d in 0..lattice.dims {
        off[d] += p[d] - q[d];
    }
    off
}

fn add(a: &Vec3, b: &Vec3) -> Vec3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// A specimen's microstructure cut from its parent, with what the parent
/// realised.
#[derive(Debug, Clone, PartialEq)]
pub struct Cut {
    /// `realised` holds the specimen's fractions (by specimen particle count).
    pub micro: Microstructure,
    /// Realised fractions of the parent block (by parent particle count).
    pub parent_realised: Vec<f64>,
    /// The offset in force, m.
    pub offset: Vec3,
    /// Lattice points of the parent block.
    pub parent_particles: u64,
}

/// The microstructure of the particles `x` (specimen particles first, as
/// `setup` orders them) cut from the parent `block` (module docs). Errors where a
/// particle is not on the parent's lattice or a specimen particle lies outside
/// the parent box.
pub fn build_cut(
    x: &[Vec3],
    group: &[Group],
    dims: usize,
    dx: f64,
    block: &ParentBlock,
    p: &VoronoiParams,
) -> Result<Cut, SetupError> {
    let parent = parent(dims, dx, block, p)?;
    let lattice = &parent.lattice;
    let offset = offset_used(lattice, block, x.first().unwrap_or(&[0.0; 3]));
    let mut index = Vec::with_capacity(x.len());
    for (i, (xi, g)) in x.iter().zip(group).enumerate() {
        let (idx, off) = lattice.index_of(&add(xi, &offset));
        if off > ON_LATTICE {
            return Err(SetupError::OffParentLattice {
                index: i,
                x: *xi,
                off,
            });
        }
        let l = lattice.linear(idx);
        if l.is_none() && *g == Group::Specimen {
            return Err(SetupError::OutsideParent {
                index: i,
                x: *xi,
                at: add(xi, &offset),
                size: block.size.clone(),
                offset: offset[..dims].to_vec(),
            });
        }
        index.push((idx, l));
    }
    let grid = GeneratorGrid::new(&parent.generators, dims, p.grain_size);
    let grain: Vec<u32> = index
        .par_iter()
        .map(|(idx, _)| grid.nearest(&lattice.point(*idx)))
        .collect();
    let material: Vec<u32> = grain
        .iter()
        .map(|g| parent.draw.grain_mineral[*g as usize])
        .collect();
    let dists = super::microstructure::mineral_weibulls(&p.weibull_shapes)?;
    let strength_factor: Vec<f64> = index
        .par_iter()
        .zip(&material)
        .map_init(
            // The stream and the index its next value belongs to: runs of
            // consecutive indices (a lattice row) read on without a seek.
            || (stream(p.seed, STREAM_STRENGTH), u64::MAX),
            |(rng, next), ((_, l), k)| match l {
                Some(l) => {
                    if *l != *next {
                        rng.set_word_pos(2 * u128::from(*l));
                    }
                    *next = l + 1;
                    super::heterogeneity::sample_factor(&dists[*k as usize], rng)
                }
                None => 1.0,
            },
        )
        .collect();
    let realised = super::microstructure::realised_fractions(&material, group, p.fractions.len());
    Ok(Cut {
        micro: Microstructure {
            generators: parent.generators,
            grain,
            material,
            strength_factor,
            realised,
            draws: parent.draw.draws,
        },
        parent_realised: parent.draw.realised,
        offset,
        parent_particles: lattice.len(),
    })
}

/// What `rocksph check` and `summary.json` report of a parent block.
#[derive(Debug, Clone, PartialEq)]
pub struct ParentReport {
    /// Lattice points of the parent box.
    pub particles: u64,
    /// The offset in force, m (one value per dimension).
    pub offset: Vec<f64>,
    /// Realised fraction of each mineral in the parent, by name.
    pub fractions: std::collections::BTreeMap<String, f64>,
    /// Mineral draws needed.
    pub draws: usize,
}

/// The parent block of a cut case, generated again (deterministic: the same as
/// in `setup::try_build`); `None` where the case has no parent.
pub fn parent_report(case: &crate::case::Case) -> Option<Result<ParentReport, SetupError>> {
    let (p, Some(block)) = super::microstructure::voronoi_params(&case.heterogeneity)? else {
        return None;
    };
    let crate::case::Heterogeneity::Voronoi { minerals, .. } = &case.heterogeneity else {
        return None;
    };
    let dims = case.dimension.dims();
    let dx = case.particles.spacing;
    Some(parent(dims, dx, block, &p).map(|parent| {
        let first = super::fill_shape(&case.geometry, dims, dx)
            .first()
            .copied()
            .unwrap_or([0.0; 3]);
        ParentReport {
            particles: parent.lattice.len(),
            offset: offset_used(&parent.lattice, block, &first)[..dims].to_vec(),
            fractions: minerals
                .iter()
                .zip(&parent.draw.realised)
                .map(|(m, f)| (m.mineral.name().to_string(), *f))
                .collect(),
            draws: parent.draw.draws,
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    /// The counter-based uniform of lattice index l equals the l-th value of the
    /// sequential strength stream (the seek is exact, block edges included).
    #[test]
    fn counter_based_draw_is_the_sequential_stream() {
        let mut seq = stream(5, STREAM_STRENGTH);
        let first: Vec<f64> = (0..100).map(|_| seq.random()).collect();
        let mut rng = stream(5, STREAM_STRENGTH);
        for l in [0u64, 1, 7, 8, 15, 16, 63, 64, 99] {
            rng.set_word_pos(2 * u128::from(l));
            let u: f64 = rng.random();
            assert_eq!(u, first[l as usize], "l = {l}");
        }
    }

    /// Lattice indices round-trip and the offset snaps onto the lattice: the
    /// 50 × 50 × 100 mm prism at 2.5 mm is 20 × 20 × 40 cell-centred points.
    #[test]
    fn lattice_indices_and_offset() {
        let l = ParentLattice::new(&[0.05, 0.05, 0.1], 3, 2.5e-3);
        assert_eq!(l.len(), 20 * 20 * 40);
        for k in [0u64, 1, 19, 20, 399, 400, 15_999] {
            assert_eq!(l.linear(l.index_at(k)), Some(k));
        }
        assert_eq!(l.linear([-1, 0, 0]), None);
        let block = ParentBlock {
            size: vec![0.05, 0.05, 0.1],
            offset: vec![0.0, 0.0, 0.0351],
        };
        // A point of a node-centred lattice (x = 0) snaps by dx/2 in x and y,
        // and the 0.1 mm excess in z goes.
        let o = offset_used(&l, &block, &[0.0, 0.0, 1.25e-3]);
        assert!((o[0].abs() - 1.25e-3).abs() < 1e-12, "{o:?}");
        assert!((o[2] - 0.035).abs() < 1e-12, "{o:?}");
    }
}
