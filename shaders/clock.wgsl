// The device clock: the driver's step control (src/driver/schedule.rs:
// `controls` and `time_step`) on the GPU, so that a submission of many steps
// needs no host in between (GpuStepper::advance_clocked; host twin of the
// header: src/gpu/layout.rs `ClockHeader`). One workgroup, dispatched at the
// start of each submission and at each Δt update (every numerics.dt_every
// steps, phase 0), after the diagnostics reduction of the state reached:
//   - at a Δt update (adaptive rule): Δt = cfl / max_i((c_i + |v_i|)/h) over
//     the diagnostics partials (MODEL.md section 7), the at-rest Δt where no
//     signal speed; a fixed Δt stays. A Δt below run.limits.min_dt_fraction
//     of the at-rest Δt stops the submission (kind 16);
//   - for each step up to the next update (or the end of the submission): its
//     Δt, clipped to the time left to the end time (none left: the end time
//     is reached: the step's slot marked with a negative Δt, which stops the
//     submission at that step, kind 32, neighbours.wgsl `plan`); the boundary speed of the ramp at the half step
//     and the confinement at the step start (Loading::speed_at and
//     confinement_at: value · min(t/t0, 1), MODEL.md section 8), into the
//     step's slot of the step parameters; the time advances.
// The time and the time left are double-single pairs (hi + lo, compensated
// additions), seeded by the host from its f64 values at each call: f32 alone
// would lose 6e-8 of the time per step. A stop is recorded like a guard trip
// (shaders/guard.wgsl): the step number within the submission, the kind, and
// every dispatch argument zeroed, so that the rest of the submission does
// nothing; after a trip of the guard the clock does nothing either.

/// Host twin: `ClockHeader` (src/gpu/layout.rs).
struct ClockHeader {
    t_hi: f32,
    t_lo: f32,
    /// Time left to the end time, s (hi + lo).
    left_hi: f32,
    left_lo: f32,
    /// Δt in force, s.
    dt: f32,
    /// Steps since the last Δt update, mod dt_every.
    phase: u32,
    dt_every: u32,
    /// 1: Δt = cfl / max_signal at each update; 0: a fixed Δt.
    adaptive: u32,
    cfl: f32,
    at_rest_dt: f32,
    min_dt: f32,
    /// The boundary speed of the ramp at its end, m/s, signed as the
    /// steppers take it (negative in direct tension).
    v0: f32,
    ramp_time: f32,
    /// The confining traction at the end of the ramp, Pa.
    confinement: f32,
    /// The next step slot of the submission, and the submission's steps.
    cursor: u32,
    len: u32,
    /// 1.0, read at run time so the compiler cannot fold the compensation.
    one: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct Clock {
    h: ClockHeader,
    /// The Δt in force at each step of the submission, before the clip to the
    /// end time (read back by the host: driver::schedule::follow).
    dts: array<f32>,
}

/// One 256-byte slot of the step parameters (`StepParams` of
/// shared/params.wgsl, then padding to the uniform offset alignment).
struct Slot {
    dt: f32,
    boundary_speed: f32,
    confinement: f32,
    step: u32,
    _pad: array<vec4<u32>, 15>,
}

@group(0) @binding(19) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(28) var<storage, read_write> guard: array<atomic<u32>, 4>;
@group(0) @binding(29) var<storage, read_write> args: array<atomic<u32>>;
@group(0) @binding(45) var<storage, read_write> clock: Clock;
@group(0) @binding(46) var<storage, read_write> slots: array<Slot>;

const GUARD_CLEAR: u32 = 0xffffffffu;
/// vec4 per diagnostics partial; max (c + |v|)/h is the w of the 4th.
const NQ: u32 = 5u;
const CW: u32 = 64u;

var<workgroup> red: array<f32, CW>;
var<workgroup> tripped: u32;

/// The double-single t + b (|b| ≤ |t|): the compensated addition of
/// shared/params.wgsl `compensated_add`, the high part made opaque by
/// `one` before the difference that recovers the rounding error (so that the
/// compiler cannot cancel it: (h + y) − h is not folded to y).
fn ds_add(t: vec2<f32>, b: f32) -> vec2<f32> {
    let y = b + t.y;
    let hi = t.x + y;
    return vec2<f32>(hi, y - (hi - t.x * clock.h.one));
}

/// value · min(t/t0, 1), t0 = 0 an immediate step (src/case/loading.rs `ramp`).
fn ramp(value: f32, t0: f32, t: f32) -> f32 {
    if t0 <= 0.0 || t >= t0 {
        return value;
    }
    return value * max(t / t0, 0.0);
}

/// Stop the submission before its step `step` (from 1) with `kind`.
fn stop(step: u32, kind: u32) {
    atomicMin(&guard[0], step);
    atomicOr(&guard[2], kind);
    let words = arrayLength(&args);
    for (var k = 0u; k < words; k += 4u) {
        atomicStore(&args[k], 0u);
    }
}

@compute @workgroup_size(CW)
fn main(@builtin(local_invocation_index) lid: u32) {
    if lid == 0u {
        tripped = atomicLoad(&guard[0]);
    }
    if workgroupUniformLoad(&tripped) != GUARD_CLEAR {
        return;
    }
    // max_signal over the partials (every invocation; used at an update).
    var m = 0.0;
    let groups = arrayLength(&partials) / NQ;
    for (var g = lid; g < groups; g += CW) {
        m = max(m, partials[g * NQ + 3u].w);
    }
    red[lid] = m;
    workgroupBarrier();
    for (var w = CW / 2u; w > 0u; w /= 2u) {
        if lid < w {
            red[lid] = max(red[lid], red[lid + w]);
        }
        workgroupBarrier();
    }
    if lid != 0u {
        return;
    }
    var cursor = clock.h.cursor;
    var dt = clock.h.dt;
    if clock.h.phase == 0u {
        if clock.h.adaptive != 0u {
            let ms = red[0];
            dt = select(clock.h.at_rest_dt, clock.h.cfl / ms, ms > 0.0);
            clock.h.dt = dt;
        }
        if dt < clock.h.min_dt {
            stop(cursor + 1u, STOP_DT);
            return;
        }
    }
    var t = vec2<f32>(clock.h.t_hi, clock.h.t_lo);
    var left = vec2<f32>(clock.h.left_hi, clock.h.left_lo);
    let seg = min(clock.h.dt_every - clock.h.phase, clock.h.len - cursor);
    var k = 0u;
    for (; k < seg; k++) {
        let rest = left.x + left.y;
        if rest <= 0.0 {
            // The end time is reached before this step: its slot marked with
            // a negative Δt, so that its first pass (neighbours.wgsl `plan`)
            // stops the submission there (kind 32), after the steps before it.
            slots[cursor].dt = -1.0;
            slots[cursor].step = cursor + 1u;
            break;
        }
        let step_dt = min(dt, rest);
        slots[cursor].dt = step_dt;
        slots[cursor].boundary_speed = ramp(clock.h.v0, clock.h.ramp_time, t.x + (t.y + 0.5 * step_dt));
        slots[cursor].confinement = ramp(clock.h.confinement, clock.h.ramp_time, t.x + t.y);
        slots[cursor].step = cursor + 1u;
        clock.dts[cursor] = dt;
        t = ds_add(t, step_dt);
        left = ds_add(left, -step_dt);
        cursor += 1u;
    }
    clock.h.t_hi = t.x;
    clock.h.t_lo = t.y;
    clock.h.left_hi = left.x;
    clock.h.left_lo = left.y;
    clock.h.cursor = cursor;
    clock.h.phase = (clock.h.phase + k) % clock.h.dt_every;
}
