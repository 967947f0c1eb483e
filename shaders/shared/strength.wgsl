// The UTSS elasto-plastic damage model in f32 (MODEL.md 5; thesis 3.49-3.80).
// CPU twin: src/physics/strength.rs (`Strength`, `j2`, `j3`, `lode_angle`, `shape`,
// `meridians`, `rc`, `radius`, `fracture_strain`, `return_map`) and
// src/cpu/constitutive.rs (`update_particle`: elastic trial + return, with the
// plane-stress ε̇_zz solve of `plane_stress_solve`). Host twin of `Strength`: `StrengthGpu` in
// src/gpu/strength_points.rs (layout checked against naga by tests/gpu_strength.rs).
// GPU/CPU agreement is tested through the entry points of
// shaders/strength_points.wgsl (tests/gpu_strength.rs).
//
// Self-contained: it uses no binding, no header constant and no other shared file,
// so it composes after the shared files of any pass. Every name starts with
// `utss_` / `UTSS_` (or is `Strength`, `UtssReturned`), to stay clear of them.
// Symmetric tensors are (xx, yy, zz) + (xy, yz, zx), as in constitutive.wgsl.
//
// f32 accuracy (what differs from a literal transcription of the f64 code, and why;
// all identical in exact arithmetic):
// - Lode angle: `acos(c)/3` loses half the digits on the meridians (c = ±1:
//   δθ ~ sqrt(2 δc)/3 ~ 2e-4 rad in f32, i.e. ~1e-4 in r(θ) for b < 1, uniaxial
//   compression included). Here 3θ = atan2(sin 3θ, cos 3θ) with
//   sin 3θ = sqrt(Δ)/2, Δ = ∏(λi − λj)² the discriminant of the J2-normalised
//   deviator, computed as a sum of squares (Cauchy-Binet on the Gram matrix of
//   I, S, S²), so θ has an absolute error of a few ulp everywhere.
// - sin, cos and atan are evaluated by polynomials on reduced ranges (error
//   < 1e-7), not by the WGSL built-ins, whose required accuracy is only 2^-11
//   absolute (sin, cos) or 4096 ulp (atan2).
// - The meridians do not depend on Δεp at a fixed σm: the return evaluates the
//   two powers once and F(Δ) as F(0) − 3GΔ + σc (r/rc) (σi* − σf*) (D(Δ) − D_old),
//   so the bisection compares small terms with the one rounding of F(0).
// - The Lode angle takes the deviatoric part of its argument: an f32 deviator is
//   traceless only to an ulp, and a trace error ε moves cos 3θ by ~ε (θ by
//   ~sqrt(ε) on the meridians). The CPU's acos has the same sensitivity, harmless
//   in f64 (the tests feed the CPU re-projected deviators).
// - The fractured-surface branch (still outside at D = 1) scales S by r(1)/σeff,
//   which is (σeff − 3GΔ)/σeff without its cancellation.
// - θb = atan((2/rtc − 1)/√3) and rtc·sin 60° come from the host (f64).
// - The plane-stress ε̇_zz solve is one fixed-count loop with a state machine
//   (`utss_update`), not the CPU's two loops with early returns.
// Measured on lavapipe (tests/gpu_strength.rs): stress within 2e-6 of |σ|, D within
// 5e-6, θ within 1.4e-7 rad of the f64 CPU over 4860 trial states.
//
// llvmpipe (lavapipe) ends every loop of an invocation once the invocation's loops
// have made 65535 iterations in all (LP_MAX_TGSI_LOOP_ITERATIONS in Mesa's gallivm,
// one counter per SIMD vector, so the other lanes of the vector stop with it). One
// plastic plane-stress update makes up to ~40 × 31 iterations (40 returns of 30
// bisection steps, plus the solve's own): fine for one step per invocation (the
// SPH pass), not for hundreds of steps in one invocation (strength_points.wgsl
// dispatches its paths in chunks). This limit, not a miscompile, is what gave wrong
// results for other lanes in a first port of the bracketed solve.

//
// How constitutive.wgsl calls it for material.model = "utss-damage"
// ------------------------------------------------------------------
// 1. Composition: src/gpu/shaders.rs prepends this file after the shared files
//    (PARAMS, KERNEL, TENSOR, CELLS) of the constitutive pass for utss-damage
//    scenes, with `const DAMAGE: bool = true;` in the Variant header (false, or no
//    damage code at all, for elastic scenes). Caution, measured in
//    tests/gpu_strength.rs: naga reports the buffers used inside
//    `if DAMAGE { ... }` as used even when DAMAGE is a false const, so the
//    reflection-derived layouts would demand them in elastic scenes. Compose the
//    damage bindings (step 2) and the call (step 3) only into DAMAGE variants (a
//    string-level variant, as the shared files are composed), or bind 4-byte
//    dummy buffers; either way an elastic scene pays nothing at run time.
// 2. Buffers (bound only when DAMAGE; f32 per particle):
//      damage:          array<f32>       read_write  D ∈ [0, 1]
//      plastic_strain:  array<f32>       read_write  εp (use a compensated pair,
//                                                     hi + lo, if εp is summed over
//                                                     ~1e5 steps: MODEL.md 13)
//      strength_factor: array<f32>       read        w (MODEL.md 10.1)
//      strengths:       array<Strength>  read        one per material, built on the
//                                                     host by `StrengthGpu::of_material(m, 1.0)`
//    and per particle `utss_scaled(strengths[material_of(i)], strength_factor[i])`
//    (σc and pT scale with w, as `particle_strength(m, w)` on the CPU; one f32
//    product, one rounding). A per-particle array<Strength> built by
//    `StrengthGpu::of_material(m, w_i)` in f64 is the alternative (48 B/particle).
// 3. In `main`, after the platen early return and the loads of l0..l2, mat, sa, sb
//    (tests/gpu_strength.rs validates exactly this snippet inside the pass):
//      if DAMAGE {
//          let st = utss_scaled(strengths[material_of(i)], strength_factor[i]);
//          let r = utss_update(PLANE_STRESS, PLANE_STRAIN, ROTATION,
//                              sa.w, sa.xyz, sb, damage[i], l0, l1, l2,
//                              mat.bulk, mat.shear, mat.lambda, S.dt, st);
//          if r.inelastic {
//              // Cutoff, return or plane-stress solve: the CPU keeps this state.
//              stress_a[i] = vec4<f32>(r.dev_d, r.mean);
//              stress_b[i] = vec4<f32>(r.dev_o, 0.0);
//              stress_lo_a[i] = vec4<f32>(0.0);
//              stress_lo_b[i] = vec4<f32>(0.0);
//              damage[i] = r.damage;
//              plastic_strain[i] += r.plastic;
//              return;
//          }
//      }
//      // Elastic: the existing compensated elastic update follows unchanged (its
//      // trial is utss_update's, to rounding), so elastic particles keep MODEL.md 13.
//    `utss_update` is `update_particle` of src/cpu/constitutive.rs: it recomputes
//    the elastic trial exactly as constitutive.wgsl does (strain rate with the
//    plane-strain / plane-stress ε̇_zz, σm += Δt K tr ε̇, S += Δt (2G dev ε̇ + ΩS − SΩ))
//    and, in plane stress with plastic flow, solves σ_zz(ε̇_zz) = 0 as the CPU's
//    `plane_stress_solve` (bracket, then Illinois regula falsi to |σ_zz| < 1e-6 σc;
//    UTSS_PLANE_STRESS_ITERATIONS = the CPU's PLANE_STRESS_ITERATIONS = 8).
// 4. The return alone (an SPH code with its own trial): `utss_return_map(st, K,
//    G, mean, dev_d, dev_o, D)`.

const UTSS_SIN60: f32 = 0.8660254037844386;
const UTSS_SQRT_2_3: f32 = 0.816496580927726;
const UTSS_SQRT3: f32 = 1.7320508075688772;
const UTSS_PI: f32 = 3.141592653589793;
const UTSS_THIRD_PI: f32 = 1.0471975511965976;
/// Bisection steps of the return: the bracket [0, (1 − D) εpf] shrinks to 2^-30 of
/// εpf, below f32 resolution (the CPU's f64 uses 50).
const UTSS_RETURN_ITERATIONS: u32 = 30u;
/// Bracket expansions of the plane-stress ε̇_zz solve (the CPU's
/// PLANE_STRESS_ITERATIONS); the regula falsi takes at most four times as many.
const UTSS_PLANE_STRESS_ITERATIONS: u32 = 8u;
/// Floor of the plastic strain to fracture (as `fracture_strain`).
const UTSS_MIN_FRACTURE_STRAIN: f32 = 1e-12;

/// Strength constants of one particle or material (Rust: `StrengthGpu`), derived on
/// the host in f64 from `physics::strength::Strength`.
struct Strength {
    /// σc, Pa (scales with the strength factor).
    sigma_c: f32,
    /// pT = σt / 3, Pa (scales with the strength factor).
    p_t: f32,
    /// UTSS weighting b ∈ [0, 1].
    b: f32,
    /// rt / rc.
    rtc: f32,
    /// rtc · sin 60°.
    rt_sin60: f32,
    /// θb = atan((2/rtc − 1)/√3), rad.
    theta_b: f32,
    /// Intact meridian A (1 − p*)^N.
    a: f32,
    n: f32,
    /// Fractured meridian B (−p*)^M.
    bf: f32,
    m: f32,
    /// Plastic strain to fracture D1 (1 − p*)^D2 (D1 times the crack band's l_c/dx).
    d1: f32,
    d2: f32,
    /// 1: material.damage_update = "explicit" (return at D_old, 3.79-3.80); 0: implicit.
    explicit_update: f32,
    /// 1/τc of the damage-rate limit ΔD ≤ Δt/τc, 1/s; 0: none.
    inv_rate_time: f32,
    /// Largest ΔD of one return: Δt/τc (set per step by `utss_for_step`), or 2
    /// (no limit: ΔD ≤ 1 anyway).
    damage_cap: f32,
    /// εtf of the tension softening (material.tensile_failure = "softening"); 0:
    /// the outright cutoff.
    tensile_fracture_strain: f32,
    /// 1: the damage-rate limit acts only on a trial state with a tensile major
    /// principal stress (DamageRateScope::Tension); 0: on every return.
    rate_tension_only: f32,
}

/// What the return did (Rust: `physics::strength::Returned`).
struct UtssReturned {
    mean: f32,
    dev_d: vec3<f32>,
    dev_o: vec3<f32>,
    damage: f32,
    /// Effective plastic strain increment Δεp.
    plastic: f32,
    /// The pressure cutoff failed the particle.
    failed: bool,
    /// The state is not the plain elastic trial: cutoff, return, or (utss_update)
    /// the plane-stress ε̇_zz solve changed it.
    inelastic: bool,
}

/// The smallest strength factor used: w = 0 (a Weibull draw at u = 0) would make
/// pT = 0 and p* = σm / pT infinite, so σc σD* = 0 · ∞ = NaN (MODEL.md 5.2). Twin of
/// `STRENGTH_FACTOR_MIN` in src/cpu/constitutive.rs (the reason is there).
const STRENGTH_FACTOR_MIN: f32 = 1e-6;

/// σc and pT scaled by a strength factor w (MODEL.md 10.1), w floored at
/// STRENGTH_FACTOR_MIN.
fn utss_scaled(s: Strength, w: f32) -> Strength {
    var r = s;
    let wf = max(w, STRENGTH_FACTOR_MIN);
    r.sigma_c = s.sigma_c * wf;
    r.p_t = s.p_t * wf;
    return r;
}

/// The constants for a step of length dt: the damage-rate cap ΔD ≤ dt/τc
/// (`Strength::for_step`), unchanged without the limit.
fn utss_for_step(s: Strength, dt: f32) -> Strength {
    var r = s;
    if s.inv_rate_time > 0.0 {
        r.damage_cap = dt * s.inv_rate_time;
    }
    return r;
}

/// J2 = S:S / 2.
fn utss_j2(d: vec3<f32>, o: vec3<f32>) -> f32 {
    return 0.5 * dot(d, d) + dot(o, o);
}

/// J3 = det S.
fn utss_j3(d: vec3<f32>, o: vec3<f32>) -> f32 {
    return d.x * (d.y * d.z - o.y * o.y) - o.x * (o.x * d.z - o.y * o.z)
        + o.z * (o.x * o.y - d.y * o.z);
}

/// ∏(λi − λj)² of a symmetric tensor as a sum of squares: det of the Gram matrix
/// of (I, S, S²) under A:B, by Cauchy-Binet over the rows (xx, yy, zz, √2 xy,
/// √2 yz, √2 zx) of the 6×3 matrix [I S S²]. No cancellation beyond the minors'
/// own (absolute error a few ulp of |S|³).
fn utss_discriminant(d: vec3<f32>, o: vec3<f32>) -> f32 {
    // S components and S² components, same order.
    let s = array<f32, 6>(d.x, d.y, d.z, o.x, o.y, o.z);
    let q = array<f32, 6>(
        d.x * d.x + o.x * o.x + o.z * o.z,
        o.x * o.x + d.y * d.y + o.y * o.y,
        o.z * o.z + o.y * o.y + d.z * d.z,
        d.x * o.x + o.x * d.y + o.z * o.y,
        o.x * o.z + d.y * o.y + o.y * d.z,
        o.z * d.x + o.y * o.x + d.z * o.z,
    );
    // Three diagonal rows: (Sj − Si)(Qk − Qi) − (Sk − Si)(Qj − Qi).
    let m0 = (s[1] - s[0]) * (q[2] - q[0]) - (s[2] - s[0]) * (q[1] - q[0]);
    var sum = m0 * m0;
    // Two diagonal rows i < j and one off-diagonal row k (weight 2):
    // (Sj − Si) Qk − (Qj − Qi) Sk.
    var two = 0.0;
    for (var i = 0u; i < 3u; i++) {
        for (var j = i + 1u; j < 3u; j++) {
            for (var k = 3u; k < 6u; k++) {
                let m = (s[j] - s[i]) * q[k] - (q[j] - q[i]) * s[k];
                two += m * m;
            }
        }
    }
    // One diagonal row and two off-diagonal rows k < l (weight 4): Sk Ql − Qk Sl.
    // The minor does not depend on which diagonal row (the first column is 1).
    var four = 0.0;
    for (var k = 3u; k < 6u; k++) {
        for (var l = k + 1u; l < 6u; l++) {
            let m = s[k] * q[l] - q[k] * s[l];
            four += m * m;
        }
    }
    return sum + 2.0 * two + 3.0 * 4.0 * four;
}

/// sin x for |x| ≤ ~1.1 (Taylor to x^13: error < 2e-12).
fn utss_sin(x: f32) -> f32 {
    let x2 = x * x;
    return x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0
        + x2 * (1.0 / 362880.0 + x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0)))))));
}

/// cos x for |x| ≤ ~1.1 (Taylor to x^14: error < 3e-11).
fn utss_cos(x: f32) -> f32 {
    let x2 = x * x;
    return 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0
        + x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0 + x2 * (-1.0 / 87178291200.0)))))));
}

/// atan t for 0 ≤ t ≤ 1: two half-angle reductions (t → t/(1 + sqrt(1 + t²)))
/// to t ≤ tan(π/16), then Taylor to t^11 (error < 1e-10).
fn utss_atan01(t: f32) -> f32 {
    var u = t / (1.0 + sqrt(1.0 + t * t));
    u = u / (1.0 + sqrt(1.0 + u * u));
    let u2 = u * u;
    let a = u * (1.0 + u2 * (-1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 * (-1.0 / 7.0 + u2 * (1.0 / 9.0
        + u2 * (-1.0 / 11.0 + u2 * (1.0 / 13.0)))))));
    return 4.0 * a;
}

/// atan2(y, x) ∈ [0, π] for y ≥ 0.
fn utss_atan2_upper(y: f32, x: f32) -> f32 {
    let ax = abs(x);
    var a = 0.0;
    if y <= ax {
        if ax > 0.0 {
            a = utss_atan01(y / ax);
        }
    } else {
        a = 0.5 * UTSS_PI - utss_atan01(ax / y);
    }
    if x < 0.0 {
        a = UTSS_PI - a;
    }
    return a;
}

/// Lode angle θ ∈ [0, π/3] (0 on the tensile meridian, π/3 on the compressive);
/// 0 for a zero (or non-finite) deviator. The CPU: acos((3√3/2) J3/J2^{3/2})/3 of
/// S/sqrt(J2); here S is scaled by its largest component first (no underflow or
/// overflow in f32), then by 1/sqrt(J2), and 3θ = atan2(sqrt(Δ)/2, cos 3θ).
fn utss_lode_angle(d: vec3<f32>, o: vec3<f32>) -> f32 {
    let big = max(max(max(abs(d.x), abs(d.y)), max(abs(d.z), abs(o.x))), max(abs(o.y), abs(o.z)));
    if !(big > 0.0) || big > 3.0e38 {
        return 0.0;
    }
    var u = d / big;
    var v = o / big;
    // The deviatoric part: an f32 deviator is traceless only to an ulp, and cos 3θ
    // of a trace error ε moves by ~ε, which near the meridians is θ ~ sqrt(ε).
    u -= vec3<f32>((u.x + u.y + u.z) / 3.0);
    let k = inverseSqrt(utss_j2(u, v));
    u *= k;
    v *= k;
    let c = clamp(1.5 * UTSS_SQRT3 * utss_j3(u, v), -1.0, 1.0);
    // J2(u, v) = 1: 1 − c² = Δ / (4 J2³).
    let s = 0.5 * sqrt(max(utss_discriminant(u, v), 0.0));
    return utss_atan2_upper(s, c) / 3.0;
}

/// r(θ)/rc of the UTSS shape (3.49-3.52) with rt = rtc rc.
fn utss_shape(st: Strength, theta: f32) -> f32 {
    let rest = UTSS_THIRD_PI - theta;
    let inner = st.rt_sin60 / (st.rtc * utss_sin(theta) + utss_sin(rest));
    var outer = 0.0;
    if theta <= st.theta_b {
        outer = st.rtc / utss_cos(theta);
    } else {
        outer = 1.0 / utss_cos(rest);
    }
    return (1.0 - st.b) * inner + st.b * outer;
}

/// x^y for x > 0 (0 for x ≤ 0).
fn utss_pow(x: f32, y: f32) -> f32 {
    if x <= 0.0 {
        return 0.0;
    }
    return pow(x, y);
}

/// Normalised intact and fractured strengths σi*, σf* at p* (3.55-3.56).
fn utss_meridians(st: Strength, p_star: f32) -> vec2<f32> {
    var intact = 0.0;
    if p_star < 1.0 {
        intact = st.a * utss_pow(1.0 - p_star, st.n);
    }
    var fractured = 0.0;
    if p_star < 0.0 {
        fractured = st.bf * utss_pow(-p_star, st.m);
    }
    return vec2<f32>(intact, fractured);
}

/// Compressive-meridian radius rc = sqrt(2/3) σc σD*(σm, D), Pa.
fn utss_rc(st: Strength, mean: f32, damage: f32) -> f32 {
    let f = utss_meridians(st, mean / st.p_t);
    return UTSS_SQRT_2_3 * st.sigma_c * (f.x - damage * (f.x - f.y));
}

/// Deviatoric radius of the surface r(σm, θ, D), Pa.
fn utss_radius(st: Strength, mean: f32, theta: f32, damage: f32) -> f32 {
    return utss_rc(st, mean, damage) * utss_shape(st, theta);
}

/// Plastic strain to fracture εpf = D1 (1 − p*)^D2, floored at 1e-12.
fn utss_fracture_strain(st: Strength, mean: f32) -> f32 {
    let p = mean / st.p_t;
    return max(st.d1 * utss_pow(max(1.0 - p, 0.0), st.d2), UTSS_MIN_FRACTURE_STRAIN);
}

/// A trial mean stress beyond the hydrostatic tensile limit pT (1 − D)
/// (`Strength::tension_return`): (σm, D, 1) after the step, or z = 0 where the
/// particle fails outright (the cutoff; with tension softening, Bažant & Oh
/// 1983's crack band on the limit, where the limit still falls short at D = 1).
/// Softening: Δεv = (σm_tr − pT (1 − D_old)) / (K − pT/εtf), D = D_old + Δεv/εtf,
/// σm = pT (1 − D), D at most D_end = min(D_old + ΔDmax, 1).
fn utss_tension_return(st: Strength, bulk: f32, mean: f32, damage: f32) -> vec3<f32> {
    let eps_t = st.tensile_fracture_strain;
    if !(eps_t > 0.0) {
        return vec3<f32>(0.0, 1.0, 0.0);
    }
    let excess = mean - st.p_t * (1.0 - damage);
    var d_end = 1.0;
    if st.damage_cap < 1.0 - damage {
        d_end = damage + st.damage_cap;
    }
    // The excess left at D_end (linear in Δεv).
    if excess - bulk * (d_end - damage) * eps_t + st.p_t * (d_end - damage) > 0.0 {
        if d_end < 1.0 {
            return vec3<f32>(st.p_t * (1.0 - d_end), d_end, 1.0);
        }
        return vec3<f32>(0.0, 1.0, 0.0);
    }
    let d = min(damage + excess / (bulk - st.p_t / eps_t) / eps_t, d_end);
    return vec3<f32>(st.p_t * (1.0 - d), d, 1.0);
}

/// Pressure cutoff and radial return of an elastic trial state (MODEL.md 5.3-5.5),
/// `Strength::return_map` of the CPU with its bisection (bulk K: the tension
/// softening's K Δεv).
fn utss_return_map(st_in: Strength, bulk: f32, shear: f32, mean_in: f32, dev_d: vec3<f32>, dev_o: vec3<f32>, damage_in: f32) -> UtssReturned {
    var st = st_in;
    var mean = mean_in;
    var damage = damage_in;
    var softened = false;
    if mean > st.p_t * (1.0 - damage) {
        let t = utss_tension_return(st, bulk, mean, damage);
        if t.z == 0.0 {
            // Tensile failure: D = 1, σm = 0, S = 0.
            return UtssReturned(0.0, vec3<f32>(0.0), vec3<f32>(0.0), 1.0, 0.0, true, true);
        }
        // Tension softening: the shear return starts from the limit, with what
        // is left of the damage-rate cap.
        st.damage_cap = st.damage_cap - (t.y - damage);
        mean = t.x;
        damage = t.y;
        softened = true;
    }
    var r = UtssReturned(mean, dev_d, dev_o, damage, 0.0, false, softened);
    // σeff = sqrt(3 J2), scaled so that J2 neither underflows nor overflows.
    let big = max(max(max(abs(dev_d.x), abs(dev_d.y)), max(abs(dev_d.z), abs(dev_o.x))), max(abs(dev_o.y), abs(dev_o.z)));
    if !(big > 0.0) {
        return r;
    }
    let sigma_eff = big * sqrt(3.0 * utss_j2(dev_d / big, dev_o / big));
    let theta = utss_lode_angle(dev_d, dev_o);
    // The rate limit's scope: none on an all-compressive trial state, σ1 =
    // σm + (2/3) σeff cos θ ≤ 0 (physics::strength::major_principal).
    if st.rate_tension_only > 0.5 && mean + 2.0 / 3.0 * sigma_eff * cos(theta) <= 0.0 {
        st.damage_cap = 2.0;
    }
    let shape = utss_shape(st, theta);
    let merid = utss_meridians(st, mean / st.p_t);
    // sqrt(3/2) rc(D) r/rc = σc (r/rc) σD*: the radius in σeff units.
    let k = st.sigma_c * shape;
    let d_old = min(damage, 1.0);
    let radius_old = k * (merid.x - d_old * (merid.x - merid.y));
    if sigma_eff <= radius_old {
        // sqrt(2/3) σeff ≤ rc(D) r/rc: inside or on the surface.
        return r;
    }
    let eps_f = utss_fracture_strain(st, mean);
    let g3 = 3.0 * shear;
    // The damage a return may reach: 1, or D_old + Δt/τc under the rate limit.
    let capped = st.damage_cap < 1.0 - damage;
    var d_end = 1.0;
    if capped {
        d_end = damage + st.damage_cap;
    }
    var delta = 0.0;
    var scale = 0.0;
    if st.explicit_update > 0.5 {
        // The thesis' return at D_old (3.79-3.80), then D += Δεp/εpf.
        delta = (sigma_eff - radius_old) / g3;
        scale = max(radius_old / sigma_eff, 0.0);
    } else {
        // F(Δ) = σeff − 3GΔ − σc (r/rc) σD*(D_old + Δ/εpf)
        //      = F(0) − 3GΔ + σc (r/rc) (σi* − σf*) (min(D_old + Δ/εpf, 1) − D_old).
        let f0 = sigma_eff - radius_old;
        let soft = k * (merid.x - merid.y);
        var d_full = (1.0 - damage) * eps_f;
        if capped {
            d_full = st.damage_cap * eps_f;
        }
        let f_full = f0 - g3 * d_full + soft * (min(damage + d_full / eps_f, 1.0) - d_old);
        if f_full > 0.0 {
            // Still outside at D_end: onto that surface, linear in Δ.
            // σD*(1) as the CPU forms it: σi* − 1 (σi* − σf*).
            let radius_full = k * (merid.x - d_end * (merid.x - merid.y));
            delta = (sigma_eff - radius_full) / g3;
            // = (σeff − 3GΔ)/σeff without the cancellation.
            scale = max(radius_full / sigma_eff, 0.0);
        } else {
            var lo = 0.0;
            var hi = d_full;
            for (var it = 0u; it < UTSS_RETURN_ITERATIONS; it++) {
                let mid = 0.5 * (lo + hi);
                let f = f0 - g3 * mid + soft * (min(damage + mid / eps_f, 1.0) - d_old);
                if f > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            delta = 0.5 * (lo + hi);
            scale = max((sigma_eff - g3 * delta) / sigma_eff, 0.0);
        }
    }
    r.dev_d = dev_d * scale;
    r.dev_o = dev_o * scale;
    r.damage = min(damage + delta / eps_f, d_end);
    r.plastic = delta;
    r.inelastic = true;
    return r;
}

/// Elastic trial of one step (`elastic_step` with `strain_rate`'s ε̇ given; the
/// formulas of constitutive.wgsl): returns (σm, S) after Δt.
struct UtssTrial {
    mean: f32,
    dev_d: vec3<f32>,
    dev_o: vec3<f32>,
}

fn utss_elastic_trial(mean: f32, dev_d: vec3<f32>, dev_o: vec3<f32>, dd: vec3<f32>, doff: vec3<f32>,
    l0: vec3<f32>, l1: vec3<f32>, l2: vec3<f32>, bulk: f32, shear: f32, dt: f32, rotation: bool) -> UtssTrial {
    let tr = dd.x + dd.y + dd.z;
    let g2 = 2.0 * shear;
    var rd = g2 * (dd - vec3<f32>(tr / 3.0));
    var ro = g2 * doff;
    if rotation {
        // Ω S − S Ω with Ω = (L − Lᵀ)/2, written out for the symmetric S.
        let wxy = 0.5 * (l0.y - l1.x);
        let wyz = 0.5 * (l1.z - l2.y);
        let wzx = 0.5 * (l2.x - l0.z);
        // Rows of Ω and S.
        let o0 = vec3<f32>(0.0, wxy, -wzx);
        let o1 = vec3<f32>(-wxy, 0.0, wyz);
        let o2 = vec3<f32>(wzx, -wyz, 0.0);
        let s0 = vec3<f32>(dev_d.x, dev_o.x, dev_o.z);
        let s1 = vec3<f32>(dev_o.x, dev_d.y, dev_o.y);
        let s2 = vec3<f32>(dev_o.z, dev_o.y, dev_d.z);
        // (Ω S)_ab = Ω_a · S col b = Ω_a · S_b (S symmetric); (S Ω)_ab = S_a · Ω col b.
        let oc0 = vec3<f32>(o0.x, o1.x, o2.x);
        let oc1 = vec3<f32>(o0.y, o1.y, o2.y);
        let oc2 = vec3<f32>(o0.z, o1.z, o2.z);
        rd += vec3<f32>(dot(o0, s0) - dot(s0, oc0), dot(o1, s1) - dot(s1, oc1), dot(o2, s2) - dot(s2, oc2));
        ro += vec3<f32>(dot(o0, s1) - dot(s0, oc1), dot(o1, s2) - dot(s1, oc2), dot(o2, s0) - dot(s2, oc0));
    }
    return UtssTrial(mean + dt * bulk * tr, dev_d + dt * rd, dev_o + dt * ro);
}

/// Phases of the plane-stress ε̇_zz solve in `utss_update` (its state machine).
/// Bracketing: steps of the elastic slope from the predictor, doubling.
const UTSS_PS_BRACKET: u32 = 0u;
/// Illinois regula falsi inside the bracket.
const UTSS_PS_FALSI: u32 = 1u;
/// Converged, or the regula falsi's steps spent: keep its last iterate.
const UTSS_PS_DONE: u32 = 2u;
/// No sign change within the bracket expansions (or the predictor already has
/// |σ_zz| < tol): keep the elastic-predictor state.
const UTSS_PS_NONE: u32 = 3u;

/// `t` if `c`, else `f`, field by field (`select` takes no structs).
fn utss_pick(f: UtssReturned, t: UtssReturned, c: bool) -> UtssReturned {
    return UtssReturned(select(f.mean, t.mean, c), select(f.dev_d, t.dev_d, c),
        select(f.dev_o, t.dev_o, c), select(f.damage, t.damage, c),
        select(f.plastic, t.plastic, c), select(f.failed, t.failed, c),
        select(f.inelastic, t.inelastic, c));
}

/// One particle's update (`update_particle` of src/cpu/constitutive.rs): strain
/// rate from L (plane strain ε̇_zz = 0; plane stress ε̇_zz that keeps σ_zz = 0
/// elastically), elastic trial, cutoff and return (MODEL.md 4, 5).
///
/// Plane stress with plastic flow: σ_zz(ε̇_zz) = 0 is solved as the CPU's
/// `plane_stress_solve` does (MODEL.md 4). σ_zz(x) is the returned σm + S_zz, or
/// for a trial beyond the tensile cutoff the trial's (a failed state's σ_zz is
/// zero trivially and is never taken for a root). From the predictor x0, g0:
/// bracket the root by steps of the elastic slope, x = a + s with s = −g0/((λ+2G)Δt)
/// doubling, moving a along while the sign does not change, at most
/// UTSS_PLANE_STRESS_ITERATIONS (8) evaluations, else keep the predictor state;
/// then at most 4 × 8 Illinois regula-falsi steps to |σ_zz| < 1e-6 σc, keeping the
/// last iterate. The same steps, comparisons and tolerance as the CPU's, in f32:
/// tol = 1e-6 σc (157 Pa for granite at w = 1; it scales with w as the stresses
/// do) is ~10 f32 ulp of σc (16 Pa) and ~40 of σm and S_zz at uniaxial failure
/// (~σc/3, ulp 4 Pa), above the few-ulp rounding noise of σm + S_zz, so it is kept
/// as is. Where it is not (|σ| ≳ 1 GPa, ulp 64 Pa: over six times σc) the regula
/// falsi may end on its last iterate after 32 steps, as the CPU's does when it
/// does not converge, with σ_zz zero to f32 resolution.
///
/// Structure: one loop of a fixed trip count (8 + 32 evaluations) whose body is a
/// state machine (`phase`: UTSS_PS_BRACKET, UTSS_PS_FALSI, UTSS_PS_DONE,
/// UTSS_PS_NONE) with all state in locals updated by `select`, no `break`,
/// `continue` or `return` inside it, and one call site of `utss_elastic_trial`
/// and `utss_return_map`: uniform control flow for the lanes of a vector, whatever
/// phase each is in. (An earlier port with the CPU's loops gave wrong results for
/// other lanes on llvmpipe; the cause was llvmpipe's loop-iteration limit, see the
/// file's head, not the structure, but the flat form is kept.) After the solve has
/// finished the remaining evaluations are discarded; only plastic plane-stress
/// particles pay them, and on lavapipe a plane-stress damage run steps as fast as
/// the same scene in plane strain (1.03e5 particle-steps/s both, Weibull m = 3 UCS
/// at dx = 1 mm).
fn utss_update(plane_stress: bool, plane_strain: bool, rotation: bool,
    mean: f32, dev_d: vec3<f32>, dev_o: vec3<f32>, damage: f32,
    l0: vec3<f32>, l1: vec3<f32>, l2: vec3<f32>,
    bulk: f32, shear: f32, lambda: f32, dt: f32, st_in: Strength) -> UtssReturned {
    let st = utss_for_step(st_in, dt);
    var dd = vec3<f32>(l0.x, l1.y, l2.z);
    let doff = vec3<f32>(0.5 * (l0.y + l1.x), 0.5 * (l1.z + l2.y), 0.5 * (l2.x + l0.z));
    if plane_strain {
        dd.z = 0.0;
    }
    if plane_stress {
        let sigma_zz = mean + dev_d.z;
        dd.z = -(lambda * (dd.x + dd.y) + sigma_zz / dt) / (lambda + 2.0 * shear);
    }
    let t = utss_elastic_trial(mean, dev_d, dev_o, dd, doff, l0, l1, l2, bulk, shear, dt, rotation);
    var r = utss_return_map(st, bulk, shear, t.mean, t.dev_d, t.dev_o, damage);
    // Plastic flow or tension softening (the state left the elastic trial
    // without failing): solve for σ_zz = 0.
    if plane_stress && (r.plastic > 0.0 || (r.damage > damage && !r.failed)) {
        let tol = 1e-6 * st.sigma_c;
        // The predictor was not cut (its Δεp > 0): σ_zz is the returned one.
        let g0 = r.mean + r.dev_d.z;
        var phase = select(UTSS_PS_BRACKET, UTSS_PS_NONE, abs(g0) < tol);
        // Bracket [a, b] with σ_zz values ga, gb (Illinois halves them).
        var a = dd.z;
        var ga = g0;
        var b = dd.z;
        var gb = g0;
        var step = -g0 / ((lambda + 2.0 * shear) * dt);
        // Bracket expansions (same-side evaluations: the CPU's k); regula-falsi
        // steps made; the side the last regula-falsi step moved (1: b, −1: a,
        // 0: none yet).
        var expansions = 0u;
        var falsi_steps = 0u;
        var side = 0i;
        var best = r;
        for (var it = 0u; it < UTSS_PLANE_STRESS_ITERATIONS * 5u; it++) {
            let bracketing = phase == UTSS_PS_BRACKET;
            let falsi = phase == UTSS_PS_FALSI;
            let live = bracketing || falsi;
            // This iteration's ε̇_zz (inactive: any finite value, discarded).
            let x = select(select(a, (a * gb - b * ga) / (gb - ga), falsi), a + step, bracketing);
            var dx = dd;
            dx.z = x;
            let tx = utss_elastic_trial(mean, dev_d, dev_o, dx, doff, l0, l1, l2, bulk, shear, dt, rotation);
            let rx = utss_return_map(st, bulk, shear, tx.mean, tx.dev_d, tx.dev_o, damage);
            let gx = select(rx.mean + rx.dev_d.z, tx.mean + tx.dev_d.z, rx.failed);
            let conv = abs(gx) < tol;
            // Bracketing: the sign changed against a's; regula falsi: x is on b's side.
            let flip = (gx < 0.0) != (ga < 0.0);
            let same_b = (gx < 0.0) == (gb < 0.0);
            // The CPU keeps the root found while bracketing and every regula-falsi
            // iterate (the last one is returned).
            best = utss_pick(best, rx, live);
            // Bracketing, no sign change yet: a moves to x, the step doubles.
            let extend = bracketing && !conv && !flip;
            // Bracketing, sign change: b = x, then the regula falsi.
            let found = bracketing && !conv && flip;
            // Regula falsi, not converged: x replaces b (same side) or a.
            let move_b = falsi && !conv && same_b;
            let move_a = falsi && !conv && !same_b;
            let expansions_next = expansions + select(0u, 1u, extend);
            let falsi_next = falsi_steps + select(0u, 1u, falsi);
            // Illinois: halve the value at the end that stayed twice in a row.
            let ga_next = select(select(ga, 0.5 * ga, move_b && side == 1i), gx, extend || move_a);
            let gb_next = select(select(gb, 0.5 * gb, move_a && side == -1i), gx, found || move_b);
            a = select(a, x, extend || move_a);
            b = select(b, x, found || move_b);
            ga = ga_next;
            gb = gb_next;
            side = select(select(side, -1i, move_a), 1i, move_b);
            step = select(step, 2.0 * step, extend);
            expansions = expansions_next;
            falsi_steps = falsi_next;
            // Next phase.
            var next = phase;
            next = select(next, UTSS_PS_DONE, live && conv);
            next = select(next, UTSS_PS_FALSI, found);
            next = select(next, UTSS_PS_NONE, extend && expansions_next >= UTSS_PLANE_STRESS_ITERATIONS);
            next = select(next, UTSS_PS_DONE,
                falsi && !conv && falsi_next >= 4u * UTSS_PLANE_STRESS_ITERATIONS);
            phase = next;
        }
        // UTSS_PS_NONE: the predictor's return (already in r), as the CPU's
        // `unwrap_or(r)`. Either way the state is not the plain elastic trial.
        r = utss_pick(best, r, phase == UTSS_PS_NONE);
        r.inelastic = true;
    }
    return r;
}
