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
    let vi = vel[i].xyz;
    let vi_old = old_vel(i);
    let si = side_of(i);
    var e = 0.0;
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let vj_old = old_vel(j);
            let f = pair_force(si, side_of(j), nb.xij, nb.r2, nb.grad, vi_old - vj_old);
            let vbar = 0.5 * (vi_old + vi - vj_old - vel[j].xyz);
            e -= 0.5 * x0m[j].w * dot(f, vbar);
        }
    }
    let a = acc[i];
    acc[i] = vec4<f32>(a.xyz, e);
}
