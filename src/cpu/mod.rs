//! The CPU reference stepper (f64): one function per GPU pass, with the same
//! names, called in the order the GPU runs them.
//!
//! One step (MODEL.md 7, leap-frog with velocities at half steps):
//! 1. `neighbours` at `x^n`;  2. `correction` (`B_i`);
//! 3. `boundary_stress` (platen scenes: platen stress from the specimen);
//! 4. `momentum` (`a^n` from `σ^n`, viscosity with `v^{n-½}`);
//! 5. `integrate_velocity` (`v^{n+½}`, prescribed speeds of loaded arcs);
//!    then `energy` (`ė` with the time-centred velocity) where the scene asks;
//! 6. `boundary_velocity` (platen scenes: the platen particles' ghost velocity);
//! 7. `velocity_gradient` (`L`, `ρ̇` from `v^{n+½}`);  8. `constitutive` (`σ^{n+1}`);
//! 9. `integrate_state` (`x^{n+1}`, `ρ^{n+1}`, `e^{n+1}`; platens move rigidly);
//! 10. `smoothing` and `shepard` where the scene asks for them;
//! 11. `guard` (the per-step check for non-finite and runaway values: failure detection).

// Index loops over tensor components mirror the WGSL twins and the equations.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod constitutive;
pub mod correction;
pub mod diagnostics;
pub mod energy;
use crate::guard;
pub mod integrate;
pub mod momentum;
pub mod neighbours;
pub mod smoothing;
pub mod velocity_gradient;

use crate::physics::tensor::{Mat3, IDENTITY};
use crate::state::{
    BackendInfo, Diagnostics, ParticleState, Scene, SolverError, StepControl, Stepper, Vec3,
};
use std::time::{Duration, Instant};

/// Wall time spent in each pass, for `rocksph bench`.
#[derive(Debug, Clone, Default)]
pub struct PassTimes {
    pub entries: Vec<(&'static str, Duration)>,
}

impl PassTimes {
    fn add(&mut self, name: &'static str, t: Duration) {
        if let Some(e) = self.entries.iter_mut().find(|e| e.0 == name) {
            e.1 += t;
        } else {
            self.entries.push((name, t));
        }
    }
}

/// The CPU reference solver.
pub struct CpuStepper {
    scene: Scene,
    state: ParticleState,
    acc: Vec<Vec3>,
    de: Vec<f64>,
    drho: Vec<f64>,
    b: Vec<Mat3>,
    l: Vec<Mat3>,
    last_confinement: f64,
    last_speed: f64,
    /// Neighbour lists, refilled every step into the same buffers from the
    /// Verlet candidates.
    nb: neighbours::Neighbours,
    verlet: neighbours::Verlet,
    steps_done: u64,
    /// Per-pass wall time accumulated over all steps.
    pub times: PassTimes,
    /// Candidate pairs tested and pairs kept by the last neighbour search.
    pub last_counts: (u64, u64),
}

impl CpuStepper {
    pub fn new(scene: &Scene) -> CpuStepper {
        CpuStepper {
            scene: scene.clone(),
            state: ParticleState::default(),
            acc: Vec::new(),
            de: Vec::new(),
            drho: Vec::new(),
            b: Vec::new(),
            l: Vec::new(),
            last_confinement: 0.0,
            last_speed: 0.0,
            nb: neighbours::Neighbours::default(),
            verlet: neighbours::Verlet::default(),
            steps_done: 0,
            times: PassTimes::default(),
            last_counts: (0, 0),
        }
    }

    /// The state in place (no copy), for tests.
    pub fn state(&self) -> &ParticleState {
        &self.state
    }

    fn step(&mut self, ctl: &StepControl) {
        let sc = &self.scene;
        let dims = sc.dims;
        let mut t = Instant::now();
        let mut lap = |times: &mut PassTimes, name: &'static str| {
            let now = Instant::now();
            times.add(name, now - t);
            t = now;
        };
        let mut nb = std::mem::take(&mut self.nb);
        self.verlet.update(&self.state.x, dims, &sc.kernel, &mut nb);
        self.last_counts = (nb.candidates, nb.pairs.len() as u64);
        lap(&mut self.times, "neighbours");
        if sc.correction {
            correction::correction(
                &self.state,
                &nb,
                dims,
                sc.numerics.correction_min_eigenvalue,
                &mut self.b,
            );
            lap(&mut self.times, "correction");
        }
        if sc.platens {
            boundary::boundary_stress(&mut self.state, &nb, sc.load_axis, sc.lateral_fixed);
            lap(&mut self.times, "boundary_stress");
        }
        momentum::momentum(
            sc,
            &self.state,
            &nb,
            &self.b,
            ctl.confinement,
            &mut self.acc,
        );
        lap(&mut self.times, "momentum");
        integrate::integrate_velocity(sc, &mut self.state, &self.acc, ctl);
        lap(&mut self.times, "integrate_velocity");
        if sc.numerics.energy {
            energy::energy(
                sc,
                &self.state,
                &nb,
                &self.b,
                &self.acc,
                ctl.dt,
                &mut self.de,
            );
            lap(&mut self.times, "energy");
        }
        if sc.platens {
            boundary::boundary_velocity(
                &mut self.state,
                &nb,
                ctl.boundary_speed,
                sc.load_axis,
                sc.lateral_fixed,
            );
            lap(&mut self.times, "boundary_velocity");
        }
        velocity_gradient::velocity_gradient(
            &self.state,
            &nb,
            &self.b,
            &mut self.l,
            &mut self.drho,
        );
        lap(&mut self.times, "velocity_gradient");
        constitutive::constitutive(sc, &mut self.state, &self.l, ctl.dt);
        lap(&mut self.times, "constitutive");
        integrate::integrate_state(sc, &mut self.state, &self.drho, &self.de, ctl);
        lap(&mut self.times, "integrate_state");
        self.steps_done += 1;
        if sc.numerics.smoothing > 0.0 {
            smoothing::smoothing(sc, &mut self.state, &nb, sc.numerics.smoothing);
            lap(&mut self.times, "smoothing");
        }
        let every = sc.numerics.shepard_every as u64;
        if every > 0 && self.steps_done % every == 0 {
            smoothing::shepard(sc, &mut self.state, &nb);
            lap(&mut self.times, "shepard");
        }
        self.last_confinement = ctl.confinement;
        self.last_speed = ctl.boundary_speed;
        self.nb = nb;
    }
}

impl Stepper for CpuStepper {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            backend: "cpu".into(),
            adapter: format!(
                "cpu reference (f64, {} threads)",
                rayon::current_num_threads()
            ),
            driver: String::new(),
            api: String::new(),
        }
    }

    fn upload(&mut self, state: &ParticleState) -> Result<(), SolverError> {
        let n = state.len();
        self.state = state.clone();
        self.verlet.invalidate();
        self.acc = vec![[0.0; 3]; n];
        self.de = vec![0.0; n];
        self.drho = vec![0.0; n];
        self.b = vec![IDENTITY; n];
        self.l = vec![[[0.0; 3]; 3]; n];
        Ok(())
    }

    fn advance(&mut self, steps: &[StepControl]) -> Result<(), SolverError> {
        // The guard on the state given (taken = 0), then after every step.
        for k in 0..=steps.len() {
            if k > 0 {
                self.step(&steps[k - 1]);
            }
            let t = Instant::now();
            let bad = guard::check(&self.scene, &self.state);
            self.times.add("guard", t.elapsed());
            if let Some((particle, v)) = bad {
                return Err(SolverError::Guard {
                    taken: k,
                    particle,
                    reason: v.describe(&self.scene.guard),
                });
            }
        }
        Ok(())
    }

    fn diagnostics(&mut self) -> Result<Diagnostics, SolverError> {
        Ok(diagnostics::reduce(
            &self.scene,
            &self.state,
            &self.acc,
            self.last_confinement,
            self.last_speed,
        ))
    }

    fn download(&mut self) -> Result<ParticleState, SolverError> {
        Ok(self.state.clone())
    }

    fn set_steps_done(&mut self, steps: u64) {
        self.steps_done = steps;
    }
}
