//! The pass list: which passes one step runs and in which order, derived once from
//! the scene ([`PassList::of`]). Both steppers follow it: the CPU stepper
//! (`cpu::CpuStepper`) matches each [`Pass`] to its twin function in `src/cpu/`,
//! the GPU stepper maps each to its entry points in `shaders/`
//! (`gpu::dispatch::entry_points`), so the order is written here only
//! (docs/DESIGN.md, "The pass list").
//!
//! Physics options that live inside a pass (damage, artificial stress, rotation,
//! confinement, the moduli scatter, plane stress) are not passes: the CPU twins
//! branch on the scene, and the GPU composes a shader variant
//! (`gpu::shaders::Variant`).

use crate::state::Scene;

/// One pass of a step (leap-frog, docs/MODEL.md 7), named after its CPU twin and
/// its WGSL file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pass {
    /// Neighbour search at `x^n` (the binning on the GPU).
    Neighbours,
    /// The kernel correction matrix `B_i` (`kernel_correction = "full"`).
    Correction,
    /// Platen stress from the specimen (platen scenes).
    BoundaryStress,
    /// `a^n` from `σ^n`, viscosity with `v^{n-½}`.
    Momentum,
    /// `v^{n+½}` and the prescribed speeds of loaded arcs.
    IntegrateVelocity,
    /// `ė` with the time-centred velocity (`numerics.energy`).
    Energy,
    /// The platen particles' ghost velocity (platen scenes).
    BoundaryVelocity,
    /// `L` and `ρ̇` from `v^{n+½}`.
    VelocityGradient,
    /// `σ^{n+1}` (and the damage state in utss-damage scenes).
    Constitutive,
    /// `x^{n+1}`, `ρ^{n+1}`, `e^{n+1}`; platens move rigidly.
    IntegrateState,
    /// Conservative smoothing (`numerics.smoothing > 0`).
    Smoothing,
    /// Shepard density filter, every `numerics.shepard_every` steps.
    Shepard,
    /// The per-step check for non-finite and runaway values.
    Guard,
}

impl Pass {
    /// Every pass, in the order a step runs them.
    pub const ALL: [Pass; 13] = [
        Pass::Neighbours,
        Pass::Correction,
        Pass::BoundaryStress,
        Pass::Momentum,
        Pass::IntegrateVelocity,
        Pass::Energy,
        Pass::BoundaryVelocity,
        Pass::VelocityGradient,
        Pass::Constitutive,
        Pass::IntegrateState,
        Pass::Smoothing,
        Pass::Shepard,
        Pass::Guard,
    ];

    /// The pass's name: its CPU twin's function and the key of its timings.
    pub fn name(self) -> &'static str {
        match self {
            Pass::Neighbours => "neighbours",
            Pass::Correction => "correction",
            Pass::BoundaryStress => "boundary_stress",
            Pass::Momentum => "momentum",
            Pass::IntegrateVelocity => "integrate_velocity",
            Pass::Energy => "energy",
            Pass::BoundaryVelocity => "boundary_velocity",
            Pass::VelocityGradient => "velocity_gradient",
            Pass::Constitutive => "constitutive",
            Pass::IntegrateState => "integrate_state",
            Pass::Smoothing => "smoothing",
            Pass::Shepard => "shepard",
            Pass::Guard => "guard",
        }
    }
}

/// The passes of a scene, in step order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct PassList {
    passes: Vec<Pass>,
    /// Shepard runs on steps that are multiples of this (0: never).
    shepard_every: u64,
}

impl PassList {
    /// The passes `scene` runs, in order: [`Pass::ALL`] less those the scene does
    /// not use.
    pub fn of(scene: &Scene) -> PassList {
        let num = &scene.numerics;
        let shepard_every = num.shepard_every as u64;
        let passes = Pass::ALL
            .into_iter()
            .filter(|p| match p {
                Pass::Correction => scene.correction,
                Pass::BoundaryStress | Pass::BoundaryVelocity => scene.platens,
                Pass::Energy => num.energy,
                Pass::Smoothing => num.smoothing > 0.0,
                Pass::Shepard => shepard_every > 0,
                Pass::Neighbours
                | Pass::Momentum
                | Pass::IntegrateVelocity
                | Pass::VelocityGradient
                | Pass::Constitutive
                | Pass::IntegrateState
                | Pass::Guard => true,
            })
            .collect();
        PassList {
            passes,
            shepard_every,
        }
    }

    /// Every pass the scene runs on some step.
    pub fn passes(&self) -> &[Pass] {
        &self.passes
    }

    /// The passes of step number `step` (counted from 1 over the whole run, so a
    /// resumed run keeps the Shepard phase): all of [`Self::passes`], Shepard only
    /// on multiples of `numerics.shepard_every`.
    pub fn at_step(&self, step: u64) -> impl Iterator<Item = Pass> + '_ {
        self.passes
            .iter()
            .copied()
            .filter(move |p| *p != Pass::Shepard || step % self.shepard_every == 0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::Case;
    use Pass::*;

    fn list(json: &str, sets: &[&str]) -> PassList {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        PassList::of(&Scene::new(&Case::from_json(json, &sets).expect("case")))
    }

    /// The lists of docs/DESIGN.md's pass table for a few scenes: a platen UCS
    /// block as it comes (correction on by default, boundary passes), the same
    /// with everything off, then with energy, smoothing and Shepard on; a
    /// diametral disc (loaded arcs: no boundary passes) and a 3-D platen cylinder.
    #[test]
    fn lists_follow_the_design_table() {
        let ucs = include_str!("../cases/ucs-2d.json");
        let platen = [
            Neighbours,
            Correction,
            BoundaryStress,
            Momentum,
            IntegrateVelocity,
            BoundaryVelocity,
            VelocityGradient,
            Constitutive,
            IntegrateState,
            Guard,
        ];
        assert_eq!(list(ucs, &[]).passes(), &platen);
        let off = ["numerics.kernel_correction=\"none\""];
        assert_eq!(
            list(ucs, &off).passes(),
            &platen[..1]
                .iter()
                .chain(&platen[2..])
                .copied()
                .collect::<Vec<_>>()[..]
        );
        let all = list(
            ucs,
            &[
                "numerics.energy=true",
                "numerics.smoothing=0.1",
                "numerics.shepard_every=20",
            ],
        );
        assert_eq!(all.passes(), &Pass::ALL);
        // Shepard on multiples of shepard_every only.
        assert!(!all.at_step(19).any(|p| p == Shepard));
        assert!(all.at_step(40).any(|p| p == Shepard));
        assert_eq!(all.at_step(19).count(), Pass::ALL.len() - 1);
        let disc = list(include_str!("../cases/brazilian-2d.json"), &off);
        let arcs = [
            Neighbours,
            Momentum,
            IntegrateVelocity,
            VelocityGradient,
            Constitutive,
            IntegrateState,
            Guard,
        ];
        assert_eq!(disc.passes(), &arcs);
        let cylinder = list(include_str!("../cases/ucs-3d-cylinder.json"), &[]);
        assert_eq!(cylinder.passes(), &platen);
    }

    /// The list is [`Pass::ALL`]'s order: no scene reorders passes.
    #[test]
    fn lists_keep_the_order_of_all() {
        let all = list(
            include_str!("../cases/ucs-2d.json"),
            &["numerics.energy=true", "numerics.shepard_every=5"],
        );
        let pos = |p: &Pass| Pass::ALL.iter().position(|q| q == p).expect("in ALL");
        assert!(all.passes().windows(2).all(|w| pos(&w[0]) < pos(&w[1])));
    }
}
