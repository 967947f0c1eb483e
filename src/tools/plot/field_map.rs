//! A per-particle field of one snapshot drawn as a map: every particle a filled
//! square of the lattice spacing, coloured by the caller, with equal aspect ratio.
//! 2-D scenes give one panel (x-y); 3-D scenes give three slices through the
//! specimen's centre, normal to x, y and z (one particle layer each: the lattice
//! layer nearest the centre, |r_a − layer| < dx/4 in the reference
//! configuration), side by side at one common scale, like the thesis' figure 9-5.
//! The damage maps and the mineral maps are both drawn through here.

use super::{de, SnapshotParticles};
use anyhow::{bail, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

pub(super) const MAP_MARGIN: u32 = 12;
const MAP_XLABEL: u32 = 48;
const MAP_YLABEL: u32 = 64;
/// Height of the caption above each panel of a 3-D map.
const CAPTION: u32 = 26;
/// Pixels of the longest side of the plotting areas: one panel, three panels.
const PIXELS_ONE: f64 = 820.0;
const PIXELS_THREE: f64 = 560.0;

/// The platen (prescribed) particles' colour.
pub(super) const PLATEN: RGBColor = RGBColor(120, 140, 170);

/// Which particles a panel shows, and in which plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum View {
    /// A 2-D scene: all particles, in x-y.
    Plane,
    /// A 3-D scene: the particle layer nearest the centre, normal to this axis.
    Slice(usize),
}

const AXIS: [&str; 3] = ["x", "y", "z"];

impl View {
    /// The views of a scene: one plane, or the three centre slices.
    pub(super) fn of(planar: bool) -> Vec<View> {
        if planar {
            vec![View::Plane]
        } else {
            vec![View::Slice(0), View::Slice(1), View::Slice(2)]
        }
    }

    /// The in-plane axes (horizontal, vertical).
    fn axes(self) -> (usize, usize) {
        match self {
            View::Plane | View::Slice(2) => (0, 1),
            View::Slice(0) => (1, 2),
            _ => (0, 2),
        }
    }

    /// The axis labels in `unit`: the load axis (y in 2-D, z in 3-D) says so.
    fn descs(self, unit: &str) -> (String, String) {
        let (u, v) = self.axes();
        let load = if self == View::Plane { 1 } else { 2 };
        let desc = |a: usize| {
            if a == load {
                format!("{} ({unit}), load axis", AXIS[a])
            } else {
                format!("{} ({unit})", AXIS[a])
            }
        };
        (desc(u), desc(v))
    }
}

/// One panel: a plane of particles, framed.
pub(super) struct Panel {
    /// Above the panel (3-D: which slice), or empty.
    pub caption: String,
    pub x_desc: String,
    pub y_desc: String,
    /// In the panel's length unit (`units::readable` of the specimen's extent,
    /// mm for a rock specimen).
    pub xr: (f64, f64),
    pub yr: (f64, f64),
    /// plotting area, pixels
    pub px: (u32, u32),
    /// side of a particle's square, in the length unit
    pub side: f64,
    /// (u, v) in the length unit and colour, in drawing order
    pub points: Vec<(f64, f64, RGBColor)>,
    /// particles of the plane that fell outside the frame
    pub outside: usize,
}

/// What is drawn beside the panels.
pub(super) enum Legend {
    /// The damage colour bar, and the platen swatch with its name when there are
    /// platen particles.
    DamageBar { platen: Option<&'static str> },
    /// A heading and one swatch per entry.
    Swatches {
        heading: String,
        items: Vec<(RGBColor, String)>,
    },
}

impl Legend {
    fn width(&self) -> u32 {
        match self {
            Legend::DamageBar { .. } => 150,
            Legend::Swatches { heading, items } => {
                // About 8 pixels a character of the 14-point font.
                let chars = items
                    .iter()
                    .map(|(_, t)| t.chars().count() + 4)
                    .chain(std::iter::once(heading.chars().count()))
                    .max()
                    .unwrap_or(10);
                (chars as u32 * 8 + 30).clamp(150, 360)
            }
        }
    }
}

/// A whole map: a heading, its panels side by side, and a legend.
pub(super) struct FieldMap {
    pub title: String,
    pub subtitle: Vec<String>,
    pub panels: Vec<Panel>,
    pub legend: Legend,
    pub size: (u32, u32),
}

impl FieldMap {
    /// A map sized for its panels, heading and legend.
    pub(super) fn new(
        title: String,
        subtitle: Vec<String>,
        panels: Vec<Panel>,
        legend: Legend,
    ) -> FieldMap {
        let size = map_size(&panels, subtitle.len(), &legend);
        FieldMap {
            title,
            subtitle,
            panels,
            legend,
            size,
        }
    }
}

/// How a particle is drawn: its colour and its drawing order (higher on top),
/// or `None` to leave it out.
pub(super) type Paint<'a> = &'a dyn Fn(usize) -> Option<(RGBColor, f64)>;

/// A particle as drawn: (u, v) now and in the reference configuration, in the length unit, its
/// colour and order.
type Drawn = ((f64, f64), (f64, f64), RGBColor, f64);

fn extent(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    })
}

/// The particles of one view (indices), and for a slice the layer's coordinate
/// (m): the reference coordinate nearest the centre of the reference extent.
pub(super) fn select(reference: &[[f64; 3]], spacing: f64, view: View) -> (Vec<usize>, f64) {
    let finite = |i: &usize| reference[*i].iter().all(|c| c.is_finite());
    let all = (0..reference.len()).filter(finite);
    let View::Slice(a) = view else {
        return (all.collect(), f64::NAN);
    };
    let (lo, hi) = extent(all.clone().map(|i| reference[i][a]));
    let c = 0.5 * (lo + hi);
    let layer = all
        .clone()
        .map(|i| reference[i][a])
        .min_by(|p, q| (p - c).abs().total_cmp(&(q - c).abs()))
        .unwrap_or(c);
    let chosen = all
        .filter(|i| (reference[*i][a] - layer).abs() < 0.25 * spacing)
        .collect();
    (chosen, layer)
}

/// The length unit of the pictures of a specimen whose reference positions are
/// `refs`: a readable prefix of its largest coordinate (mm for a rock
/// specimen). (factor from m, label)
pub(super) fn length_unit(refs: &[[f64; 3]]) -> (f64, String) {
    let max = refs
        .iter()
        .flat_map(|x| x.iter())
        .filter(|c| c.is_finite())
        .fold(0.0f64, |m, c| m.max(c.abs()));
    super::units::readable(max, "m")
}

/// The panels of `p` (one per view), coloured by `paint`, at one common pixel
/// scale. `reference`: draw the particles where they started (a map of the
/// initial microstructure), else where they are now, framed on the specimen (no
/// farther than a quarter of its size beyond where it started, so a few flung
/// fragments do not shrink it to a dot).
pub(super) fn panels(
    p: &SnapshotParticles,
    spacing: f64,
    reference: bool,
    paint: Paint,
) -> Result<Vec<Panel>> {
    let planar = p.x.iter().all(|x| x[2].abs() <= 1e-12);
    let refs = p.x0.as_ref().unwrap_or(&p.x);
    let views = View::of(planar);
    let (lf, lu) = length_unit(refs);
    let side = spacing * lf;
    // Per view: the frame, and the particles drawn.
    let mut framed = Vec::new();
    for &view in &views {
        let (idx, layer) = select(refs, spacing, view);
        let (u, v) = view.axes();
        let mut drawn: Vec<Drawn> = idx
            .into_iter()
            .filter(|i| p.x[*i].iter().all(|c| c.is_finite()))
            .filter_map(|i| {
                let (color, order) = paint(i)?;
                let r = refs[i];
                let x = if reference { r } else { p.x[i] };
                Some(((x[u] * lf, x[v] * lf), (r[u] * lf, r[v] * lf), color, order))
            })
            .collect();
        if drawn.is_empty() {
            bail!("no particles to draw (all positions non-finite, or none in the slice)");
        }
        drawn.sort_by(|a, b| a.3.total_cmp(&b.3));
        let (r0, r1) = (
            extent(drawn.iter().map(|q| q.1 .0)),
            extent(drawn.iter().map(|q| q.1 .1)),
        );
        let reach = 0.25 * (r0.1 - r0.0).max(r1.1 - r1.0);
        let frame = |now: (f64, f64), r: (f64, f64)| {
            (now.0.max(r.0 - reach) - side, now.1.min(r.1 + reach) + side)
        };
        let xr = frame(extent(drawn.iter().map(|q| q.0 .0)), r0);
        let yr = frame(extent(drawn.iter().map(|q| q.0 .1)), r1);
        framed.push((view, layer, drawn, xr, yr));
    }
    let longest = framed
        .iter()
        .map(|f| (f.3 .1 - f.3 .0).max(f.4 .1 - f.4 .0))
        .fold(0.0f64, f64::max);
    let pixels = if planar { PIXELS_ONE } else { PIXELS_THREE };
    // Equal aspect: one pixel scale for both axes and all panels.
    let scale = pixels / longest;
    Ok(framed
        .into_iter()
        .map(|(view, layer, drawn, xr, yr)| {
            let inside = |q: &(f64, f64)| q.0 >= xr.0 && q.0 <= xr.1 && q.1 >= yr.0 && q.1 <= yr.1;
            let points: Vec<(f64, f64, RGBColor)> = drawn
                .iter()
                .filter(|q| inside(&q.0))
                .map(|q| (q.0 .0, q.0 .1, q.2))
                .collect();
            let outside = drawn.len() - points.len();
            let px = (
                (((xr.1 - xr.0) * scale).round() as u32).max(200),
                (((yr.1 - yr.0) * scale).round() as u32).max(200),
            );
            // Widen the data range to fill any minimum-size padding, keeping the
            // scale.
            let widen = |r: (f64, f64), px: u32| {
                let c = 0.5 * (r.0 + r.1);
                let half = 0.5 * px as f64 / scale;
                (c - half, c + half)
            };
            let (x_desc, y_desc) = view.descs(&lu);
            let caption = match view {
                View::Plane => String::new(),
                View::Slice(a) => {
                    let (u, v) = view.axes();
                    format!(
                        "normal to {}: {} = {:.1} {lu}, the {}-{} plane",
                        AXIS[a],
                        AXIS[a],
                        layer * lf,
                        AXIS[u],
                        AXIS[v]
                    )
                }
            };
            Panel {
                caption,
                x_desc,
                y_desc,
                xr: widen(xr, px.0),
                yr: widen(yr, px.1),
                px,
                side,
                points,
                outside,
            }
        })
        .collect())
}

/// Height of the heading: a title line and the subtitle lines.
fn heading_height(subtitle_lines: usize) -> u32 {
    36 + 22 * subtitle_lines as u32
}

/// The picture's size for these panels, heading and legend.
fn map_size(panels: &[Panel], subtitle_lines: usize, legend: &Legend) -> (u32, u32) {
    let caption = if panels.iter().any(|p| !p.caption.is_empty()) {
        CAPTION
    } else {
        0
    };
    let w: u32 = panels
        .iter()
        .map(|p| p.px.0 + 2 * MAP_MARGIN + MAP_YLABEL)
        .sum();
    let h = panels.iter().map(|p| p.px.1).max().unwrap_or(200);
    (
        w + legend.width(),
        h + 2 * MAP_MARGIN + MAP_XLABEL + caption + heading_height(subtitle_lines),
    )
}

/// Draw a title (20 pt) and subtitle lines (15 pt) at the top left of `root`.
pub(super) fn draw_heading<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &[String],
) -> Result<u32>
where
    DB::ErrorType: 'static,
{
    let x = MAP_MARGIN as i32 + 4;
    root.draw(&Text::new(
        title.to_string(),
        (x, 8),
        ("sans-serif", 20).into_font(),
    ))
    .map_err(de)?;
    for (k, line) in subtitle.iter().enumerate() {
        root.draw(&Text::new(
            line.clone(),
            (x, 34 + 22 * k as i32),
            ("sans-serif", 15).into_font(),
        ))
        .map_err(de)?;
    }
    Ok(heading_height(subtitle.len()))
}

pub(super) fn draw_field_map<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    m: &FieldMap,
) -> Result<()>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(de)?;
    let top = draw_heading(root, &m.title, &m.subtitle)?;
    let body = root.margin(top, 0, 0, 0);
    let (w, _) = body.dim_in_pixel();
    let (mut rest, legend_area) = body.split_horizontally(w.saturating_sub(m.legend.width()));
    for p in &m.panels {
        let (area, right) = rest.split_horizontally(p.px.0 + 2 * MAP_MARGIN + MAP_YLABEL);
        rest = right;
        draw_panel(&area, p)?;
    }
    draw_legend(&legend_area, &m.legend)
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let area = if p.caption.is_empty() {
        area.clone()
    } else {
        area.draw(&Text::new(
            p.caption.clone(),
            ((MAP_MARGIN + MAP_YLABEL) as i32, 4),
            ("sans-serif", 15).into_font(),
        ))
        .map_err(de)?;
        area.margin(CAPTION, 0, 0, 0)
    };
    let (_, h) = area.dim_in_pixel();
    // Keep the panel's own height (equal aspect) when a taller one sets the row's.
    let (area, _) = area.split_vertically((p.px.1 + 2 * MAP_MARGIN + MAP_XLABEL).min(h.max(1)));
    let mut chart = ChartBuilder::on(&area)
        .margin(MAP_MARGIN)
        .x_label_area_size(MAP_XLABEL)
        .y_label_area_size(MAP_YLABEL)
        .build_cartesian_2d(p.xr.0..p.xr.1, p.yr.0..p.yr.1)
        .map_err(de)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(p.x_desc.as_str())
        .y_desc(p.y_desc.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(de)?;
    let half = 0.5 * p.side;
    chart
        .draw_series(p.points.iter().map(|&(u, v, c)| {
            Rectangle::new([(u - half, v - half), (u + half, v + half)], c.filled())
        }))
        .map_err(de)?;
    Ok(())
}

fn draw_legend<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, legend: &Legend) -> Result<()>
where
    DB::ErrorType: 'static,
{
    let label = ("sans-serif", 14).into_font();
    let swatch = |y: i32, color: RGBColor, text: &str| -> Result<()> {
        area.draw(&Rectangle::new([(14, y), (40, y + 16)], color.filled()))
            .map_err(de)?;
        area.draw(&Text::new(text.to_string(), (48, y), label.clone()))
            .map_err(de)?;
        Ok(())
    };
    match legend {
        Legend::Swatches { heading, items } => {
            let y0 = (MAP_MARGIN + 26) as i32;
            area.draw(&Text::new(heading.clone(), (10, y0 - 22), label.clone()))
                .map_err(de)?;
            for (k, (color, text)) in items.iter().enumerate() {
                swatch(y0 + 26 * k as i32, *color, text)?;
            }
            Ok(())
        }
        Legend::DamageBar { platen } => {
            let (_, bh) = area.dim_in_pixel();
            let (x0, x1) = (14i32, 40i32);
            let (y0, y1) = (
                (MAP_MARGIN + 26) as i32,
                (bh as i32
                    - (MAP_MARGIN + MAP_XLABEL) as i32
                    - if platen.is_some() { 40 } else { 0 })
                .max(80),
            );
            area.draw(&Text::new("damage D", (x0 - 4, y0 - 22), label.clone()))
                .map_err(de)?;
            let steps = (y1 - y0).max(1);
            for k in 0..steps {
                let d = 1.0 - k as f64 / steps as f64;
                area.draw(&Rectangle::new(
                    [(x0, y0 + k), (x1, y0 + k + 1)],
                    super::damage_color(d).filled(),
                ))
                .map_err(de)?;
            }
            area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
                .map_err(de)?;
            for (d, text) in [
                (1.0, "1 failed"),
                (0.75, "0.75"),
                (0.5, "0.5"),
                (0.25, "0.25"),
                (0.0, "0 intact"),
            ] {
                let y = y1 - ((y1 - y0) as f64 * d).round() as i32;
                area.draw(&PathElement::new(
                    vec![(x1, y), (x1 + 5, y)],
                    BLACK.stroke_width(1),
                ))
                .map_err(de)?;
                area.draw(&Text::new(text, (x1 + 8, y - 8), label.clone()))
                    .map_err(de)?;
            }
            if let Some(name) = platen {
                swatch(y1 + 18, PLATEN, name)?;
            }
            Ok(())
        }
    }
}
