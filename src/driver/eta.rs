//! The progress line's estimate of a run's length: a pure function of where the
//! run stands (steps, time, Δt), the case's stop criteria and the peak so far,
//! which returns the predicted total number of steps ([`predict`]). The wall-clock
//! ETA is that times the measured wall time per step; the tests check the step
//! count, which needs no timing.
//!
//! - Before the peak the run goes to the strain or time cap, whichever comes
//!   first: `run.end_time` (or the cap derived from the loading,
//!   [`Case::time_cap`]), the time the loading needs to reach `run.end_strain`,
//!   and `run.max_steps`. It is an upper bound: a post-peak criterion usually
//!   stops the run before.
//! - After the peak, with `run.stop_after_peak_fraction = f`: once the stress has
//!   fallen halfway from the peak to `f` of it, the fall since the peak is
//!   extrapolated linearly (per step) to `f`, bounded by the cap. A brittle fall
//!   accelerates, so the extrapolation errs long.

use crate::case::Case;
use crate::output::HistoryRow;

/// The stop criteria of a case, as times and steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopCriteria {
    /// The time cap in force, s ([`Case::end_time`]).
    pub time_cap: f64,
    /// The time the loading needs to reach `run.end_strain`, s.
    pub end_strain_time: Option<f64>,
    /// `run.stop_after_peak_fraction`.
    pub post_peak_fraction: Option<f64>,
    /// `run.max_steps`.
    pub max_steps: Option<u64>,
}

impl StopCriteria {
    pub fn of(case: &Case) -> StopCriteria {
        StopCriteria {
            time_cap: case.end_time(),
            end_strain_time: case.run.end_strain.and_then(|e| case.time_to_strain(e)),
            post_peak_fraction: case.run.stop_after_peak_fraction,
            max_steps: case.run.max_steps,
        }
    }

    /// The time the run stops at before the peak, s, and what stops it there.
    pub fn stop_time(&self) -> (f64, &'static str) {
        match self.end_strain_time {
            Some(t) if t < self.time_cap => (t, "end strain"),
            _ => (self.time_cap, "end time"),
        }
    }
}

/// The peak so far, in the loading sense (positive in compression and in direct
/// tension alike).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeakState {
    /// The largest stress so far, Pa.
    pub peak: f64,
    /// The step of its history row.
    pub step_at_peak: u64,
    /// The stress of the last history row, Pa.
    pub current: f64,
}

impl PeakState {
    /// The peak state of history rows (`sense`: +1 in compression, −1 in direct
    /// tension; the columns are compression positive), as the driver tracks it row
    /// by row.
    pub fn of_rows(rows: &[HistoryRow], sense: f64) -> PeakState {
        let mut p = PeakState::default();
        for r in rows {
            p.follow(r.step, sense * r.stress_avg);
        }
        p
    }

    /// Follow one history row: its step and stress in the loading sense.
    pub fn follow(&mut self, step: u64, stress: f64) {
        if stress > self.peak {
            self.peak = stress;
            self.step_at_peak = step;
        }
        self.current = stress;
    }
}

/// Where the run stands against its stop criteria.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Phase {
    /// Before the peak (or with no post-peak criterion): to the cap.
    ToCap {
        /// s
        stop_time: f64,
        /// "end time" or "end strain"
        by: &'static str,
        /// Whether a post-peak criterion may stop the run sooner (the
        /// prediction is then an upper bound).
        may_stop_sooner: bool,
    },
    /// Past the peak, heading for the post-peak criterion.
    AfterPeak {
        /// The stress of the last row over the peak.
        fraction: f64,
        /// `run.stop_after_peak_fraction`.
        target: f64,
    },
}

/// The predicted length of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Predicted total steps (at least the steps done).
    pub total_steps: u64,
    pub phase: Phase,
}

/// The predicted total steps of a run that has taken `steps` steps to `time` (s)
/// at the Δt `dt` (s) in force, with stop criteria `c` and the peak so far
/// `peak` (module docs).
pub fn predict(steps: u64, time: f64, dt: f64, c: &StopCriteria, peak: &PeakState) -> Prediction {
    let (stop_time, by) = c.stop_time();
    let to_cap = if dt > 0.0 && stop_time.is_finite() {
        ((stop_time - time).max(0.0) / dt).ceil() as u64
    } else {
        u64::MAX - steps
    };
    let mut total = steps.saturating_add(to_cap);
    let mut phase = Phase::ToCap {
        stop_time,
        by,
        may_stop_sooner: c.post_peak_fraction.is_some(),
    };
    if let Some(f) = c.post_peak_fraction {
        let fallen = peak.peak > 0.0 && peak.current <= 0.5 * (1.0 + f) * peak.peak;
        if fallen && steps > peak.step_at_peak {
            let per_step = (peak.peak - peak.current) / (steps - peak.step_at_peak) as f64;
            let to_go = ((peak.current - f * peak.peak).max(0.0) / per_step).ceil();
            total = total.min(steps.saturating_add(to_go as u64));
            phase = Phase::AfterPeak {
                fraction: peak.current / peak.peak,
                target: f,
            };
        }
    }
    if let Some(m) = c.max_steps {
        total = total.min(m);
    }
    Prediction {
        total_steps: total.max(steps),
        phase,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn criteria(post: Option<f64>) -> StopCriteria {
        StopCriteria {
            time_cap: 1.0e-3,
            end_strain_time: Some(4.0e-4),
            post_peak_fraction: post,
            max_steps: None,
        }
    }

    /// Before the peak the prediction is the steps to the earlier of the time
    /// cap and the end strain's time at the Δt in force (100 + 3e-4/1e-6).
    #[test]
    fn before_the_peak_to_the_strain_cap() {
        let p = predict(
            100,
            1.0e-4,
            1.0e-6,
            &criteria(Some(0.7)),
            &PeakState {
                peak: 1.0e8,
                step_at_peak: 100,
                current: 1.0e8,
            },
        );
        // 3e-4 / 1e-6 is 300 up to rounding.
        assert!((400..=401).contains(&p.total_steps), "{}", p.total_steps);
        assert_eq!(
            p.phase,
            Phase::ToCap {
                stop_time: 4.0e-4,
                by: "end strain",
                may_stop_sooner: true
            }
        );
        let capped = StopCriteria {
            max_steps: Some(250),
            ..criteria(None)
        };
        let p = predict(100, 1.0e-4, 1.0e-6, &capped, &PeakState::default());
        assert_eq!(p.total_steps, 250, "run.max_steps bounds it");
    }

    /// After the peak: a stress that fell from 1 to 0.8 of the peak in 50 steps
    /// reaches 0.7 in 25 more at that rate (linear extrapolation); a dip of 5 %
    /// (above halfway to 0.7) is not taken for the fall.
    #[test]
    fn after_the_peak_extrapolates_the_fall() {
        let c = criteria(Some(0.7));
        let fallen = PeakState {
            peak: 1.0e8,
            step_at_peak: 200,
            current: 0.8e8,
        };
        let p = predict(250, 2.5e-4, 1.0e-6, &c, &fallen);
        assert_eq!(p.total_steps, 275);
        match p.phase {
            Phase::AfterPeak { fraction, target } => {
                assert!((fraction - 0.8).abs() < 1e-12 && target == 0.7)
            }
            other => panic!("expected the post-peak phase, got {other:?}"),
        }
        let dip = PeakState {
            current: 0.95e8,
            ..fallen
        };
        let p = predict(250, 2.5e-4, 1.0e-6, &c, &dip);
        assert!(
            (400..=401).contains(&p.total_steps),
            "a dip leaves the cap in force: {}",
            p.total_steps
        );
    }
}
