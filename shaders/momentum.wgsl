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
    let vi = vel[i].xyz;
    let si = side_of(i);
    var a = vec3<f32>(0.0);
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            a += x0m[j].w * pair_force(si, side_of(j), nb.xij, nb.r2, nb.grad, vi - vel[j].xyz);
        }
    }
    if CONFINED {
        a -= S.confinement * surface[i].xyz / x0m[i].w;
    }
    acc[i] = vec4<f32>(a, acc[i].w);
}
