//! The picture of a strain-rate sweep (`rocksph sweep`), like the
//! thesis' figures 8-11, 8-12 and 9-14: `OUT/sweep.png` (and/or `.svg`), two
//! panels against the strain rate on a log axis:
//! - left, the strength (MPa) of each run beside the thesis' Table 8-4 and the
//!   experimental granite strengths (Appendix A tensile, B compressive);
//! - right, the dynamic increase factors: the runs' DIF of strength and DIFp of
//!   the mean pressure at the peak (both over the reference rate), the thesis'
//!   DIF (Table 8-4 over the same rate, or its 0.1 /s) and the experiments' DIF
//!   over their quasi-static strength.

use super::{RatePoint, ReferenceData, StrengthKind, SweepRow};
use crate::tools::plot::{de, draw_legend, house_mesh, register_fonts, render, Format, Picture};
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const SIZE: (u32, u32) = (1400, 600);
const SIM: RGBColor = RGBColor(20, 20, 20);
const PRESSURE: RGBColor = RGBColor(120, 120, 120);
const THESIS: RGBColor = RGBColor(31, 119, 180);
const EXPERIMENT: RGBColor = RGBColor(200, 40, 40);

/// The sweep's numbers, ready to draw.
struct SweepPicture {
    kind: StrengthKind,
    reference_rate: f64,
    title: String,
    strength: Vec<RatePoint>,
    dif: Vec<RatePoint>,
    difp: Vec<RatePoint>,
    data: ReferenceData,
}

/// Draw the sweep picture into `out` (`sweep.png` / `.svg`); returns the files.
pub fn plot_sweep(
    out: &Path,
    case_name: &str,
    kind: StrengthKind,
    reference_rate: f64,
    rows: &[SweepRow],
    format: Format,
) -> Result<Vec<PathBuf>> {
    register_fonts()?;
    let pic = SweepPicture {
        kind,
        reference_rate,
        title: format!("{case_name}: strain-rate sweep"),
        strength: rows.iter().map(|r| (r.rate, r.strength / 1e6)).collect(),
        dif: rows.iter().map(|r| (r.rate, r.dif_strength)).collect(),
        difp: rows
            .iter()
            .filter(|r| r.dif_pressure.is_finite())
            .map(|r| (r.rate, r.dif_pressure))
            .collect(),
        data: ReferenceData::of(kind),
    };
    let mut files = Vec::new();
    for ext in format.extensions() {
        let path = out.join(format!("sweep.{ext}"));
        render(&path, SIZE, &pic)?;
        files.push(path);
    }
    Ok(files)
}

/// A log-axis range covering `xs` with a margin of a factor 1.6.
fn log_range(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for x in xs.filter(|x| x.is_finite() && *x > 0.0) {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo > hi {
        return (0.1, 100.0);
    }
    (lo / 1.6, hi * 1.6)
}

/// A linear range from 0 (or the lowest value) to the highest, padded.
fn value_range(ys: impl Iterator<Item = f64>, floor_at_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for y in ys.filter(|y| y.is_finite()) {
        lo = lo.min(y);
        hi = hi.max(y);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let lo = if floor_at_zero { lo.min(0.0) } else { lo };
    let span = (hi - lo).max(1e-9);
    (
        if floor_at_zero { lo } else { lo - 0.08 * span },
        hi + 0.12 * span,
    )
}

/// One panel: lines with markers for `lines`, markers only for `points`.
struct Panel<'a> {
    caption: &'a str,
    y_desc: &'a str,
    x: (f64, f64),
    y: (f64, f64),
    lines: Vec<(String, RGBColor, bool, &'a [RatePoint])>,
    points: Vec<(String, RGBColor, &'a [RatePoint])>,
}

fn draw_panel<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let mut chart = ChartBuilder::on(root)
        .caption(p.caption, ("sans-serif", 19))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d((p.x.0..p.x.1).log_scale(), p.y.0..p.y.1)
        .map_err(de)?;
    house_mesh(
        chart
            .configure_mesh()
            .x_desc("nominal strain rate (1/s)")
            .y_desc(p.y_desc)
            .x_label_formatter(&|v: &f64| format!("{v}")),
    )
    .draw()
    .map_err(de)?;
    for (name, color, dashed, pts) in &p.lines {
        let color = *color;
        let style = color.stroke_width(2);
        let anno = if *dashed {
            chart.draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 5, style))
        } else {
            chart.draw_series(LineSeries::new(pts.iter().copied(), style))
        }
        .map_err(de)?;
        anno.label(name.as_str()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
        });
        chart
            .draw_series(pts.iter().map(|q| Circle::new(*q, 4, color.filled())))
            .map_err(de)?;
    }
    for (name, color, pts) in &p.points {
        let color = *color;
        chart
            .draw_series(
                pts.iter()
                    .map(|q| TriangleMarker::new(*q, 6, color.stroke_width(2))),
            )
            .map_err(de)?
            .label(name.as_str())
            .legend(move |(x, y)| TriangleMarker::new((x + 11, y), 6, color.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 14)
}

impl Picture for SweepPicture {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(de)?;
        let root = root.titled(&self.title, ("sans-serif", 22)).map_err(de)?;
        let (left, right) = root.split_horizontally(SIZE.0 / 2);
        let mpa =
            |v: &[RatePoint]| -> Vec<RatePoint> { v.iter().map(|p| (p.0, p.1 / 1e6)).collect() };
        let thesis = mpa(&self.data.thesis);
        let experiments = mpa(&self.data.experiments);
        let thesis_dif = self.data.thesis_dif(self.reference_rate);
        let experiment_dif = self.data.experiment_dif();
        let x = log_range(
            self.strength
                .iter()
                .chain(&thesis)
                .chain(&experiments)
                .map(|p| p.0),
        );
        let what = match self.kind {
            StrengthKind::Tensile => "tensile",
            StrengthKind::DirectTension => "direct tensile",
            StrengthKind::Compressive => "compressive",
        };
        let strength_desc = format!("{what} strength (MPa)");
        let strength_caption = format!("{} against strain rate", self.kind.name());
        draw_panel(
            &left,
            &Panel {
                caption: &strength_caption,
                y_desc: &strength_desc,
                x,
                y: value_range(
                    self.strength
                        .iter()
                        .chain(&thesis)
                        .chain(&experiments)
                        .map(|p| p.1),
                    true,
                ),
                lines: vec![
                    ("this run".into(), SIM, false, &self.strength),
                    ("thesis Table 8-4 (2-D, N1-2)".into(), THESIS, true, &thesis),
                ],
                points: vec![(
                    "experiments, granite (thesis App. A/B)".into(),
                    EXPERIMENT,
                    &experiments,
                )],
            },
        )?;
        let dif_caption = format!(
            "dynamic increase factors (runs and thesis over {} /s)",
            self.reference_rate
        );
        draw_panel(
            &right,
            &Panel {
                caption: &dif_caption,
                y_desc: "DIF (1)",
                x,
                y: value_range(
                    self.dif
                        .iter()
                        .chain(&self.difp)
                        .chain(&thesis_dif)
                        .chain(&experiment_dif)
                        .map(|p| p.1)
                        .chain([1.0]),
                    true,
                ),
                lines: vec![
                    ("DIF of strength".into(), SIM, false, &self.dif),
                    (
                        "DIFp (mean pressure at the peak)".into(),
                        PRESSURE,
                        true,
                        &self.difp,
                    ),
                    ("thesis Table 8-4 DIF".into(), THESIS, true, &thesis_dif),
                ],
                points: vec![(
                    format!(
                        "experiments over quasi-static {:.1} MPa",
                        self.data.quasi_static / 1e6
                    ),
                    EXPERIMENT,
                    &experiment_dif,
                )],
            },
        )
    }
}
