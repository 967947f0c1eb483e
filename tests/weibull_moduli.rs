//! Heterogeneity model I's optional moduli scatter (issue 4 item 2; MODEL.md 10.1
//! [choice]): `"heterogeneity": {"kind": "weibull", ..., "moduli": {"shape": m}}`
//! multiplies each particle's K and G by its own Weibull factor f_i (unit mean by
//! default), from a stream of the seed independent of the strength factors.
//! The GPU twin is held against the CPU reference in tests/gpu_damage.rs.

mod common;

use common::{case, case_file, slope};
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions};
use rocksph::state::{Group, Scene};

/// The elastic modulus block (cases/elastic-modulus-2d.json: plane stress,
/// 16 x 32 particles at dx = 1 mm, platens at 1 /s).
fn block() -> String {
    case_file("elastic-modulus-2d.json")
}

const WEIBULL: &str = r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 3}"#;
const WEIBULL_MODULI: &str =
    r#"heterogeneity={"kind": "weibull", "shape": 5, "seed": 3, "moduli": {"shape": 3}}"#;

/// The factors: the strength factors are the same with or without the moduli
/// scatter (separate streams), the modulus factors are reproducible from the seed,
/// not all equal, and have unit mean (sample mean of the 512 specimen and 64
/// platen particles within 4 standard errors of 1: the Weibull m = 3 coefficient of
/// variation is 0.363, so the standard error is 0.363/√576 = 0.015).
#[test]
fn factors_are_seeded_unit_mean_and_independent_of_the_strengths() {
    let json = block();
    let plain = rocksph::setup::try_build(&case(&json, &[WEIBULL])).expect("build");
    let with = rocksph::setup::try_build(&case(&json, &[WEIBULL_MODULI])).expect("build");
    let again = rocksph::setup::try_build(&case(&json, &[WEIBULL_MODULI])).expect("build");
    assert_eq!(plain.strength_factor, with.strength_factor);
    assert!(plain.modulus_factor.iter().all(|f| *f == 1.0));
    assert_eq!(with.modulus_factor, again.modulus_factor);
    assert_ne!(with.modulus_factor, with.strength_factor);
    let n = with.len() as f64;
    let mean = with.modulus_factor.iter().sum::<f64>() / n;
    let se = 0.363 / n.sqrt();
    assert!(
        (mean - 1.0).abs() < 4.0 * se,
        "mean factor {mean} (se {se})"
    );
    assert!(Scene::new(&case(&json, &[WEIBULL_MODULI])).moduli_vary);
    assert!(!Scene::new(&case(&json, &[WEIBULL])).moduli_vary);
}

/// A shape below 2 is refused, naming the field and the range.
#[test]
fn shape_out_of_range_is_named() {
    let sets = vec![
        r#"heterogeneity={"kind": "weibull", "shape": 5, "moduli": {"shape": 1.5}}"#.to_string(),
    ];
    let e = rocksph::case::Case::from_json(&block(), &sets)
        .expect_err("shape 1.5 refused")
        .to_string();
    assert!(e.contains("heterogeneity.moduli.shape"), "{e}");
    assert!(e.contains("[2"), "{e}");
}

/// The elastic block with the moduli scatter (m = 3) against the same block
/// homogeneous, on the CPU reference:
/// - its apparent modulus, relative to the homogeneous block's (which removes the
///   discretisation error common to both), lies between the Reuss bound (the
///   harmonic mean of f_i: uniform stress) and the Voigt bound (the arithmetic
///   mean: uniform strain) of this realisation's specimen factors, which hold
///   for any arrangement of isotropic phases of one Poisson's ratio;
/// - the first time step is set by the stiffest particle:
///   Δt = cfl h / (c √f_max) to round-off (the particles start at rest), which
///   checks that the wave speed of the time step is per particle.
#[test]
fn effective_modulus_between_reuss_and_voigt_and_dt_from_the_stiffest() {
    let json = block();
    let run = |sets: &[&str]| {
        let c = case(&json, sets);
        let scene = Scene::new(&c);
        let s0 = rocksph::setup::try_build(&c).expect("build");
        let mut st = CpuStepper::new(&scene);
        let r = run_from(&scene, s0.clone(), &mut st, &RunOptions::default()).expect("run");
        let t_fit = 2.4 * c.loading.ramp_time();
        let h: Vec<_> = r.history.iter().filter(|h| h.time > t_fit).collect();
        let e = slope(
            &h.iter().map(|h| h.strain).collect::<Vec<_>>(),
            &h.iter().map(|h| h.stress_avg).collect::<Vec<_>>(),
        );
        (e, r, s0, scene)
    };
    let (e_hom, _, _, _) = run(&[]);
    let (e_het, r, s0, scene) = run(&[WEIBULL_MODULI]);
    let f: Vec<f64> = (0..s0.len())
        .filter(|&i| s0.group[i] == Group::Specimen)
        .map(|i| s0.modulus_factor[i])
        .collect();
    let n = f.len() as f64;
    let voigt = f.iter().sum::<f64>() / n;
    let reuss = n / f.iter().map(|x| 1.0 / x).sum::<f64>();
    let ratio = e_het / e_hom;
    let f_max = s0.modulus_factor.iter().copied().fold(0.0, f64::max);
    let c0 = scene.materials[0].sound_speed;
    let dt_want = scene.numerics.cfl * scene.h / (c0 * f_max.sqrt());
    let dt_first = r.history.first().expect("history").dt;
    println!(
        "apparent modulus: homogeneous {e_hom:.4e}, scattered {e_het:.4e}, ratio {ratio:.4}; \
         Reuss {reuss:.4}, Voigt {voigt:.4} (specimen factors); f_max {f_max:.3}; \
         first dt {dt_first:.6e} s, cfl h/(c sqrt f_max) {dt_want:.6e} s"
    );
    assert!(
        ratio > reuss && ratio < voigt,
        "modulus ratio {ratio} outside [{reuss}, {voigt}]"
    );
    assert!(
        (dt_first / dt_want - 1.0).abs() < 1e-9,
        "first dt {dt_first} vs {dt_want}"
    );
}

/// The factors are part of the checkpoint: a state written and read back keeps
/// them bit for bit.
#[test]
fn checkpoint_keeps_the_factors() {
    let c = case(&block(), &[WEIBULL_MODULI]);
    let s = rocksph::setup::try_build(&c).expect("build");
    let dir = std::env::temp_dir().join(format!("rocksph-moduli-ckp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let header = rocksph::driver::checkpoint::Header {
        case: c.clone(),
        driver: Default::default(),
        snapshots: vec![],
        backend: "cpu".into(),
        particles: s.len(),
    };
    rocksph::driver::checkpoint::write(&dir, &header, &s).expect("write");
    let (_, back) = rocksph::driver::checkpoint::read(&dir).expect("read");
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(back.modulus_factor, s.modulus_factor);
    assert_eq!(back, s);
}
