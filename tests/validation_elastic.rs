//! Whole-run elastic validation of the CPU reference path (issue 2): the elastic
//! wave, the elastic modulus and Poisson's ratio, and the elastic Brazilian disc,
//! each against its analytic value. The helpers take any `Stepper`, so the GPU
//! tests run the same checks.

mod common;
use common::*;
use rocksph::cpu::CpuStepper;
use rocksph::state::{Group, Scene, StepControl, Stepper};

/// Measured wave speed and first platen stress.
struct Wave {
    speed: f64,
    first_stress: f64,
}

/// Run the wave scene on `stepper`; time the middle of the front (axial particle
/// speed crossing v0/2) at interior probes on the centre line at depths L/4 and
/// L/2 - 4 dx below the top face, and average `stress_avg` over
/// t ∈ [0.3, 0.8] L/c, before the opposite front arrives at t = L/c.
fn wave(stepper: &mut dyn Stepper, json: &str) -> Wave {
    let c = case(json, &[]);
    let scene = Scene::new(&c);
    let state = rocksph::setup::build(&c);
    let dx = scene.dx;
    let l = scene.specimen_length;
    let v0 = c.loading.v0();
    let c_l = scene.materials[0].sound_speed;
    let ax = scene.load_axis;
    let top = l / 2.0;
    let depths = [l / 4.0, l / 2.0 - 4.0 * dx];
    // Probes: specimen particles within half a spacing of the centre line at each depth.
    let probes: Vec<Vec<usize>> = depths
        .iter()
        .map(|d| {
            (0..state.len())
                .filter(|&i| {
                    state.group[i] == Group::Specimen
                        && state.x0[i][0].abs() < 2.0 * dx
                        && (state.x0[i][ax] - (top - d)).abs() < 0.51 * dx
                })
                .collect()
        })
        .collect();
    assert!(probes.iter().all(|p| !p.is_empty()));
    stepper.upload(&state).expect("upload");
    let dt = 0.3 * scene.h / c_l;
    let mut t = 0.0;
    let mut crossing = [f64::NAN; 2];
    let mut prev = [0.0f64; 2];
    let (mut s_sum, mut s_n) = (0.0, 0.0);
    let end = 0.9 * l / c_l;
    while t < end {
        stepper
            .advance(&[StepControl {
                dt,
                time: t,
                boundary_speed: v0,
                confinement: 0.0,
            }])
            .expect("advance");
        t += dt;
        let s = stepper.download().expect("download");
        for k in 0..2 {
            let v = -probes[k].iter().map(|&i| s.v[i][ax]).sum::<f64>() / probes[k].len() as f64;
            if crossing[k].is_nan() && v >= 0.5 * v0 {
                // Linear interpolation of the crossing time within the step.
                crossing[k] = t - dt * (v - 0.5 * v0) / (v - prev[k]);
            }
            prev[k] = v;
        }
        if t > 0.3 * l / c_l && t < 0.8 * l / c_l {
            let d = stepper.diagnostics().expect("diagnostics");
            let a = scene.cross_section;
            s_sum += 0.5 * (d.force_top[ax] - d.force_bottom[ax]) / a;
            s_n += 1.0;
        }
    }
    Wave {
        speed: (depths[1] - depths[0]) / (crossing[1] - crossing[0]),
        first_stress: s_sum / s_n,
    }
}

/// Elastic wave (issue 2): the front speed against `c = sqrt((K + 4G/3)/ρ)` within
/// 3 % (the front is smeared over a few h; timing its middle at two depths
/// cancels the smearing to first order), and the first platen stress against
/// `ρ c v0` within 2 %.
#[test]
fn elastic_wave_speed_and_platen_stress() {
    let json = case_file("elastic-wave-2d.json");
    let c = case(&json, &[]);
    let scene = Scene::new(&c);
    let mut cpu = CpuStepper::new(&scene);
    let w = wave(&mut cpu, &json);
    let mat = &scene.materials[0];
    let c_l = ((mat.bulk_modulus + 4.0 / 3.0 * mat.shear_modulus) / mat.density).sqrt();
    let rcv = mat.density * c_l * c.loading.v0();
    println!("wave speed {:.1} m/s (analytic {c_l:.1}), first platen stress {:.4e} Pa (rho c v0 = {rcv:.4e})", w.speed, w.first_stress);
    assert!(
        (w.speed / c_l - 1.0).abs() < 0.03,
        "wave speed {} vs {c_l}",
        w.speed
    );
    assert!(
        (w.first_stress / rcv - 1.0).abs() < 0.02,
        "platen stress {} vs {rcv}",
        w.first_stress
    );
}

/// Apparent modulus (slope of `stress_avg` against `strain` after the ramp) and
/// lateral-to-axial strain ratio (from the mean lateral displacement of the
/// outermost columns in the middle half of the height).
fn modulus(json: &str, sets: &[&str]) -> (f64, f64) {
    let c = case(json, sets);
    let r = run_cpu(&c);
    let scene = Scene::new(&c);
    let t_fit = 2.4 * c.loading.ramp_time();
    let h: Vec<_> = r.history.iter().filter(|h| h.time > t_fit).collect();
    let e = slope(
        &h.iter().map(|h| h.strain).collect::<Vec<_>>(),
        &h.iter().map(|h| h.stress_avg).collect::<Vec<_>>(),
    );
    let s = &r.final_state;
    let ax = scene.load_axis;
    let half_w = match &c.geometry {
        rocksph::case::Geometry::Box { size } => 0.5 * size[0],
        _ => unreachable!("modulus scenes are boxes"),
    };
    let mid = 0.25 * scene.specimen_length;
    let mean_dx = |side: f64| {
        let sel: Vec<usize> = (0..s.len())
            .filter(|&i| {
                s.group[i] == Group::Specimen
                    && s.x0[i][ax].abs() < mid
                    && side * s.x0[i][0] > half_w - scene.dx
            })
            .collect();
        sel.iter().map(|&i| s.x[i][0] - s.x0[i][0]).sum::<f64>() / sel.len() as f64
    };
    let lateral = (mean_dx(1.0) - mean_dx(-1.0)) / (2.0 * half_w - scene.dx);
    let last = r.history.last().expect("history");
    (e, lateral / last.strain)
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
        let (e_full, r_full) = modulus(&json, &[&set]);
        let (e_none, r_none) = modulus(&json, &[&set, "numerics.kernel_correction=none"]);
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
    let (e, r) = modulus(&json, &[]);
    println!(
        "3d: E {e:.4e} ({:+.2} %), ratio {r:.4} (expected {:.4e}, {})",
        100.0 * (e / mat.youngs_modulus - 1.0),
        mat.youngs_modulus,
        mat.poisson_ratio
    );
    assert!((e / mat.youngs_modulus - 1.0).abs() < 0.03);
    assert!((r / mat.poisson_ratio - 1.0).abs() < 0.10);
}

/// Centre stress of the elastic Brazilian disc and `P`, the mean platen force.
fn disc_centre(json: &str, sets: &[&str]) -> (f64, f64, f64) {
    let c = case(json, sets);
    let r = run_cpu(&c);
    let s = &r.final_state;
    let i = (0..s.len())
        .min_by(|&a, &b| {
            let ra = s.x0[a][0].hypot(s.x0[a][1]);
            let rb = s.x0[b][0].hypot(s.x0[b][1]);
            ra.total_cmp(&rb)
        })
        .expect("particles");
    let last = r.history.last().expect("history");
    let p = 0.5 * (last.force_top + last.force_bottom);
    let st = s.stress(i);
    (p, st[0], st[1])
}

/// Elastic Brazilian disc (issue 2; MODEL.md 8): the default scene (D = 30 mm,
/// dx = 0.5 mm, 2α = 10° loaded arcs, 10 /s). At the centre σ_xx against the
/// Hondros value 0.990 · 2P/(πDt) within 3 % and σ_yy/σ_xx against -3.020 within
/// 2 % (the tolerances), with P the measured platen force at the same time.
#[test]
fn brazilian_disc_hondros() {
    let json = rocksph::case::DEFAULT_CASE;
    let c = case(json, &[]);
    let d = match c.geometry {
        rocksph::case::Geometry::Disc { diameter } => diameter,
        _ => unreachable!(),
    };
    for corr in ["full", "none"] {
        let (p, sxx, syy) = disc_centre(json, &[&format!("numerics.kernel_correction={corr}")]);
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
