// Work counts for `rocksph bench` (not part of a step): candidate pairs tested by
// the cell search (every entry of the 9 / 27 visited slots other than the
// particle itself, hash-collision rejects included) and pairs kept (r < 2h), each
// ordered pair counted once, summed with atomics into counters[0..2].

@group(0) @binding(27) var<storage, read_write> counters: array<atomic<u32>>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = disp[i].xyz;
    let ci = cellc[i].xyz;
    var tested = 0u;
    var kept = 0u;
    for (var dz = -ZR; dz <= ZR; dz++) {
        for (var dy = -1; dy <= 1; dy++) {
            for (var dx = -1; dx <= 1; dx++) {
                let c = ci + vec3<i32>(dx, dy, dz);
                let slot = hash_cell(c);
                let end = cell_start[slot + 1u];
                for (var k = cell_start[slot]; k < end; k++) {
                    let j = sorted[k];
                    if j == i {
                        continue;
                    }
                    tested += 1u;
                    if any(cellc[j].xyz != c) {
                        continue;
                    }
                    let xij = pair_vec(i, j, ui, disp[j].xyz);
                    if dot(xij, xij) < P.support2 {
                        kept += 1u;
                    }
                }
            }
        }
    }
    atomicAdd(&counters[0], tested);
    atomicAdd(&counters[1], kept);
}
