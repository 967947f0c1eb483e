//! Heterogeneity model I: a Weibull strength factor per particle (thesis 3.3;
//! MODEL.md 10.1). σc and σt (hence pT) of particle i are multiplied by w_i.
//!
//! `w = λ (−ln x)^{1/m}` (inverse CDF of the Weibull distribution with shape m and
//! scale λ), rand_distr's `Weibull` sampling `x` uniform on (0, 1] (`OpenClosed01`,
//! one `u64` of the stream per draw) from a ChaCha8 stream seeded with the case's
//! seed: the same case and seed give the same factors on every machine and backend
//! (the factors are drawn on the host in f64 and uploaded; the test
//! `weibull_draws_are_pinned` holds the first draws to literal values). Figures
//! recorded before rand_distr came in used `λ (−ln(1 − u))^{1/m}` with `u` on
//! [0, 1), a different sequence from the same seed (VALIDATION.md).
//! Normalisation: `unit-scale` λ = 1 (the thesis; mean Γ(1 + 1/m)), or `unit-mean`
//! λ = 1/Γ(1 + 1/m) (mean 1).
//!
//! Weakest-link volume scaling (`heterogeneity.reference_spacing`, both models):
//! by Weibull's weakest-link theory (Weibull 1939, "A statistical theory of the
//! strength of materials"; 1951, J. Appl. Mech. 18, 293) the characteristic
//! strength of a volume V with shape m is σ0(V) = σ0(V_ref) (V_ref/V)^{1/m}. A
//! factor drawn without regard to the particle's volume makes the specimen's
//! strength depend on the spacing (a finer lattice holds more, smaller, weaker
//! links). With the reference spacing set, particle i (shape m_i) of volume
//! V = dx^D gets its factor multiplied by (V_ref/V)^{1/m_i} =
//! (reference_spacing/dx)^{D/m_i}: D = 3 in 3-D; D = 2 in 2-D, where the particle
//! is the column dx² t through the slab and the thickness t is the same at every
//! spacing, so it cancels from V_ref/V (using dx² t or the in-plane area dx² gives
//! the same factor). The drawn distribution then holds at the reference spacing,
//! whatever spacing the case runs at.

use crate::case::{WeibullModuli, WeibullNormalisation};
use crate::state::ParticleState;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Weibull};
use thiserror::Error;

/// Weibull parameters rand_distr refuses (a shape or scale not positive and finite).
#[derive(Debug, Error, Clone, Copy, PartialEq)]
#[error("Weibull shape {shape} and scale {scale} must be positive and finite")]
pub struct WeibullError {
    pub shape: f64,
    pub scale: f64,
}

/// The Weibull distribution of shape `shape` (m) and scale `scale` (λ):
/// `λ (−ln x)^{1/m}`, `x` on (0, 1] (rand_distr).
pub fn weibull(shape: f64, scale: f64) -> Result<Weibull<f64>, WeibullError> {
    if !(shape > 0.0 && shape.is_finite() && scale > 0.0 && scale.is_finite()) {
        return Err(WeibullError { shape, scale });
    }
    Weibull::new(scale, shape).map_err(|_| WeibullError { shape, scale })
}

/// One draw of `dist` from `rng` (one `u64` of the stream).
pub fn sample_factor(dist: &Weibull<f64>, rng: &mut impl Rng) -> f64 {
    dist.sample(rng)
}

/// Γ(x) for x > 0 by the Lanczos approximation (g = 7, n = 9; relative error
/// below 1e-13 on [0.5, 10]).
pub fn gamma(x: f64) -> f64 {
    const G: f64 = 7.0;
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return std::f64::consts::PI / ((std::f64::consts::PI * x).sin() * gamma(1.0 - x));
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + G + 0.5;
    for (k, c) in C.iter().enumerate().skip(1) {
        a += c / (x + k as f64);
    }
    (2.0 * std::f64::consts::PI).sqrt() * t.powf(x + 0.5) * (-t).exp() * a
}

/// The Weibull scale λ of a normalisation: 1 (`unit-scale`, the thesis) or
/// 1/Γ(1 + 1/m) (`unit-mean`).
pub fn weibull_scale(shape: f64, norm: WeibullNormalisation) -> f64 {
    match norm {
        WeibullNormalisation::UnitScale => 1.0,
        WeibullNormalisation::UnitMean => 1.0 / gamma(1.0 + 1.0 / shape),
    }
}

/// Fill `out` with Weibull factors `λ (−ln x)^{1/m}` ([`weibull`]), in index
/// order, from ChaCha8 stream `stream` of `seed`.
fn weibull_fill(
    out: &mut [f64],
    shape: f64,
    seed: u64,
    stream: u64,
    norm: WeibullNormalisation,
) -> Result<(), WeibullError> {
    let dist = weibull(shape, weibull_scale(shape, norm))?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    for w in out.iter_mut() {
        *w = sample_factor(&dist, &mut rng);
    }
    Ok(())
}

/// Draw the strength factors of all particles, in index order, from stream 0 of
/// the seed (platen particles get one too; it is never used).
pub fn weibull_strength(
    state: &mut ParticleState,
    shape: f64,
    seed: u64,
    norm: WeibullNormalisation,
) -> Result<(), WeibullError> {
    weibull_fill(&mut state.strength_factor, shape, seed, 0, norm)
}

/// Draw the elastic-modulus factors of all particles (the optional moduli
/// scatter of model I, MODEL.md 10.1), in index order, from stream 1 of the seed,
/// so they are independent of the strength factors.
pub fn weibull_moduli(
    state: &mut ParticleState,
    moduli: &WeibullModuli,
    seed: u64,
) -> Result<(), WeibullError> {
    weibull_fill(
        &mut state.modulus_factor,
        moduli.shape,
        seed,
        1,
        moduli.normalisation,
    )
}

/// The weakest-link factor (reference_spacing/dx)^{D/m} of a particle of shape m
/// and spacing dx in D dimensions (the module doc); exactly 1 where the
/// reference spacing is the spacing.
pub fn weakest_link_scale(reference_spacing: f64, spacing: f64, dims: usize, shape: f64) -> f64 {
    (reference_spacing / spacing).powf(dims as f64 / shape)
}

/// Multiply every strength factor by its weakest-link factor, the shape being
/// `shapes[material[i]]` (one shape per material index); particles whose index
/// has no shape are left alone. Callers skip this where the reference spacing
/// is absent, which keeps the drawn factors bit for bit.
pub fn weakest_link(
    factor: &mut [f64],
    material: &[u32],
    shapes: &[f64],
    reference_spacing: f64,
    spacing: f64,
    dims: usize,
) {
    let scale: Vec<f64> = shapes
        .iter()
        .map(|m| weakest_link_scale(reference_spacing, spacing, dims, *m))
        .collect();
    for (w, k) in factor.iter_mut().zip(material) {
        if let Some(s) = scale.get(*k as usize) {
            *w *= s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::state::Group;

    /// Γ at known values: Γ(1) = 1, Γ(5) = 24, Γ(1/2) = √π, Γ(1.1) = 0.951350769866873.
    #[test]
    fn gamma_known_values() {
        for (x, g) in [
            (1.0, 1.0),
            (5.0, 24.0),
            (0.5, std::f64::consts::PI.sqrt()),
            (1.1, 0.951_350_769_866_873),
        ] {
            assert!((gamma(x) / g - 1.0).abs() < 1e-12, "Γ({x}) = {}", gamma(x));
        }
    }

    /// Reproducibility across machines and releases: the first draws of each
    /// stream for fixed seeds, as literal values (the shortest decimals that give
    /// back the f64, 15-17 digits), compared to 1e-15 relative (the ln and powf of another libm
    /// may round the last bit differently). Model I's strength factors (stream 0,
    /// seed 7, m = 10) and moduli factors (stream 1, seed 7, m = 5), both
    /// `unit-scale`, and model II's strength stream (stream 2, seed 1, m = 10 and
    /// m = 1.5). The values were drawn with rand_chacha 0.10.0 and rand_distr
    /// 0.6.0 (the Cargo.lock's) by a separate program that calls only those
    /// crates; a change of either crate's sampling, of the seeding or of the
    /// stream layout fails here.
    #[test]
    fn weibull_draws_are_pinned() {
        let close = |got: &[f64], want: &[f64], what: &str| {
            for (g, w) in got.iter().zip(want) {
                assert!((g / w - 1.0).abs() < 1e-15, "{what}: {got:?} vs {want:?}");
            }
        };
        let mut s = ParticleState {
            strength_factor: vec![0.0; 4],
            modulus_factor: vec![0.0; 4],
            ..Default::default()
        };
        weibull_strength(&mut s, 10.0, 7, WeibullNormalisation::UnitScale).expect("shape");
        close(
            &s.strength_factor,
            &[
                1.0632460866286608,
                1.059585351635647,
                0.9004908512593814,
                0.8920808335702783,
            ],
            "model I strength",
        );
        let moduli = WeibullModuli {
            shape: 5.0,
            normalisation: WeibullNormalisation::UnitScale,
        };
        weibull_moduli(&mut s, &moduli, 7).expect("shape");
        close(
            &s.modulus_factor,
            &[
                0.37999048902302646,
                1.3630408569337176,
                0.79930938257418,
                0.9141691616160326,
            ],
            "model I moduli",
        );
        let micro = |m: f64| -> Vec<f64> {
            let dist = weibull(m, 1.0).expect("shape");
            let mut rng = crate::setup::microstructure::stream(
                1,
                crate::setup::microstructure::STREAM_STRENGTH,
            );
            (0..4).map(|_| sample_factor(&dist, &mut rng)).collect()
        };
        close(
            &micro(10.0),
            &[
                0.8166527768610315,
                0.9081662907175195,
                1.008531217550873,
                0.960715719797858,
            ],
            "model II, m = 10",
        );
        close(
            &micro(1.5),
            &[
                0.25916894105100674,
                0.5261414511042485,
                1.0582679361375114,
                0.7655366363825086,
            ],
            "model II, m = 1.5",
        );
        assert!(weibull(0.0, 1.0).is_err() && weibull(10.0, f64::NAN).is_err());
    }

    /// Sample mean and variance of 200 000 draws against the Weibull moments
    /// λΓ(1+1/m) and λ²(Γ(1+2/m) − Γ(1+1/m)²): within 5 standard errors.
    #[test]
    fn weibull_moments_and_determinism() {
        let n = 200_000;
        let mut s = ParticleState {
            strength_factor: vec![1.0; n],
            group: vec![Group::Specimen; n],
            x: vec![[0.0; 3]; n],
            ..Default::default()
        };
        for m in [3.0, 10.0] {
            for norm in [
                WeibullNormalisation::UnitScale,
                WeibullNormalisation::UnitMean,
            ] {
                weibull_strength(&mut s, m, 7, norm).expect("valid shape");
                let lam = if norm == WeibullNormalisation::UnitMean {
                    1.0 / gamma(1.0 + 1.0 / m)
                } else {
                    1.0
                };
                let mean = lam * gamma(1.0 + 1.0 / m);
                let var = lam * lam * (gamma(1.0 + 2.0 / m) - gamma(1.0 + 1.0 / m).powi(2));
                let sm = s.strength_factor.iter().sum::<f64>() / n as f64;
                let sv = s
                    .strength_factor
                    .iter()
                    .map(|w| (w - sm).powi(2))
                    .sum::<f64>()
                    / (n - 1) as f64;
                assert!(
                    (sm - mean).abs() < 5.0 * (var / n as f64).sqrt(),
                    "m {m}: mean {sm} vs {mean}"
                );
                assert!((sv / var - 1.0).abs() < 0.02, "m {m}: var {sv} vs {var}");
            }
        }
        let first = s.strength_factor.clone();
        weibull_strength(&mut s, 10.0, 7, WeibullNormalisation::UnitMean).expect("valid shape");
        assert_eq!(first, s.strength_factor, "same seed, same factors");
    }
}
