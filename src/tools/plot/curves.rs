//! `curves.png` and `overview.png`: the stress-strain (Brazilian:
//! force-displacement) curves, or the energies against time, with the damaged
//! and failed counts.

use super::field_map::{draw_field_map, FieldMap};
use super::render::{de, draw_legend, Picture};
use super::{units, RunInfo};
use crate::output::history::HistoryRow;
use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

impl Picture for Curves {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_curves(root, self)
    }
}

impl Picture for FieldMap {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        draw_field_map(root, self)
    }
}

/// `overview.png`: the curves (left) beside a damage map (right).
pub(super) struct Overview {
    pub(super) curves: Curves,
    pub(super) map: FieldMap,
}

impl Overview {
    pub(super) fn size(&self) -> (u32, u32) {
        (
            CURVES_SIZE.0 + self.map.size.0,
            CURVES_SIZE.1.max(self.map.size.1),
        )
    }
}

impl Picture for Overview {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(de)?;
        let (_, h) = root.dim_in_pixel();
        let (left, right) = root.split_horizontally(CURVES_SIZE.0);
        // The curves take the full height; the map keeps its size (and so its
        // equal aspect), centred vertically.
        let (_, right) = right.split_vertically((h - self.map.size.1) / 2);
        let (right, _) = right.split_vertically(self.map.size.1);
        draw_curves(&left, &self.curves)?;
        draw_field_map(&right, &self.map)
    }
}
// ---------------------------------------------------------------------------
// curves

pub(super) const CURVES_SIZE: (u32, u32) = (1000, 640);

struct Series {
    name: String,
    color: RGBColor,
    width: u32,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

pub(super) struct Curves {
    title: String,
    x_desc: String,
    y_desc: String,
    series: Vec<Series>,
    peak: Option<(f64, f64)>,
    counts: Vec<Series>,
    /// Where the legend goes, clear of the curves' usual course.
    legend: SeriesLabelPosition,
}

const TOP: RGBColor = RGBColor(31, 119, 180);
const BOTTOM: RGBColor = RGBColor(44, 160, 44);
const AVG: RGBColor = RGBColor(20, 20, 20);
const DAMAGED: RGBColor = RGBColor(230, 120, 20);
const FAILED: RGBColor = RGBColor(180, 20, 20);

fn finite(points: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    points
        .into_iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect()
}

/// Whether the run loads its specimen through boundaries: some history row has
/// a boundary displacement or force. Scenes without loading (the rubber rings,
/// an impact) have neither, and their curves are drawn against time.
pub(crate) fn has_loading(rows: &[HistoryRow]) -> bool {
    rows.iter().any(|r| {
        [r.disp_top, r.disp_bottom, r.force_top, r.force_bottom]
            .iter()
            .any(|v| v.is_finite() && *v != 0.0)
    })
}

pub(super) fn curves_of(info: &RunInfo, rows: &[HistoryRow]) -> Curves {
    if !has_loading(rows) {
        return energy_curves(info, rows);
    }
    let brazilian = info.brazilian();
    let tension = !brazilian && info.peak_tensile_stress.is_some();
    let case = info.title_case();
    let line = |name: &str, color: RGBColor, width, f: &dyn Fn(&HistoryRow) -> (f64, f64)| Series {
        name: name.into(),
        color,
        width,
        // The bottom curve and the counts dashed, so that coinciding curves show.
        dashed: color != AVG && color != TOP,
        points: finite(rows.iter().map(f).collect()),
    };
    // Approach of the two loading boundaries (top moves −, bottom +): in mm,
    // or µm when it stays under 0.1 mm.
    let approach = |r: &HistoryRow| r.disp_bottom - r.disp_top;
    let max_approach = rows
        .iter()
        .map(approach)
        .filter(|a| a.is_finite())
        .fold(0.0f64, |a, b| a.max(b.abs()));
    let (ascale, aunit) = if max_approach < 1e-4 {
        (1e6, "µm")
    } else {
        (1e3, "mm")
    };
    let (title, x_desc, y_desc, series, peak) = if brazilian {
        let x = |r: &HistoryRow| approach(r) * ascale;
        let series = vec![
            line("average", AVG, 4, &|r| {
                (x(r), 0.5 * (r.force_top + r.force_bottom) * 1e-3)
            }),
            line("top", TOP, 2, &|r| (x(r), r.force_top * 1e-3)),
            line("bottom", BOTTOM, 2, &|r| (x(r), r.force_bottom * 1e-3)),
        ];
        let peak = series[0]
            .points
            .iter()
            .copied()
            .max_by(|a, b| a.1.total_cmp(&b.1));
        let sigma_t = match (info.tensile_strength, info.peak_nominal_stress) {
            (Some(t), _) => format!(", σt = 2P/(πDt) = {:.2} MPa", t * 1e-6),
            (None, Some(n)) => format!(", nominal 2P/(πDt) = {:.2} MPa (not a strength)", n * 1e-6),
            (None, None) => String::new(),
        };
        let p = info
            .peak_force
            .or(peak.map(|p| p.1 * 1e3))
            .map(|f| format!(": peak force {:.1} kN", f * 1e-3))
            .unwrap_or_default();
        (
            format!("{case}{p}{sigma_t}"),
            format!("approach of the loading arcs ({aunit})"),
            "force (kN, for the model thickness)".to_string(),
            series,
            peak,
        )
    } else {
        // Direct tension (`peak_tensile_stress` in the summary): stress and strain
        // drawn tension positive, the peak the largest tensile stress; otherwise
        // compression positive, as the history stores them.
        let sign = if tension { -1.0 } else { 1.0 };
        let x = |r: &HistoryRow| sign * r.strain * 100.0;
        let series = vec![
            line("average", AVG, 4, &|r| (x(r), sign * r.stress_avg * 1e-6)),
            line("top", TOP, 2, &|r| (x(r), sign * r.stress_top * 1e-6)),
            line("bottom", BOTTOM, 2, &|r| {
                (x(r), sign * r.stress_bottom * 1e-6)
            }),
        ];
        let peak_stress = if tension {
            info.peak_tensile_stress
        } else {
            info.peak_stress
        };
        let peak = match (peak_stress, info.strain_at_peak) {
            (Some(s), Some(e)) => Some((sign * e * 100.0, s * 1e-6)),
            _ => series[0]
                .points
                .iter()
                .copied()
                .max_by(|a, b| a.1.total_cmp(&b.1)),
        };
        let (what, strain, stress) = if tension {
            (
                "peak tensile stress",
                "nominal axial extension (%)",
                "axial stress (MPa, tension positive)",
            )
        } else {
            (
                "peak",
                "nominal axial strain (%)",
                "axial stress (MPa, compression positive)",
            )
        };
        let p = peak
            .map(|(e, s)| {
                if tension {
                    format!(": {what} {s:.2} MPa at extension {e:.4} %")
                } else {
                    format!(": {what} {s:.1} MPa at strain {e:.3} %")
                }
            })
            .unwrap_or_default();
        (
            format!("{case}{p}"),
            strain.to_string(),
            stress.to_string(),
            series,
            peak,
        )
    };
    let xf = |r: &HistoryRow| {
        if brazilian {
            approach(r) * ascale
        } else if tension {
            -r.strain * 100.0
        } else {
            r.strain * 100.0
        }
    };
    let counts = vec![
        line("damaged particles (right axis)", DAMAGED, 2, &|r| {
            (xf(r), r.damaged as f64)
        }),
        line("failed particles (right axis)", FAILED, 2, &|r| {
            (xf(r), r.failed as f64)
        }),
    ];
    Curves {
        title,
        x_desc,
        y_desc,
        series,
        peak,
        counts,
        legend: SeriesLabelPosition::UpperLeft,
    }
}

/// The curves of a scene without loading: the kinetic energy, the internal
/// energy (`history.csv`'s `internal_energy`: Σ m e with the energy equation on,
/// else the elastic strain energy) and their sum against time, with the damage
/// counts on the second axis. The title gives the sum's change over the run
/// relative to its start, the figure a reader checks first for a free scene.
fn energy_curves(info: &RunInfo, rows: &[HistoryRow]) -> Curves {
    let t_end = rows.iter().map(|r| r.time.abs()).fold(0.0f64, f64::max);
    let (tf, tu) = units::readable(t_end, "s");
    let total = |r: &HistoryRow| r.kinetic_energy + r.internal_energy;
    let e_max = rows
        .iter()
        .flat_map(|r| [r.kinetic_energy, r.internal_energy, total(r)])
        .filter(|e| e.is_finite())
        .fold(0.0f64, |a, e| a.max(e.abs()));
    let (ef, eu) = units::readable(e_max, "J");
    let line =
        |name: &str, color: RGBColor, width, dashed, f: &dyn Fn(&HistoryRow) -> f64| Series {
            name: name.into(),
            color,
            width,
            dashed,
            points: finite(rows.iter().map(|r| (r.time * tf, f(r))).collect()),
        };
    let series = vec![
        line("kinetic + internal", AVG, 4, false, &|r| total(r) * ef),
        line("kinetic", TOP, 2, false, &|r| r.kinetic_energy * ef),
        line("internal", BOTTOM, 2, true, &|r| r.internal_energy * ef),
    ];
    let change = match (rows.first(), rows.last()) {
        (Some(a), Some(b)) if total(a).is_finite() && total(b).is_finite() && total(a) != 0.0 => {
            format!(
                ": kinetic + internal changed by {:+.2e} of its start",
                (total(b) - total(a)) / total(a).abs()
            )
        }
        _ => String::new(),
    };
    let counts = vec![
        line("damaged particles (right axis)", DAMAGED, 2, true, &|r| {
            r.damaged as f64
        }),
        line("failed particles (right axis)", FAILED, 2, true, &|r| {
            r.failed as f64
        }),
    ];
    Curves {
        title: format!("{}{change}", info.title_case()),
        x_desc: format!("time ({tu})"),
        y_desc: format!("energy ({eu})"),
        legend: SeriesLabelPosition::MiddleRight,
        series,
        peak: None,
        counts,
    }
}

/// A tick label of `v` on an axis spanning `span`: enough decimals to tell the
/// ticks (about ten per axis) apart, no more.
fn tick(v: f64, span: f64) -> String {
    let step = span / 10.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        2
    };
    format!("{v:.decimals$}")
}

/// A range that covers `values` and 0, padded on top; never empty.
fn range_with_zero(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    let span = hi - lo;
    if span <= 0.0 || !span.is_finite() {
        return (lo, lo + 1.0);
    }
    (if lo < 0.0 { lo - pad * span } else { lo }, hi + pad * span)
}

fn draw_curves<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, c: &Curves) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(de)?;
    let (x0, x1) = range_with_zero(
        c.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)),
        0.02,
    );
    let (y0, y1) = range_with_zero(
        c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)),
        0.08,
    );
    let n1 = c
        .counts
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(0.0f64, f64::max);
    let n1 = if n1 > 0.0 { n1 * 1.08 } else { 10.0 };
    let mut chart = ChartBuilder::on(root)
        .caption(&c.title, ("sans-serif", 21))
        .margin(16)
        .x_label_area_size(52)
        .y_label_area_size(78)
        .right_y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(de)?
        .set_secondary_coord(x0..x1, 0.0..n1);
    grid(
        &mut chart,
        (&c.x_desc, &c.y_desc),
        (x1 - x0, y1 - y0),
        (15, 17),
        (235, 210),
    )?;
    chart
        .configure_secondary_axes()
        .y_desc("particles (damaged D > 0, failed D = 1)")
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .y_label_formatter(&|v: &f64| format!("{v:.0}"))
        .draw()
        .map_err(de)?;
    for s in &c.series {
        let (color, width) = (s.color, s.width);
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(
                s.points.iter().copied(),
                9,
                5,
                color.stroke_width(width),
            ))
        } else {
            chart.draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(width),
            ))
        }
        .map_err(de)?;
        anno.label(s.name.as_str()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(width))
        });
    }
    for s in &c.counts {
        let (color, width) = (s.color, s.width);
        chart
            .draw_secondary_series(DashedLineSeries::new(
                s.points.iter().copied(),
                6,
                4,
                color.stroke_width(width),
            ))
            .map_err(de)?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(width))
            });
    }
    if let Some((px, py)) = c.peak {
        chart
            .draw_series(std::iter::once(Circle::new(
                (px, py),
                6,
                RED.stroke_width(2),
            )))
            .map_err(de)?
            .label("peak")
            .legend(|(x, y)| Circle::new((x + 11, y), 5, RED.stroke_width(2)));
    }
    draw_legend(&mut chart, c.legend.clone(), 15)
}

/// The axes and grid of a chart: tick labels with [`tick`]'s decimals for the
/// axes' spans, the axis descriptions, font sizes (labels, descriptions) and the
/// grey levels of the light and bold grid lines.
pub(super) fn grid<'a, DB>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    desc: (&str, &str),
    span: (f64, f64),
    font: (u32, u32),
    grey: (u8, u8),
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
{
    let xf = move |v: &f64| tick(*v, span.0);
    let yf = move |v: &f64| tick(*v, span.1);
    chart
        .configure_mesh()
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .x_desc(desc.0)
        .y_desc(desc.1)
        .label_style(("sans-serif", font.0))
        .axis_desc_style(("sans-serif", font.1))
        .light_line_style(RGBColor(grey.0, grey.0, grey.0))
        .bold_line_style(RGBColor(grey.1, grey.1, grey.1))
        .draw()
        .map_err(de)
}

/// The fonts and grid lines of a chart's mesh in the house style.
#[cfg(test)]
mod tests {
    use super::*;

    /// A scene without loading boundaries is drawn against time with its
    /// energies; one boundary force or displacement makes it a loading curve.
    #[test]
    fn scenes_without_loading_draw_energies_against_time() {
        let free: Vec<HistoryRow> = (0..3)
            .map(|k| HistoryRow {
                step: k,
                time: k as f64 * 1e-5,
                kinetic_energy: 4.0 - k as f64,
                internal_energy: k as f64 * 1.01,
                ..HistoryRow::default()
            })
            .collect();
        assert!(!has_loading(&free));
        let info = RunInfo {
            case: "free".into(),
            ..RunInfo::default()
        };
        let c = curves_of(&info, &free);
        assert_eq!(c.x_desc, "time (µs)");
        assert_eq!(c.series[0].name, "kinetic + internal");
        // The sum of the last row, 2 + 2.02 J, against the first 4 J.
        assert_eq!(c.series[0].points[2], (20.0, 4.02));
        assert!(
            c.title.ends_with("changed by +5.00e-3 of its start"),
            "{}",
            c.title
        );
        assert!(c.peak.is_none());

        let mut loaded = free.clone();
        loaded[1].force_top = 1.0;
        assert!(has_loading(&loaded));
        assert_eq!(curves_of(&info, &loaded).x_desc, "nominal axial strain (%)");
    }
}
