// Work counts for `rocksph bench` (not part of a step): candidate pairs tested by
// the cell search (every entry of the 9 / 27 visited slots other than the
// particle itself, hash-collision rejects included) and pairs kept (r < 2h), each
// ordered pair counted once, summed with atomics into counters[0..2].

@group(0) @binding(27) var<storage, read_write> counters: array<atomic<u32>>;

/// The displacement pairs are measured with (shared/grid.wgsl).
fn pair_disp(j: u32) -> vec3<f32> {
    return disp[j].xyz;
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let ui = pair_disp(i);
    let ci = cellc[i].xyz;
    var tested = 0u;
    var kept = 0u;
    for (var n = 0u; n < NEIGHBOUR_CELLS; n++) {
        let c = neighbour_cell(ci, n);
        let range = cell_range(c);
        for (var k = range.x; k < range.y; k++) {
            let j = sorted[k];
            if j == i {
                continue;
            }
            tested += 1u;
            if pair_of(i, j, c, ui).ok {
                kept += 1u;
            }
        }
    }
    atomicAdd(&counters[0], tested);
    atomicAdd(&counters[1], kept);
}
