// Kernel-gradient correction (MODEL.md 3a); CPU twin src/cpu/correction.rs.
// M_i = Σ_j V_j (x_j - x_i) ⊗ ∇_i W_ij, B_i = M_i⁻¹, with the guard: det M_i ≤ 0 or
// smallest eigenvalue of sym(M_i) below P.min_eigenvalue → B_i = I.
// Then particle i's pair terms T_i = σ_i/ρ_i² B_iᵀ, ρ_i, c_i (shared/force.wgsl
// `Side`), which the momentum and energy gathers read for each pair.

/// Smallest eigenvalue of the symmetric part of the leading DIMS block (closed
/// form: quadratic in 2-D, trigonometric in 3-D, Smith 1961).
fn min_eigenvalue_sym(m: Rows) -> f32 {
    let sxx = m.r0.x;
    let syy = m.r1.y;
    let szz = m.r2.z;
    let sxy = 0.5 * (m.r0.y + m.r1.x);
    if DIMS == 2u {
        let mean = 0.5 * (sxx + syy);
        let d = 0.5 * (sxx - syy);
        return mean - sqrt(d * d + sxy * sxy);
    }
    let syz = 0.5 * (m.r1.z + m.r2.y);
    let szx = 0.5 * (m.r2.x + m.r0.z);
    let p1 = sxy * sxy + syz * syz + szx * szx;
    let q = (sxx + syy + szz) / 3.0;
    let p2 = (sxx - q) * (sxx - q) + (syy - q) * (syy - q) + (szz - q) * (szz - q) + 2.0 * p1;
    let p = sqrt(p2 / 6.0);
    if p <= 1.0e-30 {
        return q;
    }
    let b = Rows(
        vec3<f32>(sxx - q, sxy, szx) / p,
        vec3<f32>(sxy, syy - q, syz) / p,
        vec3<f32>(szx, syz, szz - q) / p,
    );
    let r = 0.5 * rows_det(b);
    let phi = acos(clamp(r, -1.0, 1.0)) / 3.0;
    return q + 2.0 * p * cos(phi + 2.0 * 3.14159265358979 / 3.0);
}

/// B_i, or the identity when M_i is ill-conditioned.
fn guarded_inverse(m: Rows) -> Rows {
    if DIMS == 2u {
        let d = m.r0.x * m.r1.y - m.r0.y * m.r1.x;
        if d <= 0.0 || min_eigenvalue_sym(m) < P.min_eigenvalue {
            return identity_rows();
        }
        return Rows(
            vec3<f32>(m.r1.y / d, -m.r0.y / d, 0.0),
            vec3<f32>(-m.r1.x / d, m.r0.x / d, 0.0),
            vec3<f32>(0.0, 0.0, 1.0),
        );
    }
    let d = rows_det(m);
    if d <= 0.0 || min_eigenvalue_sym(m) < P.min_eigenvalue {
        return identity_rows();
    }
    // Adjugate over the determinant (cofactors of rows 0-2).
    let c0 = cross(m.r1, m.r2);
    let c1 = cross(m.r2, m.r0);
    let c2 = cross(m.r0, m.r1);
    // M⁻¹ = [c0 c1 c2] / d as columns: row a of the inverse is (c0[a], c1[a], c2[a]).
    return Rows(
        vec3<f32>(c0.x, c1.x, c2.x) / d,
        vec3<f32>(c0.y, c1.y, c2.y) / d,
        vec3<f32>(c0.z, c1.z, c2.z) / d,
    );
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    var m = zero_rows();
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let vj = x0m[j].w / rho_of(j);
            // (x_j - x_i) = -x_ij.
            let w = -vj * nb.xij;
            m.r0 += w.x * nb.grad;
            m.r1 += w.y * nb.grad;
            m.r2 += w.z * nb.grad;
        }
    }
    let b = guarded_inverse(m);
    bmat[3u * i] = vec4<f32>(b.r0, 0.0);
    bmat[3u * i + 1u] = vec4<f32>(b.r1, 0.0);
    bmat[3u * i + 2u] = vec4<f32>(b.r2, 0.0);
    store_pair_terms(i, b);
}
