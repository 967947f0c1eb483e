//! Cell-list neighbour search (thesis 3.1.6; MODEL.md 2), the CPU twin of the
//! GPU binning passes.
//!
//! Cells are keyed by their integer coordinates; the particles are sorted by
//! cell key and each row of three neighbouring cells is found by binary search
//! over the sorted keys, so a particle anywhere in space (a fragment far outside
//! the initial box) is binned and found and nothing depends on a bounding box.
//! The stepper keeps [`Verlet`] lists: the cell scan runs at the support plus a
//! skin, and only when a particle has moved more than half the skin; each step
//! filters the pairs within the support from those candidates into buffers
//! reused from the previous step. Every list is in ascending `j`, so the lists
//! are the same whichever way they were found.

use crate::physics::kernel::CubicSpline;
use crate::physics::tensor::{outer, v3};
use crate::state::{ParticleState, Vec3};
use glam::DMat3;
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

/// `Σ_j V_j (f_j − f_i) ⊗ ∇_i W_ij` over the neighbours of `i` (`V_j = m_j/ρ_j`),
/// the uncorrected gradient of the field `f`: of the positions it is the moment
/// matrix `M_i` (`correction`), of the velocities the raw velocity gradient
/// (`velocity_gradient`).
pub fn gradient_sum(i: usize, s: &ParticleState, nb: &Neighbours, f: &[Vec3]) -> DMat3 {
    let fi = v3(f[i]);
    let mut m = DMat3::ZERO;
    for p in nb.of(i) {
        let j = p.j as usize;
        let vol = s.mass[j] / s.rho[j];
        m += outer(vol * (v3(f[j]) - fi), v3(p.grad));
    }
    m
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

/// [`find`] into `out`, reusing its buffers (no allocation once warm): a cell
/// scan at the kernel support, then the kernel values of the pairs found.
/// Each particle's neighbours come out in ascending `j`, so the lists (and every
/// sum over them) do not depend on how they were found ([`Verlet`] gives the
/// same lists).
pub fn find_into(x: &[Vec3], dims: usize, kernel: &CubicSpline, out: &mut Neighbours) {
    let mut c = Candidates::default();
    c.scan(x, dims, kernel.support());
    c.fill(x, kernel, out);
    out.candidates = c.tested;
}

/// Candidate lists in compressed rows: the `j` of particle `i` (ascending) are
/// `j[start[i]..start[i + 1]]`, every pair closer than the scan radius.
#[derive(Debug, Clone, Default)]
struct Candidates {
    start: Vec<usize>,
    j: Vec<u32>,
    /// Pairs tested by the cell scan that built them.
    tested: u64,
}

impl Candidates {
    /// Every pair closer than `radius`: particles are sorted by cell (cells of
    /// size `radius`, keyed by integer coordinates, z, y, x) with a stable sort,
    /// so each row of three cells along x is one contiguous range found by
    /// binary search; nothing depends on a bounding box, so a fragment far
    /// outside the specimen is binned and found like any other particle.
    fn scan(&mut self, x: &[Vec3], dims: usize, radius: f64) {
        let n = x.len();
        let r2max = radius * radius;
        let keys: Vec<[i64; 3]> = x
            .par_iter()
            .map(|p| {
                let c = cell_of(*p, radius);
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
        let found: Vec<(Vec<u32>, u32)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let xi = x[i];
                let c = keys[i];
                let (mut js, mut tested) = (Vec::new(), 0u32);
                for dz in -zr..=zr {
                    for dy in -1..=1i64 {
                        let lo = [c[0] + dz, c[1] + dy, c[2] - 1];
                        let hi = [c[0] + dz, c[1] + dy, c[2] + 1];
                        let a = ukeys.partition_point(|k| *k < lo);
                        let b = ukeys.partition_point(|k| *k <= hi);
                        for &j in &order[ustart[a.min(b)]..ustart[b]] {
                            if j as usize == i {
                                continue;
                            }
                            tested += 1;
                            let xj = x[j as usize];
                            let d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                            if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2max {
                                js.push(j);
                            }
                        }
                    }
                }
                js.sort_unstable();
                (js, tested)
            })
            .collect();
        self.start.clear();
        self.start.push(0);
        self.j.clear();
        self.tested = 0;
        for (js, tested) in &found {
            self.j.extend_from_slice(js);
            self.start.push(self.j.len());
            self.tested += *tested as u64;
        }
    }

    /// The neighbour lists (pairs closer than the kernel support, ascending `j`,
    /// with `W_ij` and `∇_i W_ij` at the positions `x`) from these candidates.
    fn fill(&self, x: &[Vec3], kernel: &CubicSpline, out: &mut Neighbours) {
        let n = x.len();
        let support2 = kernel.support2();
        let close = |i: usize, j: u32| {
            let (xi, xj) = (x[i], x[j as usize]);
            let d = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
            (d, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        };
        let counts: Vec<usize> = (0..n)
            .into_par_iter()
            .map(|i| {
                self.j[self.start[i]..self.start[i + 1]]
                    .iter()
                    .filter(|&&j| close(i, j).1 < support2)
                    .count()
            })
            .collect();
        out.start.clear();
        out.start.reserve(n + 1);
        out.start.push(0);
        let mut total = 0usize;
        for &k in &counts {
            total += k;
            out.start.push(total);
        }
        out.pairs.resize(
            total,
            Pair {
                j: 0,
                w: 0.0,
                grad: [0.0; 3],
            },
        );
        out.pairs.truncate(total);
        let mut slices: Vec<&mut [Pair]> = Vec::with_capacity(n);
        let mut rest: &mut [Pair] = &mut out.pairs;
        for &k in &counts {
            let (a, b) = rest.split_at_mut(k);
            slices.push(a);
            rest = b;
        }
        slices.into_par_iter().enumerate().for_each(|(i, dst)| {
            let mut m = 0;
            for &j in &self.j[self.start[i]..self.start[i + 1]] {
                let (xij, r2) = close(i, j);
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
    }
}

/// Fraction of the kernel support added as the skin of the [`Verlet`] lists.
pub const VERLET_SKIN: f64 = 0.2;

/// Verlet lists (Verlet 1967): candidates within the support 2h plus a skin
/// `s = VERLET_SKIN · 2h`, kept while no particle has moved more than `s/2`
/// since they were built (then no pair outside `2h + s` at the build can be
/// within `2h`), and the neighbour lists of each step filtered from them at the
/// current positions. The lists are exactly those of [`find_into`] (the same
/// pairs, ascending `j`, the same kernel values), so the results do not depend
/// on when the candidates were rebuilt; in a slowly loaded solid the particles
/// move far less than `s/2` between rebuilds, which saves the cell scan (most of
/// the step's time, BENCHMARKS.md).
#[derive(Debug, Clone, Default)]
pub struct Verlet {
    candidates: Candidates,
    /// Positions at the last build.
    x_ref: Vec<Vec3>,
    /// Builds so far (for tests and the bench).
    pub builds: u64,
}

impl Verlet {
    /// Forget the candidates (a new state was uploaded).
    pub fn invalidate(&mut self) {
        self.x_ref.clear();
    }

    /// The neighbour lists at positions `x` into `out`, rebuilding the
    /// candidates first when a particle moved more than half the skin (or the
    /// positions are not finite, or the particle count changed).
    pub fn update(&mut self, x: &[Vec3], dims: usize, kernel: &CubicSpline, out: &mut Neighbours) {
        let skin = VERLET_SKIN * kernel.support();
        let limit = 0.25 * skin * skin;
        let stale = self.x_ref.len() != x.len()
            || x.par_iter().zip(&self.x_ref).any(|(a, b)| {
                let d2 = (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2);
                // A NaN displacement is stale too.
                d2.is_nan() || d2 > limit
            });
        if stale {
            self.candidates.scan(x, dims, kernel.support() + skin);
            self.x_ref.clear();
            self.x_ref.extend_from_slice(x);
            self.builds += 1;
        }
        self.candidates.fill(x, kernel, out);
        out.candidates = self.candidates.j.len() as u64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 64-bit LCG (Knuth's MMIX constants) giving uniform values on [-0.5, 0.5).
    fn jitter(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        }
    }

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
            let mut rnd = jitter(12345);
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

    /// The Verlet lists equal a fresh search at every step of a cloud whose
    /// particles drift by random amounts (some far more than the skin, one to a
    /// NaN position and back), and are rebuilt only when a particle has moved
    /// more than half the skin.
    #[test]
    fn verlet_lists_equal_a_fresh_search() {
        for dims in [2usize, 3] {
            let h = 1.0e-3;
            let kernel = CubicSpline::new(dims, h);
            let side = if dims == 2 { 24 } else { 8 };
            let mut rnd = jitter(99);
            let mut x: Vec<Vec3> = (0..side * side * if dims == 3 { side } else { 1 })
                .map(|k| {
                    let (i, j, l) = (k % side, (k / side) % side, k / (side * side));
                    [
                        i as f64 * h,
                        j as f64 * h,
                        if dims == 3 { l as f64 * h } else { 0.0 },
                    ]
                })
                .collect();
            let mut v = Verlet::default();
            let mut got = Neighbours::default();
            let skin = VERLET_SKIN * kernel.support();
            for step in 0..40 {
                // Small drifts most steps (a tenth of the skin at most), a large
                // jump of one particle every 10th step, a NaN at step 25.
                let amp = if step % 10 == 9 {
                    3.0 * skin
                } else {
                    0.02 * skin
                };
                for p in x.iter_mut() {
                    for c in p.iter_mut().take(dims) {
                        *c += amp * rnd() * if step % 10 == 9 { 0.0 } else { 1.0 };
                    }
                }
                if step % 10 == 9 {
                    x[7][0] += amp;
                }
                if step == 25 {
                    x[3][0] = f64::NAN;
                }
                if step == 26 {
                    x[3][0] = 3.0 * h;
                }
                v.update(&x, dims, &kernel, &mut got);
                let want = find(&x, dims, &kernel);
                assert_eq!(got.start, want.start, "{dims}-D step {step}");
                assert_eq!(got.pairs, want.pairs, "{dims}-D step {step}");
            }
            assert!(
                v.builds >= 5 && v.builds <= 12,
                "{dims}-D: {} builds in 40 steps",
                v.builds
            );
        }
    }
}
