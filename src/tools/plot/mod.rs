//! `rocksph plot OUT_DIR`: the pictures of a finished run, drawn with plotters
//! from the files the run wrote (DESIGN.md "Output folder"), into `OUT_DIR/plots/`.
//!
//! - `curves.png` (and/or `.svg`): from `history.csv`, the axial stress of the top
//!   and bottom boundaries and their average against the nominal strain (MPa
//!   against %; direct tension, where `summary.json` has `peak_tensile_stress`:
//!   tension and extension positive, the title giving the peak tensile stress),
//!   or for Brazilian scenes (`summary.json` has `peak_nominal_stress` or
//!   `tensile_strength`)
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

mod curves;
mod damage_map;
mod field_map;
mod histogram;
mod mineral_map;
mod render;
mod snapshots;
mod units;
pub mod xy;

pub use damage_map::damage_color;
pub use histogram::weibull_pdf;
pub use mineral_map::mineral_color;
pub use snapshots::{list_snapshots, read_snapshot};

pub(crate) use render::{de, draw_legend, house_mesh, register_fonts, render, Picture};

use crate::output::history::{self, HistoryRow};
use crate::output::summary::MaterialEntry;
use anyhow::{anyhow, bail, Context, Result};
use curves::{curves_of, grid, has_loading, Overview, CURVES_SIZE};
use snapshots::lattice_spacing;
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
#[derive(Debug, Clone, PartialEq)]
pub enum Snapshots {
    All,
    Last,
    /// These steps (each must have a snapshot).
    Steps(Vec<u64>),
    /// The snapshots nearest to these points of the load curve (thesis chapter 8's
    /// fracture sequences): f in (0, 1] where the mean boundary force first
    /// reaches f times its peak (1: the peak), f in [−1, 0) where it has fallen
    /// to |f| times the peak after it.
    Load(Vec<f64>),
}

impl FromStr for Snapshots {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "all" => Ok(Snapshots::All),
            "last" => Ok(Snapshots::Last),
            load if load.starts_with("load:") => {
                let fractions = load["load:".len()..]
                    .split(',')
                    .filter(|t| !t.trim().is_empty())
                    .map(|t| {
                        let f: f64 = t.trim().parse().map_err(|_| {
                            format!("'{}' is not a fraction of the peak load", t.trim())
                        })?;
                        if !f.is_finite() || f == 0.0 || !(-1.0..=1.0).contains(&f) {
                            return Err(format!(
                                "load fraction {f}: allowed (0, 1] before the peak, [-1, 0) after it"
                            ));
                        }
                        Ok(f)
                    })
                    .collect::<std::result::Result<Vec<f64>, String>>()?;
                if fractions.is_empty() {
                    return Err("no load fractions given (e.g. load:0.6,0.8,1,-0.7)".into());
                }
                Ok(Snapshots::Load(fractions))
            }
            list => {
                let steps = list
                    .split(',')
                    .filter(|t| !t.trim().is_empty())
                    .map(|t| {
                        t.trim().parse::<u64>().map_err(|_| {
                            format!(
                                "'{}' is not a step number (use all, last, STEP,STEP,... or load:F,F,...)",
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
    /// Brazilian scenes: 2P/(πDt), a strength only where `tensile_strength` is
    /// given too
    peak_nominal_stress: Option<f64>,
    /// direct tension only (positive)
    peak_tensile_stress: Option<f64>,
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

    /// A Brazilian scene (a loaded disc): `summary.json` has its 2P/(πDt), as
    /// the nominal stress (and as the tensile strength where the material can
    /// fail; older summaries have only that).
    fn brazilian(&self) -> bool {
        self.peak_nominal_stress.is_some() || self.tensile_strength.is_some()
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
        // A damage run that stopped before its strength (`strength_reached:
        // false`) names its nominal stress so; it is still a disc.
        peak_nominal_stress: num("peak_nominal_stress")
            .or_else(|| num("max_nominal_stress_reached")),
        peak_tensile_stress: num("peak_tensile_stress"),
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
        Snapshots::Load(fractions) => {
            let mut v: Vec<&SnapshotEntry> = Vec::new();
            for (f, step) in fractions.iter().zip(load_points(&rows, fractions)?) {
                let e = all
                    .iter()
                    .min_by_key(|e| e.step.abs_diff(step))
                    .ok_or_else(|| anyhow!("no snapshots in {}", vtk_dir.display()))?;
                println!(
                    "load {f}: the curve reaches it at step {step}; nearest snapshot at step {}",
                    e.step
                );
                if !v.iter().any(|x| x.step == e.step) {
                    v.push(e);
                }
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

/// The steps of the history rows at the load fractions of [`Snapshots::Load`]:
/// the load is the mean of the two boundary forces' magnitudes; f > 0 takes the
/// first row at or past f times the peak (before it), f < 0 the first row after
/// the peak at or below |f| times it (an error when the run stopped above it).
pub fn load_points(rows: &[HistoryRow], fractions: &[f64]) -> Result<Vec<u64>> {
    let load = |r: &HistoryRow| 0.5 * (r.force_top.abs() + r.force_bottom.abs());
    let (peak_at, peak) = rows
        .iter()
        .enumerate()
        .map(|(k, r)| (k, load(r)))
        .filter(|(_, l)| l.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or_else(|| anyhow!("the history has no finite boundary force"))?;
    if peak <= 0.0 {
        bail!("the boundary forces are zero throughout: a load fraction needs loading");
    }
    fractions
        .iter()
        .map(|&f| {
            let hit = if f > 0.0 {
                rows[..=peak_at].iter().find(|r| load(r) >= f * peak)
            } else {
                rows[peak_at..].iter().find(|r| load(r) <= -f * peak)
            };
            hit.map(|r| r.step).ok_or_else(|| {
                anyhow!(
                    "load {f}: the run stopped before its force fell to {} of the peak",
                    -f
                )
            })
        })
        .collect()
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

#[derive(clap::Args)]
pub struct Args {
    out_dir: PathBuf,
    /// Snapshots to map: all, last, STEP,STEP,..., or load:F,F,... (the snapshots
    /// nearest to F times the peak force before the peak, F in (0, 1], or to
    /// |F| times it after the peak, F in [-1, 0): e.g. load:0.6,0.8,1,-0.7).
    #[arg(long, default_value = "all")]
    snapshots: Snapshots,
    /// png, svg or both.
    #[arg(long, default_value = "png")]
    format: Format,
}

/// `rocksph plot`: draw the pictures, print the files written.
pub fn execute(args: Args) -> Result<()> {
    let opts = PlotOptions {
        snapshots: args.snapshots,
        format: args.format,
    };
    for f in &plot(&args.out_dir, &opts)? {
        println!("wrote {}", f.display());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::RGBColor;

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
        assert_eq!(
            "load:0.6, 1,-0.7".parse::<Snapshots>(),
            Ok(Snapshots::Load(vec![0.6, 1.0, -0.7]))
        );
        for bad in ["load:", "load:0", "load:1.5", "load:-2", "load:x"] {
            assert!(bad.parse::<Snapshots>().is_err(), "{bad}");
        }
        assert_eq!("both".parse::<Format>(), Ok(Format::Both));
        assert!("jpg".parse::<Format>().is_err());
    }

    /// The load points of a rise to 10 and a fall to 4 (forces 0, 3, 6, 10, 7, 4
    /// at steps 0-50): 0.6 → the first row at ≥ 6 (step 20), 1 → the peak (30),
    /// −0.7 → the first row after the peak at ≤ 7 (40); −0.3 is never reached.
    #[test]
    fn load_points_on_a_curve() {
        let rows: Vec<HistoryRow> = [0.0, 3.0, 6.0, 10.0, 7.0, 4.0]
            .iter()
            .enumerate()
            .map(|(k, f)| HistoryRow {
                step: 10 * k as u64,
                force_top: *f,
                force_bottom: -*f,
                ..HistoryRow::default()
            })
            .collect();
        assert_eq!(
            load_points(&rows, &[0.6, 1.0, -0.7]).expect("points"),
            [20, 30, 40]
        );
        assert!(load_points(&rows, &[-0.3]).is_err());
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
