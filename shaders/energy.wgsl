// Energy rate (3.39) with the pair forces of momentum, at the time-centred
// velocity (run after integrate_velocity, when ENERGY); CPU twin src/cpu/energy.rs:
//   de_i/dt = −½ Σ_j m_j F_ij(v^{n-½}) · v̄_ij,  v̄ = (v^{n-½} + v^{n+½})/2,
// with v^{n-½} = v^{n+½} − Δt a^n for free particles (prescribed particles: their
// current velocity). Writes acc.w.

fn old_vel(k: u32) -> vec3<f32> {
    let v = vel[k].xyz;
    if group_of(k) != GROUP_SPECIMEN {
        return v;
    }
    return v - S.dt * acc[k].xyz;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = disp[i].xyz;
    let vi = vel[i].xyz;
    let vi_old = old_vel(i);
    let ci = cellc[i].xyz;
    let si = side_of(i);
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
                    let vj_old = old_vel(j);
                    let f = pair_force(si, side_of(j), xij, r2, g, vi_old - vj_old);
                    let vbar = 0.5 * (vi_old + vi - vj_old - vel[j].xyz);
                    e -= 0.5 * x0m[j].w * dot(f, vbar);
                }
            }
        }
    }
    let a = acc[i];
    acc[i] = vec4<f32>(a.xyz, e);
}
