//! The schedule: how simulated time becomes step controls, and the Δt rule. Every
//! run of a stepper (`rocksph run`, `compare`, `bench`, `study`, `calibrate`,
//! `sweep`, the tests) takes its [`StepControl`]s from [`controls`] through the
//! driver's [`super::Run`], so the boundary ramps, the confinement and the end of a
//! run are written once.

use crate::case::Case;
use crate::state::{Diagnostics, Scene, StepControl};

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
    let mut out = Vec::with_capacity(n.min(1 << 16) as usize);
    let mut t = t;
    let end_time = case.end_time();
    for _ in 0..n {
        let step_dt = dt.min(end_time - t);
        if step_dt <= 0.0 {
            break;
        }
        out.push(StepControl {
            dt: step_dt,
            time: t,
            boundary_speed: case.loading.speed_at(t + 0.5 * step_dt),
            confinement: case.loading.confinement_at(t),
        });
        t += step_dt;
    }
    out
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
