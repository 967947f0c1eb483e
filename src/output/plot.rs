//! `rocksph plot OUT_DIR`: the pictures of a finished run, drawn with plotters
//! from the files the run wrote (DESIGN.md "Output folder"), into `OUT_DIR/plots/`.
//!
//! - `curves.png` (and/or `.svg`): from `history.csv`, the axial stress of the top
//!   and bottom boundaries and their average against the nominal strain (MPa
//!   against %), or for Brazilian scenes (`summary.json` has `tensile_strength`)
//!   the boundary forces against the approach of the loading arcs (kN against mm
//!   or µm), with the damaged and failed particle counts on a second y axis.
//!   Scenes without loading boundaries (no boundary displacement or force in the
//!   history: the rubber rings, an impact) get the kinetic, internal and total
//!   energy against time instead, with the same counts.
//! - `damage_<step>.png` (and/or `.svg`, the step zero-padded to 8 digits like
//!   the snapshots' names): for chosen snapshots in `vtk/` (their
//!   times from the `.pvd` series), every particle as a filled square of the
//!   lattice spacing at its current position, coloured by damage D (light grey =
//!   intact, through orange, to dark red = failed), platen particles blue-grey,
//!   equal aspect ratio, so cracks show as in the thesis' damage figures (and open
//!   cracks as white gaps). 3-D scenes: three slices through the centre, normal
//!   to x, y and z, one particle layer each ([`damage_map`], [`field_map`]).
//! - `overview.png` (and/or `.svg`): the curves beside the last damage map drawn.
//! - Heterogeneous runs, from the first snapshot (the initial state):
//!   `minerals.png` when the specimen has more than one material (the mineral
//!   map, 2-D or three 3-D slices, thesis fig. 9-5; [`mineral_map`]), and
//!   `strength_histogram.png` with `strength_histogram.csv` when the strength
//!   factors vary (one histogram per mineral beside its Weibull density, thesis
//!   fig. 9-6; [`histogram`]).
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (plotters'
//! `ab_glyph` path), so the pictures need no fonts on the machine. (plotters
//! 0.3.7 places bitmap glyphs without their left side bearing, so the letter
//! spacing of the PNGs is a little uneven; the SVGs leave text to the viewer.)

mod damage_map;
mod field_map;
mod histogram;
mod mineral_map;
mod units;

pub use damage_map::damage_color;
pub use histogram::weibull_pdf;
pub use mineral_map::mineral_color;

use crate::output::history::{self, HistoryRow};
use crate::output::summary::MaterialEntry;
use anyhow::{anyhow, bail, Context, Result};
use field_map::{draw_field_map, FieldMap};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::str::FromStr;

/// Which files to write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Png,
    Svg,
    Both,
}

impl FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "png" => Ok(Format::Png),
            "svg" => Ok(Format::Svg),
            "both" => Ok(Format::Both),
            other => Err(format!("unknown format '{other}': use png, svg or both")),
        }
    }
}

impl Format {
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            Format::Png => &["png"],
            Format::Svg => &["svg"],
            Format::Both => &["png", "svg"],
        }
    }
}

/// Which snapshots get a damage map.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Snapshots {
    All,
    Last,
    /// These steps (each must have a snapshot).
    Steps(Vec<u64>),
}

impl FromStr for Snapshots {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "all" => Ok(Snapshots::All),
            "last" => Ok(Snapshots::Last),
            list => {
                let steps = list
                    .split(',')
                    .filter(|t| !t.trim().is_empty())
                    .map(|t| {
                        t.trim().parse::<u64>().map_err(|_| {
                            format!(
                                "'{}' is not a step number (use all, last or STEP,STEP,...)",
                                t.trim()
                            )
                        })
                    })
                    .collect::<std::result::Result<Vec<u64>, String>>()?;
                if steps.is_empty() {
                    return Err("no snapshot steps given (use all, last or STEP,STEP,...)".into());
                }
                Ok(Snapshots::Steps(steps))
            }
        }
    }
}

/// Options of [`plot`].
#[derive(Debug, Clone)]
pub struct PlotOptions {
    pub snapshots: Snapshots,
    pub format: Format,
}

impl Default for PlotOptions {
    fn default() -> Self {
        PlotOptions {
            snapshots: Snapshots::All,
            format: Format::Png,
        }
    }
}

/// One snapshot of the series: its step, time (s) and file.
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotEntry {
    pub step: u64,
    pub time: f64,
    pub path: PathBuf,
}

/// The particle fields a damage map needs, read from one `.vtu`.
#[derive(Debug, Clone, Default)]
pub struct SnapshotParticles {
    /// current positions, m
    pub x: Vec<[f64; 3]>,
    /// reference positions x - displacement, m (when the snapshot has the
    /// `displacement` field)
    pub x0: Option<Vec<[f64; 3]>>,
    /// D in [0, 1]
    pub damage: Vec<f64>,
    /// 0 specimen, 1 top boundary, 2 bottom boundary
    pub group: Vec<u32>,
    /// material (mineral) id; 0 when the snapshot has no `material` field
    pub material: Vec<u32>,
    /// the heterogeneity factor w (when the snapshot has `strength_factor`)
    pub strength_factor: Option<Vec<f64>>,
}

/// The headline numbers of `summary.json` the pictures use (all optional: a run
/// that was killed has none).
#[derive(Debug, Clone, Default)]
struct RunInfo {
    case: String,
    backend: String,
    peak_stress: Option<f64>,
    strain_at_peak: Option<f64>,
    peak_force: Option<f64>,
    tensile_strength: Option<f64>,
    spacing: Option<f64>,
    /// the materials by id (heterogeneous runs)
    materials: Vec<MaterialEntry>,
}

impl RunInfo {
    /// "case (backend)" for the titles.
    fn title_case(&self) -> String {
        if self.backend.is_empty() {
            self.case.clone()
        } else {
            format!("{} ({})", self.case, self.backend)
        }
    }

    fn material(&self, id: u32) -> Option<&MaterialEntry> {
        self.materials.iter().find(|m| m.id == id)
    }

    /// The material's name from `summary.json`, else "material ID".
    fn material_name(&self, id: u32) -> String {
        self.material(id)
            .map(|m| m.name.clone())
            .unwrap_or_else(|| format!("material {id}"))
    }
}

fn read_info(out_dir: &Path) -> Result<RunInfo> {
    let fallback = out_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".into());
    let path = out_dir.join("summary.json");
    if !path.exists() {
        eprintln!(
            "warning: {} not found; titles show the folder name only",
            path.display()
        );
        return Ok(RunInfo {
            case: fallback,
            ..RunInfo::default()
        });
    }
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not valid JSON", path.display()))?;
    let num = |k: &str| v.get(k).and_then(|x| x.as_f64()).filter(|x| x.is_finite());
    let s = |k: &str| v.get(k).and_then(|x| x.as_str()).map(str::to_string);
    Ok(RunInfo {
        case: s("case").unwrap_or(fallback),
        backend: s("backend").unwrap_or_default(),
        peak_stress: num("peak_stress"),
        strain_at_peak: num("strain_at_peak"),
        peak_force: num("peak_force"),
        tensile_strength: num("tensile_strength"),
        spacing: num("spacing").filter(|h| *h > 0.0),
        materials: match v.get("materials") {
            Some(m) => serde_json::from_value(m.clone())
                .with_context(|| format!("{}: 'materials' is malformed", path.display()))?,
            None => Vec::new(),
        },
    })
}

/// Draw every picture of the run in `out_dir` into `out_dir/plots/`; returns the
/// files written.
pub fn plot(out_dir: &Path, opts: &PlotOptions) -> Result<Vec<PathBuf>> {
    if !out_dir.is_dir() {
        bail!(
            "output folder {} does not exist (run a case with --out {} first)",
            out_dir.display(),
            out_dir.display()
        );
    }
    register_fonts()?;
    let info = read_info(out_dir)?;
    let hist_path = out_dir.join("history.csv");
    if !hist_path.exists() {
        bail!(
            "{} not found: is {} a run's output folder?",
            hist_path.display(),
            out_dir.display()
        );
    }
    let rows =
        history::read(&hist_path).with_context(|| format!("reading {}", hist_path.display()))?;
    if rows.is_empty() {
        bail!("{} has a header but no rows", hist_path.display());
    }
    let plots = out_dir.join("plots");
    std::fs::create_dir_all(&plots).with_context(|| format!("creating {}", plots.display()))?;
    let mut written = Vec::new();

    let curves = curves_of(&info, &rows);
    for ext in opts.format.extensions() {
        let path = plots.join(format!("curves.{ext}"));
        render(&path, CURVES_SIZE, &curves)
            .with_context(|| format!("drawing {}", path.display()))?;
        written.push(path);
    }

    let vtk_dir = out_dir.join("vtk");
    let all = list_snapshots(&vtk_dir, &info.case, &rows)?;
    let chosen: Vec<&SnapshotEntry> = match &opts.snapshots {
        Snapshots::All => all.iter().collect(),
        Snapshots::Last => all.last().into_iter().collect(),
        Snapshots::Steps(steps) => {
            let mut v = Vec::new();
            for s in steps {
                let e = all.iter().find(|e| e.step == *s).ok_or_else(|| {
                    anyhow!(
                        "no snapshot at step {s} in {}; the snapshots are at steps {}",
                        vtk_dir.display(),
                        all.iter()
                            .map(|e| e.step.to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                })?;
                v.push(e);
            }
            v
        }
    };
    // The initial microstructure, from the first snapshot.
    if let Some(first) = all.first() {
        written.extend(initial_state_pictures(&info, first, &plots, opts.format)?);
    }
    let mut last_map = None;
    for snap in chosen {
        let particles = read_snapshot(&snap.path)?;
        let map = damage_map::damage_map_of(&info, &rows, snap, &particles)
            .with_context(|| format!("damage map of {}", snap.path.display()))?;
        for ext in opts.format.extensions() {
            let path = plots.join(format!("damage_{:08}.{ext}", snap.step));
            render(&path, map.size, &map).with_context(|| format!("drawing {}", path.display()))?;
            written.push(path);
        }
        last_map = Some(map);
    }
    // The curves beside the last map drawn, in one picture.
    if let Some(map) = last_map {
        let overview = Overview { curves, map };
        for ext in opts.format.extensions() {
            let path = plots.join(format!("overview.{ext}"));
            render(&path, overview.size(), &overview)
                .with_context(|| format!("drawing {}", path.display()))?;
            written.push(path);
        }
    }
    Ok(written)
}

/// `minerals.*` and `strength_histogram.*` (with its `.csv`) of the first
/// snapshot, for runs with more than one material / varying strength factors.
fn initial_state_pictures(
    info: &RunInfo,
    first: &SnapshotEntry,
    plots: &Path,
    format: Format,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let p = read_snapshot(&first.path)?;
    if first.step != 0 {
        eprintln!(
            "warning: the first snapshot is at step {}, not 0; the mineral map and the \
             strength histograms are drawn from it",
            first.step
        );
    }
    let materials = mineral_map::specimen_counts(&p)
        .iter()
        .filter(|c| **c > 0)
        .count();
    if materials > 1 {
        let map = mineral_map::mineral_map_of(info, first, &p)
            .with_context(|| format!("mineral map of {}", first.path.display()))?;
        for ext in format.extensions() {
            let path = plots.join(format!("minerals.{ext}"));
            render(&path, map.size, &map).with_context(|| format!("drawing {}", path.display()))?;
            written.push(path);
        }
    }
    if let Some(h) = histogram::histograms_of(info, first, &p)
        .with_context(|| format!("strength histograms of {}", first.path.display()))?
    {
        let csv = plots.join("strength_histogram.csv");
        crate::output::write_atomic(&csv, h.csv().as_bytes())?;
        written.push(csv);
        for ext in format.extensions() {
            let path = plots.join(format!("strength_histogram.{ext}"));
            render(&path, h.size(), &h).with_context(|| format!("drawing {}", path.display()))?;
            written.push(path);
        }
    }
    Ok(written)
}

// ---------------------------------------------------------------------------
// fonts, backends

/// Register the embedded DejaVu Sans as plotters' "sans-serif" (once).
pub(crate) fn register_fonts() -> Result<()> {
    static ONCE: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    let ok = *ONCE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .is_ok()
            && plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold())
                .is_ok()
    });
    if ok {
        Ok(())
    } else {
        bail!("the embedded DejaVu Sans font did not load")
    }
}

pub(crate) fn de<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("{e}")
}

/// Something drawn onto any plotters backend.
pub(crate) trait Picture {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static;
}

/// Draw `pic` onto a PNG or SVG file chosen by the path's extension, atomically
/// (issue 7): drawn into `.NAME.tmp.EXT` beside it (the extension picks the
/// encoder), then renamed over `path`; the temporary file is removed on failure.
pub(crate) fn render<P: Picture>(path: &Path, size: (u32, u32), pic: &P) -> Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("png");
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("plot");
    let tmp = path.with_file_name(format!(".{stem}.tmp.{ext}"));
    let drawn = (|| -> Result<()> {
        if ext == "svg" {
            let root = SVGBackend::new(&tmp, size).into_drawing_area();
            pic.draw(&root)?;
            root.present().map_err(de)?;
        } else {
            let root = BitMapBackend::new(&tmp, size).into_drawing_area();
            pic.draw(&root)?;
            root.present().map_err(de)?;
        }
        Ok(())
    })();
    let done = drawn.and_then(|()| {
        std::fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    });
    if done.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    done.with_context(|| format!("writing {}", path.display()))
}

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
struct Overview {
    curves: Curves,
    map: FieldMap,
}

impl Overview {
    fn size(&self) -> (u32, u32) {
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

const CURVES_SIZE: (u32, u32) = (1000, 640);

struct Series {
    name: String,
    color: RGBColor,
    width: u32,
    dashed: bool,
    points: Vec<(f64, f64)>,
}

struct Curves {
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

fn curves_of(info: &RunInfo, rows: &[HistoryRow]) -> Curves {
    if !has_loading(rows) {
        return energy_curves(info, rows);
    }
    let brazilian = info.tensile_strength.is_some();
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
        let sigma_t = info
            .tensile_strength
            .map(|t| format!(", σt = 2P/(πDt) = {:.2} MPa", t * 1e-6))
            .unwrap_or_default();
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
        let x = |r: &HistoryRow| r.strain * 100.0;
        let series = vec![
            line("average", AVG, 4, &|r| (x(r), r.stress_avg * 1e-6)),
            line("top", TOP, 2, &|r| (x(r), r.stress_top * 1e-6)),
            line("bottom", BOTTOM, 2, &|r| (x(r), r.stress_bottom * 1e-6)),
        ];
        let peak = match (info.peak_stress, info.strain_at_peak) {
            (Some(s), Some(e)) => Some((e * 100.0, s * 1e-6)),
            _ => series[0]
                .points
                .iter()
                .copied()
                .max_by(|a, b| a.1.total_cmp(&b.1)),
        };
        let p = peak
            .map(|(e, s)| format!(": peak {s:.1} MPa at strain {e:.3} %"))
            .unwrap_or_default();
        (
            format!("{case}{p}"),
            "nominal axial strain (%)".to_string(),
            "axial stress (MPa, compression positive)".to_string(),
            series,
            peak,
        )
    };
    let xf = |r: &HistoryRow| {
        if brazilian {
            approach(r) * ascale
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
fn grid<'a, DB>(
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
pub(crate) fn house_mesh<'m, 'a, 'b, X, Y, XT, YT, DB>(
    m: &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB>,
) -> &'m mut plotters::chart::MeshStyle<'a, 'b, X, Y, DB>
where
    X: Ranged<ValueType = XT> + plotters::coord::ranged1d::ValueFormatter<XT>,
    Y: Ranged<ValueType = YT> + plotters::coord::ranged1d::ValueFormatter<YT>,
    DB: DrawingBackend,
{
    m.label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(210, 210, 210))
}

/// The legend box of a chart in the house style.
pub(crate) fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font: u32,
) -> Result<()>
where
    DB: DrawingBackend + 'a,
    DB::ErrorType: 'static,
    CT: plotters::coord::CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", font))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(150, 150, 150))
        .draw()
        .map_err(de)
}

// ---------------------------------------------------------------------------
// snapshots

/// Step number of `snapshot_<step>.vtu`.
fn step_of_name(name: &str) -> Option<u64> {
    name.strip_prefix("snapshot_")?
        .strip_suffix(".vtu")?
        .parse()
        .ok()
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The value of `attr="..."` in one XML tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Parse the `<DataSet timestep=".." file=".."/>` entries of a `.pvd`.
fn parse_pvd(text: &str) -> Result<Vec<(f64, String)>> {
    let mut out = Vec::new();
    for (k, chunk) in text.split("<DataSet").skip(1).enumerate() {
        let tag = chunk.split('>').next().unwrap_or("");
        let tag = format!(" {}", tag.trim_start());
        let t = attr(&tag, "timestep").ok_or_else(|| anyhow!("entry {} has no timestep", k + 1))?;
        let time: f64 = t
            .trim()
            .parse()
            .map_err(|_| anyhow!("entry {}: timestep '{t}' is not a number", k + 1))?;
        let file = attr(&tag, "file").ok_or_else(|| anyhow!("entry {} has no file", k + 1))?;
        out.push((time, xml_unescape(file)));
    }
    Ok(out)
}

/// The snapshots in `vtk_dir`, sorted by step: from the `.pvd` series when there
/// is one (`<case>.pvd` first), else every `snapshot_<step>.vtu` with its time
/// from the history.
pub fn list_snapshots(
    vtk_dir: &Path,
    case: &str,
    rows: &[HistoryRow],
) -> Result<Vec<SnapshotEntry>> {
    if !vtk_dir.is_dir() {
        bail!(
            "no snapshots: {} does not exist (set output.vtk_every > 0 in the case)",
            vtk_dir.display()
        );
    }
    let mut pvds = Vec::new();
    let mut vtus = Vec::new();
    for e in std::fs::read_dir(vtk_dir).with_context(|| format!("listing {}", vtk_dir.display()))? {
        let e = e.with_context(|| format!("listing {}", vtk_dir.display()))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.ends_with(".pvd") {
            pvds.push(e.path());
        } else if let Some(step) = step_of_name(&name) {
            vtus.push((step, e.path()));
        }
    }
    pvds.sort();
    let preferred = vtk_dir.join(format!("{case}.pvd"));
    let pvd = if pvds.contains(&preferred) {
        Some(preferred)
    } else {
        pvds.first().cloned()
    };
    let mut entries = Vec::new();
    if let Some(pvd) = pvd {
        let text =
            std::fs::read_to_string(&pvd).with_context(|| format!("reading {}", pvd.display()))?;
        let list = parse_pvd(&text).with_context(|| format!("parsing {}", pvd.display()))?;
        for (k, (time, file)) in list.into_iter().enumerate() {
            let path = vtk_dir.join(&file);
            if !path.exists() {
                eprintln!(
                    "warning: {} names {file}, which does not exist; skipped",
                    pvd.display()
                );
                continue;
            }
            let name = Path::new(&file)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let step = step_of_name(&name).unwrap_or(k as u64);
            entries.push(SnapshotEntry { step, time, path });
        }
    } else {
        for (step, path) in vtus {
            let time = rows
                .iter()
                .min_by_key(|r| r.step.abs_diff(step))
                .map(|r| r.time)
                .unwrap_or(f64::NAN);
            entries.push(SnapshotEntry { step, time, path });
        }
    }
    entries.sort_by_key(|e| e.step);
    entries.dedup_by_key(|e| e.step);
    if entries.is_empty() {
        bail!(
            "no snapshots in {} (no .vtu files; set output.vtk_every > 0 in the case)",
            vtk_dir.display()
        );
    }
    Ok(entries)
}

/// Read the positions, damage, group, material and strength factor of every
/// particle from a `.vtu`.
pub fn read_snapshot(path: &Path) -> Result<SnapshotParticles> {
    use vtkio::model::{Attribute, DataSet};
    let vtk = vtkio::Vtk::import(path).map_err(|e| anyhow!("reading {}: {e}", path.display()))?;
    let piece = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => pieces
            .into_iter()
            .next()
            .ok_or_else(|| anyhow!("{} has no piece", path.display()))?
            .into_loaded_piece_data(Some(path))
            .map_err(|e| anyhow!("reading {}: {e}", path.display()))?,
        _ => bail!(
            "{} is not an unstructured grid (.vtu) of particles",
            path.display()
        ),
    };
    let pts: Vec<f64> = piece
        .points
        .cast_into::<f64>()
        .ok_or_else(|| anyhow!("{}: points are not numbers", path.display()))?;
    if pts.len() % 3 != 0 {
        bail!(
            "{}: {} point coordinates is not a multiple of 3",
            path.display(),
            pts.len()
        );
    }
    let n = pts.len() / 3;
    let x: Vec<[f64; 3]> = pts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let field = |name: &str| -> Option<Vec<f64>> {
        piece.data.point.iter().find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => d.data.cast_into::<f64>(),
            _ => None,
        })
    };
    let damage =
        field("damage").ok_or_else(|| anyhow!("{} has no 'damage' point field", path.display()))?;
    if damage.len() != n {
        bail!(
            "{}: {} damage values for {n} particles",
            path.display(),
            damage.len()
        );
    }
    let ids = |name: &str| -> Vec<u32> {
        match field(name) {
            Some(g) if g.len() == n => g.iter().map(|v| *v as u32).collect(),
            _ => vec![0; n],
        }
    };
    let (group, material) = (ids("group"), ids("material"));
    let strength_factor = field("strength_factor").filter(|w| w.len() == n);
    let x0 = match field("displacement") {
        Some(d) if d.len() == 3 * n => Some(
            x.iter()
                .zip(d.chunks_exact(3))
                .map(|(x, u)| [x[0] - u[0], x[1] - u[1], x[2] - u[2]])
                .collect(),
        ),
        _ => None,
    };
    Ok(SnapshotParticles {
        x,
        x0,
        damage,
        group,
        material,
        strength_factor,
    })
}

// ---------------------------------------------------------------------------
// lattice spacing

/// The lattice spacing of a snapshot: from `summary.json`, else the
/// nearest-neighbour distance of the reference positions, else 1 mm.
fn lattice_spacing(info: &RunInfo, p: &SnapshotParticles) -> f64 {
    let spacing = info
        .spacing
        .unwrap_or_else(|| nearest_spacing(p.x0.as_ref().unwrap_or(&p.x)));
    if spacing.is_finite() && spacing > 0.0 {
        spacing
    } else {
        1e-3
    }
}

/// The median distance to the nearest other particle over up to 256 particles
/// spread through the list: the lattice spacing when `summary.json` is missing.
fn nearest_spacing(x: &[[f64; 3]]) -> f64 {
    let n = x.len();
    if n < 2 {
        return f64::NAN;
    }
    let stride = n.div_ceil(256).max(1);
    let mut d: Vec<f64> = (0..n)
        .step_by(stride)
        .map(|i| {
            x.iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, y)| {
                    let r = [y[0] - x[i][0], y[1] - x[i][1], y[2] - x[i][2]];
                    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
                })
                .filter(|r| *r > 0.0 && r.is_finite())
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|r| r.is_finite())
        .collect();
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_parse() {
        assert_eq!("all".parse::<Snapshots>(), Ok(Snapshots::All));
        assert_eq!("Last".parse::<Snapshots>(), Ok(Snapshots::Last));
        assert_eq!(
            "0, 1000,2000".parse::<Snapshots>(),
            Ok(Snapshots::Steps(vec![0, 1000, 2000]))
        );
        assert!("10,x".parse::<Snapshots>().is_err());
        assert!(",".parse::<Snapshots>().is_err());
        assert_eq!("both".parse::<Format>(), Ok(Format::Both));
        assert!("jpg".parse::<Format>().is_err());
    }

    #[test]
    fn pvd_entries() {
        let text = r#"<?xml version="1.0"?>
<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">
  <Collection>
    <DataSet timestep="0e0" group="" part="0" file="snapshot_00000000.vtu"/>
    <DataSet timestep="4.290163821246617e-5" group="" part="0" file="a&amp;b.vtu"/>
  </Collection>
</VTKFile>"#;
        let e = parse_pvd(text).expect("parses");
        assert_eq!(e.len(), 2);
        assert_eq!(e[0], (0.0, "snapshot_00000000.vtu".to_string()));
        assert_eq!(e[1], (4.290163821246617e-5, "a&b.vtu".to_string()));
        assert!(parse_pvd(r#"<DataSet timestep="x" file="a.vtu"/>"#).is_err());
        assert_eq!(step_of_name("snapshot_00001000.vtu"), Some(1000));
        assert_eq!(step_of_name("other.vtu"), None);
    }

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

    #[test]
    fn colour_scale_ends() {
        assert_eq!(damage_color(0.0), RGBColor(212, 212, 212));
        assert_eq!(damage_color(1.0), RGBColor(110, 0, 10));
        assert_eq!(damage_color(2.0), damage_color(1.0));
        assert_eq!(damage_color(f64::NAN), damage_color(1.0));
        // Darker (smaller sum of channels) as damage grows, past the first stop.
        let lum = |c: RGBColor| c.0 as u32 + c.1 as u32 + c.2 as u32;
        assert!(lum(damage_color(0.3)) > lum(damage_color(0.6)));
        assert!(lum(damage_color(0.6)) > lum(damage_color(0.95)));
    }
}
