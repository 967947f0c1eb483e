//! Compensated stress accumulation (MODEL.md 13): increments far below half an
//! f32 ulp of the stress still add up on the GPU.
//!
//! A plane-strain block pre-stressed to σm = −50 MPa (f32 ulp 4 Pa) under a
//! uniform strain rate that adds 0.1 Pa per step to σm: the velocity gradient and
//! constitutive passes run 3000 times on the GPU (one submission) and on the CPU;
//! the changes of σm must agree within 1e-3. Plain f32 accumulation would leave
//! σm unchanged (0.1 Pa rounds away every step), a 100 % difference. The
//! tolerance: the compensated sum is exact to far below an ulp; what remains is
//! the f32 velocity gradient (~1e-6 relative, tests/gpu_passes.rs).

mod gpu_common;

use gpu_common::{case, gpu, BLOCK_2D};
use rocksph::cpu::{constitutive, correction, neighbours, velocity_gradient};
use rocksph::gpu::GpuStepper;
use rocksph::physics::tensor::IDENTITY;
use rocksph::state::{Scene, StepControl, Stepper};

#[test]
fn stress_increments_below_half_an_ulp_accumulate() {
    let Some(ctx) = gpu() else { return };
    let c = case(BLOCK_2D, &["dimension=\"2d-plane-strain\""]);
    let scene = Scene::new(&c);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    let n = s.len();
    let k = scene.materials[0].bulk_modulus;
    let (dt, steps) = (1.0e-8, 3000usize);
    // tr L = 2 g: Δσm = dt K 2g = 0.1 Pa per step.
    let g = 0.1 / (dt * k * 2.0);
    for i in 0..n {
        s.mean_stress[i] = -5.0e7;
        s.v[i] = [g * s.x[i][0], g * s.x[i][1], 0.0];
    }
    let ctl = StepControl {
        dt,
        time: 0.0,
        boundary_speed: 0.0,
        confinement: 0.0,
    };
    // CPU: the same passes on the same, unmoving positions.
    let nb = neighbours::find(&s.x, scene.dims, &scene.kernel);
    let mut b = vec![IDENTITY; n];
    correction::correction(
        &s,
        &nb,
        scene.dims,
        scene.numerics.correction_min_eigenvalue,
        &mut b,
    );
    let mut l = vec![[[0.0; 3]; 3]; n];
    let mut drho = vec![0.0; n];
    let mut sc = s.clone();
    for _ in 0..steps {
        velocity_gradient::velocity_gradient(&sc, &nb, &b, &mut l, &mut drho);
        constitutive::constitutive(&scene, &mut sc, &l, dt);
    }
    let mut gs = GpuStepper::new(&ctx, &scene).expect("stepper");
    gs.upload(&s).expect("upload");
    let mut list = vec![("correction", "main")];
    for _ in 0..steps {
        list.push(("velocity_gradient", "main"));
        list.push(("update", "constitutive"));
    }
    gs.debug_run(&list, &ctl).expect("run");
    let sg = gs.download().expect("download");
    let mut worst = 0.0f64;
    let mut mean_change = 0.0;
    let mut count = 0;
    for i in 0..n {
        if s.group[i].is_prescribed() {
            continue; // platen stress is not evolved by constitutive
        }
        let dc = sc.mean_stress[i] - s.mean_stress[i];
        let dg = sg.mean_stress[i] - s.mean_stress[i];
        worst = worst.max((dg - dc).abs() / dc.abs());
        mean_change += dc;
        count += 1;
    }
    mean_change /= count as f64;
    eprintln!(
        "σm change over {steps} steps: CPU mean {mean_change:.3} Pa; largest GPU/CPU relative difference {worst:.2e}"
    );
    assert!(
        mean_change > 0.5 * 0.1 * steps as f64,
        "the test must add stress"
    );
    assert!(
        worst < 1e-3,
        "compensated σm change differs from the CPU by {worst:.3e}"
    );
}
