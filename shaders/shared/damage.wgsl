// Per-particle damage state of material.model = "utss-damage" (MODEL.md 5), composed
// by src/gpu/shaders.rs only into the constitutive and diagnostics passes of
// utss-damage variants, after shaders/shared/strength.wgsl (elastic variants get a
// stub of `damage_of` and `strength_update` instead, so they bind none of these
// buffers: naga counts buffers used in a const-false branch as used).
// CPU twin: src/cpu/constitutive.rs (`constitutive`, `update_particle`).

/// D ∈ [0, 1].
@group(0) @binding(40) var<storage, read_write> damage: array<f32>;
/// εp as a compensated pair (hi, lo) (MODEL.md 13).
@group(0) @binding(41) var<storage, read_write> plastic_strain: array<vec2<f32>>;
/// Strength factor w (MODEL.md 10.1).
@group(0) @binding(42) var<storage, read> strength_factor: array<f32>;
/// One per material, `StrengthGpu::of_material(m, 1.0)`.
@group(0) @binding(43) var<storage, read> strengths: array<Strength>;

const DAMAGE_MODEL: bool = true;

fn damage_of(i: u32) -> f32 {
    return damage[i];
}

/// The strength model's update of particle i (strength.wgsl's doc, step 3); true
/// when it wrote an inelastic state (the caller then returns), false when the
/// elastic update follows. Prescribed particles (loaded arcs) stay elastic, as
/// on the CPU.
fn strength_update(i: u32, l0: vec3<f32>, l1: vec3<f32>, l2: vec3<f32>, mat: Material,
                   sa: vec4<f32>, sb: vec3<f32>) -> bool {
    if group_of(i) != GROUP_SPECIMEN {
        return false;
    }
    let st = utss_scaled(strengths[material_of(i)], strength_factor[i]);
    let r = utss_update(PLANE_STRESS, PLANE_STRAIN, ROTATION,
                        sa.w, sa.xyz, sb, damage[i], l0, l1, l2,
                        mat.bulk, mat.shear, mat.lambda, S.dt, st);
    if !r.inelastic {
        return false;
    }
    // Cutoff, return or plane-stress ε̇_zz solve: the CPU keeps this state.
    stress_a[i] = vec4<f32>(r.dev_d, r.mean);
    stress_b[i] = vec4<f32>(r.dev_o, 0.0);
    stress_lo_a[i] = vec4<f32>(0.0);
    stress_lo_b[i] = vec4<f32>(0.0);
    damage[i] = r.damage;
    // Compensated εp += Δεp.
    let ep = plastic_strain[i];
    let y = r.plastic + ep.y;
    let t = ep.x + y;
    plastic_strain[i] = vec2<f32>(t, y - (t - ep.x * P.one));
    return true;
}
