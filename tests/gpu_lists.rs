//! The GPU's Verlet neighbour lists (shaders/neighbours.wgsl,
//! shaders/shared/neighbour_list.wgsl): their work counts and when they are
//! rebuilt. What each test compares against:
//! - candidates per kept pair: the entries of the lists (what every gather
//!   walks) over the pairs within the support, counted on the GPU as
//!   `rocksph bench` counts them, against the bound 1.5 the lists' skin is sized
//!   for (`buffers::LIST_SKIN`), at h/dx = 1 (the benchmark scenes) and 1.2;
//! - rebuilds: step by step, the GPU's build counter (read back from the GPU)
//!   against the skin criterion evaluated on the host from the downloaded
//!   displacements (a rebuild exactly when some particle has moved more than
//!   half the skin since the last build), on a quasi-static platen run (one
//!   build: nothing moves that far) and on the same run with a lateral velocity
//!   jump (a rebuild about every tenth step);
//! - the jump run against the CPU reference (the lists miss no pair: the fields
//!   agree as in tests/gpu_neighbours.rs, 1e-4 of each field's largest value);
//! - a reordering marks the lists stale (one build after each);
//! - lists given too few slots overflow, are detected on the GPU, grow, and the
//!   run gives the fields of a run with lists large enough (1e-5: two GPU runs
//!   whose binning ranks may differ in order on several lavapipe threads).

mod gpu_common;

use gpu_common::{assert_fields_within, case, gpu, rel_max, BLOCK_3D};
use rocksph::gpu::buffers::LIST_SKIN;
use rocksph::gpu::{GpuContext, GpuStepper};
use rocksph::state::{Group, ParticleState, Scene, StepControl, Stepper};
use rocksph::tools::compare::compare_from;

/// Laterally free platens, so that a lateral velocity jump slides the specimen
/// between them unhindered.
fn block(h_over_dx: &str) -> (Scene, ParticleState) {
    let c = case(
        BLOCK_3D,
        &[
            &format!("particles.h_over_dx={h_over_dx}"),
            "loading.lateral=\"free\"",
        ],
    );
    let s = rocksph::setup::try_build(&c).expect("build");
    (Scene::new(&c), s)
}

fn controls(scene: &Scene, steps: usize) -> Vec<StepControl> {
    let dt = scene.at_rest_dt();
    (0..steps)
        .map(|k| StepControl {
            dt,
            time: k as f64 * dt,
            boundary_speed: scene.case.loading.v0(),
            confinement: 0.0,
        })
        .collect()
}

/// Step `s` one step at a time (no reordering) and check after each step that
/// the GPU rebuilt its lists exactly when the skin criterion, evaluated on the
/// host from the downloaded displacements, says so. Returns the builds.
fn check_rebuilds(ctx: &GpuContext, scene: &Scene, s: &ParticleState, steps: usize) -> u32 {
    let mut g = GpuStepper::new(ctx, scene).expect("stepper");
    g.reorder_every = 0;
    g.upload(s).expect("upload");
    let half_skin = 0.5 * LIST_SKIN * scene.kernel.support();
    let disp = |st: &ParticleState| -> Vec<[f64; 3]> {
        (0..st.len())
            .map(|i| std::array::from_fn(|k| st.x[i][k] - st.x0[i][k]))
            .collect()
    };
    let mut built: Option<Vec<[f64; 3]>> = None;
    let mut now = disp(s);
    let mut expected = 0u32;
    let mut closest = f64::INFINITY;
    for (k, ctl) in controls(scene, steps).iter().enumerate() {
        // The criterion at the step's start (the displacements after step k - 1).
        let stale = built.as_ref().is_none_or(|b| {
            let moved = now
                .iter()
                .zip(b)
                .map(|(u, v)| (0..3).map(|a| (u[a] - v[a]).powi(2)).sum::<f64>().sqrt())
                .fold(0.0, f64::max);
            closest = closest.min((moved - half_skin).abs() / half_skin);
            moved > half_skin
        });
        if stale {
            expected += 1;
            built = Some(now.clone());
        }
        g.advance(std::slice::from_ref(ctl)).expect("advance");
        let builds = g.list_stats().expect("list stats").builds;
        assert_eq!(builds, expected, "builds after step {}", k + 1);
        now = disp(&g.download().expect("download"));
    }
    eprintln!(
        "{steps} steps: {expected} builds, the closest decision {:.1} % of half the skin away",
        100.0 * closest
    );
    expected
}

/// The lists walk at most 1.5 candidates per kept pair (h/dx = 1 and 1.2).
#[test]
fn lists_walk_few_candidates_per_kept_pair() {
    let Some(ctx) = gpu() else { return };
    for h in ["1.0", "1.2"] {
        let (scene, s) = block(h);
        let mut g = GpuStepper::new(&ctx, &scene).expect("stepper");
        g.upload(&s).expect("upload");
        g.advance(&controls(&scene, 20)).expect("advance");
        let (candidates, kept) = g.count_pairs().expect("pair counts");
        let stats = g.list_stats().expect("list stats");
        let n = s.len() as f64;
        let ratio = candidates as f64 / kept as f64;
        eprintln!(
            "h/dx = {h}: {:.1} candidates and {:.1} kept pairs per particle ({ratio:.3} per kept), longest list {} of {} slots",
            candidates as f64 / n,
            kept as f64 / n,
            stats.longest,
            stats.slots
        );
        assert!(
            kept > 0 && ratio <= 1.5,
            "h/dx = {h}: {ratio:.3} candidates per kept pair"
        );
        assert!(stats.longest <= stats.slots);
    }
}

/// Quasi-static: one build in 300 steps; with a lateral velocity jump that moves
/// every specimen particle half the skin in 9.5 steps: a rebuild every tenth
/// step or so, each exactly when the skin criterion says so; and the jump run
/// against the CPU reference.
#[test]
fn lists_are_rebuilt_only_when_the_skin_criterion_says_so() {
    let Some(ctx) = gpu() else { return };
    let (scene, s) = block("1.2");
    let steps = 300;
    let quasi = check_rebuilds(&ctx, &scene, &s, steps);
    assert_eq!(quasi, 1, "quasi-static: the first build only");

    let mut jump = s.clone();
    let speed = 0.5 * LIST_SKIN * scene.kernel.support() / (9.5 * scene.at_rest_dt());
    for i in 0..jump.len() {
        if jump.group[i] == Group::Specimen {
            jump.v[i][0] += speed;
        }
    }
    let jumped = check_rebuilds(&ctx, &scene, &jump, steps);
    assert!(
        (20..=40).contains(&jumped),
        "a jump of {speed:.1} m/s: {jumped} builds in {steps} steps (about 30 expected)"
    );

    let r = compare_from(&scene, &jump, &ctx, 100, 20).expect("compare");
    assert_fields_within(&r, "jump run, ", 1e-4);
}

/// A reordering (every 100 steps by default) marks the lists stale: 202
/// quasi-static steps build three times (steps 1, 101 and 201; a fourth would
/// come at step 301).
#[test]
fn a_reordering_rebuilds_the_lists() {
    let Some(ctx) = gpu() else { return };
    let (scene, s) = block("1.2");
    let mut g = GpuStepper::new(&ctx, &scene).expect("stepper");
    assert_eq!(g.reorder_every, 100);
    g.upload(&s).expect("upload");
    g.advance(&controls(&scene, 202)).expect("advance");
    assert_eq!(g.list_stats().expect("list stats").builds, 3);
}

/// Lists of 8 slots (the scene needs about 80) overflow at the first build: the
/// GPU stops the step, the lists grow once, and the run's fields equal those of
/// a run with lists large enough.
#[test]
fn an_overflowing_list_grows_and_loses_nothing() {
    let Some(ctx) = gpu() else { return };
    let (scene, s) = block("1.2");
    let ctl = controls(&scene, 40);
    let mut small = GpuStepper::new(&ctx, &scene).expect("stepper");
    small.list_slots = 8;
    small.upload(&s).expect("upload");
    small.advance(&ctl).expect("advance");
    let stats = small.list_stats().expect("list stats");
    assert_eq!(small.stats.list_grows, 1);
    assert_eq!(small.stats.steps, 40);
    assert!(stats.slots >= stats.longest && stats.slots > 8, "{stats:?}");
    let mut large = GpuStepper::new(&ctx, &scene).expect("stepper");
    large.upload(&s).expect("upload");
    large.advance(&ctl).expect("advance");
    assert_eq!(large.stats.list_grows, 0);
    let (a, b) = (
        small.download().expect("download"),
        large.download().expect("download"),
    );
    let flat = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flatten().copied().collect() };
    let u = |st: &ParticleState| -> Vec<[f64; 3]> {
        (0..st.len())
            .map(|i| std::array::from_fn(|k| st.x[i][k] - st.x0[i][k]))
            .collect()
    };
    let e_u = rel_max(&flat(&u(&a)), &flat(&u(&b)));
    let e_v = rel_max(&flat(&a.v), &flat(&b.v));
    let e_s = rel_max(&a.mean_stress, &b.mean_stress);
    eprintln!("grown lists against large ones: displacement {e_u:.1e}, velocity {e_v:.1e}, mean stress {e_s:.1e}; {stats:?}");
    assert!(e_u < 1e-5 && e_v < 1e-5 && e_s < 1e-5);
}
