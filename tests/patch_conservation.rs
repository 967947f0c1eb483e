//! Patch test of the velocity gradient and conservation of a free body (issue 2),
//! on the CPU reference path.

// Index loops over tensor components mirror the equations.
#![allow(clippy::needless_range_loop)]

mod common;
use common::*;
use glam::DMat3;
use rocksph::cpu::{correction, neighbours, velocity_gradient, CpuStepper};
use rocksph::physics::tensor::{m3, rows, Mat3, IDENTITY};
use rocksph::state::{Scene, StepControl, Stepper};

fn block(dim: &str, size: &str, dx: f64, extra: &[&str]) -> rocksph::case::Case {
    let json = format!(
        r#"{{"name":"patch","dimension":"{dim}","geometry":{{"shape":"box","size":{size}}},
        "particles":{{"spacing":{dx}}},"material":{{"preset":"granite","model":"elastic"}},
        "loading":{{"kind":"none"}},"run":{{"end_time":1e-5}}}}"#
    );
    case(&json, extra)
}

/// A linear velocity field `v = G x` (G a full, non-symmetric matrix).
fn linear_field(dims: usize) -> Mat3 {
    let mut g = [[0.3, -1.2, 0.7], [2.1, 0.4, -0.5], [-0.8, 1.6, -0.9]];
    if dims == 2 {
        for r in 0..3 {
            g[r][2] = 0.0;
            g[2][r] = 0.0;
        }
    }
    g
}

/// Max |L_i - G M| / |G|_max over the particles selected by `keep`, where M is
/// the identity, or `lattice` for the plain gradient's expected value.
fn gradient_error(
    c: &rocksph::case::Case,
    jitter: f64,
    corrected: bool,
    expected_factor: Option<DMat3>,
    keep: impl Fn(&[f64; 3]) -> bool,
) -> (f64, usize) {
    let scene = Scene::new(c);
    let mut s = rocksph::setup::try_build(c).expect("build");
    let dims = scene.dims;
    // Deterministic jitter of the positions (a sine hash), to break lattice symmetry.
    for (i, x) in s.x.iter_mut().enumerate() {
        for d in 0..dims {
            x[d] += jitter * scene.dx * ((i * 7 + d * 13) as f64 * 12.9898).sin();
        }
    }
    let g = linear_field(dims);
    for i in 0..s.len() {
        let x = s.x[i];
        for a in 0..3 {
            s.v[i][a] = g[a][0] * x[0] + g[a][1] * x[1] + g[a][2] * x[2];
        }
    }
    let nb = neighbours::find(&s.x, dims, &scene.kernel);
    let mut b = vec![IDENTITY; s.len()];
    if corrected {
        correction::correction(&s, &nb, dims, 0.05, &mut b);
    }
    let mut l = vec![[[0.0; 3]; 3]; s.len()];
    let mut drho = vec![0.0; s.len()];
    velocity_gradient::velocity_gradient(&s, &nb, &b, &mut l, &mut drho);
    let g_ref = match expected_factor {
        Some(m) => rows(m3(&g) * m),
        None => g,
    };
    let (mut worst, mut n) = (0.0f64, 0);
    for i in 0..s.len() {
        if !keep(&s.x0[i]) || (corrected && b[i] == IDENTITY) {
            continue;
        }
        n += 1;
        for a in 0..dims {
            for c in 0..dims {
                worst = worst.max((l[i][a][c] - g_ref[a][c]).abs() / 2.1);
            }
        }
    }
    (worst, n)
}

/// Patch test (issue 2): a linear velocity field gives the exact velocity gradient.
/// Corrected SPH (MODEL.md 3a): exact at every particle that passes the guard,
/// interior and surface, also on a jittered lattice; "exact" is round-off, 1e-9
/// relative (sums of ~10-60 terms of O(1/h)). Plain SPH: at interior particles of
/// the regular lattice exactly G M (M the lattice moment, 1.3 % above I in 2-D
/// at h = dx), and far off at the surface.
#[test]
fn patch_test_linear_velocity() {
    for (dim, size) in [
        ("2d-plane-strain", "[0.02,0.016]"),
        ("3d", "[0.01,0.008,0.012]"),
    ] {
        let c = block(dim, size, 1e-3, &[]);
        let interior = |x: &[f64; 3]| {
            let half = match &c.geometry {
                rocksph::case::Geometry::Box { size } => size.clone(),
                _ => unreachable!(),
            };
            (0..half.len()).all(|d| x[d].abs() < 0.5 * half[d] - 2.0 * c.h())
        };
        // The lattice moment M of an interior particle of the regular lattice.
        let scene = Scene::new(&c);
        let s0 = rocksph::setup::try_build(&c).expect("build");
        let nb0 = neighbours::find(&s0.x, scene.dims, &scene.kernel);
        let centre = (0..s0.len())
            .find(|&i| interior(&s0.x0[i]))
            .expect("an interior particle");
        let lattice = correction::moment_matrix(centre, &s0, &nb0);
        let (plain_raw, _) = gradient_error(&c, 0.0, false, None, interior);
        let (plain, n_plain) = gradient_error(&c, 0.0, false, Some(lattice), interior);
        let (corr, n_corr) = gradient_error(&c, 0.0, true, None, |_| true);
        let (corr_j, n_j) = gradient_error(&c, 0.1, true, None, |_| true);
        println!(
            "{dim}: plain interior error against G: {plain_raw:.3e} (lattice moment M_xx = {:.5})",
            lattice.x_axis.x
        );
        println!("{dim}: plain interior {plain:.2e} ({n_plain}), corrected all {corr:.2e} ({n_corr}), corrected jittered {corr_j:.2e} ({n_j})");
        assert!(n_plain > 10 && n_corr > n_plain && n_j > 0);
        // Plain SPH is not exact even in the interior: its gradient there is G M
        // with M the lattice moment (1.013 I in 2-D, 1.020 I in 3-D at h = dx),
        // exactly (round-off) at every interior particle.
        assert!(
            plain < 1e-9,
            "{dim}: plain interior error against G M: {plain}"
        );
        assert!(corr < 1e-9, "{dim}: corrected error {corr}");
        assert!(corr_j < 1e-9, "{dim}: corrected jittered error {corr_j}");
        // And the plain gradient is NOT exact at the surface (what the correction is for).
        let (plain_all, _) = gradient_error(&c, 0.0, false, None, |_| true);
        assert!(
            plain_all > 1e-2,
            "{dim}: plain surface error {plain_all} unexpectedly small"
        );
    }
}

/// Conservation (issue 2): an isolated 2-D free body with a non-uniform initial
/// velocity (translation + shear + rotation) keeps its total linear momentum to
/// round-off (1e-12 of Σ m|v|: the momentum sums are pairwise antisymmetric) and
/// its total energy Σ m (v²/2 + e) to 1e-10 over 600 steps: the energy pass takes
/// the pair forces' work with the time-centred velocity, which makes each
/// leap-frog step conserve energy exactly up to round-off (measured ~1e-15; with
/// the start-of-step velocity the drift was +3.4 %).
#[test]
fn free_body_conserves_momentum_and_energy() {
    for corr in ["full", "none"] {
        let c = block(
            "2d-plane-strain",
            "[0.02,0.02]",
            1e-3,
            &[
                "initial.velocity=[3.0,-2.0]",
                "initial.velocity_gradient=[[200.0,-300.0],[500.0,-100.0]]",
                "numerics.energy=true",
                &format!("numerics.kernel_correction={corr}"),
            ],
        );
        let scene = Scene::new(&c);
        let state = rocksph::setup::try_build(&c).expect("build");
        let mut st = CpuStepper::new(&scene);
        st.upload(&state).expect("upload");
        let d0 = st.diagnostics().expect("diag");
        let e0 = d0.kinetic_energy + d0.thermal_energy;
        let p_scale: f64 = (0..state.len())
            .map(|i| state.mass[i] * state.v[i][0].hypot(state.v[i][1]))
            .sum();
        let dt = 0.3 * scene.h / scene.max_sound_speed();
        let ctl: Vec<StepControl> = (0..600)
            .map(|k| StepControl {
                dt,
                time: k as f64 * dt,
                boundary_speed: 0.0,
                confinement: 0.0,
            })
            .collect();
        st.advance(&ctl).expect("advance");
        let d = st.diagnostics().expect("diag");
        let e1 = d.kinetic_energy + d.thermal_energy;
        let dp = ((d.momentum[0] - d0.momentum[0]).powi(2)
            + (d.momentum[1] - d0.momentum[1]).powi(2))
        .sqrt();
        println!(
            "{corr}: momentum change {:.2e} of sum m|v|; energy {e0:.9e} -> {e1:.9e} (relative {:+.2e}), KE now {:.3e}, strain energy {:.3e}",
            dp / p_scale,
            e1 / e0 - 1.0,
            d.kinetic_energy,
            d.strain_energy
        );
        assert!(
            dp / p_scale < 1e-12,
            "{corr}: momentum drift {}",
            dp / p_scale
        );
        assert!(
            (e1 / e0 - 1.0).abs() < 1e-10,
            "{corr}: energy drift {}",
            e1 / e0 - 1.0
        );
    }
}
