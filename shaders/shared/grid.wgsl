// The hashed cell grid read by the gather passes (written by neighbours.wgsl and
// scan.wgsl). Cells have size 2h and are keyed by their integer coordinates; a
// hash of the coordinates picks a slot of a table of 2^k slots. A slot may hold
// particles of several cells (hash collisions): a candidate is accepted only when
// its own cell equals the visited cell, so nothing is counted twice, and a
// particle anywhere in space is found (MODEL.md 2).

/// Cell coordinates (xyz) and slot (w) of each particle.
@group(0) @binding(15) var<storage, read> cellc: array<vec4<i32>>;
/// Exclusive prefix sum of the per-slot counts: slot k holds
/// sorted[cell_start[k] .. cell_start[k + 1]].
@group(0) @binding(17) var<storage, read> cell_start: array<u32>;
/// Particle indices in slot order.
@group(0) @binding(18) var<storage, read> sorted: array<u32>;

/// Neighbour cells visited along z: 3 layers in 3-D, 1 in 2-D.
const ZR: i32 = select(0, 1, DIMS == 3u);

/// Neighbour cells a gather visits: 3 x 3 in 2-D, 3 x 3 x 3 in 3-D.
const NEIGHBOUR_CELLS: u32 = select(9u, 27u, DIMS == 3u);

/// The n-th neighbour cell of cell ci (n < NEIGHBOUR_CELLS): z outermost, x
/// innermost. Every gather sums its pairs in this one fixed order, so a run is
/// reproducible (the CPU twin sums in ascending j, src/cpu/neighbours.rs; the
/// two agree to rounding).
fn neighbour_cell(ci: vec3<i32>, n: u32) -> vec3<i32> {
    return ci + vec3<i32>(i32(n % 3u) - 1, i32((n / 3u) % 3u) - 1, i32(n / 9u) - ZR);
}

/// The candidates of cell c: sorted[r.x .. r.y], its slot's particles (which may
/// include particles of other cells that share the slot).
fn cell_range(c: vec3<i32>) -> vec2<u32> {
    let slot = hash_cell(c);
    return vec2<u32>(cell_start[slot], cell_start[slot + 1u]);
}

/// A candidate pair of a gather: j, x_ij and |x_ij|², and whether j is a
/// neighbour of i.
struct Pair {
    ok: bool,
    j: u32,
    xij: vec3<f32>,
    r2: f32,
}

/// Candidate j of visited cell c as a pair of particle i (displacement ui): a
/// neighbour when j ≠ i, j's own cell is c (not a hash collision, so nothing
/// is counted twice) and |x_ij| < 2h. Each gather pass defines `pair_disp(j)`,
/// the displacement its pairs are measured with (`disp`, or `disp_old` for the
/// passes on the step's start). The loop of every gather:
///   let ui = pair_disp(i);
///   let ci = cellc[i].xyz;
///   for (var n = 0u; n < NEIGHBOUR_CELLS; n++) {
///       let c = neighbour_cell(ci, n);
///       let range = cell_range(c);
///       for (var k = range.x; k < range.y; k++) {
///           let nb = pair_of(i, sorted[k], c, ui);
///           if !nb.ok { continue; }
///           ...
fn pair_of(i: u32, j: u32, c: vec3<i32>, ui: vec3<f32>) -> Pair {
    var p = Pair(false, j, vec3<f32>(0.0), 0.0);
    if j == i || any(cellc[j].xyz != c) {
        return p;
    }
    p.xij = pair_vec(i, j, ui, pair_disp(j));
    p.r2 = dot(p.xij, p.xij);
    p.ok = p.r2 < P.support2;
    return p;
}
