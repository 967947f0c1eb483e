//! The device clock (`shaders/clock.wgsl`, `GpuStepper::advance_clocked`)
//! against the host's schedule (`driver::schedule`): over a ramped,
//! confined platen run whose Δt updates fall inside the calls, every step
//! slot the clock wrote (Δt, boundary speed, confinement) equals the
//! schedule's controls of the same steps (`schedule::follow` of the clock's
//! Δt) within f32 round-off, the clock's time equals the host's f64 time
//! within double-single round-off, a Δt update equals `schedule::time_step`
//! of the diagnostics of the state it was taken from, and the clock stops at
//! the end time with the schedule's last, shortened, step.
//!
//! Tolerances, in units of u = 2^-24 (half an f32 ulp, relative):
//! - Δt: the slot holds the clock's f32 Δt, the control the same value in
//!   f64: equal (0).
//! - boundary speed v0 min(t/t0, 1) at the half step: the clock rounds
//!   t_lo + Δt/2, then t_hi + that, the quotient and the product (4 u of the
//!   speed) and holds v0 and t0 in f32 (2 u): 8 u of |v0|.
//! - confinement at the step start: t_hi + t_lo, the quotient, the product,
//!   and the two constants: 8 u of the final confinement.
//! - time: double-single additions lose at most 2^-44 of the time each; 40
//!   steps: 1e-11 relative.
//! - a Δt update cfl / max_signal: the clock divides the f32 cfl (1 u) in f32
//!   (1 u); the host's f64 quotient is compared after its own rounding to f32
//!   (1 u): 4 u.

mod gpu_common;

use gpu_common::{case, gpu, BLOCK_2D};
use rocksph::case::Case;
use rocksph::driver::schedule::{follow, time_step};
use rocksph::driver::DtRule;
use rocksph::gpu::GpuStepper;
use rocksph::state::{ClockStart, ClockStop, ParticleState, Scene, Stepper};

const U: f64 = 1.0 / (1u64 << 24) as f64;

fn rel(a: f64, b: f64, scale: f64) -> f64 {
    (a - b).abs() / scale.abs().max(f64::MIN_POSITIVE)
}

/// BLOCK_2D with `sets` on a GPU stepper that reorders never (one submission
/// per call, so that the step slots read back are the call's), its initial
/// state uploaded; and the first Δt (`time_step` of its diagnostics).
fn uploaded(
    ctx: &rocksph::gpu::GpuContext,
    sets: &[&str],
) -> (Case, Scene, ParticleState, GpuStepper, f64) {
    let c = case(BLOCK_2D, sets);
    let scene = Scene::new(&c);
    let state = rocksph::setup::try_build(&c).expect("build");
    let mut g = GpuStepper::new(ctx, &scene).expect("GPU stepper");
    g.reorder_every = 0;
    g.upload(&state).expect("upload");
    let d0 = g.diagnostics().expect("diagnostics");
    let dt0 = time_step(&scene, &d0);
    (c, scene, state, g, dt0)
}

#[test]
fn device_clock_follows_the_schedule() {
    let Some(ctx) = gpu() else { return };
    // The ramp lasts the whole test (40 steps of ~4e-8 s < 1e-5 s), the
    // confinement ramps with it; Δt updates every 7 steps, calls of 13 steps
    // (so that updates fall inside calls and calls start mid-interval); the
    // first and the last call (from step 91) start at an update.
    let sets = [
        "loading.ramp_time=1e-5",
        "loading.confinement=2e6",
        "numerics.dt_every=7",
    ];
    let (c, scene, _, mut g, dt0) = uploaded(&ctx, &sets);
    let (mut t, mut dt, mut step) = (0.0, dt0, 0u64);
    let v0 = c.loading.v0();
    let conf = 2e6;
    let mut updates_checked = 0;
    for call in 0..8 {
        let start = ClockStart::of(&scene, DtRule::Adaptive, t, dt, step);
        let n = 13;
        // At a Δt update, the host's Δt from the diagnostics of the state.
        let update = (step % 7 == 0).then(|| {
            let d = g.diagnostics().expect("diagnostics");
            time_step(&scene, &d) as f32 as f64
        });
        let clocked = g.advance_clocked(&start, n).expect("clocked");
        assert_eq!(clocked.stop, None);
        assert_eq!(clocked.dts.len(), n as usize);
        if let Some(host) = update {
            within(
                &format!("call {call}: Δt update"),
                clocked.dts[0],
                host,
                host,
                4.0,
            );
            updates_checked += 1;
        }
        check_call(&g, &start, &clocked.dts, v0, conf, call);
        let (controls, next_dt) = follow(&start, &clocked.dts);
        let last = controls.last().expect("steps");
        (t, dt, step) = (last.time + last.dt, next_dt, step + controls.len() as u64);
        let h = g.debug_clock().expect("clock");
        let e = rel(h.t_hi as f64 + h.t_lo as f64, t, t);
        assert!(e <= 1e-11, "call {call}: clock time vs host {t:e}: {e:e}");
    }
    assert_eq!(step, 104);
    // Eight calls of one submission each: one staging buffer, made once and
    // reused (the ring makes a slot per submission of a call, and keeps it).
    assert_eq!(g.staging_buffers_made(), 1);
    assert_eq!(updates_checked, 2, "two calls start at a Δt update");
}

/// |got − want| ≤ `units` u of `scale`.
fn within(what: &str, got: f64, want: f64, scale: f64, units: f64) {
    let e = rel(got, want, scale);
    assert!(
        e <= units * U,
        "{what}: {got:e} vs {want:e}: {e:e} of {scale:e}"
    );
}

/// The call's step slots against the schedule's controls of its steps.
fn check_call(g: &GpuStepper, start: &ClockStart, dts: &[f64], v0: f64, conf: f64, call: usize) {
    let (controls, _) = follow(start, dts);
    assert_eq!(controls.len(), dts.len());
    let slots = g.debug_step_slots(dts.len()).expect("slots");
    for (k, (s, c)) in slots.iter().zip(&controls).enumerate() {
        assert_eq!(s.step, k as u32 + 1);
        assert_eq!(s.dt as f64, c.dt, "call {call} step {k}: Δt");
        let at = format!("call {call} step {k}");
        within(
            &format!("{at}: speed"),
            s.boundary_speed as f64,
            c.boundary_speed,
            v0,
            8.0,
        );
        within(
            &format!("{at}: confinement"),
            s.confinement as f64,
            c.confinement,
            conf,
            8.0,
        );
        assert!(
            c.boundary_speed > 0.0 && c.boundary_speed < v0,
            "within the ramp"
        );
    }
}

/// The clock stops at the end time: the steps it took are the schedule's,
/// the last shortened to end there (its Δt within 4 u of the schedule's: the
/// time left, a double-single difference, rounded to f32), and it says so.
#[test]
fn device_clock_stops_at_the_end_time() {
    let Some(ctx) = gpu() else { return };
    let (_, scene, state, mut g, dt0) = uploaded(&ctx, &["run.end_time=5.5e-7"]);
    let start = ClockStart::of(&scene, DtRule::Adaptive, 0.0, dt0, 0);
    let clocked = g.advance_clocked(&start, 200).expect("clocked");
    assert_eq!(clocked.stop, Some(ClockStop::EndTime));
    let (controls, _) = follow(&start, &clocked.dts);
    assert_eq!(
        controls.len(),
        clocked.dts.len(),
        "the clock's steps are the schedule's"
    );
    let last = controls.last().expect("steps");
    assert!(
        last.dt < clocked.dts[clocked.dts.len() - 1],
        "the last step is shortened"
    );
    assert!(
        ((last.time + last.dt) - 5.5e-7).abs() <= 1e-21,
        "ends at the end time"
    );
    let slots = g.debug_step_slots(controls.len()).expect("slots");
    let s = slots.last().expect("slot");
    within("last Δt", s.dt as f64, last.dt, last.dt, 4.0);
    // The steps the clock reported are the steps the state took: the same
    // controls stepped from the host (their Δt the clock's f32 values, the
    // ramps within 8 u) reach the same state. Missing or extra steps (~2.4e-8
    // s of 5.5e-7) would change the kinetic energy by several per cent; the
    // controls' round-off changes it by ~1e-6 (measured 0 to 3e-7).
    let d_clock = g.diagnostics().expect("diagnostics");
    let mut h = GpuStepper::new(&ctx, &scene).expect("GPU stepper");
    h.reorder_every = 0;
    h.upload(&state).expect("upload");
    h.advance(&controls).expect("host controls");
    let d_host = h.diagnostics().expect("diagnostics");
    let e = rel(
        d_clock.kinetic_energy,
        d_host.kinetic_energy,
        d_host.kinetic_energy,
    );
    assert!(
        e < 1e-4,
        "kinetic energy clocked {:e} vs host controls {:e}: {e:e}",
        d_clock.kinetic_energy,
        d_host.kinetic_energy
    );
    let e = rel(
        d_clock.force_top[scene.load_axis],
        d_host.force_top[scene.load_axis],
        d_host.force_top[scene.load_axis],
    );
    assert!(
        e < 1e-4,
        "top force clocked {:e} vs host controls {:e}: {e:e}",
        d_clock.force_top[scene.load_axis],
        d_host.force_top[scene.load_axis]
    );
    assert_eq!(g.stats.steps, controls.len() as u64);
    // Nothing more to do at the end time.
    let at_end = ClockStart::of(
        &scene,
        DtRule::Adaptive,
        5.5e-7,
        start.dt,
        controls.len() as u64,
    );
    let again = g.advance_clocked(&at_end, 10).expect("clocked");
    assert!(again.dts.is_empty());
}
