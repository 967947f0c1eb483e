// Shared structs and particle bindings of every physics pass.
// Host twins: src/gpu/layout.rs (`Params`, `StepParams`, `MaterialGpu`); the test
// tests/gpu_layout.rs checks that the sizes and offsets agree.
//
// The composer (src/gpu/shaders.rs) prepends the scene's specialisation constants:
// DIMS, PLANE_STRESS, PLANE_STRAIN, CORRECTION, ENERGY, ROTATION, CONFINED,
// LATERAL_FIXED, SMOOTH (u_old kept), ARTIFICIAL_STRESS, PRESSURE_CENTRAL, LOAD_AXIS, WG.

/// Scene constants, derived on the host in f64 and uploaded once (Rust: `Params`).
struct Params {
    n: u32,
    table_mask: u32,
    n_materials: u32,
    _pad0: u32,
    h: f32,
    inv_h: f32,
    support2: f32,
    inv_cell: f32,
    kernel_alpha: f32,
    eta2: f32,
    av_alpha: f32,
    av_beta: f32,
    min_eigenvalue: f32,
    smoothing: f32,
    w0: f32,
    /// 1.0, read at run time so the compiler cannot fold the compensated sums.
    one: f32,
    /// Slot strides of the cell hash along y and z (powers of two).
    hash_ky: u32,
    hash_kz: u32,
    /// Guard limits (run.limits): max speed², m²/s², and the range of ρ/ρ0.
    max_speed2: f32,
    density_lo: f32,
    density_hi: f32,
    /// Artificial stress ε and 1/W(Δp) (ARTIFICIAL_STRESS; src/physics/artificial_stress.rs).
    art_eps: f32,
    art_inv_w_dx: f32,
    /// Slots per particle of the neighbour lists (shared/neighbour_list.wgsl).
    list_slots: u32,
    /// (2h + s)², the lists' radius², and (s/2)², the displacement since the
    /// last build that makes them stale (s: the skin, src/gpu/buffers.rs).
    list_radius2: f32,
    half_skin2: f32,
    _pad4: u32,
    _pad5: u32,
}

/// Per-step values of the driver's `StepControl` (Rust: `StepParams`), one per
/// 256-byte slot of a uniform buffer bound with a dynamic offset.
struct StepParams {
    /// Δt, s; negative: a step beyond the end time (the device clock's mark,
    /// clock.wgsl), which neighbours.wgsl `plan` stops the submission before.
    dt: f32,
    boundary_speed: f32,
    confinement: f32,
    /// Step number within its submission, from 1 (the guard records it; 0 is
    /// the diagnostics slot, with which the guard checks the starting state).
    step: u32,
}

/// Material constants (Rust: `MaterialGpu`).
struct Material {
    density: f32,
    bulk: f32,
    shear: f32,
    sound_speed: f32,
    lambda: f32,
    inv_2bulk: f32,
    inv_4shear: f32,
    _pad: f32,
}

const GROUP_SPECIMEN: u32 = 0u;
const GROUP_TOP: u32 = 1u;
const GROUP_BOTTOM: u32 = 2u;

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> materials: array<Material>;
/// Reference position x0 (xyz) and mass (w).
@group(0) @binding(2) var<storage, read> x0m: array<vec4<f32>>;
/// Displacement u = x - x0 (xyz) (MODEL.md 13: position kept relative).
@group(0) @binding(3) var<storage, read_write> disp: array<vec4<f32>>;
/// Displacement at the start of the step (the positions of the neighbour lists).
@group(0) @binding(4) var<storage, read_write> disp_old: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> vel: array<vec4<f32>>;
/// Density as (ρ_ref, δρ): ρ = ρ_ref + δρ (MODEL.md 13).
@group(0) @binding(6) var<storage, read_write> dens: array<vec2<f32>>;
/// (S_xx, S_yy, S_zz, σm).
@group(0) @binding(7) var<storage, read_write> stress_a: array<vec4<f32>>;
/// (S_xy, S_yz, S_zx, 0).
@group(0) @binding(8) var<storage, read_write> stress_b: array<vec4<f32>>;
/// Acceleration (xyz) and energy rate (w).
@group(0) @binding(9) var<storage, read_write> acc: array<vec4<f32>>;
/// Correction matrix B rows, 3 per particle.
@group(0) @binding(10) var<storage, read_write> bmat: array<vec4<f32>>;
/// Velocity gradient L rows, 3 per particle; row 0's w carries dρ/dt.
@group(0) @binding(11) var<storage, read_write> lgrad: array<vec4<f32>>;
@group(0) @binding(12) var<storage, read_write> energy: array<f32>;
/// Group (bits 0-7) and material index (bits 8-31).
@group(0) @binding(13) var<storage, read> info: array<u32>;
/// Outward area vector of a confined surface particle (xyz).
@group(0) @binding(14) var<storage, read> surface: array<vec4<f32>>;
@group(0) @binding(20) var<storage, read_write> tmp_vel: array<vec4<f32>>;
@group(0) @binding(21) var<storage, read_write> tmp_dens: array<f32>;
@group(0) @binding(22) var<storage, read_write> tmp_energy: array<f32>;
/// Compensation terms (Kahan) of the accumulated displacement and stresses: the
/// low-order bits each f32 update rounds away, carried into the next update, so
/// that increments far below one ulp of the value still add up (MODEL.md 13).
@group(0) @binding(23) var<storage, read_write> disp_lo: array<vec4<f32>>;
@group(0) @binding(24) var<storage, read_write> stress_lo_a: array<vec4<f32>>;
@group(0) @binding(25) var<storage, read_write> stress_lo_b: array<vec4<f32>>;

/// value + increment with Kahan compensation `lo`.
struct Compensated {
    hi: vec4<f32>,
    lo: vec4<f32>,
}

/// (The `P.one` factor keeps a value-changing optimiser, which may treat
/// (hi + y) − hi as y, from cancelling the compensation.)
fn compensated_add(hi: vec4<f32>, lo: vec4<f32>, inc: vec4<f32>) -> Compensated {
    let y = inc + lo;
    let t = hi + y;
    return Compensated(t, y - (t - hi * P.one));
}

@group(1) @binding(0) var<uniform> S: StepParams;

// info[i]: group in bits 0-6, the pressure-region flag in bit 7
// (PRESSURE_REGION_BIT in src/gpu/shaders.rs), material from bit 8.
fn group_of(i: u32) -> u32 {
    return info[i] & 0x7fu;
}

/// Whether particle i counts in the mean pressure (output.pressure_region).
fn in_pressure_region(i: u32) -> bool {
    return !PRESSURE_CENTRAL || (info[i] & 0x80u) != 0u;
}

fn material_of(i: u32) -> u32 {
    return info[i] >> 8u;
}

fn rho_of(i: u32) -> f32 {
    let d = dens[i];
    return d.x + d.y;
}

/// Thread index of a 1-D range dispatched as a 2-D grid of workgroups (so that
/// more than 65535 workgroups fit).
fn linear_id(gid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return gid.x + gid.y * nwg.x * WG;
}
