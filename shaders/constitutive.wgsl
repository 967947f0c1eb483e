// Per-particle elastic update (thesis 3.69-3.71; MODEL.md 4); CPU twins
// src/cpu/constitutive.rs and src/physics/elastic.rs (elastic model; platen
// particles are skipped in PLATENS scenes; utss-damage: `strength_update` of
// shaders/shared/damage.wgsl first, prescribed particles stay elastic):
//   ε̇ = sym L; plane strain ε̇_zz = 0; plane stress
//   ε̇_zz = −(λ (ε̇_xx + ε̇_yy) + σ_zz/Δt)/(λ + 2G);
//   σm += Δt K tr ε̇;  S += Δt (2G (ε̇ − tr ε̇/3 I) + Ω S − S Ω),  Ω = (L − Lᵀ)/2.

// A function of the particle alone (reads and writes index i only), so that
// update.wgsl runs it in one dispatch with integrate_state (and the guard).
fn constitutive_at(i: u32) {
    if PLATENS && group_of(i) != GROUP_SPECIMEN {
        // Platen stress is set by boundary_stress.
        return;
    }
    let l0 = lgrad[3u * i].xyz;
    let l1 = lgrad[3u * i + 1u].xyz;
    let l2 = lgrad[3u * i + 2u].xyz;
    let mat = material_at(i);
    let sa = stress_a[i];
    let sb = stress_b[i].xyz;
    let dt = S.dt;
    // utss-damage variants: the strength model (shaders/shared/damage.wgsl); the
    // elastic update below is for elastic particles (elastic scenes: a stub).
    if DAMAGE_MODEL && strength_update(i, l0, l1, l2, mat, sa, sb) {
        return;
    }
    // Strain rate (xx, yy, zz) and (xy, yz, zx).
    var dd = vec3<f32>(l0.x, l1.y, l2.z);
    let doff = vec3<f32>(0.5 * (l0.y + l1.x), 0.5 * (l1.z + l2.y), 0.5 * (l2.x + l0.z));
    if PLANE_STRAIN {
        dd.z = 0.0;
    }
    if PLANE_STRESS {
        let sigma_zz = sa.w + sa.z;
        dd.z = -(mat.lambda * (dd.x + dd.y) + sigma_zz / dt) / (mat.lambda + 2.0 * mat.shear);
    }
    let tr = dd.x + dd.y + dd.z;
    let g2 = 2.0 * mat.shear;
    var rd = g2 * (dd - vec3<f32>(tr / 3.0));
    var ro = g2 * doff;
    if ROTATION {
        // Ω S − S Ω with Ω = (L − Lᵀ)/2.
        let wxy = 0.5 * (l0.y - l1.x);
        let wyz = 0.5 * (l1.z - l2.y);
        let wzx = 0.5 * (l2.x - l0.z);
        let om = Rows(vec3<f32>(0.0, wxy, -wzx), vec3<f32>(-wxy, 0.0, wyz), vec3<f32>(wzx, -wyz, 0.0));
        let sm = Rows(
            vec3<f32>(sa.x, sb.x, sb.z),
            vec3<f32>(sb.x, sa.y, sb.y),
            vec3<f32>(sb.z, sb.y, sa.z),
        );
        let os = rows_mul(om, sm);
        let so = rows_mul(sm, om);
        rd += vec3<f32>(os.r0.x - so.r0.x, os.r1.y - so.r1.y, os.r2.z - so.r2.z);
        ro += vec3<f32>(os.r0.y - so.r0.y, os.r1.z - so.r1.z, os.r2.x - so.r2.x);
    }
    // Compensated accumulation (MODEL.md 13): at 0.1 /s a step adds ~0.1 Pa,
    // below half an f32 ulp of any stress above ~2.5 MPa.
    let ca = compensated_add(sa, stress_lo_a[i], vec4<f32>(dt * rd, dt * mat.bulk * tr));
    let cb = compensated_add(vec4<f32>(sb, 0.0), stress_lo_b[i], vec4<f32>(dt * ro, 0.0));
    stress_a[i] = ca.hi;
    stress_lo_a[i] = ca.lo;
    stress_b[i] = cb.hi;
    stress_lo_b[i] = cb.lo;
}
