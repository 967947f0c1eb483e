//! Scenes of free bodies (issue 6 item 2): the colliding rubber rings (Monaghan
//! 2000, J. Comput. Phys. 159, 290-311; Gray, Monaghan & Swift 2001, Comput.
//! Methods Appl. Mech. Engrg. 190, 6641-6662) and a projectile striking a
//! granite block, on the CPU reference, and both against it on the GPU path.

mod gpu_common;

use gpu_common::runs::Invariants;
use rocksph::case::{Case, Geometry};
use rocksph::cpu::CpuStepper;
use rocksph::setup::bodies::{body_index, broken_bonds, detached};
use rocksph::state::{Scene, SolverError, Stepper};

const RINGS: &str = include_str!("../cases/rubber-rings-2d.json");
const IMPACT: &str = include_str!("../cases/impact-2d.json");

fn case(json: &str, sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Case::from_json(json, &sets).unwrap_or_else(|e| panic!("invalid case: {e}"))
}

/// One sample of the rings: step, ring 0's x-momentum, the distance of the
/// rings' mass centres, and the particles cut off from their own ring.
#[derive(Debug, Clone, Copy)]
struct Sample {
    step: u64,
    momentum: f64,
    distance: f64,
    detached: usize,
    broken: usize,
}

/// Samples the rings every `every` steps of the wrapped stepper and checks
/// that every field stays finite.
struct Watch<'a> {
    inner: &'a mut dyn Stepper,
    body: Vec<u32>,
    radius: f64,
    dx: f64,
    x0: Vec<[f64; 3]>,
    every: u64,
    steps: u64,
    samples: Vec<Sample>,
}

impl Watch<'_> {
    fn sample(&mut self) -> Result<(), SolverError> {
        let s = self.inner.download()?;
        let finite = (0..s.len()).all(|i| {
            s.x[i]
                .iter()
                .chain(&s.v[i])
                .chain(&s.dev_stress[i])
                .all(|c| c.is_finite())
                && s.rho[i].is_finite()
                && s.mean_stress[i].is_finite()
        });
        assert!(finite, "a non-finite field at step {}", self.steps);
        let (mut m, mut p, mut c) = ([0.0f64; 2], [0.0f64; 2], [[0.0f64; 2]; 2]);
        for i in 0..s.len() {
            let b = self.body[i] as usize;
            m[b] += s.mass[i];
            p[b] += s.mass[i] * s.v[i][0];
            for (cd, xd) in c[b].iter_mut().zip(&s.x[i]) {
                *cd += s.mass[i] * xd;
            }
        }
        let distance = (0..2)
            .map(|d| (c[1][d] / m[1] - c[0][d] / m[0]).powi(2))
            .sum::<f64>()
            .sqrt();
        self.samples.push(Sample {
            step: self.steps,
            momentum: p[0],
            distance,
            detached: detached(&s.x, &self.body, self.radius).len(),
            broken: broken_bonds(&self.x0, &s.x, &self.body, 1.5 * self.dx, self.radius),
        });
        Ok(())
    }
}

periodic_stepper!(Watch<'_>, sample);

/// Run the rings case with `sets` on the CPU, sampling every 20 steps.
fn run_rings(sets: &[&str]) -> Vec<Sample> {
    let case = case(RINGS, sets);
    let scene = Scene::new(&case);
    let mut cpu = CpuStepper::new(&scene);
    let mut w = Watch {
        inner: &mut cpu,
        body: body_index(&case.geometry, case.particles.spacing).expect("bodies"),
        radius: 2.0 * case.h(),
        dx: case.particles.spacing,
        x0: rocksph::setup::try_build(&case).expect("build").x,
        every: 20,
        steps: 0,
        samples: Vec::new(),
    };
    rocksph::tools::run::run_case(&case, &mut w, &Default::default()).expect("run");
    for s in w.samples.iter().step_by(5) {
        eprintln!("{s:?}");
    }
    w.samples
}

/// The coarse rings (dx = 0.25: 4 particles across the wall, 712 particles,
/// h = 1.3 dx, plain SPH gradients, ~1500 steps to t = 120) with the case's artificial stress
/// ε = 0.3 (Gray, Monaghan & Swift 2001): they collide (the centres approach
/// from 9 to below 8, the rings' outer diameter: they touch), bounce (ring 0's
/// x-momentum, +m v0 at the start, changes sign) and separate (the distance
/// grows again after its minimum), while no particle ever leaves its ring's
/// largest cluster (2h connectivity) and no bond breaks (no pair of initial
/// neighbours within 1.5 dx ends beyond 2h: no crack). An elastic ring has
/// neither, so the bound is exactly 0.
#[test]
fn rings_bounce_intact_with_artificial_stress() {
    let s = run_rings(&["particles.spacing=0.25", "run.end_time=120"]);
    let p0 = s[0].momentum;
    assert!(p0 > 0.0);
    let (k_min, closest) = s
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.distance.total_cmp(&b.1.distance))
        .map(|(k, x)| (k, x.distance))
        .expect("samples");
    assert!(closest < 8.0, "the rings never touched: closest {closest}");
    let last = s.last().expect("samples");
    assert!(
        last.momentum < 0.0,
        "ring 0's momentum did not reverse: {} -> {} at step {}",
        p0,
        last.momentum,
        last.step
    );
    assert!(
        k_min < s.len() - 1 && last.distance > closest,
        "the rings did not separate again: closest {closest} at sample {k_min}, last {}",
        last.distance
    );
    let detached = s.iter().map(|x| x.detached).max().unwrap_or(0);
    let broken = s.iter().map(|x| x.broken).max().unwrap_or(0);
    assert_eq!(
        (detached, broken),
        (0, 0),
        "particles cut off, bonds broken"
    );
}

/// The control: the same coarse rings without the artificial stress crack
/// (the tensile instability; Monaghan 2000; Gray, Monaghan & Swift 2001):
/// more than 1 % of the initial bonds (pairs within 1.5 dx) break by t = 80
/// (measured: 96 of 2320, 4.1 %), where the run with it breaks none.
#[test]
fn rings_fragment_without_artificial_stress() {
    let sets = [
        "particles.spacing=0.25",
        "numerics.artificial_stress=0",
        "run.end_time=80",
    ];
    let s = run_rings(&sets);
    let c = case(RINGS, &sets);
    let x0 = rocksph::setup::try_build(&c).expect("build").x;
    let body = body_index(&c.geometry, 0.25).expect("bodies");
    // Every bond, counted by stretching the whole scene tenfold.
    let stretched: Vec<[f64; 3]> = x0.iter().map(|p| p.map(|v| 10.0 * v)).collect();
    let bonds = broken_bonds(&x0, &stretched, &body, 1.5 * 0.25, 2.0 * c.h());
    let worst = s.iter().map(|x| x.broken).max().unwrap_or(0);
    eprintln!("{worst} of {bonds} bonds broken");
    assert!(worst * 100 > bonds, "only {worst} of {bonds} bonds broken");
}

/// The block's particles (body 0) and its bounding box.
fn block_of(c: &Case) -> (Vec<u32>, [[f64; 2]; 2]) {
    let Geometry::Bodies { bodies } = &c.geometry else {
        panic!("bodies")
    };
    (
        body_index(&c.geometry, c.particles.spacing).expect("bodies"),
        bodies[0].bounds(),
    )
}

/// The coarse impact (dx = 0.5 mm, 3309 particles, ~2300 steps to 60 µs) at
/// 300 m/s on the CPU, every step checked for the damage invariants (D in
/// [0, 1] and non-decreasing, εp ≥ 0 and non-decreasing, all fields finite):
/// no particle is lost; block fragments fly off: some block particle ends more
/// than 3 dx outside the block's initial bounding box (measured 5.9 dx); and the energy stays
/// bounded: with the energy equation on, kinetic + internal energy equals the
/// projectile's initial kinetic energy to 1e-6 relative at every history row
/// (the pairwise-antisymmetric momentum and energy updates conserve it to
/// round-off: measured 2e-10; the internal energy holds the elastic energy and
/// everything the viscosity and the damage dissipate).
#[test]
fn impact_fragments_with_bounded_energy() {
    let c = case(IMPACT, &["particles.spacing=5e-4"]);
    let scene = Scene::new(&c);
    let state = rocksph::setup::try_build(&c).expect("build");
    let n = state.len();
    let ke0: f64 = (0..n)
        .map(|i| 0.5 * state.mass[i] * state.v[i].iter().map(|v| v * v).sum::<f64>())
        .sum();
    let mut cpu = CpuStepper::new(&scene);
    let mut inv = Invariants::new(&mut cpu, 1);
    let r = rocksph::driver::run_from(&scene, state, &mut inv, &Default::default()).expect("run");
    assert!(inv.checks > 1000, "{} checks", inv.checks);
    assert!(inv.max_damaged > n / 2, "{} damaged", inv.max_damaged);
    let s = &r.final_state;
    assert_eq!(s.len(), n);
    for row in &r.history {
        let total = row.kinetic_energy + row.internal_energy;
        assert!(
            (total / ke0 - 1.0).abs() < 1e-6,
            "step {}: KE + IE = {total} J against KE0 = {ke0} J",
            row.step
        );
    }
    let (body, [lo, hi]) = block_of(&c);
    let dx = c.particles.spacing;
    let out = (0..n)
        .filter(|&i| body[i] == 0)
        .map(|i| {
            let p = s.x[i];
            (0..2)
                .map(|d| (lo[d] - p[d]).max(p[d] - hi[d]))
                .fold(f64::MIN, f64::max)
        })
        .fold(f64::MIN, f64::max);
    eprintln!(
        "farthest block particle {out:.3e} m outside the block ({:.1} dx)",
        out / dx
    );
    assert!(out > 3.0 * dx, "no block fragment left the block: {out} m");
}

/// The rings with the artificial stress on the GPU path against the CPU
/// reference, 300 steps of the coarse scene through the collision's start: RMS
/// relative differences per field and history column below 5e-3 (the `rocksph
/// compare` default: f32 against f64).
#[test]
fn gpu_rings_match_cpu() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let c = case(
        RINGS,
        &[
            "particles.spacing=0.25",
            "numerics.artificial_stress=0.3",
            "run.end_time=20",
        ],
    );
    let r = rocksph::tools::compare::compare(&c, &ctx, 300, 0).expect("compare");
    println!("{}", rocksph::tools::compare::format(&r));
    assert!(r.worst_rms() < 5e-3, "worst RMS {}", r.worst_rms());
}

/// The impact on the GPU path against the CPU reference: 150 steps (the
/// projectile's first ~4 µs in the block, damage starting), the same 5e-3 RMS.
#[test]
fn gpu_impact_matches_cpu() {
    let Some(ctx) = gpu_common::gpu() else { return };
    let c = case(IMPACT, &["particles.spacing=5e-4"]);
    let r = rocksph::tools::compare::compare(&c, &ctx, 150, 0).expect("compare");
    println!("{}", rocksph::tools::compare::format(&r));
    assert!(r.worst_rms() < 5e-3, "worst RMS {}", r.worst_rms());
}
