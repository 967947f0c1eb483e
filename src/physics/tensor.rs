//! Small dense tensor types and helpers (3-vectors, 3x3, symmetric 3x3 as
//! `[xx, yy, zz, xy, yz, zx]`). The particle state (`crate::state`) stores these;
//! the pair force works in glam's `DVec3`/`DMat3`, converted at the function's
//! boundary ([`v3`], [`transposed`], [`sym`]).

use glam::{DMat3, DVec3};

/// Symmetric 3x3 tensor stored as `[xx, yy, zz, xy, yz, zx]`.
pub type Sym6 = [f64; 6];
/// A 3-vector (z = 0 in 2-D).
pub type Vec3 = [f64; 3];

/// A stored 3-vector as glam's `DVec3`.
pub fn v3(a: Vec3) -> DVec3 {
    DVec3::from_array(a)
}

/// A 3x3 matrix, rows first: `m[a][b]`.
pub type Mat3 = [[f64; 3]; 3];

pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `mᵀ` as a glam matrix (glam is column-major: the rows of `m` become its
/// columns), so that `transposed(m) * v` is `mᵀ v` summed in the order of
/// [`mat_t_vec`] (bit for bit).
pub fn transposed(m: &Mat3) -> DMat3 {
    DMat3::from_cols_array_2d(m)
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

/// A symmetric tensor as a glam matrix: `sym(s) * v` is `σ · v` summed in the
/// order of [`sym_vec`] (bit for bit).
pub fn sym(s: &Sym6) -> DMat3 {
    DMat3::from_cols_array_2d(&sym_to_mat(s))
}

pub fn dot(a: Vec3, b: Vec3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn sub(a: Vec3, b: Vec3) -> Vec3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn norm(a: Vec3) -> f64 {
    dot(a, a).sqrt()
}

/// `mᵀ · v`.
pub fn mat_t_vec(m: &Mat3, v: Vec3) -> Vec3 {
    [
        m[0][0] * v[0] + m[1][0] * v[1] + m[2][0] * v[2],
        m[0][1] * v[0] + m[1][1] * v[1] + m[2][1] * v[2],
        m[0][2] * v[0] + m[1][2] * v[1] + m[2][2] * v[2],
    ]
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for (i, row) in c.iter_mut().enumerate() {
        for (j, cij) in row.iter_mut().enumerate() {
            *cij = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    c
}

/// Symmetric tensor times vector, `σ · v`.
pub fn sym_vec(s: &Sym6, v: Vec3) -> Vec3 {
    [
        s[0] * v[0] + s[3] * v[1] + s[5] * v[2],
        s[3] * v[0] + s[1] * v[1] + s[4] * v[2],
        s[5] * v[0] + s[4] * v[1] + s[2] * v[2],
    ]
}

/// `a : b` of two symmetric tensors.
pub fn sym_ddot(a: &Sym6, b: &Sym6) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

/// Symmetric part of a matrix.
pub fn sym_part(m: &Mat3) -> Sym6 {
    [
        m[0][0],
        m[1][1],
        m[2][2],
        0.5 * (m[0][1] + m[1][0]),
        0.5 * (m[1][2] + m[2][1]),
        0.5 * (m[2][0] + m[0][2]),
    ]
}

pub fn sym_to_mat(s: &Sym6) -> Mat3 {
    [[s[0], s[3], s[5]], [s[3], s[1], s[4]], [s[5], s[4], s[2]]]
}

pub fn det(m: &Mat3) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Smallest eigenvalue of the symmetric part of the leading `dims`x`dims` block
/// (closed form: quadratic in 2-D, trigonometric in 3-D, Smith 1961).
pub fn min_eigenvalue_sym(m: &Mat3, dims: usize) -> f64 {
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
    let b = [
        (s[0] - q) / p,
        (s[1] - q) / p,
        (s[2] - q) / p,
        s[3] / p,
        s[4] / p,
        s[5] / p,
    ];
    let r = 0.5 * det(&sym_to_mat(&b));
    let phi = r.clamp(-1.0, 1.0).acos() / 3.0;
    // Eigenvalues q + 2p cos(phi + 2πk/3); the smallest is k = 1.
    q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos()
}

/// Inverse of the leading `dims`x`dims` block (identity elsewhere), or `None`
/// when singular.
pub fn inverse(m: &Mat3, dims: usize) -> Option<Mat3> {
    if dims == 2 {
        let d = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        if d == 0.0 || !d.is_finite() {
            return None;
        }
        return Some([
            [m[1][1] / d, -m[0][1] / d, 0.0],
            [-m[1][0] / d, m[0][0] / d, 0.0],
            [0.0, 0.0, 1.0],
        ]);
    }
    let d = det(m);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let c = |a: usize, b: usize, c: usize, e: usize| m[a][b] * m[c][e] - m[a][e] * m[c][b];
    Some([
        [c(1, 1, 2, 2) / d, -c(0, 1, 2, 2) / d, c(0, 1, 1, 2) / d],
        [-c(1, 0, 2, 2) / d, c(0, 0, 2, 2) / d, -c(0, 0, 1, 2) / d],
        [c(1, 0, 2, 1) / d, -c(0, 0, 2, 1) / d, c(0, 0, 1, 1) / d],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_and_eigenvalue() {
        let m: Mat3 = [[2.0, 0.3, 0.1], [0.3, 1.5, -0.2], [0.1, -0.2, 0.9]];
        let inv = inverse(&m, 3).expect("invertible");
        let p = mat_mul(&m, &inv);
        for (a, row) in p.iter().enumerate() {
            for (b, v) in row.iter().enumerate() {
                let e = if a == b { 1.0 } else { 0.0 };
                assert!((v - e).abs() < 1e-12);
            }
        }
        // Smallest eigenvalue: det(M - λI) = 0 at λ and M - λI is positive
        // semi-definite (checked through the 2-D closed form on a diagonal case).
        let l = min_eigenvalue_sym(&m, 3);
        let mut s = m;
        for (a, row) in s.iter_mut().enumerate() {
            row[a] -= l;
        }
        assert!(det(&s).abs() < 1e-10);
        assert!(
            (min_eigenvalue_sym(&[[3.0, 1.0, 0.0], [1.0, 3.0, 0.0], [0.0; 3]], 2) - 2.0).abs()
                < 1e-14
        );
    }
}
