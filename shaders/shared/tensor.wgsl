// Tensor helpers; CPU twin src/physics/tensor.rs. Matrices are three row vectors
// (m[a] is row a), symmetric tensors are (xx, yy, zz) + (xy, yz, zx).

struct Rows {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
}

fn identity_rows() -> Rows {
    return Rows(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
}

fn zero_rows() -> Rows {
    return Rows(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
}

/// m · v.
fn rows_vec(m: Rows, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m.r0, v), dot(m.r1, v), dot(m.r2, v));
}

/// mᵀ · v.
fn rows_t_vec(m: Rows, v: vec3<f32>) -> vec3<f32> {
    return v.x * m.r0 + v.y * m.r1 + v.z * m.r2;
}

/// a · b.
fn rows_mul(a: Rows, b: Rows) -> Rows {
    return Rows(
        a.r0.x * b.r0 + a.r0.y * b.r1 + a.r0.z * b.r2,
        a.r1.x * b.r0 + a.r1.y * b.r1 + a.r1.z * b.r2,
        a.r2.x * b.r0 + a.r2.y * b.r1 + a.r2.z * b.r2,
    );
}

/// σ · v for σ = (diag, off) with off = (xy, yz, zx).
fn sym_vec(diag: vec3<f32>, off: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(
        diag.x * v.x + off.x * v.y + off.z * v.z,
        off.x * v.x + diag.y * v.y + off.y * v.z,
        off.z * v.x + off.y * v.y + diag.z * v.z,
    );
}

fn rows_det(m: Rows) -> f32 {
    return m.r0.x * (m.r1.y * m.r2.z - m.r1.z * m.r2.y)
        - m.r0.y * (m.r1.x * m.r2.z - m.r1.z * m.r2.x)
        + m.r0.z * (m.r1.x * m.r2.y - m.r1.y * m.r2.x);
}
