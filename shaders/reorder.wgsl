// Reordering of the particle arrays into cell order (done every few steps so that
// the gather loops read neighbours close together in memory): for each array,
// dst[k] = src[order[k]] with order = the binning's `sorted` list (particles in
// slot order), then the host copies dst back over src. The permutation array
// (original index of the particle now at k) is permuted the same way, so that
// `download` returns particles in their original order. W = 32-bit words per
// element (1, 2 or 4). After a trip of the guard or a stop of the clock earlier
// in the submission (shaders/guard.wgsl, clock.wgsl: the record's step word set,
// every dispatch argument zeroed) the binning did not run, so `sorted` is not
// the state's order: the reordering is then the identity, and the stopped state
// stands (the host's copy back writes it unchanged).

@group(0) @binding(28) var<storage, read> guard: array<u32, 4>;
@group(0) @binding(30) var<storage, read> order: array<u32>;
@group(0) @binding(31) var<storage, read> src: array<u32>;
@group(0) @binding(32) var<storage, read_write> dst: array<u32>;

const GUARD_CLEAR: u32 = 0xffffffffu;

fn permute(k: u32, w: u32) {
    let i = select(k, order[k], guard[0] == GUARD_CLEAR);
    for (var c = 0u; c < w; c++) {
        dst[k * w + c] = src[i * w + c];
    }
}

@compute @workgroup_size(WG)
fn permute1(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_id(gid, nwg);
    if k < P.n {
        permute(k, 1u);
    }
}

@compute @workgroup_size(WG)
fn permute2(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_id(gid, nwg);
    if k < P.n {
        permute(k, 2u);
    }
}

@compute @workgroup_size(WG)
fn permute4(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_id(gid, nwg);
    if k < P.n {
        permute(k, 4u);
    }
}
