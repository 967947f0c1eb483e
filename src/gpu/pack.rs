//! f64 ↔ f32 packing between the host's [`ParticleState`] and the GPU buffers:
//! the constants derived in f64 and uploaded once ([`params`], [`materials`],
//! [`strengths`]), the particle arrays as uploaded ([`pack_state`]: values with
//! their f64 → f32 residuals as compensation terms, MODEL.md 13), the state as
//! downloaded ([`unpack_state`]: value plus compensation in f64, back in the
//! original particle order), and the diagnostics partials added in f64
//! ([`diagnostics`]).

use super::buffers::{self, BufferSpec, Sizes};
use super::layout::{MaterialGpu, Params, PARTIAL_VEC4S};
use super::shaders::{self, Variant};
use super::strength_points::StrengthGpu;
use crate::state::{Diagnostics, Group, ParticleState, Scene, SolverError};
use std::collections::HashMap;

/// Host-side fields the GPU path does not evolve, kept for `download` (damage and
/// plastic strain: elastic scenes only; utss-damage scenes evolve them on the GPU).
pub struct HostCopy {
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

impl HostCopy {
    pub fn of(s: &ParticleState) -> HostCopy {
        HostCopy {
            x0: s.x0.clone(),
            group: s.group.clone(),
            material: s.material.clone(),
            mass: s.mass.clone(),
            damage: s.damage.clone(),
            plastic_strain: s.plastic_strain.clone(),
            strength_factor: s.strength_factor.clone(),
            modulus_factor: s.modulus_factor.clone(),
            surface: s.surface.clone(),
        }
    }
}

/// The scene constants (WGSL `Params`), derived in f64.
pub fn params(sc: &Scene, sizes: &Sizes, (hash_ky, hash_kz): (u32, u32)) -> Params {
    let h = sc.h;
    let num = &sc.numerics;
    Params {
        n: sizes.n as u32,
        table_mask: (sizes.table - 1) as u32,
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
        list_slots: sizes.list_slots as u32,
        list_radius2: (sc.kernel.support() * (1.0 + buffers::LIST_SKIN)).powi(2) as f32,
        half_skin2: (0.5 * buffers::LIST_SKIN * sc.kernel.support()).powi(2) as f32,
        _pad4: 0,
        _pad5: 0,
    }
}

/// The material constants (WGSL `Material`), derived in f64.
pub fn materials(sc: &Scene) -> Vec<MaterialGpu> {
    sc.materials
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
        .collect()
}

/// The per-material strength constants at w = 1 (utss-damage; scaled per
/// particle on the GPU).
pub fn strengths(sc: &Scene) -> Vec<StrengthGpu> {
    sc.materials
        .iter()
        .map(|m| StrengthGpu::of_material(m, 1.0))
        .collect()
}

fn f32x4(v: [f64; 3], w: f64) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}

fn bytes<T: bytemuck::Pod>(v: &[T]) -> Vec<u8> {
    bytemuck::cast_slice(v).to_vec()
}

/// The particle arrays of `s` as uploaded, by table row (those not listed start
/// at zero: acc, lgrad, the temporaries).
pub fn pack_state(
    s: &ParticleState,
    scene: &Scene,
    variant: &Variant,
) -> Result<Vec<(&'static BufferSpec, Vec<u8>)>, SolverError> {
    let n = s.len();
    let mats = &scene.materials;
    let mut out: Vec<(&'static BufferSpec, Vec<u8>)> = Vec::new();
    let x0m: Vec<[f32; 4]> = (0..n).map(|i| f32x4(s.x0[i], s.mass[i])).collect();
    out.push((&buffers::X0M, bytes(&x0m)));
    let u = |i: usize| {
        let (x, x0) = (s.x[i], s.x0[i]);
        [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]]
    };
    let disp: Vec<[f32; 4]> = (0..n).map(|i| f32x4(u(i), 0.0)).collect();
    // Compensation terms start as the f64 → f32 conversion residuals.
    let residual = |v: [f64; 4], hi: [f32; 4]| -> [f32; 4] {
        std::array::from_fn(|k| (v[k] - hi[k] as f64) as f32)
    };
    let disp_lo: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let d = u(i);
            residual([d[0], d[1], d[2], 0.0], disp[i])
        })
        .collect();
    out.push((&buffers::DISP, bytes(&disp)));
    out.push((&buffers::DISP_LO, bytes(&disp_lo)));
    out.push((&buffers::DISP_OLD, bytes(&disp)));
    let vel: Vec<[f32; 4]> = s.v.iter().map(|v| f32x4(*v, 0.0)).collect();
    out.push((&buffers::VEL, bytes(&vel)));
    let dens: Vec<[f32; 2]> = (0..n)
        .map(|i| {
            let r0 = mats
                .get(s.material[i] as usize)
                .map(|m| m.density as f32)
                .unwrap_or(s.rho[i] as f32);
            [r0, (s.rho[i] - r0 as f64) as f32]
        })
        .collect();
    out.push((&buffers::DENS, bytes(&dens)));
    let sa: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let d = s.dev_stress[i];
            f32x4([d[0], d[1], d[2]], s.mean_stress[i])
        })
        .collect();
    let sb: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let d = s.dev_stress[i];
            f32x4([d[3], d[4], d[5]], 0.0)
        })
        .collect();
    let sa_lo: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let d = s.dev_stress[i];
            residual([d[0], d[1], d[2], s.mean_stress[i]], sa[i])
        })
        .collect();
    let sb_lo: Vec<[f32; 4]> = (0..n)
        .map(|i| {
            let d = s.dev_stress[i];
            residual([d[3], d[4], d[5], 0.0], sb[i])
        })
        .collect();
    out.push((&buffers::STRESS_A, bytes(&sa)));
    out.push((&buffers::STRESS_B, bytes(&sb)));
    out.push((&buffers::STRESS_LO_A, bytes(&sa_lo)));
    out.push((&buffers::STRESS_LO_B, bytes(&sb_lo)));
    let mut bm = vec![[0f32; 4]; 3 * n];
    for i in 0..n {
        for r in 0..3 {
            bm[3 * i + r][r] = 1.0;
        }
    }
    out.push((&buffers::BMAT, bytes(&bm)));
    let e: Vec<f32> = s.energy.iter().map(|e| *e as f32).collect();
    out.push((&buffers::ENERGY, bytes(&e)));
    let region = scene.case.output.pressure_region;
    let geometry = &scene.case.geometry;
    let info: Vec<u32> = (0..n)
        .map(|i| {
            let flag = if variant.pressure_central && region.contains(geometry, &s.x0[i]) {
                shaders::PRESSURE_REGION_BIT
            } else {
                0
            };
            (s.group[i] as u32) | flag | (s.material[i] << 8)
        })
        .collect();
    out.push((&buffers::INFO, bytes(&info)));
    let surf: Vec<[f32; 4]> = s.surface.iter().map(|a| f32x4(*a, 0.0)).collect();
    out.push((&buffers::SURFACE, bytes(&surf)));
    let perm: Vec<u32> = (0..n as u32).collect();
    out.push((&buffers::PERM, bytes(&perm)));
    if variant.damage {
        let d: Vec<f32> = s.damage.iter().map(|d| *d as f32).collect();
        out.push((&buffers::DAMAGE, bytes(&d)));
        let ep: Vec<[f32; 2]> = s
            .plastic_strain
            .iter()
            .map(|e| {
                let hi = *e as f32;
                [hi, (*e - hi as f64) as f32]
            })
            .collect();
        out.push((&buffers::PLASTIC, bytes(&ep)));
        let w: Vec<f32> = s.strength_factor.iter().map(|w| *w as f32).collect();
        out.push((&buffers::STRENGTH_FACTOR, bytes(&w)));
    }
    if variant.moduli {
        if s.modulus_factor.len() != n {
            return Err(SolverError::Gpu(format!(
                "the state has {} modulus factors for {n} particles",
                s.modulus_factor.len()
            )));
        }
        let f: Vec<f32> = s.modulus_factor.iter().map(|f| *f as f32).collect();
        out.push((&buffers::MODULUS_FACTOR, bytes(&f)));
    }
    Ok(out)
}

/// The state from the downloaded arrays (`raw`: the bytes of each downloaded
/// table row by binding), in the original particle order.
pub fn unpack_state(
    raw: &HashMap<u32, Vec<u8>>,
    host: &HostCopy,
    n: usize,
    damage_on_gpu: bool,
) -> Result<ParticleState, SolverError> {
    fn read<'a>(raw: &'a HashMap<u32, Vec<u8>>, b: &BufferSpec) -> Result<&'a [u8], SolverError> {
        raw.get(&b.binding)
            .map(|v| v.as_slice())
            .ok_or_else(|| SolverError::Gpu(format!("{} was not read back", b.name)))
    }
    let get = |b: &BufferSpec| read(raw, b);
    // Position k on the GPU holds original particle perm[k]: invert.
    let perm: &[u32] = bytemuck::cast_slice(get(&buffers::PERM)?);
    let mut at = vec![0usize; n];
    for (k, &p) in perm[..n].iter().enumerate() {
        at[p as usize] = k;
    }
    // Value plus its compensation term, in f64.
    let join = |hi: &BufferSpec, lo: &BufferSpec| -> Result<Vec<[f64; 4]>, SolverError> {
        let hi: &[[f32; 4]] = bytemuck::cast_slice(get(hi)?);
        let lo: &[[f32; 4]] = bytemuck::cast_slice(get(lo)?);
        Ok(hi
            .iter()
            .zip(lo)
            .map(|(h, l)| std::array::from_fn(|k| h[k] as f64 + l[k] as f64))
            .collect())
    };
    let disp = join(&buffers::DISP, &buffers::DISP_LO)?;
    let sa = join(&buffers::STRESS_A, &buffers::STRESS_LO_A)?;
    let sb = join(&buffers::STRESS_B, &buffers::STRESS_LO_B)?;
    let vel: &[[f32; 4]] = bytemuck::cast_slice(get(&buffers::VEL)?);
    let dens: &[[f32; 2]] = bytemuck::cast_slice(get(&buffers::DENS)?);
    let en: &[f32] = bytemuck::cast_slice(get(&buffers::ENERGY)?);
    let v3 = |a: [f32; 4]| [a[0] as f64, a[1] as f64, a[2] as f64];
    let d3 = |a: [f64; 4]| [a[0], a[1], a[2]];
    let (damage, plastic_strain) = if damage_on_gpu {
        let d: &[f32] = bytemuck::cast_slice(get(&buffers::DAMAGE)?);
        let ep: &[[f32; 2]] = bytemuck::cast_slice(get(&buffers::PLASTIC)?);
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

/// The diagnostics from the per-workgroup partials (`shaders/diagnostics.wgsl`),
/// added in f64 (the signal speed: the largest).
pub fn diagnostics(f: &[f32]) -> Diagnostics {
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
    Diagnostics {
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
    }
}
