// Work counts for `rocksph bench` (not part of a step): the candidates every
// gather walks (the entries of the particle's neighbour list, built at the
// support plus a skin) and the pairs kept (r < 2h now), each ordered pair
// counted once, summed with atomics into counters[0..2].

@group(0) @binding(27) var<storage, read_write> counters: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = pair_disp(i);
    var kept = 0u;
    for (var k = 0u; k < list_len[i]; k++) {
        if pair_at(i, k, ui).ok {
            kept += 1u;
        }
    }
    atomicAdd(&counters[0], list_len[i]);
    atomicAdd(&counters[1], kept);
}
