// Cell coordinates and their hash (shared by the binning and the gather passes).

fn cell_of(x: vec3<f32>) -> vec3<i32> {
    let c = clamp(floor(x * P.inv_cell), vec3<f32>(-1.0e9), vec3<f32>(1.0e9));
    return vec3<i32>(c);
}

/// Slot of a cell: a linear index x + ky y + kz z modulo the table size, with the
/// strides chosen on the host from the initial bounding box so that the cells of
/// the specimen get distinct, spatially ordered slots (the reordering then puts
/// neighbouring cells close in memory). Cells far outside wrap around and may
/// share a slot: the gather loops accept a candidate only when its own cell is the
/// visited cell, so a collision costs time, never correctness.
fn hash_cell(c: vec3<i32>) -> u32 {
    let h = bitcast<u32>(c.x) + bitcast<u32>(c.y) * P.hash_ky + bitcast<u32>(c.z) * P.hash_kz;
    return h & P.table_mask;
}

/// Pair vector x_ij = (x0_i - x0_j) + (u_i - u_j), kept relative (MODEL.md 13).
fn pair_vec(i: u32, j: u32, ui: vec3<f32>, uj: vec3<f32>) -> vec3<f32> {
    return (x0m[i].xyz - x0m[j].xyz) + (ui - uj);
}

/// A cell's key: its coordinates packed modulo 2^11 (x, y) and 2^10 (z) into one
/// word. Distinct for any two cells less than 1024 cells apart along every axis,
/// so for the 3 x 3 (x 3) cells a build visits; a particle of a far cell with the
/// same key is rejected by the build's radius test.
fn cell_key(c: vec3<i32>) -> u32 {
    let u = bitcast<vec3<u32>>(c);
    return (u.x & 0x7ffu) | ((u.y & 0x7ffu) << 11u) | ((u.z & 0x3ffu) << 22u);
}
