// Reductions for the history (MODEL.md 9) and the time step (MODEL.md 7); CPU
// twin src/cpu/diagnostics.rs::reduce. Forces and boundary power over the Top and
// Bottom groups; energies, momentum, pressure and counts over material particles
// (the specimen, loaded arcs included; platen particles are boundary only).
// S.boundary_speed and S.confinement are those of the last step. Each workgroup reduces its particles into
// one `Partial` (5 vec4); the host adds the partials in f64.
//   [0] Σ_top m a (xyz), boundary power      [1] Σ_bottom m a (xyz), kinetic energy
//   [2] momentum Σ m v (xyz), Σ m e          [3] strain energy, Σ V, Σ −V σm, max (c + |v|)/h
//   (Σ V and Σ −V σm over the particles in output.pressure_region only:
//   in_pressure_region, shared/params.wgsl)
//   [4] damaged (D > 0), failed (D >= 1), 0, 0 (elastic model: D stays 0)

@group(0) @binding(19) var<storage, read_write> partials: array<vec4<f32>>;

const NQ: u32 = 5u;
var<workgroup> red: array<vec4<f32>, WG * NQ>;

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>,
        @builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    let i = linear_id(gid, nwg);
    var q: array<vec4<f32>, 5>;
    for (var k = 0u; k < NQ; k++) {
        q[k] = vec4<f32>(0.0);
    }
    if i < P.n {
        let m = x0m[i].w;
        let v = vel[i].xyz;
        let mat = material_at(i);
        let speed = length(v);
        q[3].w = (mat.sound_speed + speed) * P.inv_h;
        let g = group_of(i);
        var material = true;
        if g == GROUP_TOP || g == GROUP_BOTTOM {
            // Boundary power: axial constraint force times the prescribed speed.
            let a = acc[i].xyz;
            let wall = select(S.boundary_speed, -S.boundary_speed, g == GROUP_TOP);
            let power = -m * a[LOAD_AXIS] * wall;
            if g == GROUP_TOP {
                q[0] = vec4<f32>(m * a, power);
            } else {
                q[1] = vec4<f32>(m * a, 0.0);
                q[0].w = power;
            }
            // Platen particles are boundary only; loaded arcs are material.
            material = !PLATENS;
        }
        if material {
            q[2] = vec4<f32>(m * v, 0.0);
            let vol = m / rho_of(i);
            q[1].w = 0.5 * m * dot(v, v);
            if ENERGY {
                q[2].w = m * energy[i];
            }
            let sa = stress_a[i];
            let sb = stress_b[i].xyz;
            let ss = dot(sa.xyz, sa.xyz) + 2.0 * dot(sb, sb);
            q[3].x = vol * (sa.w * sa.w * mat.inv_2bulk + ss * mat.inv_4shear);
            if in_pressure_region(i) {
                q[3].y = vol;
                q[3].z = -vol * sa.w;
            }
            // Damaged (D > 0) and failed (D >= 1); elastic scenes: D = 0 (stub).
            let d = damage_of(i);
            q[4] = vec4<f32>(select(0.0, 1.0, d > 0.0), select(0.0, 1.0, d >= 1.0), 0.0, 0.0);
            if CONFINED {
                q[0].w += -S.confinement * dot(surface[i].xyz, v);
            }
        }
    }
    for (var k = 0u; k < NQ; k++) {
        red[lid * NQ + k] = q[k];
    }
    workgroupBarrier();
    for (var off = WG / 2u; off > 0u; off = off / 2u) {
        if lid < off {
            for (var k = 0u; k < 3u; k++) {
                red[lid * NQ + k] += red[(lid + off) * NQ + k];
            }
            let a = red[lid * NQ + 3u];
            let b = red[(lid + off) * NQ + 3u];
            red[lid * NQ + 3u] = vec4<f32>(a.xyz + b.xyz, max(a.w, b.w));
            red[lid * NQ + 4u] += red[(lid + off) * NQ + 4u];
        }
        workgroupBarrier();
    }
    if lid == 0u {
        let w = wid.x + wid.y * nwg.x;
        for (var k = 0u; k < NQ; k++) {
            partials[w * NQ + k] = red[k];
        }
    }
}
