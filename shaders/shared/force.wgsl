// The pair force per unit mass product F_ij shared by momentum.wgsl and
// energy.wgsl; CPU twin src/cpu/momentum.rs::pair_force:
//   F_ij = σ_i/ρ_i² B_iᵀ∇_iW_ij + σ_j/ρ_j² B_jᵀ∇_iW_ij − Π_ij ∇_iW_ij,
//   μ_ij = h v_ij·x_ij/(r_ij² + η²) if v_ij·x_ij < 0, Π_ij = (−α c̄ μ + β μ²)/ρ̄;
// with ARTIFICIAL_STRESS plus (R_i B_iᵀ + R_j B_jᵀ)∇_iW_ij (W_ij/W(Δp))⁴, R the
// in-plane artificial stress of Gray, Monaghan & Swift 2001 (CPU twin
// src/physics/artificial_stress.rs).
//
// What a pair needs of each of its particles (its `Side`) depends on that
// particle alone, so it is formed once per particle: the matrix T = σ/ρ² Bᵀ
// (a pair's stress term is then T ∇W, one matrix-vector product), ρ and c.
// With the kernel correction, correction.wgsl forms every particle's Side after
// B and stores it (shared/pair_terms.wgsl), boundary.wgsl::boundary_stress
// again for the platens whose stress it sets, and the gathers load 48 bytes per
// neighbour in place of its stress, B, density and material; without it
// (B = I) the gathers form the Sides as they read the stress (the stub of
// src/gpu/shaders.rs).

/// What a pair needs of one of its particles.
struct Side {
    /// T = σ/ρ² Bᵀ as rows (T g = σ/ρ² (Bᵀ g)).
    t: Rows,
    rho: f32,
    c: f32,
    /// R Bᵀ with R the artificial stress; zero unless ARTIFICIAL_STRESS.
    rt: Rows,
}

/// In-plane R = r₂ I + (r₁ − r₂)(s − s₂ I)/(s₁ − s₂), r_k = −ε max(s_k, 0), of the
/// stress over ρ² `s` (diag, off); src/physics/artificial_stress.rs.
fn artificial_stress(diag: vec3<f32>, off: vec3<f32>) -> array<vec3<f32>, 2> {
    let mean = 0.5 * (diag.x + diag.y);
    let half = sqrt(0.25 * (diag.x - diag.y) * (diag.x - diag.y) + off.x * off.x);
    let s1 = mean + half;
    let s2 = mean - half;
    let r1 = -P.art_eps * max(s1, 0.0);
    let r2 = -P.art_eps * max(s2, 0.0);
    let d = s1 - s2;
    if d <= 1e-6 * (abs(s1) + abs(s2)) || d == 0.0 {
        return array<vec3<f32>, 2>(vec3<f32>(r1, r1, 0.0), vec3<f32>(0.0));
    }
    let k = (r1 - r2) / d;
    return array<vec3<f32>, 2>(
        vec3<f32>(r2 + k * (diag.x - s2), r2 + k * (diag.y - s2), 0.0),
        vec3<f32>(k * off.x, 0.0, 0.0),
    );
}

fn load_b(i: u32) -> Rows {
    if !CORRECTION {
        return identity_rows();
    }
    return Rows(bmat[3u * i].xyz, bmat[3u * i + 1u].xyz, bmat[3u * i + 2u].xyz);
}

/// Rows of S Bᵀ for the symmetric S = (diag, off): (S Bᵀ)[k][m] = S_k · B_m
/// (S itself without the correction, where B = I).
fn sym_times_bt(diag: vec3<f32>, off: vec3<f32>, b: Rows) -> Rows {
    let s0 = vec3<f32>(diag.x, off.x, off.z);
    let s1 = vec3<f32>(off.x, diag.y, off.y);
    let s2 = vec3<f32>(off.z, off.y, diag.z);
    if !CORRECTION {
        return Rows(s0, s1, s2);
    }
    return Rows(
        vec3<f32>(dot(s0, b.r0), dot(s0, b.r1), dot(s0, b.r2)),
        vec3<f32>(dot(s1, b.r0), dot(s1, b.r1), dot(s1, b.r2)),
        vec3<f32>(dot(s2, b.r0), dot(s2, b.r1), dot(s2, b.r2)),
    );
}

/// The Side of a particle with stress (sa: deviator diagonal and mean, sb:
/// shear), density rho, sound speed c and correction matrix b.
fn side_from(sa: vec4<f32>, sb: vec3<f32>, rho: f32, c: f32, b: Rows) -> Side {
    let inv_rho2 = 1.0 / (rho * rho);
    let diag = (sa.xyz + vec3<f32>(sa.w)) * inv_rho2;
    let off = sb * inv_rho2;
    var rt = zero_rows();
    if ARTIFICIAL_STRESS {
        let r = artificial_stress(diag, off);
        rt = sym_times_bt(r[0], r[1], b);
    }
    return Side(sym_times_bt(diag, off, b), rho, c, rt);
}

/// Particle i's Side from its state as it is now, with correction matrix b.
fn side_now(i: u32, b: Rows) -> Side {
    return side_from(stress_a[i], stress_b[i].xyz, rho_of(i), material_at(i).sound_speed, b);
}

fn pair_force(si: Side, sj: Side, xij: vec3<f32>, r2: f32, g: vec3<f32>, vij: vec3<f32>) -> vec3<f32> {
    let vx = dot(vij, xij);
    var pi = 0.0;
    if vx < 0.0 {
        let mu = P.h * vx / (r2 + P.eta2);
        let c_bar = 0.5 * (si.c + sj.c);
        pi = (-P.av_alpha * c_bar * mu + P.av_beta * mu * mu) / (0.5 * (si.rho + sj.rho));
    }
    var f = rows_vec(si.t, g) + rows_vec(sj.t, g) - pi * g;
    if ARTIFICIAL_STRESS {
        let q = kernel_w(sqrt(r2)) * P.art_inv_w_dx;
        let q2 = q * q;
        f += q2 * q2 * (rows_vec(si.rt, g) + rows_vec(sj.rt, g));
    }
    return f;
}
