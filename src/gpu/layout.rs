//! Host twins of the WGSL structs in `shaders/shared/params.wgsl`: `#[repr(C)]`
//! bytemuck `Pod` types with explicit padding (no vec3). `tests/gpu_layout.rs`
//! checks their sizes and field offsets against naga's layouter.

use bytemuck::{Pod, Zeroable};

/// Scene constants (WGSL `Params`), derived on the host in f64 and uploaded once.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct Params {
    /// Particle count.
    pub n: u32,
    /// Hash-table slots minus one (the slot count is a power of two).
    pub table_mask: u32,
    pub n_materials: u32,
    pub _pad0: u32,
    /// Smoothing length h, m.
    pub h: f32,
    pub inv_h: f32,
    /// (2h)², m².
    pub support2: f32,
    /// 1 / cell size, cell size = 2h.
    pub inv_cell: f32,
    /// Kernel normalisation αD (MODEL.md 1).
    pub kernel_alpha: f32,
    /// η² = (av_eta h)² of the viscosity.
    pub eta2: f32,
    pub av_alpha: f32,
    pub av_beta: f32,
    /// Correction guard: smallest eigenvalue of M allowed (MODEL.md 3a).
    pub min_eigenvalue: f32,
    /// Conservative smoothing coefficient α_cs.
    pub smoothing: f32,
    /// W(0) of the kernel (Shepard's self term).
    pub w0: f32,
    /// 1.0 (keeps the compensated sums from being folded by the compiler).
    pub one: f32,
    /// Slot strides of the cell hash along y and z (powers of two).
    pub hash_ky: u32,
    pub hash_kz: u32,
    /// Guard limits (`run.limits`, `shaders/guard.wgsl`): max speed², m²/s², and
    /// the range of ρ/ρ0.
    pub max_speed2: f32,
    pub density_lo: f32,
    pub density_hi: f32,
    /// Artificial stress ε and `1/W(Δp)` (`Scene::artificial_stress`; 0 when off).
    pub art_eps: f32,
    pub art_inv_w_dx: f32,
    /// Slots per particle of the neighbour lists (`Sizes::list_slots`).
    pub list_slots: u32,
    /// (2h + s)², the lists' radius², m², with the skin s = `LIST_SKIN` · 2h.
    pub list_radius2: f32,
    /// (s/2)², m²: a particle displaced more than s/2 since the build makes the
    /// lists stale.
    pub half_skin2: f32,
    pub _pad4: u32,
    pub _pad5: u32,
}

/// One step's values of the driver's `StepControl` (WGSL `StepParams`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct StepParams {
    /// Δt, s; negative: a step beyond the end time, which stops the
    /// submission before it (the device clock's mark, `shaders/clock.wgsl`).
    pub dt: f32,
    pub boundary_speed: f32,
    pub confinement: f32,
    /// Step number within its submission, from 1 (the guard records it; 0 is
    /// the diagnostics slot, with which the guard checks the starting state).
    pub step: u32,
}

/// The device clock's state (WGSL `ClockHeader`, `shaders/clock.wgsl`): the
/// host writes all of it at the start of each `advance_clocked` call (and
/// `cursor`, `len` before each submission), the clock advances it. Times are
/// double-single pairs (hi + lo) of the host's f64 values.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct ClockHeader {
    pub t_hi: f32,
    pub t_lo: f32,
    /// Time left to the end time, s.
    pub left_hi: f32,
    pub left_lo: f32,
    /// Δt in force, s.
    pub dt: f32,
    /// Steps since the last Δt update, mod `dt_every`.
    pub phase: u32,
    pub dt_every: u32,
    /// 1: the adaptive Δt rule; 0: a fixed Δt.
    pub adaptive: u32,
    pub cfl: f32,
    pub at_rest_dt: f32,
    pub min_dt: f32,
    /// Signed boundary speed at the end of the ramp, m/s.
    pub v0: f32,
    pub ramp_time: f32,
    /// Confining traction at the end of the ramp, Pa.
    pub confinement: f32,
    /// Next step slot of the submission; steps of the submission.
    pub cursor: u32,
    pub len: u32,
    /// 1.0 (keeps the compensated additions from being folded by the compiler).
    pub one: f32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// Byte offset of `ClockHeader::cursor` (then `len`), which the host rewrites
/// before each submission.
pub const CLOCK_CURSOR: u64 = std::mem::offset_of!(ClockHeader, cursor) as u64;

/// Material constants (WGSL `Material`), derived on the host in f64.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct MaterialGpu {
    pub density: f32,
    pub bulk: f32,
    pub shear: f32,
    pub sound_speed: f32,
    /// Lamé's λ = K − 2G/3.
    pub lambda: f32,
    /// 1/(2K) of the strain energy.
    pub inv_2bulk: f32,
    /// 1/(4G) of the strain energy.
    pub inv_4shear: f32,
    pub _pad: f32,
}

/// Byte stride between per-step slots of the step uniform buffer (the
/// `min_uniform_buffer_offset_alignment` of every adapter is at most 256).
pub const STEP_STRIDE: u64 = 256;

/// Floats per workgroup partial of the diagnostics reduction (5 vec4).
pub const PARTIAL_VEC4S: usize = 5;

/// (struct name in WGSL, size of the Rust twin, (field, Rust offset) list).
pub type HostLayout = (&'static str, usize, Vec<(&'static str, usize)>);

/// (field name, byte offset) of each named field of a `#[repr(C)]` struct.
macro_rules! offsets {
    ($t:ty; $($f:ident),* $(,)?) => {
        vec![$((stringify!($f), std::mem::offset_of!($t, $f))),*]
    };
}

/// The device clock's header layout (`shaders/clock.wgsl`), for the layout test.
pub fn clock_layout() -> HostLayout {
    (
        "ClockHeader",
        std::mem::size_of::<ClockHeader>(),
        offsets!(ClockHeader; t_hi, t_lo, left_hi, left_lo, dt, phase, dt_every, adaptive,
            cfl, at_rest_dt, min_dt, v0, ramp_time, confinement, cursor, len, one,
            _pad0, _pad1, _pad2),
    )
}

/// The host structs' layouts, for the layout test.
pub fn host_layouts() -> Vec<HostLayout> {
    use std::mem::{offset_of, size_of};
    vec![
        (
            "Params",
            size_of::<Params>(),
            vec![
                ("n", offset_of!(Params, n)),
                ("table_mask", offset_of!(Params, table_mask)),
                ("n_materials", offset_of!(Params, n_materials)),
                ("_pad0", offset_of!(Params, _pad0)),
                ("h", offset_of!(Params, h)),
                ("inv_h", offset_of!(Params, inv_h)),
                ("support2", offset_of!(Params, support2)),
                ("inv_cell", offset_of!(Params, inv_cell)),
                ("kernel_alpha", offset_of!(Params, kernel_alpha)),
                ("eta2", offset_of!(Params, eta2)),
                ("av_alpha", offset_of!(Params, av_alpha)),
                ("av_beta", offset_of!(Params, av_beta)),
                ("min_eigenvalue", offset_of!(Params, min_eigenvalue)),
                ("smoothing", offset_of!(Params, smoothing)),
                ("w0", offset_of!(Params, w0)),
                ("one", offset_of!(Params, one)),
                ("hash_ky", offset_of!(Params, hash_ky)),
                ("hash_kz", offset_of!(Params, hash_kz)),
                ("max_speed2", offset_of!(Params, max_speed2)),
                ("density_lo", offset_of!(Params, density_lo)),
                ("density_hi", offset_of!(Params, density_hi)),
                ("art_eps", offset_of!(Params, art_eps)),
                ("art_inv_w_dx", offset_of!(Params, art_inv_w_dx)),
                ("list_slots", offset_of!(Params, list_slots)),
                ("list_radius2", offset_of!(Params, list_radius2)),
                ("half_skin2", offset_of!(Params, half_skin2)),
                ("_pad4", offset_of!(Params, _pad4)),
                ("_pad5", offset_of!(Params, _pad5)),
            ],
        ),
        (
            "StepParams",
            size_of::<StepParams>(),
            vec![
                ("dt", offset_of!(StepParams, dt)),
                ("boundary_speed", offset_of!(StepParams, boundary_speed)),
                ("confinement", offset_of!(StepParams, confinement)),
                ("step", offset_of!(StepParams, step)),
            ],
        ),
        (
            "Material",
            size_of::<MaterialGpu>(),
            vec![
                ("density", offset_of!(MaterialGpu, density)),
                ("bulk", offset_of!(MaterialGpu, bulk)),
                ("shear", offset_of!(MaterialGpu, shear)),
                ("sound_speed", offset_of!(MaterialGpu, sound_speed)),
                ("lambda", offset_of!(MaterialGpu, lambda)),
                ("inv_2bulk", offset_of!(MaterialGpu, inv_2bulk)),
                ("inv_4shear", offset_of!(MaterialGpu, inv_4shear)),
                ("_pad", offset_of!(MaterialGpu, _pad)),
            ],
        ),
    ]
}
