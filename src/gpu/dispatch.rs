//! Each [`Pass`] of the pass list (`src/passes.rs`) mapped to its dispatches
//! ([`entry_points`]), and their encoding into a compute pass: the step passes
//! from the indirect arguments (which a guard trip zeroes, stopping the rest of
//! a submission), the guard directly; the neighbour lists' binning (prefix sum
//! level by level) from the rebuild grids, which the `plan` pass sets on the
//! GPU (zero workgroups while the lists are valid), `plan` and the build
//! directly; the reordering's binning, permutes and copies.

use super::buffers::{grid, Buffers, ARGS, LIST_STATE, REORDER_DST};
use super::shaders::WORKGROUP;
use super::stepper::GpuStepper;
use crate::passes::Pass;
use crate::state::SolverError;

/// What a dispatch runs over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Over {
    /// The particles, from the indirect arguments at byte 0.
    Particles,
    /// The count array, from the indirect arguments at byte 16.
    Counts,
    /// The prefix sum of the count array, every level (`scan.wgsl`).
    Scan,
    /// The particles, dispatched directly (the guard: it runs after a trip).
    Direct,
    /// One workgroup, dispatched directly (`neighbours::plan`).
    One,
}

/// One dispatch of a pass: (shader file, entry point, what it runs over).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dispatch {
    pub file: &'static str,
    pub entry: &'static str,
    pub over: Over,
    /// Part of the neighbour lists' rebuild (no work while the lists are
    /// valid): an indirect dispatch from the rebuild grids, or the build.
    pub rebuild: bool,
}

const fn on(file: &'static str, entry: &'static str) -> Dispatch {
    Dispatch {
        file,
        entry,
        over: Over::Particles,
        rebuild: false,
    }
}

/// The binning: the cells, their counts, the prefix sum, the particles in slot
/// order (the reordering's order; the first part of a lists' rebuild).
pub const BINNING: [Dispatch; 4] = [
    Dispatch {
        file: "neighbours",
        entry: "clear_counts",
        over: Over::Counts,
        rebuild: false,
    },
    on("neighbours", "bin"),
    Dispatch {
        file: "scan",
        entry: "all levels",
        over: Over::Scan,
        rebuild: false,
    },
    on("neighbours", "scatter"),
];

/// `d` from the rebuild grids.
const fn rebuilding(d: Dispatch) -> Dispatch {
    Dispatch { rebuild: true, ..d }
}

/// The dispatches of `pass`, in order (docs/DESIGN.md, "The pass list").
pub fn entry_points(pass: Pass) -> &'static [Dispatch] {
    match pass {
        Pass::Neighbours => {
            const {
                &[
                    on("neighbours", "skin"),
                    Dispatch {
                        file: "neighbours",
                        entry: "plan",
                        over: Over::One,
                        rebuild: false,
                    },
                    rebuilding(BINNING[0]),
                    rebuilding(BINNING[1]),
                    rebuilding(BINNING[2]),
                    rebuilding(BINNING[3]),
                    Dispatch {
                        file: "neighbours",
                        entry: "build",
                        over: Over::Direct,
                        rebuild: true,
                    },
                ]
            }
        }
        Pass::Correction => const { &[on("correction", "main")] },
        Pass::BoundaryStress => const { &[on("boundary", "boundary_stress")] },
        Pass::Momentum => const { &[on("momentum", "main")] },
        Pass::IntegrateVelocity => const { &[on("integrate_velocity", "main")] },
        Pass::Energy => const { &[on("energy", "main")] },
        Pass::BoundaryVelocity => const { &[on("boundary", "boundary_velocity")] },
        Pass::VelocityGradient => const { &[on("velocity_gradient", "main")] },
        Pass::Constitutive => const { &[on("update", "constitutive")] },
        Pass::IntegrateState => const { &[on("update", "integrate_state")] },
        Pass::Smoothing => const { &[on("smoothing", "main"), on("smoothing", "apply")] },
        Pass::Shepard => const { &[on("shepard", "main"), on("shepard", "apply")] },
        Pass::Guard => &[Dispatch {
            file: "guard",
            entry: "main",
            over: Over::Direct,
            rebuild: false,
        }],
    }
}

/// Runs of consecutive passes that the GPU runs as one dispatch, longest first:
/// per-particle passes in which a particle's thread reads only what the same
/// thread wrote before (its own particle's data), never another particle's, so
/// the fused entry point (`shaders/update.wgsl`) computes what the passes'
/// own dispatches compute. Momentum and integrate_velocity stay apart: the
/// viscosity reads the neighbours' `v^{n-½}`, which integrate_velocity
/// overwrites. The guard writes the indirect arguments, so a run with it is
/// dispatched directly.
pub const FUSED: [(&[Pass], &[Dispatch]); 2] = [
    (
        &[Pass::Constitutive, Pass::IntegrateState, Pass::Guard],
        &[Dispatch {
            file: "update",
            entry: "state_guarded",
            over: Over::Direct,
            rebuild: false,
        }],
    ),
    (
        &[Pass::Constitutive, Pass::IntegrateState],
        &[on("update", "state")],
    ),
];

/// The GPU's dispatches for `passes` (in step order, as [`PassList`] gives
/// them): the passes split into runs, each a run of [`FUSED`] with its one
/// dispatch, or a single pass with its [`entry_points`].
///
/// [`PassList`]: crate::passes::PassList
pub fn grouped(passes: &[Pass]) -> Vec<(&[Pass], &'static [Dispatch])> {
    let mut out = Vec::new();
    let mut rest = passes;
    while let Some(&first) = rest.first() {
        let (run, ds) = FUSED
            .iter()
            .find(|(run, _)| rest.starts_with(run))
            .map_or((1, entry_points(first)), |(run, ds)| (run.len(), *ds));
        out.push((&rest[..run], ds));
        rest = &rest[run..];
    }
    out
}

/// How a dispatch's workgroups are given: from the indirect arguments at a byte
/// offset, or directly over a number of threads.
#[derive(Debug, Clone, Copy)]
pub enum Grid {
    Indirect(u64),
    Direct(usize),
}

impl GpuStepper {
    /// Encode `d` (its bind group, the step uniform at `step_offset` where the
    /// entry point uses it); returns the dispatches it counts (the scan counts
    /// two per level).
    pub(super) fn encode_dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        d: &Dispatch,
        step_offset: u32,
        step_group: &wgpu::BindGroup,
    ) -> Result<u32, SolverError> {
        let set = if d.rebuild {
            b.sizes.grid_set_bytes()
        } else {
            0
        };
        let g = match d.over {
            Over::Scan => {
                self.encode_scan(pass, b, set)?;
                return Ok(2 * b.scan_groups.len() as u32);
            }
            Over::Particles => Grid::Indirect(set),
            Over::Counts => Grid::Indirect(set + 16),
            Over::Direct => Grid::Direct(b.n()),
            Over::One => Grid::Direct(1),
        };
        self.dispatch_with(pass, b, d.file, d.entry, g, step_offset, step_group)?;
        Ok(1)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn dispatch_with(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        file: &'static str,
        entry: &'static str,
        g: Grid,
        step_offset: u32,
        step_group: &wgpu::BindGroup,
    ) -> Result<(), SolverError> {
        let p = self.pipes.get(file, entry)?;
        let bg = b
            .bind_groups
            .get(&(file, entry))
            .ok_or_else(|| SolverError::Gpu(format!("no bind group {file}::{entry}")))?;
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, bg, &[]);
        if p.step {
            pass.set_bind_group(1, step_group, &[step_offset]);
        }
        match g {
            Grid::Indirect(offset) => pass.dispatch_workgroups_indirect(b.get(&ARGS)?, offset),
            Grid::Direct(threads) => {
                let (x, y) = grid(
                    (threads as u32).div_ceil(WORKGROUP),
                    self.ctx.limits.max_compute_workgroups_per_dimension,
                );
                pass.dispatch_workgroups(x, y, 1);
            }
        }
        Ok(())
    }

    /// The dispatches of `pass` (see [`entry_points`]); returns their count.
    pub(super) fn encode_pass(
        &self,
        cpass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        pass: Pass,
        step_offset: u32,
    ) -> Result<u32, SolverError> {
        self.encode_all(cpass, b, entry_points(pass), step_offset)
    }

    /// The dispatches of `passes`, consecutive ones fused where [`FUSED`] says
    /// ([`grouped`]); returns their count.
    pub(super) fn encode_passes(
        &self,
        cpass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        passes: impl IntoIterator<Item = Pass>,
        step_offset: u32,
    ) -> Result<u32, SolverError> {
        let passes: Vec<Pass> = passes.into_iter().collect();
        let mut count = 0;
        for (_, ds) in grouped(&passes) {
            count += self.encode_all(cpass, b, ds, step_offset)?;
        }
        Ok(count)
    }

    fn encode_all(
        &self,
        cpass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        ds: &[Dispatch],
        step_offset: u32,
    ) -> Result<u32, SolverError> {
        let mut count = 0;
        for d in ds {
            count += self.encode_dispatch(cpass, b, d, step_offset, &b.step_group)?;
        }
        Ok(count)
    }

    /// Exclusive prefix sum of the count array, level by level, from the set
    /// of grids at byte `set` of the indirect arguments.
    pub(super) fn encode_scan(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        set: u64,
    ) -> Result<(), SolverError> {
        let args = b.get(&ARGS)?;
        let levels = b.scan_groups.len();
        let offset = |l: usize| set + 32 + 16 * l as u64;
        let scan = self.pipes.get("scan", "scan_blocks")?;
        let add = self.pipes.get("scan", "add_offsets")?;
        pass.set_pipeline(&scan.pipeline);
        for l in 0..levels {
            pass.set_bind_group(0, &b.scan_groups[l], &[]);
            pass.dispatch_workgroups_indirect(args, offset(l));
        }
        pass.set_pipeline(&add.pipeline);
        for l in (0..levels - 1).rev() {
            pass.set_bind_group(0, &b.scan_groups[l], &[]);
            pass.dispatch_workgroups_indirect(args, offset(l));
        }
        Ok(())
    }

    /// The binning alone ([`BINNING`], from the step grids).
    pub(super) fn encode_binning(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
    ) -> Result<(), SolverError> {
        for d in &BINNING {
            self.encode_dispatch(pass, b, d, 0, &b.step_group)?;
        }
        Ok(())
    }

    /// Bin, then permute every reordered array of the buffer table into slot
    /// (cell) order: per array a compute pass into the temporary and a copy back;
    /// then mark the neighbour lists stale (their indices are those of the old
    /// order), so that the next step rebuilds them.
    pub(super) fn encode_reorder(
        &self,
        enc: &mut wgpu::CommandEncoder,
        b: &Buffers,
    ) -> Result<(), SolverError> {
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("reorder: bin"),
                timestamp_writes: None,
            });
            self.encode_binning(&mut pass, b)?;
        }
        let max = self.ctx.limits.max_compute_workgroups_per_dimension;
        let (x, y) = grid((b.n() as u32).div_ceil(WORKGROUP), max);
        let tmp = b.get(&REORDER_DST)?;
        for r in &b.reorder_groups {
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("reorder"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipes.get("reorder", r.entry)?.pipeline);
                pass.set_bind_group(0, &r.group, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
            let bytes = (4 * r.words as u64 * b.n() as u64).next_multiple_of(4);
            enc.copy_buffer_to_buffer(tmp, 0, &b.by_slot[&r.binding], 0, bytes);
        }
        mark_lists_stale(enc, b)
    }
}

/// Clear the lists' valid flag (`neighbours.wgsl`'s `ListState`): the next step
/// rebuilds them.
pub(super) fn mark_lists_stale(
    enc: &mut wgpu::CommandEncoder,
    b: &Buffers,
) -> Result<(), SolverError> {
    enc.clear_buffer(b.get(&LIST_STATE)?, 0, Some(4));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::shaders::PASSES;

    /// Every pass the list can hold maps to at least one dispatch, and each
    /// dispatch names an entry point of a shader file in `shaders::PASSES` (the
    /// scan: the file, whose levels `encode_scan` runs).
    #[test]
    fn every_pass_has_entry_points() {
        for pass in Pass::ALL {
            let ds = entry_points(pass);
            assert!(!ds.is_empty(), "{pass:?} has no dispatch");
            for d in ds {
                let file = PASSES
                    .iter()
                    .find(|p| p.name == d.file)
                    .unwrap_or_else(|| panic!("{pass:?}: no shader file {}", d.file));
                assert!(
                    d.over == Over::Scan || file.entry_points.contains(&d.entry),
                    "{pass:?}: {} has no entry point {}",
                    d.file,
                    d.entry
                );
            }
        }
    }

    /// Every fused dispatch names an entry point of a shader file without the
    /// neighbour lists (a fused run must not gather: a thread would read a
    /// neighbour's data that another thread of the same dispatch writes), and
    /// no fused run holds a gather pass.
    #[test]
    fn fused_runs_are_per_particle() {
        for (run, ds) in FUSED {
            assert!(run.len() > 1, "{run:?}");
            for d in ds {
                let file = PASSES
                    .iter()
                    .find(|p| p.name == d.file)
                    .unwrap_or_else(|| panic!("{run:?}: no shader file {}", d.file));
                assert!(file.entry_points.contains(&d.entry), "{run:?}: {}", d.entry);
                assert!(file.list.is_none(), "{run:?}: {} walks the lists", d.file);
            }
            for p in run.iter() {
                assert!(
                    entry_points(*p).iter().all(|d| {
                        PASSES
                            .iter()
                            .find(|f| f.name == d.file)
                            .is_some_and(|f| f.list.is_none())
                    }),
                    "{p:?} gathers but is fused"
                );
            }
        }
    }

    fn names(passes: &[Pass]) -> Vec<String> {
        grouped(passes)
            .iter()
            .flat_map(|(_, ds)| ds.iter())
            .map(|d| format!("{}::{}", d.file, d.entry))
            .collect()
    }

    /// The dispatch order of a step with every pass on is the order the GPU
    /// stepper ran before the pass list (the binning now inside the lists'
    /// skin test, plan and build): binning, correction, boundary stress,
    /// momentum, velocity, energy, boundary velocity, L, then σ and the state
    /// in one dispatch, smoothing, Shepard, guard.
    #[test]
    fn the_full_step_keeps_its_order() {
        let expect = [
            "neighbours::skin",
            "neighbours::plan",
            "neighbours::clear_counts",
            "neighbours::bin",
            "scan::all levels",
            "neighbours::scatter",
            "neighbours::build",
            "correction::main",
            "boundary::boundary_stress",
            "momentum::main",
            "integrate_velocity::main",
            "energy::main",
            "boundary::boundary_velocity",
            "velocity_gradient::main",
            "update::state",
            "smoothing::main",
            "smoothing::apply",
            "shepard::main",
            "shepard::apply",
            "guard::main",
        ];
        assert_eq!(names(&Pass::ALL), expect);
        // Pass by pass, as the CPU stepper runs them.
        let single: Vec<String> = Pass::ALL
            .iter()
            .flat_map(|p| entry_points(*p))
            .map(|d| format!("{}::{}", d.file, d.entry))
            .collect();
        let at = |s: &str| single.iter().position(|n| n == s).expect(s);
        assert_eq!(
            single[at("velocity_gradient::main") + 1..at("smoothing::main")],
            ["update::constitutive", "update::integrate_state"]
        );
    }

    /// Where the guard follows integrate_state at once, the three are one
    /// dispatch: a 3-D platen scene with correction, whose dispatches outside
    /// the lists' rebuild are 9 (skin, plan, then one per pass below; down from
    /// 11 before the fusion), and a Shepard scene off and on its Shepard steps.
    #[test]
    fn the_guard_joins_the_state_when_it_follows() {
        use crate::case::Case;
        use crate::passes::PassList;
        use crate::state::Scene;
        let list = |json: &str, sets: &[&str]| {
            let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            PassList::of(&Scene::new(&Case::from_json(json, &sets).expect("case")))
        };
        let cylinder = list(include_str!("../../cases/ucs-3d-cylinder.json"), &[]);
        let step: Vec<Pass> = cylinder.at_step(1).collect();
        let run = names(&step);
        let tail = [
            "correction::main",
            "boundary::boundary_stress",
            "momentum::main",
            "integrate_velocity::main",
            "boundary::boundary_velocity",
            "velocity_gradient::main",
            "update::state_guarded",
        ];
        assert_eq!(run[run.len() - tail.len()..], tail);
        let fresh = grouped(&step)
            .iter()
            .flat_map(|(_, ds)| ds.iter())
            .filter(|d| !d.rebuild)
            .count();
        assert_eq!(fresh, 9);
        let shepard = list(
            include_str!("../../cases/ucs-2d.json"),
            &["numerics.shepard_every=4"],
        );
        let off: Vec<Pass> = shepard.at_step(3).collect();
        assert_eq!(
            names(&off).last().map(String::as_str),
            Some("update::state_guarded")
        );
        let on: Vec<Pass> = shepard.at_step(4).collect();
        assert_eq!(
            names(&on)[names(&on).len() - 4..],
            [
                "update::state",
                "shepard::main",
                "shepard::apply",
                "guard::main"
            ]
        );
    }
}
