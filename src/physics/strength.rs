//! The UTSS elasto-plastic damage model (thesis section 3.2; MODEL.md 5):
//! Unified Twin Shear Strength deviatoric shape (3.49-3.52), pressure-dependent
//! intact / fractured / damaged meridians (3.53-3.59, 3.63-3.68), the exact radial
//! return with damage (3.72-3.80, MODEL.md 5.3), and the pressure cutoff
//! (MODEL.md 5.5).
//!
//! Sign convention: stress positive in tension, `σm = tr σ / 3`,
//! `p* = σm / pT` (negative in compression), `pT = σt / 3`.

use super::tensor::{det, sym, Sym6};
use crate::case::{DamageUpdate, MaterialProperties};

const SIN60: f64 = 0.866_025_403_784_438_6;
const SQRT_2_3: f64 = 0.816_496_580_927_726;
const SQRT_3_2: f64 = 1.224_744_871_391_589;

/// Strength constants of one particle (σc and σt already scaled by its Weibull
/// strength factor).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strength {
    /// Uniaxial compressive strength σc, Pa.
    pub sigma_c: f64,
    /// Uniaxial tensile strength σt, Pa.
    pub sigma_t: f64,
    /// UTSS weighting b ∈ [0, 1] (3.52).
    pub b: f64,
    /// rt / rc (3.62).
    pub rtc: f64,
    /// Intact meridian A (1 - p*)^N.
    pub a: f64,
    pub n: f64,
    /// Fractured meridian B (-p*)^M.
    pub bf: f64,
    pub m: f64,
    /// Plastic strain to fracture D1 (1 - p*)^D2 (D1 already multiplied by the
    /// crack band's l_c/dx where `material.regularisation` is `crack-band`).
    pub d1: f64,
    pub d2: f64,
    /// `material.damage_update = "explicit"`: the thesis' return at fixed D_old
    /// (3.79-3.80), else the implicit one (`return_map`).
    pub explicit: bool,
    /// Largest damage increment ΔD of one return: `Δt/τc` for the damage-rate
    /// limit (set per step by [`Strength::for_step`]), else infinite.
    pub damage_cap: f64,
    /// τc of the damage-rate limit, s; 0: none.
    pub damage_rate_time: f64,
    /// The damage-rate limit acts only on a trial state with a tensile major
    /// principal stress (`case::DamageRateScope::Tension`).
    pub rate_tension_only: bool,
    /// Tensile fracture strain εtf of `material.tensile_failure = "softening"`
    /// (`d1`, the crack band's scale included); 0: the outright cutoff.
    pub tensile_fracture_strain: f64,
}

/// What the return did to a particle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Returned {
    pub mean: f64,
    pub dev: Sym6,
    pub damage: f64,
    /// Effective plastic strain increment Δεp.
    pub plastic_increment: f64,
    /// The pressure cutoff failed the particle outright (`D = 1`, σ = 0).
    pub failed: bool,
}

/// The smallest strength factor the strength model uses. A Weibull draw
/// `(−ln x)^{1/m}` (rand_distr, `x` on (0, 1]) is exactly 0 at `x = 1` (and tiny for
/// `x` near 1 at small m,
/// e.g. m = 1.5, cases/ucs-2d-weibull-m1.5.json); w = 0 would make pT = 0, so
/// `p* = σm / pT` infinite and `σc (A (1 − p*)^N − D (…))` = 0 · ∞ = NaN (MODEL.md
/// 5.2). At 1e-6 the uniaxial strengths are 1e-6 of the material's (157 Pa in
/// compression for granite); under a confining σm the radius scales as
/// `w^{1−N}` (σc w A (−σm / (pT w))^N for |σm| ≫ pT w; N = 0.8536 for granite),
/// so the floor changes only draws with w < 1e-6, probability
/// `1 − exp(−1e-6^m)` ≈ 1e-9 per particle at m = 1.5. Every term stays finite in
/// f32 too (|p*| ≈ |σm| / 5.4 Pa ≲ 1e8). Twin: `STRENGTH_FACTOR_MIN` in
/// shaders/shared/strength.wgsl.
pub const STRENGTH_FACTOR_MIN: f64 = 1e-6;

/// The strength of a particle of material `m` with strength factor `w` (MODEL.md
/// 10.1: σc and σt, hence pT, scale with w), w floored at [`STRENGTH_FACTOR_MIN`],
/// with the material's damage law (`case::DamageUpdate`, `case::Regularisation`:
/// D1 times the crack band's l_c/dx; the damage-rate cap is set per step by
/// `Strength::for_step`).
pub fn particle_strength(m: &MaterialProperties, w: f64) -> Strength {
    let w = w.max(STRENGTH_FACTOR_MIN);
    let law = &m.damage_law;
    Strength {
        sigma_c: m.compressive_strength * w,
        sigma_t: m.tensile_strength * w,
        b: m.twin_shear_b,
        rtc: m.rtc,
        a: m.intact_a,
        n: m.intact_n,
        bf: m.fractured_b,
        m: m.fractured_m,
        d1: m.damage_d1 * law.fracture_strain_scale,
        d2: m.damage_d2,
        explicit: law.update == DamageUpdate::Explicit,
        damage_cap: f64::INFINITY,
        damage_rate_time: law.damage_rate_time,
        rate_tension_only: law.damage_rate_tension_only,
        tensile_fracture_strain: if law.tension_softening {
            m.damage_d1 * law.fracture_strain_scale
        } else {
            0.0
        },
    }
}

/// `J2 = S:S / 2` of a deviator.
pub fn j2(s: &Sym6) -> f64 {
    0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]
}

/// `J3 = det S`.
pub fn j3(s: &Sym6) -> f64 {
    det(&sym(s))
}

/// Lode angle θ ∈ [0, π/3] from `cos 3θ = (3√3/2) J3 / J2^{3/2}` (MODEL.md 0):
/// 0 on the tensile meridian, π/3 on the compressive one. Zero for a zero deviator.
pub fn lode_angle(s: &Sym6) -> f64 {
    let j2 = j2(s);
    if j2.is_nan() || j2 <= 0.0 || !j2.is_finite() {
        return 0.0;
    }
    // Normalise first: J3/J2^{3/2} of S/sqrt(J2) is the same number without the
    // underflow of J2^{3/2} for tiny deviators.
    let k = 1.0 / j2.sqrt();
    let c = 1.5 * 3f64.sqrt() * j3(&s.map(|x| x * k));
    c.clamp(-1.0, 1.0).acos() / 3.0
}

/// The major principal stress `σ1 = σm + (2/3) σeff cos θ` of a state with mean
/// stress `mean`, `σeff = sqrt(3 J2)` and Lode angle θ ∈ [0, π/3] (0 on the
/// tensile meridian, where `S = diag(2s, −s, −s)`), Pa.
pub fn major_principal(mean: f64, sigma_eff: f64, theta: f64) -> f64 {
    mean + 2.0 / 3.0 * sigma_eff * theta.cos()
}

impl Strength {
    /// Hydrostatic tensile limit pT = σt / 3, Pa.
    pub fn p_t(&self) -> f64 {
        self.sigma_t / 3.0
    }

    /// Normalised intact, fractured and damaged strengths at `p*` (3.55-3.57).
    pub fn meridians(&self, p_star: f64, damage: f64) -> (f64, f64, f64) {
        let intact = if p_star < 1.0 {
            self.a * (1.0 - p_star).powf(self.n)
        } else {
            0.0
        };
        let fractured = if p_star < 0.0 {
            self.bf * (-p_star).powf(self.m)
        } else {
            0.0
        };
        (intact, fractured, intact - damage * (intact - fractured))
    }

    /// Compressive-meridian radius `rc = sqrt(2/3) σc σD*`, Pa.
    pub fn rc(&self, mean: f64, damage: f64) -> f64 {
        SQRT_2_3 * self.sigma_c * self.meridians(mean / self.p_t(), damage).2
    }

    /// `r(θ) / rc` of the UTSS shape (3.49-3.52) with `rt = rtc rc`.
    pub fn shape(&self, theta: f64) -> f64 {
        let rt = self.rtc;
        let third = std::f64::consts::FRAC_PI_3;
        let inner = rt * SIN60 / (rt * theta.sin() + (third - theta).sin());
        let theta_b = ((2.0 / rt - 1.0) / 3f64.sqrt()).atan();
        let outer = if theta <= theta_b {
            rt / theta.cos()
        } else {
            1.0 / (third - theta).cos()
        };
        (1.0 - self.b) * inner + self.b * outer
    }

    /// Deviatoric radius of the surface `r(σm, θ, D)`, Pa.
    pub fn radius(&self, mean: f64, theta: f64, damage: f64) -> f64 {
        self.rc(mean, damage) * self.shape(theta)
    }

    /// The major principal stress at which an undamaged stress point reaches
    /// the surface (3.49-3.57, D = 0) under a confinement `s3` ≥ 0, compression
    /// positive (Pa): the principal state is (−σ1, −σ2, −s3) in the code's
    /// tension-positive convention, with σ2 = s3 (triaxial compression, the
    /// compressive meridian θ = π/3, as Zhao's tests) when `plane_strain_nu` is
    /// `None`, or σ2 = ν (σ1 + s3) (elastic plane strain, ε_zz = 0) with
    /// `Some(ν)`. Found by bisection of the deviatoric radius √(2 J2) − r(σm, θ, 0) on σ1 ∈ [s3, s3 + 10⁴ σc]
    /// to 1e-10 of σc; NaN if the surface is not crossed there.
    pub fn failure_major_stress(&self, s3: f64, plane_strain_nu: Option<f64>) -> f64 {
        let excess = |s1: f64| {
            let s2 = plane_strain_nu.map_or(s3, |nu| nu * (s1 + s3));
            let (a, b, c) = (-s1, -s2, -s3);
            let mean = (a + b + c) / 3.0;
            let dev: Sym6 = [a - mean, b - mean, c - mean, 0.0, 0.0, 0.0];
            (2.0 * j2(&dev)).sqrt() - self.radius(mean, lode_angle(&dev), 0.0)
        };
        let (mut lo, mut hi) = (s3, s3 + 1e4 * self.sigma_c);
        if excess(lo) > 0.0 || excess(hi) < 0.0 {
            return f64::NAN;
        }
        while hi - lo > 1e-10 * self.sigma_c {
            let mid = 0.5 * (lo + hi);
            if excess(mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Plastic strain to fracture `εpf = D1 (1 - p*)^D2` (3.59), floored at 1e-12.
    pub fn fracture_strain(&self, mean: f64) -> f64 {
        let p = mean / self.p_t();
        (self.d1 * (1.0 - p).max(0.0).powf(self.d2)).max(1e-12)
    }

    /// Softening modulus `H = −dσeff/dεp` of the damaged surface at `(σm, θ)`:
    /// `σc (r/rc)(σi* − σf*)/εpf`, Pa (the surface's σeff falls linearly in D,
    /// D grows by Δεp/εpf). The implicit return stops short of `D = 1` only
    /// where `H < 3G` (MODEL.md 5.4).
    pub fn softening_modulus(&self, mean: f64, theta: f64) -> f64 {
        let (intact, fractured, _) = self.meridians(mean / self.p_t(), 0.0);
        self.sigma_c * self.shape(theta) * (intact - fractured) / self.fracture_strain(mean)
    }

    /// The constants for one step of length `dt`: the damage-rate limit's cap
    /// `ΔD ≤ dt/τc` (unchanged without the limit).
    pub fn for_step(&self, dt: f64) -> Strength {
        let mut s = *self;
        if self.damage_rate_time > 0.0 {
            s.damage_cap = dt / self.damage_rate_time;
        }
        s
    }

    /// The hydrostatic tensile limit of a trial mean stress beyond it,
    /// `σm > pT (1 − D)` (MODEL.md 5.5): `None` fails the particle outright
    /// (`D = 1`, σ = 0), else `(σm, D)` after the step.
    ///
    /// With the outright cutoff (`tensile_fracture_strain` 0) always `None`. With
    /// tension softening (`material.tensile_failure = "softening"`, Bažant & Oh
    /// 1983's crack band on the hydrostatic limit; `case::TensileFailure`): find
    /// `Δεv ≥ 0` with `σm_tr − K Δεv = pT (1 − D_old − Δεv/εtf)`, i.e.
    /// `Δεv = (σm_tr − pT (1 − D_old)) / (K − pT/εtf)`, and return onto the
    /// limit, `D = D_old + Δεv/εtf`, `σm = pT (1 − D)`. If the state is still
    /// beyond the limit at `D_end = min(D_old + ΔDmax, 1)` (always when
    /// `pT/εtf ≥ K`, the snap-back): `None` where `D_end = 1`, else (the
    /// damage-rate cap) `(pT (1 − D_end), D_end)`.
    pub fn tension_return(&self, bulk: f64, mean: f64, damage: f64) -> Option<(f64, f64)> {
        let eps_t = self.tensile_fracture_strain;
        if eps_t <= 0.0 {
            return None;
        }
        let pt = self.p_t();
        let excess = mean - pt * (1.0 - damage);
        let d_end = if self.damage_cap < 1.0 - damage {
            damage + self.damage_cap
        } else {
            1.0
        };
        // The excess left at D_end (linear in Δεv): K Δεv_full against the
        // limit's fall pT (D_end − D_old).
        if excess - bulk * (d_end - damage) * eps_t + pt * (d_end - damage) > 0.0 {
            return (d_end < 1.0).then_some((pt * (1.0 - d_end), d_end));
        }
        let d = (damage + excess / (bulk - pt / eps_t) / eps_t).min(d_end);
        Some((pt * (1.0 - d), d))
    }

    /// Pressure cutoff and radial return of an elastic trial state (MODEL.md 5.3-5.5)
    /// for a particle of bulk modulus `bulk` and shear modulus `shear`.
    ///
    /// Tension beyond `σm > pT (1 - D)` fails the particle (`D = 1`, `σm = 0`,
    /// `S = 0`), or with tension softening returns σm onto the limit with the
    /// damage it takes ([`Strength::tension_return`]; the shear return below then
    /// starts from that σm and D, with what is left of the damage-rate cap).
    /// Otherwise, outside the surface (the flow direction is `S` itself,
    /// so σm and θ are unchanged and the return is exact), with
    /// `D_end = min(D_old + ΔDmax, 1)` (`ΔDmax` = `damage_cap`, infinite but for
    /// the damage-rate limit):
    /// - implicit (default): find `Δεp ≥ 0` with
    ///   `σeff_tr - 3 G Δεp = sqrt(3/2) r(σm, θ_tr, D_old + Δεp/εpf)` by bisection
    ///   on `[0, (D_end − D_old) εpf]`; if the state is still outside the surface
    ///   at `D_end`, return onto that surface (linear in Δεp), and scale `S` by
    ///   `(σeff_tr - 3 G Δεp)/σeff_tr`; `D = min(D_old + Δεp/εpf, D_end)`.
    /// - explicit (the thesis' 3.79-3.80): perfectly plastic onto the surface at
    ///   D_old, `Δεp = (σeff_tr − sqrt(3/2) r(σm, θ_tr, D_old))/(3G)`, `S` scaled
    ///   by `sqrt(3/2) r(D_old)/σeff_tr`, then `D = min(D_old + Δεp/εpf, D_end)`.
    pub fn return_map(
        &self,
        bulk: f64,
        shear: f64,
        mean: f64,
        dev: &Sym6,
        damage: f64,
        iterations: u32,
    ) -> Returned {
        let (st, mean, damage) = if mean > self.p_t() * (1.0 - damage) {
            let Some((m, d)) = self.tension_return(bulk, mean, damage) else {
                return Returned {
                    mean: 0.0,
                    dev: [0.0; 6],
                    damage: 1.0,
                    plastic_increment: 0.0,
                    failed: true,
                };
            };
            // Tension softening: the shear return starts from the limit, with
            // what is left of the damage-rate cap.
            let rest = Strength {
                damage_cap: self.damage_cap - (d - damage),
                ..*self
            };
            (rest, m, d)
        } else {
            (*self, mean, damage)
        };
        let sigma_eff = (3.0 * j2(dev)).sqrt();
        if sigma_eff == 0.0 {
            return Returned {
                mean,
                dev: *dev,
                damage,
                plastic_increment: 0.0,
                failed: false,
            };
        }
        let theta = lode_angle(dev);
        // The rate limit's scope: none on an all-compressive trial state.
        let st = if st.rate_tension_only && major_principal(mean, sigma_eff, theta) <= 0.0 {
            Strength {
                damage_cap: f64::INFINITY,
                ..st
            }
        } else {
            st
        };
        let shape = st.shape(theta);
        let rc_of = |d: f64| st.rc(mean, d.min(1.0));
        if SQRT_2_3 * sigma_eff <= rc_of(damage) * shape {
            return Returned {
                mean,
                dev: *dev,
                damage,
                plastic_increment: 0.0,
                failed: false,
            };
        }
        let eps_f = st.fracture_strain(mean);
        // The damage a return may reach: 1, or D_old + Δt/τc under the rate limit.
        let (d_full, d_end) = if st.damage_cap < 1.0 - damage {
            (st.damage_cap * eps_f, damage + st.damage_cap)
        } else {
            ((1.0 - damage) * eps_f, 1.0)
        };
        if st.explicit {
            let radius = SQRT_3_2 * rc_of(damage) * shape;
            let delta = (sigma_eff - radius) / (3.0 * shear);
            let scale = (radius / sigma_eff).max(0.0);
            return Returned {
                mean,
                dev: dev.map(|c| c * scale),
                damage: (damage + delta / eps_f).min(d_end),
                plastic_increment: delta,
                failed: false,
            };
        }
        // F(Δ) = σeff_tr − 3GΔ − sqrt(3/2) r(D_old + Δ/εpf): F(0) > 0.
        let f = |x: f64| sigma_eff - 3.0 * shear * x - SQRT_3_2 * rc_of(damage + x / eps_f) * shape;
        let delta = if f(d_full) > 0.0 {
            // Still outside at D_end: return onto that surface, linear in Δ.
            (sigma_eff - SQRT_3_2 * rc_of(d_end) * shape) / (3.0 * shear)
        } else {
            let (mut lo, mut hi) = (0.0, d_full);
            for _ in 0..iterations {
                let mid = 0.5 * (lo + hi);
                if f(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            0.5 * (lo + hi)
        };
        let scale = ((sigma_eff - 3.0 * shear * delta) / sigma_eff).max(0.0);
        Returned {
            mean,
            dev: dev.map(|c| c * scale),
            damage: (damage + delta / eps_f).min(d_end),
            plastic_increment: delta,
            failed: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn granite(b: f64) -> Strength {
        // Thesis Table 3-2 (MODEL.md 5.6).
        Strength {
            sigma_c: 157.0e6,
            sigma_t: 16.1e6,
            b,
            rtc: 0.5831,
            a: 0.1334,
            n: 0.8536,
            bf: 0.04446,
            m: 0.8536,
            d1: 1.748e-4,
            d2: 0.9326,
            explicit: false,
            damage_cap: f64::INFINITY,
            damage_rate_time: 0.0,
            rate_tension_only: false,
            tensile_fracture_strain: 0.0,
        }
    }

    const G: f64 = 31.33e9;
    const K: f64 = 41.8e9;

    /// Deviator of a principal stress state.
    fn principal(s1: f64, s2: f64, s3: f64) -> (f64, Sym6) {
        let m = (s1 + s2 + s3) / 3.0;
        (m, [s1 - m, s2 - m, s3 - m, 0.0, 0.0, 0.0])
    }

    /// r(0°) = rt and r(60°) = rc for every b (exact identities of 3.49-3.52).
    #[test]
    fn shape_meridians_for_every_b() {
        for b in [0.0, 0.6, 1.0] {
            let s = granite(b);
            assert!((s.shape(0.0) - s.rtc).abs() < 1e-12, "b {b}");
            assert!(
                (s.shape(std::f64::consts::FRAC_PI_3) - 1.0).abs() < 1e-12,
                "b {b}"
            );
        }
    }

    /// b = 0 is the straight line between the meridian points (Mohr-Coulomb-like):
    /// in the deviatoric plane, points r(θ) at angle θ lie on the chord from
    /// (rt, 0°) to (rc, 60°).
    #[test]
    fn b_zero_is_a_straight_side() {
        let s = granite(0.0);
        let pt = |t: f64| {
            let r = s.shape(t);
            (r * t.cos(), r * t.sin())
        };
        let (a, c) = (pt(0.0), pt(std::f64::consts::FRAC_PI_3));
        for k in 1..20 {
            let p = pt(k as f64 * std::f64::consts::FRAC_PI_3 / 20.0);
            let cross = (c.0 - a.0) * (p.1 - a.1) - (c.1 - a.1) * (p.0 - a.0);
            assert!(cross.abs() < 1e-12, "off the chord at k = {k}: {cross}");
        }
    }

    /// Convexity for b ∈ [0, 1]. The radius mixture (3.52) of two straight sides is
    /// itself not exactly straight: between the corners (θ = 0, θb, 60°) it bows
    /// inwards by up to 0.094 % of the radius (b = 0.6, measured). The test: at
    /// b = 0 and 1 the sides are straight (convex exactly), and for every b the
    /// curve lies outside its convex hull (the chords between the corners) by at
    /// most 0.1 % of the radius, while the corners themselves are convex.
    #[test]
    fn surface_is_convex_to_a_tenth_of_a_percent() {
        let third = std::f64::consts::FRAC_PI_3;
        for b in [0.0, 0.3, 0.6, 1.0] {
            let s = granite(b);
            let tb = ((2.0 / s.rtc - 1.0) / 3f64.sqrt()).atan();
            let p = |t: f64| (s.shape(t) * t.cos(), s.shape(t) * t.sin());
            let mut worst = 0.0f64;
            for (t0, t1) in [(0.0, tb), (tb, third)] {
                let ((x0, y0), (x1, y1)) = (p(t0), p(t1));
                for k in 1..1000 {
                    let t = t0 + (t1 - t0) * k as f64 / 1000.0;
                    // Radius of the chord at angle t.
                    let (dx, dy) = (x1 - x0, y1 - y0);
                    let chord = (x0 * dy - y0 * dx) / (t.cos() * dy - t.sin() * dx);
                    worst = worst.max((chord - s.shape(t)) / chord);
                }
            }
            assert!(worst < 1e-3, "b {b}: bows in by {worst}");
            if b == 0.0 || b == 1.0 {
                assert!(worst < 1e-12, "b {b}: sides not straight ({worst})");
            }
            // Convex corner: at θb the slope dr/dθ drops (or is continuous).
            let h = 1e-7;
            let left = (s.shape(tb) - s.shape(tb - h)) / h;
            let right = (s.shape(tb + h) - s.shape(tb)) / h;
            assert!(right <= left + 1e-6, "b {b}: concave corner at θb");
        }
    }

    /// The return lands on the surface, keeps σm and θ, and its Δεp matches the
    /// drop of σeff over 3G; damage grows by Δεp/εpf.
    #[test]
    fn return_lands_on_surface() {
        let s = granite(0.6);
        let (m, dev) = principal(-700e6, -60e6, -40e6);
        let theta = lode_angle(&dev);
        let r = s.return_map(K, G, m, &dev, 0.0, 60);
        assert!(r.plastic_increment > 0.0);
        assert_eq!(r.mean, m);
        assert!((lode_angle(&r.dev) - theta).abs() < 1e-9);
        let radius = (2.0 * j2(&r.dev)).sqrt();
        let target = s.radius(m, theta, r.damage);
        assert!((radius / target - 1.0).abs() < 1e-9, "{radius} vs {target}");
        let drop = (3.0 * j2(&dev)).sqrt() - (3.0 * j2(&r.dev)).sqrt();
        assert!((drop / (3.0 * G) / r.plastic_increment - 1.0).abs() < 1e-9);
        assert!((r.damage - r.plastic_increment / s.fracture_strain(m)).abs() < 1e-12);
    }

    /// Damage saturates at 1 and then the fractured surface carries the shear.
    #[test]
    fn damage_saturates() {
        let s = granite(0.6);
        let (m, dev) = principal(-900e6, -40e6, -40e6);
        let r = s.return_map(K, G, m, &dev, 0.9, 60);
        assert_eq!(r.damage, 1.0);
        let radius = (2.0 * j2(&r.dev)).sqrt();
        assert!((radius / s.radius(m, lode_angle(&dev), 1.0) - 1.0).abs() < 1e-9);
    }

    /// A vanishingly small deviator (a front's foot: 1e-126 Pa seen in a run) is
    /// elastic, with a finite Lode angle.
    #[test]
    fn tiny_deviator_is_elastic() {
        let s = granite(0.6);
        let dev = [6.8e-68, -2.0e-67, 1.36e-67, 4.4e-68, 0.0, 0.0];
        assert!(lode_angle(&dev).is_finite());
        let r = s.return_map(K, G, -1.3e-67, &dev, 0.0, 60);
        assert_eq!((r.damage, r.plastic_increment), (0.0, 0.0));
    }

    /// Tensile cutoff: σm > pT (1 - D) fails the particle.
    #[test]
    fn tensile_cutoff() {
        let s = granite(0.6);
        let pt = s.p_t();
        let r = s.return_map(K, G, 1.01 * pt * 0.5, &[0.0; 6], 0.5, 60);
        assert_eq!((r.damage, r.mean, r.dev), (1.0, 0.0, [0.0; 6]));
        let r = s.return_map(K, G, 0.99 * pt * 0.5, &[0.0; 6], 0.5, 60);
        assert_eq!(r.damage, 0.5);
    }

    /// Tension softening (`tension_return`), closed form against the formula of
    /// the law: a trial 1 % beyond the limit at D = 0.5 returns onto
    /// `pT (1 − D)` with `ΔD = Δεv/εtf`, `Δεv = (σm_tr − σm)/K` (1e-12); the
    /// damage-rate cap stops it at D_old + cap on that cap's limit; where
    /// `pT/εtf ≥ K` (snap-back) it fails outright (`None`), as the cutoff does.
    #[test]
    fn tension_softening_returns_onto_the_limit() {
        let mut s = granite(0.6);
        s.tensile_fracture_strain = s.d1;
        let pt = s.p_t();
        let trial = 1.01 * pt * 0.5;
        let (m, d) = s.tension_return(K, trial, 0.5).expect("softens");
        assert!((m - pt * (1.0 - d)).abs() < 1e-12 * pt);
        assert!(((d - 0.5) - (trial - m) / K / s.d1).abs() < 1e-12);
        assert!(d > 0.5 && d < 1.0);
        let r = s.return_map(K, G, trial, &[0.0; 6], 0.5, 60);
        assert_eq!((r.mean, r.damage, r.failed), (m, d, false));
        let capped = Strength {
            damage_cap: 0.1 * (d - 0.5),
            ..s
        };
        let (mc, dc) = capped.tension_return(K, trial, 0.5).expect("capped");
        assert_eq!(dc, 0.5 + 0.1 * (d - 0.5));
        assert_eq!(mc, pt * (1.0 - dc));
        let brittle = Strength {
            tensile_fracture_strain: pt / K,
            ..s
        };
        assert_eq!(brittle.tension_return(K, trial, 0.5), None);
        assert!(brittle.return_map(K, G, trial, &[0.0; 6], 0.5, 60).failed);
    }

    /// `major_principal` against principal states: σ1 of diag(s1, s2, s3) for
    /// states on the tensile meridian, the compressive meridian and between.
    #[test]
    fn major_principal_of_principal_states() {
        for (a, b, c) in [
            (5e6, -1e6, -1e6),
            (-1e6, -1e6, -9e6),
            (3e6, -2e6, -7e6),
            (-2e6, -4e6, -30e6),
        ] {
            let (m, dev) = principal(a, b, c);
            let se = (3.0 * j2(&dev)).sqrt();
            let s1 = major_principal(m, se, lode_angle(&dev));
            assert!((s1 - a).abs() < 1e-9 * c.abs(), "{s1} against {a}");
        }
    }

    /// The damage-rate limit in tension only (`DamageRateScope::Tension`): on a
    /// trial state with a tensile major principal stress the return is capped
    /// at ΔD = Δt/τc, as with the limit everywhere; on an all-compressive one
    /// (σ1 < 0, confined compression beyond the surface) it is the unlimited
    /// return. Calibrated-feldspar strength (w = 6.7 on granite's σc and σt,
    /// snap-back: unlimited, the return goes to D = 1 in one step).
    #[test]
    fn damage_rate_in_tension_only() {
        let base = Strength {
            sigma_c: 6.7 * 157.0e6,
            sigma_t: 6.7 * 16.1e6,
            ..granite(0.6)
        };
        let capped = Strength {
            damage_cap: 0.02,
            damage_rate_time: 1e-5,
            ..base
        };
        let tension_only = Strength {
            rate_tension_only: true,
            ..capped
        };
        // Shear with a tensile σ1 (σm = 0), well beyond the surface.
        let (m, dev) = principal(0.9e9, 0.0, -0.9e9);
        let free = base.return_map(K, G, m, &dev, 0.0, 60);
        let all = capped.return_map(K, G, m, &dev, 0.0, 60);
        let t = tension_only.return_map(K, G, m, &dev, 0.0, 60);
        assert_eq!(free.damage, 1.0, "the local law fails in one step");
        assert!((all.damage - 0.02).abs() < 1e-12);
        assert_eq!(t, all, "σ1 > 0: capped");
        // Confined compression: σ1 = −20 MPa, beyond the surface.
        let (m, dev) = principal(-20e6, -20e6, -1.6e9);
        let free = base.return_map(K, G, m, &dev, 0.0, 60);
        let all = capped.return_map(K, G, m, &dev, 0.0, 60);
        let t = tension_only.return_map(K, G, m, &dev, 0.0, 60);
        assert!(
            free.plastic_increment > 0.0 && free.damage > 0.02,
            "{free:?}"
        );
        assert!((all.damage - 0.02).abs() < 1e-12);
        assert_eq!(t, free, "σ1 < 0: not capped");
    }

    /// Uniaxial compression path of a homogeneous stress point (elastic trial,
    /// σ = E ε along the axis, lateral free) reaches the intact surface at 166.3 MPa
    /// (MODEL.md 5.6) within 0.5 %.
    #[test]
    fn uniaxial_compression_reaches_166_mpa() {
        let s = granite(0.6);
        let mut sig = 0.0;
        for k in 1..200_000 {
            sig = k as f64 * 1e3;
            let (m, dev) = principal(0.0, 0.0, -sig);
            let r = s.return_map(K, G, m, &dev, 0.0, 60);
            if r.plastic_increment > 0.0 {
                break;
            }
        }
        assert!((sig / 166.3e6 - 1.0).abs() < 0.005, "yield at {sig}");
    }

    /// The intact meridian against the thesis' Table 3-1 σ* column (Zhao 1999
    /// triaxial data) within 4 % (MODEL.md 5.6).
    #[test]
    fn intact_meridian_matches_table_3_1() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/zhao1999_triaxial.csv");
        let Ok(text) = std::fs::read_to_string(path) else {
            panic!("cannot read {path}");
        };
        let s = granite(0.6);
        let mut lines = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
        let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
        let col = |name: &str| header.iter().position(|h| h.trim() == name);
        let (Some(ip), Some(is)) = (col("p_star"), col("sigma_star")) else {
            panic!("columns p_star, sigma_star not in {header:?}");
        };
        let mut n = 0;
        for line in lines {
            let v: Vec<f64> = line
                .split(',')
                .map(|x| x.trim().parse().unwrap_or(f64::NAN))
                .collect();
            let (p, sig) = (v[ip], v[is]);
            if !p.is_finite() || !sig.is_finite() {
                continue;
            }
            let model = s.meridians(p, 0.0).0;
            if sig == 0.0 {
                assert!(model.abs() < 1e-12, "p* {p}: model {model} vs 0");
            } else {
                assert!(
                    (model / sig - 1.0).abs() < 0.04,
                    "p* {p}: model {model} vs {sig}"
                );
            }
            n += 1;
        }
        assert!(n >= 3);
    }

    /// The surface's own envelope: in uniaxial compression it fails at the
    /// uniaxial strength the surface gives (`uniaxial_compression_reaches_166_mpa`:
    /// 166.3 MPa for σc = 157 MPa, within 0.5 %); under triaxial compression it
    /// passes Zhao's points (Table 3-1 as σ1 at σ3, σ1 − σ3 = σ* · 157 MPa and
    /// σ1 + 2σ3 = −3p): measured +6.3 % and −7.1 % at the two tests near
    /// σ3 = 15-16 MPa, which are themselves 11 % apart (298.65 and 332.08 MPa;
    /// bound 8 %), and +1.8 / +0.9 / −0.1 % at 30 / 45 / 60 MPa (bound 2.5 %); and
    /// plane strain's
    /// intermediate stress raises it (σ2 > σ3 moves θ off the compressive
    /// meridian onto a larger radius).
    #[test]
    fn failure_envelope_of_the_surface() {
        let s = granite(0.6);
        let uniaxial = s.failure_major_stress(0.0, None);
        assert!((uniaxial / 166.3e6 - 1.0).abs() < 0.005, "{uniaxial}");
        for (s3, s1) in [
            (16.17e6, 298.65e6),
            (15.08e6, 332.08e6),
            (30.0e6, 414.5e6),
            (45.0e6, 520.0e6),
            (60.14e6, 621.13e6),
        ] {
            let model = s.failure_major_stress(s3, None);
            println!(
                "σ3 {s3:.4e}: model {model:.4e}, Zhao {s1:.4e}, {:+.2} %, plane strain {:.4e}",
                100.0 * (model / s1 - 1.0),
                s.failure_major_stress(s3, Some(0.2))
            );
            let tol = if s3 < 2e7 { 0.08 } else { 0.025 };
            assert!(
                (model / s1 - 1.0).abs() < tol,
                "σ3 {s3}: {model} against {s1}"
            );
            let plane = s.failure_major_stress(s3, Some(0.2));
            assert!(
                plane > model,
                "σ3 {s3}: plane strain {plane}, triaxial {model}"
            );
        }
    }
}
