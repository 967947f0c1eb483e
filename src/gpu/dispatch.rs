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
        Pass::Constitutive => const { &[on("constitutive", "main")] },
        Pass::IntegrateState => const { &[on("integrate_state", "main")] },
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
        let mut count = 0;
        for d in entry_points(pass) {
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

    /// The dispatch order of a step with every pass on is the order the GPU
    /// stepper ran before the pass list (the binning now inside the lists'
    /// skin test, plan and build): binning, correction, boundary stress,
    /// momentum, velocity, energy, boundary velocity, L, σ, state, smoothing,
    /// Shepard, guard.
    #[test]
    fn the_full_step_keeps_its_order() {
        let names: Vec<String> = Pass::ALL
            .iter()
            .flat_map(|p| entry_points(*p))
            .map(|d| format!("{}::{}", d.file, d.entry))
            .collect();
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
            "constitutive::main",
            "integrate_state::main",
            "smoothing::main",
            "smoothing::apply",
            "shepard::main",
            "shepard::apply",
            "guard::main",
        ];
        assert_eq!(names, expect);
    }
}
