//! The GPU stepper: buffers, pipelines and the per-step command stream. It runs
//! the passes of `src/cpu/mod.rs` in the same order, one compute pass per batch
//! of steps and one submission per batch (`advance`); diagnostics are reduced on
//! the GPU (per-workgroup partials, added in f64 on the host) and read back only
//! when the driver asks.

use super::context::GpuContext;
use super::layout::{MaterialGpu, Params, StepParams, PARTIAL_VEC4S, STEP_STRIDE};
use super::shaders::{self, BindingKind, BindingUse, Variant, SCAN_BLOCK, WORKGROUP};
use crate::state::{
    BackendInfo, Diagnostics, Group, ParticleState, Scene, SolverError, StepControl, Stepper,
};
use std::collections::HashMap;
use std::time::{Duration, Instant};

/// Steps encoded per submission (the step uniform buffer holds this many slots).
pub const MAX_BATCH: usize = 256;

/// (slot starts, particle indices in slot order, cell coordinates and slot per
/// particle) of [`GpuStepper::debug_bin`].
pub type BinDump = (Vec<u32>, Vec<u32>, Vec<[i32; 4]>);

/// One compute pipeline with the bind group layouts naga reflection gave it.
struct Pipe {
    pipeline: wgpu::ComputePipeline,
    bgl0: wgpu::BindGroupLayout,
    uses: Vec<BindingUse>,
    /// Uses the per-step uniform (group 1).
    step: bool,
}

/// Binding numbers of `shaders/shared/params.wgsl`, `grid.wgsl` and the binning
/// and diagnostics passes.
mod slot {
    pub const PARAMS: u32 = 0;
    pub const MATERIALS: u32 = 1;
    pub const X0M: u32 = 2;
    pub const DISP: u32 = 3;
    pub const DISP_OLD: u32 = 4;
    pub const VEL: u32 = 5;
    pub const DENS: u32 = 6;
    pub const STRESS_A: u32 = 7;
    pub const STRESS_B: u32 = 8;
    pub const ACC: u32 = 9;
    pub const BMAT: u32 = 10;
    pub const LGRAD: u32 = 11;
    pub const ENERGY: u32 = 12;
    pub const INFO: u32 = 13;
    pub const SURFACE: u32 = 14;
    pub const CELLC: u32 = 15;
    pub const RANK: u32 = 16;
    pub const COUNTS: u32 = 17;
    pub const SORTED: u32 = 18;
    pub const PARTIALS: u32 = 19;
    pub const TMP_VEL: u32 = 20;
    pub const TMP_DENS: u32 = 21;
    pub const TMP_ENERGY: u32 = 22;
    pub const DISP_LO: u32 = 23;
    pub const STRESS_LO_A: u32 = 24;
    pub const STRESS_LO_B: u32 = 25;
    /// Original index of the particle at each position (not bound in the physics).
    pub const PERM: u32 = 26;
    /// The guard's record (`shaders/guard.wgsl`).
    pub const GUARD: u32 = 28;
    /// Indirect dispatch arguments of the step passes.
    pub const ARGS: u32 = 29;
    pub const COUNTERS: u32 = 27;
    pub const REORDER_ORDER: u32 = 30;
    pub const REORDER_SRC: u32 = 31;
    pub const REORDER_DST: u32 = 32;
    /// utss-damage only (`shaders/shared/damage.wgsl`).
    pub const DAMAGE: u32 = 40;
    pub const PLASTIC: u32 = 41;
    pub const STRENGTH_FACTOR: u32 = 42;
    pub const STRENGTHS: u32 = 43;
    /// Heterogeneity model I's moduli scatter only (`shaders/shared/moduli.wgsl`).
    pub const MODULUS_FACTOR: u32 = 44;
}

/// The particle and grid buffers of one uploaded state.
struct Buffers {
    /// (array slot, permute entry point, words per particle, bind group) of the
    /// reordering.
    reorder_groups: Vec<(u32, &'static str, u32, wgpu::BindGroup)>,
    hash_strides: (u32, u32),
    n: usize,
    /// Hash-table slots (a power of two).
    table: usize,
    /// Length of the count/start array: table + 1, padded to whole scan blocks.
    counts_len: usize,
    by_slot: HashMap<u32, wgpu::Buffer>,
    /// Scan levels: level 0 is the count array, level k+1 the block sums of level k.
    _scan_levels: Vec<wgpu::Buffer>,
    _scan_total: wgpu::Buffer,
    step_uniform: wgpu::Buffer,
    diag_uniform: wgpu::Buffer,
    bind_groups: HashMap<(&'static str, &'static str), wgpu::BindGroup>,
    /// (scan_blocks, add_offsets) bind groups per level.
    scan_groups: Vec<wgpu::BindGroup>,
    step_group: wgpu::BindGroup,
    diag_group: wgpu::BindGroup,
    partial_groups: u32,
    /// The dispatch arguments as uploaded (`ARGS`): the particle grid at byte 0,
    /// the count grid at 16, scan level l at 32 + 16 l (x, y, 1, 0 each).
    args_init: Vec<u32>,
}

/// The guard's record before any trip (`GUARD`).
const GUARD_CLEAR: [u32; 4] = [u32::MAX, u32::MAX, 0, 0];

/// How a pass is dispatched: from the indirect arguments (the step passes, which
/// a guard trip stops), or directly over `threads` (the guard, the diagnostics).
#[derive(Debug, Clone, Copy)]
enum Grid {
    Indirect(u64),
    Direct(usize),
}

/// Host-side fields the GPU path does not evolve, kept for `download` (damage and
/// plastic strain: elastic scenes only; utss-damage scenes evolve them on the GPU).
struct HostCopy {
    x0: Vec<[f64; 3]>,
    group: Vec<Group>,
    material: Vec<u32>,
    mass: Vec<f64>,
    damage: Vec<f64>,
    plastic_strain: Vec<f64>,
    strength_factor: Vec<f64>,
    modulus_factor: Vec<f64>,
    surface: Vec<[f64; 3]>,
}

/// Work counts and timings for `rocksph bench`.
#[derive(Debug, Clone, Default)]
pub struct GpuStats {
    /// Host wall time of `advance` (including the wait at the end of a batch when
    /// `sync_each_batch`), summed.
    pub advance_time: Duration,
    pub steps: u64,
    /// Compute dispatches per step.
    pub dispatches_per_step: u32,
}

/// The GPU solver.
pub struct GpuStepper {
    ctx: GpuContext,
    scene: Scene,
    variant: Variant,
    pipes: HashMap<(&'static str, &'static str), Pipe>,
    step_bgl: wgpu::BindGroupLayout,
    bufs: Option<Buffers>,
    host: Option<HostCopy>,
    steps_done: u64,
    last_confinement: f64,
    last_speed: f64,
    /// Reorder the particle arrays into cell order every this many steps (0: never).
    pub reorder_every: u64,
    pub stats: GpuStats,
}

fn gpu_err(what: &str, e: impl std::fmt::Display) -> SolverError {
    SolverError::Gpu(format!("{what}: {e}"))
}

/// Workgroup grid (x, y) covering `groups` workgroups with at most `max` per
/// dimension (the shaders linearise `gid.x + gid.y * nwg.x * WG`).
fn grid(groups: u32, max: u32) -> (u32, u32) {
    if groups <= max {
        (groups.max(1), 1)
    } else {
        (max, groups.div_ceil(max))
    }
}

/// The arrays the reordering permutes, with their 32-bit words per particle
/// (everything that carries state from one step to the next; B, L, the grid and
/// the smoothing temporaries are rebuilt each step).
const REORDERED: &[(u32, u32)] = &[
    (slot::X0M, 4),
    (slot::DISP, 4),
    (slot::DISP_LO, 4),
    (slot::VEL, 4),
    (slot::DENS, 2),
    (slot::STRESS_A, 4),
    (slot::STRESS_B, 4),
    (slot::STRESS_LO_A, 4),
    (slot::STRESS_LO_B, 4),
    (slot::ACC, 4),
    (slot::ENERGY, 1),
    (slot::INFO, 1),
    (slot::SURFACE, 4),
    (slot::PERM, 1),
];

/// The damage state, reordered with [`REORDERED`] in utss-damage scenes.
const REORDERED_DAMAGE: &[(u32, u32)] = &[
    (slot::DAMAGE, 1),
    (slot::PLASTIC, 2),
    (slot::STRENGTH_FACTOR, 1),
];

/// Slot strides (ky, kz) of the linear cell hash: powers of two covering the
/// initial bounding box (plus a margin) in cells of size `cell`.
pub fn hash_strides(x: &[[f64; 3]], cell: f64) -> (u32, u32) {
    let mut lo = [f64::MAX; 3];
    let mut hi = [f64::MIN; 3];
    for p in x {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let cells = |k: usize| -> u32 {
        if x.is_empty() {
            return 1;
        }
        (((hi[k] - lo[k]) / cell).ceil().clamp(0.0, 65536.0) as u32 + 3).next_power_of_two()
    };
    let ky = cells(0);
    (ky, ky.saturating_mul(cells(1)))
}

impl GpuStepper {
    /// Build the pipelines of `scene` on `ctx` (no particles yet: see `upload`).
    pub fn new(ctx: &GpuContext, scene: &Scene) -> Result<GpuStepper, SolverError> {
        let device = &ctx.device;
        let variant = Variant::of(scene);
        let step_bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("step params"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<StepParams>() as u64
                    ),
                },
                count: None,
            }],
        });
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        let mut pipes = HashMap::new();
        let mut max_storage = 0usize;
        for p in shaders::PASSES {
            let src = variant.compose(p);
            let (module, info) = shaders::validate(&src).map_err(|e| {
                SolverError::Gpu(format!("shader {} does not validate: {e}", p.name))
            })?;
            let sm = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(p.name),
                source: wgpu::ShaderSource::Wgsl(src.into()),
            });
            for &entry in p.entry_points {
                let uses = shaders::reflect(&module, &info, entry).map_err(SolverError::Gpu)?;
                max_storage = max_storage.max(
                    uses.iter()
                        .filter(|u| matches!(u.kind, BindingKind::Storage { .. }))
                        .count(),
                );
                let entries: Vec<wgpu::BindGroupLayoutEntry> = uses
                    .iter()
                    .filter(|u| u.group == 0)
                    .map(|u| wgpu::BindGroupLayoutEntry {
                        binding: u.binding,
                        visibility: wgpu::ShaderStages::COMPUTE,
                        ty: wgpu::BindingType::Buffer {
                            ty: match u.kind {
                                BindingKind::Uniform => wgpu::BufferBindingType::Uniform,
                                BindingKind::Storage { read_only } => {
                                    wgpu::BufferBindingType::Storage { read_only }
                                }
                            },
                            has_dynamic_offset: false,
                            min_binding_size: None,
                        },
                        count: None,
                    })
                    .collect();
                let bgl0 = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                    label: Some(entry),
                    entries: &entries,
                });
                let step = uses.iter().any(|u| u.group == 1);
                let layouts: Vec<Option<&wgpu::BindGroupLayout>> = if step {
                    vec![Some(&bgl0), Some(&step_bgl)]
                } else {
                    vec![Some(&bgl0)]
                };
                let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                    label: Some(p.name),
                    bind_group_layouts: &layouts,
                    immediate_size: 0,
                });
                let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(p.name),
                    layout: Some(&layout),
                    module: &sm,
                    entry_point: Some(entry),
                    compilation_options: Default::default(),
                    cache: None,
                });
                pipes.insert(
                    (p.name, entry),
                    Pipe {
                        pipeline,
                        bgl0,
                        uses,
                        step,
                    },
                );
            }
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(gpu_err("building the pipelines", e));
        }
        let l = &ctx.limits;
        let checks: [(&str, u64, u64); 4] = [
            (
                "max_storage_buffers_per_shader_stage",
                max_storage as u64,
                l.max_storage_buffers_per_shader_stage as u64,
            ),
            (
                "max_compute_invocations_per_workgroup",
                SCAN_BLOCK.max(WORKGROUP) as u64,
                l.max_compute_invocations_per_workgroup as u64,
            ),
            (
                "max_compute_workgroup_storage_size",
                (WORKGROUP as u64) * (PARTIAL_VEC4S as u64) * 16,
                l.max_compute_workgroup_storage_size as u64,
            ),
            (
                "min_uniform_buffer_offset_alignment",
                l.min_uniform_buffer_offset_alignment as u64,
                STEP_STRIDE,
            ),
        ];
        for (name, need, have) in checks {
            if need > have {
                return Err(SolverError::Limits(format!(
                    "{name}: the solver needs {need}, the adapter allows {have} (short by {})",
                    need - have
                )));
            }
        }
        Ok(GpuStepper {
            ctx: ctx.clone(),
            scene: scene.clone(),
            variant,
            pipes,
            step_bgl,
            bufs: None,
            host: None,
            steps_done: 0,
            last_confinement: 0.0,
            last_speed: 0.0,
            reorder_every: 100,
            stats: GpuStats::default(),
        })
    }

    /// Sizes of the buffers `upload` would create for `n` particles:
    /// (name, bytes, bound as storage).
    pub fn buffer_plan(n: usize) -> (usize, usize, Vec<(&'static str, u64)>) {
        let table = n.max(1024).next_power_of_two();
        let counts_len = (table + 1).div_ceil(SCAN_BLOCK as usize) * SCAN_BLOCK as usize;
        let n = n.max(1) as u64;
        let v4 = 16 * n;
        let plan = vec![
            ("x0m", v4),
            ("disp", v4),
            ("disp_old", v4),
            ("vel", v4),
            ("dens", 8 * n),
            ("stress_a", v4),
            ("stress_b", v4),
            ("acc", v4),
            ("bmat", 3 * v4),
            ("lgrad", 3 * v4),
            ("energy", 4 * n),
            ("info", 4 * n),
            ("surface", v4),
            ("cellc", v4),
            ("rank", 4 * n),
            ("counts", 4 * counts_len as u64),
            ("sorted", 4 * n),
            ("tmp_vel", v4),
            ("tmp_dens", 4 * n),
            ("tmp_energy", 4 * n),
            ("disp_lo", v4),
            ("stress_lo_a", v4),
            ("stress_lo_b", v4),
            ("perm", 4 * n),
            ("tmp_words", v4),
            ("counters", 16),
        ];
        (table, counts_len, plan)
    }

    /// Refuse a particle count that exceeds the adapter's limits, naming the limit
    /// and by how much (SolverError::Limits).
    pub fn check_limits(&self, n: usize) -> Result<(), SolverError> {
        check_limits(&self.ctx.limits, n)
    }

    fn pipe(&self, pass: &'static str, entry: &'static str) -> Result<&Pipe, SolverError> {
        self.pipes
            .get(&(pass, entry))
            .ok_or_else(|| SolverError::Gpu(format!("no pipeline {pass}::{entry}")))
    }

    fn create_buffers(&self, s: &ParticleState) -> Result<Buffers, SolverError> {
        let device = &self.ctx.device;
        let n = s.len();
        let (table, counts_len, plan) = Self::buffer_plan(n);
        let (hash_ky, hash_kz) = hash_strides(&s.x, self.scene.kernel.support());
        let sc = &self.scene;
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let mut by_slot: HashMap<u32, wgpu::Buffer> = HashMap::new();
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: size.max(16).next_multiple_of(16),
                usage,
                mapped_at_creation: false,
            })
        };
        let slots: HashMap<&str, u32> = [
            ("x0m", slot::X0M),
            ("disp", slot::DISP),
            ("disp_old", slot::DISP_OLD),
            ("vel", slot::VEL),
            ("dens", slot::DENS),
            ("stress_a", slot::STRESS_A),
            ("stress_b", slot::STRESS_B),
            ("acc", slot::ACC),
            ("bmat", slot::BMAT),
            ("lgrad", slot::LGRAD),
            ("energy", slot::ENERGY),
            ("info", slot::INFO),
            ("surface", slot::SURFACE),
            ("cellc", slot::CELLC),
            ("rank", slot::RANK),
            ("counts", slot::COUNTS),
            ("sorted", slot::SORTED),
            ("tmp_vel", slot::TMP_VEL),
            ("tmp_dens", slot::TMP_DENS),
            ("tmp_energy", slot::TMP_ENERGY),
            ("disp_lo", slot::DISP_LO),
            ("stress_lo_a", slot::STRESS_LO_A),
            ("stress_lo_b", slot::STRESS_LO_B),
            ("perm", slot::PERM),
            ("tmp_words", slot::REORDER_DST),
            ("counters", slot::COUNTERS),
        ]
        .into_iter()
        .collect();
        for (name, size) in &plan {
            let b = if *name == "counts" {
                // Exact size: the scan reads its length with arrayLength.
                device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("counts"),
                    size: *size,
                    usage: storage,
                    mapped_at_creation: false,
                })
            } else {
                mk(name, *size, storage)
            };
            by_slot.insert(slots[name], b);
        }
        // Constants, derived in f64 here and uploaded once.
        let h = sc.h;
        let num = &sc.numerics;
        let params = Params {
            n: n as u32,
            table_mask: (table - 1) as u32,
            n_materials: sc.materials.len() as u32,
            _pad0: 0,
            h: h as f32,
            inv_h: (1.0 / h) as f32,
            support2: sc.kernel.support2() as f32,
            inv_cell: (1.0 / sc.kernel.support()) as f32,
            kernel_alpha: sc.kernel.alpha as f32,
            eta2: crate::physics::viscosity::eta2(num.av_eta, h) as f32,
            av_alpha: num.av_alpha as f32,
            av_beta: num.av_beta as f32,
            min_eigenvalue: num.correction_min_eigenvalue as f32,
            smoothing: num.smoothing as f32,
            w0: sc.kernel.w0() as f32,
            one: 1.0,
            hash_ky,
            hash_kz,
            max_speed2: (sc.guard.max_speed * sc.guard.max_speed) as f32,
            density_lo: sc.guard.density_ratio[0] as f32,
            density_hi: sc.guard.density_ratio[1] as f32,
            art_eps: sc.artificial_stress.map_or(0.0, |a| a.0) as f32,
            art_inv_w_dx: sc.artificial_stress.map_or(0.0, |a| a.1) as f32,
            _pad3: 0,
        };
        let pbuf = mk(
            "params",
            std::mem::size_of::<Params>() as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        self.ctx
            .queue
            .write_buffer(&pbuf, 0, bytemuck::bytes_of(&params));
        by_slot.insert(slot::PARAMS, pbuf);
        let mats: Vec<MaterialGpu> = sc
            .materials
            .iter()
            .map(|m| MaterialGpu {
                density: m.density as f32,
                bulk: m.bulk_modulus as f32,
                shear: m.shear_modulus as f32,
                sound_speed: m.sound_speed as f32,
                lambda: crate::physics::elastic::Elastic::of(m).lambda() as f32,
                inv_2bulk: (0.5 / m.bulk_modulus) as f32,
                inv_4shear: (0.25 / m.shear_modulus) as f32,
                _pad: 0.0,
            })
            .collect();
        let mbuf = mk(
            "materials",
            (mats.len() * std::mem::size_of::<MaterialGpu>()) as u64,
            storage,
        );
        self.ctx
            .queue
            .write_buffer(&mbuf, 0, bytemuck::cast_slice(&mats));
        by_slot.insert(slot::MATERIALS, mbuf);
        if self.variant.damage {
            // Damage state (f32 per particle; εp as a compensated pair) and the
            // per-material strength constants at w = 1 (scaled per particle).
            let n4 = 4 * n as u64;
            by_slot.insert(slot::DAMAGE, mk("damage", n4, storage));
            by_slot.insert(slot::PLASTIC, mk("plastic_strain", 2 * n4, storage));
            by_slot.insert(slot::STRENGTH_FACTOR, mk("strength_factor", n4, storage));
            let st: Vec<crate::gpu::strength_points::StrengthGpu> = sc
                .materials
                .iter()
                .map(|m| crate::gpu::strength_points::StrengthGpu::of_material(m, 1.0))
                .collect();
            let sbuf = mk(
                "strengths",
                std::mem::size_of_val(st.as_slice()) as u64,
                storage,
            );
            self.ctx
                .queue
                .write_buffer(&sbuf, 0, bytemuck::cast_slice(&st));
            by_slot.insert(slot::STRENGTHS, sbuf);
        }
        if self.variant.moduli {
            let mf = mk("modulus_factor", 4 * n as u64, storage);
            by_slot.insert(slot::MODULUS_FACTOR, mf);
        }
        let max_wg = self.ctx.limits.max_compute_workgroups_per_dimension;
        let (gx, gy) = grid((n as u32).div_ceil(WORKGROUP), max_wg);
        let partial_groups = gx * gy;
        by_slot.insert(
            slot::PARTIALS,
            mk(
                "partials",
                partial_groups as u64 * PARTIAL_VEC4S as u64 * 16,
                storage,
            ),
        );
        // Scan levels.
        let mut scan_levels = Vec::new();
        let mut len = counts_len;
        while len > SCAN_BLOCK as usize {
            let next =
                (len / SCAN_BLOCK as usize).div_ceil(SCAN_BLOCK as usize) * SCAN_BLOCK as usize;
            scan_levels.push(device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("scan level"),
                size: 4 * next as u64,
                usage: storage,
                mapped_at_creation: false,
            }));
            len = next;
        }
        let scan_total = mk("scan total", 16, storage);
        // Indirect arguments: particles, counts, then the scan levels (lengths
        // counts_len, then each level buffer's).
        let mut args_init = Vec::new();
        let grids = [n, counts_len]
            .into_iter()
            .map(|t| (t as u32).div_ceil(WORKGROUP))
            .chain(
                std::iter::once(counts_len)
                    .chain(scan_levels.iter().map(|l| (l.size() / 4) as usize))
                    .map(|len| (len as u32).div_ceil(SCAN_BLOCK)),
            );
        for groups in grids {
            let (x, y) = grid(groups, max_wg);
            args_init.extend([x, y, 1, 0]);
        }
        by_slot.insert(
            slot::ARGS,
            mk(
                "dispatch args",
                4 * args_init.len() as u64,
                storage | wgpu::BufferUsages::INDIRECT,
            ),
        );
        by_slot.insert(slot::GUARD, mk("guard", 16, storage));
        let step_uniform = mk(
            "step params",
            STEP_STRIDE * MAX_BATCH as u64,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let diag_uniform = mk(
            "diagnostics step params",
            STEP_STRIDE,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let step_binding = |b: &wgpu::Buffer| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("step"),
                layout: &self.step_bgl,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: b,
                        offset: 0,
                        size: wgpu::BufferSize::new(std::mem::size_of::<StepParams>() as u64),
                    }),
                }],
            })
        };
        let step_group = step_binding(&step_uniform);
        let diag_group = step_binding(&diag_uniform);
        // Bind groups of the particle passes, from each entry point's reflection.
        let mut bind_groups = HashMap::new();
        for (key, pipe) in &self.pipes {
            if key.0 == "scan" || key.0 == "reorder" {
                continue;
            }
            let mut entries = Vec::new();
            for u in pipe.uses.iter().filter(|u| u.group == 0) {
                let b = by_slot.get(&u.binding).ok_or_else(|| {
                    SolverError::Gpu(format!(
                        "{}::{} binding {} has no buffer",
                        key.0, key.1, u.binding
                    ))
                })?;
                entries.push(wgpu::BindGroupEntry {
                    binding: u.binding,
                    resource: b.as_entire_binding(),
                });
            }
            bind_groups.insert(
                *key,
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(key.0),
                    layout: &pipe.bgl0,
                    entries: &entries,
                }),
            );
        }
        // Scan bind groups: level l scans data_l with sums data_{l+1}.
        let scan_pipe = self.pipe("scan", "scan_blocks")?;
        let mut datas: Vec<&wgpu::Buffer> = vec![&by_slot[&slot::COUNTS]];
        datas.extend(scan_levels.iter());
        let mut scan_groups = Vec::new();
        for l in 0..datas.len() {
            let sums = if l + 1 < datas.len() {
                datas[l + 1]
            } else {
                &scan_total
            };
            scan_groups.push(device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("scan level"),
                layout: &scan_pipe.bgl0,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: datas[l].as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: sums.as_entire_binding(),
                    },
                ],
            }));
        }
        // Reorder bind groups: one per permuted array (src = the array, dst = tmp).
        let mut reorder_groups = Vec::new();
        let damage: &[(u32, u32)] = if self.variant.damage {
            REORDERED_DAMAGE
        } else {
            &[]
        };
        let moduli: &[(u32, u32)] = if self.variant.moduli {
            &[(slot::MODULUS_FACTOR, 1)]
        } else {
            &[]
        };
        for (array, words) in REORDERED.iter().chain(damage).chain(moduli) {
            let entry = match words {
                1 => "permute1",
                2 => "permute2",
                _ => "permute4",
            };
            let pipe = self.pipe("reorder", entry)?;
            let mut entries = Vec::new();
            for u in pipe.uses.iter().filter(|u| u.group == 0) {
                let key = match u.binding {
                    slot::REORDER_ORDER => slot::SORTED,
                    slot::REORDER_SRC => *array,
                    other => other,
                };
                entries.push(wgpu::BindGroupEntry {
                    binding: u.binding,
                    resource: by_slot[&key].as_entire_binding(),
                });
            }
            reorder_groups.push((
                *array,
                entry,
                *words,
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("reorder"),
                    layout: &pipe.bgl0,
                    entries: &entries,
                }),
            ));
        }
        Ok(Buffers {
            reorder_groups,
            hash_strides: (hash_ky, hash_kz),
            n,
            table,
            counts_len,
            by_slot,
            _scan_levels: scan_levels,
            _scan_total: scan_total,
            step_uniform,
            diag_uniform,
            bind_groups,
            scan_groups,
            step_group,
            diag_group,
            partial_groups,
            args_init,
        })
    }

    /// Dispatch a particle pass (`threads` = n) or the count clearing (`threads`
    /// = counts_len) from the indirect arguments; any other size directly.
    #[allow(clippy::too_many_arguments)]
    fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        name: &'static str,
        entry: &'static str,
        threads: usize,
        step_offset: u32,
        step_group: &wgpu::BindGroup,
    ) -> Result<(), SolverError> {
        let g = if threads == b.n {
            Grid::Indirect(0)
        } else if threads == b.counts_len {
            Grid::Indirect(16)
        } else {
            Grid::Direct(threads)
        };
        self.dispatch_with(pass, b, name, entry, g, step_offset, step_group)
    }

    #[allow(clippy::too_many_arguments)]
    fn dispatch_with(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        name: &'static str,
        entry: &'static str,
        g: Grid,
        step_offset: u32,
        step_group: &wgpu::BindGroup,
    ) -> Result<(), SolverError> {
        let p = self.pipe(name, entry)?;
        let bg = b
            .bind_groups
            .get(&(name, entry))
            .ok_or_else(|| SolverError::Gpu(format!("no bind group {name}::{entry}")))?;
        pass.set_pipeline(&p.pipeline);
        pass.set_bind_group(0, bg, &[]);
        if p.step {
            pass.set_bind_group(1, step_group, &[step_offset]);
        }
        match g {
            Grid::Indirect(offset) => {
                pass.dispatch_workgroups_indirect(&b.by_slot[&slot::ARGS], offset)
            }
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

    /// The binning passes: clear, bin, prefix sum, scatter.
    fn encode_neighbours(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
    ) -> Result<(), SolverError> {
        let sg = &b.step_group;
        self.dispatch(pass, b, "neighbours", "clear_counts", b.counts_len, 0, sg)?;
        self.dispatch(pass, b, "neighbours", "bin", b.n, 0, sg)?;
        self.encode_scan(pass, b)?;
        self.dispatch(pass, b, "neighbours", "scatter", b.n, 0, sg)
    }

    /// Exclusive prefix sum of the count array, level by level.
    fn encode_scan(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
    ) -> Result<(), SolverError> {
        let args = &b.by_slot[&slot::ARGS];
        let levels = b.scan_groups.len();
        let offset = |l: usize| 32 + 16 * l as u64;
        let scan = self.pipe("scan", "scan_blocks")?;
        let add = self.pipe("scan", "add_offsets")?;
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

    /// Bin, then permute every state array into slot (cell) order: per array a
    /// compute pass into the temporary and a copy back.
    fn encode_reorder(
        &self,
        enc: &mut wgpu::CommandEncoder,
        b: &Buffers,
    ) -> Result<(), SolverError> {
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("reorder: bin"),
                timestamp_writes: None,
            });
            self.encode_neighbours(&mut pass, b)?;
        }
        let max = self.ctx.limits.max_compute_workgroups_per_dimension;
        let (x, y) = grid((b.n as u32).div_ceil(WORKGROUP), max);
        for (array, entry, words, group) in &b.reorder_groups {
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("reorder"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&self.pipe("reorder", entry)?.pipeline);
                pass.set_bind_group(0, group, &[]);
                pass.dispatch_workgroups(x, y, 1);
            }
            let bytes = (4 * *words as u64 * b.n as u64).next_multiple_of(4);
            enc.copy_buffer_to_buffer(
                &b.by_slot[&slot::REORDER_DST],
                0,
                &b.by_slot[array],
                0,
                bytes,
            );
        }
        Ok(())
    }

    /// One step's passes, in the order of `src/cpu/mod.rs`.
    /// The physics dispatches of one step after the binning, in the order of
    /// `src/cpu/mod.rs`: (shader file, entry point).
    pub fn step_passes(&self, shepard: bool) -> Vec<(&'static str, &'static str)> {
        let sc = &self.scene;
        let mut l = Vec::new();
        if sc.correction {
            l.push(("correction", "main"));
        }
        if sc.platens {
            l.push(("boundary", "boundary_stress"));
        }
        l.push(("momentum", "main"));
        l.push(("integrate_velocity", "main"));
        if sc.numerics.energy {
            l.push(("energy", "main"));
        }
        if sc.platens {
            l.push(("boundary", "boundary_velocity"));
        }
        l.push(("velocity_gradient", "main"));
        l.push(("constitutive", "main"));
        l.push(("integrate_state", "main"));
        if sc.numerics.smoothing > 0.0 {
            l.push(("smoothing", "main"));
            l.push(("smoothing", "apply"));
        }
        if shepard {
            l.push(("shepard", "main"));
            l.push(("shepard", "apply"));
        }
        l
    }

    /// One step: binning, then [`Self::step_passes`]. Returns the dispatch count.
    fn encode_step(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        b: &Buffers,
        offset: u32,
        shepard: bool,
    ) -> Result<u32, SolverError> {
        self.encode_neighbours(pass, b)?;
        let list = self.step_passes(shepard);
        for (name, entry) in &list {
            self.dispatch(pass, b, name, entry, b.n, offset, &b.step_group)?;
        }
        let g = Grid::Direct(b.n);
        self.dispatch_with(pass, b, "guard", "main", g, offset, &b.step_group)?;
        Ok(list.len() as u32 + 4 + 2 * b.scan_groups.len() as u32)
    }

    fn bufs(&self) -> Result<&Buffers, SolverError> {
        self.bufs
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no state uploaded".into()))
    }

    /// Copy `size` bytes of `src` to the host (one submission and a wait).
    fn read_back(&self, src: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, SolverError> {
        read_buffers(&self.ctx, &[(src, size)]).map(|mut v| v.remove(0))
    }

    /// Run only the binning passes (tests): returns (cell starts, sorted indices,
    /// cell coordinates with slot).
    pub fn debug_bin(&mut self) -> Result<BinDump, SolverError> {
        let b = self.bufs()?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("bin") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_neighbours(&mut pass, b)?;
        }
        self.ctx.queue.submit([enc.finish()]);
        let n = b.n as u64;
        let out = read_buffers(
            &self.ctx,
            &[
                (&b.by_slot[&slot::COUNTS], 4 * b.counts_len as u64),
                (&b.by_slot[&slot::SORTED], 4 * n),
                (&b.by_slot[&slot::CELLC], 16 * n),
            ],
        )?;
        Ok((
            bytemuck::cast_slice(&out[0]).to_vec(),
            bytemuck::cast_slice(&out[1]).to_vec(),
            bytemuck::cast_slice(&out[2]).to_vec(),
        ))
    }

    /// Run the listed passes once (after binning) with `ctl`, for the pass-by-pass
    /// tests; `passes` are (file, entry) names, e.g. ("momentum", "main").
    pub fn debug_run(
        &mut self,
        passes: &[(&'static str, &'static str)],
        ctl: &StepControl,
    ) -> Result<(), SolverError> {
        self.write_steps(std::slice::from_ref(ctl))?;
        let b = self.bufs()?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("debug"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_neighbours(&mut pass, b)?;
            for (name, entry) in passes {
                self.dispatch(&mut pass, b, name, entry, b.n, 0, &b.step_group)?;
            }
        }
        self.ctx.queue.submit([enc.finish()]);
        Ok(())
    }

    /// Candidate pairs tested and pairs kept by the neighbour search at the
    /// current positions (counted on the GPU; for `rocksph bench`).
    pub fn count_pairs(&self) -> Result<(u64, u64), SolverError> {
        let b = self.bufs()?;
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("pair counts"),
            });
        enc.clear_buffer(&b.by_slot[&slot::COUNTERS], 0, None);
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            self.encode_neighbours(&mut pass, b)?;
            self.dispatch(&mut pass, b, "pair_counts", "main", b.n, 0, &b.step_group)?;
        }
        self.ctx.queue.submit([enc.finish()]);
        let raw = self.read_back(&b.by_slot[&slot::COUNTERS], 8)?;
        let c: &[u32] = bytemuck::cast_slice(&raw);
        Ok((c[0] as u64, c[1] as u64))
    }

    /// Raw f32 contents of a particle buffer (tests): "acc", "bmat", "lgrad", ...
    pub fn debug_read(&self, name: &str) -> Result<Vec<f32>, SolverError> {
        let b = self.bufs()?;
        let n = b.n as u64;
        let (s, len) = match name {
            "acc" => (slot::ACC, 16 * n),
            "bmat" => (slot::BMAT, 48 * n),
            "lgrad" => (slot::LGRAD, 48 * n),
            "vel" => (slot::VEL, 16 * n),
            "disp" => (slot::DISP, 16 * n),
            "dens" => (slot::DENS, 8 * n),
            "stress_a" => (slot::STRESS_A, 16 * n),
            "stress_b" => (slot::STRESS_B, 16 * n),
            "disp_lo" => (slot::DISP_LO, 16 * n),
            "stress_lo_a" => (slot::STRESS_LO_A, 16 * n),
            "stress_lo_b" => (slot::STRESS_LO_B, 16 * n),
            "damage" if self.variant.damage => (slot::DAMAGE, 4 * n),
            "plastic_strain" if self.variant.damage => (slot::PLASTIC, 8 * n),
            _ => return Err(SolverError::Gpu(format!("no debug buffer {name}"))),
        };
        let bytes = self.read_back(&b.by_slot[&s], len)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    fn write_steps(&self, steps: &[StepControl]) -> Result<(), SolverError> {
        let b = self.bufs()?;
        let mut bytes = vec![0u8; STEP_STRIDE as usize * steps.len()];
        for (k, c) in steps.iter().enumerate() {
            let p = StepParams {
                dt: c.dt as f32,
                boundary_speed: c.boundary_speed as f32,
                confinement: c.confinement as f32,
                step: k as u32 + 1,
            };
            let o = k * STEP_STRIDE as usize;
            bytes[o..o + std::mem::size_of::<StepParams>()].copy_from_slice(bytemuck::bytes_of(&p));
        }
        self.ctx.queue.write_buffer(&b.step_uniform, 0, &bytes);
        Ok(())
    }

    /// Time per pass with GPU timestamps (one compute pass per dispatch) over
    /// `steps`, when the adapter has TIMESTAMP_QUERY; else `None`. The state
    /// advances by these steps.
    pub fn profile_passes(
        &mut self,
        ctl: &StepControl,
        steps: usize,
    ) -> Result<Option<Vec<(String, f64)>>, SolverError> {
        if !self.ctx.features.contains(wgpu::Features::TIMESTAMP_QUERY) {
            return Ok(None);
        }
        self.write_steps(std::slice::from_ref(ctl))?;
        let b = self.bufs()?;
        let mut list: Vec<(&'static str, &'static str)> = vec![
            ("neighbours", "clear_counts"),
            ("neighbours", "bin"),
            ("scan", "all levels"),
            ("neighbours", "scatter"),
        ];
        list.extend(self.step_passes(false));
        let q = list.len() as u32 * 2;
        let qs = self.ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass times"),
            ty: wgpu::QueryType::Timestamp,
            count: q,
        });
        let resolve = self.ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps"),
            size: 8 * q as u64,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let period = self.ctx.queue.get_timestamp_period() as f64 * 1e-9;
        let mut totals = vec![0.0f64; list.len()];
        for _ in 0..steps {
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("profile"),
                });
            for (k, (name, entry)) in list.iter().enumerate() {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(name),
                    timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                        query_set: &qs,
                        beginning_of_pass_write_index: Some(2 * k as u32),
                        end_of_pass_write_index: Some(2 * k as u32 + 1),
                    }),
                });
                if *name == "scan" {
                    self.encode_scan(&mut pass, b)?;
                } else {
                    let threads = if *entry == "clear_counts" {
                        b.counts_len
                    } else {
                        b.n
                    };
                    self.dispatch(&mut pass, b, name, entry, threads, 0, &b.step_group)?;
                }
            }
            enc.resolve_query_set(&qs, 0..q, &resolve, 0);
            self.ctx.queue.submit([enc.finish()]);
            let raw = self.read_back(&resolve, 8 * q as u64)?;
            let t: &[u64] = bytemuck::cast_slice(&raw);
            for k in 0..list.len() {
                totals[k] += t[2 * k + 1].saturating_sub(t[2 * k]) as f64 * period;
            }
        }
        self.steps_done += steps as u64;
        self.last_confinement = ctl.confinement;
        self.last_speed = ctl.boundary_speed;
        Ok(Some(
            list.iter()
                .zip(totals)
                .map(|((n, e), t)| {
                    // Named as the CPU passes where there is a twin.
                    let name = match (*n, *e) {
                        (_, "main") | ("scan", _) => n.to_string(),
                        ("boundary", e) => e.to_string(),
                        (n, e) => format!("{n}::{e}"),
                    };
                    (name, t / steps.max(1) as f64)
                })
                .collect(),
        ))
    }

    /// The cell hash of the uploaded state: (slot mask, ky, kz) of
    /// `shaders/shared/cells.wgsl::hash_cell` (for tests).
    pub fn hash_params(&self) -> Result<(u32, u32, u32), SolverError> {
        let b = self.bufs()?;
        Ok(((b.table - 1) as u32, b.hash_strides.0, b.hash_strides.1))
    }

    /// Whether the adapter has timestamp queries (per-pass GPU times).
    pub fn has_timestamps(&self) -> bool {
        self.ctx.features.contains(wgpu::Features::TIMESTAMP_QUERY)
    }

    /// The scene this stepper was built for.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Fault injection for tests: destroy the device under this stepper (as a
    /// driver reset would lose it); its next call fails with
    /// [`SolverError::DeviceLost`]. Every stepper on the same context is lost too.
    pub fn destroy_device_for_test(&self) {
        self.ctx.destroy_device_for_test();
    }

    /// The variant its pipelines are specialised to.
    pub fn variant(&self) -> Variant {
        self.variant
    }

    /// Bytes bound by each dispatch of one step (an estimate of the memory
    /// traffic: every bound buffer's particle-sized range read or written once;
    /// neighbour reads that hit caches are not counted), per particle.
    pub fn bytes_per_particle_step(&self) -> Result<f64, SolverError> {
        let b = self.bufs()?;
        let mut total = 0u64;
        let mut add = |name: &'static str, entry: &'static str| -> Result<(), SolverError> {
            let p = self.pipe(name, entry)?;
            for u in p.uses.iter().filter(|u| u.group == 0) {
                if let Some(buf) = b.by_slot.get(&u.binding) {
                    if u.binding != slot::PARAMS && u.binding != slot::MATERIALS {
                        total += buf.size();
                    }
                }
            }
            Ok(())
        };
        add("neighbours", "bin")?;
        add("neighbours", "scatter")?;
        for (name, entry) in self.step_passes(false) {
            add(name, entry)?;
        }
        let scan_bytes: u64 = 4 * b.counts_len as u64 * 3;
        Ok((total + scan_bytes) as f64 / b.n.max(1) as f64)
    }
}

/// Limits check for `n` particles (see [`GpuStepper::check_limits`]).
pub fn check_limits(l: &wgpu::Limits, n: usize) -> Result<(), SolverError> {
    let (_, _, plan) = GpuStepper::buffer_plan(n);
    let (name, largest) = plan
        .iter()
        .max_by_key(|p| p.1)
        .copied()
        .unwrap_or(("none", 0));
    if largest > l.max_storage_buffer_binding_size {
        return Err(SolverError::Limits(format!(
            "{n} particles need a {largest}-byte storage binding ('{name}'), over max_storage_buffer_binding_size = {} by {} bytes",
            l.max_storage_buffer_binding_size,
            largest - l.max_storage_buffer_binding_size
        )));
    }
    if largest > l.max_buffer_size {
        return Err(SolverError::Limits(format!(
            "{n} particles need a {largest}-byte buffer ('{name}'), over max_buffer_size = {} by {} bytes",
            l.max_buffer_size,
            largest - l.max_buffer_size
        )));
    }
    let groups = (n as u64).div_ceil(WORKGROUP as u64);
    let max = l.max_compute_workgroups_per_dimension as u64;
    if groups > max * max {
        return Err(SolverError::Limits(format!(
            "{n} particles need {groups} workgroups, over max_compute_workgroups_per_dimension² = {} by {}",
            max * max,
            groups - max * max
        )));
    }
    if n >= (1usize << 32) / 2 {
        return Err(SolverError::Limits(format!(
            "{n} particles exceed the u32 index range"
        )));
    }
    Ok(())
}

/// Copy several buffers to the host in one submission.
pub fn read_buffers(
    ctx: &GpuContext,
    srcs: &[(&wgpu::Buffer, u64)],
) -> Result<Vec<Vec<u8>>, SolverError> {
    let device = &ctx.device;
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("read back"),
    });
    let mut stages = Vec::new();
    for (src, size) in srcs {
        let size = size.next_multiple_of(4);
        let st = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("staging"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        enc.copy_buffer_to_buffer(src, 0, &st, 0, size);
        stages.push(st);
    }
    ctx.queue.submit([enc.finish()]);
    let (tx, rx) = std::sync::mpsc::channel();
    for (k, st) in stages.iter().enumerate() {
        let tx = tx.clone();
        st.slice(..).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send((k, r));
        });
    }
    drop(tx);
    let polled = device.poll(wgpu::PollType::wait_indefinitely());
    // A lost device or an error in the work just waited for: say so, rather
    // than what it did to the mapping.
    ctx.check()?;
    polled.map_err(|e| gpu_err("waiting for the device", e))?;
    for _ in 0..stages.len() {
        let (_, r) = rx
            .recv()
            .map_err(|e| gpu_err("mapping a read-back buffer", e))?;
        r.map_err(|e| gpu_err("mapping a read-back buffer", e))?;
    }
    ctx.check()?;
    let mut out = Vec::new();
    for st in &stages {
        let view = st
            .slice(..)
            .get_mapped_range()
            .map_err(|e| gpu_err("reading a mapped buffer", e))?;
        out.push(view.to_vec());
        drop(view);
        st.unmap();
    }
    Ok(out)
}

fn f32x4(v: [f64; 3], w: f64) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}

impl Stepper for GpuStepper {
    fn info(&self) -> BackendInfo {
        self.ctx.backend_info()
    }

    fn upload(&mut self, s: &ParticleState) -> Result<(), SolverError> {
        self.ctx.check()?;
        let n = s.len();
        self.check_limits(n)?;
        let b = self.create_buffers(s)?;
        let q = &self.ctx.queue;
        let mats = &self.scene.materials;
        let put = |slot: u32, bytes: &[u8]| q.write_buffer(&b.by_slot[&slot], 0, bytes);
        let x0m: Vec<[f32; 4]> = (0..n).map(|i| f32x4(s.x0[i], s.mass[i])).collect();
        put(slot::X0M, bytemuck::cast_slice(&x0m));
        let disp: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let (x, x0) = (s.x[i], s.x0[i]);
                f32x4([x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]], 0.0)
            })
            .collect();
        put(slot::DISP, bytemuck::cast_slice(&disp));
        // Compensation terms start as the f64 → f32 conversion residuals.
        let residual = |v: [f64; 4], hi: [f32; 4]| -> [f32; 4] {
            std::array::from_fn(|k| (v[k] - hi[k] as f64) as f32)
        };
        let disp_lo: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let (x, x0) = (s.x[i], s.x0[i]);
                residual([x[0] - x0[0], x[1] - x0[1], x[2] - x0[2], 0.0], disp[i])
            })
            .collect();
        put(slot::DISP_LO, bytemuck::cast_slice(&disp_lo));
        put(slot::DISP_OLD, bytemuck::cast_slice(&disp));
        let vel: Vec<[f32; 4]> = s.v.iter().map(|v| f32x4(*v, 0.0)).collect();
        put(slot::VEL, bytemuck::cast_slice(&vel));
        let dens: Vec<[f32; 2]> = (0..n)
            .map(|i| {
                let r0 = mats
                    .get(s.material[i] as usize)
                    .map(|m| m.density as f32)
                    .unwrap_or(s.rho[i] as f32);
                [r0, (s.rho[i] - r0 as f64) as f32]
            })
            .collect();
        put(slot::DENS, bytemuck::cast_slice(&dens));
        let sa: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let d = s.dev_stress[i];
                f32x4([d[0], d[1], d[2]], s.mean_stress[i])
            })
            .collect();
        put(slot::STRESS_A, bytemuck::cast_slice(&sa));
        let sb: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let d = s.dev_stress[i];
                f32x4([d[3], d[4], d[5]], 0.0)
            })
            .collect();
        put(slot::STRESS_B, bytemuck::cast_slice(&sb));
        let sa_lo: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let d = s.dev_stress[i];
                residual([d[0], d[1], d[2], s.mean_stress[i]], sa[i])
            })
            .collect();
        put(slot::STRESS_LO_A, bytemuck::cast_slice(&sa_lo));
        let sb_lo: Vec<[f32; 4]> = (0..n)
            .map(|i| {
                let d = s.dev_stress[i];
                residual([d[3], d[4], d[5], 0.0], sb[i])
            })
            .collect();
        put(slot::STRESS_LO_B, bytemuck::cast_slice(&sb_lo));
        let mut bm = vec![[0f32; 4]; 3 * n];
        for i in 0..n {
            for r in 0..3 {
                bm[3 * i + r][r] = 1.0;
            }
        }
        put(slot::BMAT, bytemuck::cast_slice(&bm));
        let e: Vec<f32> = s.energy.iter().map(|e| *e as f32).collect();
        put(slot::ENERGY, bytemuck::cast_slice(&e));
        let region = self.scene.case.output.pressure_region;
        let geometry = &self.scene.case.geometry;
        let info: Vec<u32> = (0..n)
            .map(|i| {
                let flag = if self.variant.pressure_central && region.contains(geometry, &s.x0[i]) {
                    shaders::PRESSURE_REGION_BIT
                } else {
                    0
                };
                (s.group[i] as u32) | flag | (s.material[i] << 8)
            })
            .collect();
        put(slot::INFO, bytemuck::cast_slice(&info));
        let surf: Vec<[f32; 4]> = s.surface.iter().map(|a| f32x4(*a, 0.0)).collect();
        put(slot::SURFACE, bytemuck::cast_slice(&surf));
        let perm: Vec<u32> = (0..n as u32).collect();
        put(slot::PERM, bytemuck::cast_slice(&perm));
        put(slot::ARGS, bytemuck::cast_slice(&b.args_init));
        put(slot::GUARD, bytemuck::cast_slice(&GUARD_CLEAR));
        if self.variant.damage {
            let d: Vec<f32> = s.damage.iter().map(|d| *d as f32).collect();
            put(slot::DAMAGE, bytemuck::cast_slice(&d));
            let ep: Vec<[f32; 2]> = s
                .plastic_strain
                .iter()
                .map(|e| {
                    let hi = *e as f32;
                    [hi, (*e - hi as f64) as f32]
                })
                .collect();
            put(slot::PLASTIC, bytemuck::cast_slice(&ep));
            let w: Vec<f32> = s.strength_factor.iter().map(|w| *w as f32).collect();
            put(slot::STRENGTH_FACTOR, bytemuck::cast_slice(&w));
        }
        if self.variant.moduli {
            if s.modulus_factor.len() != n {
                return Err(SolverError::Gpu(format!(
                    "the state has {} modulus factors for {n} particles",
                    s.modulus_factor.len()
                )));
            }
            let f: Vec<f32> = s.modulus_factor.iter().map(|f| *f as f32).collect();
            put(slot::MODULUS_FACTOR, bytemuck::cast_slice(&f));
        }
        // acc, lgrad, tmp_* start at zero (wgpu zero-initialises buffers).
        self.host = Some(HostCopy {
            x0: s.x0.clone(),
            group: s.group.clone(),
            material: s.material.clone(),
            mass: s.mass.clone(),
            damage: s.damage.clone(),
            plastic_strain: s.plastic_strain.clone(),
            strength_factor: s.strength_factor.clone(),
            modulus_factor: s.modulus_factor.clone(),
            surface: s.surface.clone(),
        });
        self.bufs = Some(b);
        self.steps_done = 0;
        self.last_confinement = 0.0;
        self.last_speed = 0.0;
        // An allocation or upload the device refused (out of memory, lost).
        self.ctx.check()
    }

    /// Submissions of up to [`MAX_BATCH`] steps, each ending at a reordering (so
    /// a reordering, whose copies the guard cannot stop, never follows a guard
    /// trip in the same submission); the guard's record is read after each.
    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        self.ctx.check()?;
        let t0 = Instant::now();
        let every = self.scene.numerics.shepard_every as u64;
        let mut start = 0;
        while start < steps.len() {
            let mut len = (steps.len() - start).min(MAX_BATCH);
            if self.reorder_every > 0 {
                let left = self.reorder_every - self.steps_done % self.reorder_every;
                len = len.min(left as usize);
            }
            let chunk = &steps[start..start + len];
            self.write_steps(chunk)?;
            let b = self.bufs()?;
            let mut enc = self
                .ctx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("advance"),
                });
            if self.reorder_every > 0 && self.steps_done % self.reorder_every == 0 {
                self.encode_reorder(&mut enc, b)?;
            }
            let mut done = self.steps_done;
            let mut per_step = 0;
            {
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("steps"),
                    timestamp_writes: None,
                });
                // The guard on the state the chunk starts from (step index 0: the
                // diagnostics slot; the steps are 1..=len).
                let g = Grid::Direct(b.n);
                self.dispatch_with(&mut pass, b, "guard", "main", g, 0, &b.diag_group)?;
                for k in 0..chunk.len() {
                    done += 1;
                    let shepard = every > 0 && done % every == 0;
                    let offset = (k as u64 * STEP_STRIDE) as u32;
                    per_step = self.encode_step(&mut pass, b, offset, shepard)?;
                }
            }
            self.ctx.queue.submit([enc.finish()]);
            let raw = self.read_back(&b.by_slot[&slot::GUARD], 16)?;
            let g: &[u32] = bytemuck::cast_slice(&raw);
            if g[0] != GUARD_CLEAR[0] {
                let taken = g[0] as usize;
                self.steps_done += taken as u64;
                if taken > 0 {
                    self.last_confinement = chunk[taken - 1].confinement;
                    self.last_speed = chunk[taken - 1].boundary_speed;
                }
                self.stats.steps += (start + taken) as u64;
                self.stats.advance_time += t0.elapsed();
                let kinds: Vec<&str> = [
                    (1, "a non-finite field"),
                    (2, "speed over run.limits.max_speed"),
                    (4, "density ratio outside run.limits.density_ratio"),
                ]
                .into_iter()
                .filter(|(bit, _)| g[2] & bit != 0)
                .map(|(_, what)| what)
                .collect();
                return Err(SolverError::Guard {
                    taken: start + taken,
                    particle: g[1] as usize,
                    reason: kinds.join(", "),
                });
            }
            self.steps_done = done;
            self.stats.dispatches_per_step = per_step;
            if let Some(c) = chunk.last() {
                self.last_confinement = c.confinement;
                self.last_speed = c.boundary_speed;
            }
            start += len;
        }
        self.stats.steps += steps.len() as u64;
        self.stats.advance_time += t0.elapsed();
        self.ctx.poll_check()
    }

    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        let b = self.bufs()?;
        let p = StepParams {
            dt: 0.0,
            boundary_speed: self.last_speed as f32,
            confinement: self.last_confinement as f32,
            step: 0,
        };
        self.ctx
            .queue
            .write_buffer(&b.diag_uniform, 0, bytemuck::bytes_of(&p));
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("diagnostics"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor::default());
            let g = Grid::Direct(b.n);
            self.dispatch_with(&mut pass, b, "diagnostics", "main", g, 0, &b.diag_group)?;
        }
        self.ctx.queue.submit([enc.finish()]);
        let raw = self.read_back(
            &b.by_slot[&slot::PARTIALS],
            b.partial_groups as u64 * PARTIAL_VEC4S as u64 * 16,
        )?;
        let f: &[f32] = bytemuck::cast_slice(&raw);
        let mut sum = [0f64; 20];
        let mut max_signal = 0f64;
        for w in f.chunks_exact(4 * PARTIAL_VEC4S) {
            for k in 0..20 {
                if k == 15 {
                    max_signal = max_signal.max(w[k] as f64);
                } else {
                    sum[k] += w[k] as f64;
                }
            }
        }
        Ok(Diagnostics {
            force_top: [sum[0], sum[1], sum[2]],
            boundary_power: sum[3],
            force_bottom: [sum[4], sum[5], sum[6]],
            kinetic_energy: sum[7],
            momentum: [sum[8], sum[9], sum[10]],
            thermal_energy: sum[11],
            strain_energy: sum[12],
            mean_pressure: if sum[13] > 0.0 {
                sum[14] / sum[13]
            } else {
                0.0
            },
            max_signal,
            damaged: sum[16].round() as u64,
            failed: sum[17].round() as u64,
        })
    }

    fn set_steps_done(&mut self, steps: u64) {
        self.steps_done = steps;
    }

    fn download(&mut self) -> Result<ParticleState, SolverError> {
        let b = self.bufs()?;
        let host = self
            .host
            .as_ref()
            .ok_or_else(|| SolverError::Gpu("no state uploaded".into()))?;
        let n = b.n as u64;
        let mut srcs = vec![
            (&b.by_slot[&slot::DISP], 16 * n),
            (&b.by_slot[&slot::VEL], 16 * n),
            (&b.by_slot[&slot::DENS], 8 * n),
            (&b.by_slot[&slot::STRESS_A], 16 * n),
            (&b.by_slot[&slot::STRESS_B], 16 * n),
            (&b.by_slot[&slot::ENERGY], 4 * n),
            (&b.by_slot[&slot::DISP_LO], 16 * n),
            (&b.by_slot[&slot::STRESS_LO_A], 16 * n),
            (&b.by_slot[&slot::STRESS_LO_B], 16 * n),
            (&b.by_slot[&slot::PERM], 4 * n),
        ];
        if self.variant.damage {
            srcs.push((&b.by_slot[&slot::DAMAGE], 4 * n));
            srcs.push((&b.by_slot[&slot::PLASTIC], 8 * n));
        }
        let raw = read_buffers(&self.ctx, &srcs)?;
        // Position k on the GPU holds original particle perm[k]: invert.
        let perm: &[u32] = bytemuck::cast_slice(&raw[9]);
        let mut at = vec![0usize; b.n];
        for (k, &p) in perm[..b.n].iter().enumerate() {
            at[p as usize] = k;
        }
        // Value plus its compensation term, in f64.
        let join = |hi: &[u8], lo: &[u8]| -> Vec<[f64; 4]> {
            let hi: &[[f32; 4]] = bytemuck::cast_slice(hi);
            let lo: &[[f32; 4]] = bytemuck::cast_slice(lo);
            hi.iter()
                .zip(lo)
                .map(|(h, l)| std::array::from_fn(|k| h[k] as f64 + l[k] as f64))
                .collect()
        };
        let disp = join(&raw[0], &raw[6]);
        let sa = join(&raw[3], &raw[7]);
        let sb = join(&raw[4], &raw[8]);
        let vel: &[[f32; 4]] = bytemuck::cast_slice(&raw[1]);
        let dens: &[[f32; 2]] = bytemuck::cast_slice(&raw[2]);
        let en: &[f32] = bytemuck::cast_slice(&raw[5]);
        let n = b.n;
        let v3 = |a: [f32; 4]| [a[0] as f64, a[1] as f64, a[2] as f64];
        let d3 = |a: [f64; 4]| [a[0], a[1], a[2]];
        let (damage, plastic_strain) = if self.variant.damage {
            let d: &[f32] = bytemuck::cast_slice(&raw[10]);
            let ep: &[[f32; 2]] = bytemuck::cast_slice(&raw[11]);
            (
                (0..n).map(|i| d[at[i]] as f64).collect(),
                (0..n)
                    .map(|i| ep[at[i]][0] as f64 + ep[at[i]][1] as f64)
                    .collect(),
            )
        } else {
            (host.damage.clone(), host.plastic_strain.clone())
        };
        Ok(ParticleState {
            x0: host.x0.clone(),
            x: (0..n)
                .map(|i| {
                    let u = d3(disp[at[i]]);
                    let x0 = host.x0[i];
                    [x0[0] + u[0], x0[1] + u[1], x0[2] + u[2]]
                })
                .collect(),
            v: (0..n).map(|i| v3(vel[at[i]])).collect(),
            rho: (0..n)
                .map(|i| dens[at[i]][0] as f64 + dens[at[i]][1] as f64)
                .collect(),
            mass: host.mass.clone(),
            energy: (0..n).map(|i| en[at[i]] as f64).collect(),
            mean_stress: (0..n).map(|i| sa[at[i]][3]).collect(),
            dev_stress: (0..n)
                .map(|i| {
                    let (a, c) = (sa[at[i]], sb[at[i]]);
                    [a[0], a[1], a[2], c[0], c[1], c[2]]
                })
                .collect(),
            group: host.group.clone(),
            material: host.material.clone(),
            damage,
            plastic_strain,
            strength_factor: host.strength_factor.clone(),
            modulus_factor: host.modulus_factor.clone(),
            surface: host.surface.clone(),
        })
    }
}
