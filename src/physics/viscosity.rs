//! Monaghan artificial viscosity (thesis 3.30-3.32; MODEL.md 3).
//!
//! `μ_ij = h v_ij·x_ij / (r_ij² + η²)` when `v_ij·x_ij < 0`, and
//! `Π_ij = (-α c̄_ij μ_ij + β μ_ij²) / ρ̄_ij`; zero for separating pairs.

/// `η² = (η_h h)²`, the singularity guard of `μ_ij` (`numerics.av_eta` = η_h,
/// a fraction of h).
pub fn eta2(av_eta: f64, h: f64) -> f64 {
    let eta = av_eta * h;
    eta * eta
}

/// `Π_ij`, given `v_ij·x_ij`, `r_ij²`, `h`, `η²`, the pair-mean sound speed and
/// density, and the coefficients α, β.
#[allow(clippy::too_many_arguments)]
pub fn pi_ij(
    vx: f64,
    r2: f64,
    h: f64,
    eta2: f64,
    c_bar: f64,
    rho_bar: f64,
    alpha: f64,
    beta: f64,
) -> f64 {
    if vx >= 0.0 {
        return 0.0;
    }
    let mu = h * vx / (r2 + eta2);
    (-alpha * c_bar * mu + beta * mu * mu) / rho_bar
}
