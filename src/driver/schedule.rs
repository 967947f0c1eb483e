//! The schedule: how simulated time becomes step controls, and the Δt rule. Every
//! run of a stepper (`rocksph run`, `compare`, `bench`, `study`, `calibrate`,
//! `sweep`, the tests) takes its [`StepControl`]s from [`controls`] through the
//! driver's [`super::Run`], so the boundary ramps, the confinement and the end of a
//! run are written once.

use crate::case::{Case, Loading};
use crate::state::{ClockStart, Diagnostics, Scene, StepControl};

/// How the driver picks Δt.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub enum DtRule {
    /// `Δt = ξ / max_signal` from the stepper's diagnostics, re-evaluated every
    /// `numerics.dt_every` steps ([`time_step`]; MODEL.md 7).
    #[default]
    Adaptive,
    /// One Δt for the whole run, s: a benchmark that must run the same steps on
    /// both backends (their diagnostics differ by rounding), or that times a
    /// fixed number of steps; usually [`Scene::at_rest_dt`].
    Fixed(f64),
}

/// The controls of up to `n` steps of `case` from time `t` at `dt`: step k starts
/// at `t_k` (the sum of the Δt before it), its boundary speed is the ramp's at
/// the half step `t_k + Δt/2` (`Loading::speed_at`), its confinement the ramp's
/// at `t_k`. The last step is shortened to end exactly at the end time in
/// force (`run.end_time`, or the cap derived from the loading: [`Case::time_cap`]);
/// none is made from there on (so fewer than `n` near the end, none at it).
pub fn controls(case: &Case, t: f64, dt: f64, n: u64) -> Vec<StepControl> {
    controls_of(&case.loading, case.end_time(), t, dt, n)
}

/// [`controls`] of a loading and an end time.
fn controls_of(loading: &Loading, end_time: f64, t: f64, dt: f64, n: u64) -> Vec<StepControl> {
    let mut out = Vec::with_capacity(n.min(1 << 16) as usize);
    let mut t = t;
    for _ in 0..n {
        let step_dt = dt.min(end_time - t);
        if step_dt <= 0.0 {
            break;
        }
        out.push(StepControl {
            dt: step_dt,
            time: t,
            boundary_speed: loading.speed_at(t + 0.5 * step_dt),
            confinement: loading.confinement_at(t),
        });
        t += step_dt;
    }
    out
}

impl ClockStart {
    /// Where a run of `scene` stands (time, Δt in force, steps taken) with the
    /// Δt rule `rule`, for a stepper's own clock (`Stepper::advance_clocked`).
    pub fn of(scene: &Scene, rule: DtRule, time: f64, dt: f64, step: u64) -> ClockStart {
        let case = &scene.case;
        ClockStart {
            time,
            dt,
            step,
            end_time: case.end_time(),
            dt_every: case.numerics.dt_every as u64,
            adaptive: rule == DtRule::Adaptive,
            cfl: scene.numerics.cfl,
            at_rest_dt: scene.at_rest_dt(),
            min_dt: scene.guard.min_dt,
            loading: case.loading.clone(),
        }
    }
}

/// The controls of the steps a clock took from `start` with the Δt in force
/// `dts` (one per step, [`crate::state::Clocked`]), and the Δt in force after
/// them: [`controls`] of each run of steps between Δt updates (the multiples
/// of `dt_every`) at its Δt, so that the steps' times, ramps and the clip to
/// the end time are the schedule's own. A run that continues the Δt in force,
/// and every run of a fixed Δt, is at `start.dt` itself; a run from an
/// adaptive update at the clock's Δt. At most one control per Δt (fewer at
/// the end time).
pub fn follow(start: &ClockStart, dts: &[f64]) -> (Vec<StepControl>, f64) {
    let mut out = Vec::with_capacity(dts.len());
    let (mut t, mut dt) = (start.time, start.dt);
    let mut k = 0;
    while k < dts.len() {
        let step = start.step + k as u64;
        let len = ((start.dt_every - step % start.dt_every) as usize).min(dts.len() - k);
        if start.adaptive && step % start.dt_every == 0 {
            dt = dts[k];
        }
        let run = controls_of(&start.loading, start.end_time, t, dt, len as u64);
        if let Some(c) = run.last() {
            t = c.time + c.dt;
        }
        let short = run.len() < len;
        out.extend(run);
        if short {
            break;
        }
        k += len;
    }
    (out, dt)
}

/// [`follow`], and the clock's start after those steps: their end time, the Δt
/// in force, the step count (where the next batch of a stepper's clock starts).
pub fn follow_on(start: &ClockStart, dts: &[f64]) -> (Vec<StepControl>, ClockStart) {
    let (controls, dt) = follow(start, dts);
    let next = ClockStart {
        time: controls.last().map_or(start.time, |c| c.time + c.dt),
        dt,
        step: start.step + controls.len() as u64,
        ..start.clone()
    };
    (controls, next)
}

/// The adaptive Δt: `Δt = ξ / max_i ((c_i + |v_i|)/h)` (MODEL.md 7) from the
/// stepper's diagnostics; the at-rest Δt where they report no signal speed.
pub fn time_step(scene: &Scene, d: &Diagnostics) -> f64 {
    if d.max_signal > 0.0 {
        scene.numerics.cfl / d.max_signal
    } else {
        scene.at_rest_dt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The schedule steps at Δt, ramps the boundary speed at the half step and
    /// stops exactly at the end time (compared with the ramp written out).
    #[test]
    fn controls_ramp_and_end() {
        let case = Case::from_json(
            crate::case::DEFAULT_CASE,
            &[
                "loading.ramp_time=1e-6".into(),
                "run.end_time=2.5e-6".into(),
            ],
        )
        .expect("case");
        let v0 = case.loading.v0();
        let c = controls(&case, 0.0, 1e-6, 10);
        assert_eq!(c.len(), 3, "2.5 steps to the end: two whole, one half");
        assert_eq!(c[0].boundary_speed, v0 * 0.5);
        assert_eq!(c[1].boundary_speed, v0);
        assert_eq!(c[2].time, 2e-6);
        assert!((c[2].dt - 0.5e-6).abs() < 1e-18);
        let t_end = c[2].time + c[2].dt;
        assert!(controls(&case, t_end, 1e-6, 10).is_empty());
    }
}
