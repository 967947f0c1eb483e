// Neighbour search, binning part (thesis 3.1.6; MODEL.md 2); CPU twin
// src/cpu/neighbours.rs. Three entry points, run in this order each step:
//   clear_counts: zero the per-slot counts;
//   bin:          cell and slot of each particle, its rank inside the slot
//                 (atomic count);
//   (scan.wgsl turns the counts into slot starts, an exclusive prefix sum)
//   scatter:      sorted[start[slot] + rank] = particle.

@group(0) @binding(15) var<storage, read_write> cellc_w: array<vec4<i32>>;
@group(0) @binding(16) var<storage, read_write> rank: array<u32>;
@group(0) @binding(17) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(18) var<storage, read_write> sorted_w: array<u32>;

@compute @workgroup_size(WG)
fn clear_counts(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let k = linear_id(gid, nwg);
    if k >= arrayLength(&counts) {
        return;
    }
    atomicStore(&counts[k], 0u);
}

@compute @workgroup_size(WG)
fn bin(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let c = cell_of(x0m[i].xyz + disp[i].xyz);
    let slot = hash_cell(c);
    cellc_w[i] = vec4<i32>(c, i32(slot));
    rank[i] = atomicAdd(&counts[slot], 1u);
}

@compute @workgroup_size(WG)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let slot = u32(cellc_w[i].w);
    sorted_w[atomicLoad(&counts[slot]) + rank[i]] = i;
}
