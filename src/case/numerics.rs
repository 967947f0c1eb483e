//! Numerical parameters (`numerics`): kernel correction, CFL, artificial viscosity.

use serde::{Deserialize, Serialize};

/// Kernel-gradient correction (MODEL.md 3a).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelCorrection {
    /// Corrected velocity gradient and momentum (the default).
    #[default]
    Full,
    /// Plain SPH, as in the thesis.
    None,
}

/// Numerical options (MODEL.md 3, 6, 7).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    /// Courant number ξ of `Δt = ξ min h/(c + |v|)`.
    pub cfl: f64,
    /// Re-evaluate Δt every this many steps.
    pub dt_every: u32,
    /// Artificial viscosity α (linear term).
    pub av_alpha: f64,
    /// Artificial viscosity β (quadratic term).
    pub av_beta: f64,
    /// Viscosity singularity guard η/h (η = 0.1 h).
    pub av_eta: f64,
    /// Conservative smoothing coefficient α_cs ∈ [0, 0.5] (0 = off).
    pub smoothing: f64,
    /// Shepard density re-initialisation every this many steps (0 = off).
    pub shepard_every: u32,
    pub kernel_correction: KernelCorrection,
    /// Smallest eigenvalue of M below which a particle falls back to the plain
    /// gradient (MODEL.md 3a).
    pub correction_min_eigenvalue: f64,
    /// Integrate the energy equation (3.39); off for the linear EOS, which does not
    /// use e.
    pub energy: bool,
    /// Jaumann rotation terms in the deviatoric update.
    pub rotation: bool,
    /// Monaghan's artificial stress coefficient ε against the tensile
    /// instability (Gray, Monaghan & Swift 2001: 0.3; `physics::artificial_stress`);
    /// 0 = off. 2-D only.
    pub artificial_stress: f64,
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cfl: 0.3,
            dt_every: 10,
            av_alpha: 1.0,
            av_beta: 2.0,
            av_eta: 0.1,
            smoothing: 0.0,
            shepard_every: 0,
            kernel_correction: KernelCorrection::Full,
            correction_min_eigenvalue: 0.05,
            energy: false,
            rotation: true,
            artificial_stress: 0.0,
        }
    }
}
