//! The host's replica of the GPU's neighbour search for the work model
//! ([`super::model`]): the hashed cell grid of `shaders/shared/cells.wgsl`, the
//! cell walk a gather runs over it, and the Verlet lists built from it, counted
//! lane by lane as a SIMT GPU would execute them.

use super::model::LoopCounts;

/// The hashed cell grid of the GPU (`shaders/shared/cells.wgsl`), over the
/// particles in dispatch order.
pub(super) struct HostGrid {
    pub(super) cell: Vec<[i32; 3]>,
    /// Slot k holds `sorted[start[k] .. start[k + 1]]`.
    pub(super) start: Vec<u32>,
    /// Positions (dispatch order) in slot order.
    pub(super) sorted: Vec<u32>,
    pub(super) ky: u32,
    pub(super) kz: u32,
    pub(super) mask: u32,
}

impl HostGrid {
    /// Bin `pos` (f32, dispatch order) into cells of `1 / inv_cell` hashed with
    /// strides (`ky`, `kz`) into `table` slots; a stable counting sort.
    pub(super) fn new(
        pos: &[[f32; 3]],
        inv_cell: f32,
        (ky, kz): (u32, u32),
        table: usize,
    ) -> HostGrid {
        let mask = (table - 1) as u32;
        let cell: Vec<[i32; 3]> = pos
            .iter()
            .map(|p| p.map(|x| (x * inv_cell).floor().clamp(-1.0e9, 1.0e9) as i32))
            .collect();
        let mut g = HostGrid {
            cell,
            start: vec![0; table + 1],
            sorted: vec![0; pos.len()],
            ky,
            kz,
            mask,
        };
        let slots: Vec<u32> = g.cell.iter().map(|c| g.slot(*c)).collect();
        for &s in &slots {
            g.start[s as usize + 1] += 1;
        }
        for k in 0..table {
            g.start[k + 1] += g.start[k];
        }
        let mut fill = g.start.clone();
        for (i, &s) in slots.iter().enumerate() {
            g.sorted[fill[s as usize] as usize] = i as u32;
            fill[s as usize] += 1;
        }
        g
    }

    /// `hash_cell` of `cells.wgsl`.
    pub(super) fn slot(&self, c: [i32; 3]) -> u32 {
        (c[0] as u32)
            .wrapping_add((c[1] as u32).wrapping_mul(self.ky))
            .wrapping_add((c[2] as u32).wrapping_mul(self.kz))
            & self.mask
    }

    /// The n-th neighbour cell of `c` (`neighbour_cell` of `grid.wgsl`: z
    /// outermost, x innermost).
    pub(super) fn neighbour(c: [i32; 3], n: u32, dims: usize) -> [i32; 3] {
        let zr = if dims == 3 { 1 } else { 0 };
        [
            c[0] + (n % 3) as i32 - 1,
            c[1] + ((n / 3) % 3) as i32 - 1,
            c[2] + (n / 9) as i32 - zr,
        ]
    }

    pub(super) fn range(&self, c: [i32; 3]) -> (u32, u32) {
        let s = self.slot(c) as usize;
        (self.start[s], self.start[s + 1])
    }
}

pub(super) fn cells_visited(dims: usize) -> u32 {
    if dims == 3 {
        27
    } else {
        9
    }
}

/// r² of positions i, j in f32 (`pair_vec` with u = x − x0 folded in).
pub(super) fn r2(pos: &[[f32; 3]], i: usize, j: usize) -> f32 {
    let d = [
        pos[i][0] - pos[j][0],
        pos[i][1] - pos[j][1],
        pos[i][2] - pos[j][2],
    ];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// The geometry a loop is counted on: positions in dispatch order, which
/// threads run the loop, the support² in f32.
pub(super) struct Walk<'a> {
    pub(super) pos: &'a [[f32; 3]],
    pub(super) active: &'a [bool],
    pub(super) support2: f32,
    pub(super) warp: usize,
}

impl Walk<'_> {
    /// Counts of the cell walk of `grid` (the gather loop of `grid.wgsl`).
    pub(super) fn cells(&self, grid: &HostGrid, dims: usize) -> LoopCounts {
        let mut out = LoopCounts::default();
        let n = self.pos.len();
        let w = self.warp;
        let mut ranges = vec![(0u32, 0u32); w];
        for g0 in (0..n).step_by(w) {
            let lanes: Vec<usize> = (g0..(g0 + w).min(n)).filter(|&t| self.active[t]).collect();
            if lanes.is_empty() {
                continue;
            }
            for c in 0..cells_visited(dims) {
                let mut m = 0;
                for (l, &t) in lanes.iter().enumerate() {
                    ranges[l] = grid.range(HostGrid::neighbour(grid.cell[t], c, dims));
                    m = m.max(ranges[l].1 - ranges[l].0);
                }
                out.lane_iterations += (w as u64) * m as u64;
                for k in 0..m {
                    let mut any = false;
                    for (l, &t) in lanes.iter().enumerate() {
                        let (s, e) = ranges[l];
                        if s + k >= e {
                            continue;
                        }
                        let j = grid.sorted[(s + k) as usize] as usize;
                        if j == t {
                            continue;
                        }
                        out.candidates += 1;
                        let cj = HostGrid::neighbour(grid.cell[t], c, dims);
                        if grid.cell[j] == cj && r2(self.pos, t, j) < self.support2 {
                            out.kept += 1;
                            any = true;
                        }
                    }
                    if any {
                        out.body_lane_iterations += w as u64;
                    }
                }
            }
        }
        out
    }

    /// Counts of a loop over the lists (`lists[t]` of thread t).
    pub(super) fn lists(&self, lists: &[Vec<u32>]) -> LoopCounts {
        let mut out = LoopCounts::default();
        let n = self.pos.len();
        let w = self.warp;
        for g0 in (0..n).step_by(w) {
            let lanes: Vec<usize> = (g0..(g0 + w).min(n)).filter(|&t| self.active[t]).collect();
            let m = lanes.iter().map(|&t| lists[t].len()).max().unwrap_or(0);
            out.lane_iterations += (w * m) as u64;
            for k in 0..m {
                let mut any = false;
                for &t in &lanes {
                    if let Some(&j) = lists[t].get(k) {
                        out.candidates += 1;
                        if r2(self.pos, t, j as usize) < self.support2 {
                            out.kept += 1;
                            any = true;
                        }
                    }
                }
                if any {
                    out.body_lane_iterations += w as u64;
                }
            }
        }
        out
    }
}

/// The Verlet lists: for each thread, the particles within `radius` (f32
/// r² < radius²) found by the cell walk of `grid`, in walk order.
pub(super) fn build_lists(
    grid: &HostGrid,
    pos: &[[f32; 3]],
    radius: f64,
    dims: usize,
) -> Vec<Vec<u32>> {
    let r2max = (radius * radius) as f32;
    (0..pos.len())
        .map(|t| {
            let mut l = Vec::new();
            for c in 0..cells_visited(dims) {
                let cc = HostGrid::neighbour(grid.cell[t], c, dims);
                let (s, e) = grid.range(cc);
                for k in s..e {
                    let j = grid.sorted[k as usize];
                    if j as usize != t
                        && grid.cell[j as usize] == cc
                        && r2(pos, t, j as usize) < r2max
                    {
                        l.push(j);
                    }
                }
            }
            l
        })
        .collect()
}
