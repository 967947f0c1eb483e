//! Heterogeneity model II: a polycrystalline mineral microstructure (thesis 3.3,
//! 7.2, 9.2; MODEL.md 10.2).
//!
//! - **Generators**: a body-centred cubic lattice with edge `a` in 3-D (the cube
//!   corners `a (i, j, k)` and centres `a (i + ½, j + ½, k + ½)`), in 2-D a square
//!   lattice with its centre points (`a (i, j)` and `a (i + ½, j + ½)`), anchored at
//!   the origin (the specimen's centre) and covering the bounding box of the
//!   particles plus a margin of `a` on every side. Every coordinate is jittered
//!   uniformly within `±δ` from a ChaCha8 stream of the seed (stream 0). On average
//!   a grain is the lattice's primitive cell: volume `a³/2` (3-D) or area `a²/2`
//!   (2-D).
//! - **Grains**: a particle belongs to the grain of its nearest generator, which is
//!   exactly Voronoi-cell membership (MODEL.md 10.2: no polyhedra needed). The
//!   search is grid-accelerated and exact ([`GeneratorGrid::nearest`]); ties go to
//!   the lower generator index, as a brute-force scan in index order would.
//! - **Minerals**: each grain draws its mineral against the target volume fractions
//!   (stream 1); the whole draw is repeated, continuing the stream, until every
//!   mineral's realised fraction by specimen particle count is within the tolerance
//!   of its target ([`draw_minerals`]).
//! - **Strengths**: particle `i` of mineral `k` gets the Weibull strength factor
//!   `(−ln x_i)^{1/m_k}` (scale 1, model I's default normalisation `unit-scale`,
//!   MODEL.md 10.1; rand_distr's `Weibull`, `x_i` on (0, 1]) with `x_i` from its own
//!   stream (stream 2), one per particle in index order, so the factors do not depend on how many mineral
//!   draws were needed. With `heterogeneity.reference_spacing` set, setup then
//!   multiplies each by its mineral's weakest-link factor
//!   `(reference_spacing/dx)^{D/m_k}` ([`super::heterogeneity::weakest_link`],
//!   Weibull's volume scaling), here and for a specimen cut from a parent alike.
//!
//! Everything is drawn on the host in f64 from the seed, so the same case gives the
//! same microstructure on every machine and backend.

use super::heterogeneity::{sample_factor, weibull};
use super::SetupError;
use crate::state::{Group, Vec3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::Weibull;
use rayon::prelude::*;

/// Stream of the generator jitter.
const STREAM_GENERATORS: u64 = 0;
/// Stream of the mineral draws.
const STREAM_MINERALS: u64 = 1;
/// Stream of the per-particle strength factors.
pub(crate) const STREAM_STRENGTH: u64 = 2;
/// Most mineral draws tried before giving up.
pub const MAX_DRAWS: usize = 100_000;

pub(crate) fn stream(seed: u64, s: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(s);
    rng
}

/// The jittered lattice points (BCC in 3-D, square plus centres in 2-D) of edge
/// `a` and jitter `delta` covering `[lo − a, hi + a]` (z ignored in 2-D), in a
/// fixed order (lattice index, then corner before centre).
pub fn generators(dims: usize, lo: Vec3, hi: Vec3, a: f64, delta: f64, seed: u64) -> Vec<Vec3> {
    let mut rng = stream(seed, STREAM_GENERATORS);
    let range = |d: usize| -> (i64, i64) {
        if d < dims {
            (
                ((lo[d] - a) / a).floor() as i64,
                ((hi[d] + a) / a).ceil() as i64,
            )
        } else {
            (0, 0)
        }
    };
    let (r0, r1, r2) = (range(0), range(1), range(2));
    let mut out = Vec::new();
    for k in r2.0..=r2.1 {
        for j in r1.0..=r1.1 {
            for i in r0.0..=r0.1 {
                for centre in [0.0, 0.5] {
                    let mut p = [
                        (i as f64 + centre) * a,
                        (j as f64 + centre) * a,
                        if dims == 3 {
                            (k as f64 + centre) * a
                        } else {
                            0.0
                        },
                    ];
                    for c in p.iter_mut().take(dims) {
                        let u: f64 = rng.random();
                        *c += delta * (2.0 * u - 1.0);
                    }
                    out.push(p);
                }
            }
        }
    }
    out
}

/// The generator points binned on a uniform grid for the exact nearest search.
pub struct GeneratorGrid<'a> {
    points: &'a [Vec3],
    dims: usize,
    origin: Vec3,
    cell: f64,
    n: [usize; 3],
    /// `start[c]..start[c + 1]` indexes `items` for cell `c`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<'a> GeneratorGrid<'a> {
    /// Bin `points` (at least one) on cells of edge `cell`.
    pub fn new(points: &'a [Vec3], dims: usize, cell: f64) -> GeneratorGrid<'a> {
        assert!(!points.is_empty(), "no generator points");
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for d in 0..dims {
            lo[d] = points.iter().map(|p| p[d]).fold(f64::MAX, f64::min);
            hi[d] = points.iter().map(|p| p[d]).fold(f64::MIN, f64::max);
        }
        let mut n = [1usize; 3];
        for d in 0..dims {
            n[d] = (((hi[d] - lo[d]) / cell).floor() as usize + 1).max(1);
        }
        let mut g = GeneratorGrid {
            points,
            dims,
            origin: lo,
            cell,
            n,
            start: Vec::new(),
            items: Vec::new(),
        };
        let cells = n[0] * n[1] * n[2];
        let mut count = vec![0u32; cells + 1];
        let ids: Vec<usize> = points.iter().map(|p| g.flat(g.cell_of(p))).collect();
        for &c in &ids {
            count[c + 1] += 1;
        }
        for c in 0..cells {
            count[c + 1] += count[c];
        }
        let mut fill = count.clone();
        g.items = vec![0; points.len()];
        for (k, &c) in ids.iter().enumerate() {
            g.items[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        g.start = count;
        g
    }

    fn cell_of(&self, p: &Vec3) -> [usize; 3] {
        let mut c = [0usize; 3];
        for (d, cd) in c.iter_mut().enumerate().take(self.dims) {
            let f = ((p[d] - self.origin[d]) / self.cell).floor();
            *cd = f.clamp(0.0, (self.n[d] - 1) as f64) as usize;
        }
        c
    }

    fn flat(&self, c: [usize; 3]) -> usize {
        c[0] + self.n[0] * (c[1] + self.n[1] * c[2])
    }

    /// Index of the generator nearest to `p` (the lowest index among equals).
    /// Exact: the cells are searched in Chebyshev shells of growing radius r
    /// around `p`'s cell; after shell r every unvisited generator is at least
    /// `r·cell + f` away, with f the distance from `p` to the nearest face of its
    /// own cell (0 where `p` lies outside the grid), so the search stops once the
    /// best distance found is at most that bound (or every cell is visited).
    pub fn nearest(&self, p: &Vec3) -> u32 {
        let c = self.cell_of(p);
        let mut face = f64::MAX;
        for d in 0..self.dims {
            let lo = self.origin[d] + c[d] as f64 * self.cell;
            let x = p[d] - lo;
            let f = if x < 0.0 || x > self.cell {
                0.0
            } else {
                x.min(self.cell - x)
            };
            face = face.min(f);
        }
        let max_r = (0..self.dims).map(|d| self.n[d]).max().unwrap_or(1);
        let (mut best, mut best_d2) = (u32::MAX, f64::MAX);
        let dims = self.dims;
        for r in 0..=max_r as i64 {
            let range = |d: usize| -> (i64, i64) {
                if d < dims {
                    (
                        (c[d] as i64 - r).max(0),
                        (c[d] as i64 + r).min(self.n[d] as i64 - 1),
                    )
                } else {
                    (0, 0)
                }
            };
            let (rx, ry, rz) = (range(0), range(1), range(2));
            for z in rz.0..=rz.1 {
                for y in ry.0..=ry.1 {
                    for x in rx.0..=rx.1 {
                        let off = (x - c[0] as i64)
                            .abs()
                            .max((y - c[1] as i64).abs())
                            .max((z - c[2] as i64).abs());
                        if off != r {
                            continue;
                        }
                        let cell = self.flat([x as usize, y as usize, z as usize]);
                        let (s, e) = (self.start[cell] as usize, self.start[cell + 1] as usize);
                        for &k in &self.items[s..e] {
                            let q = &self.points[k as usize];
                            let mut d2 = 0.0;
                            for d in 0..dims {
                                d2 += (p[d] - q[d]) * (p[d] - q[d]);
                            }
                            if d2 < best_d2 || (d2 == best_d2 && k < best) {
                                best = k;
                                best_d2 = d2;
                            }
                        }
                    }
                }
            }
            let bound = r as f64 * self.cell + face;
            if best != u32::MAX && best_d2 <= bound * bound {
                break;
            }
        }
        best
    }
}

/// Nearest generator of every point (grid-accelerated, exact; in parallel).
pub fn assign(points: &[Vec3], generators: &[Vec3], dims: usize, cell: f64) -> Vec<u32> {
    let grid = GeneratorGrid::new(generators, dims, cell);
    points.par_iter().map(|p| grid.nearest(p)).collect()
}

/// Nearest generator by brute force (the test reference): lowest index among
/// equal distances.
pub fn nearest_brute(p: &Vec3, generators: &[Vec3], dims: usize) -> u32 {
    let mut best = (f64::MAX, u32::MAX);
    for (k, q) in generators.iter().enumerate() {
        let d2: f64 = (0..dims).map(|d| (p[d] - q[d]) * (p[d] - q[d])).sum();
        if d2 < best.0 {
            best = (d2, k as u32);
        }
    }
    best.1
}

/// The outcome of the mineral draw.
#[derive(Debug, Clone, PartialEq)]
pub struct MineralDraw {
    /// Mineral index of every grain.
    pub grain_mineral: Vec<u32>,
    /// Realised fraction of every mineral (by the counted particles).
    pub realised: Vec<f64>,
    /// Draws needed (1 = the first was within tolerance).
    pub draws: usize,
}

/// One Weibull distribution of scale 1 per mineral (model II), from each
/// mineral's `weibull_shape`; the error names the mineral's field.
pub fn mineral_weibulls(shapes: &[f64]) -> Result<Vec<Weibull<f64>>, SetupError> {
    shapes
        .iter()
        .enumerate()
        .map(|(k, m)| {
            weibull(*m, 1.0).map_err(|source| SetupError::Weibull {
                field: format!("heterogeneity.minerals[{k}].weibull_shape"),
                source,
            })
        })
        .collect()
}

/// Draw a mineral per grain against `targets` (summing to 1) until every realised
/// fraction, weighting grain g by `grain_count[g]` particles, is within `tol` of its
/// target; at most [`MAX_DRAWS`] draws, after which the error names the closest
/// fractions reached.
pub fn draw_minerals(
    grain_count: &[u64],
    targets: &[f64],
    tol: f64,
    seed: u64,
) -> Result<MineralDraw, SetupError> {
    let mut rng = stream(seed, STREAM_MINERALS);
    let total: u64 = grain_count.iter().sum();
    let total = total.max(1) as f64;
    let mut cumulative: Vec<f64> = targets
        .iter()
        .scan(0.0, |s, f| {
            *s += f;
            Some(*s)
        })
        .collect();
    if let Some(last) = cumulative.last_mut() {
        *last = f64::INFINITY;
    }
    let mut grain_mineral = vec![0u32; grain_count.len()];
    let mut best: (f64, Vec<f64>) = (f64::MAX, Vec::new());
    for draw in 1..=MAX_DRAWS {
        let mut counts = vec![0u64; targets.len()];
        for (g, m) in grain_mineral.iter_mut().enumerate() {
            let u: f64 = rng.random();
            let k = cumulative.iter().position(|c| u < *c).unwrap_or(0);
            *m = k as u32;
            counts[k] += grain_count[g];
        }
        let realised: Vec<f64> = counts.iter().map(|c| *c as f64 / total).collect();
        let worst = realised
            .iter()
            .zip(targets)
            .map(|(r, t)| (r - t).abs())
            .fold(0.0, f64::max);
        if worst <= tol {
            return Ok(MineralDraw {
                grain_mineral,
                realised,
                draws: draw,
            });
        }
        if worst < best.0 {
            best = (worst, realised);
        }
    }
    Err(SetupError::MineralDraw {
        in_parent: false,
        draws: MAX_DRAWS,
        tolerance: tol,
        targets: targets.to_vec(),
        closest: best.1,
        grains: grain_count.iter().filter(|c| **c > 0).count(),
    })
}

/// A resolved microstructure for a set of particles.
#[derive(Debug, Clone, PartialEq)]
pub struct Microstructure {
    pub generators: Vec<Vec3>,
    /// Grain (generator index) of every particle.
    pub grain: Vec<u32>,
    /// Mineral index of every particle.
    pub material: Vec<u32>,
    /// Weibull strength factor of every particle.
    pub strength_factor: Vec<f64>,
    /// Realised mineral fractions by specimen particle count.
    pub realised: Vec<f64>,
    /// Mineral draws needed.
    pub draws: usize,
}

/// What [`build`] needs of the case's `voronoi` block.
#[derive(Debug, Clone, PartialEq)]
pub struct VoronoiParams {
    pub grain_size: f64,
    pub jitter: f64,
    pub seed: u64,
    pub fraction_tolerance: f64,
    /// Target fraction of every mineral.
    pub fractions: Vec<f64>,
    /// Weibull shape of every mineral.
    pub weibull_shapes: Vec<f64>,
}

/// The parameters of a `voronoi` heterogeneity and its parent block, if any;
/// `None` for the other kinds.
pub fn voronoi_params(
    h: &crate::case::Heterogeneity,
) -> Option<(VoronoiParams, Option<&crate::case::ParentBlock>)> {
    let crate::case::Heterogeneity::Voronoi {
        grain_size,
        jitter,
        seed,
        fraction_tolerance,
        minerals,
        parent,
        reference_spacing: _,
    } = h
    else {
        return None;
    };
    let p = VoronoiParams {
        grain_size: *grain_size,
        jitter: *jitter,
        seed: *seed,
        fraction_tolerance: *fraction_tolerance,
        fractions: minerals.iter().map(|m| m.fraction).collect(),
        weibull_shapes: minerals.iter().map(|m| m.weibull_shape).collect(),
    };
    Some((p, parent.as_ref()))
}

/// The microstructure of the particles `x` (all of them, platens included: a
/// platen particle takes the mineral of its nearest grain; only specimen particles
/// count towards the fractions).
pub fn build(
    x: &[Vec3],
    group: &[Group],
    dims: usize,
    p: &VoronoiParams,
) -> Result<Microstructure, SetupError> {
    let mut lo = [0.0; 3];
    let mut hi = [0.0; 3];
    for d in 0..dims {
        lo[d] = x.iter().map(|q| q[d]).fold(f64::MAX, f64::min);
        hi[d] = x.iter().map(|q| q[d]).fold(f64::MIN, f64::max);
    }
    let a = p.grain_size;
    let gens = generators(dims, lo, hi, a, p.jitter, p.seed);
    let grain = assign(x, &gens, dims, a);
    let mut count = vec![0u64; gens.len()];
    for (g, gr) in grain.iter().zip(group) {
        if *gr == Group::Specimen {
            count[*g as usize] += 1;
        }
    }
    let draw = draw_minerals(&count, &p.fractions, p.fraction_tolerance, p.seed)?;
    let material: Vec<u32> = grain
        .iter()
        .map(|g| draw.grain_mineral[*g as usize])
        .collect();
    let dists = mineral_weibulls(&p.weibull_shapes)?;
    let mut rng = stream(p.seed, STREAM_STRENGTH);
    let strength_factor = material
        .iter()
        .map(|k| sample_factor(&dists[*k as usize], &mut rng))
        .collect();
    Ok(Microstructure {
        generators: gens,
        grain,
        material,
        strength_factor,
        realised: draw.realised,
        draws: draw.draws,
    })
}

/// Realised fraction of each of `n_materials` materials among the specimen
/// particles of a state (what `summary.json` reports as `mineral_fractions`).
pub fn realised_fractions(material: &[u32], group: &[Group], n_materials: usize) -> Vec<f64> {
    let mut c = vec![0u64; n_materials];
    let mut total = 0u64;
    for (m, g) in material.iter().zip(group) {
        if *g == Group::Specimen {
            if let Some(x) = c.get_mut(*m as usize) {
                *x += 1;
            }
            total += 1;
        }
    }
    c.iter().map(|x| *x as f64 / total.max(1) as f64).collect()
}

/// `summary.json`'s `mineral_fractions`: realised fractions by mineral name for a
/// Voronoi case, else `None`.
pub fn mineral_fractions(
    case: &crate::case::Case,
    state: &crate::state::ParticleState,
) -> Option<std::collections::BTreeMap<String, f64>> {
    let crate::case::Heterogeneity::Voronoi { minerals, .. } = &case.heterogeneity else {
        return None;
    };
    let f = realised_fractions(&state.material, &state.group, minerals.len());
    Some(
        minerals
            .iter()
            .zip(f)
            .map(|(m, f)| (m.mineral.name().to_string(), f))
            .collect(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The BCC lattice without jitter: 2 points per cubic cell, all on the lattice.
    #[test]
    fn bcc_without_jitter() {
        let g = generators(3, [0.0; 3], [1.0; 3], 1.0, 0.0, 1);
        // Indices -1..=2 per axis: 4³ cells, 2 points each.
        assert_eq!(g.len(), 2 * 4 * 4 * 4);
        assert!(g
            .iter()
            .all(|p| p.iter().all(|c| (2.0 * c).fract().abs() < 1e-12)));
    }
}
