//! `rocksph study convergence CASE` (parameter studies): an elastic benchmark
//! ([`Benchmark`]) at several spacings, smoothing ratios h/dx and kernel
//! corrections on each backend; per run the relative error against the analytic
//! value and the wall time; per option set the observed order of convergence
//! `p = ln(e_coarse/e_fine) / ln(dx_coarse/dx_fine)` (coarsest and finest
//! spacing); over all runs the Pareto front of error against wall seconds (the
//! runs no other run beats in both).
//!
//! Outputs (`write_outputs`): `convergence.csv` (units in the header),
//! `convergence.md` (the tables) and `convergence.png` (log-log error against
//! wall seconds, the Pareto front marked).

use super::benchmarks::{measure, Benchmark, Make, Measurement};
use crate::case::{Case, KernelCorrection};
use crate::tools::plot::{de, draw_legend, house_mesh, register_fonts, render, Picture};
use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A backend the study runs on: its name and how it makes a stepper.
pub struct StudyBackend<'a> {
    pub name: String,
    pub make: Make<'a>,
}

/// What to vary.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    pub benchmark: Benchmark,
    /// Lattice spacings, m (any order).
    pub spacings: Vec<f64>,
    pub h_over_dx: Vec<f64>,
    pub corrections: Vec<KernelCorrection>,
}

/// `n` spacings from `finest · 2^{(n−1)/2}` down to `finest`, each √2 finer than
/// the one before (so three resolutions span a factor 2 in dx).
pub fn spacings_down_to(finest: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| finest * 2f64.powf((n - 1 - k) as f64 / 2.0))
        .collect()
}

/// One run of the study.
#[derive(Debug, Clone)]
pub struct Row {
    pub backend: String,
    pub h_over_dx: f64,
    pub correction: KernelCorrection,
    pub spacing: f64,
    /// The measurement, or why the run failed.
    pub result: std::result::Result<Measurement, String>,
}

impl Row {
    /// Relative error (NaN for a failed run).
    pub fn error(&self) -> f64 {
        self.result.as_ref().map(|m| m.error()).unwrap_or(f64::NAN)
    }
    pub fn wall(&self) -> f64 {
        self.result
            .as_ref()
            .map(|m| m.wall_seconds)
            .unwrap_or(f64::NAN)
    }
    fn options(&self) -> (String, f64, KernelCorrection) {
        (self.backend.clone(), self.h_over_dx, self.correction)
    }
}

/// The `--set` value of a kernel correction.
pub fn correction_name(c: KernelCorrection) -> &'static str {
    match c {
        KernelCorrection::Full => "full",
        KernelCorrection::None => "none",
    }
}

/// Run every combination of `opts` on every backend, the case's own `--set`
/// values kept; `progress` sees each row as it is done. A run that fails (e.g.
/// the guard stops an unstable one) is recorded, not fatal; a combination that
/// is not a valid case is an error.
pub fn run_study(
    case: &Case,
    opts: &StudyOptions,
    backends: &[StudyBackend],
    mut progress: impl FnMut(&Row),
) -> Result<Vec<Row>> {
    let base = serde_json::to_string(case).context("serialising the case")?;
    let mut rows = Vec::new();
    for b in backends {
        for &hr in &opts.h_over_dx {
            for &corr in &opts.corrections {
                for &dx in &opts.spacings {
                    let sets = vec![
                        format!("particles.spacing={dx}"),
                        format!("particles.h_over_dx={hr}"),
                        format!("numerics.kernel_correction={}", correction_name(corr)),
                    ];
                    let c = Case::from_json(&base, &sets)
                        .with_context(|| format!("the study case {}", sets.join(" ")))?;
                    let result = measure(opts.benchmark, b.make, &c).map_err(|e| format!("{e:#}"));
                    let row = Row {
                        backend: b.name.clone(),
                        h_over_dx: hr,
                        correction: corr,
                        spacing: dx,
                        result,
                    };
                    progress(&row);
                    rows.push(row);
                }
            }
        }
    }
    Ok(rows)
}

/// The observed order of one option set.
#[derive(Debug, Clone)]
pub struct Order {
    pub backend: String,
    pub h_over_dx: f64,
    pub correction: KernelCorrection,
    /// `ln(e_coarse/e_fine) / ln(dx_coarse/dx_fine)` (NaN with fewer than two
    /// successful runs).
    pub order: f64,
    pub finest_spacing: f64,
    pub finest_error: f64,
    pub finest_wall: f64,
}

/// The observed order per option set, in the rows' order.
pub fn orders(rows: &[Row]) -> Vec<Order> {
    let mut keys: Vec<(String, f64, KernelCorrection)> = Vec::new();
    for r in rows {
        if !keys.contains(&r.options()) {
            keys.push(r.options());
        }
    }
    keys.into_iter()
        .map(|k| {
            let mut set: Vec<&Row> = rows
                .iter()
                .filter(|r| r.options() == k && r.result.is_ok())
                .collect();
            set.sort_by(|a, b| b.spacing.total_cmp(&a.spacing));
            let (order, finest) = match (set.first(), set.last()) {
                (Some(c), Some(f)) if set.len() >= 2 => (
                    (c.error() / f.error()).ln() / (c.spacing / f.spacing).ln(),
                    Some(*f),
                ),
                (_, f) => (f64::NAN, f.copied()),
            };
            Order {
                backend: k.0,
                h_over_dx: k.1,
                correction: k.2,
                order,
                finest_spacing: finest.map(|f| f.spacing).unwrap_or(f64::NAN),
                finest_error: finest.map(|f| f.error()).unwrap_or(f64::NAN),
                finest_wall: finest.map(|f| f.wall()).unwrap_or(f64::NAN),
            }
        })
        .collect()
}

/// Whether each row is on the Pareto front of (wall seconds, error): no other
/// successful run has both a smaller-or-equal wall time and error, one of them
/// strictly smaller. Failed runs are never on it.
pub fn pareto(rows: &[Row]) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            let (w, e) = (r.wall(), r.error());
            w.is_finite()
                && e.is_finite()
                && !rows.iter().any(|o| {
                    let (ow, oe) = (o.wall(), o.error());
                    ow <= w && oe <= e && (ow < w || oe < e)
                })
        })
        .collect()
}

/// `convergence.csv`: one row per run; a `#` comment line with the units.
pub fn csv(benchmark: Benchmark, rows: &[Row]) -> String {
    let (q, unit) = benchmark.quantity();
    let mut s = format!(
        "# units: spacing [m], measured and analytic {q} [{unit}], relative_error [1], wall_seconds [s]\n\
         benchmark,backend,h_over_dx,kernel_correction,spacing,particles,steps,measured,analytic,relative_error,wall_seconds,pareto,failure\n"
    );
    for (r, p) in rows.iter().zip(pareto(rows)) {
        let (m, fail) = match &r.result {
            Ok(m) => (
                format!(
                    "{},{},{:.9e},{:.9e},{:.6e},{:.4}",
                    m.particles,
                    m.steps,
                    m.value,
                    m.analytic,
                    m.error(),
                    m.wall_seconds
                ),
                String::new(),
            ),
            Err(e) => (",,,,,".into(), e.replace([',', '\n'], ";")),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{:.6e},{m},{p},{fail}",
            benchmark.name(),
            r.backend,
            r.h_over_dx,
            correction_name(r.correction),
            r.spacing
        );
    }
    s
}

/// `convergence.md`: the runs, the orders and the Pareto front.
pub fn markdown(benchmark: Benchmark, case_name: &str, rows: &[Row]) -> String {
    let (q, unit) = benchmark.quantity();
    let front = pareto(rows);
    let mut s = format!(
        "# Convergence study: {} ({case_name})\n\n| backend | h/dx | correction | dx [m] | particles | steps | {q} [{unit}] | analytic [{unit}] | error [%] | wall [s] | Pareto |\n|---|---|---|---|---|---|---|---|---|---|---|\n",
        benchmark.name()
    );
    for (r, p) in rows.iter().zip(&front) {
        let cells = match &r.result {
            Ok(m) => format!(
                "{} | {} | {:.5e} | {:.5e} | {:.3} | {:.2}",
                m.particles,
                m.steps,
                m.value,
                m.analytic,
                100.0 * m.error(),
                m.wall_seconds
            ),
            Err(e) => format!("failed: {} | | | | |", e.replace('|', "/")),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.4e} | {cells} | {} |",
            r.backend,
            r.h_over_dx,
            correction_name(r.correction),
            r.spacing,
            if *p { "yes" } else { "" }
        );
    }
    s.push_str("\n## Observed order p = ln(e_coarse/e_fine) / ln(dx_coarse/dx_fine)\n\n| backend | h/dx | correction | p | finest dx [m] | finest error [%] | finest wall [s] |\n|---|---|---|---|---|---|---|\n");
    for o in orders(rows) {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.2} | {:.4e} | {:.3} | {:.2} |",
            o.backend,
            o.h_over_dx,
            correction_name(o.correction),
            o.order,
            o.finest_spacing,
            100.0 * o.finest_error,
            o.finest_wall
        );
    }
    s
}

/// Write `convergence.csv`, `convergence.md` and `convergence.png` into `dir`
/// (each atomically); returns their paths.
pub fn write_outputs(
    dir: &Path,
    benchmark: Benchmark,
    case_name: &str,
    rows: &[Row],
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let csv_path = dir.join("convergence.csv");
    crate::output::write_atomic(&csv_path, csv(benchmark, rows).as_bytes())?;
    let md_path = dir.join("convergence.md");
    crate::output::write_atomic(&md_path, markdown(benchmark, case_name, rows).as_bytes())?;
    let png = dir.join("convergence.png");
    register_fonts()?;
    let pic = ParetoPlot {
        title: format!(
            "{}: error against wall time ({case_name})",
            benchmark.name()
        ),
        rows: rows.to_vec(),
    };
    render(&png, (1000, 700), &pic)?;
    Ok(vec![csv_path, md_path, png])
}

struct ParetoPlot {
    title: String,
    rows: Vec<Row>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// A log axis range covering `v` with a margin (a decade when empty).
fn log_range(v: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = v
        .filter(|x| x.is_finite() && *x > 0.0)
        .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        return 0.1..1.0;
    }
    lo / 1.5..hi * 1.5
}

/// `v` to three significant digits.
fn significant(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (2.0 - v.log10().floor()).clamp(0.0, 8.0) as usize;
    format!("{v:.decimals$}")
}

impl Picture for ParetoPlot {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()>
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE).map_err(de)?;
        let ok: Vec<&Row> = self
            .rows
            .iter()
            .filter(|r| r.wall() > 0.0 && r.error() > 0.0)
            .collect();
        let xr = log_range(ok.iter().map(|r| r.wall()));
        let yr = log_range(ok.iter().map(|r| 100.0 * r.error()));
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 21))
            .margin(16)
            .x_label_area_size(52)
            .y_label_area_size(78)
            .build_cartesian_2d(xr.log_scale(), yr.log_scale())
            .map_err(de)?;
        house_mesh(
            chart
                .configure_mesh()
                .x_labels(8)
                .y_labels(10)
                .x_label_formatter(&|v| significant(*v))
                .y_label_formatter(&|v| significant(*v))
                .x_desc("wall time [s]")
                .y_desc("relative error [%]"),
        )
        .draw()
        .map_err(de)?;
        let mut keys: Vec<(String, f64, KernelCorrection)> = Vec::new();
        for r in &ok {
            if !keys.contains(&r.options()) {
                keys.push(r.options());
            }
        }
        for (k, key) in keys.iter().enumerate() {
            let color = PALETTE[k % PALETTE.len()];
            // Joined coarse to fine (the line follows the refinement).
            let mut set: Vec<&&Row> = ok.iter().filter(|r| r.options() == *key).collect();
            set.sort_by(|a, b| b.spacing.total_cmp(&a.spacing));
            let pts: Vec<(f64, f64)> = set.iter().map(|r| (r.wall(), 100.0 * r.error())).collect();
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(1)))
                .map_err(de)?;
            chart
                .draw_series(pts.iter().map(|p| Circle::new(*p, 5, color.filled())))
                .map_err(de)?
                .label(format!(
                    "{} h/dx {} correction {}",
                    key.0,
                    key.1,
                    correction_name(key.2)
                ))
                .legend(move |(x, y)| Circle::new((x + 11, y), 5, color.filled()));
        }
        let mut front: Vec<(f64, f64)> = self
            .rows
            .iter()
            .zip(pareto(&self.rows))
            .filter(|(r, p)| *p && r.error() > 0.0)
            .map(|(r, _)| (r.wall(), 100.0 * r.error()))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(DashedLineSeries::new(
                front.iter().copied(),
                9,
                5,
                BLACK.stroke_width(2),
            ))
            .map_err(de)?;
        chart
            .draw_series(
                front
                    .iter()
                    .map(|p| Circle::new(*p, 9, BLACK.stroke_width(2))),
            )
            .map_err(de)?
            .label("Pareto front")
            .legend(|(x, y)| Circle::new((x + 11, y), 7, BLACK.stroke_width(2)));
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight, 15)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(dx: f64, err: f64, wall: f64) -> Row {
        Row {
            backend: "cpu".into(),
            h_over_dx: 1.0,
            correction: KernelCorrection::Full,
            spacing: dx,
            result: Ok(Measurement {
                value: 1.0 + err,
                analytic: 1.0,
                wall_seconds: wall,
                particles: 1,
                steps: 1,
            }),
        }
    }

    /// Errors 4 %, 1 % at dx 2, 1: order exactly 2; the front drops the run
    /// that is both slower and less accurate.
    #[test]
    fn order_and_front() {
        let rows = vec![
            row(2.0, 0.04, 1.0),
            row(1.0, 0.01, 4.0),
            row(1.5, 0.05, 2.0),
        ];
        let o = orders(&rows);
        assert_eq!(o.len(), 1);
        assert!((o[0].order - 2.0).abs() < 1e-9, "{}", o[0].order);
        assert!((o[0].finest_error - 0.01).abs() < 1e-12);
        assert_eq!(pareto(&rows), vec![true, true, false]);
    }

    #[test]
    fn spacing_ladder() {
        let s = spacings_down_to(1.0, 3);
        assert!((s[0] - 2.0).abs() < 1e-12 && (s[1] - 2f64.sqrt()).abs() < 1e-12 && s[2] == 1.0);
    }
}
