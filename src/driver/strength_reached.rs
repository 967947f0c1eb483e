//! Whether a damage run reached its strength (`summary.json`'s
//! `strength_reached`): a run of a material that can fail, loaded by platens or
//! arcs, counts its peak as the specimen's strength only once the stress has
//! fallen after it to the post-peak criterion, `run.stop_after_peak_fraction`, or
//! without one to [`PEAK_FALL`] of the peak. A run that its end time, end strain
//! or step cap stops before that reports `strength_reached: false`, and its
//! summary names no strength ([`crate::output::Summary::withhold_unreached_strength`]).

use crate::output::HistoryRow;
use crate::state::Scene;

/// The fraction of the peak below which the stress must have fallen after it
/// for the peak to count as the strength where the case has no
/// `run.stop_after_peak_fraction` (the rule `rocksph calibrate` takes too).
pub const PEAK_FALL: f64 = 0.9;

/// Whether the stress of `rows` (`sense`: +1 in compression, −1 in direct
/// tension; the columns are compression positive) fell below `fraction` of its
/// peak at a row after the peak.
pub fn fell_after_peak(rows: &[HistoryRow], sense: f64, fraction: f64) -> bool {
    let mut peak = 0.0;
    let mut fell = false;
    for r in rows {
        let s = sense * r.stress_avg;
        if s > peak {
            peak = s;
            fell = false;
        } else if peak > 0.0 && s < fraction * peak {
            fell = true;
        }
    }
    fell
}

/// `strength_reached` of a run of `scene` with history `rows`: `None` where the
/// material cannot fail (`MaterialModel::can_fail`) or the specimen is not loaded (a clamp, a free
/// scene), else whether the stress fell after its peak to the post-peak
/// criterion in force.
pub fn strength_reached(scene: &Scene, rows: &[HistoryRow]) -> Option<bool> {
    let case = &scene.case;
    if !case.material.model.can_fail() || !case.loading.loads_specimen() {
        return None;
    }
    let fraction = case.run.stop_after_peak_fraction.unwrap_or(PEAK_FALL);
    Some(fell_after_peak(
        rows,
        case.loading.direction().sign(),
        fraction,
    ))
}
