//! `strength_histogram.png` and `.csv`: the strength factors w of the specimen
//! particles of a heterogeneous run, one histogram per material (mineral), from
//! its first snapshot, like the thesis' figure 9-6. Each panel shows the
//! probability density (count / (N Δw)) beside the Weibull density the factors
//! were drawn from (MODEL.md 10.1, 10.2), f(w) = (m/λ) (w/λ)^(m−1) exp(−(w/λ)^m),
//! with the shape m and scale λ of `summary.json`'s `materials` (λ = 1 unless
//! the case says `unit-mean`). The CSV holds every bin's count.

use super::field_map::draw_heading;
use super::mineral_map::mineral_color;
use super::{de, Picture, RunInfo, SnapshotEntry, SnapshotParticles};
use anyhow::{bail, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;

const PANEL: (u32, u32) = (560, 440);
const MIN_WIDTH: u32 = 1000;
const PDF: RGBColor = RGBColor(200, 30, 30);

/// The histogram of one material.
pub(super) struct MaterialHistogram {
    pub id: u32,
    pub name: String,
    /// Weibull (shape m, scale λ), when `summary.json` names them
    pub weibull: Option<(f64, f64)>,
    /// left edge of the first bin and the bin width
    pub lo: f64,
    pub width: f64,
    pub counts: Vec<u64>,
}

impl MaterialHistogram {
    fn total(&self) -> u64 {
        self.counts.iter().sum()
    }
    fn edge(&self, k: usize) -> f64 {
        self.lo + k as f64 * self.width
    }
    /// count / (N Δw) of bin `k`
    fn density(&self, k: usize) -> f64 {
        self.counts[k] as f64 / (self.total().max(1) as f64 * self.width)
    }
}

/// The Weibull density (m/λ) (w/λ)^(m−1) exp(−(w/λ)^m) (MODEL.md 10.1).
pub fn weibull_pdf(w: f64, shape: f64, scale: f64) -> f64 {
    if w < 0.0 {
        return 0.0;
    }
    let x = w / scale;
    shape / scale * x.powf(shape - 1.0) * (-x.powf(shape)).exp()
}

pub(super) struct Histograms {
    title: String,
    subtitle: Vec<String>,
    pub materials: Vec<MaterialHistogram>,
}

/// The histograms of the specimen particles' strength factors per material, or
/// `None` when every factor is the same (a homogeneous run).
pub(super) fn histograms_of(
    info: &RunInfo,
    snap: &SnapshotEntry,
    p: &SnapshotParticles,
) -> Result<Option<Histograms>> {
    let Some(w) = &p.strength_factor else {
        return Ok(None);
    };
    if w.len() != p.x.len() {
        bail!("{} strength factors for {} particles", w.len(), p.x.len());
    }
    let mut by_material: Vec<Vec<f64>> = Vec::new();
    for i in (0..w.len()).filter(|i| p.group[*i] == 0 && w[*i].is_finite()) {
        let m = p.material[i] as usize;
        if by_material.len() <= m {
            by_material.resize(m + 1, Vec::new());
        }
        by_material[m].push(w[i]);
    }
    let varies = by_material.iter().any(|v| {
        v.iter()
            .any(|x| (x - v[0]).abs() > 1e-12 * v[0].abs().max(1.0))
    });
    if !varies {
        return Ok(None);
    }
    let materials: Vec<MaterialHistogram> = by_material
        .iter()
        .enumerate()
        .filter(|(_, v)| !v.is_empty())
        .map(|(id, v)| {
            let id = id as u32;
            let (min, max) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| {
                (a.0.min(*x), a.1.max(*x))
            });
            // About √N bins (8 to 40) over the data's range.
            let bins = ((v.len() as f64).sqrt().round() as usize).clamp(8, 40);
            let span = if max > min {
                max - min
            } else {
                0.01 * max.abs().max(1.0)
            };
            let width = span / bins as f64;
            let lo = if max > min { min } else { min - 0.5 * span };
            let mut counts = vec![0u64; bins];
            for x in v {
                let k = (((x - lo) / width).floor().max(0.0) as usize).min(bins - 1);
                counts[k] += 1;
            }
            let weibull = info
                .material(id)
                .map(|m| (m.weibull_shape, m.weibull_scale));
            MaterialHistogram {
                id,
                name: info.material_name(id),
                weibull,
                lo,
                width,
                counts,
            }
        })
        .collect();
    Ok(Some(Histograms {
        title: format!(
            "{}: strength factors{} at step {}",
            info.title_case(),
            if materials.len() > 1 {
                " per mineral"
            } else {
                ""
            },
            snap.step
        ),
        subtitle: vec![
            "specimen particles; bars: count / (N Δw); line: the Weibull density \
             (m/λ) (w/λ)^(m−1) exp(−(w/λ)^m) they were drawn from"
                .into(),
        ],
        materials,
    }))
}

impl Histograms {
    /// Panels side by side, together at least [`MIN_WIDTH`] wide (the heading).
    fn panel_width(&self) -> u32 {
        PANEL
            .0
            .max(MIN_WIDTH.div_ceil(self.materials.len().max(1) as u32))
    }

    pub(super) fn size(&self) -> (u32, u32) {
        (
            self.panel_width() * self.materials.len().max(1) as u32,
            PANEL.1 + 36 + 22 * self.subtitle.len() as u32,
        )
    }

    /// The bins as CSV, one row per bin, with a units line as in `history.csv`.
    pub(super) fn csv(&self) -> String {
        let mut s = String::from(
            "# units: material [id], mineral [name], weibull_shape [1], weibull_scale [1], \
             bin_low [1], bin_high [1], count [particles], density [1/unit w]\n\
             material,mineral,weibull_shape,weibull_scale,bin_low,bin_high,count,density\n",
        );
        for h in &self.materials {
            let (m, l) = h
                .weibull
                .map(|(m, l)| (m.to_string(), l.to_string()))
                .unwrap_or_default();
            for k in 0..h.counts.len() {
                let _ = writeln!(
                    s,
                    "{},{},{m},{l},{:.9e},{:.9e},{},{:.9e}",
                    h.id,
                    h.name,
                    h.edge(k),
                    h.edge(k + 1),
                    h.counts[k],
                    h.density(k)
                );
            }
        }
        s
    }
}

impl Picture for Histograms {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(de)?;
        let top = draw_heading(root, &self.title, &self.subtitle)?;
        let mut rest = root.margin(top, 0, 0, 0);
        for h in &self.materials {
            let (area, right) = rest.split_horizontally(self.panel_width());
            rest = right;
            draw_panel(&area, h)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    h: &MaterialHistogram,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let bins = h.counts.len();
    let (x0, x1) = (h.edge(0) - h.width, h.edge(bins) + h.width);
    let pdf: Vec<(f64, f64)> = match h.weibull {
        Some((m, l)) => (0..=400)
            .map(|k| {
                let w = x0 + (x1 - x0) * k as f64 / 400.0;
                (w, weibull_pdf(w, m, l))
            })
            .filter(|q| q.1.is_finite())
            .collect(),
        None => Vec::new(),
    };
    let ymax = (0..bins)
        .map(|k| h.density(k))
        .chain(pdf.iter().map(|q| q.1))
        .fold(0.0f64, f64::max);
    let ymax = if ymax > 0.0 { 1.25 * ymax } else { 1.0 };
    let law = match h.weibull {
        Some((m, l)) => format!(", m = {m}, λ = {l:.3}"),
        None => String::new(),
    };
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{}{law}", h.name), ("sans-serif", 17))
        .margin(14)
        .x_label_area_size(48)
        .y_label_area_size(66)
        .build_cartesian_2d(x0..x1, 0.0..ymax)
        .map_err(de)?;
    super::grid(
        &mut chart,
        (
            "strength factor w (dimensionless)",
            "probability density (per unit w)",
        ),
        (x1 - x0, ymax),
        (14, 15),
        (240, 220),
    )?;
    let fill = mineral_color(&h.name, h.id);
    chart
        .draw_series((0..bins).map(|k| {
            Rectangle::new(
                [(h.edge(k), 0.0), (h.edge(k + 1), h.density(k))],
                fill.filled(),
            )
        }))
        .map_err(de)?
        .label(format!("{} particles", h.total()))
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 16, y + 6)], fill.filled()));
    chart
        .draw_series((0..bins).map(|k| {
            Rectangle::new(
                [(h.edge(k), 0.0), (h.edge(k + 1), h.density(k))],
                RGBColor(60, 60, 60).stroke_width(1),
            )
        }))
        .map_err(de)?;
    if !pdf.is_empty() {
        chart
            .draw_series(LineSeries::new(pdf, PDF.stroke_width(2)))
            .map_err(de)?
            .label("Weibull density")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], PDF.stroke_width(2)));
    }
    super::draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::heterogeneity::gamma;

    /// The drawn density is the Weibull law: it integrates to 1 and its mean is
    /// λ Γ(1 + 1/m) (the moments of MODEL.md 10.1), by the midpoint rule over
    /// [0, 4λ] with 40 000 steps (error far below the 1e-6 asked).
    #[test]
    fn weibull_density_moments() {
        for (m, l) in [(5.0, 1.0), (50.0, 1.0), (3.0, 1.0 / gamma(1.0 + 1.0 / 3.0))] {
            let n = 40_000;
            let dw = 4.0 * l / n as f64;
            let (mut mass, mut mean) = (0.0, 0.0);
            for k in 0..n {
                let w = (k as f64 + 0.5) * dw;
                mass += weibull_pdf(w, m, l) * dw;
                mean += w * weibull_pdf(w, m, l) * dw;
            }
            assert!((mass - 1.0).abs() < 1e-6, "m = {m}: mass {mass}");
            let want = l * gamma(1.0 + 1.0 / m);
            assert!((mean / want - 1.0).abs() < 1e-6, "m = {m}: mean {mean}");
        }
        assert_eq!(weibull_pdf(-0.1, 5.0, 1.0), 0.0);
    }
}
