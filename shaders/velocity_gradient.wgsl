// Velocity gradient, corrected (MODEL.md 3a), and the density rate; CPU twin
// src/cpu/velocity_gradient.rs:
//   L_i = (Σ_j V_j (v_j − v_i) ⊗ ∇_i W_ij) · B_i     (3.22 with the correction)
//   dρ_i/dt = −ρ_i tr L_i                            (Gray form 3.37 for B = I)

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let vi = vel[i].xyz;
    var m = zero_rows();
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let dv = (x0m[j].w / rho_of(j)) * (vel[j].xyz - vi);
            m.r0 += dv.x * nb.grad;
            m.r1 += dv.y * nb.grad;
            m.r2 += dv.z * nb.grad;
        }
    }
    var l = m;
    if CORRECTION {
        let b = Rows(bmat[3u * i].xyz, bmat[3u * i + 1u].xyz, bmat[3u * i + 2u].xyz);
        l = rows_mul(m, b);
    }
    let drho = -rho_of(i) * (l.r0.x + l.r1.y + l.r2.z);
    lgrad[3u * i] = vec4<f32>(l.r0, drho);
    lgrad[3u * i + 1u] = vec4<f32>(l.r1, 0.0);
    lgrad[3u * i + 2u] = vec4<f32>(l.r2, 0.0);
}
