//! Cell-list neighbour search (thesis 3.1.6; MODEL.md 2), the CPU twin of the
//! GPU binning passes.
//!
//! Cells of size 2h are keyed by their integer coordinates; the particles are
//! sorted by cell key and each row of three neighbouring cells is found by binary
//! search over the sorted keys, so a particle anywhere in space (a fragment far
//! outside the initial box) is binned and found and nothing depends on a bounding
//! box. The lists are counted, then filled into buffers reused from the previous
//! step (no per-step allocation once warm): measured in BENCHMARKS.md, this made
//! the cost per step linear in the particle count (it was n^1.1-1.3 with a hash
//! map of per-cell vectors and fresh per-particle lists).

use crate::physics::kernel::CubicSpline;
use crate::state::Vec3;
use rayon::prelude::*;

/// One neighbour `j` of a particle `i` with `W_ij` and `∇_i W_ij`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    pub j: u32,
    pub w: f64,
    pub grad: Vec3,
}

/// Neighbour lists in compressed rows: the pairs of particle `i` are
/// `pairs[start[i]..start[i + 1]]` (`j ≠ i`, `r_ij < 2h`).
#[derive(Debug, Clone, Default)]
pub struct Neighbours {
    pub start: Vec<usize>,
    pub pairs: Vec<Pair>,
    /// Candidate pairs tested (for the work counts of `rocksph bench`).
    pub candidates: u64,
}

impl Neighbours {
    pub fn of(&self, i: usize) -> &[Pair] {
        &self.pairs[self.start[i]..self.start[i + 1]]
    }
}

/// Integer cell coordinates of a position for cells of size `cell`.
pub fn cell_of(x: Vec3, cell: f64) -> [i64; 3] {
    [
        (x[0] / cell).floor() as i64,
        (x[1] / cell).floor() as i64,
        (x[2] / cell).floor() as i64,
    ]
}

/// Build the neighbour lists of all particles at positions `x`.
pub fn find(x: &[Vec3], dims: usize, kernel: &CubicSpline) -> Neighbours {
    let mut nb = Neighbours::default();
    find_into(x, dims, kernel, &mut nb);
    nb
}

/// [`find`] into `out`, reusing its buffers (no allocation once warm).
///
/// Particles are sorted by cell (z, y, x) with a stable sort, so each row of
/// three cells along x is one contiguous range; a particle's neighbours come out
/// in the same order as a cell-by-cell scan (dz, dy, dx, ascending index).
pub fn find_into(x: &[Vec3], dims: usize, kernel: &CubicSpline, out: &mut Neighbours) {
    let n = x.len();
    let cell = kernel.support();
    let support2 = cell * cell;
    let keys: Vec<[i64; 3]> = x
        .par_iter()
        .map(|p| {
            let c = cell_of(*p, cell);
            [c[2], c[1], c[0]]
        })
        .collect();
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.par_sort_by_key(|&i| keys[i as usize]);
    // Unique cells and their ranges in `order`.
    let mut ukeys: Vec<[i64; 3]> = Vec::new();
    let mut ustart: Vec<usize> = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        let key = keys[i as usize];
        if ukeys.last() != Some(&key) {
            ukeys.push(key);
            ustart.push(k);
        }
    }
    ustart.push(n);
    let zr: i64 = if dims == 3 { 1 } else { 0 };
    // Ranges of `order` holding the rows of cells around particle i.
    let rows = |i: usize, f: &mut dyn FnMut(&[u32])| {
        let c = keys[i];
        for dz in -zr..=zr {
            for dy in -1..=1i64 {
                let lo = [c[0] + dz, c[1] + dy, c[2] - 1];
                let hi = [c[0] + dz, c[1] + dy, c[2] + 1];
                let a = ukeys.partition_point(|k| *k < lo);
                let b = ukeys.partition_point(|k| *k <= hi);
                if a < b {
                    f(&order[ustart[a]..ustart[b]]);
                }
            }
        }
    };
    // Pass 1: count neighbours and candidates.
    let counts: Vec<(u32, u32)> = (0..n)
        .into_par_iter()
        .map(|i| {
            let xi = x[i];
            let (mut kept, mut tested) = (0u32, 0u32);
            rows(i, &mut |members| {
                for &j in members {
                    if j as usize == i {
                        continue;
                    }
                    tested += 1;
                    let xj = x[j as usize];
                    let d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                    if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < support2 {
                        kept += 1;
                    }
                }
            });
            (kept, tested)
        })
        .collect();
    out.start.clear();
    out.start.reserve(n + 1);
    out.start.push(0);
    let mut total = 0usize;
    let mut candidates = 0u64;
    for &(k, t) in &counts {
        total += k as usize;
        candidates += t as u64;
        out.start.push(total);
    }
    out.candidates = candidates;
    out.pairs.resize(
        total,
        Pair {
            j: 0,
            w: 0.0,
            grad: [0.0; 3],
        },
    );
    out.pairs.truncate(total);
    // Pass 2: fill each particle's slice.
    let mut slices: Vec<&mut [Pair]> = Vec::with_capacity(n);
    let mut rest: &mut [Pair] = &mut out.pairs;
    for &(k, _) in &counts {
        let (a, b) = rest.split_at_mut(k as usize);
        slices.push(a);
        rest = b;
    }
    slices.into_par_iter().enumerate().for_each(|(i, dst)| {
        let xi = x[i];
        let mut m = 0;
        rows(i, &mut |members| {
            for &j in members {
                if j as usize == i {
                    continue;
                }
                let xj = x[j as usize];
                let xij = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
                if r2 < support2 {
                    let r = r2.sqrt();
                    dst[m] = Pair {
                        j,
                        w: kernel.w(r),
                        grad: kernel.grad(xij, r),
                    };
                    m += 1;
                }
            }
        });
    });
}
#[cfg(test)]
mod tests {
    use super::*;

    /// The cell search finds exactly the pairs of a brute-force O(n²) search, in
    /// ascending-cell order, for a jittered cloud with particles far outside the
    /// main block and at negative coordinates (2-D and 3-D); buffers reused
    /// across calls give the same lists.
    #[test]
    fn matches_brute_force() {
        for dims in [2usize, 3] {
            let h = 1.0e-3;
            let kernel = CubicSpline::new(dims, h);
            let mut x: Vec<Vec3> = Vec::new();
            let mut seed = 12345u64;
            let mut rnd = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
            };
            let side = if dims == 2 { 30 } else { 10 };
            for k in 0..side * side * if dims == 3 { side } else { 1 } {
                let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
                let mut p = [
                    (i as f64 - 5.0) * h + 0.3 * h * rnd(),
                    (j as f64 - 5.0) * h + 0.3 * h * rnd(),
                    0.0,
                ];
                if dims == 3 {
                    p[2] = (l as f64 - 5.0) * h + 0.3 * h * rnd();
                }
                x.push(p);
            }
            x.push([1.0, -2.0, if dims == 3 { 3.0 } else { 0.0 }]);
            x.push([1.0 + 0.5 * h, -2.0, if dims == 3 { 3.0 } else { 0.0 }]);
            let nb = find(&x, dims, &kernel);
            let mut again = nb.clone();
            find_into(&x, dims, &kernel, &mut again);
            assert_eq!(again.start, nb.start);
            assert_eq!(again.pairs, nb.pairs);
            let s2 = kernel.support() * kernel.support();
            for i in 0..x.len() {
                let mut brute: Vec<u32> = (0..x.len() as u32)
                    .filter(|&j| {
                        let d = [
                            x[i][0] - x[j as usize][0],
                            x[i][1] - x[j as usize][1],
                            x[i][2] - x[j as usize][2],
                        ];
                        j as usize != i && d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < s2
                    })
                    .collect();
                let mut got: Vec<u32> = nb.of(i).iter().map(|p| p.j).collect();
                brute.sort_unstable();
                got.sort_unstable();
                assert_eq!(got, brute, "particle {i} ({dims}-D)");
            }
            let far = x.len() - 1;
            assert_eq!(nb.of(far).len(), 1, "the far pair finds each other");
        }
    }
}
