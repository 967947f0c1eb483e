// The Verlet neighbour lists read by the gather passes (built by
// neighbours.wgsl::build from the hashed cell grid; MODEL.md 2). Particle i's
// list holds every particle that was within the support plus a skin,
// |x_ij| < 2h + s, when the lists were last built; they are rebuilt before any
// particle has moved more than s/2 since (neighbours.wgsl::skin), so every pair
// within 2h now is in the list. Entry k of particle i is nlist[k * P.n + i]
// (slot-major: the threads of a workgroup read neighbouring words), in the order
// of the build's cell walk (neighbours.wgsl::neighbour_cell: z outermost, x
// innermost, then slot order), so every gather sums its pairs in one fixed
// order and a run is reproducible (the CPU twin sums in ascending j,
// src/cpu/neighbours.rs; the two agree to rounding).

/// Entries of the lists, slot-major (`P.list_slots` slots per particle).
@group(0) @binding(33) var<storage, read> nlist: array<u32>;
/// Entries in use per particle (at most `P.list_slots`: a longer list stopped
/// the step in the build, see neighbours.wgsl).
@group(0) @binding(34) var<storage, read> list_len: array<u32>;

/// A list entry of a gather: j, x_ij, |x_ij|², whether j is a neighbour of i
/// now (|x_ij| < 2h), and for a neighbour W_ij and ∇_i W_ij (a pass that uses
/// neither leaves them to the compiler to drop).
struct Pair {
    ok: bool,
    j: u32,
    xij: vec3<f32>,
    r2: f32,
    w: f32,
    grad: vec3<f32>,
}

/// Entry k of particle i's list as a pair (i's displacement ui). The pairs are
/// measured with `pair_disp(j)`, which src/gpu/shaders.rs defines after this file
/// from the pass's `PairsAt` (`disp`, or `disp_old` for the passes on the step's
/// start). The loop of every gather:
///   let ui = pair_disp(i);
///   for (var k = 0u; k < list_len[i]; k++) {
///       let nb = pair_at(i, k, ui);
///       if nb.ok {
///           ...
fn pair_at(i: u32, k: u32, ui: vec3<f32>) -> Pair {
    let j = nlist[k * P.n + i];
    let xij = pair_vec(i, j, ui, pair_disp(j));
    let r2 = dot(xij, xij);
    var p = Pair(r2 < P.support2, j, xij, r2, 0.0, vec3<f32>(0.0));
    if p.ok {
        let r = sqrt(r2);
        p.w = kernel_w(r);
        p.grad = kernel_grad(xij, r);
    }
    return p;
}
