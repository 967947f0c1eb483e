//! Whole-run elastic validation of the CPU reference path (issue 2): the elastic
//! wave, the elastic modulus and Poisson's ratio, and the elastic Brazilian disc,
//! each against its analytic value. The helpers take any `Stepper`, so the GPU
//! tests run the same checks.

mod common;
use common::elastic::{assert_profile_bounds, disc_centre, disc_profile, modulus, wave};
use common::*;
use rocksph::cpu::CpuStepper;
use rocksph::state::{Scene, Stepper};

fn cpu(scene: &Scene) -> Box<dyn Stepper> {
    Box::new(CpuStepper::new(scene))
}

/// Elastic wave (issue 2): the front speed against `c = sqrt((K + 4G/3)/ρ)` within
/// 0.5 %, and the first platen stress against `ρ c v0` within 2 %. The speed is
/// the fit of the front's middle (v0/2) crossing times over every lattice row from
/// L/8 to 3L/8 (`study::benchmarks::wave`); measured +0.047 % here and 0.007-0.12 %
/// at dx = 0.35-1 mm in the convergence study (VALIDATION.md), so 0.5 % is ten
/// times the measurement's scatter and well under the 1.3 % bias of the
/// uncorrected kernel, which this test would therefore catch. The stress keeps 2 %:
/// the platen's first plateau rings (measured −1.0 %).
#[test]
fn elastic_wave_speed_and_platen_stress() {
    let json = case_file("elastic-wave-2d.json");
    let c = case(&json, &[]);
    let scene = Scene::new(&c);
    let w = wave(&cpu, &json);
    let mat = &scene.materials[0];
    let c_l = ((mat.bulk_modulus + 4.0 / 3.0 * mat.shear_modulus) / mat.density).sqrt();
    let rcv = mat.density * c_l * c.loading.v0();
    println!("wave speed {:.1} m/s (analytic {c_l:.1}), first platen stress {:.4e} Pa (rho c v0 = {rcv:.4e})", w.speed, w.first_stress);
    assert!(
        (w.speed / c_l - 1.0).abs() < 0.005,
        "wave speed {} vs {c_l}",
        w.speed
    );
    assert!(
        (w.first_stress / rcv - 1.0).abs() < 0.02,
        "platen stress {} vs {rcv}",
        w.first_stress
    );
}

/// Elastic modulus (issue 2): slow platen compression (1 /s) of a free-sided block
/// 16 particles across with `kernel_correction: full`. Compared with the analytic
/// E (plane stress; thesis Table 3-2: 75.2 GPa) and E/(1-ν²) (plane strain) within
/// 3 %, and the strain ratio with ν (plane stress) and ν/(1-ν) (plane strain)
/// within 10 % (the tolerances). The plain-SPH figures are printed for
/// VALIDATION.md.
#[test]
fn elastic_modulus_2d() {
    let json = case_file("elastic-modulus-2d.json");
    let c = case(&json, &[]);
    let mat = c.material_properties();
    let (e, nu) = (mat.youngs_modulus, mat.poisson_ratio);
    for (dim, e_ref, r_ref) in [
        ("2d-plane-stress", e, nu),
        ("2d-plane-strain", e / (1.0 - nu * nu), nu / (1.0 - nu)),
    ] {
        let set = format!("dimension={dim}");
        let (e_full, r_full) = modulus(&cpu, &json, &[&set]);
        let (e_none, r_none) = modulus(&cpu, &json, &[&set, "numerics.kernel_correction=none"]);
        println!(
            "{dim}: full E {e_full:.4e} ({:+.2} %), ratio {r_full:.4} ({:+.2} %); none E {e_none:.4e} ({:+.2} %), ratio {r_none:.4}; expected {e_ref:.4e}, {r_ref:.4}",
            100.0 * (e_full / e_ref - 1.0),
            100.0 * (r_full / r_ref - 1.0),
            100.0 * (e_none / e_ref - 1.0)
        );
        assert!(
            (e_full / e_ref - 1.0).abs() < 0.03,
            "{dim}: E {e_full} vs {e_ref}"
        );
        assert!(
            (r_full / r_ref - 1.0).abs() < 0.10,
            "{dim}: ratio {r_full} vs {r_ref}"
        );
    }
}

/// Elastic modulus in 3-D: a 10 x 10 x 20-particle prism, E within 3 % and ν within
/// 10 % (as in 2-D; coarser, to keep the test short).
#[test]
fn elastic_modulus_3d() {
    let json = case_file("elastic-modulus-3d.json");
    let c = case(&json, &[]);
    let mat = c.material_properties();
    let (e, r) = modulus(&cpu, &json, &[]);
    println!(
        "3d: E {e:.4e} ({:+.2} %), ratio {r:.4} (expected {:.4e}, {})",
        100.0 * (e / mat.youngs_modulus - 1.0),
        mat.youngs_modulus,
        mat.poisson_ratio
    );
    assert!((e / mat.youngs_modulus - 1.0).abs() < 0.03);
    assert!((r / mat.poisson_ratio - 1.0).abs() < 0.10);
}

/// Elastic Brazilian disc (MODEL.md 8): cases/brazilian-2d-elastic.json (D = 30 mm,
/// dx = 0.5 mm, 2α = 10° loaded arcs, 10 /s). At the centre σ_xx against the
/// Hondros value 0.990 · 2P/(πDt) within 3 % and σ_yy/σ_xx against -3.020 within
/// 2 % (the tolerances), with P the measured platen force at the same time.
#[test]
fn brazilian_disc_hondros() {
    let json = include_str!("../cases/brazilian-2d-elastic.json");
    let c = case(json, &[]);
    let d = match c.geometry {
        rocksph::case::Geometry::Disc { diameter } => diameter,
        _ => unreachable!(),
    };
    for corr in ["full", "none"] {
        let (p, sxx, syy) =
            disc_centre(&cpu, json, &[&format!("numerics.kernel_correction={corr}")]);
        let hondros = 0.990 * 2.0 * p / (std::f64::consts::PI * d * c.thickness);
        println!(
            "{corr}: P {p:.4e} N, sxx {sxx:.4e} = {:.4} x Hondros, syy/sxx {:.4} (Hondros -3.020)",
            sxx / hondros,
            syy / sxx
        );
        if corr == "full" {
            assert!((sxx / hondros - 1.0).abs() < 0.03);
            assert!((syy / sxx / -3.020 - 1.0).abs() < 0.02);
        }
    }
}

/// σ_xx and σ_yy along the loaded diameter of the elastic disc against Hondros'
/// solution for the measured force (thesis §4.3.1; `rocksph study
/// hondros-profile`): the RMS differences over |y| ≤ R/2 within
/// `PROFILE_RMS_BOUNDS` at the case's dx = 0.5 mm (see there for the measured
/// values and why), and both smaller at 0.5 mm than at 0.707 mm (measured
/// 0.063 / 0.197 there): refining the lattice brings the profile to Hondros.
#[test]
fn brazilian_disc_hondros_profile() {
    let json = include_str!("../cases/brazilian-2d-elastic.json");
    let fine = disc_profile(&cpu, json, &[]);
    let (fx, fy) = assert_profile_bounds(&fine, "dx 0.5 mm");
    let coarse = disc_profile(&cpu, json, &["particles.spacing=7.07e-4"]);
    let (cx, cy, _) = coarse.rms_over_nominal(0.5);
    println!("dx 0.707 mm: σxx {cx:.4}, σyy {cy:.4}");
    assert!(
        fx < cx && fy < cy,
        "no convergence: {fx} {fy} at 0.5 mm, {cx} {cy} at 0.707 mm"
    );
}
