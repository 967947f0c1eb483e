//! `damage_<step>.png`: the damage D of one snapshot (light grey = intact,
//! through orange, to dark red = failed; platen particles blue-grey) at the
//! particles' current positions, so cracks show as in the thesis' damage figures
//! (and open cracks as white gaps). 3-D: three slices through the centre
//! ([`super::field_map`]).

use super::field_map::{self, FieldMap, Legend, PLATEN};
use super::{RunInfo, SnapshotEntry, SnapshotParticles};
use crate::output::history::HistoryRow;
use anyhow::{bail, Result};
use plotters::style::RGBColor;

/// The colour of damage `d`: light grey (intact) → orange → dark red (failed).
pub fn damage_color(d: f64) -> RGBColor {
    let d = if d.is_finite() {
        d.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let stops: [(f64, [f64; 3]); 4] = [
        (0.0, [212.0, 212.0, 212.0]),
        (0.25, [250.0, 200.0, 80.0]),
        (0.6, [230.0, 90.0, 20.0]),
        (1.0, [110.0, 0.0, 10.0]),
    ];
    let k = stops
        .iter()
        .rposition(|s| s.0 <= d)
        .unwrap_or(0)
        .min(stops.len() - 2);
    let (t0, c0) = stops[k];
    let (t1, c1) = stops[k + 1];
    let a = ((d - t0) / (t1 - t0)).clamp(0.0, 1.0);
    let mix = |i: usize| (c0[i] + a * (c1[i] - c0[i])).round() as u8;
    RGBColor(mix(0), mix(1), mix(2))
}

pub(super) fn damage_map_of(
    info: &RunInfo,
    rows: &[HistoryRow],
    snap: &SnapshotEntry,
    p: &SnapshotParticles,
) -> Result<FieldMap> {
    let n = p.x.len();
    if n == 0 {
        bail!("the snapshot has no particles");
    }
    let spacing = super::lattice_spacing(info, p);
    // The platens first, then by damage: the damaged are drawn last, on top.
    let paint = |i: usize| {
        Some(if p.group[i] != 0 {
            (PLATEN, -1.0)
        } else {
            (damage_color(p.damage[i]), p.damage[i])
        })
    };
    let panels = field_map::panels(p, spacing, false, &paint)?;
    let planar = panels.len() == 1;
    let (lf, lu) = field_map::length_unit(p.x0.as_ref().unwrap_or(&p.x));
    let row = rows.iter().min_by(|a, b| {
        (a.time - snap.time)
            .abs()
            .total_cmp(&(b.time - snap.time).abs())
    });
    // The nominal strain only where boundaries load the specimen.
    let strain = row
        .filter(|_| super::has_loading(rows))
        .map(|r| format!(", strain {:.3} %", r.strain * 100.0))
        .unwrap_or_default();
    let specimen: Vec<f64> = (0..n)
        .filter(|i| p.group[*i] == 0)
        .map(|i| p.damage[i])
        .collect();
    let damaged = specimen.iter().filter(|d| **d > 0.0).count();
    let failed = specimen.iter().filter(|d| **d >= 1.0).count();
    let title = format!("{}: damage at step {}", info.title_case(), snap.step);
    // One time unit for all the maps of a run: that of its last history time.
    let t_end = rows.last().map_or(snap.time, |r| r.time.max(snap.time));
    let (tf, tu) = super::units::readable(t_end, "s");
    let mut line = format!(
        "t = {:.2} {tu}{strain}; {damaged} of {} particles damaged, {failed} failed",
        snap.time * tf,
        specimen.len()
    );
    let outside: usize = panels.iter().map(|q| q.outside).sum();
    if outside > 0 {
        line.push_str(&format!("; {outside} flung outside the frame"));
    }
    let mut subtitle = vec![line];
    if !planar {
        subtitle[0].push_str(" (whole specimen)");
        subtitle.push(format!(
            "3-D: mid-plane slices normal to x, y and z, one particle layer each \
             (|r − layer| < dx/4, dx = {:.2} {lu}), at the current positions",
            spacing * lf
        ));
    }
    let platens = panels
        .iter()
        .any(|q| q.points.iter().any(|pt| pt.2 == PLATEN));
    let legend = Legend::DamageBar {
        platen: platens.then_some(if info.brazilian() {
            "loaded arc"
        } else {
            "platen"
        }),
    };
    Ok(FieldMap::new(title, subtitle, panels, legend))
}
