// Shepard density re-initialisation (thesis 3.18; MODEL.md 6); CPU twin
// src/cpu/shepard.rs, on the neighbour lists of the step's start:
//   ρ_i = Σ_j m_j W_ij / Σ_j V_j W_ij   (j = i included)
// kept relative to ρ_ref,i: δρ_i = [V_i δρ_i W_0 + Σ_{j≠i} V_j W_ij ((ρ_ref,j − ρ_ref,i) + δρ_j)]
// / [V_i W_0 + Σ_{j≠i} V_j W_ij] (the same quotient minus ρ_ref,i).

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let di = dens[i];
    let vol_i = x0m[i].w / (di.x + di.y);
    var num = vol_i * di.y * P.w0;
    var den = vol_i * P.w0;
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let dj = dens[j];
            let vw = x0m[j].w / (dj.x + dj.y) * nb.w;
            num += vw * ((dj.x - di.x) + dj.y);
            den += vw;
        }
    }
    tmp_dens[i] = num / den;
}

@compute @workgroup_size(WG)
fn apply(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    dens[i].y = tmp_dens[i];
}
