// Leap-frog kick (thesis 3.40-3.43; MODEL.md 7); CPU twin
// src/cpu/integrate_velocity.rs: v^{n+½} = v^{n-½} + Δt a^n.
// Platen particles (PLATENS scenes) are left to boundary_velocity.wgsl; loaded
// specimen particles (diametral arcs) get the prescribed axial speed (top −v,
// bottom +v) and move freely laterally; with LATERAL_FIXED (a clamp) their
// lateral components are held at their initial zero too.

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let g = group_of(i);
    let prescribed = g != GROUP_SPECIMEN;
    if PLATENS && prescribed {
        return;
    }
    var v = vel[i].xyz;
    let a = acc[i].xyz;
    for (var d = 0u; d < DIMS; d++) {
        if !prescribed || (d != LOAD_AXIS && !LATERAL_FIXED) {
            v[d] += S.dt * a[d];
        }
    }
    if prescribed {
        v[LOAD_AXIS] = select(S.boundary_speed, -S.boundary_speed, g == GROUP_TOP);
    }
    vel[i] = vec4<f32>(v, 0.0);
}
