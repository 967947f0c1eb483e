// Cell coordinates and their hash (shared by the binning and the gather passes).

fn cell_of(x: vec3<f32>) -> vec3<i32> {
    let c = clamp(floor(x * P.inv_cell), vec3<f32>(-1.0e9), vec3<f32>(1.0e9));
    return vec3<i32>(c);
}

fn hash_cell(c: vec3<i32>) -> u32 {
    let h = (bitcast<u32>(c.x) * 73856093u) ^ (bitcast<u32>(c.y) * 19349663u)
        ^ (bitcast<u32>(c.z) * 83492791u);
    return h & P.table_mask;
}

/// Pair vector x_ij = (x0_i - x0_j) + (u_i - u_j), kept relative (MODEL.md 13).
fn pair_vec(i: u32, j: u32, ui: vec3<f32>, uj: vec3<f32>) -> vec3<f32> {
    return (x0m[i].xyz - x0m[j].xyz) + (ui - uj);
}
