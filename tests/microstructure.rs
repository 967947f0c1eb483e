//! Heterogeneity model II, the Voronoi mineral microstructure (issue 5; MODEL.md
//! 10.2): the nearest-generator assignment, the grain sizes, the realised mineral
//! fractions, determinism, the same microstructure on both backends, and an
//! elastic bi-material block against the Voigt and Reuss bounds.

mod common;
mod gpu_common;

use common::{case, case_file, slope};
use rocksph::cpu::CpuStepper;
use rocksph::physics::elastic::Elastic;
use rocksph::setup::microstructure::{
    self, assign, generators, nearest_brute, realised_fractions, VoronoiParams,
};
use rocksph::state::{Group, Scene, Stepper, Vec3};

fn cpu(scene: &Scene) -> Box<dyn Stepper> {
    Box::new(CpuStepper::new(scene))
}

/// A small deterministic generator for test points (SplitMix64), independent of
/// the solver's streams.
struct Mix(u64);
impl Mix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Nearest-generator assignment against a brute-force scan of every generator,
/// 2-D and 3-D, jittered (δ = 0.3 a, close to the δ < a/2 limit, so the cells are
/// irregular) and unjittered (δ = 0, points on a half-lattice grid: many exact ties,
/// which both must break to the lower index). Random points also fall outside the
/// generators' grid. The comparison is exact equality of every index: the grid
/// search is claimed exact, not approximate.
#[test]
fn nearest_generator_equals_brute_force() {
    let mut rng = Mix(42);
    for dims in [2usize, 3] {
        for (delta, on_grid) in [(0.3, false), (0.0, true)] {
            let a = 1.0;
            let (lo, hi) = ([-3.0; 3], [3.0; 3]);
            let gens = generators(dims, lo, hi, a, delta * a, 7);
            let n = if dims == 2 { 20_000 } else { 10_000 };
            let pts: Vec<Vec3> = (0..n)
                .map(|_| {
                    let mut p = [0.0; 3];
                    for c in p.iter_mut().take(dims) {
                        *c = if on_grid {
                            // Multiples of a/4 in [-5, 5]: on cell faces and corners.
                            (rng.next() * 40.0).floor() * 0.25 - 5.0
                        } else {
                            -6.0 + 12.0 * rng.next()
                        };
                    }
                    p
                })
                .collect();
            let fast = assign(&pts, &gens, dims, a);
            let mut wrong = 0;
            for (p, f) in pts.iter().zip(&fast) {
                if *f != nearest_brute(p, &gens, dims) {
                    wrong += 1;
                }
            }
            println!(
                "{dims}-D, δ = {delta} a, {} generators, {n} points: {wrong} differ",
                gens.len()
            );
            assert_eq!(wrong, 0, "{dims}-D δ = {delta}");
        }
    }
}

/// Points of a cubic (3-D) or square (2-D) particle lattice of spacing `dx` filling
/// `[-l/2, l/2]^dims`.
fn lattice(dims: usize, l: f64, dx: f64) -> Vec<Vec3> {
    let m = (l / dx).round() as usize;
    let c = |k: usize| -0.5 * l + (k as f64 + 0.5) * dx;
    let mut out = Vec::new();
    for k in 0..if dims == 3 { m } else { 1 } {
        for j in 0..m {
            for i in 0..m {
                out.push([c(i), c(j), if dims == 3 { c(k) } else { 0.0 }]);
            }
        }
    }
    out
}

/// Grain sizes against the lattice edge. Expected: the mean volume of a grain is
/// the lattice's primitive cell, `a³/2` (BCC, 2 generators per cube) in 3-D and
/// `a²/2` (square lattice plus centres) in 2-D: the jitter moves generators but
/// keeps their number density. Measured on the grains whose generator lies at least
/// `a` inside the particle block (grains cut by the boundary are excluded), as
/// particle count × dx^dims. Tolerance 5 %: the standard error of the mean of
/// ~100-250 grains whose volumes scatter by ~15 % (δ = a/4) is ~1-1.5 %, plus the
/// lattice discretisation of a grain (a few hundred particles each, boundary
/// particles counted whole). The equivalent diameters (sphere/circle of the same
/// volume/area) are printed against `(3/π)^{1/3} a = 0.985 a` (3-D; the thesis'
/// a = 4 mm gives 3.9 mm, inside its stated 3-5 mm) and `(2/π)^{1/2} a = 0.80 a`.
#[test]
fn grain_size_matches_lattice_edge() {
    for (dims, l, dx, a) in [(3usize, 0.024, 4e-4, 4e-3), (2, 0.06, 2e-4, 4e-3)] {
        let pts = lattice(dims, l, dx);
        let group = vec![Group::Specimen; pts.len()];
        let p = VoronoiParams {
            grain_size: a,
            jitter: 0.25 * a,
            seed: 3,
            fraction_tolerance: 1.0,
            fractions: vec![1.0],
            weibull_shapes: vec![10.0],
        };
        let t = std::time::Instant::now();
        let m = microstructure::build(&pts, &group, dims, &p).expect("microstructure");
        let secs = t.elapsed().as_secs_f64();
        let mut count = vec![0usize; m.generators.len()];
        for g in &m.grain {
            count[*g as usize] += 1;
        }
        let inside = |q: &Vec3| (0..dims).all(|d| q[d].abs() < 0.5 * l - a);
        let vols: Vec<f64> = m
            .generators
            .iter()
            .zip(&count)
            .filter(|(q, _)| inside(q))
            .map(|(_, c)| *c as f64 * dx.powi(dims as i32))
            .collect();
        let n = vols.len() as f64;
        let mean = vols.iter().sum::<f64>() / n;
        let cv = (vols.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / mean;
        let expect = 0.5 * a.powi(dims as i32);
        let eq = |v: f64| {
            if dims == 3 {
                (6.0 * v / std::f64::consts::PI).cbrt()
            } else {
                (4.0 * v / std::f64::consts::PI).sqrt()
            }
        };
        let mean_d = vols.iter().map(|v| eq(*v)).sum::<f64>() / n;
        println!(
            "{dims}-D: {} particles in {secs:.2} s, {} interior grains, mean volume {mean:.4e} \
             (a^d/2 = {expect:.4e}, {:+.2} %), CV {cv:.3}, mean equivalent diameter {:.3} mm \
             ({:.3} a; of the mean volume {:.3} a)",
            pts.len(),
            vols.len(),
            100.0 * (mean / expect - 1.0),
            1e3 * mean_d,
            mean_d / a,
            eq(expect) / a
        );
        assert!(vols.len() >= 100, "{dims}-D: too few interior grains");
        assert!((mean / expect - 1.0).abs() < 0.05, "{dims}-D: mean volume");
    }
}

/// The granite mix of the N1-2 case (feldspar : quartz : biotite = 0.6 : 0.3 : 0.1,
/// `fraction_tolerance` 0.01): every realised fraction by specimen particle count
/// within the tolerance of its target (the redraw's guarantee, checked here on
/// the built state rather than on the draw's own bookkeeping), the platen
/// particles carrying valid mineral indices, the per-particle mass being the
/// mineral's ρ0 dx² t, and `summary.json`'s `mineral_fractions` equal to the same
/// numbers.
#[test]
fn realised_fractions_within_tolerance() {
    let c = case(&case_file("ucs-2d-n1-2.json"), &[]);
    let scene = Scene::new(&c);
    let s = rocksph::setup::try_build(&c).expect("build");
    let f = realised_fractions(&s.material, &s.group, scene.materials.len());
    println!("realised {f:?} (targets 0.6, 0.3, 0.1; tolerance 0.01)");
    for (r, t) in f.iter().zip([0.6, 0.3, 0.1]) {
        assert!((r - t).abs() <= 0.01, "fraction {r} vs {t}");
    }
    assert!(s.material.iter().all(|m| (*m as usize) < 3));
    let dx = c.particles.spacing;
    for i in 0..s.len() {
        let rho0 = scene.materials[s.material[i] as usize].density;
        assert_eq!(s.rho[i], rho0);
        assert!((s.mass[i] / (rho0 * dx * dx * c.thickness) - 1.0).abs() < 1e-12);
    }
    let summary = microstructure::mineral_fractions(&c, &s).expect("voronoi");
    assert_eq!(summary["feldspar"], f[0]);
    assert_eq!(summary["quartz"], f[1]);
    assert_eq!(summary["biotite"], f[2]);
    // The mineral constants reached the scene: quartz has the handbook K and G.
    let q = &scene.materials[1];
    assert!((q.bulk_modulus / 37e9 - 1.0).abs() < 1e-12);
    assert!((q.shear_modulus / 44e9 - 1.0).abs() < 1e-12);
    // Its strengths: the granite preset's times quartz's relative strength 7/6
    // (the ratio of the Mohs hardness of quartz and orthoclase, presets.rs).
    assert_eq!(
        q.compressive_strength,
        157e6 * (7.0 / 6.0),
        "granite σc times the quartz factor"
    );
    assert_eq!(q.tensile_strength, 16.1e6 * (7.0 / 6.0));
    assert_eq!(
        scene.max_sound_speed(),
        scene
            .materials
            .iter()
            .map(|m| m.sound_speed)
            .fold(0.0, f64::max)
    );
}

/// Determinism: the same case and seed give bit-identical `material` and
/// `strength_factor` arrays; another seed gives different ones. Within a mineral
/// the strength factors follow that mineral's Weibull shape: the spread of quartz
/// (m = 5) is far larger than that of feldspar (m = 50) (sample standard deviations
/// of Weibull(m, 1): 0.229 and 0.026).
#[test]
fn same_seed_same_microstructure() {
    let json = case_file("ucs-2d-n1-2.json");
    let a = rocksph::setup::try_build(&case(&json, &[])).expect("build");
    let b = rocksph::setup::try_build(&case(&json, &[])).expect("build");
    let c = rocksph::setup::try_build(&case(&json, &["heterogeneity.seed=2"])).expect("build");
    assert_eq!(a.material, b.material);
    assert_eq!(a.strength_factor, b.strength_factor);
    assert_ne!(a.material, c.material);
    assert_ne!(a.strength_factor, c.strength_factor);
    let sd = |k: u32| {
        let w: Vec<f64> = (0..a.len())
            .filter(|&i| a.material[i] == k)
            .map(|i| a.strength_factor[i])
            .collect();
        let m = w.iter().sum::<f64>() / w.len() as f64;
        (w.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (w.len() - 1) as f64).sqrt()
    };
    let (sf, sq) = (sd(0), sd(1));
    println!("strength factor sd: feldspar {sf:.4} (m 50: 0.0253), quartz {sq:.4} (m 5: 0.2103)");
    assert!((sf / 0.0253 - 1.0).abs() < 0.10 && (sq / 0.2103 - 1.0).abs() < 0.10);
}

/// The same microstructure on both backends: the state uploaded to the GPU stepper
/// and downloaded again carries the identical `material` array, and the strength
/// factors within f32 rounding (relative 1e-7: the GPU stores them in f32). Skips
/// loudly without an adapter unless ROCKSPH_REQUIRE_GPU=1.
#[test]
fn same_microstructure_on_both_backends() {
    let Some(ctx) = gpu_common::gpu() else {
        return;
    };
    let c = case(&case_file("ucs-2d-n1-2.json"), &[]);
    let scene = Scene::new(&c);
    let s = rocksph::setup::try_build(&c).expect("build");
    let mut g = rocksph::gpu::GpuStepper::new(&ctx, &scene).expect("gpu stepper");
    g.upload(&s).expect("upload");
    let d = g.download().expect("download");
    assert_eq!(d.material, s.material);
    let worst = s
        .strength_factor
        .iter()
        .zip(&d.strength_factor)
        .map(|(a, b)| ((a - b) / a).abs())
        .fold(0.0, f64::max);
    println!("strength factor round trip: largest relative difference {worst:.2e}");
    assert!(worst < 1e-7);
}

/// An elastic bi-material block: quartz and biotite grains (50 : 50, a = 2 mm,
/// δ = 0.5 mm, ~70 grains) in a 12 x 24 mm plane-strain block (dx = 0.5 mm, 1152
/// particles) compressed slowly (1 /s) between laterally free platens. The apparent
/// modulus (slope of `stress_avg` against `strain` after 2.4 ramp times, as in
/// the homogeneous modulus test) must lie between the Reuss bound `1/Σ f_k/E'_k` (uniform
/// stress trial field) and the Voigt bound `min_t Σ f_k W_k(t)` (uniform strain
/// trial field ε_yy = 1, ε_xx = -t: the energy principles' bounds for these
/// boundary conditions), E' = E/(1-ν²) and W_k the plane-strain strain energy
/// 2W = λ(1-t)² + 2G(1+t²), with the realised fractions. The bounds are 18 % apart
/// for this pair, while the homogeneous modulus test passes within 3 %, so a
/// correct multi-material path lands well inside. No spurious separation at the
/// interfaces: the largest stretch (relative length change) of an initially
/// adjacent particle pair (|x0_i − x0_j| ≤ 1.5 dx) across a mineral boundary must
/// stay below 5 times the final axial strain and below 1.5 times the largest
/// stretch of a pair within one mineral (the heterogeneous elastic field alone
/// stretches pairs by a few times the strain; a gap of even 1 % of dx would be a
/// stretch of 1e-2, ~50 times the strain here), and no specimen particle moves
/// faster than 5 v0 relative to the specimen's mean velocity (a particle torn off
/// an interface would move at a fraction of c, 1e5 v0, and the guard allows c).
/// Frictionless platens must not push the block sideways: its lateral rigid-body
/// velocity (mass-weighted mean) stays below v0 / 4. Before the platens mirrored
/// the face shear (`cpu::boundary`) the block drifted at 1.7 m/s = 140 v0 by the
/// end: the free platens transmitted the extrapolated shear of a specimen that is
/// not mirror-symmetric. Measured after: 0.0021 m/s = 0.17 v0, a discretisation
/// residual (a specimen particle's own shear differs from the mirrored mean of
/// its neighbours, and the viscosity acts against the platens' single ghost
/// velocity); the bound v0 / 4 was set after that measurement, 500 times below
/// the old drift.
#[test]
fn bimaterial_block_between_voigt_and_reuss() {
    let json = r#"{
      "name": "bimaterial-2d",
      "dimension": "2d-plane-strain",
      "geometry": { "shape": "box", "size": [0.012, 0.024] },
      "particles": { "spacing": 5.0e-4, "h_over_dx": 1.0 },
      "material": { "preset": "granite", "model": "elastic" },
      "heterogeneity": { "kind": "voronoi", "grain_size": 0.002, "jitter": 0.0005,
        "seed": 5, "fraction_tolerance": 0.03,
        "minerals": [ { "mineral": "quartz", "fraction": 0.5, "weibull_shape": 10 },
                      { "mineral": "biotite", "fraction": 0.5, "weibull_shape": 10 } ] },
      "loading": { "kind": "platens", "v0": 0.012, "ramp_time": 5.0e-5, "lateral": "free" },
      "run": { "end_time": 2.2e-4 },
      "output": { "history_every": 20, "vtk_every": 0 }
    }"#;
    let c = case(json, &[]);
    let scene = Scene::new(&c);
    let s0 = rocksph::setup::try_build(&c).expect("build");
    let f = realised_fractions(&s0.material, &s0.group, 2);
    let e_p: Vec<f64> = scene
        .materials
        .iter()
        .map(|m| m.youngs_modulus / (1.0 - m.poisson_ratio * m.poisson_ratio))
        .collect();
    let reuss = 1.0 / (f[0] / e_p[0] + f[1] / e_p[1]);
    let w = |t: f64| -> f64 {
        scene
            .materials
            .iter()
            .zip(&f)
            .map(|(m, fk)| {
                fk * (Elastic::of(m).lambda() * (1.0 - t) * (1.0 - t)
                    + 2.0 * m.shear_modulus * (1.0 + t * t))
            })
            .sum()
    };
    // W is quadratic in t: the minimum where dW/dt = 0.
    let (a2, a1) = scene
        .materials
        .iter()
        .zip(&f)
        .fold((0.0, 0.0), |acc, (m, fk)| {
            (
                acc.0 + fk * (Elastic::of(m).lambda() + 2.0 * m.shear_modulus),
                acc.1 + fk * Elastic::of(m).lambda(),
            )
        });
    let voigt = w(a1 / a2);
    let arith = f[0] * e_p[0] + f[1] * e_p[1];

    let t = std::time::Instant::now();
    let r =
        rocksph::tools::run::run_case(&c, cpu(&scene).as_mut(), &Default::default()).expect("run");
    let secs = t.elapsed().as_secs_f64();
    // As the homogeneous modulus helper (tests/common/elastic.rs): the slope after
    // 2.4 ramp times.
    let t_fit = 2.4 * c.loading.ramp_time();
    let h: Vec<_> = r.history.iter().filter(|h| h.time > t_fit).collect();
    let e = slope(
        &h.iter().map(|h| h.strain).collect::<Vec<_>>(),
        &h.iter().map(|h| h.stress_avg).collect::<Vec<_>>(),
    );
    let s = &r.final_state;
    let strain = r.history.last().expect("history").strain;
    let dx = c.particles.spacing;
    let (mut across, mut within) = (0.0f64, 0.0f64);
    let spec: Vec<usize> = (0..s.len())
        .filter(|&i| s.group[i] == Group::Specimen)
        .collect();
    for &i in &spec {
        for &j in &spec {
            let d0 = ((s.x0[i][0] - s.x0[j][0]).powi(2) + (s.x0[i][1] - s.x0[j][1]).powi(2)).sqrt();
            if j <= i || d0 > 1.5 * dx {
                continue;
            }
            let d = ((s.x[i][0] - s.x[j][0]).powi(2) + (s.x[i][1] - s.x[j][1]).powi(2)).sqrt();
            let stretch = d / d0 - 1.0;
            if s.material[i] != s.material[j] {
                across = across.max(stretch);
            } else {
                within = within.max(stretch);
            }
        }
    }
    // The specimen's rigid-body velocity (mass-weighted mean), checked and removed
    // before the speed check: see the test's doc.
    let mtot: f64 = spec.iter().map(|&i| s.mass[i]).sum();
    let vbar: Vec<f64> = (0..2)
        .map(|d| spec.iter().map(|&i| s.mass[i] * s.v[i][d]).sum::<f64>() / mtot)
        .collect();
    let vmax = spec
        .iter()
        .map(|&i| (s.v[i][0] - vbar[0]).hypot(s.v[i][1] - vbar[1]))
        .fold(0.0, f64::max);
    println!(
        "fractions {f:?}; E' quartz {:.4e}, biotite {:.4e}; apparent modulus {e:.4e}; \
         Reuss {reuss:.4e}, Voigt {voigt:.4e} (Σ f E' = {arith:.4e}); final strain {strain:.3e}; \
         largest stretch across interfaces {across:.3e}, within a mineral {within:.3e}; \
         max |v - v_mean| {vmax:.4e} (v0 {}), rigid-body v_mean {vbar:.4?}; {secs:.1} s",
        e_p[0],
        e_p[1],
        c.loading.v0()
    );
    assert!(
        e > reuss && e < voigt,
        "modulus {e} outside [{reuss}, {voigt}]"
    );
    assert!(
        across < 5.0 * strain.abs() && across < 1.5 * within,
        "interface pair stretched by {across} (within a mineral {within})"
    );
    assert!(vmax < 5.0 * c.loading.v0(), "max |v - v_mean| {vmax}");
    assert!(
        vbar[0].abs() < 0.25 * c.loading.v0(),
        "lateral drift {} m/s",
        vbar[0]
    );
}

/// Case validation of the `voronoi` block: each error names the field (an unknown
/// mineral name is a serde error inside the internally tagged `heterogeneity`
/// enum, whose path serde reports only as `heterogeneity`; the message names the
/// value and the allowed presets).
#[test]
fn voronoi_validation_names_the_field() {
    let json = case_file("ucs-2d-n1-2.json");
    for (set, field) in [
        (
            "heterogeneity.minerals.0.fraction=0.5",
            "heterogeneity.minerals",
        ),
        ("heterogeneity.jitter=0.002", "heterogeneity.jitter"),
        ("heterogeneity.grain_size=-1", "heterogeneity.grain_size"),
        ("heterogeneity.minerals.1.mineral=garnet", "garnet"),
        (
            "heterogeneity.minerals.1.mineral=feldspar",
            "heterogeneity.minerals[1].mineral",
        ),
        (
            "heterogeneity.minerals.2.density=-5",
            "heterogeneity.minerals[2].density",
        ),
    ] {
        let err = rocksph::case::Case::from_json(&json, &[set.to_string()])
            .expect_err(set)
            .to_string();
        println!("{set}: {err}");
        assert!(err.contains(field), "{set}: {err}");
    }
}

/// The strength factors of `json` with `sets` and `heterogeneity.reference_spacing`
/// set to `reference` (absent where `None`).
fn factors_with_reference(json: &str, sets: &[&str], reference: Option<f64>) -> Vec<f64> {
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    if let Some(r) = reference {
        sets.push(format!("heterogeneity.reference_spacing={r}"));
    }
    let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
    rocksph::setup::try_build(&case(json, &sets))
        .expect("build")
        .strength_factor
}

/// Weakest-link volume scaling of the strength factors
/// (`heterogeneity.reference_spacing`; Weibull 1939/1951: σ0(V) = σ0(V_ref)
/// (V_ref/V)^{1/m}), for model I (one shape) and model II (one shape per mineral,
/// own microstructure and cut from a parent), 2-D and 3-D. Compared against the
/// unscaled draw of the same case, exactly (no tolerance: the scaling is one
/// multiplication per particle, and the claims are bit-level):
/// - absent, or equal to the spacing: the factors are bit for bit the unscaled
///   ones ((dx/dx)^{D/m} = 1 exactly);
/// - twice the spacing: every factor is the unscaled one × 2^{D/m_k}, m_k the
///   shape of the particle's mineral, D = 2 in 2-D (the slab thickness cancels
///   from V_ref/V) and 3 in 3-D; `reference / dx` is exactly 2 in floating point.
#[test]
fn weakest_link_scaling_of_the_strength_factors() {
    let weibull_3d = r#"heterogeneity={"kind":"weibull","shape":7,"seed":3}"#;
    let cut_3d = case_file("ucs-3d-granite-sample1-coarse.json");
    let scenes: [(&str, String, Vec<&str>); 5] = [
        (
            "2-D weibull",
            case_file("ucs-2d-weibull-m5.json"),
            vec!["particles.spacing=1e-3"],
        ),
        (
            "2-D voronoi",
            case_file("ucs-2d-n1-2.json"),
            vec!["particles.spacing=8e-4"],
        ),
        (
            "2-D voronoi cut",
            case_file("ucs-2d-n1-2-cut.json"),
            vec!["particles.spacing=8e-4"],
        ),
        (
            "3-D weibull",
            case_file("ucs-3d-cylinder.json"),
            vec![weibull_3d, "particles.spacing=4e-3"],
        ),
        ("3-D voronoi cut", cut_3d, vec![]),
    ];
    for (name, json, sets) in &scenes {
        let c = case(json, sets);
        let dx = c.particles.spacing;
        let dims = c.dimension.dims() as f64;
        let shapes = c.heterogeneity.strength_shapes();
        let material = rocksph::setup::try_build(&c).expect("build").material;
        let base = factors_with_reference(json, sets, None);
        assert_eq!(
            base,
            factors_with_reference(json, sets, Some(dx)),
            "{name}: reference = spacing changes the factors"
        );
        let scaled = factors_with_reference(json, sets, Some(2.0 * dx));
        let mut minerals_seen = std::collections::BTreeSet::new();
        for (i, ((w0, w), k)) in base.iter().zip(&scaled).zip(&material).enumerate() {
            let m = shapes[*k as usize];
            assert_eq!(*w, w0 * 2f64.powf(dims / m), "{name}: particle {i} (m {m})");
            minerals_seen.insert(*k);
        }
        println!(
            "{name}: {} particles, shapes {shapes:?}, factors x 2^(D/m) = {:?}",
            base.len(),
            shapes
                .iter()
                .map(|m| 2f64.powf(dims / m))
                .collect::<Vec<_>>()
        );
        assert_eq!(
            minerals_seen.len(),
            shapes.len(),
            "{name}: every mineral present"
        );
        // summary.json's Weibull law (the histogram's analytic density) carries
        // the same factor on its scale.
        let scale = |r: Option<f64>| -> Vec<f64> {
            let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
            sets.extend(r.map(|r| format!("heterogeneity.reference_spacing={r}")));
            let sets: Vec<&str> = sets.iter().map(String::as_str).collect();
            rocksph::output::summary::materials(&case(json, &sets))
                .expect("heterogeneous")
                .iter()
                .map(|m| m.weibull_scale)
                .collect()
        };
        for ((l0, l), m) in scale(None).iter().zip(scale(Some(2.0 * dx))).zip(&shapes) {
            assert_eq!(l, l0 * 2f64.powf(dims / m), "{name}: summary scale (m {m})");
        }
    }
}

/// Validation of `heterogeneity.reference_spacing` on both models: zero and
/// negative values are refused with an error naming the field and the range.
#[test]
fn reference_spacing_validation_names_the_field() {
    for file in ["ucs-2d-n1-2.json", "ucs-2d-weibull-m5.json"] {
        let json = case_file(file);
        for v in ["0", "-4e-4"] {
            let set = format!("heterogeneity.reference_spacing={v}");
            let err = rocksph::case::Case::from_json(&json, std::slice::from_ref(&set))
                .expect_err(&set)
                .to_string();
            println!("{file} {set}: {err}");
            assert!(
                err.contains("heterogeneity.reference_spacing") && err.contains("(0, +inf)"),
                "{file} {set}: {err}"
            );
        }
    }
}
