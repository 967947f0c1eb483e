//! The elastic validation figures of issue 2 on the GPU path (issue 3: "the
//! elastic wave, modulus and Brazilian-disc scenes give the same figures on the
//! GPU path within their tolerances"): the same measurements as
//! tests/validation_elastic.rs (tests/common/elastic.rs) against the same analytic
//! values with the same tolerances, run on the GPU stepper (lavapipe in CI).

mod common;
mod gpu_common;

use common::elastic::{assert_profile_bounds, disc_profile, modulus, wave};
use common::{case, case_file};
use rocksph::gpu::{GpuContext, GpuStepper};
use rocksph::state::{Scene, Stepper};

fn make(ctx: &GpuContext) -> impl Fn(&Scene) -> Box<dyn Stepper> + '_ {
    move |scene: &Scene| {
        Box::new(GpuStepper::new(ctx, scene).expect("GPU stepper")) as Box<dyn Stepper>
    }
}

/// Wave speed within 0.5 % of sqrt((K + 4G/3)/ρ) (as on the CPU: ten times the
/// fit's scatter; the GPU measures +0.047 %, the CPU's figure), first platen
/// stress within 2 % of ρ c v0.
#[test]
fn gpu_elastic_wave() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let json = case_file("elastic-wave-2d.json");
    let c = case(&json, &[]);
    let m = c.material_properties();
    let w = wave(&make(&ctx), &json);
    let rcv = m.density * m.sound_speed * c.loading.v0();
    println!("GPU: wave speed {:.1} m/s (analytic {:.1}), first platen stress {:.4e} Pa (rho c v0 {rcv:.4e})", w.speed, m.sound_speed, w.first_stress);
    assert!((w.speed / m.sound_speed - 1.0).abs() < 0.005);
    assert!((w.first_stress / rcv - 1.0).abs() < 0.02);
}

/// Apparent modulus within 3 % and strain ratio within 10 % (plane stress and
/// plane strain, 16 particles across, kernel correction on).
#[test]
fn gpu_elastic_modulus_2d() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let json = case_file("elastic-modulus-2d.json");
    let m = case(&json, &[]).material_properties();
    let (e, nu) = (m.youngs_modulus, m.poisson_ratio);
    for (dim, e_ref, r_ref) in [
        ("2d-plane-stress", e, nu),
        ("2d-plane-strain", e / (1.0 - nu * nu), nu / (1.0 - nu)),
    ] {
        let (eg, rg) = modulus(&make(&ctx), &json, &[&format!("dimension={dim}")]);
        println!(
            "GPU {dim}: E {eg:.4e} ({:+.2} %), ratio {rg:.4} (expected {e_ref:.4e}, {r_ref:.4})",
            100.0 * (eg / e_ref - 1.0)
        );
        assert!((eg / e_ref - 1.0).abs() < 0.03);
        assert!((rg / r_ref - 1.0).abs() < 0.10);
    }
}

/// Brazilian disc centre stress: σ_xx within 3 % of 0.990 · 2P/(πDt), σ_yy/σ_xx
/// within 2 % of −3.020 (Hondros, 2α = 10°); and the profile along the loaded
/// diameter within the CPU test's bounds (`PROFILE_RMS_BOUNDS`, from the same
/// run).
#[test]
fn gpu_brazilian_disc_hondros() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let json = include_str!("../cases/brazilian-2d-elastic.json");
    let profile = disc_profile(&make(&ctx), json, &[]);
    let centre = profile
        .points
        .iter()
        .min_by(|a, b| a.rho.abs().total_cmp(&b.rho.abs()))
        .expect("a particle on the diameter");
    assert!(
        centre.rho.abs() < 1e-9,
        "no particle at the centre: ρ = {}",
        centre.rho
    );
    let (p, sxx, syy) = (profile.force, centre.sxx, centre.syy);
    let hondros = 0.990 * profile.nominal;
    println!(
        "GPU: P {p:.4e} N, sxx {:.4} x Hondros, syy/sxx {:.4}",
        sxx / hondros,
        syy / sxx
    );
    assert!((sxx / hondros - 1.0).abs() < 0.03);
    assert!((syy / sxx / -3.020 - 1.0).abs() < 0.02);
    assert_profile_bounds(&profile, "GPU, dx 0.5 mm");
}
