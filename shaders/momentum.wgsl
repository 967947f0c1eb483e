// Momentum (3.38) in the corrected, pairwise antisymmetric form (MODEL.md 3a), the
// artificial viscosity (3.30-3.32) and the confining traction; CPU twin
// src/cpu/momentum.rs:
//   dv_i/dt = Σ_j m_j F_ij  (F_ij of shared/force.wgsl)  − σ_conf A_i / m_i.

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = disp[i].xyz;
    let vi = vel[i].xyz;
    let ci = cellc[i].xyz;
    let si = side_of(i);
    var a = vec3<f32>(0.0);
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
                    a += x0m[j].w * pair_force(si, side_of(j), xij, r2, g, vi - vel[j].xyz);
                }
            }
        }
    }
    if CONFINED {
        a -= S.confinement * surface[i].xyz / x0m[i].w;
    }
    acc[i] = vec4<f32>(a, acc[i].w);
}
