//! Scene features of the CPU reference (issue 2): confinement, conservative
//! smoothing, Shepard re-initialisation, stop criteria, particles far outside the
//! initial box.

mod common;
use common::*;
use rocksph::cpu::{neighbours, shepard, smoothing, CpuStepper};
use rocksph::state::{Group, Scene, StepControl, Stepper};

fn block(extra: &[&str]) -> rocksph::case::Case {
    let json = r#"{"name":"feature","dimension":"2d-plane-strain","geometry":{"shape":"box","size":[0.012,0.012]},
        "particles":{"spacing":1e-3},"material":{"preset":"granite","model":"elastic"},
        "loading":{"kind":"none"},"run":{"end_time":1e-5}}"#;
    case(json, extra)
}

/// Lateral confinement: platens held still (v0 = 0) and laterally free (frictionless) and a
/// confining traction of 10 MPa ramped over 2e-5 s on the side faces of a
/// plane-strain block. After the ramp and a few wave transits the interior lateral
/// stress σ_xx is −10 MPa (static equilibrium with the traction) within 3 % (the
/// residual ringing of the sudden ramp, damped by the viscosity), and the
/// confinement does positive work on the specimen.
#[test]
fn confinement_sets_the_lateral_stress() {
    let json = r#"{"name":"confined","dimension":"2d-plane-strain","geometry":{"shape":"box","size":[0.016,0.016]},
        "particles":{"spacing":1e-3},"material":{"preset":"granite","model":"elastic"},
        "loading":{"kind":"platens","v0":0.0,"ramp_time":2e-5,"lateral":"free","confinement":1e7},
        "run":{"end_time":1.2e-4},"output":{"history_every":50,"vtk_every":0}}"#;
    let c = case(json, &[]);
    let r = run_cpu(&c);
    let s = &r.final_state;
    let interior: Vec<usize> = (0..s.len())
        .filter(|&i| {
            s.group[i] == Group::Specimen && s.x0[i][0].abs() < 0.004 && s.x0[i][1].abs() < 0.004
        })
        .collect();
    let sxx = interior.iter().map(|&i| s.stress(i)[0]).sum::<f64>() / interior.len() as f64;
    let w = r.history.last().expect("history").boundary_work;
    println!("interior sigma_xx {sxx:.4e} Pa (expected -1e7), confinement work {w:.3e} J");
    assert!((sxx / -1e7 - 1.0).abs() < 0.03, "sigma_xx {sxx}");
    assert!(w > 0.0);
}

/// Conservative smoothing (3.33) of a linear velocity field: on a regular lattice
/// the normalised kernel average of a linear field at an interior particle is the
/// particle's own value (lattice symmetry), so interior velocities are unchanged
/// to round-off (1e-12 relative) while surface particles, whose neighbourhoods
/// are one-sided, do change.
#[test]
fn smoothing_keeps_linear_fields_in_the_interior() {
    let c = block(&["numerics.smoothing=0.5"]);
    let scene = Scene::new(&c);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    for i in 0..s.len() {
        s.v[i] = [2.0 * s.x[i][0] - s.x[i][1], 0.5 * s.x[i][1], 0.0];
    }
    let before = s.clone();
    let nb = neighbours::find(&s.x, scene.dims, &scene.kernel);
    smoothing::smoothing(&scene, &mut s, &nb, 0.5);
    let (mut interior, mut surface) = (0.0f64, 0.0f64);
    for i in 0..s.len() {
        let d = (s.v[i][0] - before.v[i][0]).abs() + (s.v[i][1] - before.v[i][1]).abs();
        if before.x0[i][0].abs() < 0.004 && before.x0[i][1].abs() < 0.004 {
            interior = interior.max(d);
        } else {
            surface = surface.max(d);
        }
    }
    let scale = 2.0 * 0.006;
    println!(
        "smoothing: interior change {:.2e}, surface change {:.2e} (of {scale})",
        interior / scale,
        surface / scale
    );
    assert!(interior / scale < 1e-12);
    assert!(surface / scale > 1e-3);
}

/// Shepard re-initialisation (3.18) returns a uniform density exactly, at the
/// surface too (the normalisation cancels the missing neighbours), and a
/// perturbed density field is pulled towards its kernel average.
#[test]
fn shepard_keeps_uniform_density() {
    let c = block(&[]);
    let scene = Scene::new(&c);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    let nb = neighbours::find(&s.x, scene.dims, &scene.kernel);
    shepard::shepard(&scene, &mut s, &nb);
    let rho0 = c.material_properties().density;
    let worst = s
        .rho
        .iter()
        .map(|r| (r / rho0 - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-12, "uniform density changed by {worst}");
    s.rho[40] *= 1.1;
    shepard::shepard(&scene, &mut s, &nb);
    assert!(s.rho[40] < 1.1 * rho0 && s.rho[40] > rho0);
}

/// Stop criteria: `run.end_strain` stops the run at the first history row at or
/// beyond it; `run.max_steps` caps the steps.
#[test]
fn stop_criteria() {
    let json = case_file("elastic-modulus-2d.json");
    let c = case(&json, &["run.end_strain=5e-5", "output.history_every=5"]);
    let r = run_cpu(&c);
    let last = r.history.last().expect("history");
    assert_eq!(r.summary.stop_reason, "end strain");
    assert!(last.strain >= 5e-5 && r.history[r.history.len() - 2].strain < 5e-5);
    let c = case(&json, &["run.max_steps=37"]);
    let r = run_cpu(&c);
    assert_eq!(r.summary.steps, 37);
}

/// Particles flung far outside the initial box (1 km away) are still binned and
/// found by the neighbour search: a pair of particles 0.5 dx apart at 1000 m keeps
/// its pair, and no particle is lost from the sums (hashed cells).
#[test]
fn far_particles_are_found() {
    let c = block(&[]);
    let scene = Scene::new(&c);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    let n = s.len();
    s.x[n - 1] = [1000.0, -2000.0, 0.0];
    s.x[n - 2] = [1000.0 + 0.5e-3, -2000.0, 0.0];
    let nb = neighbours::find(&s.x, scene.dims, &scene.kernel);
    assert_eq!(nb.of(n - 1).len(), 1);
    assert_eq!(nb.of(n - 1)[0].j as usize, n - 2);
    // And a run with them advances without losing anything.
    let mut st = CpuStepper::new(&scene);
    st.upload(&s).expect("upload");
    let dt = 0.3 * scene.h / scene.max_sound_speed();
    st.advance(
        &[StepControl {
            dt,
            time: 0.0,
            boundary_speed: 0.0,
            confinement: 0.0,
        }; 5],
    )
    .expect("advance");
    let out = st.download().expect("download");
    assert_eq!(out.len(), n);
    assert!(out.x.iter().all(|p| p.iter().all(|c| c.is_finite())));
}
