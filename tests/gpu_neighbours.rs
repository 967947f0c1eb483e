//! The GPU neighbour search: binning and prefix sum (every particle binned
//! exactly once; slot starts equal a sequential exclusive scan of the per-slot
//! counts; each particle's cell key and slot as the host computes them), on a count
//! large enough for a three-level scan and not a workgroup multiple; and
//! particles flung far outside the initial box still found, with nothing lost.

// Index loops over tensor components and lattice axes mirror the equations.
#![allow(clippy::needless_range_loop)]

mod gpu_common;

use gpu_common::{assert_fields_within, case, gpu, perturb, rel_max, Lcg, BLOCK_2D, BLOCK_3D};
use rocksph::cpu::{correction, integrate_velocity, momentum, neighbours, velocity_gradient};
use rocksph::gpu::GpuStepper;
use rocksph::physics::tensor::IDENTITY;
use rocksph::state::{Group, ParticleState, Scene, StepControl, Stepper};
use rocksph::tools::compare::compare_from;

/// The host twin of shaders/shared/cells.wgsl::hash_cell.
fn hash(c: [i32; 3], (mask, ky, kz): (u32, u32, u32)) -> u32 {
    (c[0] as u32)
        .wrapping_add((c[1] as u32).wrapping_mul(ky))
        .wrapping_add((c[2] as u32).wrapping_mul(kz))
        & mask
}

/// The host twin of shaders/shared/cells.wgsl::cell_key.
fn cell_key(c: [i32; 3]) -> u32 {
    (c[0] as u32 & 0x7ff) | ((c[1] as u32 & 0x7ff) << 11) | ((c[2] as u32 & 0x3ff) << 22)
}

fn pick<T: Clone>(v: &[T], n: usize) -> Vec<T> {
    vec![v[0].clone(); n]
}

/// Check the binning of state `s` on the GPU.
fn check_binning(g: &mut GpuStepper, s: &ParticleState, cell: f64) {
    let n = s.len();
    let (starts, sorted, cellc) = g.debug_bin().expect("binning");
    let hp = g.hash_params().expect("hash");
    let sizes = rocksph::gpu::buffers::Sizes::new(n, 1, 65_535);
    let (table, counts_len) = (sizes.table, sizes.counts_len);
    assert_eq!(starts.len(), counts_len);
    // Every particle exactly once.
    let mut seen = vec![0u32; n];
    for &i in &sorted {
        seen[i as usize] += 1;
    }
    assert!(
        seen.iter().all(|&c| c == 1),
        "a particle is binned {} times or not at all",
        seen.iter().find(|&&c| c != 1).unwrap()
    );
    // Cells, keys and slots as the host computes them (f32 position x0 + u, as
    // uploaded). A coordinate within rounding of a cell face may land on either
    // side: then either cell is right.
    let mut boundary_cases = 0;
    for i in 0..n {
        let [key, slot] = cellc[i];
        let mut axes: Vec<Vec<i32>> = Vec::new();
        for k in 0..3 {
            // As the shader: f32 x0 + f32 u, times the f32 inverse cell size.
            let x = (s.x0[i][k] as f32) + ((s.x[i][k] - s.x0[i][k]) as f32);
            let q = (x * (1.0 / cell) as f32) as f64;
            if (q - q.round()).abs() < 4.0 * f32::EPSILON as f64 * q.abs() + 1e-4 {
                boundary_cases += 1;
                axes.push(vec![q.round() as i32 - 1, q.round() as i32]);
            } else {
                axes.push(vec![q.floor() as i32]);
            }
        }
        let found = axes[0].iter().any(|&cx| {
            axes[1].iter().any(|&cy| {
                axes[2]
                    .iter()
                    .any(|&cz| key == cell_key([cx, cy, cz]) && slot == hash([cx, cy, cz], hp))
            })
        });
        assert!(
            found,
            "particle {i}: key {key:#x} and slot {slot} are not those of its host cell(s) {axes:?}"
        );
    }
    // The prefix sum: starts = exclusive scan of the per-slot counts.
    let mut counts = vec![0u32; counts_len];
    for c in &cellc {
        counts[c[1] as usize] += 1;
    }
    let mut acc = 0u32;
    for k in 0..counts_len {
        assert_eq!(starts[k], acc, "slot start {k}");
        acc += counts[k];
    }
    assert_eq!(acc as usize, n);
    // Each slot's range holds exactly its particles.
    for slot in 0..table {
        for k in starts[slot]..starts[slot + 1] {
            assert_eq!(cellc[sorted[k as usize] as usize][1] as usize, slot);
        }
    }
    eprintln!("binning of {n} particles: {table} slots, {} scan entries, {boundary_cases} coordinates on a cell face", counts_len);
}

#[test]
fn binning_and_prefix_sum_large() {
    let Some(ctx) = gpu() else { return };
    // 70 001 particles: 131 072 slots, a 3-level scan (131 328 → 768 → 256).
    let c = case(BLOCK_3D, &[]);
    let scene = Scene::new(&c);
    let n = 70_001;
    let mut r = Lcg(7);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    let proto = s.clone();
    s.x0 = (0..n)
        .map(|_| [0.02 * r.next(), 0.02 * r.next(), 0.03 * r.next()])
        .collect();
    s.x =
        s.x0.iter()
            .map(|x| [x[0] + 1e-5 * r.next(), x[1], x[2] - 1e-5 * r.next()])
            .collect();
    s.v = pick(&proto.v, n);
    s.rho = pick(&proto.rho, n);
    s.mass = pick(&proto.mass, n);
    s.energy = pick(&proto.energy, n);
    s.mean_stress = pick(&proto.mean_stress, n);
    s.dev_stress = pick(&proto.dev_stress, n);
    s.group = vec![Group::Specimen; n];
    s.material = vec![0; n];
    s.damage = pick(&proto.damage, n);
    s.plastic_strain = pick(&proto.plastic_strain, n);
    s.strength_factor = pick(&proto.strength_factor, n);
    s.surface = pick(&proto.surface, n);
    let mut g = GpuStepper::new(&ctx, &scene).expect("stepper");
    g.upload(&s).expect("upload");
    check_binning(&mut g, &s, scene.kernel.support());
}

/// Move a cluster of particles (all within 3h of one interior particle) by the
/// same far displacement, and a few single particles very far away, with large
/// velocities; the last single is the key twin of particle `n / 4`: `wrap` cells
/// of size `cell` away along x, a multiple of the key's period 2^11 and of the
/// slot table, so that it lands in the same slot with the same cell key and only
/// the build's radius test keeps it out of that particle's list. Returns the
/// indices moved (the singles last).
fn fling(s: &mut ParticleState, h: f64, cell: f64, wrap: usize) -> Vec<usize> {
    let n = s.len();
    let centre = s.x[n / 2];
    let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    let cluster: Vec<usize> = (0..n)
        .filter(|&i| s.group[i] == Group::Specimen && d2(s.x[i], centre) < (3.0 * h).powi(2))
        .collect();
    // The cluster moves rigidly from its reference positions by an exactly
    // representable offset, so u_i − u_j is exact within it. (A perturbed cluster
    // 37 m away would have its f32 displacements rounded to ~4e-6 m, 1 % of h:
    // the resolution of an f32 displacement, not an error of the search.)
    let shift = [37.5, -12.25, 0.0];
    for &i in &cluster {
        for k in 0..2 {
            s.x[i][k] = s.x0[i][k] + shift[k];
        }
        s.v[i] = [40.0, -25.0, 0.0];
    }
    let mut moved = cluster.clone();
    for (k, i) in [3usize, n / 3, n - 200].into_iter().enumerate() {
        let far = [
            [-5.0e3, 2.0e3, 0.0],
            [1.0e4, 1.0e4, 0.0],
            [-3.0e2, -7.0e3, 0.0],
        ][k];
        s.x[i] = far;
        s.v[i] = [300.0 * (k as f64 + 1.0), -150.0, 0.0];
        moved.push(i);
    }
    let (twin, of) = (n - 100, n / 4);
    assert!(!moved.contains(&of) && !moved.contains(&twin));
    s.x[twin] = [s.x[of][0] + wrap as f64 * cell, s.x[of][1], s.x[of][2]];
    s.v[twin] = [20.0, 0.0, 0.0];
    moved.push(twin);
    moved
}

/// The single particles [`fling`] moves (after its cluster).
const SINGLES: usize = 4;

#[test]
fn flung_particles_are_found_and_nothing_is_lost() {
    let Some(ctx) = gpu() else { return };
    let c = case(BLOCK_2D, &[]);
    let scene = Scene::new(&c);
    let mut s = rocksph::setup::try_build(&c).expect("build");
    perturb(&mut s, scene.dims, scene.dx, 11);
    let cell = scene.kernel.support();
    let table = rocksph::gpu::buffers::Sizes::new(s.len(), 1, 65_535).table;
    let wrap = table.max(2048);
    let moved = fling(&mut s, scene.h, cell, wrap);
    let n = s.len();
    eprintln!(
        "{n} particles, {} flung (a cluster of {} and {SINGLES} singles, the last the key twin of particle {} at {wrap} cells)",
        moved.len(),
        moved.len() - SINGLES,
        n / 4
    );
    let mut g = GpuStepper::new(&ctx, &scene).expect("stepper");
    g.upload(&s).expect("upload");
    check_binning(&mut g, &s, cell);
    // The twin shares its cell key and slot with particle n / 4 (so the build
    // meets it among that cell's candidates and must reject it by distance).
    let (_, _, cellc) = g.debug_bin().expect("binning");
    assert_eq!(cellc[n - 100], cellc[n / 4], "the key twin's key and slot");

    // Neighbour sums against the CPU (whose hash map has no box at all): the
    // correction matrices, accelerations and velocity gradients, 1e-5 relative
    // as in tests/gpu_passes.rs; a lost or double-counted neighbour of a flung
    // particle would be a difference of order 1.
    let ctl = StepControl {
        dt: 2.0e-8,
        time: 0.0,
        boundary_speed: 0.05,
        confinement: 0.0,
    };
    let nb = neighbours::find(&s.x, scene.dims, &scene.kernel);
    let cluster_pairs: usize = moved
        .iter()
        .take(moved.len() - SINGLES)
        .map(|&i| nb.of(i).len())
        .sum();
    assert!(
        cluster_pairs > 0,
        "the flung cluster must keep neighbours of its own"
    );
    for &i in moved.iter().rev().take(SINGLES) {
        assert!(
            nb.of(i).is_empty(),
            "single flung particles have no neighbours"
        );
    }
    let mut b = vec![IDENTITY; n];
    correction::correction(
        &s,
        &nb,
        scene.dims,
        scene.numerics.correction_min_eigenvalue,
        &mut b,
    );
    let mut acc = vec![[0.0; 3]; n];
    momentum::momentum(&scene, &s, &nb, &b, 0.0, &mut acc);
    let mut sv = s.clone();
    integrate_velocity::integrate_velocity(&scene, &mut sv, &acc, &ctl);
    let mut l = vec![[[0.0; 3]; 3]; n];
    let mut drho = vec![0.0; n];
    // velocity_gradient runs after boundary_velocity on the GPU list below; compare
    // only what momentum and correction give (the full sequence is covered by
    // tests/gpu_passes.rs and the whole-step comparison here).
    velocity_gradient::velocity_gradient(&s, &nb, &b, &mut l, &mut drho);
    g.debug_run(&[("correction", "main"), ("momentum", "main")], &ctl)
        .expect("run");
    let gb = g.debug_read("bmat").unwrap();
    let gb9: Vec<f64> = gb
        .chunks_exact(12)
        .flat_map(|c| [c[0], c[1], c[4], c[5]])
        .map(f64::from)
        .collect();
    let cb9: Vec<f64> = b
        .iter()
        .flat_map(|m| [m[0][0], m[0][1], m[1][0], m[1][1]])
        .collect();
    let e = rel_max(&gb9, &cb9);
    eprintln!("correction B with flung particles: max rel difference {e:.2e}");
    assert!(e < 1e-5);
    let ga: Vec<f64> = g
        .debug_read("acc")
        .unwrap()
        .chunks_exact(4)
        .flat_map(|c| [c[0], c[1]])
        .map(f64::from)
        .collect();
    let ca: Vec<f64> = acc.iter().flat_map(|a| [a[0], a[1]]).collect();
    let e = rel_max(&ga, &ca);
    eprintln!("momentum with flung particles: max rel difference {e:.2e}");
    assert!(e < 1e-5);
    // The flung cluster's own sums, relative to their own scale (not hidden by the
    // rest of the block).
    let sub = |v: &[f64]| -> Vec<f64> {
        moved
            .iter()
            .take(moved.len() - SINGLES)
            .flat_map(|&i| [v[2 * i], v[2 * i + 1]])
            .collect()
    };
    let e = rel_max(&sub(&ga), &sub(&ca));
    eprintln!("momentum of the flung cluster alone: max rel difference {e:.2e}");
    assert!(e < 1e-5);

    // Whole steps with the flung particles: 60 steps on both paths with identical
    // controls; nothing lost (all particles back, finite) and the fields agree.
    let r = compare_from(&scene, &s, &ctx, 60, 20).expect("compare");
    assert_fields_within(&r, "", 1e-4);
    let mut g2 = GpuStepper::new(&ctx, &scene).expect("stepper");
    g2.upload(&s).expect("upload");
    let ctls = vec![ctl; 60];
    g2.advance(&ctls).expect("advance");
    let out = g2.download().expect("download");
    assert_eq!(out.len(), n);
    assert!(out
        .x
        .iter()
        .flatten()
        .chain(out.v.iter().flatten())
        .all(|x| x.is_finite()));
    for &i in &moved {
        // The flung particles kept flying (60 steps of 2e-8 s at their speed).
        let dx = out.x[i][0] - s.x[i][0];
        let expect = s.v[i][0] * 60.0 * 2e-8;
        assert!(
            (dx - expect).abs() < 0.05 * expect.abs() + 1e-9,
            "particle {i}: moved {dx:e}, expected ~{expect:e}"
        );
    }
}
