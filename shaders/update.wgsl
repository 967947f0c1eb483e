// The per-particle end of a step (docs/DESIGN.md, "The pass list";
// src/gpu/dispatch.rs FUSED): constitutive.wgsl, integrate_state.wgsl and
// guard.wgsl, each a function of particle i alone. No thread reads another
// particle's data, so running them one after the other in one thread computes
// what their separate dispatches compute: a step runs `state` (constitutive and
// integrate_state) or, when the guard follows at once, `state_guarded`.
// `state` is dispatched from the indirect arguments like the passes it joins;
// `state_guarded` writes the arguments (the guard), so it is dispatched directly
// and stops itself once the submission has stopped (`stopped_before`).
// `constitutive` and `integrate_state` alone: the passes one by one (the
// pass-by-pass tests; `gpu::dispatch::entry_points`).

@compute @workgroup_size(WG)
fn constitutive(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i < P.n { constitutive_at(i); }
}

@compute @workgroup_size(WG)
fn integrate_state(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i < P.n { integrate_state_at(i); }
}

@compute @workgroup_size(WG)
fn state(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i < P.n { constitutive_at(i); integrate_state_at(i); }
}

@compute @workgroup_size(WG)
fn state_guarded(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i < P.n && !stopped_before() { constitutive_at(i); integrate_state_at(i); guard_particle(i); }
}
