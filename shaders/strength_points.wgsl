// Test entry points of the UTSS model (shaders/shared/strength.wgsl) on arrays of
// homogeneous stress points; host side and CPU comparison: src/gpu/strength_points.rs
// and tests/gpu_strength.rs. Composed as strength.wgsl + this file (no header).
//   return_points: the pressure cutoff and return of each trial state
//                  (`Strength::return_map`);
//   path_points:   steps `first .. first + count` (of `steps`) of
//                  `update_particle` under a constant velocity gradient (elastic
//                  trial + return, plane-stress ε̇_zz solve), every step's state
//                  written out; step `first` starts from the state written by step
//                  `first − 1` (or the point's, at 0). The host dispatches a path in
//                  chunks: llvmpipe ends every loop of an invocation once the
//                  invocation's loops have made 65535 iterations in all
//                  (LP_MAX_TGSI_LOOP_ITERATIONS, one counter per SIMD vector, so the
//                  other lanes of the vector stop too), and a plastic plane-stress
//                  step costs up to ~2000 (40 returns of 30 bisection steps).

const POINTS_WG: u32 = 64u;

/// Rust: `PointsSetup`.
struct PointsSetup {
    n: u32,
    /// Steps of a path (the out stride).
    steps: u32,
    /// path_points: the first step of this dispatch and how many it runs.
    first: u32,
    count: u32,
}

/// Rust: `PointGpu`. a = (Sxx, Syy, Szz, σm), b = (Sxy, Syz, Szx, D),
/// c = (G, K, λ, Δt), l0..l2 = rows of the velocity gradient (w unused),
/// flags = (plane stress, plane strain, rotation, 0).
struct PointGpu {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
    l0: vec4<f32>,
    l1: vec4<f32>,
    l2: vec4<f32>,
    flags: vec4<u32>,
}

/// Rust: `PointOut`. a = (Sxx, Syy, Szz, σm), b = (Sxy, Syz, Szx, D),
/// c = (Δεp, failed, θ of the trial, 0).
struct PointOut {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
}

@group(0) @binding(0) var<uniform> setup: PointsSetup;
@group(0) @binding(1) var<storage, read> points: array<PointGpu>;
@group(0) @binding(2) var<storage, read> strengths: array<Strength>;
@group(0) @binding(3) var<storage, read_write> out: array<PointOut>;

fn point_out(r: UtssReturned, theta: f32) -> PointOut {
    return PointOut(
        vec4<f32>(r.dev_d, r.mean),
        vec4<f32>(r.dev_o, r.damage),
        vec4<f32>(r.plastic, select(0.0, 1.0, r.failed), theta, 0.0),
    );
}

@compute @workgroup_size(POINTS_WG)
fn return_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= setup.n {
        return;
    }
    let p = points[i];
    let r = utss_return_map(strengths[i], p.c.y, p.c.x, p.a.w, p.a.xyz, p.b.xyz, p.b.w);
    out[i] = point_out(r, utss_lode_angle(p.a.xyz, p.b.xyz));
}

@compute @workgroup_size(POINTS_WG)
fn path_points(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= setup.n {
        return;
    }
    let p = points[i];
    let st = strengths[i];
    var mean = p.a.w;
    var dev_d = p.a.xyz;
    var dev_o = p.b.xyz;
    var damage = p.b.w;
    if setup.first > 0u {
        let o = out[i * setup.steps + setup.first - 1u];
        mean = o.a.w;
        dev_d = o.a.xyz;
        dev_o = o.b.xyz;
        damage = o.b.w;
    }
    let end = min(setup.first + setup.count, setup.steps);
    for (var k = setup.first; k < end; k++) {
        let r = utss_update(p.flags.x != 0u, p.flags.y != 0u, p.flags.z != 0u,
            mean, dev_d, dev_o, damage, p.l0.xyz, p.l1.xyz, p.l2.xyz,
            p.c.y, p.c.x, p.c.z, p.c.w, st);
        out[i * setup.steps + k] = point_out(r, utss_lode_angle(r.dev_d, r.dev_o));
        mean = r.mean;
        dev_d = r.dev_d;
        dev_o = r.dev_o;
        damage = r.damage;
    }
}
