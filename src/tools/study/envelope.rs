//! `rocksph study envelope CASE --confinements 0,5e6,1e7,2e7`: the strength
//! envelope of a platen-loaded specimen under lateral confinement (the thesis'
//! §6.4 biaxial series), against Zhao's triaxial tests on granite (thesis
//! Table 3-1, `data/zhao1999_triaxial.csv`) and against the strength surface's
//! own envelope for a single stress point (`Strength::failure_major_stress`).
//!
//! Each confinement σ3 runs the case with `loading.confinement = σ3` in its own
//! folder `OUT/confinement-<σ3 in MPa>MPa/`, resumable as `rocksph sweep`'s rates
//! are (a finished folder is read back, a checkpoint continued, a changed case
//! refused). The strength is the run's peak platen stress σ1 (compression
//! positive); a run that ends before its peak has none. The envelope is the
//! least-squares line σ1 = σ1(0) + k σ3 through the runs' strengths; Zhao's slope
//! is fitted the same way, once over all of Zhao's compression tests (σ3 = 0-60
//! MPa) and once over those within the series' confinements.

use crate::case::{Case, Dimension, Loading, MaterialProperties};
use crate::output::summary::Summary;
use crate::physics::strength::particle_strength;
use crate::physics::tensor::Sym6;
use crate::state::Scene;
use crate::tools::backend::Backend;
use crate::tools::plot::xy::{write_chart, Mark, XyChart, XySeries};
use crate::tools::plot::Format;
use crate::tools::sweep::{rate_state, run_in, StrengthKind};
use anyhow::{bail, Context, Result};
use glam::{DMat3, DVec3};
use plotters::prelude::{RGBColor, SeriesLabelPosition};
use std::path::{Path, PathBuf};

const ZHAO: &str = include_str!("../../../data/zhao1999_triaxial.csv");

/// Zhao's (1999) uniaxial compressive strength of the granite, Pa: the σ*
/// column of Table 3-1 is σeff over it (the two uniaxial tests give
/// 3|p| / σ* = 157.0 MPa both).
pub const ZHAO_SIGMA_C: f64 = 157.0e6;

/// One confinement's result.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeRow {
    /// Lateral confinement σ3, Pa, compression positive.
    pub confinement: f64,
    /// Peak platen stress σ1, Pa, compression positive (NaN without a peak).
    pub sigma1: f64,
    pub strain_at_peak: f64,
    pub steps: u64,
    pub wall_seconds: f64,
    pub backend: String,
    pub stop_reason: String,
}

/// A line y = intercept + slope x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub slope: f64,
    pub intercept: f64,
}

/// The least-squares line through `points`; `None` with fewer than two
/// distinct x.
pub fn fit_line(points: &[(f64, f64)]) -> Option<Line> {
    let pts: Vec<&(f64, f64)> = points
        .iter()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let n = pts.len() as f64;
    if pts.len() < 2 {
        return None;
    }
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    Some(Line {
        slope,
        intercept: my - slope * mx,
    })
}

/// Zhao's compression tests as (σ3, σ1), Pa, compression positive: from the
/// mean stress p (tension positive) and σ* = σeff / σc of Table 3-1, with
/// σ1 − σ3 = σ* σc and σ1 + 2 σ3 = −3p (triaxial, σ2 = σ3). The uniaxial
/// tension row is left out.
pub fn zhao_points() -> Vec<(f64, f64)> {
    let mut lines = ZHAO
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<&str> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(str::trim)
        .collect();
    let col = |name: &str| header.iter().position(|h| *h == name);
    let (Some(ip), Some(is)) = (col("p_MPa"), col("sigma_star")) else {
        return Vec::new();
    };
    lines
        .filter_map(|l| {
            let v: Vec<f64> = l
                .split(',')
                .map(|x| x.trim().parse().unwrap_or(f64::NAN))
                .collect();
            let (p, star) = (*v.get(ip)? * 1e6, *v.get(is)?);
            if p >= 0.0 || p.is_nan() || !star.is_finite() {
                return None;
            }
            let seff = star * ZHAO_SIGMA_C;
            let s3 = ((-3.0 * p - seff) / 3.0).max(0.0);
            Some((s3, s3 + seff))
        })
        .collect()
}

/// The case at confinement `s3`: platen loading only, the name suffixed.
pub fn confinement_case(base: &Case, s3: f64) -> Result<Case> {
    if !s3.is_finite() || s3 < 0.0 {
        bail!(
            "--confinements: value {s3} is not a confining stress ≥ 0 (Pa, compression positive)"
        );
    }
    let mut c = base.clone();
    match &mut c.loading {
        Loading::Platens { confinement, .. } => *confinement = s3,
        _ => bail!(
            "case '{}': an envelope needs platen loading (loading.kind = \"platens\") with free sides to confine",
            base.name
        ),
    }
    c.name = format!("{}-confinement-{}MPa", base.name, s3 / 1e6);
    c.validate()
        .with_context(|| format!("the case at confinement {s3} Pa"))?;
    Ok(c)
}

/// The folder of one confinement.
pub fn confinement_dir(out: &Path, s3: f64) -> PathBuf {
    out.join(format!("confinement-{}MPa", s3 / 1e6))
}

/// The row of a finished run at `s3`.
pub fn row(s3: f64, s: &Summary) -> EnvelopeRow {
    EnvelopeRow {
        confinement: s3,
        sigma1: StrengthKind::Compressive.strength(s),
        strain_at_peak: s.strain_at_peak,
        steps: s.steps,
        wall_seconds: s.wall_seconds,
        backend: s.backend_label(),
        stop_reason: s.stop_reason.clone(),
    }
}

/// The single-point envelopes of the case's material at strength factor 1:
/// the surface under triaxial compression (σ2 = σ3, Zhao's tests, to which the
/// surface was fitted; `Strength::failure_major_stress`), and for a
/// plane-strain case the peak of one stress point driven through the runs' own
/// update in a plane-strain biaxial test ([`stress_point_plane_strain_peak`]).
/// Empty when the case has several materials (a Voronoi specimen: no one
/// surface).
pub fn surface_envelopes(case: &Case, confinements: &[f64]) -> Vec<(String, Vec<(f64, f64)>)> {
    let scene = Scene::new(case);
    if scene.materials.len() != 1 {
        return Vec::new();
    }
    let m = &scene.materials[0];
    let s = particle_strength(m, 1.0);
    let mut out = vec![(
        "surface, triaxial (σ2 = σ3)".to_string(),
        confinements
            .iter()
            .map(|&s3| (s3, s.failure_major_stress(s3, None)))
            .collect(),
    )];
    if matches!(case.dimension, Dimension::PlaneStrain) {
        out.push((
            "one stress point, plane strain".to_string(),
            confinements
                .iter()
                .map(|&s3| (s3, stress_point_plane_strain_peak(m, s3)))
                .collect(),
        ));
    }
    out
}

/// The peak axial stress σ1 (Pa, compression positive) of one undamaged
/// stress point of material `m` at strength factor 1, driven through the
/// constitutive update of the runs (`physics::stress_update::update_particle`,
/// plane strain, the implicit damage return) as a biaxial test: started at
/// σxx = σyy = −s3 with σzz = −2ν s3 (elastic ε_zz = 0), then compressed along y
/// by Δε_yy = −2e-6 a step while ε̇_xx is solved each step (bisection) so that
/// σxx stays at −s3; σzz is whatever plane strain makes it, elastic or
/// plastic. Runs until the point has fallen to 0.7 of its peak or failed. It
/// differs from the surface point with the elastic σ2 = ν(σ1 + σ3)
/// (`Strength::failure_major_stress(s3, Some(ν))`) by σ2's relaxation once the
/// point flows.
pub fn stress_point_plane_strain_peak(m: &MaterialProperties, s3: f64) -> f64 {
    use crate::physics::elastic::Elastic;
    use crate::physics::stress_update::update_particle;
    let mat = Elastic::of(m);
    let strength = particle_strength(m, 1.0);
    let dt = 1e-7;
    let eyy = -2e-6 / dt;
    let (sxx, syy, szz) = (-s3, -s3, -2.0 * m.poisson_ratio * s3);
    let mut mean = (sxx + syy + szz) / 3.0;
    let mut dev: Sym6 = [sxx - mean, syy - mean, szz - mean, 0.0, 0.0, 0.0];
    let mut damage = 0.0;
    let mut peak = 0.0f64;
    for _ in 0..50_000 {
        let step = |exx: f64| {
            let l = DMat3::from_diagonal(DVec3::new(exx, eyy, 0.0));
            update_particle(
                Dimension::PlaneStrain,
                mat,
                Some(&strength),
                mean,
                &dev,
                damage,
                &l,
                dt,
                false,
            )
        };
        // σxx after the step falls as ε̇_xx falls (more lateral compression).
        let (mut lo, mut hi) = (-10.0 * eyy.abs(), 10.0 * eyy.abs());
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            let r = step(mid);
            if r.mean + r.dev[0] > -s3 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let r = step(0.5 * (lo + hi));
        (mean, dev, damage) = (r.mean, r.dev, r.damage);
        let sigma1 = -(mean + dev[1]);
        peak = peak.max(sigma1);
        if r.failed || damage >= 1.0 || sigma1 < 0.7 * peak {
            break;
        }
    }
    peak
}

/// The comparison the summary states: the runs' line and Zhao's two.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeFit {
    pub runs: Option<Line>,
    /// Over all of Zhao's compression tests.
    pub zhao_all: Option<Line>,
    /// Over Zhao's tests with σ3 no larger than the series' largest confinement.
    pub zhao_in_range: Option<Line>,
}

pub fn fit(rows: &[EnvelopeRow]) -> EnvelopeFit {
    let pts: Vec<(f64, f64)> = rows.iter().map(|r| (r.confinement, r.sigma1)).collect();
    let top = rows.iter().map(|r| r.confinement).fold(0.0, f64::max);
    let zhao = zhao_points();
    let in_range: Vec<(f64, f64)> = zhao
        .iter()
        .copied()
        .filter(|p| p.0 <= top * (1.0 + 1e-9))
        .collect();
    EnvelopeFit {
        runs: fit_line(&pts),
        zhao_all: fit_line(&zhao),
        zhao_in_range: fit_line(&in_range),
    }
}

/// `envelope.csv`: a units comment, then one row per confinement.
pub fn envelope_csv(rows: &[EnvelopeRow]) -> String {
    let mut s = String::from(
        "# confinement Pa (sigma3, compression positive), sigma1 Pa (peak platen stress), strain_at_peak 1, steps 1, wall_seconds s\n\
         confinement,sigma1,strain_at_peak,steps,wall_seconds,backend,stop_reason\n",
    );
    for r in rows {
        s.push_str(&format!(
            "{:.6e},{:.6e},{:.6e},{},{:.1},{},{}\n",
            r.confinement,
            r.sigma1,
            r.strain_at_peak,
            r.steps,
            r.wall_seconds,
            r.backend.replace(',', ";"),
            r.stop_reason.replace(',', ";")
        ));
    }
    s
}

/// `envelope.md`: the runs, the surface, the fits and the slope ratios.
pub fn envelope_md(case: &Case, rows: &[EnvelopeRow]) -> String {
    let confinements: Vec<f64> = rows.iter().map(|r| r.confinement).collect();
    let surfaces = surface_envelopes(case, &confinements);
    let heads: String = surfaces
        .iter()
        .map(|(w, _)| format!(" {w}: σ1 (MPa) |"))
        .collect();
    let rules = "---|".repeat(surfaces.len());
    let mut s = format!(
        "# {}: strength envelope\n\n| σ3 (MPa) | σ1 at the peak (MPa) |{heads} strain at peak | steps | wall (s) | backend | stop |\n|---|---|{rules}---|---|---|---|---|\n",
        case.name,
    );
    for (k, r) in rows.iter().enumerate() {
        let surf: String = surfaces
            .iter()
            .map(|(_, p)| format!(" {:.2} |", p[k].1 / 1e6))
            .collect();
        s.push_str(&format!(
            "| {} | {:.2} |{surf} {:.3e} | {} | {:.0} | {} | {} |\n",
            r.confinement / 1e6,
            r.sigma1 / 1e6,
            r.strain_at_peak,
            r.steps,
            r.wall_seconds,
            r.backend,
            r.stop_reason
        ));
    }
    let f = fit(rows);
    let line = |l: Option<Line>| {
        l.map(|l| format!("σ1 = {:.2} MPa + {:.3} σ3", l.intercept / 1e6, l.slope))
            .unwrap_or_else(|| "—".into())
    };
    let ratio = |a: Option<Line>, b: Option<Line>| match (a, b) {
        (Some(a), Some(b)) => format!("{:+.1} %", 100.0 * (a.slope / b.slope - 1.0)),
        _ => "—".into(),
    };
    s.push_str(&format!(
        "\nLeast-squares lines:\n- runs: {}\n- Zhao (1999, thesis Table 3-1), all {} compression tests (σ3 0-60 MPa): {}; the runs' slope {}\n- Zhao, the tests with σ3 ≤ {} MPa: {}; the runs' slope {}\n",
        line(f.runs),
        zhao_points().len(),
        line(f.zhao_all),
        ratio(f.runs, f.zhao_all),
        confinements.iter().copied().fold(0.0, f64::max) / 1e6,
        line(f.zhao_in_range),
        ratio(f.runs, f.zhao_in_range),
    ));
    for (what, pts) in &surfaces {
        s.push_str(&format!(
            "- {what} (the material, undamaged, strength factor 1): {}\n",
            line(fit_line(pts))
        ));
    }
    s.push_str("\nZhao's tests are triaxial (σ2 = σ3); a 2-D plane-strain specimen carries the σ2 that ε_zz = 0 gives it.\n");
    s
}

const RUNS: RGBColor = RGBColor(20, 20, 20);
const ZHAO_COLOR: RGBColor = RGBColor(200, 40, 40);
const SURFACE: [RGBColor; 2] = [RGBColor(31, 119, 180), RGBColor(44, 160, 44)];

/// The chart: the runs (markers and their line), Zhao's tests (triangles) and
/// the surface's envelope (dashed), σ1 against σ3 in MPa.
pub fn chart(case: &Case, rows: &[EnvelopeRow]) -> XyChart {
    let mpa = |p: &[(f64, f64)]| -> Vec<(f64, f64)> {
        p.iter().map(|q| (q.0 / 1e6, q.1 / 1e6)).collect()
    };
    let runs: Vec<(f64, f64)> = rows.iter().map(|r| (r.confinement, r.sigma1)).collect();
    let zhao = zhao_points();
    let mut series = vec![XySeries {
        name: "runs: σ1 at the peak".into(),
        color: RUNS,
        mark: Mark::Dots,
        points: mpa(&runs),
    }];
    let top = zhao
        .iter()
        .map(|p| p.0)
        .chain(runs.iter().map(|p| p.0))
        .fold(0.0, f64::max);
    // The runs' line over the runs' own confinements (no extrapolation).
    let end = runs.iter().map(|p| p.0).fold(0.0, f64::max);
    if let Some(l) = fit_line(&runs) {
        series.push(XySeries {
            name: format!("runs' line, slope {:.2}", l.slope),
            color: RUNS,
            mark: Mark::Line,
            points: mpa(&[(0.0, l.intercept), (end, l.intercept + l.slope * end)]),
        });
    }
    series.push(XySeries {
        name: "Zhao (1999), triaxial, thesis Table 3-1".into(),
        color: ZHAO_COLOR,
        mark: Mark::Triangles,
        points: mpa(&zhao),
    });
    let grid: Vec<f64> = (0..=24).map(|k| top * k as f64 / 24.0).collect();
    for (k, (what, pts)) in surface_envelopes(case, &grid).into_iter().enumerate() {
        series.push(XySeries {
            name: what,
            color: SURFACE[k.min(1)],
            mark: Mark::Dashed,
            points: mpa(&pts),
        });
    }
    XyChart {
        title: format!("{}: strength envelope", case.name),
        x_desc: "confinement σ3 (MPa)".into(),
        y_desc: "σ1 at failure (MPa)".into(),
        series,
        legend: SeriesLabelPosition::UpperLeft,
    }
}

/// Run (or read back, or resume) each confinement and return the rows.
pub fn run_series(
    base: &Case,
    confinements: &[f64],
    backend: Backend,
    out: &Path,
    force: bool,
) -> Result<Vec<EnvelopeRow>> {
    crate::tools::check_list("--confinements", "confining stress (Pa)", confinements)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut rows = Vec::new();
    let total = confinements.len();
    for (k, &s3) in confinements.iter().enumerate() {
        let c = confinement_case(base, s3)?;
        let dir = confinement_dir(out, s3);
        let state = rate_state(&dir, &c, force)?;
        let what = state.describe();
        eprintln!(
            "[{}/{total}] σ3 = {} MPa in {}: {what}",
            k + 1,
            s3 / 1e6,
            dir.display()
        );
        let s = run_in(&c, &dir, state, backend)
            .with_context(|| format!("σ3 = {s3} Pa in {}", dir.display()))?;
        let r = row(s3, &s);
        eprintln!(
            "      σ1 at the peak {:.4e} Pa, {} steps, {:.1} s ({})",
            r.sigma1, r.steps, r.wall_seconds, r.stop_reason
        );
        rows.push(r);
    }
    rows.sort_by(|a, b| a.confinement.total_cmp(&b.confinement));
    Ok(rows)
}

/// Write envelope.csv, .md and the chart; returns the files.
pub fn write_outputs(
    out: &Path,
    case: &Case,
    rows: &[EnvelopeRow],
    format: Format,
) -> Result<Vec<PathBuf>> {
    let mut files = vec![out.join("envelope.csv"), out.join("envelope.md")];
    crate::output::write_atomic(&files[0], envelope_csv(rows).as_bytes())?;
    crate::output::write_atomic(&files[1], envelope_md(case, rows).as_bytes())?;
    files.extend(write_chart(out, "envelope", &chart(case, rows), format)?);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Zhao's seven compression tests convert to the (σ3, σ1) pairs of the
    /// thesis' Table 3-1 (uniaxial: σ3 = 0, σ1 = 3|p|; triaxial_1: p = −110.333
    /// MPa, σ* = 1.7992 → σ3 = 16.17, σ1 = 298.65 MPa), and the line fit is
    /// exact on a line.
    #[test]
    fn zhao_pairs_and_the_fit() {
        let z = zhao_points();
        assert_eq!(z.len(), 7);
        assert!(
            z[0].0.abs() < 1e3 && (z[0].1 / 147.5e6 - 1.0).abs() < 1e-3,
            "{:?}",
            z[0]
        );
        assert!(
            (z[2].0 / 16.17e6 - 1.0).abs() < 1e-3 && (z[2].1 / 298.65e6 - 1.0).abs() < 1e-3,
            "{:?}",
            z[2]
        );
        let l = fit_line(&[(0.0, 1.0), (1.0, 3.0), (2.0, 5.0)]).expect("a line");
        assert!((l.slope - 2.0).abs() < 1e-12 && (l.intercept - 1.0).abs() < 1e-12);
        assert!(fit_line(&[(1.0, 1.0), (1.0, 2.0)]).is_none());
        let all = fit_line(&z).expect("Zhao's line");
        assert!((all.slope - 7.675).abs() < 0.01, "{}", all.slope);
    }

    /// One stress point in a plane-strain biaxial test (the runs' update, σ2
    /// free to flow) peaks within 3 % of the surface point with the elastic
    /// σ2 = ν(σ1 + σ3) (`Strength::failure_major_stress(s3, Some(ν))`; measured
    /// −2.1 / −1.4 / −1.1 / −0.8 % at 0 / 5 / 10 / 20 MPa): the intermediate
    /// stress hardly relaxes before the point fails. And it is the envelope the
    /// specimen's bulk should follow: the homogeneous plane-strain block gives
    /// 238.0 MPa at 0 MPa (VALIDATION.md "Confinement: the strength envelope
    /// against Zhao"), within 2 % of this point's value.
    #[test]
    fn stress_point_plane_strain_envelope() {
        let c = Case::from_file(
            std::path::Path::new(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/cases/biaxial-2d.json"
            )),
            &["heterogeneity.kind=none".to_string()],
        )
        .expect("case");
        let m = c.material_properties();
        let s = particle_strength(&m, 1.0);
        for s3 in [0.0, 5e6, 1e7, 2e7] {
            let point = stress_point_plane_strain_peak(&m, s3);
            let elastic_s2 = s.failure_major_stress(s3, Some(m.poisson_ratio));
            println!("σ3 {s3:e}: point {point:.4e}, elastic σ2 {elastic_s2:.4e}");
            assert!(
                (point / elastic_s2 - 1.0).abs() < 0.03,
                "σ3 {s3}: {point} against {elastic_s2}"
            );
        }
        let at0 = stress_point_plane_strain_peak(&m, 0.0);
        assert!((238.0e6 / at0 - 1.0).abs() < 0.02, "{at0}");
    }
}
