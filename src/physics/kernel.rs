//! Cubic B-spline smoothing kernel (thesis eq. 2.4; MODEL.md 1).
//!
//! `W(R, h) = αD (2/3 - R² + R³/2)` for `0 ≤ R < 1`, `αD (2 - R)³ / 6` for
//! `1 ≤ R < 2`, zero beyond; `R = r/h`, `α2 = 15/(7π h²)`, `α3 = 3/(2π h³)`.

/// The cubic B-spline of one smoothing length, with its normalisation computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CubicSpline {
    /// Smoothing length h, m.
    pub h: f64,
    /// Normalisation αD.
    pub alpha: f64,
}

impl CubicSpline {
    /// Kernel for `dims` ∈ {2, 3} dimensions and smoothing length `h`.
    pub fn new(dims: usize, h: f64) -> CubicSpline {
        let pi = std::f64::consts::PI;
        let alpha = if dims == 2 {
            15.0 / (7.0 * pi * h * h)
        } else {
            3.0 / (2.0 * pi * h * h * h)
        };
        CubicSpline { h, alpha }
    }

    /// Support radius 2h, m.
    pub fn support(&self) -> f64 {
        2.0 * self.h
    }

    /// The support radius squared, m²: pairs with `r² <` this are neighbours.
    pub fn support2(&self) -> f64 {
        self.support() * self.support()
    }

    /// `W(0)`, a particle's weight on itself (Shepard's `j = i` term).
    pub fn w0(&self) -> f64 {
        self.w(0.0)
    }

    /// `W(r)`.
    pub fn w(&self, r: f64) -> f64 {
        let q = r / self.h;
        if q < 1.0 {
            self.alpha * (2.0 / 3.0 - q * q + 0.5 * q * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            self.alpha * t * t * t / 6.0
        } else {
            0.0
        }
    }

    /// `dW/dr` (non-positive).
    pub fn dw_dr(&self, r: f64) -> f64 {
        let q = r / self.h;
        let s = self.alpha / self.h;
        if q < 1.0 {
            s * (-2.0 * q + 1.5 * q * q)
        } else if q < 2.0 {
            let t = 2.0 - q;
            -s * 0.5 * t * t
        } else {
            0.0
        }
    }

    /// `∇_i W_ij = (dW/dr) x_ij / r_ij` for `x_ij = x_i - x_j` (zero at r = 0).
    pub fn grad(&self, xij: [f64; 3], r: f64) -> [f64; 3] {
        if r <= 0.0 {
            return [0.0; 3];
        }
        let f = self.dw_dr(r) / r;
        [f * xij[0], f * xij[1], f * xij[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Riemann sum of W over a fine lattice: compares against the exact value 1
    /// (normalisation); the lattice sum of a C² kernel converges fast, so 1e-6 is
    /// a tolerance of the quadrature, not of the kernel.
    #[test]
    fn integrates_to_one_2d_and_3d() {
        for dims in [2usize, 3] {
            let h = 1.0;
            let k = CubicSpline::new(dims, h);
            let d = 0.05;
            let n = (2.0 * h / d) as i64 + 1;
            let mut sum = 0.0;
            for i in -n..=n {
                for j in -n..=n {
                    let zr = if dims == 3 { -n..=n } else { 0..=0 };
                    for l in zr {
                        let r = ((i * i + j * j + l * l) as f64).sqrt() * d;
                        sum += k.w(r);
                    }
                }
            }
            sum *= d.powi(dims as i32);
            assert!((sum - 1.0).abs() < 1e-6, "dims {dims}: ∫W = {sum}");
        }
    }

    /// Compact support, non-negativity, monotone decrease and a continuous first
    /// derivative at R = 1 (exact properties of the spline).
    #[test]
    fn support_sign_and_continuity() {
        let k = CubicSpline::new(3, 0.5);
        for s in 0..400 {
            let r = s as f64 * 0.003;
            assert!(k.w(r) >= 0.0);
            assert!(k.dw_dr(r) <= 0.0);
            if r >= 1.0 {
                assert_eq!(k.w(r), 0.0);
                assert_eq!(k.dw_dr(r), 0.0);
            }
        }
        let e = 1e-9;
        assert!((k.dw_dr(0.5 - e) - k.dw_dr(0.5 + e)).abs() < 1e-6 * k.alpha);
        assert!((k.w(0.5 - e) - k.w(0.5 + e)).abs() < 1e-6 * k.alpha);
    }

    /// Finite-difference check of dW/dr against W (central difference, error O(δ²)).
    #[test]
    fn derivative_matches_finite_difference() {
        let k = CubicSpline::new(2, 1.0);
        for s in 1..199 {
            let r = s as f64 * 0.01;
            let d = 1e-6;
            let fd = (k.w(r + d) - k.w(r - d)) / (2.0 * d);
            assert!((fd - k.dw_dr(r)).abs() < 1e-6, "r = {r}");
        }
    }
}
