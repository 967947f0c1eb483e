//! `rocksph plot OUT_DIR` (issue 4, item 5): on the output of a real small run it
//! writes `plots/curves.png`, one `plots/damage_<step>.png` per snapshot and
//! `plots/overview.png` (and SVGs with `--format both`), valid PNGs that are not
//! blank; a snapshot with a damaged band shows the band in the failed colour, on
//! the specimen's intact grey, beside the platens; a 3-D scene gets three
//! mid-plane slices; a Brazilian run gets its force-displacement curves; and a missing
//! folder, a malformed `history.csv`, a run without snapshots and an unknown step
//! each fail with a message that names the problem.
//!
//! Heterogeneous runs (issue 5, item 6): a tiny 2-D Voronoi run and a tiny 3-D
//! Voronoi cylinder get `minerals.png` whose pixel colours per mineral match
//! the realised fractions of the particles drawn, and `strength_histogram.png`
//! with a `.csv` whose counts per mineral sum to that mineral's specimen
//! particles and follow the Weibull law of the case.

use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::RunOptions;
use rocksph::output::{HistoryRow, HistoryWriter, VtkSeries};
use rocksph::state::{Group, Scene};
use rocksph::tools::plot::{damage_color, mineral_color, read_snapshot, SnapshotParticles};
use rocksph::tools::run::run_case as run;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A small elastic 2-D plane-stress block (20 x 13 particles) between platens,
/// about 200 steps, snapshots every 50.
const TINY_BOX: &str = r#"{
  "name": "plot-test-box",
  "dimension": "2d-plane-stress",
  "geometry": { "shape": "box", "size": [0.03, 0.02] },
  "particles": { "spacing": 1.5e-3 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.5, "ramp_time": 2.0e-6 },
  "run": { "end_time": 1.6e-5 },
  "output": { "history_every": 5, "vtk_every": 50 }
}"#;

/// A fresh, empty folder under Cargo's per-test scratch space.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

fn rocksph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rocksph"))
        .args(args)
        .output()
        .expect("run the rocksph binary")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A decoded PNG: (width, height, RGB(A) pixels as RGB triples).
fn decode_png(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    assert!(
        bytes.len() > 1000,
        "{} is only {} bytes",
        path.display(),
        bytes.len()
    );
    assert_eq!(
        &bytes[..8],
        b"\x89PNG\r\n\x1a\n",
        "{} does not start with the PNG signature",
        path.display()
    );
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{} is not a valid PNG: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{} does not decode: {e}", path.display()));
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: unexpected colour type {other:?}", path.display()),
    };
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let px = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width, info.height, px)
}

fn count(px: &[[u8; 3]], c: [u8; 3]) -> usize {
    px.iter().filter(|p| **p == c).count()
}

fn rgb(c: plotters::style::RGBColor) -> [u8; 3] {
    [c.0, c.1, c.2]
}

/// Run the tiny box on the CPU into a fresh folder; returns the folder and the
/// steps of its snapshots.
fn tiny_run(name: &str) -> (PathBuf, Vec<u64>) {
    let dir = scratch(name);
    let case = Case::from_json(TINY_BOX, &[]).expect("the test case is valid");
    let scene = Scene::new(&case);
    let mut stepper = CpuStepper::new(&scene);
    let r = run(
        &case,
        &mut stepper,
        &RunOptions {
            out_dir: Some(dir.clone()),
            progress: false,
            ..Default::default()
        },
    )
    .expect("the tiny run succeeds");
    assert!(r.summary.steps >= 100, "{} steps", r.summary.steps);
    let mut steps: Vec<u64> = std::fs::read_dir(dir.join("vtk"))
        .expect("vtk folder")
        .filter_map(|e| e.ok())
        .filter_map(|e| {
            let n = e.file_name().to_string_lossy().into_owned();
            n.strip_prefix("snapshot_")?
                .strip_suffix(".vtu")?
                .parse()
                .ok()
        })
        .collect();
    steps.sort();
    assert!(steps.len() >= 2, "snapshots {steps:?}");
    (dir, steps)
}

#[test]
fn plots_of_a_real_run() {
    let (dir, steps) = tiny_run("plot_real_run");
    let d = dir.to_string_lossy().into_owned();
    let o = rocksph(&["plot", &d, "--format", "both"]);
    assert!(o.status.success(), "plot failed: {}", stderr(&o));
    let plots = dir.join("plots");

    let (w, h, px) = decode_png(&plots.join("curves.png"));
    assert!(w >= 600 && h >= 400, "curves {w}x{h}");
    let colours: HashSet<[u8; 3]> = px.iter().copied().collect();
    assert!(
        colours.len() > 10,
        "curves.png has {} colours",
        colours.len()
    );
    // The average curve (near-black) is drawn, not just the frame.
    let dark = px.iter().filter(|p| p.iter().all(|c| *c < 60)).count();
    assert!(dark > 2000, "{dark} dark pixels in curves.png");
    let svg = std::fs::read_to_string(plots.join("curves.svg")).expect("curves.svg");
    assert!(
        svg.starts_with("<svg") && svg.contains("polyline"),
        "curves.svg"
    );
    assert!(svg.contains("plot-test-box"), "the case name in the title");

    for s in &steps {
        let png = plots.join(format!("damage_{s:08}.png"));
        let (w, h, px) = decode_png(&png);
        // Equal aspect: the 30 x 20 mm specimen (plus platens) is wider than tall.
        assert!(w > h, "damage map {w}x{h}");
        let colours: HashSet<[u8; 3]> = px.iter().copied().collect();
        assert!(
            colours.len() > 4,
            "{} has {} colours",
            png.display(),
            colours.len()
        );
        // An elastic run: the specimen is drawn in the intact grey, the platens
        // in theirs, each over a good part of the picture.
        let intact = count(&px, rgb(damage_color(0.0)));
        assert!(
            intact > px.len() / 10,
            "{intact} intact-grey pixels of {}",
            px.len()
        );
        assert!(count(&px, [120, 140, 170]) > 1000, "platen pixels");
        assert!(plots.join(format!("damage_{s:08}.svg")).exists());
    }

    // Only the last snapshot, PNG only.
    std::fs::remove_dir_all(&plots).expect("clear plots");
    let o = rocksph(&["plot", &d, "--snapshots", "last"]);
    assert!(
        o.status.success(),
        "plot --snapshots last failed: {}",
        stderr(&o)
    );
    let names: Vec<String> = std::fs::read_dir(&plots)
        .expect("plots")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    let last = format!("damage_{:08}.png", steps.last().unwrap());
    assert!(names.contains(&last), "{names:?}");
    assert!(names.contains(&"overview.png".to_string()), "{names:?}");
    assert_eq!(names.len(), 3, "curves, one map, the overview: {names:?}");

    // A step list with a step that has no snapshot: a clear error.
    let o = rocksph(&["plot", &d, "--snapshots", &format!("{},7", steps[0])]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("no snapshot at step 7"), "{e}");
}

/// A damaged band through the middle of the specimen shows in the failed colour
/// (the picture reads cracks), and the title names the damaged count; a particle
/// flung far away does not shrink the specimen in the frame.
#[test]
fn damaged_band_is_visible() {
    let dir = scratch("plot_damaged_band");
    let case = Case::from_json(TINY_BOX, &[]).expect("the test case is valid");
    let scene = Scene::new(&case);
    let mut state = rocksph::setup::try_build(&case).expect("build");
    let mut band = 0;
    for i in 0..state.len() {
        if state.group[i] == Group::Specimen {
            let x = state.x[i][0];
            if x.abs() < 2.0e-3 {
                state.damage[i] = 1.0;
                band += 1;
            } else if x.abs() < 4.0e-3 {
                state.damage[i] = 0.5;
            }
        }
    }
    assert!(band > 10);
    // One fragment flung far away: the frame stays on the specimen.
    let flung = (0..state.len())
        .find(|i| state.group[*i] == Group::Specimen && state.damage[*i] == 0.0)
        .expect("an intact particle");
    state.x[flung][0] += 1.0;
    let mut series = VtkSeries::new(&dir.join("vtk")).expect("vtk folder");
    series
        .write(&scene, &state, 120, 5.0e-6)
        .expect("write .vtu");
    series.finish(&case.name).expect("write .pvd");
    let mut hw = HistoryWriter::create(&dir.join("history.csv")).expect("history");
    for k in 0..4u64 {
        hw.write(&HistoryRow {
            step: 40 * k,
            time: 2.0e-6 * k as f64,
            strain: 1e-4 * k as f64,
            stress_top: 1e6 * k as f64,
            stress_bottom: 1e6 * k as f64,
            stress_avg: 1e6 * k as f64,
            damaged: 10 * k,
            failed: 3 * k,
            ..HistoryRow::default()
        })
        .expect("row");
    }
    hw.flush().expect("flush");
    let o = rocksph(&["plot", &dir.to_string_lossy(), "--format", "both"]);
    assert!(o.status.success(), "plot failed: {}", stderr(&o));
    let (_, _, px) = decode_png(&dir.join("plots/damage_00000120.png"));
    let failed = count(&px, rgb(damage_color(1.0)));
    let half = count(&px, rgb(damage_color(0.5)));
    let intact = count(&px, rgb(damage_color(0.0)));
    assert!(failed > 2000, "{failed} failed-colour pixels");
    assert!(half > 2000, "{half} half-damage pixels");
    assert!(intact > failed, "{intact} intact, {failed} failed");
    let svg = std::fs::read_to_string(dir.join("plots/damage_00000120.svg")).expect("svg");
    assert!(
        svg.contains(&format!("{band} failed")),
        "title names {band} failed"
    );
    assert!(
        svg.contains("1 flung outside the frame"),
        "the flung particle is named"
    );
    let (w, h, _) = decode_png(&dir.join("plots/damage_00000120.png"));
    assert!(
        w > h && w < 2 * h,
        "framed on the 30 x 20 mm specimen: {w}x{h}"
    );
}

/// Brazilian discs, coarsened (dx = 1.5 mm, 15 µs): the embedded default (the
/// UTSS damage disc) and the elastic disc (cases/brazilian-2d-elastic.json).
/// The elastic disc's summary has `peak_nominal_stress`; the damage disc, cut
/// off at 15 µs before its peak, has `strength_reached: false` and
/// `max_nominal_stress_reached` instead. Both get the force against the
/// approach of the arcs, and both titles give 2P/(πDt) as a nominal stress,
/// "not a strength", and no σt.
#[test]
fn brazilian_run_gets_force_displacement() {
    let elastic = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/brazilian-2d-elastic.json"
    );
    for (name, case) in [
        ("plot_brazilian", None),
        ("plot_brazilian_elastic", Some(elastic)),
    ] {
        let dir = scratch(name);
        let d = dir.to_string_lossy().into_owned();
        let mut args = vec!["run"];
        args.extend(case);
        args.extend([
            "--backend",
            "cpu",
            "--out",
            &d,
            "--set",
            "particles.spacing=0.0015",
            "--set",
            "run.end_time=1.5e-5",
            "--set",
            "output.vtk_every=100",
        ]);
        let o = rocksph(&args);
        assert!(o.status.success(), "run failed: {}", stderr(&o));
        let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
        let nominal = if case.is_some() {
            "\"peak_nominal_stress\""
        } else {
            "\"max_nominal_stress_reached\""
        };
        assert!(summary.contains(nominal), "a Brazilian summary: {summary}");
        if case.is_none() {
            assert!(
                summary.contains("\"strength_reached\": false")
                    && !summary.contains("\"tensile_strength\""),
                "the damage disc stopped before its peak: {summary}"
            );
        }
        let o = rocksph(&["plot", &d, "--format", "svg", "--snapshots", "last"]);
        assert!(o.status.success(), "plot failed: {}", stderr(&o));
        let svg = std::fs::read_to_string(dir.join("plots/curves.svg")).expect("curves.svg");
        assert!(svg.contains("force (kN"), "force axis");
        assert!(
            svg.contains("approach of the loading arcs (µm)"),
            "displacement axis"
        );
        assert!(
            svg.contains("nominal 2P/(πDt) = ") && svg.contains("not a strength"),
            "the title names a nominal stress"
        );
        assert!(
            !svg.contains("σt"),
            "no tensile strength for an elastic disc or one cut off before its peak"
        );
        assert!(
            !dir.join("plots/curves.png").exists(),
            "--format svg writes no PNG"
        );
    }
}

#[test]
fn clear_errors() {
    let base = scratch("plot_errors");

    let missing = base.join("nothing-here");
    let o = rocksph(&["plot", &missing.to_string_lossy()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("does not exist"), "{e}");
    assert_eq!(e.trim().lines().count(), 1, "one line: {e}");

    let empty = base.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let o = rocksph(&["plot", &empty.to_string_lossy()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("history.csv not found"), "{e}");

    let bad = base.join("bad");
    std::fs::create_dir_all(&bad).unwrap();
    std::fs::write(bad.join("history.csv"), "step,time\n1,abc\n").unwrap();
    let o = rocksph(&["plot", &bad.to_string_lossy()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("history.csv") && e.contains("columns"), "{e}");

    // A good history but no vtk folder: the curves are drawn, then a clear error.
    let novtk = base.join("novtk");
    std::fs::create_dir_all(&novtk).unwrap();
    let mut hw = HistoryWriter::create(&novtk.join("history.csv")).unwrap();
    hw.write(&HistoryRow::default()).unwrap();
    hw.flush().unwrap();
    let o = rocksph(&["plot", &novtk.to_string_lossy()]);
    assert!(!o.status.success());
    let e = stderr(&o);
    assert!(e.contains("no snapshots"), "{e}");

    let o = rocksph(&["plot", &novtk.to_string_lossy(), "--format", "gif"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("unknown format"), "{}", stderr(&o));
}

/// A 3-D scene gets three mid-plane slices (normal to x, y and z), and its title
/// and captions say so.
#[test]
fn three_d_scene_gets_mid_plane_slices() {
    let dir = scratch("plot_3d_slice");
    let json = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/ucs-3d-cylinder.json"
    ))
    .expect("the 3-D cylinder case");
    let case = Case::from_json(&json, &["particles.spacing=2.5e-3".to_string()])
        .expect("a coarse cylinder");
    let scene = Scene::new(&case);
    let mut state = rocksph::setup::try_build(&case).expect("build");
    // A failed layer through the middle height, to see in the slice.
    for i in 0..state.len() {
        if state.group[i] == Group::Specimen && state.x[i][2].abs() < 2.0e-3 {
            state.damage[i] = 1.0;
        }
    }
    let mut series = VtkSeries::new(&dir.join("vtk")).expect("vtk folder");
    series.write(&scene, &state, 0, 0.0).expect("write .vtu");
    series.finish(&case.name).expect("write .pvd");
    let mut hw = HistoryWriter::create(&dir.join("history.csv")).expect("history");
    hw.write(&HistoryRow::default()).expect("row");
    hw.flush().expect("flush");
    let o = rocksph(&["plot", &dir.to_string_lossy(), "--format", "both"]);
    assert!(o.status.success(), "plot failed: {}", stderr(&o));
    let svg = std::fs::read_to_string(dir.join("plots/damage_00000000.svg")).expect("svg");
    assert!(
        svg.contains("mid-plane slices"),
        "the title names the slices"
    );
    for plane in ["the y-z plane", "the x-z plane", "the x-y plane"] {
        assert!(svg.contains(plane), "a panel captioned '{plane}'");
    }
    assert!(svg.contains("z (mm), load axis"), "drawn in y-z and x-z");
    let (w, h, px) = decode_png(&dir.join("plots/damage_00000000.png"));
    // Three panels side by side (two 50 x 30 mm sections and the 50 mm disc).
    assert!(w > 2 * h, "slices {w}x{h}");
    assert!(count(&px, rgb(damage_color(0.0))) > 5000, "intact grey");
    assert!(
        count(&px, rgb(damage_color(1.0))) > 1000,
        "the failed layer"
    );
}

/// The N1-2 mix (feldspar : quartz : biotite = 0.6 : 0.3 : 0.1, Weibull m = 50,
/// 5, 50) with grains of 4 mm, as a `--set heterogeneity=...` value.
const N1_2_VORONOI: &str = r#"{"kind":"voronoi","grain_size":0.004,"jitter":0.001,"seed":1,
  "fraction_tolerance":0.01,"minerals":[
  {"mineral":"feldspar","fraction":0.6,"weibull_shape":50},
  {"mineral":"quartz","fraction":0.3,"weibull_shape":5},
  {"mineral":"biotite","fraction":0.1,"weibull_shape":50}]}"#;

/// (mineral, Weibull m) of [`N1_2_VORONOI`], by material id.
const N1_2_MINERALS: [(&str, f64); 3] = [("feldspar", 50.0), ("quartz", 5.0), ("biotite", 50.0)];

/// Run `case` on the CPU with `sets` into a fresh folder, then `rocksph plot` it
/// (PNG and SVG); returns the folder and its step-0 snapshot.
fn voronoi_run(name: &str, case: &str, sets: &[&str]) -> (PathBuf, SnapshotParticles) {
    let dir = scratch(name);
    let d = dir.to_string_lossy().into_owned();
    let case = format!("{}/cases/{case}", env!("CARGO_MANIFEST_DIR"));
    let mut args = vec![
        "run",
        case.as_str(),
        "--backend",
        "cpu",
        "--out",
        d.as_str(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = rocksph(&args);
    assert!(o.status.success(), "run failed: {}", stderr(&o));
    let o = rocksph(&["plot", &d, "--format", "both", "--snapshots", "last"]);
    assert!(o.status.success(), "plot failed: {}", stderr(&o));
    let snap = read_snapshot(&dir.join("vtk/snapshot_00000000.vtu")).expect("the step-0 snapshot");
    (dir, snap)
}

/// The pixel count of each mineral's colour in `png`, by material id.
fn mineral_pixels(png: &Path) -> (u32, u32, Vec<usize>) {
    let (w, h, px) = decode_png(png);
    let counts = N1_2_MINERALS
        .iter()
        .enumerate()
        .map(|(id, (name, _))| count(&px, rgb(mineral_color(name, id as u32))))
        .collect();
    (w, h, counts)
}

/// The specimen particles of `p` among `idx`, counted by material id.
fn by_material(p: &SnapshotParticles, idx: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut c = vec![0; N1_2_MINERALS.len()];
    for i in idx.filter(|i| p.group[*i] == 0) {
        c[p.material[i] as usize] += 1;
    }
    c
}

/// Pixel fractions against particle fractions: every particle of the map is a
/// square of the same pixel size, so the pixels of a mineral's colour over all
/// mineral pixels is its share of the drawn particles. Tolerance 0.005 absolute:
/// the squares' edges are rounded to whole pixels (a square is 10-20 pixels on a
/// side, so a particle's visible area is off by up to ~10 % on grain boundaries
/// only, in both directions), and the legend adds one 26 x 16 swatch per mineral
/// (under 0.1 % of the map's pixels).
fn assert_fractions(what: &str, pixels: &[usize], particles: &[usize]) {
    let (tp, tn) = (
        pixels.iter().sum::<usize>() as f64,
        particles.iter().sum::<usize>() as f64,
    );
    for (k, (name, _)) in N1_2_MINERALS.iter().enumerate() {
        let (fp, fn_) = (pixels[k] as f64 / tp, particles[k] as f64 / tn);
        eprintln!("{what}: {name} pixels {fp:.4}, particles {fn_:.4}");
        assert!(
            (fp - fn_).abs() < 0.005,
            "{what}: {name} has {:.2} % of the mineral pixels, {:.2} % of the particles drawn",
            100.0 * fp,
            100.0 * fn_
        );
    }
}

/// `strength_histogram.csv`: (material id, count) per bin, and the bins as
/// (id, low, high, count).
fn histogram_bins(csv: &Path) -> Vec<(usize, f64, f64, u64)> {
    let text = std::fs::read_to_string(csv).expect("strength_histogram.csv");
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(
        lines.next(),
        Some("material,mineral,weibull_shape,weibull_scale,bin_low,bin_high,count,density")
    );
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert_eq!(f.len(), 8, "row {l}");
            let num = |k: usize| f[k].parse::<f64>().unwrap_or_else(|_| panic!("row {l}"));
            (
                f[0].parse().expect("id"),
                num(4),
                num(5),
                f[6].parse().expect("count"),
            )
        })
        .collect()
}

/// The histogram's counts per mineral sum to the mineral's specimen particles in
/// the step-0 snapshot, and follow the Weibull law of the case: Pearson's χ²
/// of the counts against N (F(high) − F(low)), F(w) = 1 − exp(−w^m) (scale 1,
/// MODEL.md 10.2), over the bins expecting at least 5, stays under dof + 4 √(2
/// dof) (about 4 standard deviations of the χ² distribution: a wrong shape, a
/// wrong scale or a miscounted bin lands far above it).
fn assert_histograms(dir: &Path, snap: &SnapshotParticles) {
    let bins = histogram_bins(&dir.join("plots/strength_histogram.csv"));
    let specimen = by_material(snap, 0..snap.x.len());
    for (id, (name, m)) in N1_2_MINERALS.iter().enumerate() {
        let mine: Vec<_> = bins.iter().filter(|b| b.0 == id).collect();
        let total: u64 = mine.iter().map(|b| b.3).sum();
        assert_eq!(
            total as usize, specimen[id],
            "{name}: histogram counts against specimen particles"
        );
        let cdf = |w: f64| 1.0 - (-w.max(0.0).powf(*m)).exp();
        let (mut chi2, mut dof) = (0.0, 0usize);
        for b in &mine {
            let e = total as f64 * (cdf(b.2) - cdf(b.1));
            if e >= 5.0 {
                chi2 += (b.3 as f64 - e).powi(2) / e;
                dof += 1;
            }
        }
        assert!(dof >= 4, "{name}: {dof} bins expect 5 or more");
        let limit = dof as f64 + 4.0 * (2.0 * dof as f64).sqrt();
        eprintln!("{name}: chi2 {chi2:.1} over {dof} bins (limit {limit:.1})");
        assert!(
            chi2 < limit,
            "{name}: χ² = {chi2:.1} over {dof} bins against the Weibull law m = {m} (limit {limit:.1})"
        );
    }
    let (w, h, _) = decode_png(&dir.join("plots/strength_histogram.png"));
    assert!(w > 2 * h && h >= 400, "three panels side by side: {w}x{h}");
    let svg = std::fs::read_to_string(dir.join("plots/strength_histogram.svg")).expect("svg");
    for (name, m) in N1_2_MINERALS {
        assert!(
            svg.contains(&format!("{name}, m = {m}")),
            "panel of {name}, m = {m}"
        );
    }
    assert!(svg.contains("Weibull density"), "the density is drawn");
}

/// A tiny 2-D N1-2 run (50 x 30 mm at dx = 1 mm, 1500 specimen particles, about
/// 100 steps): the mineral map's pixels per mineral match the realised fractions
/// of `summary.json`, the map keeps the specimen's 5 : 3 aspect, and the legend
/// names the minerals.
#[test]
fn voronoi_2d_mineral_map_and_histograms() {
    let (dir, snap) = voronoi_run(
        "plot_voronoi_2d",
        "ucs-2d-n1-2.json",
        &[
            "particles.spacing=1e-3",
            "run.end_time=5e-6",
            "output.vtk_every=50",
        ],
    );
    let (w, h, pixels) = mineral_pixels(&dir.join("plots/minerals.png"));
    assert!(w > h, "minerals.png {w}x{h}");
    let specimen = by_material(&snap, 0..snap.x.len());
    assert_fractions("2-D", &pixels, &specimen);
    // The same against summary.json's realised fractions.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
            .expect("summary.json is JSON");
    let tp = pixels.iter().sum::<usize>() as f64;
    for (k, (name, _)) in N1_2_MINERALS.iter().enumerate() {
        let f = summary["mineral_fractions"][name]
            .as_f64()
            .expect("fraction");
        assert!(
            (pixels[k] as f64 / tp - f).abs() < 0.005,
            "{name}: pixels {:.4}, summary {f:.4}",
            pixels[k] as f64 / tp
        );
    }
    // Equal aspect: the bounding box of the mineral pixels is the 50 x 30 mm
    // specimen (to a pixel or two of its ~820 x 490).
    let (_, _, px) = decode_png(&dir.join("plots/minerals.png"));
    let colours: Vec<[u8; 3]> = N1_2_MINERALS
        .iter()
        .enumerate()
        .map(|(id, (n, _))| rgb(mineral_color(n, id as u32)))
        .collect();
    // The map's columns and rows hold hundreds of mineral pixels, the legend's
    // swatches (16 pixels tall, 26 wide, three of them) under 100.
    let (mut cols, mut rows) = (vec![0usize; w as usize], vec![0usize; h as usize]);
    for (k, p) in px.iter().enumerate() {
        if colours.contains(p) {
            cols[k % w as usize] += 1;
            rows[k / w as usize] += 1;
        }
    }
    let span = |v: &[usize]| {
        let first = v.iter().position(|c| *c >= 100).expect("map pixels");
        let last = v.iter().rposition(|c| *c >= 100).expect("map pixels");
        (first, last)
    };
    let ((x0, x1), (y0, y1)) = (span(&cols), span(&rows));
    let aspect = (x1 - x0 + 1) as f64 / (y1 - y0 + 1) as f64;
    eprintln!("aspect {aspect:.4} ({}x{})", x1 - x0 + 1, y1 - y0 + 1);
    assert!(
        (aspect / (50.0 / 30.0) - 1.0).abs() < 0.01,
        "aspect {aspect:.4} of the drawn specimen, {}x{} pixels",
        x1 - x0 + 1,
        y1 - y0 + 1
    );
    let svg = std::fs::read_to_string(dir.join("plots/minerals.svg")).expect("minerals.svg");
    for (name, _) in N1_2_MINERALS {
        assert!(
            svg.contains(&format!("{name}: ")),
            "the legend names {name}"
        );
    }
    assert_histograms(&dir, &snap);
}

/// A tiny 3-D Voronoi cylinder (dx = 2.5 mm, about 4000 particles, about 40
/// steps): `minerals.png` holds three slices whose pixels per mineral match the
/// particles of the three centre layers (found here independently: the lattice
/// layer nearest the centre of each axis, |r − layer| < dx/4), and the last
/// damage map has three panels too.
#[test]
fn voronoi_3d_mineral_slices_and_histograms() {
    let het = format!("heterogeneity={N1_2_VORONOI}");
    let (dir, snap) = voronoi_run(
        "plot_voronoi_3d",
        "ucs-3d-cylinder.json",
        &[
            "particles.spacing=2.5e-3",
            "run.end_time=5e-6",
            "output.vtk_every=20",
            &het,
        ],
    );
    let (w, h, pixels) = mineral_pixels(&dir.join("plots/minerals.png"));
    assert!(w > 2 * h, "three panels side by side: {w}x{h}");
    let x0 = snap.x0.as_ref().expect("the snapshot has displacements");
    let mut slices = vec![0; N1_2_MINERALS.len()];
    for a in 0..3 {
        let (lo, hi) = x0
            .iter()
            .fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(r[a]), h.max(r[a])));
        let c = 0.5 * (lo + hi);
        let layer = x0
            .iter()
            .map(|r| r[a])
            .min_by(|p, q| (p - c).abs().total_cmp(&(q - c).abs()))
            .expect("particles");
        let idx = (0..x0.len()).filter(|i| (x0[*i][a] - layer).abs() < 0.25 * 2.5e-3);
        for (s, c) in slices.iter_mut().zip(by_material(&snap, idx)) {
            *s += c;
        }
    }
    assert!(slices.iter().sum::<usize>() > 500, "slices {slices:?}");
    assert_fractions("3-D slices", &pixels, &slices);
    assert_histograms(&dir, &snap);
    let last = std::fs::read_dir(dir.join("plots"))
        .expect("plots")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .find(|n| n.starts_with("damage_") && n.ends_with(".svg"))
        .expect("a damage map");
    let svg = std::fs::read_to_string(dir.join("plots").join(last)).expect("svg");
    for axis in ["normal to x", "normal to y", "normal to z"] {
        assert!(svg.contains(axis), "a damage panel {axis}");
    }
}
