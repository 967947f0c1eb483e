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
