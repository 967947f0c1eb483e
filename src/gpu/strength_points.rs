//! The UTSS strength model on the GPU for arrays of homogeneous stress points (no
//! SPH): host twins of the WGSL structs of `shaders/shared/strength.wgsl` and
//! `shaders/strength_points.wgsl`, and two runners that the tests compare with the
//! CPU reference (`physics::strength::Strength::return_map`,
//! `physics::stress_update::update_particle`):
//! - [`run_return_map`]: the pressure cutoff and radial return of trial states;
//! - [`run_paths`]: strain paths, `update_particle` stepped under a constant
//!   velocity gradient (elastic trial, return, plane-stress ε̇_zz solve), in
//!   chunks of [`POINTS_STEPS_PER_DISPATCH`] steps per dispatch.
//!
//! Strength constants are derived on the host in f64 ([`StrengthGpu::from_strength`])
//! from the same [`Strength`] the CPU uses (`particle_strength(m, w)`).

use crate::case::Dimension;
use crate::gpu::context::read_buffers;
use crate::gpu::GpuContext;
use crate::physics::elastic::Elastic;
use crate::physics::strength::{Returned, Strength};
use crate::physics::tensor::{m3, Mat3};
use crate::state::{SolverError, Sym6};
use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

/// The shared model file.
pub const STRENGTH_WGSL: &str = include_str!("../../shaders/shared/strength.wgsl");
/// The test entry points.
pub const POINTS_WGSL: &str = include_str!("../../shaders/strength_points.wgsl");
/// Workgroup size of the entry points (`POINTS_WG` in the WGSL).
pub const POINTS_WG: u32 = 64;
/// Path steps per dispatch of `path_points`. llvmpipe (lavapipe) ends every loop of
/// an invocation once its loops have made 65535 iterations in all
/// (`LP_MAX_TGSI_LOOP_ITERATIONS`, one counter per SIMD vector, so the vector's
/// other lanes stop too); a plastic plane-stress step makes up to ~2000 (40 returns
/// of 30 bisection steps). Measured: 240 steps in one dispatch left all lanes of a
/// vector with a plastic plane-stress path unwritten from step 148 on. A pass of
/// an SPH run makes one step per invocation.
pub const POINTS_STEPS_PER_DISPATCH: u32 = 8;

/// The composed source of the test entry points: strength.wgsl + strength_points.wgsl.
pub fn points_source() -> String {
    format!("{STRENGTH_WGSL}\n{POINTS_WGSL}")
}

/// WGSL `Strength` (shaders/shared/strength.wgsl), derived in f64 on the host.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct StrengthGpu {
    pub sigma_c: f32,
    /// pT = σt / 3.
    pub p_t: f32,
    pub b: f32,
    pub rtc: f32,
    /// rtc · sin 60°.
    pub rt_sin60: f32,
    /// θb = atan((2/rtc − 1)/√3).
    pub theta_b: f32,
    pub a: f32,
    pub n: f32,
    pub bf: f32,
    pub m: f32,
    pub d1: f32,
    pub d2: f32,
    /// 1: explicit damage update; 0: implicit.
    pub explicit_update: f32,
    /// 1/τc of the damage-rate limit; 0: none.
    pub inv_rate_time: f32,
    /// Largest ΔD of one return (2: no limit; the shader sets Δt/τc per step).
    pub damage_cap: f32,
    /// εtf of the tension softening (`material.tensile_failure`); 0: the cutoff.
    pub tensile_fracture_strain: f32,
    /// 1: the damage-rate limit only on a tensile major principal stress.
    pub rate_tension_only: f32,
}

impl StrengthGpu {
    /// The constants of material `m` with strength factor `w`, through the CPU's own
    /// `particle_strength` (f64), so both paths start from the same numbers. With
    /// `w = 1` this is the per-material entry that `utss_scaled` scales on the GPU.
    pub fn of_material(m: &crate::case::MaterialProperties, w: f64) -> StrengthGpu {
        StrengthGpu::from_strength(&crate::physics::strength::particle_strength(m, w))
    }

    /// From the CPU's strength constants (σc, σt already scaled by the particle's
    /// strength factor, as `physics::strength::particle_strength`).
    pub fn from_strength(s: &Strength) -> StrengthGpu {
        StrengthGpu {
            sigma_c: s.sigma_c as f32,
            p_t: s.p_t() as f32,
            b: s.b as f32,
            rtc: s.rtc as f32,
            rt_sin60: (s.rtc * (std::f64::consts::FRAC_PI_3).sin()) as f32,
            theta_b: ((2.0 / s.rtc - 1.0) / 3f64.sqrt()).atan() as f32,
            a: s.a as f32,
            n: s.n as f32,
            bf: s.bf as f32,
            m: s.m as f32,
            d1: s.d1 as f32,
            d2: s.d2 as f32,
            explicit_update: if s.explicit { 1.0 } else { 0.0 },
            inv_rate_time: if s.damage_rate_time > 0.0 {
                (1.0 / s.damage_rate_time) as f32
            } else {
                0.0
            },
            damage_cap: s.damage_cap.min(2.0) as f32,
            tensile_fracture_strain: s.tensile_fracture_strain as f32,
            rate_tension_only: if s.rate_tension_only { 1.0 } else { 0.0 },
        }
    }
}

/// WGSL `PointsSetup`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct PointsSetup {
    pub n: u32,
    /// Steps of a path (the out stride).
    pub steps: u32,
    /// path_points: the first step of this dispatch and how many it runs.
    pub first: u32,
    pub count: u32,
}

/// WGSL `PointGpu`: a = (Sxx, Syy, Szz, σm), b = (Sxy, Syz, Szx, D),
/// c = (G, K, λ, Δt), l0..l2 = rows of L, flags = (plane stress, plane strain,
/// rotation, 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct PointGpu {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
    pub l0: [f32; 4],
    pub l1: [f32; 4],
    pub l2: [f32; 4],
    pub flags: [u32; 4],
}

/// WGSL `PointOut`: a = (Sxx, Syy, Szz, σm), b = (Sxy, Syz, Szx, D),
/// c = (Δεp, failed, θ, 0).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct PointOut {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
}

/// (struct name in WGSL, size of the Rust twin, (field, Rust offset) list), for the
/// layout test against naga (as `gpu::layout::host_layouts`).
pub fn host_layouts() -> Vec<crate::gpu::layout::HostLayout> {
    use std::mem::{offset_of, size_of};
    vec![
        (
            "Strength",
            size_of::<StrengthGpu>(),
            vec![
                ("sigma_c", offset_of!(StrengthGpu, sigma_c)),
                ("p_t", offset_of!(StrengthGpu, p_t)),
                ("b", offset_of!(StrengthGpu, b)),
                ("rtc", offset_of!(StrengthGpu, rtc)),
                ("rt_sin60", offset_of!(StrengthGpu, rt_sin60)),
                ("theta_b", offset_of!(StrengthGpu, theta_b)),
                ("a", offset_of!(StrengthGpu, a)),
                ("n", offset_of!(StrengthGpu, n)),
                ("bf", offset_of!(StrengthGpu, bf)),
                ("m", offset_of!(StrengthGpu, m)),
                ("d1", offset_of!(StrengthGpu, d1)),
                ("d2", offset_of!(StrengthGpu, d2)),
                ("explicit_update", offset_of!(StrengthGpu, explicit_update)),
                ("inv_rate_time", offset_of!(StrengthGpu, inv_rate_time)),
                ("damage_cap", offset_of!(StrengthGpu, damage_cap)),
                (
                    "tensile_fracture_strain",
                    offset_of!(StrengthGpu, tensile_fracture_strain),
                ),
                (
                    "rate_tension_only",
                    offset_of!(StrengthGpu, rate_tension_only),
                ),
            ],
        ),
        (
            "PointsSetup",
            size_of::<PointsSetup>(),
            vec![
                ("n", offset_of!(PointsSetup, n)),
                ("steps", offset_of!(PointsSetup, steps)),
                ("first", offset_of!(PointsSetup, first)),
                ("count", offset_of!(PointsSetup, count)),
            ],
        ),
        (
            "PointGpu",
            size_of::<PointGpu>(),
            vec![
                ("a", offset_of!(PointGpu, a)),
                ("b", offset_of!(PointGpu, b)),
                ("c", offset_of!(PointGpu, c)),
                ("l0", offset_of!(PointGpu, l0)),
                ("l1", offset_of!(PointGpu, l1)),
                ("l2", offset_of!(PointGpu, l2)),
                ("flags", offset_of!(PointGpu, flags)),
            ],
        ),
        (
            "PointOut",
            size_of::<PointOut>(),
            vec![
                ("a", offset_of!(PointOut, a)),
                ("b", offset_of!(PointOut, b)),
                ("c", offset_of!(PointOut, c)),
            ],
        ),
    ]
}

/// One trial state for the return.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StressPoint {
    pub mean: f64,
    pub dev: Sym6,
    pub damage: f64,
    /// Bulk modulus K, Pa (the tension softening's `K Δεv`).
    pub bulk: f64,
    /// Shear modulus G, Pa.
    pub shear: f64,
    pub strength: Strength,
}

/// A strain path of one homogeneous particle: `steps` calls of `update_particle`
/// with a constant velocity gradient `l` and step `dt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrainPath {
    pub dimension: Dimension,
    pub rotation: bool,
    pub elastic: Elastic,
    pub strength: Strength,
    pub mean: f64,
    pub dev: Sym6,
    pub damage: f64,
    pub l: Mat3,
    pub dt: f64,
}

impl StrainPath {
    /// The CPU reference of one step of the path from `(mean, dev, damage)`:
    /// `physics::stress_update::update_particle` (f64).
    pub fn cpu_step(&self, mean: f64, dev: &Sym6, damage: f64) -> Returned {
        crate::physics::stress_update::update_particle(
            self.dimension,
            self.elastic,
            Some(&self.strength),
            mean,
            dev,
            damage,
            &m3(&self.l),
            self.dt,
            self.rotation,
        )
    }

    /// The CPU reference of the whole path: `steps` of [`StrainPath::cpu_step`]
    /// from the path's start.
    pub fn cpu_path(&self, steps: u32) -> Vec<Returned> {
        let (mut mean, mut dev, mut damage) = (self.mean, self.dev, self.damage);
        (0..steps)
            .map(|_| {
                let r = self.cpu_step(mean, &dev, damage);
                (mean, dev, damage) = (r.mean, r.dev, r.damage);
                r
            })
            .collect()
    }

    /// How far the CPU's step from `(mean, dev, damage)` moves, by `diff`, when
    /// one component of σm or S moves by one f32 ulp (2^-24 relative): what an
    /// f32 state cannot resolve.
    pub fn one_ulp_spread(
        &self,
        mean: f64,
        dev: &Sym6,
        damage: f64,
        diff: impl Fn(&Returned, &Returned) -> f64,
    ) -> f64 {
        let base = self.cpu_step(mean, dev, damage);
        let mut spread = 0.0f64;
        for comp in 0..7 {
            for sign in [-1.0, 1.0] {
                let bump = |x: f64| x + sign * x.abs() * 2f64.powi(-24);
                let (mut m1, mut d1) = (mean, *dev);
                if comp == 6 {
                    m1 = bump(m1);
                } else {
                    d1[comp] = bump(d1[comp]);
                }
                spread = spread.max(diff(&self.cpu_step(m1, &d1, damage), &base));
            }
        }
        spread
    }
}

/// A GPU result with its diagnostics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GpuReturned {
    pub returned: Returned,
    /// The pressure cutoff failed the particle.
    pub failed: bool,
    /// The GPU's Lode angle of the input trial state (return) or of the result
    /// (paths), rad.
    pub theta: f64,
}

fn f4(v: [f64; 4]) -> [f32; 4] {
    v.map(|x| x as f32)
}

fn point_gpu(
    mean: f64,
    dev: &Sym6,
    damage: f64,
    el: Elastic,
    l: &Mat3,
    dt: f64,
    flags: [u32; 4],
) -> PointGpu {
    let row = |r: [f64; 3]| f4([r[0], r[1], r[2], 0.0]);
    PointGpu {
        a: f4([dev[0], dev[1], dev[2], mean]),
        b: f4([dev[3], dev[4], dev[5], damage]),
        c: f4([el.shear, el.bulk, el.lambda(), dt]),
        l0: row(l[0]),
        l1: row(l[1]),
        l2: row(l[2]),
        flags,
    }
}

fn unpack(o: &PointOut) -> GpuReturned {
    let d = |x: f32| x as f64;
    GpuReturned {
        returned: Returned {
            mean: d(o.a[3]),
            dev: [
                d(o.a[0]),
                d(o.a[1]),
                d(o.a[2]),
                d(o.b[0]),
                d(o.b[1]),
                d(o.b[2]),
            ],
            damage: d(o.b[3]),
            plastic_increment: d(o.c[0]),
            failed: o.c[1] != 0.0,
        },
        failed: o.c[1] != 0.0,
        theta: d(o.c[2]),
    }
}

/// The f32 input the GPU actually sees for a point, back in f64 (so that a CPU
/// reference can be evaluated on the same rounded numbers).
pub fn rounded(p: &StressPoint) -> StressPoint {
    let r = |x: f64| x as f32 as f64;
    StressPoint {
        mean: r(p.mean),
        dev: p.dev.map(r),
        damage: r(p.damage),
        bulk: r(p.bulk),
        shear: r(p.shear),
        strength: p.strength,
    }
}

/// Run `entry` over `points` (one invocation each), `steps` outputs per point.
fn dispatch(
    ctx: &GpuContext,
    entry: &str,
    points: &[PointGpu],
    strengths: &[StrengthGpu],
    steps: u32,
) -> Result<Vec<PointOut>, SolverError> {
    let n = points.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    let groups = (n as u32).div_ceil(POINTS_WG);
    if groups > ctx.limits.max_compute_workgroups_per_dimension {
        return Err(SolverError::Limits(format!(
            "{n} stress points need {groups} workgroups, the adapter allows {}",
            ctx.limits.max_compute_workgroups_per_dimension
        )));
    }
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let src = points_source();
    crate::gpu::shaders::validate(&src)
        .map_err(|e| SolverError::Gpu(format!("strength_points does not validate: {e}")))?;
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("strength_points"),
        source: wgpu::ShaderSource::Wgsl(src.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry),
        layout: None,
        module: &module,
        entry_point: Some(entry),
        compilation_options: Default::default(),
        cache: None,
    });
    let usage = wgpu::BufferUsages::STORAGE;
    let point_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("points"),
        contents: bytemuck::cast_slice(points),
        usage,
    });
    let strength_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("strengths"),
        contents: bytemuck::cast_slice(strengths),
        usage,
    });
    let out_size = (n * steps.max(1) as usize * std::mem::size_of::<PointOut>()) as u64;
    let out_buf = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("points out"),
        size: out_size,
        usage: usage | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bgl = pipeline.get_bind_group_layout(0);
    let mut enc = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("strength points"),
    });
    // One compute pass per chunk of steps (path_points; return_points: one).
    let chunk = if entry == "path_points" {
        POINTS_STEPS_PER_DISPATCH
    } else {
        steps.max(1)
    };
    let mut first = 0;
    while first < steps.max(1) {
        let setup = PointsSetup {
            n: n as u32,
            steps,
            first,
            count: chunk,
        };
        let setup_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("points setup"),
            contents: bytemuck::bytes_of(&setup),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("strength points"),
            layout: &bgl,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: setup_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: point_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: strength_buf.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: out_buf.as_entire_binding(),
                },
            ],
        });
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(entry),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
        drop(pass);
        first += chunk;
    }
    ctx.queue.submit([enc.finish()]);
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(SolverError::Gpu(format!("strength points ({entry}): {e}")));
    }
    let bytes = read_buffers(ctx, &[(&out_buf, out_size)])?;
    Ok(bytemuck::pod_collect_to_vec(&bytes[0]))
}

/// The pressure cutoff and radial return (`Strength::return_map`) of each trial
/// state on the GPU (f32, `UTSS_RETURN_ITERATIONS` bisection steps).
pub fn run_return_map(
    ctx: &GpuContext,
    points: &[StressPoint],
) -> Result<Vec<GpuReturned>, SolverError> {
    let el = |k: f64, g: f64| Elastic { bulk: k, shear: g };
    let pts: Vec<PointGpu> = points
        .iter()
        .map(|p| {
            point_gpu(
                p.mean,
                &p.dev,
                p.damage,
                el(p.bulk, p.shear),
                &[[0.0; 3]; 3],
                0.0,
                [0; 4],
            )
        })
        .collect();
    let sts: Vec<StrengthGpu> = points
        .iter()
        .map(|p| StrengthGpu::from_strength(&p.strength))
        .collect();
    Ok(dispatch(ctx, "return_points", &pts, &sts, 1)?
        .iter()
        .map(unpack)
        .collect())
}

/// `steps` steps of `update_particle` along each path on the GPU; result `[path][step]`
/// is the state after step `step + 1`.
pub fn run_paths(
    ctx: &GpuContext,
    paths: &[StrainPath],
    steps: u32,
) -> Result<Vec<Vec<GpuReturned>>, SolverError> {
    if steps == 0 {
        return Ok(vec![Vec::new(); paths.len()]);
    }
    let pts: Vec<PointGpu> = paths
        .iter()
        .map(|p| {
            let flags = [
                (p.dimension == Dimension::PlaneStress) as u32,
                (p.dimension == Dimension::PlaneStrain) as u32,
                p.rotation as u32,
                0,
            ];
            point_gpu(p.mean, &p.dev, p.damage, p.elastic, &p.l, p.dt, flags)
        })
        .collect();
    let sts: Vec<StrengthGpu> = paths
        .iter()
        .map(|p| StrengthGpu::from_strength(&p.strength))
        .collect();
    let out = dispatch(ctx, "path_points", &pts, &sts, steps)?;
    Ok(out
        .chunks(steps as usize)
        .map(|c| c.iter().map(unpack).collect())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The composed test shader parses and validates with naga (no GPU needed).
    #[test]
    fn points_shader_validates() {
        let src = points_source();
        if let Err(e) = crate::gpu::shaders::validate(&src) {
            panic!("strength_points does not validate:\n{e}");
        }
    }
}
