// Momentum (3.38) in the corrected, pairwise antisymmetric form (MODEL.md 3a), the
// artificial viscosity (3.30-3.32), the confining traction and the energy rate
// (3.39); CPU twin src/cpu/momentum.rs:
//   dv_i/dt = Σ_j m_j (σ_i/ρ_i² B_iᵀ∇_iW_ij + σ_j/ρ_j² B_jᵀ∇_iW_ij − Π_ij ∇_iW_ij)
//   de_i/dt = −½ Σ_j m_j (…)·v_ij
//   μ_ij = h v_ij·x_ij/(r_ij² + η²) if v_ij·x_ij < 0, Π_ij = (−α c̄ μ + β μ²)/ρ̄.

fn load_b(i: u32) -> Rows {
    if !CORRECTION {
        return identity_rows();
    }
    return Rows(bmat[3u * i].xyz, bmat[3u * i + 1u].xyz, bmat[3u * i + 2u].xyz);
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = disp[i].xyz;
    let vi = vel[i].xyz;
    let ci = cellc[i].xyz;
    let rho_i = rho_of(i);
    let sa_i = stress_a[i];
    let inv_rho2_i = 1.0 / (rho_i * rho_i);
    // σ_i/ρ_i²
    let diag_i = (sa_i.xyz + vec3<f32>(sa_i.w)) * inv_rho2_i;
    let off_i = stress_b[i].xyz * inv_rho2_i;
    let b_i = load_b(i);
    let c_i = materials[material_of(i)].sound_speed;
    var a = vec3<f32>(0.0);
    var e = 0.0;
    for (var dz = -ZR; dz <= ZR; dz++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let c = ci + vec3<i32>(dx, dy, dz);
                let slot = hash_cell(c);
                let end = cell_start[slot + 1u];
                for (var k = cell_start[slot]; k < end; k++) {
                    let j = sorted[k];
                    if j == i || any(cellc[j].xyz != c) {
                        continue;
                    }
                    let xij = pair_vec(i, j, ui, disp[j].xyz);
                    let r2 = dot(xij, xij);
                    if r2 >= P.support2 {
                        continue;
                    }
                    let g = kernel_grad(xij, sqrt(r2));
                    let rho_j = rho_of(j);
                    let inv_rho2_j = 1.0 / (rho_j * rho_j);
                    let sa_j = stress_a[j];
                    let diag_j = (sa_j.xyz + vec3<f32>(sa_j.w)) * inv_rho2_j;
                    let off_j = stress_b[j].xyz * inv_rho2_j;
                    let gi = rows_t_vec(b_i, g);
                    let gj = rows_t_vec(load_b(j), g);
                    let vij = vi - vel[j].xyz;
                    let vx = dot(vij, xij);
                    var pi = 0.0;
                    if vx < 0.0 {
                        let mu = P.h * vx / (r2 + P.eta2);
                        let c_bar = 0.5 * (c_i + materials[material_of(j)].sound_speed);
                        pi = (-P.av_alpha * c_bar * mu + P.av_beta * mu * mu) / (0.5 * (rho_i + rho_j));
                    }
                    let mj = x0m[j].w;
                    let f = sym_vec(diag_i, off_i, gi) + sym_vec(diag_j, off_j, gj) - pi * g;
                    a += mj * f;
                    if ENERGY {
                        e -= 0.5 * mj * dot(f, vij);
                    }
                }
            }
        }
    }
    if CONFINED {
        a -= S.confinement * surface[i].xyz / x0m[i].w;
    }
    acc[i] = vec4<f32>(a, e);
}
