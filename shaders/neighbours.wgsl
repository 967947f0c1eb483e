// Neighbour search (thesis 3.1.6; MODEL.md 2): Verlet lists built from a hashed
// cell grid, rebuilt only when a particle has moved more than half the skin;
// CPU twin src/cpu/neighbours.rs (`Verlet`). Entry points, in the order a step
// runs them:
//   skin:         a particle that has moved more than s/2 since the last build
//                 (or whose displacement is not finite) marks the lists stale;
//   plan:         one thread: a step the device clock marked beyond the end
//                 time stops the submission (kind 32); the indirect arguments of the binning below, the
//                 particle and slot grids when the lists are stale, zero
//                 workgroups when they are not (no host read-back); whether
//                 `build` builds; counts the builds;
//   clear_counts: zero the per-slot counts;
//   bin:          cell and slot of each particle, its rank inside the slot
//                 (atomic count);
//   (scan.wgsl turns the counts into slot starts, an exclusive prefix sum)
//   scatter:      sorted[start[slot] + rank] = particle;
//   build:        each particle's list: the particles of the 3 x 3 (x 3) cells
//                 around its own within 2h + s, in the cell walk's order
//                 (shared/neighbour_list.wgsl); a list longer than its slots
//                 stops the step like the guard (kind 8) before any state changes.
// plan and build are dispatched directly (they write the indirect arguments, as
// the guard does) and return at once when there is nothing to build.
// Cells have size 2h and are keyed by their integer coordinates; a hash of the
// coordinates picks a slot of a table of 2^k slots. A slot may hold particles of
// several cells (hash collisions): a candidate is taken only when its own cell's
// key (shared/cells.wgsl::cell_key, the coordinates packed modulo 2^11, 2^11 and
// 2^10) equals the visited cell's, so nothing is counted twice, and a particle
// anywhere in space is found (two cells with one key are at least 1024 cells
// apart, and the radius test rejects a candidate from the far one). The reordering (reorder.wgsl) runs the binning alone
// (clear_counts to scatter) for its order.

/// Each particle's cell key and slot (8 bytes in place of the 16 of its cell
/// coordinates and slot).
@group(0) @binding(15) var<storage, read_write> cellc_w: array<vec2<u32>>;
@group(0) @binding(16) var<storage, read_write> rank: array<u32>;
@group(0) @binding(17) var<storage, read_write> counts: array<atomic<u32>>;
@group(0) @binding(18) var<storage, read_write> sorted_w: array<u32>;
@group(0) @binding(26) var<storage, read> perm: array<u32>;
/// The guard's record (guard.wgsl): a list overflow trips it with kind 8.
@group(0) @binding(28) var<storage, read_write> guard: array<atomic<u32>, 4>;
/// The indirect dispatch arguments (src/gpu/buffers.rs `Sizes::args`): the step
/// grids, then the same grids for the binning of a rebuild.
@group(0) @binding(29) var<storage, read_write> args: array<atomic<u32>>;
@group(0) @binding(33) var<storage, read_write> nlist_w: array<u32>;
@group(0) @binding(34) var<storage, read_write> list_len_w: array<u32>;
/// Displacement of each particle when the lists were built.
@group(0) @binding(35) var<storage, read_write> disp_built: array<vec4<f32>>;

/// The lists' state (Rust: `gpu::profile::ListStats` reads it back).
struct ListState {
    /// 1 while the lists hold every pair within 2h; 0 (the host clears it after
    /// an upload or a reordering, `skin` when a particle moved too far): rebuild.
    valid: atomic<u32>,
    /// Builds so far.
    builds: u32,
    /// The longest list built so far (entries within 2h + s).
    max_len: atomic<u32>,
    /// 1 while this step builds (set by `plan`).
    building: u32,
}
@group(0) @binding(36) var<storage, read_write> list_state: ListState;

/// Neighbour cells visited along z: 3 layers in 3-D, 1 in 2-D.
const ZR: i32 = select(0, 1, DIMS == 3u);

/// Neighbour cells a build visits: 3 x 3 in 2-D, 3 x 3 x 3 in 3-D.
const NEIGHBOUR_CELLS: u32 = select(9u, 27u, DIMS == 3u);

/// The n-th neighbour cell of cell ci (n < NEIGHBOUR_CELLS): z outermost, x
/// innermost (the order of every list).
fn neighbour_cell(ci: vec3<i32>, n: u32) -> vec3<i32> {
    return ci + vec3<i32>(i32(n % 3u) - 1, i32((n / 3u) % 3u) - 1, i32(n / 9u) - ZR);
}

@compute @workgroup_size(WG)
fn skin(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let d = disp[i].xyz - disp_built[i].xyz;
    // Written so that a NaN displacement is stale too.
    if !(dot(d, d) <= P.half_skin2) {
        atomicStore(&list_state.valid, 0u);
    }
}

@compute @workgroup_size(WG)
fn plan(@builtin(local_invocation_index) lid: u32) {
    if lid != 0u {
        return;
    }
    // A step beyond the end time, which the device clock marks with a negative
    // Δt (shaders/clock.wgsl): stop the submission before it like the guard
    // (kind 32, the step number, every dispatch argument zeroed), unless a trip
    // stopped it already.
    if S.dt < 0.0 && atomicLoad(&guard[0]) == 0xffffffffu {
        atomicMin(&guard[0], S.step);
        atomicOr(&guard[2], STOP_END);
        for (var k = 0u; k < arrayLength(&args); k += 4u) {
            atomicStore(&args[k], 0u);
        }
        return;
    }
    let per_set = arrayLength(&args) / 2u;
    // Stale, and no guard trip earlier in the submission (which zeroed the
    // particle grid's workgroups).
    let stale = atomicLoad(&list_state.valid) == 0u && atomicLoad(&args[0]) != 0u;
    list_state.building = select(0u, 1u, stale);
    for (var k = 0u; k < per_set; k++) {
        // A grid's x word: its workgroups when stale (zero after a guard trip,
        // which zeroed the step grids), else none; y and z as they are.
        var w = atomicLoad(&args[k]);
        if k % 4u == 0u && !stale {
            w = 0u;
        }
        atomicStore(&args[per_set + k], w);
    }
    if stale {
        list_state.builds += 1u;
        atomicStore(&list_state.valid, 1u);
    }
}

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
    cellc_w[i] = vec2<u32>(cell_key(c), slot);
    rank[i] = atomicAdd(&counts[slot], 1u);
}

@compute @workgroup_size(WG)
fn scatter(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n {
        return;
    }
    let slot = cellc_w[i].y;
    sorted_w[atomicLoad(&counts[slot]) + rank[i]] = i;
}

@compute @workgroup_size(WG)
fn build(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i >= P.n || list_state.building == 0u {
        return;
    }
    let ui = disp[i].xyz;
    // The cell as bin computed it (the same f32 sum, so the same cell).
    let ci = cell_of(x0m[i].xyz + ui);
    var len = 0u;
    for (var n = 0u; n < NEIGHBOUR_CELLS; n++) {
        let c = neighbour_cell(ci, n);
        let slot = hash_cell(c);
        let key = cell_key(c);
        let end = atomicLoad(&counts[slot + 1u]);
        for (var k = atomicLoad(&counts[slot]); k < end; k++) {
            let j = sorted_w[k];
            // Not i itself, and not a particle of another cell in the same slot.
            if j == i || cellc_w[j].x != key {
                continue;
            }
            let xij = pair_vec(i, j, ui, disp[j].xyz);
            if dot(xij, xij) < P.list_radius2 {
                if len < P.list_slots {
                    nlist_w[len * P.n + i] = j;
                }
                len += 1u;
            }
        }
    }
    list_len_w[i] = min(len, P.list_slots);
    disp_built[i] = vec4<f32>(ui, 0.0);
    atomicMax(&list_state.max_len, len);
    if len > P.list_slots {
        // Overflow: stop the step before any pass uses the truncated list (the
        // host grows the lists and repeats the step, src/gpu/stepper.rs).
        atomicMin(&guard[0], S.step);
        atomicMin(&guard[1], perm[i]);
        atomicOr(&guard[2], LIST_OVERFLOW);
        let words = arrayLength(&args);
        for (var k = 0u; k < words; k += 4u) {
            atomicStore(&args[k], 0u);
        }
    }
}
