// Leap-frog drift (MODEL.md 7); CPU twin src/cpu/integrate_state.rs:
// u^{n+1} = u^n + Δt v^{n+½} (position as x0 + u, compensated; MODEL.md 13),
// δρ^{n+1} = δρ^n + Δt ρ̇, e^{n+1} = e^n + Δt ė. Platen particles (PLATENS) move
// with the prescribed speed along the load axis (their v there is the ghost
// velocity) and keep their density.

// A function of the particle alone (reads and writes index i only; update.wgsl).
fn integrate_state_at(i: u32) {
    let u = disp[i];
    if SMOOTH {
        disp_old[i] = u;
    }
    let g = group_of(i);
    let platen = PLATENS && g != GROUP_SPECIMEN;
    var v = vel[i].xyz;
    if platen {
        v[LOAD_AXIS] = select(S.boundary_speed, -S.boundary_speed, g == GROUP_TOP);
    }
    let c = compensated_add(u, disp_lo[i], vec4<f32>(S.dt * v, 0.0));
    disp[i] = c.hi;
    disp_lo[i] = c.lo;
    if !platen {
        let d = dens[i];
        dens[i] = vec2<f32>(d.x, d.y + S.dt * lgrad[3u * i].w);
    }
    if ENERGY {
        energy[i] = energy[i] + S.dt * acc[i].w;
    }
}
