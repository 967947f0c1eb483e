//! Cell-list neighbour search (thesis 3.1.6; MODEL.md 2), the CPU twin of the
//! GPU binning passes.
//!
//! Cells of size 2h are keyed by their integer coordinates in a hash map, so a
//! particle anywhere in space (a fragment far outside the initial box) is binned
//! and found; nothing depends on a bounding box.

use crate::physics::kernel::CubicSpline;
use crate::state::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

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
    let cell = kernel.support();
    let mut cells: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    for (i, p) in x.iter().enumerate() {
        cells.entry(cell_of(*p, cell)).or_default().push(i as u32);
    }
    let support2 = cell * cell;
    let zr: i64 = if dims == 3 { 1 } else { 0 };
    let lists: Vec<(Vec<Pair>, u64)> = x
        .par_iter()
        .enumerate()
        .map(|(i, xi)| {
            let c = cell_of(*xi, cell);
            let mut out = Vec::with_capacity(if dims == 3 { 40 } else { 16 });
            let mut tested = 0u64;
            for dz in -zr..=zr {
                for dy in -1..=1 {
                    for dxc in -1..=1 {
                        let key = [c[0] + dxc, c[1] + dy, c[2] + dz];
                        let Some(members) = cells.get(&key) else {
                            continue;
                        };
                        for &j in members {
                            if j as usize == i {
                                continue;
                            }
                            tested += 1;
                            let xj = x[j as usize];
                            let xij = [xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]];
                            let r2 = xij[0] * xij[0] + xij[1] * xij[1] + xij[2] * xij[2];
                            if r2 < support2 {
                                let r = r2.sqrt();
                                out.push(Pair {
                                    j,
                                    w: kernel.w(r),
                                    grad: kernel.grad(xij, r),
                                });
                            }
                        }
                    }
                }
            }
            (out, tested)
        })
        .collect();
    let mut start = Vec::with_capacity(x.len() + 1);
    let total: usize = lists.iter().map(|l| l.0.len()).sum();
    let mut pairs = Vec::with_capacity(total);
    let mut candidates = 0;
    start.push(0);
    for (l, t) in lists {
        pairs.extend_from_slice(&l);
        candidates += t;
        start.push(pairs.len());
    }
    Neighbours {
        start,
        pairs,
        candidates,
    }
}
