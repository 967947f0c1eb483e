//! `minerals.png`: the mineral microstructure of a heterogeneous run (MODEL.md
//! 10.2), drawn from its first snapshot (the initial state) at the reference
//! positions, each specimen particle coloured by its mineral (the snapshots'
//! `material` field), with a legend of the mineral names (from `summary.json`'s
//! `materials`) and their realised fractions by specimen particle count. 3-D:
//! three slices through the centre, normal to x, y and z, like the thesis'
//! figure 9-5 ([`super::field_map`]).

use super::field_map::{self, FieldMap, Legend, PLATEN};
use super::{RunInfo, SnapshotEntry, SnapshotParticles};
use anyhow::{bail, Result};
use plotters::style::RGBColor;

/// The colour of a mineral: by name for the presets (feldspar salmon, quartz
/// pale blue, biotite near-black, as granite looks), else from a palette by id.
pub fn mineral_color(name: &str, id: u32) -> RGBColor {
    match name {
        "feldspar" => RGBColor(226, 144, 112),
        "quartz" => RGBColor(180, 212, 240),
        "biotite" => RGBColor(52, 44, 40),
        _ => {
            const PALETTE: [RGBColor; 6] = [
                RGBColor(86, 150, 90),
                RGBColor(200, 170, 60),
                RGBColor(140, 90, 170),
                RGBColor(60, 120, 190),
                RGBColor(190, 80, 90),
                RGBColor(130, 130, 130),
            ];
            PALETTE[id as usize % PALETTE.len()]
        }
    }
}

/// The number of specimen particles of each material id (index = id).
pub(super) fn specimen_counts(p: &SnapshotParticles) -> Vec<usize> {
    let mut counts = Vec::new();
    for (m, g) in p.material.iter().zip(&p.group) {
        if *g == 0 {
            let m = *m as usize;
            if counts.len() <= m {
                counts.resize(m + 1, 0);
            }
            counts[m] += 1;
        }
    }
    counts
}

pub(super) fn mineral_map_of(
    info: &RunInfo,
    snap: &SnapshotEntry,
    p: &SnapshotParticles,
) -> Result<FieldMap> {
    let counts = specimen_counts(p);
    let total: usize = counts.iter().sum();
    if total == 0 {
        bail!("the snapshot has no specimen particles");
    }
    let spacing = super::lattice_spacing(info, p);
    let colour = |id: u32| mineral_color(&info.material_name(id), id);
    let paint = |i: usize| {
        Some(if p.group[i] != 0 {
            (PLATEN, 0.0)
        } else {
            (colour(p.material[i]), 1.0)
        })
    };
    let panels = field_map::panels(p, spacing, true, &paint)?;
    let (lf, lu) = field_map::length_unit(p.x0.as_ref().unwrap_or(&p.x));
    let planar = panels.len() == 1;
    let mut items: Vec<(RGBColor, String)> = counts
        .iter()
        .enumerate()
        .filter(|(_, c)| **c > 0)
        .map(|(id, c)| {
            let id = id as u32;
            let target = info
                .material(id)
                .and_then(|m| m.target_fraction)
                .map(|f| format!(" (target {:.0} %)", f * 100.0))
                .unwrap_or_default();
            (
                colour(id),
                format!(
                    "{}: {:.1} %{target}",
                    info.material_name(id),
                    100.0 * *c as f64 / total as f64
                ),
            )
        })
        .collect();
    if p.group.iter().any(|g| *g != 0) {
        items.push((PLATEN, "platen".into()));
    }
    let title = format!("{}: minerals at step {}", info.title_case(), snap.step);
    let mut subtitle = vec![format!(
        "{total} specimen particles; fractions by specimen particle count (whole specimen)"
    )];
    if !planar {
        subtitle.push(format!(
            "3-D: slices through the centre normal to x, y and z, one particle layer each \
             (|r − layer| < dx/4, dx = {:.2} {lu})",
            spacing * lf
        ));
    }
    let legend = Legend::Swatches {
        heading: "mineral, fraction".into(),
        items,
    };
    Ok(FieldMap::new(title, subtitle, panels, legend))
}
