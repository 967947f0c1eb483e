// The per-step guard (issue 7); CPU twin src/cpu/guard.rs. After each step, a
// particle with a non-finite field (tested on the bits: the compiler may assume
// finite floats), a speed over run.limits.max_speed or a density ratio ρ/ρ0
// outside run.limits.density_ratio (a failed particle, D = 1, only above it: it
// carries no tension, and separating fragments thin out) trips the guard: the step number within the
// submission (0: the check of the state the submission starts from), the lowest original index of a bad particle and the kinds found are
// recorded, and every indirect dispatch argument is zeroed, so the remaining
// steps of the submission do nothing and the state stays that of the bad step.
// A submission queued behind the one that tripped does nothing either: its
// check of the starting state (step 0) finds the record set and makes its step
// word 0, so that every step of it is stopped before (`stopped_before`, which
// compares the word with the step number within the submission); the host has
// kept the first submission's record, and clears it before stepping again.
// Dispatched directly (it writes the arguments the other passes read).

@group(0) @binding(26) var<storage, read> perm: array<u32>;
/// [step index, original particle index, kinds (1 non-finite, 2 speed, 4 density)].
@group(0) @binding(28) var<storage, read_write> guard: array<atomic<u32>, 4>;
/// The indirect dispatch arguments of the step passes, 4 words per grid.
@group(0) @binding(29) var<storage, read_write> args: array<atomic<u32>>;

const GUARD_CLEAR: u32 = 0xffffffffu;
const EXPONENT: u32 = 0x7f800000u;

fn finite4(v: vec4<f32>) -> bool {
    return all((bitcast<vec4<u32>>(v) & vec4<u32>(EXPONENT)) != vec4<u32>(EXPONENT));
}

fn finite1(v: f32) -> bool {
    return (bitcast<u32>(v) & EXPONENT) != EXPONENT;
}

/// The guard kinds recorded before the step they name changes any state
/// (LIST_OVERFLOW, STOP_DT, STOP_END, from the header: src/gpu/shaders.rs).
/// That step does not run, in any dispatch.
const STOPS_BEFORE_STATE: u32 = LIST_OVERFLOW | STOP_DT | STOP_END;

/// Whether the steps of the submission have stopped before the particle passes
/// of this step: a trip recorded by an earlier step, or a stop of this step
/// recorded before its state changes (STOPS_BEFORE_STATE: a list overflow in
/// its build, the clock's Δt collapse or end of time). A guard trip of this
/// step's own dispatch (guard[0] == S.step without those bits) does not count, so that in a dispatch that runs
/// the step's last passes and the guard (update.wgsl `state_guarded`) every
/// particle completes the step whatever order the threads run in.
fn stopped_before() -> bool {
    return atomicLoad(&guard[0]) < S.step || (atomicLoad(&guard[2]) & STOPS_BEFORE_STATE) != 0u;
}

/// Check particle i after its step; on a bad value record the trip and zero
/// the indirect arguments.
fn guard_particle(i: u32) {
    // Steps are ordered: a trip in an earlier step of the submission stands.
    if atomicLoad(&guard[0]) != GUARD_CLEAR {
        return;
    }
    let d = dens[i];
    var ok = finite4(disp[i]) && finite4(vel[i]) && finite1(d.x) && finite1(d.y)
        && finite4(stress_a[i]) && finite4(stress_b[i]) && finite1(damage_of(i));
    if ENERGY {
        ok = ok && finite1(energy[i]);
    }
    var kinds = select(1u, 0u, ok);
    let v = vel[i].xyz;
    if dot(v, v) > P.max_speed2 {
        kinds |= 2u;
    }
    let ratio = (d.x + d.y) / materials[material_of(i)].density;
    let failed = damage_of(i) >= 1.0;
    if (ratio < P.density_lo && !failed) || ratio > P.density_hi {
        kinds |= 4u;
    }
    if kinds == 0u {
        return;
    }
    atomicMin(&guard[0], S.step);
    atomicMin(&guard[1], perm[i]);
    atomicOr(&guard[2], kinds);
    let words = arrayLength(&args);
    for (var k = 0u; k < words; k += 4u) {
        atomicStore(&args[k], 0u);
    }
}

@compute @workgroup_size(WG)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = linear_id(gid, nwg);
    if i == 0u && S.step == 0u && atomicLoad(&guard[0]) != GUARD_CLEAR {
        // A trip or stop in an earlier submission: all of this one is after it.
        atomicStore(&guard[0], 0u);
    }
    if i < P.n { guard_particle(i); }
}
