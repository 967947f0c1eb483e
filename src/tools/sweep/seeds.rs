//! `rocksph sweep CASE --rates ... --seeds 1,2,3`: the same sweep over several
//! microstructure seeds (`heterogeneity.seed`: each draws its own Weibull
//! factors, and Voronoi grains where the case has them), each in its own folder
//! `OUT/seed-<S>/` with the single sweep's outputs, and per rate the mean,
//! sample standard deviation and range of the strength and of the DIF
//! (each seed's DIF over its own run at the reference rate): `OUT/seeds.csv`
//! and `OUT/seeds.md`. A strength that depends on the seed is reported with its
//! scatter (thesis §4.5.2's spatial-variation study; every headline strength).

use super::{StrengthKind, SweepRow};
use anyhow::Result;
use std::path::Path;

/// Mean, sample standard deviation (n − 1; 0 for one value), min and max of the
/// finite values, and their count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub n: usize,
    pub mean: f64,
    pub sd: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    /// `mean ± sd [min, max]` of the values times `scale`, `decimals` after the point.
    pub fn md(&self, scale: f64, decimals: usize) -> String {
        let [m, d, lo, hi] = [self.mean, self.sd, self.min, self.max].map(|v| v * scale);
        format!("{m:.decimals$} ± {d:.decimals$} [{lo:.decimals$}, {hi:.decimals$}]")
    }

    /// `mean,sd,min,max`, each written by `f`.
    pub fn csv(&self, f: impl Fn(f64) -> String) -> String {
        [self.mean, self.sd, self.min, self.max].map(f).join(",")
    }

    pub fn of(values: &[f64]) -> Spread {
        let v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
        let n = v.len();
        if n == 0 {
            return Spread {
                n,
                mean: f64::NAN,
                sd: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            };
        }
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        Spread {
            n,
            mean,
            sd,
            min: v.iter().copied().fold(f64::INFINITY, f64::min),
            max: v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// One rate over the seeds.
#[derive(Debug, Clone, PartialEq)]
pub struct SeedsRow {
    pub rate: f64,
    /// Pa.
    pub strength: Spread,
    pub dif: Spread,
    pub dif_pressure: Spread,
}

/// Fold each seed's sweep rows (`per_seed[k]` for seed k) into one row per
/// rate, in ascending rate.
pub fn fold(per_seed: &[Vec<SweepRow>]) -> Vec<SeedsRow> {
    let mut rates: Vec<f64> = per_seed.iter().flatten().map(|r| r.rate).collect();
    rates.sort_by(f64::total_cmp);
    rates.dedup();
    rates
        .into_iter()
        .map(|rate| {
            let at: Vec<&SweepRow> = per_seed
                .iter()
                .filter_map(|rows| rows.iter().find(|r| r.rate == rate))
                .collect();
            let col = |f: &dyn Fn(&SweepRow) -> f64| {
                Spread::of(&at.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            SeedsRow {
                rate,
                strength: col(&|r| r.strength),
                dif: col(&|r| r.dif_strength),
                dif_pressure: col(&|r| r.dif_pressure),
            }
        })
        .collect()
}

/// `seeds.csv` and `seeds.md` in `out`.
pub fn write_tables(
    out: &Path,
    kind: StrengthKind,
    reference_rate: f64,
    seeds: &[u64],
    rows: &[SeedsRow],
) -> Result<()> {
    let mut csv = String::from(
        "# rate 1/s, n 1 (seeds with a strength), strength_mean Pa, strength_sd Pa (sample, n-1), strength_min Pa, strength_max Pa, \
         dif_mean 1, dif_sd 1, dif_min 1, dif_max 1, difp_mean 1, difp_sd 1\n\
         rate,n,strength_mean,strength_sd,strength_min,strength_max,dif_mean,dif_sd,dif_min,dif_max,difp_mean,difp_sd\n",
    );
    for r in rows {
        csv.push_str(&format!(
            "{},{},{},{},{:.6},{:.6}\n",
            r.rate,
            r.strength.n,
            r.strength.csv(|v| format!("{v:.6e}")),
            r.dif.csv(|v| format!("{v:.6}")),
            r.dif_pressure.mean,
            r.dif_pressure.sd
        ));
    }
    crate::output::write_atomic(&out.join("seeds.csv"), csv.as_bytes())?;
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    let mut md = format!(
        "Seeds {}: mean ± sample standard deviation [min, max] over the seeds with a strength.\n\n\
         | ε̇ (1/s) | seeds | {} (MPa) | DIF | DIFp |\n|---|---|---|---|---|\n",
        list.join(", "),
        kind.name()
    );
    for r in rows {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {:.3} ± {:.3} |\n",
            r.rate,
            r.strength.n,
            r.strength.md(1e-6, 2),
            r.dif.md(1.0, 3),
            r.dif_pressure.mean,
            r.dif_pressure.sd
        ));
    }
    md.push_str(&format!(
        "\nEach seed's DIF and DIFp are over its own run at {reference_rate} /s; each seed's sweep is in seed-<S>/.\n"
    ));
    crate::output::write_atomic(&out.join("seeds.md"), md.as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The spread of known values (sample standard deviation), NaN skipped, and
    /// the fold by rate across seeds that share some rates.
    #[test]
    fn spread_and_fold() {
        let s = Spread::of(&[1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!((s.n, s.mean, s.min, s.max), (3, 2.0, 1.0, 3.0));
        assert!((s.sd - 1.0).abs() < 1e-15);
        assert_eq!(Spread::of(&[4.0]).sd, 0.0);
        assert!(Spread::of(&[]).mean.is_nan());
        let row = |rate: f64, strength: f64, dif: f64| SweepRow {
            rate,
            v0: 0.0,
            strength,
            pressure: 0.0,
            dif_strength: dif,
            dif_pressure: dif,
            strain_at_peak: 0.0,
            steps: 0,
            wall_seconds: 0.0,
            backend: "cpu".into(),
            stop_reason: String::new(),
        };
        let folded = fold(&[
            vec![row(1.0, 10.0, 1.0), row(120.0, 30.0, 3.0)],
            vec![row(1.0, 12.0, 1.0), row(120.0, 24.0, 2.0)],
            vec![row(1.0, 14.0, 1.0)],
        ]);
        assert_eq!(folded.len(), 2);
        assert_eq!(folded[0].strength.n, 3);
        assert!((folded[0].strength.mean - 12.0).abs() < 1e-12);
        assert!((folded[0].strength.sd - 2.0).abs() < 1e-12);
        assert_eq!(folded[1].dif.n, 2);
        assert!((folded[1].dif.mean - 2.5).abs() < 1e-12);
        let check = |v: &[u64]| crate::tools::check_list("--seeds", "seed", v);
        assert!(check(&[1, 2, 1]).is_err() && check(&[]).is_err() && check(&[3]).is_ok());
    }
}
