//! Tensor types and the few helpers glam does not have.
//!
//! The physics computes with glam's `DVec3` (vectors) and `DMat3` (3x3
//! matrices). What is *stored* (the particle state, the CPU stepper's per-particle
//! `B` and `L` buffers, the GPU's buffers they are compared with) keeps plain
//! arrays: [`Vec3`] `[x, y, z]`, [`Mat3`] rows first `m[r][c]`, and the symmetric
//! [`Sym6`] `[xx, yy, zz, xy, yz, zx]` (glam has no symmetric type). A pass
//! converts at its boundary with [`v3`], [`m3`], [`rows`] and [`sym`]; each
//! conversion is exact (no arithmetic).
//!
//! glam's `DMat3 * DVec3` and `DMat3 * DMat3` sum their products in the order of
//! the row-by-column formulas (`a_r0 b_0c + a_r1 b_1c`, then `+ a_r2 b_2c`), so
//! they give the old helpers' numbers bit for bit. Its `determinant` and
//! `inverse` sum in another order; [`det`] and [`inverse`] keep the cofactor
//! expansion the CPU reference has always used.

use glam::{DMat3, DVec3};

/// Symmetric 3x3 tensor stored as `[xx, yy, zz, xy, yz, zx]`.
pub type Sym6 = [f64; 6];
/// A stored 3-vector (z = 0 in 2-D).
pub type Vec3 = [f64; 3];
/// A stored 3x3 matrix, rows first: `m[r][c]`.
pub type Mat3 = [[f64; 3]; 3];

/// The stored identity.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A stored 3-vector as glam's `DVec3`.
pub fn v3(a: Vec3) -> DVec3 {
    DVec3::from_array(a)
}

/// A stored (rows-first) matrix as the glam matrix of the same tensor.
pub fn m3(m: &Mat3) -> DMat3 {
    DMat3::from_cols_array_2d(m).transpose()
}

/// A glam matrix back to the stored rows-first form.
pub fn rows(m: DMat3) -> Mat3 {
    m.transpose().to_cols_array_2d()
}

/// The outer product `a ⊗ b` (element `(r, c)` = `a_r b_c`).
pub fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(b.x * a, b.y * a, b.z * a)
}

/// A symmetric tensor as a glam matrix.
pub fn sym(s: &Sym6) -> DMat3 {
    DMat3::from_cols_array_2d(&[[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]])
}

/// `a : b` of two symmetric tensors.
pub fn sym_ddot(a: &Sym6, b: &Sym6) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

/// Symmetric part of a matrix, `(m + mᵀ)/2`.
pub fn sym_part(m: &DMat3) -> Sym6 {
    let m = rows(*m);
    [
        m[0][0],
        m[1][1],
        m[2][2],
        0.5 * (m[0][1] + m[1][0]),
        0.5 * (m[1][2] + m[2][1]),
        0.5 * (m[2][0] + m[0][2]),
    ]
}

/// `det m`, expanded along the first row (glam's `determinant` sums in another
/// order).
pub fn det(m: &DMat3) -> f64 {
    let m = rows(*m);
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Smallest eigenvalue of the symmetric part of the leading `dims`x`dims` block
/// (closed form: quadratic in 2-D, trigonometric in 3-D, Smith 1961).
pub fn min_eigenvalue_sym(m: &DMat3, dims: usize) -> f64 {
    let s = sym_part(m);
    if dims == 2 {
        let mean = 0.5 * (s[0] + s[1]);
        let d = 0.5 * (s[0] - s[1]);
        return mean - (d * d + s[3] * s[3]).sqrt();
    }
    let p1 = s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
    let q = (s[0] + s[1] + s[2]) / 3.0;
    let p2 = (s[0] - q).powi(2) + (s[1] - q).powi(2) + (s[2] - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    if p <= 1e-300 {
        return q;
    }
    // B = (S − q I)/p, whose det is 2 cos 3φ.
    let b = (sym(&s) - DMat3::from_diagonal(DVec3::splat(q))) / p;
    let r = 0.5 * det(&b);
    let phi = r.clamp(-1.0, 1.0).acos() / 3.0;
    // Eigenvalues q + 2p cos(phi + 2πk/3); the smallest is k = 1.
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

/// Inverse of the leading `dims`x`dims` block (identity elsewhere), or `None`
/// when singular (the adjugate over [`det`]; glam's `inverse` rounds
/// differently and knows no 2-D block).
pub fn inverse(m: &DMat3, dims: usize) -> Option<DMat3> {
    let d = if dims == 2 { det2(m) } else { det(m) };
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let m = rows(*m);
    if dims == 2 {
        return Some(m3(&[
            [m[1][1] / d, -m[0][1] / d, 0.0],
            [-m[1][0] / d, m[0][0] / d, 0.0],
            [0.0, 0.0, 1.0],
        ]));
    }
    let c = |a: usize, b: usize, c: usize, e: usize| m[a][b] * m[c][e] - m[a][e] * m[c][b];
    Some(m3(&[
        [c(1, 1, 2, 2) / d, -c(0, 1, 2, 2) / d, c(0, 1, 1, 2) / d],
        [-c(1, 0, 2, 2) / d, c(0, 0, 2, 2) / d, -c(0, 0, 1, 2) / d],
        [c(1, 0, 2, 1) / d, -c(0, 0, 2, 1) / d, c(0, 0, 1, 1) / d],
    ]))
}

/// `det` of the leading 2x2 block.
pub fn det2(m: &DMat3) -> f64 {
    m.x_axis.x * m.y_axis.y - m.y_axis.x * m.x_axis.y
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_eigenvalue() {
        let m = m3(&[[2.0, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 0.9]]);
        let inv = inverse(&m, 3).expect("invertible");
        assert!((m * inv).abs_diff_eq(DMat3::IDENTITY, 1e-12));
        // Smallest eigenvalue: det(M - λI) = 0 at λ and M - λI is positive
        // semi-definite (checked through the 2-D closed form on a diagonal case).
        let l = min_eigenvalue_sym(&m, 3);
        assert!(det(&(m - l * DMat3::IDENTITY)).abs() < 1e-10);
        let m2 = m3(&[[3.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0; 3]]);
        assert!((min_eigenvalue_sym(&m2, 2) - 2.0).abs() < 1e-14);
        // The 2-D block's inverse leaves the identity in z.
        let inv2 = inverse(&m2, 2).expect("invertible block");
        assert!((m2 * inv2 + DMat3::from_diagonal(DVec3::Z)).abs_diff_eq(DMat3::IDENTITY, 1e-14));
    }

    /// The conversions are exact and the products sum in the row-by-column
    /// order (what keeps the CPU reference's outputs bit for bit).
    #[test]
    fn conversions_and_product_order() {
        let a: Mat3 = [[0.1, 0.7, -1.3], [2.9, 0.3, 0.11], [-0.6, 1.7, 0.05]];
        let b: Mat3 = [[1.1, -0.2, 0.4], [0.9, 3.3, -0.7], [0.25, 0.5, 1.9]];
        assert_eq!(rows(m3(&a)), a);
        let p = rows(m3(&a) * m3(&b));
        let v = [0.3, -1.2, 2.5];
        let mv = (m3(&a) * v3(v)).to_array();
        for r in 0..3 {
            assert_eq!(mv[r], a[r][0] * v[0] + a[r][1] * v[1] + a[r][2] * v[2]);
            for c in 0..3 {
                assert_eq!(
                    p[r][c],
                    a[r][0] * b[0][c] + a[r][1] * b[1][c] + a[r][2] * b[2][c]
                );
            }
        }
    }
}
