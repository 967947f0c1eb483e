// Platen particles as a wall boundary (solid analogue of Adami, Hu & Adams 2012,
// eqs. 22-23); CPU twin src/cpu/boundary.rs. Dispatched in PLATENS scenes only.
// boundary_stress (after correction, before momentum): a platen particle takes
// the stress extrapolated from its specimen neighbours, σ_w = Σ_f σ_f W_wf / Σ_f W_wf
// (zero beyond every specimen particle's support); its compensation terms are
// reset (the stress is set, not accumulated). A laterally free platen mirrors the
// face shear (the components pairing LOAD_AXIS with a lateral axis): no shear
// traction on a frictionless face (CPU twin: cpu::boundary::boundary_stress).
// Reads specimen stresses only; with the kernel correction it then stores the
// platen particle's pair terms from the stress it set (shared/pair_terms.wgsl;
// correction.wgsl stored them from the stress before).
// boundary_velocity (after integrate_velocity): a platen particle's velocity in
// the sums is the ghost velocity v_w = 2 v_platen − ṽ, ṽ = Σ_f v_f W_wf / Σ_f W_wf
// over its specimen neighbours f, along the load axis and (LATERAL_FIXED)
// laterally; a laterally free platen takes ṽ laterally. No neighbours: v_platen.
// Reads specimen velocities only and writes platen velocities only (no race).
// Both means count as empty when their specimen weight is below
// NEGLIGIBLE_WEIGHT of the largest weight among all neighbours (as the CPU's
// specimen_mean: a neighbour at r = 2h to the last bit must not decide).

const NEGLIGIBLE_WEIGHT: f32 = 1e-9;

@compute @workgroup_size(WG)
fn boundary_velocity(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let g = group_of(i);
    if g == GROUP_SPECIMEN {
        return;
    }
    var wsum = 0.0;
    var wmax = 0.0;
    var vs = vec3<f32>(0.0);
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let w = nb.w;
            wmax = max(wmax, w);
            if group_of(j) != GROUP_SPECIMEN {
                continue;
            }
            wsum += w;
            vs += w * vel[j].xyz;
        }
    }
    var wall = vec3<f32>(0.0);
    wall[LOAD_AXIS] = select(S.boundary_speed, -S.boundary_speed, g == GROUP_TOP);
    var v = wall;
    if wsum > 0.0 && wsum > NEGLIGIBLE_WEIGHT * wmax {
        let vt = vs / wsum;
        for (var d = 0u; d < 3u; d++) {
            if d == LOAD_AXIS || LATERAL_FIXED {
                v[d] = 2.0 * wall[d] - vt[d];
            } else {
                v[d] = vt[d];
            }
        }
    }
    vel[i] = vec4<f32>(v, 0.0);
}

@compute @workgroup_size(WG)
fn boundary_stress(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    if group_of(i) == GROUP_SPECIMEN {
        return;
    }
    var wsum = 0.0;
    var wmax = 0.0;
    var sa = vec4<f32>(0.0);
    var sb = vec4<f32>(0.0);
    let ui = pair_disp(i);
    for (var k = 0u; k < list_len[i]; k++) {
        let nb = pair_at(i, k, ui);
        if nb.ok {
            let j = nb.j;
            let w = nb.w;
            wmax = max(wmax, w);
            if group_of(j) != GROUP_SPECIMEN {
                continue;
            }
            wsum += w;
            sa += w * stress_a[j];
            sb += w * stress_b[j];
        }
    }
    if wsum > 0.0 && wsum > NEGLIGIBLE_WEIGHT * wmax {
        sa = sa / wsum;
        sb = sb / wsum;
    } else {
        sa = vec4<f32>(0.0);
        sb = vec4<f32>(0.0);
    }
    if !LATERAL_FIXED {
        // Shear order (xy, yz, zx): a component pairs the load axis with a
        // lateral one unless it is the lateral-lateral pair.
        let face = vec3<bool>(LOAD_AXIS != 2u, LOAD_AXIS != 0u, LOAD_AXIS != 1u);
        sb = vec4<f32>(select(sb.xyz, -sb.xyz, face), 0.0);
    }
    stress_a[i] = sa;
    stress_b[i] = vec4<f32>(sb.xyz, 0.0);
    stress_lo_a[i] = vec4<f32>(0.0);
    stress_lo_b[i] = vec4<f32>(0.0);
    store_platen_pair_terms(i, sa, sb.xyz);
}
