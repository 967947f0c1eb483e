//! Direct tension (`loading.direction = "tension"`) and the mean-pressure region
//! (`output.pressure_region`) on the CPU reference path; their GPU twins are in
//! tests/gpu_damage.rs.

mod common;

use common::{case, case_file, run_cpu};
use rocksph::case::{Case, Dimension, LoadDirection, PressureRegion};
use rocksph::physics::elastic::Elastic;
use rocksph::physics::strength::particle_strength;
use rocksph::physics::strength::Strength;
use rocksph::physics::stress_update::update_particle;

const SQRT_2_3: f64 = 0.816_496_580_927_726;

/// The uniaxial-tension yield of the stress-point model (MODEL.md 5.1-5.5), from
/// the crate's own surface: on the path σ = diag(0, σ, 0), σm = σ/3, the deviator
/// is on the tensile meridian (θ = 0) and `sqrt(2 J2) = sqrt(2/3) σ`; the intact
/// surface there is `r(σ/3, 0, D = 0) = rtc · sqrt(2/3) σc A (1 − σ/σt)^N`. The
/// shear surface is reached at the root of `sqrt(2/3) σ = r(σ/3, 0, 0)` if that
/// lies below σt; else the pressure cutoff `σm > pT = σt/3` fails the point at
/// σ = σt. Returns (the yield, whether it is the shear surface).
fn uniaxial_tension_yield(s: &Strength) -> (f64, bool) {
    let g = |sig: f64| SQRT_2_3 * sig - s.radius(sig / 3.0, 0.0, 0.0);
    let (mut lo, mut hi) = (0.0, s.sigma_t);
    if g(hi) < 0.0 {
        return (s.sigma_t, false);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (0.5 * (lo + hi), true)
}

fn tension_case(sets: &[&str]) -> Case {
    case(&case_file("tension-2d.json"), sets)
}

fn granite_strength(c: &Case) -> Strength {
    particle_strength(&c.material_properties(), 1.0)
}

/// The figure itself: for the Table 3-2 granite (σc = 157 MPa, σt = 16.1 MPa,
/// A = 0.1334, N = 0.8536, rtc = 0.5831) the shear surface is reached first, at
/// σ = rtc σc A (1 − σ/σt)^N = 7.2955 MPa (0.453 σt), well before the cutoff.
/// And the stress-point model reaches it on the plane-stress path the SPH block
/// follows: `update_particle` (2-D plane stress, σ_zz = 0 solved each step) under
/// the velocity gradient of uniaxial stress, L = diag(−ν, 1, ·) ε̇, yields (first
/// Δεp > 0 or cutoff) within one load step (2 kPa) of that figure, with σ_xx and
/// σ_zz staying zero.
#[test]
fn uniaxial_tension_yield_of_the_stress_point_model() {
    let c = tension_case(&[]);
    let st = granite_strength(&c);
    let (y, shear) = uniaxial_tension_yield(&st);
    eprintln!(
        "uniaxial-tension yield: {y:.6e} Pa ({:.4} σt), on the {}",
        y / st.sigma_t,
        if shear {
            "shear surface"
        } else {
            "pressure cutoff"
        }
    );
    assert!(shear, "the shear surface is reached before the cutoff");
    assert!((y / 7.2955e6 - 1.0).abs() < 1e-4, "yield {y}");

    let m = c.material_properties();
    let mat = Elastic::of(&m);
    let nu = m.poisson_ratio;
    // A load step of E ε̇ Δt = 2 kPa.
    let dt = 1e-8;
    let rate = 2e3 / (m.youngs_modulus * dt);
    let l = glam::DMat3::from_diagonal(glam::DVec3::new(-nu * rate, rate, 0.0));
    let (mut mean, mut dev, mut d) = (0.0, [0.0; 6], 0.0);
    let mut at_yield = None;
    for _ in 0..1_000_000 {
        let r = update_particle(
            Dimension::PlaneStress,
            mat,
            Some(&st),
            mean,
            &dev,
            d,
            &l,
            dt,
            false,
        );
        if r.plastic_increment > 0.0 || r.damage > d {
            at_yield = Some(mean + dev[1]);
            break;
        }
        (mean, dev, d) = (r.mean, r.dev, r.damage);
        assert!((mean + dev[0]).abs() < 1e-6 * st.sigma_c, "σ_xx stays 0");
        assert!((mean + dev[2]).abs() < 1e-6 * st.sigma_c, "σ_zz stays 0");
    }
    let s = at_yield.expect("the path yields");
    let step = m.youngs_modulus * rate * dt;
    eprintln!("plane-stress stress point: last elastic σ_yy {s:.6e} Pa (load step {step:.3e} Pa)");
    assert!(
        s <= y && y - s <= 1.01 * step,
        "yield on the path {s} against {y}"
    );
}

/// The homogeneous block of cases/tension-2d.json (plane stress, 20 x 40
/// particles, dx = 0.5 mm, bonded laterally free platens, 1 /s) peaks at the
/// uniaxial-tension yield of the stress-point model (7.2955 MPa, computed above
/// from the crate's `Strength`) within [−2 %, +0.5 %]. Measured: 7.220 MPa
/// (−1.0 %), history every 5 steps.
///
/// Why the band is what it is. Below: the interior stress is uniform (σ_yy equal
/// to 0.05 % in every row away from the faces at the peak), but the rows next to
/// the bonded faces carry a particle-to-particle zig-zag of about ±1 % (7.14 to
/// 7.28 MPa at a 7.23 mean at 1 /s), and the face corners yield first, when the
/// mean is that much below the surface; then damage runs along the face row and
/// the stress drops within some tens of steps. (At 0.25 /s the zig-zag is ±1.3 %
/// and the peak −2.8 %: VALIDATION.md, Direct tension; so this test holds the
/// rate it runs at.) Above: the dynamic overshoot at 1 /s is small, since after
/// the ramp the velocity field is linear and steady (no inertial stress gradient:
/// the rows agree to 0.05 %), the ramp (5e-5 s) is 14 wave transits of the block
/// (L/c = 3.6 µs), and one history interval adds at most 5 steps × 2 kPa =
/// 0.14 %: a peak more than 0.5 % above the surface would be a fault.
/// The columns stay compression positive: the reported `peak_stress` is
/// −`peak_tensile_stress`, the strain at the peak negative (extension), the mean
/// pressure at the peak −σ/3.
#[test]
fn homogeneous_block_peaks_at_the_uniaxial_tension_yield() {
    let c = tension_case(&["output.history_every=5"]);
    assert_eq!(c.loading.direction(), LoadDirection::Tension);
    let (y, _) = uniaxial_tension_yield(&granite_strength(&c));
    let r = run_cpu(&c);
    let s = &r.summary;
    let peak = s
        .peak_tensile_stress
        .expect("direct tension reports peak_tensile_stress");
    eprintln!(
        "tension-2d: peak tensile stress {peak:.6e} Pa against the yield {y:.6e} ({:+.3} %), strain at peak {:.4e}, pressure at peak {:.4e} Pa, {} steps ({}), {:.1} s",
        100.0 * (peak / y - 1.0),
        s.strain_at_peak,
        s.pressure_at_peak,
        s.steps,
        s.stop_reason,
        s.wall_seconds
    );
    assert!(s.stop_reason.contains("of the peak"), "{}", s.stop_reason);
    assert!(
        peak / y > 0.98 && peak / y < 1.005,
        "peak {peak} against the yield {y}"
    );
    assert_eq!(s.peak_stress, -peak);
    assert!(s.strain_at_peak < 0.0 && s.pressure_at_peak < 0.0);
    // Elastic up to the peak: E times the nominal extension, within 1 %.
    let e = c.material_properties().youngs_modulus;
    assert!((peak / (-s.strain_at_peak * e) - 1.0).abs() < 0.01);
    // The platens moved apart: the top up, the bottom down.
    let last = r.history.last().expect("history");
    assert!(last.disp_top > 0.0 && last.disp_bottom < 0.0);
}

/// `loading.direction`: compression by default; "tension" only with platens on
/// a box or cylinder; every refusal names the field and the kinds that allow it.
#[test]
fn direction_field_is_validated() {
    let ucs = case(&case_file("ucs-2d.json"), &[]);
    assert_eq!(ucs.loading.direction(), LoadDirection::Compression);
    let err = |json: &str, sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Case::from_json(json, &sets)
            .expect_err("refused")
            .to_string()
    };
    let disc = case_file("brazilian-2d.json");
    let e = err(&disc, &["loading.direction=tension"]);
    assert!(
        e.starts_with("loading.direction:") && e.contains("platens") && e.contains("diametral"),
        "{e}"
    );
    let e = err(
        &disc,
        &[r#"loading={"kind": "platens", "v0": 0.1, "direction": "tension"}"#],
    );
    assert!(
        e.starts_with("loading.direction:") && e.contains("box"),
        "{e}"
    );
    let plate = case_file("elastic-plate-2d.json");
    let e = err(&plate, &["loading.direction=tension"]);
    assert!(
        e.starts_with("loading.direction:") && e.contains("platens"),
        "{e}"
    );
    let e = err(&case_file("ucs-2d.json"), &["loading.direction=shear"]);
    assert!(
        e.starts_with("loading.direction:") && e.contains("\"tension\""),
        "{e}"
    );
    let ok = case(&disc, &["loading.direction=compression"]);
    assert_eq!(ok.loading.direction(), LoadDirection::Compression);
}

/// `output.pressure_region`: "central" with fraction 1 takes every specimen
/// particle of a box (the same sum in the same order: bitwise the whole-specimen
/// figure); with fraction 0.5 the run's mean pressure equals an independent
/// volume-weighted mean of −σm over the final state's particles whose reference
/// position is in the central half-size box (to 1e-12), and it differs from the
/// whole-specimen mean once the block has cracked at its faces; the fraction is
/// range-checked.
#[test]
fn central_pressure_region() {
    let base = ["run.stop_after_peak_fraction=null", "run.end_time=1.23e-4"];
    let whole = run_cpu(&tension_case(&base));
    let mut sets = base.to_vec();
    sets.push(r#"output.pressure_region={"kind": "central", "fraction": 1.0}"#);
    let all = run_cpu(&tension_case(&sets));
    assert_eq!(
        whole.final_diagnostics.mean_pressure,
        all.final_diagnostics.mean_pressure
    );
    sets.pop();
    sets.push(r#"output.pressure_region={"kind": "central", "fraction": 0.5}"#);
    let c = tension_case(&sets);
    let half = run_cpu(&c);
    let s = &half.final_state;
    let region = c.output.pressure_region;
    assert!(matches!(region, PressureRegion::Central { .. }));
    let (mut vol, mut pv, mut n) = (0.0, 0.0, 0);
    for i in 0..s.len() {
        if s.group[i] == rocksph::state::Group::Specimen
            && s.x0[i][0].abs() <= 0.25 * 0.01
            && s.x0[i][1].abs() <= 0.25 * 0.02
        {
            let v = s.mass[i] / s.rho[i];
            vol += v;
            pv -= v * s.mean_stress[i];
            n += 1;
        }
    }
    let (p_half, p_whole) = (
        half.final_diagnostics.mean_pressure,
        whole.final_diagnostics.mean_pressure,
    );
    eprintln!(
        "mean pressure at t = 1.23e-4 s (after the peak): central half {p_half:.6e} Pa over {n} particles, whole {p_whole:.6e} Pa"
    );
    assert_eq!(n, 200, "a quarter of the 800 specimen particles");
    assert!((p_half / (pv / vol) - 1.0).abs() < 1e-12);
    assert!((p_half / p_whole - 1.0).abs() > 1e-3);
    let sets: Vec<String> =
        vec![r#"output.pressure_region={"kind": "central", "fraction": 0}"#.into()];
    let e = Case::from_json(&case_file("tension-2d.json"), &sets)
        .expect_err("fraction 0")
        .to_string();
    assert!(e.starts_with("output.pressure_region.fraction"), "{e}");
}
