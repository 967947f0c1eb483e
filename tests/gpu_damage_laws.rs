//! The damage laws of `utss-damage` (`material.damage_update`,
//! `material.regularisation`) on both paths, and the damage keys of summary.json.
//!
//! (a) Stress points: strain paths through yield, softening and failure stepped by
//!     the WGSL twin (shaders/shared/strength.wgsl through
//!     shaders/strength_points.wgsl) against `update_particle` on the CPU (f64),
//!     free-running, stress within 1e-5 of the path's peak stress magnitude and D
//!     within 1e-5 (the bound and its reasons: tests/gpu_strength.rs; plastic
//!     plane-stress steps: the span of the σ_zz solve's tolerance band, see
//!     `damage_law_paths_match_cpu`).
//! (b) Whole runs, one per law, GPU against CPU through the same driver, with the
//!     damage model's acceptance figures (peak within 2 %, pre-peak RMS within 1 %
//!     of the peak; `gpu_common::runs::parity`), on a Weibull UCS block whose
//!     pre-peak curve has partially damaged particles (CI size, dx = 2 mm).
//! (c) summary.json's `first_failure_fraction`, `damaged_at_peak` and
//!     `failed_at_peak` against the run's own history (CPU, no GPU needed).

mod gpu_common;

use gpu_common::runs::{parity, run_cpu};
use gpu_common::{case, gpu};
use rocksph::case::{DamageLaw, DamageUpdate, Dimension, MaterialPreset, MaterialProperties};
use rocksph::gpu::strength_points::{run_paths, StrainPath};
use rocksph::physics::elastic::Elastic;
use rocksph::physics::elastic::{elastic_step, strain_rate};
use rocksph::physics::strength::{particle_strength, Returned};
use rocksph::physics::stress_update::RETURN_ITERATIONS;
use rocksph::physics::tensor::{m3, Mat3};

const TOL: f64 = 1e-5;
/// Plane-stress paths that soften through steps where σ_zz(ε̇_zz) has no root (both
/// sides keep the predictor state; the update is unstable there and amplifies
/// the f32 accumulation): tests/gpu_strength.rs `uniaxial_paths_match_cpu`.
const PATH_TOL_SOFTENING: f64 = 1e-4;

fn granite(law: DamageLaw) -> MaterialProperties {
    MaterialProperties::from_constants(&MaterialPreset::Granite.constants()).with_law(law)
}

fn law(update: DamageUpdate, scale: f64, time: f64) -> DamageLaw {
    DamageLaw {
        update,
        fracture_strain_scale: scale,
        damage_rate_time: time,
        damage_rate_tension_only: false,
        tension_softening: false,
    }
}

/// The implicit law with `material.tensile_failure = "softening"`.
fn tension_law(scale: f64, time: f64) -> DamageLaw {
    DamageLaw {
        tension_softening: true,
        ..law(DamageUpdate::Implicit, scale, time)
    }
}

/// (a) Paths of each law, 240 steps of 1e-7 s, all through D = 1:
/// - plane-strain pure shear (ε̇xy only, σm = 0): the explicit local law at the
///   granite strength (softening modulus 0.9 × 3G: gradual), and at the
///   calibrated-feldspar strength (w = 6.7, local modulus 6 × 3G: snap-back) the
///   crack band ×10 (0.6 × 3G) with both updates and the damage-rate limit
///   (τc = 40.5 Δt) with both updates;
/// - plane-stress uniaxial compression from rest in 2 MPa steps (granite), each
///   law (the bracketed σ_zz solve around the new returns).
///
/// Free-running, each side from its own state: stress within 1e-5 of the
/// path's peak |σ|, D within 1e-5, and the same step where D first reaches 1
/// (or neither reaches it); and one step (each GPU step against the CPU's step
/// from the GPU's previous state) within 1e-5, stress and D, on every path, or
/// within twice what the CPU's own step moves when one component of its input
/// moves by one f32 ulp (D: four times) where that is larger, the criterion and
/// reason of tests/gpu_strength.rs (an f32 state does not determine a softening
/// step to 1e-5); on plane-stress steps with plastic flow, the stress within
/// the σ_zz-band span where that is larger still (below).
///
/// The σ_zz band. Both sides stop the plane-stress solve at the first iterate
/// with |σ_zz| < tol = 1e-6 σc, so the CPU's own answer is any state whose
/// ε̇_zz lies in the band where |σ_zz(ε̇_zz)| < tol: `szz_band` finds the root
/// and the band's two ends of the CPU's σ_zz(ε̇_zz) by bisection in f64, and
/// the span is the largest stress difference (of the peak) between the states at
/// the two ends. In plastic flow σ_zz moves little with ε̇_zz (the tangent
/// dσ_zz/dε̇_zz is 1/7 to 1/15 of the elastic (λ + 2G)Δt on these paths, least
/// under the flat crack-band softening), while σ_yy keeps moving, so the band
/// spans 8e-6 to 4e-5 of the peak at the worst steps below, more than the 1e-5
/// bound (and up to 5.5e-5 on the crack-band paths, 4.7e-4 on the local and
/// rate-limited ones at the few steps near yield or failure where the tangent
/// nearly vanishes; there the CPU's answer is no better determined). Measured on
/// lavapipe at the worst one-step difference of each plane-stress path: the
/// implicit crack band ×10 (step 160) 1.74e-5, with the GPU state 1.75e-5 from
/// the root and at σ_zz = 0.994 tol (its regula falsi stopped on an iterate
/// just inside the band), the CPU's 1.1e-7 from it at σ_zz = 0.006 tol, band
/// span 3.93e-5 (tangent 552 Pa s against the elastic 8356); the explicit crack
/// band 5.5e-6 (GPU at 0.994 tol, span 1.21e-5). The two sides run the same
/// bracket and Illinois steps; which iterate first lands inside the band
/// depends on the last bits of σ_zz (f32 against f64), not on a different
/// formula: the GPU's state is one the CPU's own solve accepts. The bound on
/// such steps is therefore the band span (a step outside it, i.e. not a root of
/// the CPU's σ_zz to the solve's tolerance, still fails), and the tolerance of
/// the solve itself is the CPU's, unchanged.
/// Free-running plane-stress paths with plastic flow are held to
/// PATH_TOL_SOFTENING = 1e-4: each side's σ_zz solve stops anywhere within
/// |σ_zz| < 1e-6 σc of its root, independently, so the free-running states may
/// drift apart by up to a band span per plastic step (157 softening steps of the
/// crack-band path), and the explicit local law's snap-back
/// (D increments ×H/3G per step) amplifies the f32 accumulation, as the
/// rootless steps of tests/gpu_strength.rs do. Measured on lavapipe:
/// free-running 1.2e-5 (explicit, plane stress) and 1.8e-5 (implicit crack
/// band, plane stress), every other path below 6e-6; one step below 1e-5 except
/// the two crack-band plane-stress paths above, each inside its band span.
#[test]
fn damage_law_paths_match_cpu() {
    law_paths(|label| label != CRACK_BAND_PS_PATH);
}

/// The implicit crack band ×10 on the plane-stress uniaxial path on its own
/// (until the σ_zz-band analysis of `damage_law_paths_match_cpu` it failed the
/// plain one-step bound, 1.74e-5 against max(1e-5, 2 × 6.0e-6 one-ulp spread),
/// and was kept ignored): one-step stress 1.74e-5, inside the band span 3.93e-5
/// of that step (the worst step against its bound: 0.50), D 2.6e-6;
/// free-running stress 1.8e-5 (bound 1e-4). 2 s on lavapipe.
#[test]
fn implicit_crack_band_plane_stress_path_matches_cpu() {
    law_paths(|label| label == CRACK_BAND_PS_PATH);
}

const CRACK_BAND_PS_PATH: &str = "implicit crack band x10, uniaxial plane stress, w 1";

fn law_paths(keep: impl Fn(&str) -> bool) {
    let Some(ctx) = gpu() else { return };
    let dt = 1e-7;
    let laws = [
        ("explicit", law(DamageUpdate::Explicit, 1.0, 0.0), 1.0),
        (
            "explicit crack band x10",
            law(DamageUpdate::Explicit, 10.0, 0.0),
            6.7,
        ),
        (
            "implicit crack band x10",
            law(DamageUpdate::Implicit, 10.0, 0.0),
            6.7,
        ),
        // τc = 40.5 Δt: capped steps add 1/40.5 each, so D reaches 1 by the
        // clamp at step 41, not by the rounding of 40 × 1/40.
        (
            "implicit damage rate 40.5 dt",
            law(DamageUpdate::Implicit, 1.0, 40.5 * dt),
            6.7,
        ),
        (
            "explicit damage rate 40.5 dt",
            law(DamageUpdate::Explicit, 1.0, 40.5 * dt),
            6.7,
        ),
        // The limit in tension only (`scope: "tension"`): on the shear path
        // σ1 = σeff/√3 > 0, so the cap binds as above (the uniaxial path's
        // σ1 is 0 to rounding, a knife edge no twin test can hold: not run).
        (
            "implicit damage rate 40.5 dt, tension only",
            DamageLaw {
                damage_rate_tension_only: true,
                ..law(DamageUpdate::Implicit, 1.0, 40.5 * dt)
            },
            6.7,
        ),
    ];
    let mut paths = Vec::new();
    let mut labels = Vec::new();
    for (name, l, w) in laws {
        let m = granite(l);
        let el = Elastic::of(&m);
        // Shear: yield near step 70 (εxy at yield ∝ w).
        let g = 2e-6 * w / dt;
        let shear: Mat3 = [[0.0, g, 0.0], [g, 0.0, 0.0], [0.0, 0.0, 0.0]];
        let rate = 2e6 / (m.youngs_modulus * dt);
        let nu = m.poisson_ratio;
        let uniaxial: Mat3 = [[nu * rate, 0.0, 0.0], [0.0, -rate, 0.0], [0.0, 0.0, 0.0]];
        for (dim, lg, what, ww) in [
            (Dimension::PlaneStrain, shear, "shear", w),
            (
                Dimension::PlaneStress,
                uniaxial,
                "uniaxial plane stress",
                1.0,
            ),
        ] {
            if name.ends_with("tension only") && what != "shear" {
                continue;
            }
            paths.push(from_rest(dim, el, particle_strength(&m, ww), lg, dt));
            labels.push(format!("{name}, {what}, w {ww}"));
        }
    }
    // Tension softening (`material.tensile_failure = "softening"`, granite:
    // pT/εtf = 0.73 K without the band): hydrostatic tension in 3-D (S = 0, the
    // tension branch alone), rate set so that εv reaches εtf in step 200
    // (local: the limit at step ~147; band ×10: at step ~15); plane-stress
    // uniaxial tension (the shear surface on the tensile meridian first, then
    // the tension branch, both inside the σ_zz solve), yield near step 40.
    for (name, l) in [
        ("tension softening", tension_law(1.0, 0.0)),
        ("tension softening crack band x10", tension_law(10.0, 0.0)),
        // τc = 80.5 Δt: the cap (ΔD ≤ 1/80.5) binds on the hydrostatic path,
        // whose uncapped softening takes ~53 steps.
        (
            "tension softening damage rate 80.5 dt",
            tension_law(1.0, 80.5 * dt),
        ),
    ] {
        let m = granite(l);
        let el = Elastic::of(&m);
        let st = particle_strength(&m, 1.0);
        // εv = εtf half-way through step 200, not on a step's end (where
        // rounding would decide the step of D = 1).
        let v = st.tensile_fracture_strain / (3.0 * 200.5 * dt);
        let hydro: Mat3 = [[v, 0.0, 0.0], [0.0, v, 0.0], [0.0, 0.0, v]];
        let u = 0.45 * st.sigma_t / (m.youngs_modulus * 40.0 * dt);
        let nu = m.poisson_ratio;
        let uniaxial: Mat3 = [[-nu * u, 0.0, 0.0], [0.0, u, 0.0], [0.0, 0.0, 0.0]];
        for (dim, lg, what) in [
            (Dimension::Three, hydro, "hydrostatic tension"),
            (
                Dimension::PlaneStress,
                uniaxial,
                "uniaxial tension plane stress",
            ),
        ] {
            paths.push(from_rest(dim, el, st, lg, dt));
            labels.push(format!("{name}, {what}, w 1"));
        }
    }
    let kept: Vec<bool> = labels.iter().map(|l| keep(l)).collect();
    let mut k = 0;
    paths.retain(|_| {
        k += 1;
        kept[k - 1]
    });
    labels.retain(|l| keep(l));
    let steps = 240;
    let gpu_paths = run_paths(&ctx, &paths, steps).expect("GPU paths");
    let mut bad = Vec::new();
    for ((p, g), label) in paths.iter().zip(&gpu_paths).zip(&labels) {
        let c = p.cpu_path(steps);
        let peak = c
            .iter()
            .map(|r| {
                r.dev
                    .iter()
                    .fold((r.mean + r.dev[0]).abs(), |a, x| a.max(x.abs()))
            })
            .fold(0.0, f64::max);
        let (mut es, mut ed) = (0.0f64, 0.0f64);
        for (gk, ck) in g.iter().zip(&c) {
            let a = &gk.returned;
            let mut d = (a.mean - ck.mean).abs();
            for i in 0..6 {
                d = d.max((a.dev[i] - ck.dev[i]).abs());
            }
            es = es.max(d / peak);
            ed = ed.max((a.damage - ck.damage).abs());
        }
        // One step: every GPU step against the CPU's step from the GPU's previous
        // state (its f32 numbers in f64), which removes what the path accumulates.
        let (mut e1s, mut e1d, mut e1_ratio, mut spread_max) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut worst_step = (0usize, 0.0f64);
        let mut band_max = 0.0f64;
        for k in 0..g.len() {
            let (mean, dev, damage) = if k == 0 {
                (p.mean, p.dev, p.damage)
            } else {
                let r = &g[k - 1].returned;
                (r.mean, r.dev, r.damage)
            };
            let diff = |a: &Returned, b: &Returned| {
                let mut d = (a.mean - b.mean).abs();
                for i in 0..6 {
                    d = d.max((a.dev[i] - b.dev[i]).abs());
                }
                (d / peak, (a.damage - b.damage).abs())
            };
            let c1 = p.cpu_step(mean, &dev, damage);
            let spread = p.one_ulp_spread(mean, &dev, damage, |a, b| diff(a, b).0);
            let (es1, ed1) = diff(&g[k].returned, &c1);
            if es1 > worst_step.1 {
                worst_step = (k, es1);
            }
            e1s = e1s.max(es1);
            e1d = e1d.max(ed1);
            spread_max = spread_max.max(spread);
            // Plane stress with plastic flow: the σ_zz solve stops at any ε̇_zz with
            // |σ_zz| < 1e-6 σc, so the CPU's step determines the stress only to the
            // span of the states in that band (`szz_band`).
            let band = if p.dimension == Dimension::PlaneStress && inelastic(&c1, damage) {
                let b = szz_band(p, mean, &dev, damage);
                diff(&b.lo, &b.hi).0
            } else {
                0.0
            };
            band_max = band_max.max(band);
            e1_ratio = e1_ratio
                .max(es1 / TOL.max(2.0 * spread).max(band))
                .max(ed1 / TOL.max(4.0 * spread));
        }
        if p.dimension == Dimension::PlaneStress {
            let k = worst_step.0;
            let (mean, dev, damage) = if k == 0 {
                (p.mean, p.dev, p.damage)
            } else {
                let r = &g[k - 1].returned;
                (r.mean, r.dev, r.damage)
            };
            let band = szz_band(p, mean, &dev, damage);
            let stress_diff = |a: &Returned, b: &Returned| {
                let mut d = (a.mean - b.mean).abs();
                for i in 0..6 {
                    d = d.max((a.dev[i] - b.dev[i]).abs());
                }
                d / peak
            };
            let c1 = p.cpu_step(mean, &dev, damage);
            let szz = |r: &Returned| (r.mean + r.dev[2]) / band.tol;
            eprintln!(
                "  {label}, worst one-step stress difference at step {k}: {:.2e}; CPU root of σ_zz(ε̇_zz) (bisection, f64): GPU {:.2e}, CPU {:.2e} from it; states with |σ_zz| < tol span {:.2e}; σ_zz/tol GPU {:.3}, CPU {:.3}; dσ_zz/dε̇_zz at the root {:.3e} (elastic {:.3e}) Pa s",
                worst_step.1,
                stress_diff(&g[k].returned, &band.root),
                stress_diff(&c1, &band.root),
                stress_diff(&band.lo, &band.hi),
                szz(&g[k].returned),
                szz(&c1),
                band.slope,
                (p.elastic.lambda() + 2.0 * p.elastic.shear) * p.dt
            );
        }
        let failed_c = c.iter().position(|r| r.damage >= 1.0);
        let failed_g = g.iter().position(|r| r.returned.damage >= 1.0);
        let softening = c
            .iter()
            .filter(|r| r.damage > 0.0 && r.damage < 1.0)
            .count();
        let tol_zz = 1e-6 * p.strength.sigma_c;
        let rootless = |r: &Returned| {
            p.dimension == Dimension::PlaneStress && (r.mean + r.dev[2]).abs() > tol_zz
        };
        let left = c.iter().filter(|r| rootless(r)).count()
            + g.iter().filter(|r| rootless(&r.returned)).count();
        let plastic_ps = p.dimension == Dimension::PlaneStress
            && c.iter()
                .zip(std::iter::once(p.damage).chain(c.iter().map(|r| r.damage)))
                .any(|(r, d0)| inelastic(r, d0));
        let tol = if left > 0 || plastic_ps {
            PATH_TOL_SOFTENING
        } else {
            TOL
        };
        eprintln!(
            "{label}: free-running stress {es:.2e} of the peak ({:.1} MPa), D {ed:.2e} (bound {tol:.0e}); one step {e1s:.2e}, D {e1d:.2e} (CPU one-ulp spread up to {spread_max:.2e}, σ_zz-band span up to {band_max:.2e}, {e1_ratio:.2} of the bound); D = 1 at step {failed_c:?} (CPU) / {failed_g:?} (GPU), {softening} steps with 0 < D < 1; {left} rootless plane-stress steps",
            peak / 1e6
        );
        if es > tol || ed > tol || e1_ratio > 1.0 || failed_c != failed_g {
            bad.push(label.clone());
        }
    }
    assert!(bad.is_empty(), "paths off: {bad:?}");
}

/// A path from rest (σ = 0, D = 0) with rotation, under the constant gradient `l`.
fn from_rest(
    dimension: Dimension,
    elastic: Elastic,
    strength: rocksph::physics::strength::Strength,
    l: Mat3,
    dt: f64,
) -> StrainPath {
    StrainPath {
        dimension,
        rotation: true,
        elastic,
        strength,
        mean: 0.0,
        dev: [0.0; 6],
        damage: 0.0,
        l,
        dt,
    }
}

/// A step that ran the plane-stress σ_zz solve (`update_particle`): plastic
/// flow, or tension softening (D grew without an outright failure).
fn inelastic(r: &Returned, damage_before: f64) -> bool {
    r.plastic_increment > 0.0 || (r.damage > damage_before && !r.failed)
}

/// The CPU step of a plane-stress path as a function of ε̇_zz (the `eval` of
/// `physics::stress_update::update_particle`, whose tensile-cutoff branch these
/// compressive paths do not reach): the returned state and its σ_zz.
fn szz_at(p: &StrainPath, mean: f64, dev: &[f64; 6], damage: f64, x: f64) -> (Returned, f64) {
    let st = p.strength.for_step(p.dt);
    let l = m3(&p.l);
    let mut d = strain_rate(p.dimension, &l, p.elastic, mean + dev[2], p.dt);
    d[2] = x;
    let (m, sd) = elastic_step(mean, dev, &d, &l, p.elastic, p.dt, p.rotation);
    let r = st.return_map(
        p.elastic.bulk,
        p.elastic.shear,
        m,
        &sd,
        damage,
        RETURN_ITERATIONS,
    );
    let g = r.mean + r.dev[2];
    (r, g)
}

/// The root of σ_zz(ε̇_zz) of the CPU step and the band of ε̇_zz where
/// |σ_zz| < tol = 1e-6 σc (the plane-stress solve's stop), to f64 resolution by
/// bisection: the states at the root and at the band's two ends.
struct Band {
    root: Returned,
    lo: Returned,
    hi: Returned,
    tol: f64,
    slope: f64,
}

fn szz_band(p: &StrainPath, mean: f64, dev: &[f64; 6], damage: f64) -> Band {
    let x0 = strain_rate(p.dimension, &m3(&p.l), p.elastic, mean + dev[2], p.dt)[2];
    let g0 = szz_at(p, mean, dev, damage, x0).1;
    let elastic = (p.elastic.lambda() + 2.0 * p.elastic.shear) * p.dt;
    let (mut a, mut b, mut step) = (x0, x0, -g0 / elastic);
    for _ in 0..60 {
        b = a + step;
        if (szz_at(p, mean, dev, damage, b).1 < 0.0) != (g0 < 0.0) {
            break;
        }
        a = b;
        step *= 2.0;
    }
    // The x in [a, b] where σ_zz(x) = level.
    let solve = |level: f64| {
        let (mut u, mut v) = (a, b);
        let gu = szz_at(p, mean, dev, damage, u).1 - level;
        for _ in 0..200 {
            let mid = 0.5 * (u + v);
            if (szz_at(p, mean, dev, damage, mid).1 - level < 0.0) == (gu < 0.0) {
                u = mid;
            } else {
                v = mid;
            }
        }
        0.5 * (u + v)
    };
    let tol = 1e-6 * p.strength.sigma_c;
    let xr = solve(0.0);
    let (xl, xh) = (solve(-tol), solve(tol));
    Band {
        root: szz_at(p, mean, dev, damage, xr).0,
        lo: szz_at(p, mean, dev, damage, xl).0,
        hi: szz_at(p, mean, dev, damage, xh).0,
        tol,
        slope: 2.0 * tol / (xh - xl),
    }
}

/// The thesis' chapter-8 plane-stress UCS specimen (cases/ucs-2d.json), coarsened
/// to dx = 2 mm (375 specimen particles, 475 with platens), with Weibull model I
/// strength factors m = 5 (seed 1), 10 /s, to 70 % after the peak: about 1200
/// steps (CI size). The weak particles damage before the peak, so each law's
/// own branch (the partial damage 0 < D < 1 that the default law's one-step
/// failures skip) acts in the compared pre-peak curve: each run must have more
/// damaged than failed particles at its peak, on both paths (measured with the
/// rand_distr draw: 20/4 crack band, 15/8 damage rate, 14/8 explicit; the
/// default law gives 14/12 here, with the earlier hand-written draw 4/4, so the
/// assertion guards the scene's pre-peak damage rather than telling the laws
/// from the default; the laws' own branches are pinned by the stress-point
/// tests above).
const UCS_2D: &str = include_str!("../cases/ucs-2d.json");
const CI_SIZE: [&str; 4] = [
    "particles.spacing=2e-3",
    "output.vtk_every=0",
    "run.max_steps=10000",
    r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1}"#,
];

/// (b) One law's whole run, GPU against CPU through the same driver: the damage
/// model's acceptance figures (peak within 2 %, pre-peak RMS within 1 % of the
/// peak, `gpu_common::runs::parity`: the scientific bar for the GPU path, not a
/// measure of rounding; measured ~1e-7, VALIDATION.md "Damage laws"), the
/// post-peak stop, and damaged > failed at the peak on both paths.
fn law_parity(set: &str) {
    let Some(ctx) = gpu() else { return };
    let mut sets = CI_SIZE.to_vec();
    sets.push(set);
    let (rc, rg) = parity(&ctx, &case(UCS_2D, &sets), true, true);
    for r in [&rc, &rg] {
        let s = &r.summary;
        assert!(
            s.damaged_at_peak > s.failed_at_peak,
            "{}: damaged {} / failed {} at the peak: the law's partial damage is not exercised before the peak",
            s.backend,
            s.damaged_at_peak,
            s.failed_at_peak
        );
    }
}

/// (b) `material.damage_update = "explicit"`: GPU against CPU, whole run.
#[test]
fn explicit_update_whole_run_matches_cpu() {
    law_parity("material.damage_update=explicit");
}

/// (b) Crack band l_c = 6 mm at dx = 2 mm (εpf × 3): GPU against CPU, whole run.
#[test]
fn crack_band_whole_run_matches_cpu() {
    law_parity(r#"material.regularisation={"kind": "crack-band", "length": 0.006}"#);
}

/// (b) Damage-rate limit τc = 2 µs (about 20 steps of ~1e-7 s to fail): GPU
/// against CPU, whole run.
#[test]
fn damage_rate_whole_run_matches_cpu() {
    law_parity(r#"material.regularisation={"kind": "damage-rate", "time": 2e-6}"#);
}

/// (c) On a small damage run (cases/ucs-2d.json at dx = 2 mm, 375 specimen
/// particles, Weibull m = 5, 10 /s, to 70 % after the peak; CPU): the summary's
/// `damaged_at_peak` / `failed_at_peak` are the counts of the history row of the
/// largest average boundary force, and `first_failure_fraction` is the average
/// force of the first row with a failed particle over that peak force, in
/// (0, 1]; present in summary.json. An elastic run has no failure: the key is
/// absent.
#[test]
fn summary_reports_first_failure_and_damage_at_peak() {
    let c = case(
        UCS_2D,
        &[
            "particles.spacing=2e-3",
            "output.vtk_every=0",
            r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 1}"#,
        ],
    );
    let r = run_cpu(&c);
    let force = |h: &rocksph::output::history::HistoryRow| 0.5 * (h.force_top + h.force_bottom);
    let peak = r
        .history
        .iter()
        .fold(
            None::<&rocksph::output::history::HistoryRow>,
            |a, h| match a {
                Some(b) if force(b) >= force(h) => Some(b),
                _ => Some(h),
            },
        )
        .expect("history rows");
    let first = r
        .history
        .iter()
        .find(|h| h.failed > 0)
        .expect("a particle fails");
    let s = &r.summary;
    eprintln!(
        "peak {:.4e} N, damaged/failed at the peak {}/{}, first failure at {:.4e} N: fraction {:?}",
        s.peak_force,
        s.damaged_at_peak,
        s.failed_at_peak,
        force(first),
        s.first_failure_fraction
    );
    assert_eq!(s.peak_force, force(peak));
    assert_eq!(
        (s.damaged_at_peak, s.failed_at_peak),
        (peak.damaged, peak.failed)
    );
    let f = s.first_failure_fraction.expect("first_failure_fraction");
    assert_eq!(f, force(first) / s.peak_force);
    assert!(f > 0.0 && f <= 1.0, "fraction {f}");
    let json = serde_json::to_value(s).expect("summary json");
    assert_eq!(json["first_failure_fraction"].as_f64(), Some(f));
    assert_eq!(json["damaged_at_peak"].as_u64(), Some(peak.damaged));
    let e = run_cpu(&case(
        UCS_2D,
        &[
            "particles.spacing=2e-3",
            "output.vtk_every=0",
            "material.model=elastic",
            "run.max_steps=400",
        ],
    ));
    assert_eq!(e.summary.first_failure_fraction, None);
    let json = serde_json::to_value(&e.summary).expect("summary json");
    assert!(json.get("first_failure_fraction").is_none());
}

/// (b) `material.tensile_failure = "softening"` with a crack band l_c = 20 mm
/// (εpf and εtf × 10 at dx = 2 mm): GPU against CPU, whole run, on the
/// two-target calibrated N1-2 disc (cases/brazilian-2d-n1-2-calibrated-dx1mm.json)
/// coarsened to dx = 2 mm (489 particles), 120 /s (v0 = ε̇ D/2 = 3 m/s), to 70 %
/// after the peak (~440 steps), with the acceptance figures of
/// `gpu_common::runs::parity` (peak 2 %, pre-peak RMS 1 %: the scientific bar
/// for the GPU path, not a rounding measure). Measured on the CPU
/// (`cargo run --release --example failure_mechanism -- CASE` with these sets):
/// 78/21 damaged/failed at the peak; of the 21 failures before the peak 2 through
/// the tension branch reaching D = 1 and 19 through the shear return, all
/// gradual (D before the failing step 0.95-1), so both branches of the law act
/// before the compared peak; asserted here: damaged > failed at the peak on both
/// paths. Measured on lavapipe: peak +5.5e-7, pre-peak RMS 1.7e-7, 78/21 on both
/// paths, 480 steps each; CPU 0.5 s, GPU 7.6 s.
#[test]
fn tension_softening_whole_run_matches_cpu() {
    let Some(ctx) = gpu() else { return };
    let disc = include_str!("../cases/brazilian-2d-n1-2-calibrated-dx1mm.json");
    let sets = [
        "particles.spacing=2e-3",
        "output.vtk_every=0",
        "loading.v0=3",
        "run.end_time=2.167e-4",
        r#"material.regularisation={"kind": "crack-band", "length": 0.02}"#,
        "material.tensile_failure=softening",
    ];
    let (rc, rg) = parity(&ctx, &case(disc, &sets), true, true);
    for r in [&rc, &rg] {
        let s = &r.summary;
        eprintln!(
            "{}: σt {:.4} MPa, damaged/failed at the peak {}/{}, {} steps, {:.1} s",
            s.backend,
            s.tensile_strength.unwrap_or(f64::NAN) / 1e6,
            s.damaged_at_peak,
            s.failed_at_peak,
            s.steps,
            s.wall_seconds
        );
        assert!(
            s.damaged_at_peak > s.failed_at_peak,
            "{}: damaged {} / failed {} at the peak",
            s.backend,
            s.damaged_at_peak,
            s.failed_at_peak
        );
    }
}
