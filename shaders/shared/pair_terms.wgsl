// The Sides of shared/force.wgsl stored once per particle and step (kernel
// correction variants; src/gpu/buffers.rs PAIR_TERMS): three vec4 rows of
// T = σ/ρ² Bᵀ per particle, with ρ in the first row's w and c in the second's;
// R Bᵀ in PAIR_TERMS_ART where the artificial stress is on (the `stored_rt` and
// `store_rt` src/gpu/shaders.rs composes after this file). Written by
// correction.wgsl after B_i and by boundary.wgsl::boundary_stress for the
// platens; read by every pair of momentum.wgsl and energy.wgsl.

@group(0) @binding(37) var<storage, read_write> pair_terms: array<vec4<f32>>;

/// Particle i's Side as the correction pass (or boundary_stress) stored it.
fn side_of(i: u32) -> Side {
    let k = 3u * i;
    let a = pair_terms[k];
    let b = pair_terms[k + 1u];
    let c = pair_terms[k + 2u];
    return Side(Rows(a.xyz, b.xyz, c.xyz), a.w, b.w, stored_rt(i));
}

/// Store particle i's Side (rows of T with ρ and c; R Bᵀ through `store_rt`).
fn store_side(i: u32, s: Side) {
    let k = 3u * i;
    pair_terms[k] = vec4<f32>(s.t.r0, s.rho);
    pair_terms[k + 1u] = vec4<f32>(s.t.r1, s.c);
    pair_terms[k + 2u] = vec4<f32>(s.t.r2, 0.0);
    store_rt(i, s.rt);
}

/// Particle i's pair terms from its state now and its correction matrix b
/// (correction.wgsl).
fn store_pair_terms(i: u32, b: Rows) {
    store_side(i, side_now(i, b));
}

/// A platen particle's pair terms from the stress boundary_stress just set
/// (sa, sb) and the B the correction pass stored.
fn store_platen_pair_terms(i: u32, sa: vec4<f32>, sb: vec3<f32>) {
    store_side(i, side_from(sa, sb, rho_of(i), material_at(i).sound_speed, load_b(i)));
}
