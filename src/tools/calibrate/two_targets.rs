//! Calibration to two targets at once: a uniaxial compressive strength (a platen
//! UCS case) and a Brazilian tensile strength (a diametral disc case of the same
//! rock), by two knobs on the material constants.
//!
//! Why two knobs: one factor on every strength (the thesis' calibration, the
//! parent module) fixes σc and leaves the specimen's σc/σt where the strength
//! surface puts it (about 10 for the 2-D N1-2 specimen, against the thesis' 20:
//! VALIDATION.md "Calibration to two targets"). The first knob here is that factor
//! ([`Knob::Scale`]); the second ([`Knob`], default [`Knob::Tension`]) changes the
//! surface's shape between tension and compression.
//!
//! The iteration works on the logarithms: `x = (ln k1, ln k2)`, the factors on the
//! constants of the cases as given, and `F(x) = (ln σc/σc*, ln σt/σt*)`. It runs
//! the cases as given (x0 = 0), then one probe along each knob (the first a ratio
//! step of the scale towards the UCS target, the second [`Knob::probe`]; a second
//! probe whose trial runs past its strain without a peak is repeated once the
//! other way, in the next iteration), so that
//! the first Jacobian is a finite difference, then Newton steps
//! `x ← x − J⁻¹ F(x)` bounded to a factor of 2 per knob, with Broyden's update of J
//! after each (Broyden 1965, Math. Comp. 19, 577-593; the "good" update
//! `J ← J + (ΔF − J Δx) Δxᵀ / (Δx·Δx)`). It stops when both strengths are within
//! the tolerance, and fails with a typed error when it runs out of iterations, a
//! knob leaves its valid range, or the two knobs stop acting independently.
//!
//! Both trials of an iteration run at one strain rate (default 1 /s, quasi-static;
//! `sweep::rate_case`: v0 = ε̇ L/2, end time t0 + 0.02/ε̇); the calibrated cases
//! keep their own loading. The disc takes the block's material constants
//! ([`same_rock`]), so the two calibrated cases hold the same strengths.

use super::CalibrateError;
use crate::case::MaterialOverrides;
use crate::case::{Case, Geometry, Heterogeneity, Loading};
use crate::output::summary::Summary;
use std::fmt::Write as _;

/// A knob on the material constants of every material of a case (each mineral's
/// resolved value, or the `material` block's), as a factor on the case as given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Knob {
    /// σc and σt together (the one-target calibration's factor).
    Scale,
    /// σt alone, i.e. the minerals' tensile-to-compressive strength ratio. It
    /// enters the surface as the pressure scale pT = σt/3 of p* = σm/pT
    /// (MODEL.md 5.2), so it reshapes the meridians rather than rescaling them.
    Tension,
    /// The tensile-to-compressive meridian ratio rtc = rt/rc (3.62, MODEL.md 5.2),
    /// valid range [0.5, 1].
    Rtc,
    /// The twin-shear weighting b of the deviatoric section (3.52, MODEL.md 5.1),
    /// valid range [0, 1].
    TwinShearB,
    /// The intact meridian's exponent N (3.55), the surface's pressure
    /// sensitivity.
    IntactN,
}

impl std::str::FromStr for Knob {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "tension" => Ok(Knob::Tension),
            "rtc" => Ok(Knob::Rtc),
            "b" => Ok(Knob::TwinShearB),
            "N" | "n" => Ok(Knob::IntactN),
            _ => Err(format!("unknown knob '{s}'; allowed: tension, rtc, b, N")),
        }
    }
}

impl Knob {
    /// The constant(s) the knob multiplies, as written in a case.
    pub fn name(self) -> &'static str {
        match self {
            Knob::Scale => "strength scale (σc and σt)",
            Knob::Tension => "tensile_strength",
            Knob::Rtc => "rtc",
            Knob::TwinShearB => "b",
            Knob::IntactN => "N",
        }
    }

    /// Short name for table and CSV columns.
    pub fn column(self) -> &'static str {
        match self {
            Knob::Scale => "scale",
            Knob::Tension => "tension",
            Knob::Rtc => "rtc",
            Knob::TwinShearB => "b",
            Knob::IntactN => "N",
        }
    }

    /// The second knob's first probe, ln of its factor: the direction that raises
    /// σc/σt of the 2-D N1-2 specimens (VALIDATION.md "Calibration to two
    /// targets"); the step only sets the finite difference, the sign does not
    /// have to be right.
    pub fn probe(self) -> f64 {
        match self {
            Knob::Scale => -0.2,
            Knob::Tension => (0.7f64).ln(),
            Knob::Rtc => (0.9f64).ln(),
            Knob::TwinShearB => (0.5f64).ln(),
            Knob::IntactN => (1.2f64).ln(),
        }
    }

    /// Multiply the knob's constant(s) of `resolved` by `factor` into `o`.
    fn apply(self, resolved: &MaterialOverrides, o: &mut MaterialOverrides, factor: f64) {
        let times = |v: Option<f64>| v.map(|v| v * factor);
        match self {
            Knob::Scale => {
                o.compressive_strength = times(resolved.compressive_strength);
                o.tensile_strength = times(resolved.tensile_strength);
            }
            Knob::Tension => o.tensile_strength = times(resolved.tensile_strength),
            Knob::Rtc => o.rtc = times(resolved.rtc),
            Knob::TwinShearB => o.twin_shear_b = times(resolved.twin_shear_b),
            Knob::IntactN => o.intact_n = times(resolved.intact_n),
        }
    }

    /// The knob's constant in resolved constants (σc for the scale).
    fn value(self, m: &MaterialOverrides) -> Option<f64> {
        match self {
            Knob::Scale => m.compressive_strength,
            Knob::Tension => m.tensile_strength,
            Knob::Rtc => m.rtc,
            Knob::TwinShearB => m.twin_shear_b,
            Knob::IntactN => m.intact_n,
        }
    }
}

/// `case` with the knob's constants of every material set explicitly to `factor`
/// times their resolved values in `case`.
pub fn with_knob(case: &Case, knob: Knob, factor: f64) -> Case {
    let mut c = case.clone();
    match &mut c.heterogeneity {
        Heterogeneity::Voronoi { minerals, .. } => {
            for m in minerals.iter_mut() {
                let resolved = case.mineral_constants(m);
                knob.apply(&resolved, &mut m.overrides, factor);
            }
        }
        _ => {
            let resolved = case.material.merged();
            knob.apply(&resolved, &mut c.material.overrides, factor);
        }
    }
    c
}

/// The block case at the knob factors `k = (scale, second)`, validated: an error
/// naming the knob and the field when a factor takes a constant out of its range,
/// or makes a material's σt exceed its σc.
pub fn knobbed(block: &Case, second: Knob, k: [f64; 2]) -> Result<Case, CalibrateError> {
    let c = with_knob(&with_knob(block, Knob::Scale, k[0]), second, k[1]);
    let out = |m: String| CalibrateError::KnobRange {
        scale: k[0],
        knob: second.column(),
        factor: k[1],
        message: m,
    };
    c.validate().map_err(|e| out(e.to_string()))?;
    for (i, m) in c.materials().iter().enumerate() {
        if m.tensile_strength >= m.compressive_strength {
            return Err(out(format!(
                "material {i}: tensile strength {:.4e} Pa reaches its compressive strength {:.4e} Pa",
                m.tensile_strength, m.compressive_strength
            )));
        }
    }
    Ok(c)
}

/// `disc` with the material constants of `block`: its `material` block's preset
/// and overrides, and for a Voronoi microstructure each mineral's overrides, which
/// must list the same minerals in the same order.
pub fn same_rock(block: &Case, disc: &Case) -> Result<Case, CalibrateError> {
    let mut d = disc.clone();
    d.material.preset = block.material.preset;
    d.material.overrides = block.material.overrides.clone();
    match (&block.heterogeneity, &mut d.heterogeneity) {
        (Heterogeneity::Voronoi { minerals: b, .. }, Heterogeneity::Voronoi { minerals: m, .. }) => {
            let names = |v: &[crate::case::MineralSpec]| {
                v.iter().map(|x| x.mineral.name()).collect::<Vec<_>>()
            };
            if names(b) != names(m) {
                return Err(CalibrateError::Input(format!(
                    "--disc: its minerals {:?} are not the UCS case's {:?} (the two cases must describe the same rock)",
                    names(m),
                    names(b)
                )));
            }
            for (x, y) in m.iter_mut().zip(b) {
                x.overrides = y.overrides.clone();
            }
        }
        (Heterogeneity::Voronoi { .. }, _) | (_, Heterogeneity::Voronoi { .. }) => {
            return Err(CalibrateError::Input(
                "--disc: one case has a Voronoi mineral microstructure and the other not (the two cases must describe the same rock)".into(),
            ))
        }
        _ => {}
    }
    Ok(d)
}

/// What to calibrate to and when to stop.
#[derive(Debug, Clone)]
pub struct PairOptions {
    /// Target UCS, Pa.
    pub target_ucs: f64,
    /// Target Brazilian tensile strength 2 P/(π D t), Pa.
    pub target_bts: f64,
    /// Largest accepted |simulated/target − 1| of each.
    pub tolerance: f64,
    /// Most iterations (each runs both cases).
    pub max_iterations: u32,
    /// Nominal strain rate of every trial, 1/s.
    pub rate: f64,
    /// The knob beside the strength scale.
    pub second: Knob,
}

/// Which specimen a trial runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Test {
    Ucs,
    Disc,
}

impl Test {
    pub fn name(self) -> &'static str {
        match self {
            Test::Ucs => "ucs",
            Test::Disc => "disc",
        }
    }
}

/// One iteration: both trials at one pair of knob factors.
#[derive(Debug, Clone, PartialEq)]
pub struct PairIteration {
    /// 1-based.
    pub iteration: u32,
    /// Factors (scale, second knob) on the constants of the cases as given.
    pub knobs: [f64; 2],
    /// Simulated UCS and tensile strength, Pa.
    pub strengths: [f64; 2],
    /// simulated/target − 1 of each.
    pub errors: [f64; 2],
    /// The disc's damaged and failed particles at its peak, and its
    /// `first_failure_fraction`.
    pub disc_damage: (u64, u64, Option<f64>),
    /// The block's damaged and failed particles at its peak.
    pub ucs_damage: (u64, u64),
    /// (name, σc, σt, second knob's constant) per material of the trial, SI.
    pub materials: Vec<(String, f64, f64, f64)>,
}

/// The iterations, the Jacobian of the finite-difference probes, and the
/// calibrated cases (those of the last iteration).
#[derive(Debug, Clone)]
pub struct PairCalibration {
    pub iterations: Vec<PairIteration>,
    /// d ln(σc, σt) / d ln(scale, second) from the probes (rows σc, σt), once
    /// three iterations have run.
    pub sensitivity: Option<[[f64; 2]; 2]>,
    pub block: Case,
    pub disc: Case,
    pub converged: bool,
}

/// Why the two cases cannot be calibrated together, or the options are invalid.
pub fn check_pair(block: &Case, disc: &Case, opts: &PairOptions) -> Result<(), CalibrateError> {
    let bad = |m: String| Err(CalibrateError::Input(m));
    for (flag, v) in [
        ("--target-ucs", opts.target_ucs),
        ("--target-bts", opts.target_bts),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return bad(format!(
                "{flag} {v}: must be a positive strength in Pa (e.g. 8.26e6)"
            ));
        }
    }
    if !(opts.rate.is_finite() && opts.rate > 0.0) {
        return bad(format!(
            "--rate {}: must be a positive strain rate in 1/s",
            opts.rate
        ));
    }
    if opts.second == Knob::Scale {
        return bad("the second knob must not be the strength scale".into());
    }
    super::check_options(opts.tolerance, opts.max_iterations)?;
    if opts.max_iterations < 4 {
        return bad(format!(
            "--max-iterations {}: two targets need at least 4 (the cases as given, two probes, one step)",
            opts.max_iterations
        ));
    }
    super::check_ucs_case(block)?;
    match (&disc.loading, &disc.geometry) {
        (Loading::Diametral { .. }, Geometry::Disc { .. }) => {}
        _ => {
            return bad(
                "--disc needs a Brazilian case (loading.kind = diametral, geometry.shape = disc)"
                    .into(),
            )
        }
    }
    for (flag, c) in [("the UCS case", block), ("--disc", disc)] {
        if c.run.stop_after_peak_fraction.is_none() {
            return bad(format!(
                "{flag}: run.stop_after_peak_fraction is not set; a trial must stop after its peak (e.g. 0.7)"
            ));
        }
    }
    same_rock(block, disc).map(|_| ())
}

/// The iteration's next knob point in log space from the points done so far
/// (module docs); also the finite-difference Jacobian once three points exist.
#[derive(Debug, Clone, Default)]
pub struct Solver {
    /// (x, F(x)) per iteration.
    pub points: Vec<([f64; 2], [f64; 2])>,
    /// The Jacobian dF/dx in force (rows σc, σt; columns scale, second knob).
    pub jacobian: Option<[[f64; 2]; 2]>,
    /// The finite-difference Jacobian of the probes.
    pub probed: Option<[[f64; 2]; 2]>,
    /// ln of the second knob's probe factor.
    pub probe: f64,
}

/// Most change of ln(factor) of one knob in one Newton step (a factor of 2).
pub const MAX_STEP: f64 = std::f64::consts::LN_2;

impl Solver {
    pub fn new(probe: f64) -> Solver {
        Solver {
            probe,
            ..Default::default()
        }
    }

    /// Record F at x.
    pub fn push(&mut self, x: [f64; 2], f: [f64; 2]) {
        self.points.push((x, f));
    }

    /// The next x (module docs).
    pub fn next_point(&mut self) -> Result<[f64; 2], CalibrateError> {
        let p = &self.points;
        match p.len() {
            0 => return Ok([0.0, 0.0]),
            1 => {
                // A ratio step of the scale towards the UCS, at least 5 % so that
                // the difference is not lost in the scatter of a heterogeneous run.
                let h = -p[0].1[0];
                let h = h.signum() * h.abs().clamp(0.05, MAX_STEP);
                let h = if h == 0.0 { -0.05 } else { h };
                return Ok([p[0].0[0] + h, p[0].0[1]]);
            }
            2 => return Ok([p[1].0[0], p[1].0[1] + self.probe]),
            _ => {}
        }
        let n = p.len();
        let (a, b) = (p[n - 2], p[n - 1]);
        let j = match self.jacobian {
            None => {
                let (x0, f0) = p[0];
                let (x1, f1) = p[1];
                let (x2, f2) = p[2];
                let (h1, h2) = (x1[0] - x0[0], x2[1] - x1[1]);
                let j = [
                    [(f1[0] - f0[0]) / h1, (f2[0] - f1[0]) / h2],
                    [(f1[1] - f0[1]) / h1, (f2[1] - f1[1]) / h2],
                ];
                self.probed = Some(j);
                j
            }
            Some(j) => broyden(
                j,
                [b.0[0] - a.0[0], b.0[1] - a.0[1]],
                [b.1[0] - a.1[0], b.1[1] - a.1[1]],
            ),
        };
        self.jacobian = Some(j);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let norm2 = j.iter().flatten().map(|v| v * v).sum::<f64>();
        if !(det.is_finite() && det.abs() > 1e-3 * norm2) {
            return Err(CalibrateError::Dependent {
                jacobian: format!(
                    "[[{:.4}, {:.4}], [{:.4}, {:.4}]]",
                    j[0][0], j[0][1], j[1][0], j[1][1]
                ),
            });
        }
        let f = b.1;
        let mut dx = [
            -(j[1][1] * f[0] - j[0][1] * f[1]) / det,
            -(-j[1][0] * f[0] + j[0][0] * f[1]) / det,
        ];
        let big = dx[0].abs().max(dx[1].abs());
        if big > MAX_STEP {
            dx = [dx[0] * MAX_STEP / big, dx[1] * MAX_STEP / big];
        }
        Ok([b.0[0] + dx[0], b.0[1] + dx[1]])
    }
}

/// Broyden's ("good") rank-one update of `j` by the step `dx` and the change `df`.
pub fn broyden(j: [[f64; 2]; 2], dx: [f64; 2], df: [f64; 2]) -> [[f64; 2]; 2] {
    let dd = dx[0] * dx[0] + dx[1] * dx[1];
    if dd.is_nan() || dd <= 0.0 {
        return j;
    }
    let r = [
        df[0] - (j[0][0] * dx[0] + j[0][1] * dx[1]),
        df[1] - (j[1][0] * dx[0] + j[1][1] * dx[1]),
    ];
    [
        [j[0][0] + r[0] * dx[0] / dd, j[0][1] + r[0] * dx[1] / dd],
        [j[1][0] + r[1] * dx[0] / dd, j[1][1] + r[1] * dx[1] / dd],
    ]
}

/// The strength of a trial once it has passed its peak: the peak stress of the
/// UCS, the tensile strength of the disc.
fn strength_of(test: Test, s: &Summary, iteration: u32) -> Result<f64, CalibrateError> {
    if !s.stop_reason.starts_with("stress fell below") {
        return Err(CalibrateError::PairNoPeak {
            iteration,
            test: test.name(),
            reason: s.stop_reason.clone(),
        });
    }
    match test {
        Test::Ucs => Ok(s.peak_stress),
        Test::Disc => s.tensile_strength.ok_or_else(|| {
            CalibrateError::Input("the disc's summary has no tensile strength".into())
        }),
    }
}

/// (name, σc, σt, second knob's constant) per material of `case`.
fn materials(case: &Case, second: Knob) -> Vec<(String, f64, f64, f64)> {
    let names: Vec<String> = match &case.heterogeneity {
        Heterogeneity::Voronoi { minerals, .. } => {
            minerals.iter().map(|m| m.mineral.name().into()).collect()
        }
        _ => vec!["material".into()],
    };
    let resolved: Vec<MaterialOverrides> = match &case.heterogeneity {
        Heterogeneity::Voronoi { minerals, .. } => {
            minerals.iter().map(|m| case.mineral_constants(m)).collect()
        }
        _ => vec![case.material.merged()],
    };
    names
        .into_iter()
        .zip(resolved)
        .map(|(n, m)| {
            (
                n,
                m.compressive_strength.unwrap_or(f64::NAN),
                m.tensile_strength.unwrap_or(f64::NAN),
                second.value(&m).unwrap_or(f64::NAN),
            )
        })
        .collect()
}

/// Calibrate `block` (a platen UCS case) and `disc` (a Brazilian case of the same
/// rock) together per `opts`. `trial(test, iteration, case)` runs one case (the
/// rate case) to its stop criterion; `report` is called after each iteration.
pub fn calibrate_pair(
    block: &Case,
    disc: &Case,
    opts: &PairOptions,
    trial: &mut dyn FnMut(Test, u32, &Case) -> anyhow::Result<Summary>,
    report: &mut dyn FnMut(&PairIteration),
) -> Result<PairCalibration, CalibrateError> {
    check_pair(block, disc, opts)?;
    let targets = [opts.target_ucs, opts.target_bts];
    let mut solver = Solver::new(opts.second.probe());
    let mut done = Vec::new();
    let mut last = (block.clone(), disc.clone());
    let mut probe_reversed = false;
    'iterations: for iteration in 1..=opts.max_iterations {
        let x = solver.next_point()?;
        let k = [x[0].exp(), x[1].exp()];
        let b = knobbed(block, opts.second, k)?;
        let d = same_rock(&b, disc)?;
        let mut strengths = [0.0; 2];
        let mut summaries = Vec::new();
        for (i, (test, c)) in [(Test::Ucs, &b), (Test::Disc, &d)].into_iter().enumerate() {
            let rc = crate::tools::sweep::rate_case(
                c,
                opts.rate,
                crate::tools::sweep::DEFAULT_MAX_STRAIN,
            )
            .map_err(|source| CalibrateError::PairTrial {
                iteration,
                test: test.name(),
                source,
            })?;
            let s = trial(test, iteration, &rc).map_err(|source| CalibrateError::PairTrial {
                iteration,
                test: test.name(),
                source,
            })?;
            match strength_of(test, &s, iteration) {
                Ok(v) => strengths[i] = v,
                // The second knob's probe took a trial past the 2 % strain
                // without a peak (e.g. the minerals' σt × 0.7 on a specimen
                // whose σc/σt is already high): probe the other way once, in
                // the next iteration; the failed one is not a point of the
                // iteration. Any other run without a peak is an error.
                Err(CalibrateError::PairNoPeak { reason, .. })
                    if solver.points.len() == 2 && !probe_reversed =>
                {
                    eprintln!(
                        "iteration {iteration}: the {} probe of the {} knob (factor {:.4}) ran without a peak \
                         ({reason}); probing the other way (factor {:.4})",
                        test.name(),
                        opts.second.name(),
                        solver.probe.exp(),
                        (-solver.probe).exp()
                    );
                    solver.probe = -solver.probe;
                    probe_reversed = true;
                    continue 'iterations;
                }
                Err(e) => return Err(e),
            }
            summaries.push(s);
        }
        let f = [
            (strengths[0] / targets[0]).ln(),
            (strengths[1] / targets[1]).ln(),
        ];
        solver.push(x, f);
        let it = PairIteration {
            iteration,
            knobs: k,
            strengths,
            errors: [
                strengths[0] / targets[0] - 1.0,
                strengths[1] / targets[1] - 1.0,
            ],
            disc_damage: (
                summaries[1].damaged_at_peak,
                summaries[1].failed_at_peak,
                summaries[1].first_failure_fraction,
            ),
            ucs_damage: (summaries[0].damaged_at_peak, summaries[0].failed_at_peak),
            materials: materials(&b, opts.second),
        };
        report(&it);
        let ok = it.errors.iter().all(|e| e.abs() <= opts.tolerance);
        done.push(it);
        last = (b, d);
        if ok {
            return Ok(PairCalibration {
                iterations: done,
                sensitivity: solver.probed,
                block: last.0,
                disc: last.1,
                converged: true,
            });
        }
    }
    Ok(PairCalibration {
        iterations: done,
        sensitivity: solver.probed,
        block: last.0,
        disc: last.1,
        converged: false,
    })
}

/// Header of the per-iteration table [`pair_row`] prints.
pub fn pair_header(second: Knob) -> String {
    format!(
        "{:>4} {:>10} {:>10} {:>11} {:>9} {:>10} {:>9} {:>16}",
        "iter",
        "scale",
        second.column(),
        "UCS (MPa)",
        "error %",
        "BTS (MPa)",
        "error %",
        "disc dmg/failed"
    )
}

/// One line of the per-iteration table.
pub fn pair_row(it: &PairIteration) -> String {
    format!(
        "{:>4} {:>10.6} {:>10.6} {:>11.4} {:>+9.3} {:>10.4} {:>+9.3} {:>16}",
        it.iteration,
        it.knobs[0],
        it.knobs[1],
        it.strengths[0] / 1e6,
        100.0 * it.errors[0],
        it.strengths[1] / 1e6,
        100.0 * it.errors[1],
        format!("{}/{}", it.disc_damage.0, it.disc_damage.1)
    )
}

/// `calibration.csv` of a two-target calibration: a units line, the column
/// names, one row per iteration (SI).
pub fn pair_csv(cal: &PairCalibration, second: Knob) -> String {
    let mut cols: Vec<(String, &str)> = [
        ("iteration", "1"),
        ("scale", "1"),
        (second.column(), "1"),
        ("ucs", "Pa"),
        ("bts", "Pa"),
        ("ucs_error", "1"),
        ("bts_error", "1"),
        ("disc_damaged_at_peak", "1"),
        ("disc_failed_at_peak", "1"),
        ("disc_first_failure_fraction", "1"),
        ("ucs_damaged_at_peak", "1"),
        ("ucs_failed_at_peak", "1"),
    ]
    .into_iter()
    .map(|(n, u)| (n.to_string(), u))
    .collect();
    let unit = match second {
        Knob::Tension | Knob::Scale => "Pa",
        _ => "1",
    };
    if let Some(first) = cal.iterations.first() {
        for (name, _, _, _) in &first.materials {
            cols.push((format!("{name}_compressive_strength"), "Pa"));
            cols.push((format!("{name}_tensile_strength"), "Pa"));
            if !matches!(second, Knob::Tension | Knob::Scale) {
                cols.push((format!("{name}_{}", second.column()), unit));
            }
        }
    }
    let units: Vec<String> = cols.iter().map(|(n, u)| format!("{n} [{u}]")).collect();
    let names: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
    let mut s = format!("# units: {}\n{}\n", units.join(", "), names.join(","));
    for it in &cal.iterations {
        let _ = write!(
            s,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{},{},{},{},{}",
            it.iteration,
            it.knobs[0],
            it.knobs[1],
            it.strengths[0],
            it.strengths[1],
            it.errors[0],
            it.errors[1],
            it.disc_damage.0,
            it.disc_damage.1,
            it.disc_damage
                .2
                .map(|v| format!("{v:e}"))
                .unwrap_or_default(),
            it.ucs_damage.0,
            it.ucs_damage.1,
        );
        for (_, sc, st, v) in &it.materials {
            let _ = write!(s, ",{sc:e},{st:e}");
            if !matches!(second, Knob::Tension | Knob::Scale) {
                let _ = write!(s, ",{v:e}");
            }
        }
        s.push('\n');
    }
    s
}

/// The name a calibrated case is written under: `<name>-calibrated` (a trailing
/// `-calibrated` of the input is not doubled).
pub fn calibrated_name(name: &str) -> String {
    format!("{}-calibrated", name.trim_end_matches("-calibrated"))
}

/// The two calibrated cases as written: the last iteration's, renamed, their
/// descriptions saying how they were calibrated.
pub fn calibrated_cases(cal: &PairCalibration, opts: &PairOptions) -> (Case, Case) {
    let last = cal.iterations.last();
    let note = format!(
        "Strengths calibrated by `rocksph calibrate` (MODEL.md 10.2) to a UCS of {:.6e} Pa and a Brazilian tensile strength of {:.6e} Pa within {} at {} /s, {} iteration(s), factors {:.6} (σc and σt) and {:.6} ({}) on the constants of the original cases: simulated UCS {:.6e} Pa ({:+.3} %), tensile strength {:.6e} Pa ({:+.3} %). The UCS case and the disc hold the same material constants.",
        opts.target_ucs,
        opts.target_bts,
        opts.tolerance,
        opts.rate,
        cal.iterations.len(),
        last.map(|l| l.knobs[0]).unwrap_or(f64::NAN),
        last.map(|l| l.knobs[1]).unwrap_or(f64::NAN),
        opts.second.name(),
        last.map(|l| l.strengths[0]).unwrap_or(f64::NAN),
        100.0 * last.map(|l| l.errors[0]).unwrap_or(f64::NAN),
        last.map(|l| l.strengths[1]).unwrap_or(f64::NAN),
        100.0 * last.map(|l| l.errors[1]).unwrap_or(f64::NAN),
    );
    let finish = |c: &Case| {
        let mut c = c.clone();
        c.name = calibrated_name(&c.name);
        if !c.description.is_empty() {
            c.description.push(' ');
        }
        c.description.push_str(&note);
        c
    };
    (finish(&cal.block), finish(&cal.disc))
}

/// The error for a two-target calibration that ran out of iterations.
pub fn pair_not_converged(cal: &PairCalibration, opts: &PairOptions) -> CalibrateError {
    let last = cal.iterations.last();
    CalibrateError::PairNotConverged {
        iterations: cal.iterations.len() as u32,
        ucs: last.map(|l| l.strengths[0]).unwrap_or(f64::NAN),
        bts: last.map(|l| l.strengths[1]).unwrap_or(f64::NAN),
        ucs_error: 100.0 * last.map(|l| l.errors[0]).unwrap_or(f64::NAN),
        bts_error: 100.0 * last.map(|l| l.errors[1]).unwrap_or(f64::NAN),
        tolerance: 100.0 * opts.tolerance,
    }
}
