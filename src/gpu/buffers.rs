//! The GPU buffer table: every buffer bound by binding number, with its name,
//! binding, size, whether the reordering permutes it, whether `download` reads
//! it back, and which shader variants have it ([`TABLE`]). Everything that lists
//! buffers is derived from it: the allocation and the bind groups
//! ([`Buffers::create`]), the reorder list, `download`'s read-backs, the test
//! hooks' `debug_read`, the adapter-limit check ([`check_limits`]) and the
//! memory estimate (`tools::memory`). The binding numbers are those of
//! `shaders/shared/params.wgsl`, `grid.wgsl`, `damage.wgsl`, `moduli.wgsl` and
//! the binning, reorder, guard and diagnostics passes (docs/DESIGN.md, "The
//! buffer table").

use super::context::GpuContext;
use super::layout::{ClockHeader, MaterialGpu, Params, StepParams, PARTIAL_VEC4S, STEP_STRIDE};
use super::pipelines::Pipelines;
use super::shaders::{Variant, SCAN_BLOCK, WORKGROUP};
use super::strength_points::StrengthGpu;
use crate::state::SolverError;
use std::collections::HashMap;
use std::mem::size_of;

/// Steps encoded per submission (the step uniform buffer holds this many slots).
pub const MAX_BATCH: usize = 256;

/// How a buffer's size follows the scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Bytes per particle.
    Particles(u64),
    /// The count/start array: 4 bytes per entry of [`Sizes::counts_len`]
    /// (allocated at its exact size: the scan reads its length with arrayLength).
    Counts,
    /// Bytes per material.
    Materials(u64),
    /// A fixed number of bytes.
    Fixed(u64),
    /// One [`PARTIAL_VEC4S`]-vec4 partial per reduction workgroup.
    Partials,
    /// The indirect dispatch arguments (see [`Sizes::args`]).
    Args,
    /// The neighbour lists: 4 bytes per slot, [`Sizes::list_slots`] slots per
    /// particle.
    List,
}

/// Which shader variants bind a buffer (and so have it allocated).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    Always,
    /// utss-damage scenes (`shaders/shared/damage.wgsl`).
    Damage,
    /// Heterogeneity model I's moduli scatter (`shaders/shared/moduli.wgsl`).
    Moduli,
    /// The kernel correction (`shaders/shared/pair_terms.wgsl`).
    Correction,
    /// The kernel correction with the artificial stress.
    CorrectionArtificial,
}

impl Bound {
    pub fn applies(self, v: &Variant) -> bool {
        match self {
            Bound::Always => true,
            Bound::Damage => v.damage,
            Bound::Moduli => v.moduli,
            Bound::Correction => v.correction,
            Bound::CorrectionArtificial => v.correction && v.artificial_stress,
        }
    }
}

/// How a buffer is bound.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Storage,
    Uniform,
    /// Storage and the source of indirect dispatches.
    Indirect,
    /// The step parameters: a uniform (bound with a dynamic offset per step)
    /// that the device clock writes as storage, and copied out by the tests.
    Steps,
}

/// One row of the buffer table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BufferSpec {
    pub name: &'static str,
    pub binding: u32,
    pub size: Size,
    /// 32-bit words per particle that the reordering permutes (0: not permuted;
    /// rebuilt each step or not per particle).
    pub reorder_words: u32,
    /// Read back by `download`.
    pub downloaded: bool,
    pub bound: Bound,
    pub kind: Kind,
}

const fn spec(name: &'static str, binding: u32, size: Size) -> BufferSpec {
    BufferSpec {
        name,
        binding,
        size,
        reorder_words: 0,
        downloaded: false,
        bound: Bound::Always,
        kind: Kind::Storage,
    }
}

const fn particles(name: &'static str, binding: u32, bytes: u64) -> BufferSpec {
    spec(name, binding, Size::Particles(bytes))
}

impl BufferSpec {
    /// Permuted by the reordering (state carried from step to step).
    const fn reordered(self) -> BufferSpec {
        let words = match self.size {
            Size::Particles(b) => (b / 4) as u32,
            _ => 0,
        };
        BufferSpec {
            reorder_words: words,
            ..self
        }
    }
    const fn downloaded(self) -> BufferSpec {
        BufferSpec {
            downloaded: true,
            ..self
        }
    }
    const fn when(self, bound: Bound) -> BufferSpec {
        BufferSpec { bound, ..self }
    }
    const fn kind(self, kind: Kind) -> BufferSpec {
        BufferSpec { kind, ..self }
    }
    /// Bytes per particle (0 for a buffer not sized by the particle count; the
    /// neighbour lists' depend on the scene: [`Sizes::per_particle`]).
    pub fn bytes_per_particle(&self) -> u64 {
        match self.size {
            Size::Particles(b) => b,
            _ => 0,
        }
    }
}

pub const PARAMS: BufferSpec =
    spec("params", 0, Size::Fixed(size_of::<Params>() as u64)).kind(Kind::Uniform);
pub const MATERIALS: BufferSpec = spec(
    "materials",
    1,
    Size::Materials(size_of::<MaterialGpu>() as u64),
);
/// x0 and the mass.
pub const X0M: BufferSpec = particles("x0m", 2, 16).reordered();
/// Displacement u = x − x0 and its compensation term (`DISP_LO`).
pub const DISP: BufferSpec = particles("disp", 3, 16).reordered().downloaded();
/// The step-start displacement (smoothing, Shepard).
pub const DISP_OLD: BufferSpec = particles("disp_old", 4, 16);
pub const VEL: BufferSpec = particles("vel", 5, 16).reordered().downloaded();
/// ρ_ref and δρ.
pub const DENS: BufferSpec = particles("dens", 6, 8).reordered().downloaded();
/// Deviatoric stress xx, yy, zz and the mean stress; then xy, xz, yz.
pub const STRESS_A: BufferSpec = particles("stress_a", 7, 16).reordered().downloaded();
pub const STRESS_B: BufferSpec = particles("stress_b", 8, 16).reordered().downloaded();
pub const ACC: BufferSpec = particles("acc", 9, 16).reordered();
/// The correction matrix B (three vec4 rows).
pub const BMAT: BufferSpec = particles("bmat", 10, 48);
/// The velocity gradient L (three vec4 rows).
pub const LGRAD: BufferSpec = particles("lgrad", 11, 48);
pub const ENERGY: BufferSpec = particles("energy", 12, 4).reordered().downloaded();
/// Group, pressure-region bit and material (`shaders::PRESSURE_REGION_BIT`).
pub const INFO: BufferSpec = particles("info", 13, 4).reordered();
pub const SURFACE: BufferSpec = particles("surface", 14, 16).reordered();
/// Cell key (`shaders/shared/cells.wgsl::cell_key`) and slot of each particle
/// (binning).
pub const CELLC: BufferSpec = particles("cellc", 15, 8);
pub const RANK: BufferSpec = particles("rank", 16, 4);
pub const COUNTS: BufferSpec = spec("counts", 17, Size::Counts);
/// Particle indices in slot order (also the reordering's order).
pub const SORTED: BufferSpec = particles("sorted", 18, 4);
pub const PARTIALS: BufferSpec = spec("partials", 19, Size::Partials);
pub const TMP_VEL: BufferSpec = particles("tmp_vel", 20, 16);
pub const TMP_DENS: BufferSpec = particles("tmp_dens", 21, 4);
pub const TMP_ENERGY: BufferSpec = particles("tmp_energy", 22, 4);
pub const DISP_LO: BufferSpec = particles("disp_lo", 23, 16).reordered().downloaded();
pub const STRESS_LO_A: BufferSpec = particles("stress_lo_a", 24, 16).reordered().downloaded();
pub const STRESS_LO_B: BufferSpec = particles("stress_lo_b", 25, 16).reordered().downloaded();
/// Original index of the particle at each position (not bound in the physics).
pub const PERM: BufferSpec = particles("perm", 26, 4).reordered().downloaded();
/// Pair counters of `rocksph bench` (`shaders/pair_counts.wgsl`).
pub const COUNTERS: BufferSpec = spec("counters", 27, Size::Fixed(16));
/// The guard's record (`shaders/guard.wgsl`).
pub const GUARD: BufferSpec = spec("guard", 28, Size::Fixed(16));
/// Indirect dispatch arguments of the step passes.
pub const ARGS: BufferSpec = spec("dispatch args", 29, Size::Args).kind(Kind::Indirect);
/// The device clock's state and the Δt of each step of a submission
/// (`shaders/clock.wgsl`).
pub const CLOCK: BufferSpec = spec(
    "clock",
    45,
    Size::Fixed(size_of::<ClockHeader>() as u64 + 4 * MAX_BATCH as u64),
);
/// The step parameters, one 256-byte slot per step of a submission (the
/// passes' uniform at a dynamic offset; the host or the device clock fills it).
pub const STEPS: BufferSpec = spec(
    "step params",
    46,
    Size::Fixed(STEP_STRIDE * MAX_BATCH as u64),
)
.kind(Kind::Steps);
/// The reordering's destination (then copied back over the array).
pub const REORDER_DST: BufferSpec = particles("tmp_words", 32, 16);
pub const DAMAGE: BufferSpec = particles("damage", 40, 4)
    .reordered()
    .downloaded()
    .when(Bound::Damage);
/// εp as a compensated pair.
pub const PLASTIC: BufferSpec = particles("plastic_strain", 41, 8)
    .reordered()
    .downloaded()
    .when(Bound::Damage);
pub const STRENGTH_FACTOR: BufferSpec = particles("strength_factor", 42, 4)
    .reordered()
    .when(Bound::Damage);
/// The per-material strength constants at w = 1 (scaled per particle).
pub const STRENGTHS: BufferSpec = spec(
    "strengths",
    43,
    Size::Materials(size_of::<StrengthGpu>() as u64),
)
.when(Bound::Damage);
pub const MODULUS_FACTOR: BufferSpec = particles("modulus_factor", 44, 4)
    .reordered()
    .when(Bound::Moduli);

/// Each particle's pair terms T = σ/ρ² Bᵀ (three vec4 rows, ρ and c in the w
/// of the first two), formed by the correction pass and read by every pair of
/// momentum and energy (`shaders/shared/pair_terms.wgsl`).
pub const PAIR_TERMS: BufferSpec = particles("pair_terms", 37, 48).when(Bound::Correction);
/// R Bᵀ of each particle, R the artificial stress (three vec4 rows).
pub const PAIR_TERMS_ART: BufferSpec =
    particles("pair_terms_art", 38, 48).when(Bound::CorrectionArtificial);

/// The neighbour lists, slot-major (`shaders/shared/neighbour_list.wgsl`).
pub const NLIST: BufferSpec = spec("neighbour_list", 33, Size::List);
/// Entries in use of each particle's list.
pub const LIST_LEN: BufferSpec = particles("list_len", 34, 4);
/// Displacement at the lists' build (the skin test, `neighbours.wgsl::skin`).
pub const DISP_BUILT: BufferSpec = particles("disp_built", 35, 16);
/// The lists' state: valid flag, builds, longest list, building (`ListState`).
pub const LIST_STATE: BufferSpec = spec("list_state", 36, Size::Fixed(16));

/// The skin of the GPU's neighbour lists as a fraction of the support 2h: the
/// lists hold the pairs within 2h (1 + LIST_SKIN) and are rebuilt when a particle
/// has moved more than half the skin. 0.05 keeps the lattice shell just outside
/// the support out of the lists at h = dx (2-D: 12 candidates per 8 kept; 3-D: 32
/// per 26) and at the other h/dx of the cases (at most 1.5 per kept pair on a
/// square or cubic lattice for h/dx in 0.8-2), while a particle at the platen
/// speed of a 120 /s test still takes hundreds of steps to cross half of it.
pub const LIST_SKIN: f64 = 0.05;

/// Slots per particle of the neighbour lists of `scene`: the points of its
/// lattice (square in 2-D, cubic in 3-D, spacing dx) within the list radius
/// 2h (1 + [`LIST_SKIN`]) of one of them, a quarter more for compression and
/// irregular fills, rounded up to a multiple of 4. A longer list is detected
/// on the GPU and the lists grow (`GpuStepper::advance`).
pub fn list_slots(scene: &crate::state::Scene) -> usize {
    let r = scene.kernel.support() * (1.0 + LIST_SKIN) / scene.dx;
    let reach = r.ceil() as i64;
    let zr = if scene.dims == 3 { reach } else { 0 };
    let mut points = 0usize;
    for z in -zr..=zr {
        for y in -reach..=reach {
            for x in -reach..=reach {
                let d2 = (x * x + y * y + z * z) as f64;
                if d2 > 0.0 && d2 < r * r {
                    points += 1;
                }
            }
        }
    }
    (points + points.div_ceil(4)).max(8).next_multiple_of(4)
}

/// The reordering's order binding (bound to [`SORTED`]), not a buffer of its own.
pub const REORDER_ORDER: u32 = 30;
/// The reordering's source binding (bound to the array permuted).
pub const REORDER_SRC: u32 = 31;

/// Every buffer bound by binding number.
pub const TABLE: &[BufferSpec] = &[
    X0M,
    DISP,
    DISP_OLD,
    VEL,
    DENS,
    STRESS_A,
    STRESS_B,
    ACC,
    BMAT,
    LGRAD,
    ENERGY,
    INFO,
    SURFACE,
    CELLC,
    RANK,
    COUNTS,
    SORTED,
    TMP_VEL,
    TMP_DENS,
    TMP_ENERGY,
    DISP_LO,
    STRESS_LO_A,
    STRESS_LO_B,
    PERM,
    REORDER_DST,
    COUNTERS,
    PARAMS,
    MATERIALS,
    DAMAGE,
    PLASTIC,
    STRENGTH_FACTOR,
    STRENGTHS,
    MODULUS_FACTOR,
    PAIR_TERMS,
    PAIR_TERMS_ART,
    PARTIALS,
    ARGS,
    GUARD,
    NLIST,
    LIST_LEN,
    DISP_BUILT,
    LIST_STATE,
    CLOCK,
    STEPS,
];

/// The buffers of `variant`, in table order.
pub fn of_variant(variant: &Variant) -> impl Iterator<Item = &'static BufferSpec> + '_ {
    TABLE.iter().filter(move |b| b.bound.applies(variant))
}

/// The table row named `name`.
pub fn by_name(name: &str) -> Option<&'static BufferSpec> {
    TABLE.iter().find(|b| b.name == name)
}

/// Workgroup grid (x, y) covering `groups` workgroups with at most `max` per
/// dimension (the shaders linearise `gid.x + gid.y * nwg.x * WG`).
pub fn grid(groups: u32, max: u32) -> (u32, u32) {
    if groups <= max {
        (groups.max(1), 1)
    } else {
        (max, groups.div_ceil(max))
    }
}

/// The sizes every buffer follows, for `n` particles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sizes {
    pub n: usize,
    /// Hash-table slots (a power of two).
    pub table: usize,
    /// Length of the count/start array: table + 1, padded to whole scan blocks.
    pub counts_len: usize,
    pub materials: usize,
    /// Workgroups of the reductions (the partials).
    pub partial_groups: u64,
    /// Lengths (u32 entries) of the scan levels above the count array: level
    /// k+1 holds the block sums of level k.
    pub scan_levels: Vec<usize>,
    /// The adapter's `max_compute_workgroups_per_dimension`.
    pub max_workgroups: u32,
    /// Slots per particle of the neighbour lists (0 until set with
    /// [`Sizes::with_list_slots`]; the scene's: [`list_slots`]).
    pub list_slots: usize,
}

impl Sizes {
    pub fn new(n: usize, materials: usize, max_workgroups: u32) -> Sizes {
        let table = n.max(1024).next_power_of_two();
        let block = SCAN_BLOCK as usize;
        let counts_len = (table + 1).div_ceil(block) * block;
        let (gx, gy) = grid((n as u32).div_ceil(WORKGROUP), max_workgroups);
        let mut scan_levels = Vec::new();
        let mut len = counts_len;
        while len > block {
            let next = (len / block).div_ceil(block) * block;
            scan_levels.push(next);
            len = next;
        }
        Sizes {
            n,
            table,
            counts_len,
            materials,
            partial_groups: gx as u64 * gy as u64,
            scan_levels,
            max_workgroups,
            list_slots: 0,
        }
    }

    /// These sizes with `slots` neighbour-list slots per particle.
    pub fn with_list_slots(self, slots: usize) -> Sizes {
        Sizes {
            list_slots: slots,
            ..self
        }
    }

    /// Bytes per particle of `b` (as [`BufferSpec::bytes_per_particle`], and the
    /// neighbour lists' at these sizes).
    pub fn per_particle(&self, b: &BufferSpec) -> u64 {
        match b.size {
            Size::List => 4 * self.list_slots as u64,
            _ => b.bytes_per_particle(),
        }
    }

    /// Bytes of `b` as allocated (at least 16 and a multiple of 16, except the
    /// count array, which has its exact size).
    pub fn bytes(&self, b: &BufferSpec) -> u64 {
        let n = self.n.max(1) as u64;
        let raw = match b.size {
            Size::Particles(per) => per * n,
            Size::Counts => return 4 * self.counts_len as u64,
            Size::Materials(per) => per * self.materials as u64,
            Size::Fixed(bytes) => bytes,
            Size::Partials => self.partial_groups * PARTIAL_VEC4S as u64 * 16,
            Size::Args => 4 * self.args().len() as u64,
            Size::List => 4 * self.list_slots as u64 * n,
        };
        raw.max(16).next_multiple_of(16)
    }

    /// Bytes of one set of grids in the indirect arguments (see [`Sizes::args`]).
    pub fn grid_set_bytes(&self) -> u64 {
        16 * (3 + self.scan_levels.len() as u64)
    }

    /// The indirect dispatch arguments (x, y, 1, 0 each): the particle grid at
    /// byte 0, the count grid at 16, scan level l at 32 + 16 l (the count array,
    /// then each level above it); then the same grids again for the binning of
    /// the neighbour lists' rebuild (from [`Sizes::grid_set_bytes`]; the `plan`
    /// pass of `neighbours.wgsl` zeroes their workgroups while the lists are
    /// valid).
    pub fn args(&self) -> Vec<u32> {
        let mut args = self.step_grids();
        args.extend_from_within(..);
        args
    }

    /// One set of grids of [`Sizes::args`].
    fn step_grids(&self) -> Vec<u32> {
        let mut args = Vec::new();
        let grids = [self.n, self.counts_len]
            .into_iter()
            .map(|t| (t as u32).div_ceil(WORKGROUP))
            .chain(
                std::iter::once(self.counts_len)
                    .chain(self.scan_levels.iter().copied())
                    .map(|len| (len as u32).div_ceil(SCAN_BLOCK)),
            );
        for groups in grids {
            let (x, y) = grid(groups, self.max_workgroups);
            args.extend([x, y, 1, 0]);
        }
        args
    }

    /// The buffers outside the table (bound by the scan's own bindings or as
    /// the per-step uniform): (name, bytes, bound as storage).
    pub fn unbound(&self) -> Vec<(&'static str, u64, bool)> {
        let mut v: Vec<(&'static str, u64, bool)> = self
            .scan_levels
            .iter()
            .map(|len| ("scan level", 4 * *len as u64, true))
            .collect();
        v.push(("scan total", 16, true));
        v.push(("diagnostics step params", STEP_STRIDE, false));
        v
    }
}

/// Limits check for `n` particles: the largest buffer against the adapter's
/// binding and buffer sizes, the workgroup grid, the u32 index range.
pub fn check_limits(l: &wgpu::Limits, n: usize) -> Result<(), SolverError> {
    check_sizes(l, &Sizes::new(n, 1, l.max_compute_workgroups_per_dimension))
}

/// [`check_limits`] for the buffers of `sizes` (the neighbour lists at its slot
/// count included).
pub fn check_sizes(l: &wgpu::Limits, sizes: &Sizes) -> Result<(), SolverError> {
    let n = sizes.n;
    let (name, largest) = TABLE
        .iter()
        .filter(|b| b.bound == Bound::Always)
        .map(|b| (b.name, sizes.bytes(b)))
        .max_by_key(|p| p.1)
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

/// One permuted array of the reordering: its buffer, the permute entry point
/// for its width, its words per particle and its bind group.
pub struct ReorderGroup {
    pub binding: u32,
    pub entry: &'static str,
    pub words: u32,
    pub group: wgpu::BindGroup,
}

/// The buffers and bind groups of one uploaded state.
pub struct Buffers {
    pub sizes: Sizes,
    pub hash_strides: (u32, u32),
    pub by_slot: HashMap<u32, wgpu::Buffer>,
    /// Scan levels above the count array ([`Sizes::scan_levels`]).
    _scan_levels: Vec<wgpu::Buffer>,
    _scan_total: wgpu::Buffer,
    pub step_uniform: wgpu::Buffer,
    pub diag_uniform: wgpu::Buffer,
    pub bind_groups: HashMap<(&'static str, &'static str), wgpu::BindGroup>,
    /// (scan_blocks, add_offsets) bind groups per level.
    pub scan_groups: Vec<wgpu::BindGroup>,
    pub reorder_groups: Vec<ReorderGroup>,
    pub step_group: wgpu::BindGroup,
    pub diag_group: wgpu::BindGroup,
    /// The dispatch arguments as uploaded ([`Sizes::args`]).
    pub args_init: Vec<u32>,
}

/// The bind groups of the particle passes over the buffers `by_slot`, from each
/// entry point's reflection (the scan's and the reordering's are made apart).
fn particle_bind_groups(
    ctx: &GpuContext,
    pipes: &Pipelines,
    by_slot: &HashMap<u32, wgpu::Buffer>,
) -> Result<HashMap<(&'static str, &'static str), wgpu::BindGroup>, SolverError> {
    let device = &ctx.device;
    let mut bind_groups = HashMap::new();
    for (key, pipe) in &pipes.pipes {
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
    Ok(bind_groups)
}

impl Buffers {
    /// Allocate the table's buffers of `variant` for `sizes` (zero-filled) and
    /// build every bind group from the pipelines' reflection.
    pub fn create(
        ctx: &GpuContext,
        pipes: &Pipelines,
        variant: &Variant,
        sizes: Sizes,
        hash_strides: (u32, u32),
    ) -> Result<Buffers, SolverError> {
        let device = &ctx.device;
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let mut by_slot: HashMap<u32, wgpu::Buffer> = HashMap::new();
        for b in of_variant(variant) {
            let usage = match b.kind {
                Kind::Storage => storage,
                Kind::Uniform => wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                Kind::Indirect => storage | wgpu::BufferUsages::INDIRECT,
                Kind::Steps => storage | wgpu::BufferUsages::UNIFORM,
            };
            by_slot.insert(b.binding, mk(b.name, sizes.bytes(b), usage));
        }
        let scan_levels: Vec<wgpu::Buffer> = sizes
            .scan_levels
            .iter()
            .map(|len| mk("scan level", 4 * *len as u64, storage))
            .collect();
        let scan_total = mk("scan total", 16, storage);
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        let step_uniform = by_slot[&STEPS.binding].clone();
        let diag_uniform = mk("diagnostics step params", STEP_STRIDE, uniform);
        let step_binding = |b: &wgpu::Buffer| {
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("step"),
                layout: &pipes.step_bgl,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: b,
                        offset: 0,
                        size: wgpu::BufferSize::new(size_of::<StepParams>() as u64),
                    }),
                }],
            })
        };
        let step_group = step_binding(&step_uniform);
        let diag_group = step_binding(&diag_uniform);
        let bind_groups = particle_bind_groups(ctx, pipes, &by_slot)?;
        // Scan bind groups: level l scans data_l with sums data_{l+1}.
        let scan_pipe = pipes.get("scan", "scan_blocks")?;
        let mut datas: Vec<&wgpu::Buffer> = vec![&by_slot[&COUNTS.binding]];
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
        for array in of_variant(variant).filter(|b| b.reorder_words > 0) {
            let entry = match array.reorder_words {
                1 => "permute1",
                2 => "permute2",
                _ => "permute4",
            };
            let pipe = pipes.get("reorder", entry)?;
            let mut entries = Vec::new();
            for u in pipe.uses.iter().filter(|u| u.group == 0) {
                let key = match u.binding {
                    REORDER_ORDER => SORTED.binding,
                    REORDER_SRC => array.binding,
                    other => other,
                };
                entries.push(wgpu::BindGroupEntry {
                    binding: u.binding,
                    resource: by_slot[&key].as_entire_binding(),
                });
            }
            reorder_groups.push(ReorderGroup {
                binding: array.binding,
                entry,
                words: array.reorder_words,
                group: device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("reorder"),
                    layout: &pipe.bgl0,
                    entries: &entries,
                }),
            });
        }
        Ok(Buffers {
            args_init: sizes.args(),
            sizes,
            hash_strides,
            by_slot,
            _scan_levels: scan_levels,
            _scan_total: scan_total,
            step_uniform,
            diag_uniform,
            bind_groups,
            scan_groups,
            reorder_groups,
            step_group,
            diag_group,
        })
    }

    /// The buffer of table row `b` (present for the variant it was made for).
    pub fn get(&self, b: &BufferSpec) -> Result<&wgpu::Buffer, SolverError> {
        self.by_slot
            .get(&b.binding)
            .ok_or_else(|| SolverError::Gpu(format!("no buffer {}", b.name)))
    }

    /// Particle count.
    pub fn n(&self) -> usize {
        self.sizes.n
    }

    /// Replace the neighbour lists by lists of `slots` slots per particle (their
    /// contents are rebuilt: the caller marks them stale) and rebind them.
    pub fn grow_lists(
        &mut self,
        ctx: &GpuContext,
        pipes: &Pipelines,
        slots: usize,
    ) -> Result<(), SolverError> {
        self.sizes.list_slots = slots;
        let list = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(NLIST.name),
            size: self.sizes.bytes(&NLIST),
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::COPY_DST
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        self.by_slot.insert(NLIST.binding, list);
        self.bind_groups = particle_bind_groups(ctx, pipes, &self.by_slot)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests;
