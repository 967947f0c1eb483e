//! The work model of `rocksph bench`: per pass of the GPU step (each [`Pass`]
//! of `src/passes.rs` with its dispatches, `gpu::dispatch::entry_points`, or a
//! run of passes fused into one dispatch, `gpu::dispatch::grouped`), the
//! work a GPU does, counted on the host from the scene, without a GPU:
//!
//! - **candidates** tested and pairs **kept** (r < 2h) by the gather loops, each
//!   ordered pair once (as `shaders/pair_counts.wgsl` counts them);
//! - **lane iterations** as a `warp`-wide SIMT machine executes the loops: the
//!   particle threads in dispatch order, grouped `warp` at a time; a group runs
//!   each loop as many times as its longest lane, so every trip costs `warp`
//!   lanes ([`LoopCounts`]). The cell walk is two nested loops (27 or 9 cells
//!   outer, the slot's candidates inner), and the group reconverges after each
//!   inner loop, so its lane iterations are `warp × Σ_cells max_lanes(count)`;
//!   a list loop's are `warp × max_lanes(length)`. **Body lane iterations** are
//!   the trips in which at least one lane keeps its pair: the pair body runs
//!   (masked) for the whole group then. SIMT efficiency = kept / lane iterations;
//! - **bytes read and written** by each dispatch: every particle-sized array
//!   the entry point reads (or writes) counted once, from naga's analysis of
//!   the scene's composed shader variant ([`naga::valid::GlobalUse`]); gathers
//!   of neighbour data are taken to hit the caches (the particles are in cell
//!   order), and list entries are streamed (4 B per candidate). The boundary
//!   passes, whose specimen threads return after reading their group, count
//!   the rest for the groups of threads with a platen thread only. Other early
//!   returns (the platens in `integrate_velocity` and `constitutive`) are not
//!   taken off: those figures are upper bounds;
//! - **dispatches** per step.
//!
//! The cell grid is the GPU's: cells of size 2h hashed into the same table with
//! the same strides (`gpu::buffers::hash_strides`), positions and the r² < 4h²
//! test in f32 as the shaders compute them, and the dispatch order the
//! reordering gives (slot order; within a slot, ascending index, where the GPU's
//! atomic ranks give some order; the cell walk's counts do not depend on it,
//! since particles of one cell walk the same cells).
//!
//! The neighbour search is a parameter ([`Search`]): today's cell walk, or
//! Verlet lists with a skin s (candidates = particles within 2h + s at the
//! build, stored slot-major: entry k of every particle together), built by a
//! 27/9-cell walk over cells of size 2h + s and rebuilt every `rebuild_every`
//! steps (the binning and the build then run only on those steps; every step
//! runs a skin check over the particles).

use super::search::{build_lists, HostGrid, Walk};
use crate::gpu::buffers::{self, hash_strides, Sizes, COUNTS, MATERIALS, PARAMS};
use crate::gpu::dispatch::{grouped, Over, BINNING};
use crate::gpu::shaders::{self, Variant, PASSES, SCAN_BLOCK};
use crate::passes::{Pass, PassList};
use crate::state::{Group, ParticleState, Scene};
use serde::Serialize;
use std::collections::HashMap;

/// The neighbour search the model describes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum Search {
    /// The GPU's search before its neighbour lists: every gather walks the 27 (9) cells of size 2h.
    CellWalk,
    /// Verlet lists: the particles within 2h + `skin` (m) at the build,
    /// slot-major, rebuilt every `rebuild_every` steps.
    Verlet { skin: f64, rebuild_every: u32 },
}

impl Search {
    pub fn label(&self) -> String {
        match self {
            Search::CellWalk => "cell walk".into(),
            Search::Verlet {
                skin,
                rebuild_every,
            } => format!(
                "Verlet lists, skin {:.3} mm, rebuilt every {rebuild_every} steps",
                skin * 1e3
            ),
        }
    }
}

/// Trip counts of one loop over all threads of a dispatch.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct LoopCounts {
    /// Candidate pairs tested (j ≠ i).
    pub candidates: u64,
    /// Pairs kept (r < 2h).
    pub kept: u64,
    /// `warp` × the trips of each group of `warp` threads (its longest lane).
    pub lane_iterations: u64,
    /// `warp` × the trips in which some lane of the group keeps its pair.
    pub body_lane_iterations: u64,
}

/// What the model counts for one pass.
#[derive(Debug, Clone, Serialize)]
pub struct PassWork {
    /// The pass name (`Pass::name`; `skin_check` and `build_lists` for the list
    /// search's own passes).
    pub pass: String,
    /// The pass runs once every this many steps (1: every step).
    pub every: u32,
    /// Dispatches each time it runs.
    pub dispatches: u32,
    /// Threads launched each time (all dispatches).
    pub threads: u64,
    /// The gather loop's counts (`None`: no neighbour loop).
    pub loops: Option<LoopCounts>,
    /// kept / lane iterations.
    pub simt_efficiency: Option<f64>,
    pub bytes_read: u64,
    pub bytes_written: u64,
}

/// The model of one scene's step.
#[derive(Debug, Clone, Serialize)]
pub struct WorkModel {
    pub search: Search,
    pub search_label: String,
    pub warp: usize,
    pub particles: usize,
    pub passes: Vec<PassWork>,
}

/// Per-step totals of a [`WorkModel`] (passes that run every R steps count 1/R).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct StepTotals {
    pub dispatches: f64,
    pub candidates: f64,
    pub kept: f64,
    pub lane_iterations: f64,
    pub body_lane_iterations: f64,
    pub bytes: f64,
}

impl WorkModel {
    pub fn totals(&self) -> StepTotals {
        let mut t = StepTotals::default();
        for p in &self.passes {
            let f = 1.0 / p.every.max(1) as f64;
            t.dispatches += p.dispatches as f64 * f;
            t.bytes += (p.bytes_read + p.bytes_written) as f64 * f;
            if let Some(l) = &p.loops {
                t.candidates += l.candidates as f64 * f;
                t.kept += l.kept as f64 * f;
                t.lane_iterations += l.lane_iterations as f64 * f;
                t.body_lane_iterations += l.body_lane_iterations as f64 * f;
            }
        }
        t
    }
}

/// Bytes read and written by each entry point of the scene's shader variant,
/// from naga's use analysis: every particle-, count- or fixed-sized buffer the
/// entry point reads (writes) counts its size once; the constants (params,
/// materials) are left out.
struct Traffic {
    sizes: Sizes,
    variant: Variant,
    modules: HashMap<&'static str, (naga::Module, naga::valid::ModuleInfo)>,
}

impl Traffic {
    fn new(variant: Variant, sizes: Sizes) -> Result<Traffic, String> {
        let mut modules = HashMap::new();
        for p in PASSES {
            let src = variant.compose(p);
            let m = shaders::validate(&src).map_err(|e| format!("shader {}: {e}", p.name))?;
            modules.insert(p.name, m);
        }
        Ok(Traffic {
            sizes,
            variant,
            modules,
        })
    }

    /// (read, written) bytes of `file::entry`, less the bindings in `skip`.
    fn of(&self, file: &str, entry: &str, skip: &[u32]) -> Result<(u64, u64), String> {
        let (module, info) = self
            .modules
            .get(file)
            .ok_or_else(|| format!("no shader file {file}"))?;
        let idx = module
            .entry_points
            .iter()
            .position(|e| e.name == entry)
            .ok_or_else(|| format!("{file}: no entry point {entry}"))?;
        let fi = info.get_entry_point(idx);
        let (mut read, mut written) = (0, 0);
        for (h, g) in module.global_variables.iter() {
            let Some(rb) = &g.binding else { continue };
            let used = fi[h];
            if rb.group != 0
                || used.is_empty()
                || rb.binding == PARAMS.binding
                || rb.binding == MATERIALS.binding
                || skip.contains(&rb.binding)
            {
                continue;
            }
            let Some(spec) = buffers::of_variant(&self.variant).find(|s| s.binding == rb.binding)
            else {
                continue;
            };
            let bytes = self.sizes.bytes(spec);
            if used.intersects(naga::valid::GlobalUse::READ | naga::valid::GlobalUse::ATOMIC) {
                read += bytes;
            }
            if used.intersects(naga::valid::GlobalUse::WRITE | naga::valid::GlobalUse::ATOMIC) {
                written += bytes;
            }
        }
        Ok((read, written))
    }

    /// The prefix sum, level by level (`gpu::dispatch`'s `encode_scan`):
    /// dispatches, threads, bytes read, bytes written. Each `scan_blocks` reads
    /// and rewrites its level and writes the block sums one level up; each
    /// `add_offsets` reads the sums and rewrites the level below.
    fn scan(&self) -> (u32, u64, u64, u64) {
        let mut lens = vec![self.sizes.counts_len as u64];
        lens.extend(self.sizes.scan_levels.iter().map(|&l| l as u64));
        let levels = lens.len();
        let block = SCAN_BLOCK as u64;
        let (mut threads, mut read, mut written) = (0, 0, 0);
        for (l, len) in lens.iter().enumerate() {
            threads += len;
            read += 4 * len;
            written += 4 * len + 4 * len / block;
            if l + 1 < levels {
                threads += len;
                read += 4 * len + 4 * len / block;
                written += 4 * len;
            }
        }
        (2 * levels as u32 - 1, threads, read, written)
    }
}

/// The bindings of the cell grid that a gather reads (`grid.wgsl`): a list
/// search reads its lists in their place.
const GRID_BINDINGS: [u32; 3] = [15, COUNTS.binding, 18];

/// Positions in f32 as the shaders form them: x0 (f32) + u (f32).
fn gpu_positions(s: &ParticleState) -> Vec<[f32; 3]> {
    (0..s.len())
        .map(|i| std::array::from_fn(|k| s.x0[i][k] as f32 + (s.x[i][k] - s.x0[i][k]) as f32))
        .collect()
}

/// The work model of one step of `scene` from `state` with `search`, for a
/// `warp`-wide GPU.
pub fn work_model(
    scene: &Scene,
    state: &ParticleState,
    search: Search,
    warp: usize,
) -> Result<WorkModel, String> {
    let warp = warp.max(1);
    let n = state.len();
    let dims = scene.dims;
    let support = scene.kernel.support();
    let variant = Variant::of(scene);
    let sizes = Sizes::new(n, scene.materials.len(), 65_535);
    let traffic = Traffic::new(variant, sizes.clone())?;
    // The GPU's order after the reordering: the slot order of the 2h grid.
    let pos0 = gpu_positions(state);
    let strides = hash_strides(&state.x, support);
    let inv_cell = (1.0 / support) as f32;
    let order = HostGrid::new(&pos0, inv_cell, strides, sizes.table).sorted;
    let pos: Vec<[f32; 3]> = order.iter().map(|&i| pos0[i as usize]).collect();
    let group: Vec<Group> = order.iter().map(|&i| state.group[i as usize]).collect();
    let grid = HostGrid::new(&pos, inv_cell, strides, sizes.table);
    let all = vec![true; n];
    let platens: Vec<bool> = group.iter().map(|g| *g != Group::Specimen).collect();
    // The share of groups of `warp` threads with a platen thread.
    let groups = platens.chunks(warp);
    let platen_groups =
        groups.clone().filter(|g| g.iter().any(|&p| p)).count() as f64 / groups.len().max(1) as f64;
    let walk = |active: &[bool]| {
        Walk {
            pos: &pos,
            active,
            support2: scene.kernel.support2() as f32,
            warp,
        }
        .cells(&grid, dims)
    };
    let lists = match search {
        Search::CellWalk => None,
        Search::Verlet { skin, .. } => {
            let r = support + skin;
            let g = HostGrid::new(
                &pos,
                (1.0 / r) as f32,
                hash_strides(&state.x, r),
                sizes.table,
            );
            Some((build_lists(&g, &pos, r, dims), g))
        }
    };
    let list_walk = |lists: &[Vec<u32>], active: &[bool]| {
        Walk {
            pos: &pos,
            active,
            support2: scene.kernel.support2() as f32,
            warp,
        }
        .lists(lists)
    };
    // The two loops every gather runs (all threads; platen threads only).
    let (loop_all, loop_platens) = match &lists {
        None => (walk(&all), walk(&platens)),
        Some((l, _)) => (list_walk(l, &all), list_walk(l, &platens)),
    };
    let every_build = match search {
        Search::CellWalk => 1,
        Search::Verlet { rebuild_every, .. } => rebuild_every.max(1),
    };
    let mut out = Vec::new();
    let list = PassList::of(scene);
    for (run, ds) in grouped(list.passes()) {
        // A fused run (`gpu::dispatch::FUSED`) is one row, named after its
        // passes; only single passes gather.
        let p = &run[0];
        let name: Vec<&str> = run.iter().map(|p| p.name()).collect();
        let mut w = PassWork {
            pass: name.join("+"),
            every: if *p == Pass::Neighbours {
                every_build
            } else {
                1
            },
            dispatches: 0,
            threads: 0,
            loops: None,
            simt_efficiency: None,
            bytes_read: 0,
            bytes_written: 0,
        };
        let gather = match p {
            _ if run.len() > 1 => None,
            Pass::Correction
            | Pass::Momentum
            | Pass::Energy
            | Pass::VelocityGradient
            | Pass::Smoothing
            | Pass::Shepard => Some(loop_all),
            Pass::BoundaryStress | Pass::BoundaryVelocity => Some(loop_platens),
            _ => None,
        };
        for d in ds {
            // The neighbour pass counts its binning only: the cell walk (the GPU
            // before its lists) ran nothing else, and with lists the skin test
            // and the build are their own rows below (`skin_check`,
            // `build_lists`); the one-thread `plan` is left out.
            if *p == Pass::Neighbours && !BINNING.iter().any(|b| b.entry == d.entry) {
                continue;
            }
            match d.over {
                Over::Scan => {
                    let (k, t, r, wr) = traffic.scan();
                    w.dispatches += k;
                    w.threads += t;
                    w.bytes_read += r;
                    w.bytes_written += wr;
                    continue;
                }
                Over::Counts => w.threads += sizes.counts_len as u64,
                Over::Particles | Over::Direct => w.threads += n as u64,
                Over::One => w.threads += 1,
            }
            w.dispatches += 1;
            // A gather's own loop is the first dispatch of Smoothing/Shepard
            // ("main"); "apply" has none.
            let loops_here = gather.is_some() && d.entry != "apply";
            let skip: &[u32] = if lists.is_some() && loops_here {
                &GRID_BINDINGS
            } else {
                &[]
            };
            let (mut r, mut wr) = traffic.of(d.file, d.entry, skip)?;
            if matches!(p, Pass::BoundaryStress | Pass::BoundaryVelocity) {
                // Specimen threads read their group and return: the rest is
                // read (written) by the groups of threads with a platen lane.
                let info = 4 * n as u64;
                r = info + ((r - info.min(r)) as f64 * platen_groups) as u64;
                wr = (wr as f64 * platen_groups) as u64;
            }
            w.bytes_read += r;
            w.bytes_written += wr;
            if loops_here {
                if let (Some(l), Some(_)) = (&gather, &lists) {
                    // The list entries (4 B each, streamed) and the lengths.
                    w.bytes_read += 4 * l.candidates + 4 * n as u64;
                }
            }
        }
        if let Some(l) = gather {
            w.simt_efficiency = Some(l.kept as f64 / (l.lane_iterations.max(1)) as f64);
            w.loops = Some(l);
        }
        out.push(w);
    }
    if let (
        Some((l, g)),
        Search::Verlet {
            skin,
            rebuild_every,
        },
    ) = (&lists, search)
    {
        // The build: a cell walk over cells of 2h + s keeping the particles
        // within 2h + s, writing the lists (slot-major, padded to the longest)
        // and their lengths; it reads what the pair test reads (the
        // `pair_counts` walk's bindings).
        let longest = l.iter().map(Vec::len).max().unwrap_or(0) as u64;
        let counts = Walk {
            pos: &pos,
            active: &all,
            support2: ((support + skin) * (support + skin)) as f32,
            warp,
        }
        .cells(g, dims);
        let (r, _) = traffic.of("pair_counts", "main", &[])?;
        out.insert(
            1,
            PassWork {
                pass: "build_lists".into(),
                every: rebuild_every.max(1),
                dispatches: 1,
                threads: n as u64,
                simt_efficiency: Some(counts.kept as f64 / counts.lane_iterations.max(1) as f64),
                loops: Some(counts),
                bytes_read: r,
                bytes_written: 4 * n as u64 * (longest + 1),
            },
        );
        // Every step: has any particle moved more than s/2 since the build?
        // Reads u and u at the build (16 B each per particle).
        out.insert(
            1,
            PassWork {
                pass: "skin_check".into(),
                every: 1,
                dispatches: 1,
                threads: n as u64,
                loops: None,
                simt_efficiency: None,
                bytes_read: 32 * n as u64,
                bytes_written: 0,
            },
        );
    }
    Ok(WorkModel {
        search,
        search_label: search.label(),
        warp,
        particles: n,
        passes: out,
    })
}

#[cfg(test)]
mod tests {
    use super::super::search::r2;
    use super::*;
    use crate::case::Case;

    /// A box lattice between platens (the platens continue the lattice over
    /// the box's footprint, so all particles form one L × M × N lattice), with
    /// h = 1.3 dx: support² = 6.76 dx², away from every lattice r² (1, 2, 3, 4,
    /// 5, 6, 8, ...), so f32 rounding cannot move a pair across it.
    fn lattice(dims: usize) -> (Scene, ParticleState) {
        let json = if dims == 3 {
            r#"{ "name": "lattice", "dimension": "3d",
                 "geometry": { "shape": "box", "size": [0.006, 0.005, 0.008] },
                 "particles": { "spacing": 1.0e-3, "h_over_dx": 1.3 },
                 "material": { "preset": "granite", "model": "elastic" },
                 "loading": { "kind": "platens", "v0": 0.01 },
                 "run": { "end_time": 1.0e-4 } }"#
        } else {
            r#"{ "name": "lattice", "dimension": "2d-plane-stress",
                 "geometry": { "shape": "box", "size": [0.009, 0.012] },
                 "particles": { "spacing": 1.0e-3, "h_over_dx": 1.3 },
                 "material": { "preset": "granite", "model": "elastic" },
                 "loading": { "kind": "platens", "v0": 0.01 },
                 "run": { "end_time": 1.0e-4 } }"#
        };
        let case = Case::from_json(json, &[]).expect("valid case");
        let state = crate::setup::try_build(&case).expect("state");
        (Scene::new(&case), state)
    }

    /// The lattice's extents (distinct coordinates per axis).
    fn extents(s: &ParticleState, dx: f64) -> [i64; 3] {
        std::array::from_fn(|k| {
            let mut v: Vec<i64> =
                s.x.iter()
                    .map(|p| (p[k] / dx * 2.0).round() as i64)
                    .collect();
            v.sort_unstable();
            v.dedup();
            v.len() as i64
        })
    }

    /// Hand count of the ordered pairs with r < 2h = 2.6 dx in a full
    /// L × M × N lattice: the offsets d with |d|² ≤ 6 (3-D: 80 of them, 2-D:
    /// 20), each found (L − |d_x|)(M − |d_y|)(N − |d_z|) times.
    fn hand_kept(ext: [i64; 3], dims: usize) -> u64 {
        let zr = if dims == 3 { 2 } else { 0 };
        let mut offsets = 0;
        let mut pairs = 0;
        for a in -2i64..=2 {
            for b in -2i64..=2 {
                for c in -zr..=zr {
                    let r2 = a * a + b * b + c * c;
                    if r2 == 0 || r2 > 6 {
                        continue;
                    }
                    offsets += 1;
                    pairs += (ext[0] - a.abs()).max(0)
                        * (ext[1] - b.abs()).max(0)
                        * (ext[2] - c.abs()).max(0);
                }
            }
        }
        assert_eq!(offsets, if dims == 3 { 80 } else { 20 });
        pairs as u64
    }

    fn pass<'a>(m: &'a WorkModel, name: &str) -> &'a PassWork {
        m.passes
            .iter()
            .find(|p| p.pass == name)
            .unwrap_or_else(|| panic!("no pass {name}"))
    }

    /// Brute force over all ordered pairs (i ≠ j, i among `from`): those whose
    /// f32 cells (of size `cell`) are within one of each other, and those with
    /// f32 r² < `radius`².
    fn brute(
        s: &ParticleState,
        cell: f64,
        radius: f64,
        from: impl Fn(usize) -> bool,
    ) -> (u64, u64) {
        let pos = gpu_positions(s);
        let inv = (1.0 / cell) as f32;
        let c: Vec<[i32; 3]> = pos
            .iter()
            .map(|p| p.map(|x| (x * inv).floor() as i32))
            .collect();
        let r2max = (radius * radius) as f32;
        let (mut near, mut within) = (0, 0);
        for i in (0..s.len()).filter(|&i| from(i)) {
            for j in (0..s.len()).filter(|&j| j != i) {
                if (0..3).all(|k| (c[i][k] - c[j][k]).abs() <= 1) {
                    near += 1;
                }
                if r2(&pos, i, j) < r2max {
                    within += 1;
                }
            }
        }
        (near, within)
    }

    /// The cell walk's counts on a lattice in 2-D and 3-D: kept pairs equal the
    /// hand count of the lattice's neighbour offsets, candidates equal a brute
    /// force over all pairs of the particles in adjacent cells (all threads,
    /// and the platen threads of the boundary passes). At a warp of 1 every
    /// trip is one candidate or the particle itself and the body runs once per
    /// kept pair; at 32, lane iterations ≥ body lane iterations ≥ kept.
    #[test]
    fn cell_walk_counts_match_hand_and_brute_force() {
        for dims in [2, 3] {
            let (sc, s) = lattice(dims);
            let ext = extents(&s, sc.dx);
            assert_eq!(
                ext.iter().product::<i64>() as usize,
                s.len(),
                "a full lattice"
            );
            let support = sc.kernel.support();
            let (near, within) = brute(&s, support, support, |_| true);
            assert_eq!(within, hand_kept(ext, dims));
            let platen = |i: usize| s.group[i] != Group::Specimen;
            let (near_p, within_p) = brute(&s, support, support, platen);
            let n_platen = (0..s.len()).filter(|&i| platen(i)).count() as u64;
            let one = work_model(&sc, &s, Search::CellWalk, 1).expect("model");
            let m = pass(&one, "momentum").loops.expect("a loop");
            assert_eq!((m.candidates, m.kept), (near, within), "{dims}-D");
            assert_eq!(m.lane_iterations, near + s.len() as u64);
            assert_eq!(m.body_lane_iterations, within);
            let b = pass(&one, "boundary_stress").loops.expect("a loop");
            assert_eq!((b.candidates, b.kept), (near_p, within_p));
            assert_eq!(b.lane_iterations, near_p + n_platen);
            let wide = work_model(&sc, &s, Search::CellWalk, 32).expect("model");
            for p in wide.passes.iter().filter(|p| p.loops.is_some()) {
                let l = p.loops.expect("a loop");
                assert!(l.lane_iterations >= l.body_lane_iterations, "{}", p.pass);
                assert!(l.body_lane_iterations >= l.kept && l.kept > 0, "{}", p.pass);
                assert!(l.lane_iterations >= l.candidates, "{}", p.pass);
                assert!(p.bytes_read > 0 && p.bytes_written > 0, "{}", p.pass);
            }
            let lw = pass(&wide, "momentum").loops.expect("a loop");
            assert_eq!((lw.candidates, lw.kept), (m.candidates, m.kept));
        }
    }

    /// The list search: each list holds the particles within 2h + s (a brute
    /// force over all pairs), the gathers test those and keep what the cell
    /// walk keeps (the hand count), and the binning and the build run once
    /// per `rebuild_every` steps.
    #[test]
    fn verlet_lists_hold_the_particles_within_support_plus_skin() {
        for dims in [2, 3] {
            let (sc, s) = lattice(dims);
            let support = sc.kernel.support();
            let skin = 0.2 * support;
            let (_, listed) = brute(&s, support + skin, support + skin, |_| true);
            let v = Search::Verlet {
                skin,
                rebuild_every: 50,
            };
            let m = work_model(&sc, &s, v, 32).expect("model");
            let g = pass(&m, "momentum").loops.expect("a loop");
            assert_eq!(g.candidates, listed, "{dims}-D");
            assert_eq!(g.kept, hand_kept(extents(&s, sc.dx), dims));
            assert!(
                g.lane_iterations >= g.body_lane_iterations && g.body_lane_iterations >= g.kept
            );
            let build = pass(&m, "build_lists");
            assert_eq!(build.loops.expect("a loop").kept, listed);
            assert_eq!((build.every, pass(&m, "neighbours").every), (50, 50));
            assert!(listed > g.kept);
        }
    }
}
