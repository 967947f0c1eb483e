//! `rocksph plot OUT_DIR` (issue 4, item 5): on the output of a real small run it
//! writes `plots/curves.png`, one `plots/damage_<step>.png` per snapshot and
//! `plots/overview.png` (and SVGs with `--format both`), valid PNGs that are not
//! blank; a snapshot with a damaged band shows the band in the failed colour, on
//! the specimen's intact grey, beside the platens; a 3-D scene gets a mid-plane
//! slice; a Brazilian run gets its force-displacement curves; and a missing
//! folder, a malformed `history.csv`, a run without snapshots and an unknown step
//! each fail with a message that names the problem.

use rocksph::case::Case;
use rocksph::cpu::CpuStepper;
use rocksph::driver::{run, RunOptions};
use rocksph::output::plot::damage_color;
use rocksph::output::{HistoryRow, HistoryWriter, VtkSeries};
use rocksph::state::{Group, Scene};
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
    let mut state = rocksph::setup::build(&case);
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

/// The default Brazilian disc, coarsened: the curves are force against the
/// approach of the arcs.
#[test]
fn brazilian_run_gets_force_displacement() {
    let dir = scratch("plot_brazilian");
    let d = dir.to_string_lossy().into_owned();
    let o = rocksph(&[
        "run",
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
    assert!(o.status.success(), "run failed: {}", stderr(&o));
    let summary = std::fs::read_to_string(dir.join("summary.json")).expect("summary");
    assert!(summary.contains("tensile_strength"), "a Brazilian summary");
    let o = rocksph(&["plot", &d, "--format", "svg", "--snapshots", "last"]);
    assert!(o.status.success(), "plot failed: {}", stderr(&o));
    let svg = std::fs::read_to_string(dir.join("plots/curves.svg")).expect("curves.svg");
    assert!(svg.contains("force (kN"), "force axis");
    assert!(
        svg.contains("approach of the loading arcs (µm)"),
        "displacement axis"
    );
    assert!(
        !dir.join("plots/curves.png").exists(),
        "--format svg writes no PNG"
    );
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

/// A 3-D scene gets a mid-plane slice drawn in y-z, and its title says so.
#[test]
fn three_d_scene_gets_a_mid_plane_slice() {
    let dir = scratch("plot_3d_slice");
    let json = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/cases/ucs-3d-cylinder.json"
    ))
    .expect("the 3-D cylinder case");
    let case = Case::from_json(&json, &["particles.spacing=2.5e-3".to_string()])
        .expect("a coarse cylinder");
    let scene = Scene::new(&case);
    let mut state = rocksph::setup::build(&case);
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
    assert!(svg.contains("mid-plane slice"), "the title names the slice");
    assert!(svg.contains("z (mm), load axis"), "drawn in y-z");
    let (w, h, px) = decode_png(&dir.join("plots/damage_00000000.png"));
    // D = 50 mm wide, H = 30 mm tall (plus platens): wider than tall.
    assert!(w > h, "slice {w}x{h}");
    assert!(count(&px, rgb(damage_color(0.0))) > 5000, "intact grey");
    assert!(
        count(&px, rgb(damage_color(1.0))) > 1000,
        "the failed layer"
    );
}
