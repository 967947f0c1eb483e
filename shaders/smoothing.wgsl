// Conservative smoothing (thesis 3.33; MODEL.md 6); CPU twin
// src/cpu/smoothing.rs::smoothing, on the neighbour lists of the step's start
// (positions x0 + u_old):
//   Ū_i = Σ_{j≠i} V_j U_j W_ij / Σ_{j≠i} V_j W_ij,  U_i ← U_i + α (Ū_i − U_i)
// for density, velocity (not of prescribed particles) and energy, written here
// as U_i += α Σ V_j W_ij (U_j − U_i) / Σ V_j W_ij (the same sum, kept relative).
// `main` writes tmp_*; `apply` copies them back (no particle reads a neighbour's
// updated value).

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let di = dens[i];
    let vi = vel[i].xyz;
    var ei = 0.0;
    if ENERGY {
        ei = energy[i];
    }
    var wsum = 0.0;
    var drho = 0.0;
    var dv = vec3<f32>(0.0);
    var de = 0.0;
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let dj = dens[j];
            let vw = x0m[j].w / (dj.x + dj.y) * nb.w;
            wsum += vw;
            drho += vw * ((dj.x - di.x) + (dj.y - di.y));
            dv += vw * (vel[j].xyz - vi);
            if ENERGY {
                de += vw * (energy[j] - ei);
            }
        }
    }
    var v_new = vi;
    var delta_new = di.y;
    var e_new = ei;
    if wsum > 0.0 {
        let f = P.smoothing / wsum;
        delta_new = di.y + f * drho;
        if group_of(i) == GROUP_SPECIMEN {
            v_new.x += f * dv.x;
            v_new.y += f * dv.y;
            if DIMS == 3u {
                v_new.z += f * dv.z;
            }
        }
        e_new = ei + f * de;
    }
    tmp_dens[i] = delta_new;
    tmp_vel[i] = vec4<f32>(v_new, 0.0);
    if ENERGY {
        tmp_energy[i] = e_new;
    }
}

@compute @workgroup_size(WG)
fn apply(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    dens[i].y = tmp_dens[i];
    vel[i] = tmp_vel[i];
    if ENERGY {
        energy[i] = tmp_energy[i];
    }
}
