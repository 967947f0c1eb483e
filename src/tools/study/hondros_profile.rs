//! `rocksph study hondros-profile CASE`: σ_xx and σ_yy along the loaded
//! diameter of an elastic Brazilian disc before failure, against Hondros'
//! solution for the measured arc force (the thesis' §4.3.1 stress profiles;
//! Hondros 1959, [`benchmarks::hondros_loaded_diameter`]). Writes, per backend,
//! `hondros-profile-<backend>.csv`, and `hondros-profile.md` and `.png` for all.

use super::benchmarks::{self, DiameterProfile};
use crate::tools::plot::xy::{write_chart, Mark, XyChart, XySeries};
use crate::tools::plot::Format;
use anyhow::{Context, Result};
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use std::path::{Path, PathBuf};

/// The spans of ρ = y/R the summary's RMS differences cover: the centre half,
/// and out to 0.8 R (past it, the loaded arcs' contact layers and the lattice's
/// staircase edge set the stresses, not the elastic field).
pub const RHO_SPANS: [f64; 2] = [0.5, 0.8];

/// The profile of one backend.
pub struct BackendProfile {
    pub backend: String,
    pub profile: DiameterProfile,
}

/// `hondros-profile-<backend>.csv`: a units comment, the load, then one row per
/// particle on the diameter.
pub fn profile_csv(p: &DiameterProfile) -> String {
    let mut s = format!(
        "# particles within half a spacing of the loaded diameter, at the end of the run; \
         P = {:.6e} N (mean of the two arcs; per metre of thickness in 2-D), \
         nominal 2P/(pi D t) = {:.6e} Pa, D = {} m, 2alpha = {} deg\n\
         # y m, rho 1 (y/R), sxx Pa, syy Pa, hondros_sxx Pa, hondros_syy Pa, loaded 1 (0 or 1: on a loaded arc)\n\
         y,rho,sxx,syy,hondros_sxx,hondros_syy,loaded\n",
        p.force, p.nominal, p.diameter, p.arc_degrees
    );
    for q in &p.points {
        s.push_str(&format!(
            "{:.6e},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{}\n",
            q.y,
            q.rho,
            q.sxx,
            q.syy,
            q.hondros_sxx,
            q.hondros_syy,
            u8::from(q.loaded)
        ));
    }
    s
}

/// `hondros-profile.md`: a row per backend with the load, the centre values and
/// the RMS differences over [`RHO_SPANS`].
pub fn summary_md(case_name: &str, profiles: &[BackendProfile]) -> String {
    let mut s = format!(
        "# {case_name}: σxx and σyy along the loaded diameter against Hondros\n\n\
         Differences are over the nominal stress 2P/(πDt), P the measured mean arc force at the \
         end of the run; loaded-arc particles are left out.\n\n\
         | backend | particles | steps | P (N) | 2P/(πDt) (MPa) | centre σxx / Hondros | centre σyy / Hondros | RMS σxx, ρ ≤ {a} | RMS σyy, ρ ≤ {a} | RMS σxx, ρ ≤ {b} | RMS σyy, ρ ≤ {b} | points, ρ ≤ {b} | wall (s) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        a = RHO_SPANS[0],
        b = RHO_SPANS[1]
    );
    for b in profiles {
        let p = &b.profile;
        let centre = p
            .points
            .iter()
            .min_by(|x, y| x.rho.abs().total_cmp(&y.rho.abs()));
        let (cx, cy) = centre
            .map(|c| (c.sxx / c.hondros_sxx, c.syy / c.hondros_syy))
            .unwrap_or((f64::NAN, f64::NAN));
        let (ax, ay, _) = p.rms_over_nominal(RHO_SPANS[0]);
        let (bx, by, n) = p.rms_over_nominal(RHO_SPANS[1]);
        s.push_str(&format!(
            "| {} | {} | {} | {:.4e} | {:.3} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {} | {:.1} |\n",
            b.backend,
            p.cost.particles,
            p.cost.steps,
            p.force,
            p.nominal / 1e6,
            cx,
            cy,
            ax,
            ay,
            bx,
            by,
            n,
            p.cost.wall_seconds
        ));
    }
    for b in profiles.iter().filter(|b| b.profile.damaged > 0) {
        s.push_str(&format!(
            "\n**Warning** ({}): {} particles are damaged at the end of the run; Hondros' solution is elastic, so \
             this profile is not a comparison with it. End the run before the first damage (`run.end_time`) \
             or use an elastic material.\n",
            b.backend, b.profile.damaged
        ));
    }
    s
}

const SXX: RGBColor = RGBColor(200, 40, 40);
const SYY: RGBColor = RGBColor(31, 119, 180);
const SECOND: [RGBColor; 2] = [RGBColor(240, 140, 60), RGBColor(60, 170, 220)];

/// The chart: Hondros' σxx and σyy over the nominal stress as lines against
/// y/R, each backend's particles as markers.
pub fn chart(case_name: &str, profiles: &[BackendProfile]) -> XyChart {
    let mut series = Vec::new();
    if let Some(first) = profiles.first() {
        let p = &first.profile;
        let alpha = 0.5 * p.arc_degrees.to_radians();
        let rho: Vec<f64> = (-98..=98).map(|k| k as f64 / 100.0).collect();
        let h: Vec<(f64, f64, f64)> = rho
            .iter()
            .map(|&r| {
                let (x, y) = benchmarks::hondros_loaded_diameter(r, alpha);
                (r, x, y)
            })
            .collect();
        series.push(XySeries {
            name: "Hondros σxx".into(),
            color: SXX,
            mark: Mark::Line,
            points: h.iter().map(|q| (q.0, q.1)).collect(),
        });
        series.push(XySeries {
            name: "Hondros σyy".into(),
            color: SYY,
            mark: Mark::Line,
            points: h.iter().map(|q| (q.0, q.2)).collect(),
        });
    }
    for (k, b) in profiles.iter().enumerate() {
        let p = &b.profile;
        let (cx, cy) = if k == 0 {
            (SXX, SYY)
        } else {
            (SECOND[0], SECOND[1])
        };
        let mark = if k == 0 { Mark::Dots } else { Mark::Triangles };
        let pts = |f: &dyn Fn(&benchmarks::ProfilePoint) -> f64| -> Vec<(f64, f64)> {
            p.points.iter().map(|q| (q.rho, f(q) / p.nominal)).collect()
        };
        series.push(XySeries {
            name: format!("σxx, {}", b.backend),
            color: cx,
            mark,
            points: pts(&|q| q.sxx),
        });
        series.push(XySeries {
            name: format!("σyy, {}", b.backend),
            color: cy,
            mark,
            points: pts(&|q| q.syy),
        });
    }
    let arc = profiles
        .first()
        .map(|b| b.profile.arc_degrees)
        .unwrap_or(f64::NAN);
    XyChart {
        title: format!("{case_name}: stresses on the loaded diameter, 2α = {arc}°"),
        x_desc: "y / R along the loaded diameter (1)".into(),
        y_desc: "stress / (2P/(πDt)) (1, tension positive)".into(),
        series,
        legend: SeriesLabelPosition::LowerRight,
    }
}

/// Write the CSVs, the summary and the chart into `out`; returns the files.
pub fn write_outputs(
    out: &Path,
    case_name: &str,
    profiles: &[BackendProfile],
    format: Format,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut files = Vec::new();
    for b in profiles {
        let path = out.join(format!("hondros-profile-{}.csv", b.backend));
        crate::output::write_atomic(&path, profile_csv(&b.profile).as_bytes())?;
        files.push(path);
    }
    let md = out.join("hondros-profile.md");
    crate::output::write_atomic(&md, summary_md(case_name, profiles).as_bytes())?;
    files.push(md);
    files.extend(write_chart(
        out,
        "hondros-profile",
        &chart(case_name, profiles),
        format,
    )?);
    Ok(files)
}
