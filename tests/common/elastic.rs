//! The elastic validation figures (issue 2) measured on any stepper, so the CPU
//! tests and the GPU tests assert the same figures with the same tolerances.
#![allow(dead_code)]

use super::{case, slope};
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::state::{Group, Scene, StepControl, Stepper};

/// Makes the stepper under test for a scene.
pub type Make<'a> = &'a dyn Fn(&Scene) -> Box<dyn Stepper>;

fn run_with(make: Make, c: &rocksph::case::Case) -> RunResult {
    let scene = Scene::new(c);
    let state = rocksph::setup::build(c);
    let mut st = make(&scene);
    run_from(&scene, state, st.as_mut(), &RunOptions::default())
        .unwrap_or_else(|e| panic!("run failed: {e:#}"))
}

/// Measured wave speed and first platen stress.
pub struct Wave {
    pub speed: f64,
    pub first_stress: f64,
}

/// Run the wave scene on `stepper`; time the middle of the front (axial particle
/// speed crossing v0/2) at interior probes on the centre line at depths L/4 and
/// L/2 - 4 dx below the top face, and average `stress_avg` over
/// t ∈ [0.3, 0.8] L/c, before the opposite front arrives at t = L/c.
pub fn wave(make: Make, json: &str) -> Wave {
    let c = case(json, &[]);
    let scene = Scene::new(&c);
    let mut boxed = make(&scene);
    let stepper = boxed.as_mut();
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

/// Apparent modulus (slope of `stress_avg` against `strain` after the ramp) and
/// lateral-to-axial strain ratio (from the mean lateral displacement of the
/// outermost columns in the middle half of the height).
pub fn modulus(make: Make, json: &str, sets: &[&str]) -> (f64, f64) {
    let c = case(json, sets);
    let r = run_with(make, &c);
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

/// Centre stress of the elastic Brazilian disc and `P`, the mean platen force.
pub fn disc_centre(make: Make, json: &str, sets: &[&str]) -> (f64, f64, f64) {
    let c = case(json, sets);
    let r = run_with(make, &c);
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
