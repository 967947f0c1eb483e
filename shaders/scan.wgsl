// Exclusive prefix sum over the slot counts of the cell grid (the "prefix sum over
// cells" of the neighbour search), in blocks of SCAN_BLOCK (the header's constant,
// src/gpu/shaders.rs::SCAN_BLOCK; also the workgroup size): scan_blocks scans each block
// in place (Hillis-Steele in workgroup memory) and writes the block's total to
// sums[block]; the host scans `sums` the same way, level by level, and
// add_offsets adds each block's scanned offset back. Buffers are padded to whole
// blocks with zeros. CPU twin: the slot starts of src/gpu (tests/gpu_passes.rs
// checks them against a sequential scan).

@group(0) @binding(0) var<storage, read_write> data: array<u32>;
@group(0) @binding(1) var<storage, read_write> sums: array<u32>;

var<workgroup> tile: array<u32, SCAN_BLOCK>;

fn block_of(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.x + wid.y * nwg.x;
}

@compute @workgroup_size(SCAN_BLOCK)
fn scan_blocks(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) nwg: vec3<u32>) {
    let block = block_of(wid, nwg);
    let k = block * SCAN_BLOCK + lid;
    let inside = k < arrayLength(&data);
    var x = 0u;
    if inside {
        x = data[k];
    }
    tile[lid] = x;
    workgroupBarrier();
    for (var off = 1u; off < SCAN_BLOCK; off = off * 2u) {
        var y = 0u;
        if lid >= off {
            y = tile[lid - off];
        }
        workgroupBarrier();
        tile[lid] = tile[lid] + y;
        workgroupBarrier();
    }
    // tile holds the inclusive scan; write the exclusive one.
    if inside {
        data[k] = tile[lid] - x;
    }
    if lid == SCAN_BLOCK - 1u && block < arrayLength(&sums) {
        sums[block] = tile[lid];
    }
}

@compute @workgroup_size(SCAN_BLOCK)
fn add_offsets(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32, @builtin(num_workgroups) nwg: vec3<u32>) {
    let block = block_of(wid, nwg);
    let k = block * SCAN_BLOCK + lid;
    if k < arrayLength(&data) && block < arrayLength(&sums) {
        data[k] = data[k] + sums[block];
    }
}
