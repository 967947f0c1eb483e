//! The CPU reference stepper (f64): one function per GPU pass, with the same
//! names, called in the order of the scene's pass list ([`crate::passes`]):
//! [`CpuStepper`] matches each [`Pass`] to its twin here.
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
pub mod integrate_state;
pub mod integrate_velocity;
pub mod momentum;
pub mod neighbours;
pub mod shepard;
pub mod smoothing;
pub mod velocity_gradient;

use crate::passes::{Pass, PassList};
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
    /// The passes of a step, in order.
    passes: PassList,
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
            passes: PassList::of(scene),
            times: PassTimes::default(),
            last_counts: (0, 0),
        }
    }

    /// The state in place (no copy), for tests.
    pub fn state(&self) -> &ParticleState {
        &self.state
    }

    /// One step: the passes of [`PassList::at_step`] in order, each timed under
    /// its name. Returns the guard's finding on the new state, if any.
    fn step(&mut self, ctl: &StepControl) -> Option<(usize, guard::Violation)> {
        self.steps_done += 1;
        let mut bad = None;
        let mut nb = std::mem::take(&mut self.nb);
        let passes = std::mem::take(&mut self.passes);
        for pass in passes.at_step(self.steps_done) {
            let t = Instant::now();
            self.run_pass(pass, ctl, &mut nb, &mut bad);
            self.times.add(pass.name(), t.elapsed());
        }
        self.passes = passes;
        self.last_confinement = ctl.confinement;
        self.last_speed = ctl.boundary_speed;
        self.nb = nb;
        bad
    }

    /// The CPU twin of `pass`.
    fn run_pass(
        &mut self,
        pass: Pass,
        ctl: &StepControl,
        nb: &mut neighbours::Neighbours,
        bad: &mut Option<(usize, guard::Violation)>,
    ) {
        let sc = &self.scene;
        let dims = sc.dims;
        match pass {
            Pass::Neighbours => {
                self.verlet.update(&self.state.x, dims, &sc.kernel, nb);
                self.last_counts = (nb.candidates, nb.pairs.len() as u64);
            }
            Pass::Correction => correction::correction(
                &self.state,
                nb,
                dims,
                sc.numerics.correction_min_eigenvalue,
                &mut self.b,
            ),
            Pass::BoundaryStress => {
                boundary::boundary_stress(&mut self.state, nb, sc.load_axis, sc.lateral_fixed)
            }
            Pass::Momentum => {
                momentum::momentum(sc, &self.state, nb, &self.b, ctl.confinement, &mut self.acc)
            }
            Pass::IntegrateVelocity => {
                integrate_velocity::integrate_velocity(sc, &mut self.state, &self.acc, ctl)
            }
            Pass::Energy => energy::energy(
                sc,
                &self.state,
                nb,
                &self.b,
                &self.acc,
                ctl.dt,
                &mut self.de,
            ),
            Pass::BoundaryVelocity => boundary::boundary_velocity(
                &mut self.state,
                nb,
                ctl.boundary_speed,
                sc.load_axis,
                sc.lateral_fixed,
            ),
            Pass::VelocityGradient => velocity_gradient::velocity_gradient(
                &self.state,
                nb,
                &self.b,
                &mut self.l,
                &mut self.drho,
            ),
            Pass::Constitutive => constitutive::constitutive(sc, &mut self.state, &self.l, ctl.dt),
            Pass::IntegrateState => {
                integrate_state::integrate_state(sc, &mut self.state, &self.drho, &self.de, ctl)
            }
            Pass::Smoothing => smoothing::smoothing(sc, &mut self.state, nb, sc.numerics.smoothing),
            Pass::Shepard => shepard::shepard(sc, &mut self.state, nb),
            Pass::Guard => *bad = guard::check(sc, &self.state),
        }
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
        // The guard on the state given (taken = 0), then as the last pass of
        // every step.
        for k in 0..=steps.len() {
            let bad = if k == 0 {
                let t = Instant::now();
                let bad = guard::check(&self.scene, &self.state);
                self.times.add(Pass::Guard.name(), t.elapsed());
                bad
            } else {
                self.step(&steps[k - 1])
            };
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
