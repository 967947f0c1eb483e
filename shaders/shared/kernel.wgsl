// Cubic B-spline (thesis 2.4; MODEL.md 1); CPU twin src/physics/kernel.rs.
// W(R,h) = αD (2/3 - R² + R³/2) for R < 1, αD (2 - R)³/6 for 1 ≤ R < 2, 0 beyond.

fn kernel_w(r: f32) -> f32 {
    let q = r * P.inv_h;
    if q < 1.0 {
        return P.kernel_alpha * (2.0 / 3.0 - q * q + 0.5 * q * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        return P.kernel_alpha * t * t * t / 6.0;
    }
    return 0.0;
}

fn kernel_dw(r: f32) -> f32 {
    let q = r * P.inv_h;
    let s = P.kernel_alpha * P.inv_h;
    if q < 1.0 {
        return s * (-2.0 * q + 1.5 * q * q);
    } else if q < 2.0 {
        let t = 2.0 - q;
        return -s * 0.5 * t * t;
    }
    return 0.0;
}

/// ∇_i W_ij = (dW/dr) x_ij / r_ij (zero at r = 0).
fn kernel_grad(xij: vec3<f32>, r: f32) -> vec3<f32> {
    if r <= 0.0 {
        return vec3<f32>(0.0);
    }
    return (kernel_dw(r) / r) * xij;
}
