//! Specimens cut from a parent block (issue 5 item 3; thesis ch. 9: the granite
//! cylinders, samples 1 and 2, cut from the top and bottom of a 50 x 50 x 100 mm
//! Voronoi prism; ch. 8: the UCS block and the Brazilian disc from one parent;
//! MODEL.md 10.2, 11; `setup::cut`):
//!
//! - a cut specimen's particles carry exactly the grain, mineral, density and
//!   strength factor of the same points of the whole parent built as a specimen
//!   of its own (3-D and 2-D, coarse);
//! - the parent's realised mineral fractions are within the fraction tolerance,
//!   and are what the whole parent's particles realise;
//! - the coarse 3-D granite sample runs to post-peak on the GPU path with the
//!   damage invariants holding, its pre-peak curve within 1 % RMS of the CPU
//!   reference;
//! - the parent's case fields are validated with errors naming the field.

mod common;
mod gpu_common;

use gpu_common::runs::{curve_rms, Invariants};
use gpu_common::{case, gpu};
use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run_from, RunOptions, RunResult};
use rocksph::gpu::GpuStepper;
use rocksph::setup::cut::{build_cut, parent_report};
use rocksph::setup::microstructure::{realised_fractions, voronoi_params};
use rocksph::state::{Group, ParticleState, Scene, Stepper};
use std::collections::HashMap;

const SAMPLE1: &str = include_str!("../cases/ucs-3d-granite-sample1-coarse.json");
const SAMPLE2: &str = include_str!("../cases/ucs-3d-granite-sample2-coarse.json");
const PRISM: &str = include_str!("../cases/ucs-3d-granite-prism.json");
const BLOCK_2D: &str = include_str!("../cases/ucs-2d-n1-2-cut.json");
const DISC_2D: &str = include_str!("../cases/brazilian-2d-n1-2-cut.json");

/// Integer key of a position on a lattice of spacing dx/2 (every lattice here
/// is cell- or node-centred, so positions are multiples of dx/2).
fn key(p: &[f64; 3], dx: f64) -> [i64; 3] {
    p.map(|c| (2.0 * c / dx).round() as i64)
}

/// The grain of every particle of a cut case, from `setup::cut::build_cut`.
fn grains(c: &Case, s: &ParticleState) -> Vec<u32> {
    let (p, parent) = voronoi_params(&c.heterogeneity).expect("voronoi");
    let parent = parent.expect("a parent block");
    build_cut(
        &s.x0,
        &s.group,
        c.dimension.dims(),
        c.particles.spacing,
        parent,
        &p,
    )
    .expect("cut")
    .micro
    .grain
}

/// Every specimen particle of `cut` against the particle of `whole` (the
/// parent built as a specimen, offset 0) at its parent position x + offset (the
/// offset in force): present, and the same grain, mineral, ρ0, mass and strength
/// factor, bit for bit (the claim is identity, not closeness). Returns the
/// number of particles compared.
fn compare_cut(cut: &Case, whole: &Case) -> usize {
    let (sc, sw) = (
        rocksph::setup::try_build(cut).expect("cut specimen"),
        rocksph::setup::try_build(whole).expect("whole parent"),
    );
    let (gc, gw) = (grains(cut, &sc), grains(whole, &sw));
    let dx = cut.particles.spacing;
    let offset = parent_report(cut).expect("parent").expect("report").offset;
    let at: HashMap<[i64; 3], usize> = (0..sw.len())
        .filter(|&i| sw.group[i] == Group::Specimen)
        .map(|i| (key(&sw.x0[i], dx), i))
        .collect();
    let mut compared = 0;
    for i in (0..sc.len()).filter(|&i| sc.group[i] == Group::Specimen) {
        let mut q = sc.x0[i];
        for (c, o) in q.iter_mut().zip(&offset) {
            *c += o;
        }
        let j = *at
            .get(&key(&q, dx))
            .unwrap_or_else(|| panic!("{}: particle {i} at {q:?} is not in the parent", cut.name));
        assert!(
            (0..3).all(|d| (sw.x0[j][d] - q[d]).abs() < 1e-9 * dx),
            "{}: particle {i} at {q:?}, parent point {:?}",
            cut.name,
            sw.x0[j]
        );
        assert_eq!(gc[i], gw[j], "{}: grain of particle {i}", cut.name);
        assert_eq!(
            sc.material[i], sw.material[j],
            "{}: mineral of {i}",
            cut.name
        );
        assert_eq!(sc.rho[i], sw.rho[j], "{}: ρ0 of {i}", cut.name);
        assert_eq!(sc.mass[i], sw.mass[j], "{}: mass of {i}", cut.name);
        assert_eq!(
            sc.strength_factor[i].to_bits(),
            sw.strength_factor[j].to_bits(),
            "{}: strength factor of {i}",
            cut.name
        );
        compared += 1;
    }
    let specimen = sc.group.iter().filter(|g| **g == Group::Specimen).count();
    assert_eq!(compared, specimen);
    // Not a trivial identity: the cut holds several minerals and scattered factors.
    let minerals = realised_fractions(&sc.material, &sc.group, 3);
    assert!(minerals.iter().all(|f| *f > 0.0), "{minerals:?}");
    eprintln!(
        "{}: {compared} specimen particles, offset {offset:?} m, fractions {minerals:?}, identical to the whole parent's",
        cut.name
    );
    compared
}

/// 3-D: samples 1 and 2 (the top and bottom cylinders, coarse dx = 3.125 mm)
/// against the whole 50 x 50 x 100 mm prism case at the same spacing.
#[test]
fn cut_cylinders_carry_the_prism_microstructure() {
    let prism = case(PRISM, &["particles.spacing=3.125e-3"]);
    for json in [SAMPLE1, SAMPLE2] {
        let c = case(json, &[]);
        assert!(compare_cut(&c, &prism) > 1000);
    }
}

/// 2-D: the ch. 8 UCS block and Brazilian disc (dx = 1 mm) against their
/// 100 x 100 mm parent built as a box specimen.
#[test]
fn cut_block_and_disc_carry_the_parent_microstructure() {
    let whole = case(
        BLOCK_2D,
        &[
            "particles.spacing=1e-3",
            r#"geometry={"shape":"box","size":[0.1,0.1]}"#,
            "heterogeneity.parent.offset=[0,0]",
        ],
    );
    for json in [BLOCK_2D, DISC_2D] {
        let c = case(json, &["particles.spacing=1e-3"]);
        assert!(compare_cut(&c, &whole) > 1000);
    }
}

/// The parent's realised fractions (MODEL.md 10.2): each within the case's
/// tolerance (1 %) of 0.6 / 0.3 / 0.1, for the thesis-resolution prism
/// (1 024 000 lattice points at dx = 0.625 mm; the thesis realised 59.28 / 30.54 /
/// 10.18 %); and at coarse dx equal to the fractions the whole prism's own
/// specimen particles realise, counted from the built state (the parent count
/// streams the lattice without storing it; this counts the stored particles).
#[test]
fn parent_fractions_within_tolerance() {
    let targets = [("feldspar", 0.6), ("quartz", 0.3), ("biotite", 0.1)];
    let full = case(include_str!("../cases/ucs-3d-granite-sample1.json"), &[]);
    let r = parent_report(&full).expect("parent").expect("report");
    let s = rocksph::setup::try_build(&full).expect("sample 1");
    let specimen = s.group.iter().filter(|g| **g == Group::Specimen).count();
    eprintln!(
        "prism at dx = 0.625 mm: {} lattice points, realised {:?} ({} draws); the thesis: 59.28 / 30.54 / 10.18 %; sample 1: {specimen} specimen particles, realised {:?}",
        r.particles,
        r.fractions,
        r.draws,
        realised_fractions(&s.material, &s.group, 3)
    );
    assert_eq!(r.particles, 80 * 80 * 160);
    // The thesis' sample count (MODEL.md 11).
    assert_eq!(specimen, 241_152);
    for (m, t) in targets {
        assert!(
            (r.fractions[m] - t).abs() <= 0.01,
            "{m}: {}",
            r.fractions[m]
        );
    }
    let prism = case(PRISM, &["particles.spacing=3.125e-3"]);
    let r = parent_report(&prism).expect("parent").expect("report");
    let s = rocksph::setup::try_build(&prism).expect("prism");
    let f = realised_fractions(&s.material, &s.group, 3);
    for (k, (m, t)) in targets.iter().enumerate() {
        assert_eq!(f[k], r.fractions[*m], "{m}");
        assert!((f[k] - t).abs() <= 0.01, "{m}: {}", f[k]);
    }
    // summary.json of a one-step run of a cut sample: the specimen's fractions
    // (from its particles) and the parent's.
    let c = case(SAMPLE1, &["run.max_steps=1"]);
    let run = common::run_cpu(&c);
    let s = rocksph::setup::try_build(&c).expect("sample 1");
    let f = realised_fractions(&s.material, &s.group, 3);
    let sm = run.summary.mineral_fractions.expect("mineral_fractions");
    let pm = run
        .summary
        .parent_mineral_fractions
        .expect("parent_mineral_fractions");
    let r = parent_report(&c).expect("parent").expect("report");
    for (k, (m, _)) in targets.iter().enumerate() {
        assert_eq!(sm[*m], f[k], "{m}");
        assert_eq!(pm[*m], r.fractions[*m], "{m}");
    }
}

/// Run `c` on `stepper` from its initial state with the damage invariants
/// checked at every history sample.
fn run_checked(c: &Case, stepper: &mut dyn Stepper) -> (RunResult, usize, usize) {
    let scene = Scene::new(c);
    let (state, extras) = rocksph::tools::run::prepare(c).expect("build");
    let mut inv = Invariants::new(stepper, u64::from(c.output.history_every));
    let opts = RunOptions {
        extras,
        ..Default::default()
    };
    let r = run_from(&scene, state, &mut inv, &opts).expect("run");
    (r, inv.checks, inv.max_damaged)
}

/// The coarse granite sample 1 (cases/ucs-3d-granite-sample1-coarse.json,
/// 2704 particles) at 120 /s (v0 = 1.8 m/s, MODEL.md 11) to 70 % of the peak
/// after it, on both paths: the damage invariants (D in [0, 1] and never
/// decreasing per particle, εp never decreasing, no NaN) at every history
/// sample, both runs stopping after the peak, and the GPU's pre-peak
/// stress_avg(strain) curve within 1 % RMS of the CPU peak of the CPU reference
/// (the damage issue's acceptance figure; the paths differ by f32 rounding only).
/// `summary.json`'s fractions: the specimen's and the parent's.
#[test]
fn coarse_sample_runs_post_peak_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let c = case(
        SAMPLE1,
        &["loading.v0=1.8", "output.vtk_every=0", "run.max_steps=5000"],
    );
    let scene = Scene::new(&c);
    let mut cpu = CpuStepper::new(&scene);
    let (rc, cpu_checks, cpu_damaged) = run_checked(&c, &mut cpu);
    let mut g = GpuStepper::new(&ctx, &scene).expect("GPU stepper");
    let (rg, gpu_checks, gpu_damaged) = run_checked(&c, &mut g);
    let (rms, samples) = curve_rms(&rc, &rg, false);
    let peak_rel = (rg.summary.peak_stress - rc.summary.peak_stress) / rc.summary.peak_stress;
    eprintln!(
        "{}: CPU {} steps ({}), GPU {} steps ({}); peak CPU {:.4} MPa at strain {:.4e}, GPU {:+.3e} relative; pre-peak RMS {rms:.3e} over {samples} samples; invariants checked {cpu_checks} (CPU) / {gpu_checks} (GPU) times, up to {cpu_damaged} / {gpu_damaged} damaged particles; CPU {:.1} s, GPU {:.1} s",
        c.name,
        rc.summary.steps,
        rc.summary.stop_reason,
        rg.summary.steps,
        rg.summary.stop_reason,
        rc.summary.peak_stress / 1e6,
        rc.summary.strain_at_peak,
        peak_rel,
        rc.summary.wall_seconds,
        rg.summary.wall_seconds
    );
    for r in [&rc, &rg] {
        assert!(
            r.summary.stop_reason.contains("of the peak"),
            "{}: stopped on '{}', not after the peak",
            r.summary.backend,
            r.summary.stop_reason
        );
        assert!(
            r.summary.mineral_fractions.is_some() && r.summary.parent_mineral_fractions.is_some()
        );
    }
    assert!(
        gpu_checks >= 10 && gpu_damaged > 100,
        "the run damages the sample"
    );
    assert!(rms < 0.01, "pre-peak RMS {rms:.3e} > 1 %");
}

/// The parent's fields are checked: sizes per dimension, none smaller than the
/// specimen, an offset that keeps the specimen inside, each error naming the
/// field.
#[test]
fn parent_fields_are_validated() {
    for (set, field) in [
        (
            "heterogeneity.parent.size=[0.05,0.05]",
            "heterogeneity.parent.size",
        ),
        (
            "heterogeneity.parent.size=[0.05,0.05,0.0]",
            "heterogeneity.parent.size[2]",
        ),
        (
            "heterogeneity.parent.size=[0.04,0.05,0.1]",
            "heterogeneity.parent.size[0]",
        ),
        (
            "heterogeneity.parent.offset=[0,0,0.04]",
            "heterogeneity.parent.offset[2]",
        ),
        (
            "heterogeneity.parent.offset=[0,0]",
            "heterogeneity.parent.offset",
        ),
    ] {
        let e = Case::from_json(SAMPLE1, &[set.to_string()]).expect_err(set);
        let msg = e.to_string();
        assert!(msg.starts_with(&format!("{field}:")), "{set}: {msg}");
    }
    let e = Case::from_json(SAMPLE1, &[r#"heterogeneity.parent.color=1"#.to_string()])
        .expect_err("unknown field");
    assert!(e.to_string().contains("color"), "{e}");
}
