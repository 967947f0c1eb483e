//! A plain chart of lines and markers on linear axes, for the studies whose
//! result is a curve against an analytic or measured reference (the Hondros
//! profile, the strength envelope).

use super::render::{de, draw_legend, house_mesh, register_fonts, render, Picture};
use super::Format;
use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mark {
    /// A solid line.
    Line,
    /// A dashed line.
    Dashed,
    /// Filled circles, no line.
    Dots,
    /// Open triangles, no line.
    Triangles,
}

/// One named series.
#[derive(Debug, Clone)]
pub struct XySeries {
    pub name: String,
    pub color: RGBColor,
    pub mark: Mark,
    pub points: Vec<(f64, f64)>,
}

/// A titled chart of `series` against linear x and y axes.
#[derive(Debug, Clone)]
pub struct XyChart {
    pub title: String,
    pub x_desc: String,
    pub y_desc: String,
    pub series: Vec<XySeries>,
    pub legend: SeriesLabelPosition,
}

const SIZE: (u32, u32) = (1000, 640);

/// The range covering `values`, padded by 6 % each side; never empty.
fn padded(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let span = (hi - lo).max(1e-12 * hi.abs().max(1.0));
    (lo - 0.06 * span, hi + 0.06 * span)
}

impl Picture for XyChart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(de)?;
        let all = || self.series.iter().flat_map(|s| s.points.iter());
        let x = padded(all().map(|p| p.0));
        let y = padded(all().map(|p| p.1));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(78)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(de)?;
        house_mesh(
            chart
                .configure_mesh()
                .x_desc(self.x_desc.as_str())
                .y_desc(self.y_desc.as_str()),
        )
        .draw()
        .map_err(de)?;
        for s in &self.series {
            let color = s.color;
            let pts = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite() && p.1.is_finite());
            match s.mark {
                Mark::Line | Mark::Dashed => {
                    let style = color.stroke_width(2);
                    let anno = if s.mark == Mark::Dashed {
                        chart.draw_series(DashedLineSeries::new(pts, 8, 5, style))
                    } else {
                        chart.draw_series(LineSeries::new(pts, style))
                    }
                    .map_err(de)?;
                    anno.label(s.name.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2))
                    });
                }
                Mark::Dots => {
                    chart
                        .draw_series(pts.map(|q| Circle::new(q, 3, color.filled())))
                        .map_err(de)?
                        .label(s.name.as_str())
                        .legend(move |(x, y)| Circle::new((x + 11, y), 4, color.filled()));
                }
                Mark::Triangles => {
                    chart
                        .draw_series(pts.map(|q| TriangleMarker::new(q, 6, color.stroke_width(2))))
                        .map_err(de)?
                        .label(s.name.as_str())
                        .legend(move |(x, y)| {
                            TriangleMarker::new((x + 11, y), 6, color.stroke_width(2))
                        });
                }
            }
        }
        draw_legend(&mut chart, self.legend.clone(), 15)
    }
}

/// Draw `chart` as `OUT/<stem>.png` (and/or `.svg`); returns the files.
pub fn write_chart(
    out: &Path,
    stem: &str,
    chart: &XyChart,
    format: Format,
) -> Result<Vec<PathBuf>> {
    register_fonts()?;
    let mut files = Vec::new();
    for ext in format.extensions() {
        let path = out.join(format!("{stem}.{ext}"));
        render(&path, SIZE, chart)?;
        files.push(path);
    }
    Ok(files)
}
