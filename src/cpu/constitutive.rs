//! The constitutive pass (MODEL.md 4-5): every particle's `(σm, S, D)` stepped
//! by [`update_particle`] (`physics::stress_update`) with its velocity gradient,
//! moduli and strength.
//!
//! Platen particles' stress is not evolved here: `boundary_stress` sets it.
//! Loaded-arc particles of a diametral (Brazilian) scene stay elastic: they act as
//! the loading jaws. **[choice]** Measured on the 50 mm disc at dx = 0.8 mm and
//! 10 /s: with damage in the arc particles, the arcs' edges failed in tension
//! first and the force dropped at 2P/(πDt) = 5.7 MPa with no damage inside 0.8 R;
//! with elastic arcs the disc splits along the loaded diameter at 8.9 MPa.

use crate::physics::elastic::Elastic;
use crate::physics::strength::particle_strength;
use crate::physics::stress_update::update_particle;
use crate::physics::tensor::{m3, Mat3};
use crate::state::{ParticleState, Scene};
use rayon::prelude::*;

pub fn constitutive(scene: &Scene, s: &mut ParticleState, l: &[Mat3], dt: f64) {
    let damage_model = scene.damage;
    let dim = scene.dimension;
    let rotation = scene.numerics.rotation;
    let platens = scene.platens;
    let mats: Vec<Elastic> = scene.materials.iter().map(Elastic::of).collect();
    let (material, group, w) = (&s.material, &s.group, &s.strength_factor);
    let mf = &s.modulus_factor;
    s.mean_stress
        .par_iter_mut()
        .zip(s.dev_stress.par_iter_mut())
        .zip(s.damage.par_iter_mut().zip(s.plastic_strain.par_iter_mut()))
        .enumerate()
        .for_each(|(i, ((m, dev), (dmg, ep)))| {
            if platens && group[i].is_prescribed() {
                return;
            }
            let k = material[i] as usize;
            let strength = (damage_model && !group[i].is_prescribed())
                .then(|| particle_strength(&scene.materials[k], w[i]));
            let f = scene.modulus_factor(mf, i);
            let r = update_particle(
                dim,
                mats[k].scaled(f),
                strength.as_ref(),
                *m,
                dev,
                *dmg,
                &m3(&l[i]),
                dt,
                rotation,
            );
            *m = r.mean;
            *dev = r.dev;
            *dmg = r.damage;
            *ep += r.plastic_increment;
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::{Dimension, MaterialPreset, MaterialProperties};
    use glam::DMat3;

    /// Plane-stress compression paths of a stress point through yield and
    /// softening (ε̇_yy imposed, ε̇_xx = -0.2 ε̇_yy; granite Table 3-2 but with
    /// D1 = 1.5e-3 so that softening is gradual: with the Table's D1 the softening
    /// modulus σc (σi* − σf*)/εpf ≈ 1.4e11 Pa exceeds 3G and a yielding point
    /// fails in one step, which leaves nothing to test): after every
    /// step σ_zz is zero to the solve's tolerance 1e-6 σc wherever the solve finds
    /// a bracket, no compressed particle (σm < 0 before the step) is failed by the
    /// tensile cutoff, and the points do yield and damage.
    #[test]
    fn plane_stress_paths_keep_szz_zero() {
        let mut c = MaterialPreset::Granite.constants();
        c.damage_d1 = Some(1.5e-3);
        let props = MaterialProperties::from_constants(&c);
        let mat = Elastic::of(&props);
        for w in [1.0, 0.6] {
            let st = particle_strength(&props, w);
            let tol = 1e-6 * st.sigma_c;
            let rate = 10.0;
            let l = DMat3::from_diagonal(glam::DVec3::new(0.2 * rate, -rate, 0.0));
            let dt = 2e-8;
            let (mut m, mut s, mut d) = (0.0, [0.0; 6], 0.0);
            let (mut plastic, mut off) = (0, 0);
            for _ in 0..40_000 {
                let r = update_particle(
                    Dimension::PlaneStress,
                    mat,
                    Some(&st),
                    m,
                    &s,
                    d,
                    &l,
                    dt,
                    true,
                );
                assert!(
                    !(m < 0.0 && r.damage == 1.0 && r.mean == 0.0 && d < 1.0),
                    "compressed particle failed in tension"
                );
                if r.plastic_increment > 0.0 {
                    plastic += 1;
                    if (r.mean + r.dev[2]).abs() > tol {
                        off += 1;
                    }
                }
                (m, s, d) = (r.mean, r.dev, r.damage);
                if d >= 1.0 {
                    break;
                }
            }
            println!("w {w}: {plastic} plastic steps, {off} with |σzz| > tol, final D {d:.3}");
            assert!(plastic > 100 && d > 0.5);
            assert!(
                off * 20 <= plastic,
                "{off} of {plastic} plastic steps off plane stress"
            );
        }
    }
}

/// Stress-point tests of the damage laws (`material.damage_update`,
/// `material.regularisation`) on a plane-strain pure-shear path.
#[cfg(test)]
mod law_tests {
    use super::*;
    use crate::case::{DamageLaw, Dimension, MaterialPreset, MaterialProperties};
    use crate::physics::strength::Returned;
    use crate::physics::strength::{j2, lode_angle};
    use crate::state::Sym6;

    /// Granite (Table 3-2) with σc and σt times `w`: w = 6.7 is the calibrated
    /// feldspar (σc 1.05 GPa), whose softening modulus at p* = 0,
    /// σc A r(30°)/rc / D1 ≈ 5.6e11 Pa, is six times 3G (snap-back).
    fn material(law: DamageLaw) -> MaterialProperties {
        MaterialProperties::from_constants(&MaterialPreset::Granite.constants()).with_law(law)
    }

    fn law(explicit: bool, scale: f64, time: f64) -> DamageLaw {
        DamageLaw {
            update: if explicit {
                crate::case::DamageUpdate::Explicit
            } else {
                crate::case::DamageUpdate::Implicit
            },
            fracture_strain_scale: scale,
            damage_rate_time: time,
            damage_rate_tension_only: false,
            tension_softening: false,
        }
    }

    const DT: f64 = 1e-7;
    /// Shear strain rate ε̇xy: 1e-6 of εxy per step.
    const RATE: f64 = 10.0;

    /// One step of the pure-shear path: (before, after, Δεxy).
    struct Step {
        before: (f64, Sym6, f64),
        after: Returned,
    }

    /// Steps the plane-strain pure-shear path (ε̇xy only: σm stays 0, θ = 30°)
    /// from rest until D = 1 and the stress is gone (or `max` steps).
    fn shear_path(m: &MaterialProperties, w: f64, max: usize) -> Vec<Step> {
        let mat = Elastic::of(m);
        let st = particle_strength(m, w);
        let l = m3(&[[0.0, RATE, 0.0], [RATE, 0.0, 0.0], [0.0, 0.0, 0.0]]);
        let (mut mean, mut dev, mut d) = (0.0, [0.0; 6], 0.0);
        let mut out = Vec::new();
        for _ in 0..max {
            let r = update_particle(
                Dimension::PlaneStrain,
                mat,
                Some(&st),
                mean,
                &dev,
                d,
                &l,
                DT,
                true,
            );
            out.push(Step {
                before: (mean, dev, d),
                after: r,
            });
            (mean, dev, d) = (r.mean, r.dev, r.damage);
            if d >= 1.0 && j2(&dev) == 0.0 {
                break;
            }
        }
        out
    }

    /// Work per unit volume of the path, trapezoid of σ:Δε (Δεxy = RATE Δt, both
    /// shear components): at the end (D = 1, σ = 0) no elastic energy is left, so
    /// this is the energy dissipated to failure.
    fn work(path: &[Step]) -> f64 {
        let de = RATE * DT;
        path.iter()
            .map(|s| 0.5 * (s.before.1[3] + s.after.dev[3]) * 2.0 * de)
            .sum()
    }

    /// Explicit update (thesis 3.79-3.80): on every plastic step of the path the
    /// returned state lies on the surface of D_old (σeff = sqrt(3/2) r(σm, θ,
    /// D_old), to 1e-12) and D grows by exactly Δεp/εpf from D_old (to 1e-15, the
    /// rounding of one addition), clamped to 1; the implicit update on the same
    /// path lands on the surface of the new D instead. Gradual softening (granite,
    /// crack band ×2) so that the path has many plastic steps with 0 < D < 1.
    #[test]
    fn explicit_damage_grows_by_plastic_increment_over_fracture_strain() {
        let m = material(law(true, 2.0, 0.0));
        let st = particle_strength(&m, 1.0);
        let path = shear_path(&m, 1.0, 100_000);
        let mut plastic = 0;
        for s in &path {
            let (m0, _, d0) = s.before;
            let r = &s.after;
            if r.plastic_increment == 0.0 {
                assert_eq!(r.damage, d0);
                continue;
            }
            plastic += 1;
            let eps_f = st.fracture_strain(r.mean);
            let expect = (d0 + r.plastic_increment / eps_f).min(1.0);
            assert!(
                (r.damage - expect).abs() <= 1e-15,
                "D {} vs {expect}",
                r.damage
            );
            let sigma_eff = (3.0 * j2(&r.dev)).sqrt();
            let on_old = (1.5f64).sqrt() * st.radius(m0, lode_angle(&r.dev), d0);
            assert!(
                (sigma_eff - on_old).abs() <= 1e-12 * on_old.max(1.0),
                "σeff {sigma_eff} off the surface at D_old ({on_old})"
            );
        }
        assert!(plastic > 100, "{plastic} plastic steps");
        assert_eq!(path.last().map(|s| s.after.damage), Some(1.0));
        // The implicit return of the same law lands on the surface of the new D.
        let mi = material(law(false, 2.0, 0.0));
        let si = particle_strength(&mi, 1.0);
        let p = shear_path(&mi, 1.0, 100_000);
        let s = p
            .iter()
            .find(|s| s.after.damage > 0.1 && s.after.damage < 0.9)
            .expect("a gradual implicit step");
        let r = &s.after;
        let on_new = (1.5f64).sqrt() * si.radius(r.mean, lode_angle(&r.dev), r.damage);
        assert!(((3.0 * j2(&r.dev)).sqrt() / on_new - 1.0).abs() < 1e-9);
    }

    /// The energy per unit crack area G_f = dx · ∫σ:dεp dissipated to failure on
    /// the pure-shear path, at two spacings dx = 1 and 0.5 mm with a crack band
    /// l_c = 10 mm (εpf × l_c/dx, Bažant & Oh 1983), for the calibrated-feldspar
    /// strength (w = 6.7, local softening modulus 6 × 3G: snap-back without the
    /// band; with it 0.6 and 0.3 × 3G), both damage updates. Compared with each
    /// other within 5 % (the bound) and with the analytic value of linear
    /// softening at σm = 0, G_f = l_c σ0 D1 / 2, σ0 = w σc A r(30°)/rc (the
    /// σeff at yield; the fractured strength is 0 at p* = 0), within 5 %: what is
    /// left is the trapezoid on ~1e-6 strain steps (a few 1e-4) and the explicit
    /// lag. The local law on the same paths gives G_f in proportion to dx (it
    /// fails in one step and dissipates the elastic energy stored at yield, a
    /// fixed energy per volume: measured 45.5 and 22.8 J/m², ratio 2): asserted,
    /// so that the test can fail. Measured: implicit 80.842 J/m² at both spacings
    /// (analytic 80.842), explicit 81.086 / 80.917.
    #[test]
    fn crack_band_energy_per_crack_area_is_spacing_independent() {
        let w = 6.7;
        let l_c = 10e-3;
        for explicit in [false, true] {
            let mut g = Vec::new();
            let mut g_local = Vec::new();
            for dx in [1e-3, 0.5e-3] {
                let m = material(law(explicit, l_c / dx, 0.0));
                let path = shear_path(&m, w, 200_000);
                assert_eq!(path.last().map(|s| s.after.damage), Some(1.0));
                let gradual = path
                    .iter()
                    .filter(|s| s.after.damage > 0.0 && s.after.damage < 1.0)
                    .count();
                assert!(gradual > 100, "{gradual} softening steps");
                g.push(dx * work(&path));
                let local = shear_path(&material(law(explicit, 1.0, 0.0)), w, 200_000);
                g_local.push(dx * work(&local));
            }
            let st = particle_strength(&material(law(explicit, 1.0, 0.0)), w);
            let sigma0 = st.sigma_c * st.a * st.shape(std::f64::consts::FRAC_PI_6);
            let analytic = l_c * sigma0 * st.d1 / 2.0;
            eprintln!(
                "explicit {explicit}: G_f {:.4} / {:.4} J/m² (analytic {analytic:.4}); local law {:.4e} / {:.4e}",
                g[0], g[1], g_local[0], g_local[1]
            );
            assert!((g[1] / g[0] - 1.0).abs() < 0.05, "G_f {g:?}");
            for v in &g {
                assert!((v / analytic - 1.0).abs() < 0.05, "G_f {v} vs {analytic}");
            }
            assert!(g_local[0] / g_local[1] > 1.5, "local law {g_local:?}");
        }
    }

    /// Damage-rate limit (delay damage): on the snap-back path (w = 6.7, local
    /// εpf) no step raises D by more than Δt/τc (to 1e-15), so failure takes at
    /// least τc/Δt steps, and every capped step lands on the surface of its capped
    /// D (σeff = sqrt(3/2) r(D), 1e-9); without the limit the same path fails
    /// more than ten times faster (implicit: in one step).
    #[test]
    fn damage_rate_limit_bounds_each_step() {
        let tau = 2e-5;
        for explicit in [false, true] {
            let m = material(law(explicit, 1.0, tau));
            let st = particle_strength(&m, 6.7);
            let path = shear_path(&m, 6.7, 100_000);
            let mut capped = 0;
            for s in &path {
                let r = &s.after;
                let dd = r.damage - s.before.2;
                assert!(dd <= DT / tau + 1e-15, "ΔD {dd}");
                if dd > 0.999 * DT / tau && !explicit && r.damage < 1.0 {
                    capped += 1;
                    let on = (1.5f64).sqrt() * st.radius(r.mean, lode_angle(&r.dev), r.damage);
                    assert!(((3.0 * j2(&r.dev)).sqrt() / on - 1.0).abs() < 1e-9);
                }
            }
            let softening = path.iter().filter(|s| s.after.damage > s.before.2).count();
            assert!(softening as f64 >= (tau / DT).round(), "{softening} steps");
            assert!(explicit || capped > 100, "{capped} capped steps");
            let local = shear_path(&material(law(explicit, 1.0, 0.0)), 6.7, 100_000);
            let jumps = local.iter().filter(|s| s.after.damage > s.before.2).count();
            // Implicit: one step; explicit: a few (ΔD grows ×H/3G ≈ 6 per step).
            assert!(10 * jumps < softening, "local law: {jumps} damaging steps");
        }
    }
}

/// Stress-point tests of the tension softening (`material.tensile_failure =
/// "softening"`, `Strength::tension_return`) on a 3-D hydrostatic tension path.
#[cfg(test)]
mod tension_tests {
    use super::*;
    use crate::case::{DamageLaw, DamageUpdate, Dimension, MaterialPreset, MaterialProperties};

    const DT: f64 = 1e-7;

    fn material(scale: f64, time: f64, softening: bool) -> MaterialProperties {
        MaterialProperties::from_constants(&MaterialPreset::Granite.constants()).with_law(
            DamageLaw {
                update: DamageUpdate::Implicit,
                fracture_strain_scale: scale,
                damage_rate_time: time,
                damage_rate_tension_only: false,
                tension_softening: softening,
            },
        )
    }

    /// Steps of ε̇ = `rate` I (3-D, S = 0 to rounding throughout) from rest until D = 1 or
    /// `max` steps: (σm before, σm after, D before, D after) of each step.
    fn hydrostatic(m: &MaterialProperties, rate: f64, max: usize) -> Vec<[f64; 4]> {
        let mat = Elastic::of(m);
        let st = particle_strength(m, 1.0);
        let l: Mat3 = [[rate, 0.0, 0.0], [0.0, rate, 0.0], [0.0, 0.0, rate]];
        let (mut mean, mut d) = (0.0, 0.0);
        let mut out = Vec::new();
        for _ in 0..max {
            let r = update_particle(
                Dimension::Three,
                mat,
                Some(&st),
                mean,
                &[0.0; 6],
                d,
                &m3(&l),
                DT,
                true,
            );
            // S stays at the rounding of ε̇ − tr ε̇/3 (~1e-11 Pa).
            assert!(r.dev.iter().all(|c| c.abs() < 1e-3), "S {:?}", r.dev);
            out.push([mean, r.mean, d, r.damage]);
            (mean, d) = (r.mean, r.damage);
            if d >= 1.0 {
                break;
            }
        }
        out
    }

    /// Work per unit volume σm tr Δε of a hydrostatic path (trapezoid).
    fn work(path: &[[f64; 4]], rate: f64) -> f64 {
        path.iter()
            .map(|s| 0.5 * (s[0] + s[1]) * 3.0 * rate * DT)
            .sum()
    }

    /// Tension softening on the hydrostatic path, against the closed form of the
    /// law (granite, Table 3-2: pT = 5.367 MPa, K = 41.8 GPa, εtf = D1 = 1.748e-4,
    /// so pT/εtf = 0.73 K: no snap-back):
    /// - every softening step lands on the limit, σm = pT (1 − D) (to 1e-9 of
    ///   pT), D grows by Δεv/εtf with Δεv = tr Δε − Δσm/K the inelastic
    ///   volumetric strain (to 1e-9), and D reaches 1 gradually (more than 100
    ///   steps with 0 < D < 1 at this rate);
    /// - the work per unit volume to failure, ∫σm dεv, equals the area of the
    ///   σm-εv triangle, pT εtf / 2 (σm = 0 at D = 1, so all of it is
    ///   dissipated), within 1 % (the trapezoid on ~100 steps and the step that
    ///   crosses the limit, a few 1e-3);
    /// - with the crack band (εtf × l_c/dx, Bažant & Oh 1983) at dx = 1 and
    ///   0.5 mm, l_c = 10 mm, the energy per unit crack area dx ∫σm dεv is the same
    ///   at both spacings within 1 % and equal to l_c pT D1 / 2 within 1 %;
    /// - the outright cutoff (the default) on the same path fails the particle in
    ///   the step that crosses pT, with the work pT²/(2K) per volume (to 1 %):
    ///   asserted, so the test tells the laws apart;
    /// - the damage-rate limit caps the tension branch too: ΔD ≤ Δt/τc (1e-15).
    #[test]
    fn tension_softening_follows_the_limit_and_dissipates_pt_eps_over_2() {
        let base = material(1.0, 0.0, true);
        let st = particle_strength(&base, 1.0);
        let k = Elastic::of(&base).bulk;
        let pt = st.p_t();
        let eps_t = st.tensile_fracture_strain;
        assert_eq!(eps_t, base.damage_d1);
        // Failure near step 1000: εv = 3 rate t reaches εtf.
        let rate = eps_t / (3.0 * 1000.0 * DT);
        let path = hydrostatic(&base, rate, 5000);
        assert_eq!(path.last().map(|s| s[3]), Some(1.0));
        let mut softening = 0;
        for s in &path {
            let [m0, m1, d0, d1] = *s;
            if d1 > d0 && d1 < 1.0 {
                softening += 1;
                assert!(
                    (m1 - pt * (1.0 - d1)).abs() < 1e-9 * pt,
                    "σm {m1} off the limit"
                );
                let inelastic = 3.0 * rate * DT - (m1 - m0) / k;
                assert!(
                    ((d1 - d0) - inelastic / eps_t).abs() < 1e-9,
                    "ΔD {} against Δεv/εtf {}",
                    d1 - d0,
                    inelastic / eps_t
                );
            }
        }
        assert!(softening > 100, "{softening} softening steps");
        let w = work(&path, rate);
        assert!(
            (w / (pt * eps_t / 2.0) - 1.0).abs() < 0.01,
            "work {w} against pT εtf/2 = {}",
            pt * eps_t / 2.0
        );
        // Crack band at two spacings.
        let l_c = 10e-3;
        let g: Vec<f64> = [1e-3, 0.5e-3]
            .iter()
            .map(|dx| {
                let m = material(l_c / dx, 0.0, true);
                let r = rate * l_c / dx;
                let p = hydrostatic(&m, r, 5000);
                assert_eq!(p.last().map(|s| s[3]), Some(1.0));
                dx * work(&p, r)
            })
            .collect();
        let analytic = l_c * pt * base.damage_d1 / 2.0;
        eprintln!(
            "G_t {:.5} / {:.5} J/m² (analytic {analytic:.5})",
            g[0], g[1]
        );
        assert!((g[1] / g[0] - 1.0).abs() < 0.01, "G_t {g:?}");
        for v in &g {
            assert!(
                (v / analytic - 1.0).abs() < 0.01,
                "G_t {v} against {analytic}"
            );
        }
        // The outright cutoff.
        let cut = hydrostatic(&material(1.0, 0.0, false), rate, 5000);
        let jumps = cut.iter().filter(|s| s[3] > s[2]).count();
        assert_eq!(jumps, 1);
        let w_cut = work(&cut[..cut.len() - 1], rate);
        assert!(
            (w_cut / (pt * pt / (2.0 * k)) - 1.0).abs() < 0.01,
            "cutoff work {w_cut}"
        );
        // The damage-rate limit on the tension branch.
        let tau = 50.0 * DT;
        let capped = hydrostatic(&material(1.0, tau, true), rate, 5000);
        assert_eq!(capped.last().map(|s| s[3]), Some(1.0));
        for s in &capped {
            assert!(s[3] - s[2] <= DT / tau + 1e-15, "ΔD {}", s[3] - s[2]);
        }
    }
}
