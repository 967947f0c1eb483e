// Shepard density re-initialisation (thesis 3.18; MODEL.md 6); CPU twin
// src/cpu/smoothing.rs::shepard, on the neighbour lists of the step's start:
//   ρ_i = Σ_j m_j W_ij / Σ_j V_j W_ij   (j = i included)
// kept relative to ρ_ref,i: δρ_i = [V_i δρ_i W_0 + Σ_{j≠i} V_j W_ij ((ρ_ref,j − ρ_ref,i) + δρ_j)]
// / [V_i W_0 + Σ_{j≠i} V_j W_ij] (the same quotient minus ρ_ref,i).

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = disp_old[i].xyz;
    let ci = cellc[i].xyz;
    let di = dens[i];
    let vol_i = x0m[i].w / (di.x + di.y);
    var num = vol_i * di.y * P.w0;
    var den = vol_i * P.w0;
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
                    let xij = pair_vec(i, j, ui, disp_old[j].xyz);
                    let r2 = dot(xij, xij);
                    if r2 >= P.support2 {
                        continue;
                    }
                    let dj = dens[j];
                    let vw = x0m[j].w / (dj.x + dj.y) * kernel_w(sqrt(r2));
                    num += vw * ((dj.x - di.x) + dj.y);
                    den += vw;
                }
            }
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
