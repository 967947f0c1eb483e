//! Output files (DESIGN.md "Output folder"): a `.vtu` snapshot written from a real
//! small scene reads back through vtkio with the particle count, every named
//! field at its size and the values the state held; `history.csv` carries the
//! named columns in order with a units line and round-trips through
//! `output::history::read`; the `.pvd` series names the snapshots that exist;
//! a zlib-compressed Float32 snapshot holds the f64 one's fields and values
//! rounded to f32; `output.vtk_fields` picks the fields and rejects unknown names.

use rocksph::case::{Case, VtkPrecision};
use rocksph::cpu::CpuStepper;
use rocksph::driver::RunOptions;
use rocksph::output::history::{self, COLUMNS};
use rocksph::output::vtk::POINT_FIELDS;
use rocksph::output::VtkSeries;
use rocksph::state::{Group, ParticleState, Scene, StepControl, Stepper};
use rocksph::tools::run::run_case as run;
use std::path::PathBuf;
use vtkio::model::{Attribute, DataSet, ElementType, IOBuffer, Vtk};

/// A small elastic 2-D plane-stress block (20 x 12 particles) between platens.
const SMALL_BOX: &str = r#"{
  "name": "output-test-box",
  "dimension": "2d-plane-stress",
  "geometry": { "shape": "box", "size": [0.01, 0.006] },
  "particles": { "spacing": 5.0e-4 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.5, "ramp_time": 0.0 },
  "run": { "end_time": 2.0e-6 },
  "output": { "history_every": 5, "vtk_every": 20 }
}"#;

/// A fresh, empty folder under Cargo's per-test scratch space.
fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch folder");
    dir
}

/// A state with non-zero velocities, displacements and stresses: the small box
/// after 30 loaded steps of the CPU stepper.
fn loaded_state() -> (Scene, ParticleState) {
    let case = Case::from_json(SMALL_BOX, &[]).expect("the test case is valid");
    let scene = Scene::new(&case);
    let state = rocksph::setup::try_build(&case).expect("build");
    let mut cpu = CpuStepper::new(&scene);
    cpu.upload(&state).expect("upload");
    let dt = rocksph::driver::time_step(&scene, &cpu.diagnostics().expect("diagnostics"));
    let controls: Vec<StepControl> = (0..30)
        .map(|k| StepControl {
            dt,
            time: k as f64 * dt,
            boundary_speed: 0.5,
            confinement: 0.0,
        })
        .collect();
    cpu.advance(&controls).expect("advance");
    (scene, cpu.download().expect("download"))
}

/// Write `state` as snapshot 30 of a new series in `dir`; its path.
fn write_snapshot(scene: &Scene, state: &ParticleState, dir: &std::path::Path) -> PathBuf {
    let mut s = VtkSeries::new(dir).expect("vtk folder");
    s.write(scene, state, 30, 1.0e-7).expect("write .vtu")
}

/// The point data arrays of the first piece of an unstructured grid.
fn point_arrays(vtk: Vtk) -> (usize, Vec<(String, ElementType, IOBuffer)>) {
    let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else {
        panic!("expected an UnstructuredGrid, got {:?}", vtk.data);
    };
    assert_eq!(pieces.len(), 1, "one piece per snapshot");
    let piece = pieces[0].load_piece_data(None).expect("inline piece data");
    assert_eq!(
        piece.cells.types.len(),
        piece.num_points(),
        "one vertex cell per particle"
    );
    assert!(piece
        .cells
        .types
        .iter()
        .all(|t| *t == vtkio::model::CellType::Vertex));
    let points = piece.num_points();
    let arrays = piece
        .data
        .point
        .into_iter()
        .map(|a| match a {
            Attribute::DataArray(d) => (d.name, d.elem, d.data),
            Attribute::Field { name, .. } => panic!("unexpected field attribute {name}"),
        })
        .collect();
    (points, arrays)
}

/// A snapshot of a loaded state reads back with every field of DESIGN.md and
/// vtk.rs at `n x components` values, the stress as a 9-component tensor, and
/// values equal to the state's (positions, displacement, stress, pressure,
/// group ids), so ParaView shows what the solver held.
#[test]
fn vtu_snapshot_reads_back_with_all_fields() {
    let (scene, state) = loaded_state();
    let n = state.len();
    let dir = scratch("vtu_snapshot");
    let mut series = VtkSeries::new(&dir).expect("vtk folder");
    let path = series
        .write(&scene, &state, 30, 1.0e-7)
        .expect("write .vtu");
    assert!(path.exists() && path.extension().is_some_and(|e| e == "vtu"));
    // No temporary file is left behind by the atomic write.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .expect("list folder")
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    let vtk = Vtk::import(&path).expect("vtkio reads the snapshot back");
    let (points, arrays) = point_arrays(vtk);
    assert_eq!(points, n, "particle count");

    let expect_comp = |name: &str| match name {
        "velocity" | "displacement" => 3,
        "stress" => 9,
        _ => 1,
    };
    for name in POINT_FIELDS {
        let (_, elem, data) = arrays
            .iter()
            .find(|(a, _, _)| a == name)
            .unwrap_or_else(|| panic!("field '{name}' missing"));
        let comp = expect_comp(name);
        assert_eq!(elem.num_comp() as usize, comp, "components of '{name}'");
        assert_eq!(data.len(), n * comp, "values of '{name}'");
    }
    let get = |name: &str| -> Vec<f64> {
        let (_, _, d) = arrays
            .iter()
            .find(|(a, _, _)| a == name)
            .unwrap_or_else(|| panic!("field '{name}' missing"));
        d.cast_into::<f64>().expect("numeric field")
    };
    let (_, stress_elem, _) = arrays.iter().find(|(a, _, _)| a == "stress").unwrap();
    assert_eq!(*stress_elem, ElementType::Tensors, "stress is a tensor");

    // The state is loaded: stresses and displacements are not all zero.
    let pressure = get("pressure");
    assert!(pressure.iter().any(|p| p.abs() > 1.0), "a loaded state");
    let disp = get("displacement");
    let stress = get("stress");
    let vm = get("von_mises");
    let group = get("group");
    let material = get("material");
    for i in [0, n / 2, n - 1] {
        for a in 0..3 {
            assert_eq!(disp[3 * i + a], state.x[i][a] - state.x0[i][a]);
        }
        let s = state.stress(i);
        let t = &stress[9 * i..9 * i + 9];
        assert_eq!([t[0], t[4], t[8], t[1], t[5], t[2]], s, "particle {i}");
        assert_eq!(t[1], t[3]);
        assert_eq!(pressure[i], -state.mean_stress[i]);
        assert_eq!(vm[i], rocksph::output::vtk::von_mises(&s));
        assert_eq!(material[i], state.material[i] as f64);
    }
    for (i, g) in state.group.iter().enumerate() {
        let id = match g {
            Group::Specimen => 0.0,
            Group::Top => 1.0,
            Group::Bottom => 2.0,
        };
        assert_eq!(group[i], id);
    }
    assert!(
        group.contains(&1.0) && group.contains(&2.0),
        "platens present"
    );

    let pvd = series.finish("output-test-box").expect("write .pvd");
    assert_eq!(pvd, dir.join("output-test-box.pvd"));
    let text = std::fs::read_to_string(&pvd).expect("read .pvd");
    assert!(text.contains("type=\"Collection\""));
    assert!(text.contains("file=\"snapshot_00000030.vtu\""));
}

/// The same loaded state written at f64 and at f32, both zlib-compressed
/// binary (VTK XML UnstructuredGrid, which ParaView reads): the f32 file reads
/// back through vtkio with the same fields in the same order, the same element
/// kinds and sizes, Float32 arrays whose every value is exactly the f64 file's
/// value rounded to f32 (the only difference f32 output may make, so no
/// tolerance beyond that rounding), the integer ids identical, the points
/// likewise; and it is smaller.
#[test]
fn compressed_f32_snapshot_matches_the_f64_one() {
    let (mut scene, state) = loaded_state();
    let dir = scratch("vtu_f32");
    let write = |scene: &Scene, sub: &str| write_snapshot(scene, &state, &dir.join(sub));
    scene.case.output.vtk_precision = Some(VtkPrecision::F64);
    let p64 = write(&scene, "f64");
    scene.case.output.vtk_precision = Some(VtkPrecision::F32);
    let p32 = write(&scene, "f32");
    for p in [&p64, &p32] {
        let text = std::fs::read_to_string(p).expect("read .vtu");
        let head = &text[..text.find("<Piece").expect("a piece")];
        assert!(
            head.contains("type=\"UnstructuredGrid\"")
                && head.contains("compressor=\"vtkZLibDataCompressor\""),
            "{head}"
        );
    }
    let (s64, s32) = (
        std::fs::metadata(&p64).unwrap().len(),
        std::fs::metadata(&p32).unwrap().len(),
    );
    assert!(s32 < s64, "f32 {s32} B, f64 {s64} B");
    let points = |p: &PathBuf| -> IOBuffer {
        let DataSet::UnstructuredGrid { pieces, .. } = Vtk::import(p).expect("import").data else {
            panic!("not an unstructured grid");
        };
        pieces[0].load_piece_data(None).expect("piece").points
    };
    let as_f32 = |b: &IOBuffer| match b {
        IOBuffer::F32(v) => v.clone(),
        other => panic!("expected Float32, got {:?}", other.scalar_type()),
    };
    let as_f64 = |b: &IOBuffer| match b {
        IOBuffer::F64(v) => v.clone(),
        other => panic!("expected Float64, got {:?}", other.scalar_type()),
    };
    let rounded = |a: &[f64]| a.iter().map(|x| *x as f32).collect::<Vec<f32>>();
    assert_eq!(
        as_f32(&points(&p32)),
        rounded(&as_f64(&points(&p64))),
        "points"
    );
    let (n64, a64) = point_arrays(Vtk::import(&p64).expect("vtkio reads the f64 snapshot"));
    let (n32, a32) = point_arrays(Vtk::import(&p32).expect("vtkio reads the f32 snapshot"));
    assert_eq!((n32, n64), (state.len(), state.len()));
    let names =
        |a: &[(String, ElementType, IOBuffer)]| a.iter().map(|x| x.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a32), names(&a64));
    assert_eq!(names(&a64), POINT_FIELDS.map(String::from).to_vec());
    for ((name, e64, d64), (_, e32, d32)) in a64.iter().zip(&a32) {
        assert_eq!(e64, e32, "element kind of '{name}'");
        assert_eq!(d64.len(), d32.len(), "values of '{name}'");
        match name.as_str() {
            "material" | "group" => {
                assert!(matches!(d32, IOBuffer::U32(_)), "'{name}' stays UInt32");
                assert_eq!(d32.cast_into::<u32>(), d64.cast_into::<u32>(), "'{name}'");
            }
            _ => assert_eq!(as_f32(d32), rounded(&as_f64(d64)), "'{name}'"),
        }
    }
    // Not a trivially equal pair: the loaded state has non-zero stresses.
    let (_, _, p) = a32.iter().find(|a| a.0 == "pressure").unwrap();
    assert!(as_f32(p).iter().any(|v| v.abs() > 1.0));
}

/// `output.vtk_fields` writes the named fields only (in the file's order), and
/// an unknown name is refused naming the field path and the allowed list.
#[test]
fn vtk_fields_pick_and_validate() {
    let picked = SMALL_BOX.replace(
        r#""vtk_every": 20 }"#,
        r#""vtk_every": 20, "vtk_fields": ["group", "damage"] }"#,
    );
    let case = Case::from_json(&picked, &[]).expect("valid field names");
    let (_, state) = loaded_state();
    let p = write_snapshot(&Scene::new(&case), &state, &scratch("vtu_fields"));
    let (_, arrays) = point_arrays(Vtk::import(&p).expect("import"));
    let names: Vec<&str> = arrays.iter().map(|a| a.0.as_str()).collect();
    assert_eq!(names, ["damage", "group"]);
    let bad = SMALL_BOX.replace(
        r#""vtk_every": 20 }"#,
        r#""vtk_every": 20, "vtk_fields": ["damage", "strain"] }"#,
    );
    let e = Case::from_json(&bad, &[])
        .expect_err("unknown field")
        .to_string();
    assert!(
        e.contains("output.vtk_fields")
            && e.contains("\"strain\"")
            && e.contains(&rocksph::output::vtk::VTK_FIELDS.join(", ")),
        "{e}"
    );
}

/// A full run writes `history.csv` whose first line is the units comment and
/// whose header is exactly the named columns (DESIGN.md's list first, in its
/// order); the file reads back to the rows the run returned; the `.pvd` names
/// every `.vtu` in the folder and nothing else; `summary.json` has DESIGN.md's
/// keys.
#[test]
fn history_csv_columns_units_and_round_trip() {
    let case = Case::from_json(SMALL_BOX, &[]).expect("the test case is valid");
    let scene = Scene::new(&case);
    let mut cpu = CpuStepper::new(&scene);
    let dir = scratch("history_run");
    let result = run(
        &case,
        &mut cpu,
        &RunOptions {
            out_dir: Some(dir.clone()),
            progress: false,
            ..Default::default()
        },
    )
    .expect("run");

    let text = std::fs::read_to_string(dir.join("history.csv")).expect("history.csv");
    let mut lines = text.lines();
    let units = lines.next().expect("units line");
    assert!(units.starts_with("# units:"), "units line: {units}");
    for (name, unit) in COLUMNS {
        assert!(
            units.contains(&format!("{name} [{unit}]")),
            "units of {name}"
        );
    }
    assert!(units.contains("time [s]") && units.contains("stress_avg [Pa]"));
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let design = [
        "step",
        "time",
        "dt",
        "disp_top",
        "disp_bottom",
        "force_top",
        "force_bottom",
        "stress_top",
        "stress_bottom",
        "stress_avg",
        "strain",
        "mean_pressure",
        "damaged",
        "failed",
        "kinetic_energy",
        "internal_energy",
        "boundary_work",
    ];
    assert_eq!(&header[..design.len()], &design[..], "DESIGN.md columns");
    let all: Vec<&str> = COLUMNS.iter().map(|c| c.0).collect();
    assert_eq!(header, all);

    let rows = history::read(&dir.join("history.csv")).expect("read history back");
    assert_eq!(rows.len(), result.history.len());
    assert!(rows.len() >= 3, "several rows");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-8 * a.abs().max(b.abs()) + 1e-300;
    for (r, w) in rows.iter().zip(&result.history) {
        assert_eq!(r.step, w.step);
        assert_eq!(r.damaged, w.damaged);
        for (a, b) in [
            (r.time, w.time),
            (r.dt, w.dt),
            (r.disp_top, w.disp_top),
            (r.force_top, w.force_top),
            (r.stress_avg, w.stress_avg),
            (r.strain, w.strain),
            (r.kinetic_energy, w.kinetic_energy),
            (r.boundary_work, w.boundary_work),
        ] {
            assert!(close(a, b), "{a} != {b} at step {}", r.step);
        }
    }
    assert!(
        rows.last().unwrap().stress_avg > 0.0,
        "compression positive"
    );

    // The series file names exactly the snapshots in the folder.
    let vtk_dir = dir.join("vtk");
    let mut vtus: Vec<String> = std::fs::read_dir(&vtk_dir)
        .expect("vtk folder")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".vtu"))
        .collect();
    vtus.sort();
    assert!(vtus.len() >= 2, "first and last snapshot: {vtus:?}");
    let pvd = std::fs::read_to_string(vtk_dir.join("output-test-box.pvd")).expect("pvd");
    let mut named: Vec<String> = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap_or_default().to_string())
        .collect();
    named.sort();
    assert_eq!(named, vtus);
    let last = Vtk::import(vtk_dir.join(vtus.last().unwrap())).expect("last snapshot");
    assert_eq!(point_arrays(last).0, result.final_state.len());

    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
            .expect("summary is JSON");
    for key in [
        "case",
        "backend",
        "adapter",
        "particles",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
        "peak_stress",
        "strain_at_peak",
    ] {
        assert!(summary.get(key).is_some(), "summary.json lacks {key}");
    }
}

/// `output.vtk_zlib_level = 0` writes the arrays uncompressed (no compressor
/// in the header), holding the same values as the compressed file; a level
/// over 9 is refused naming the field and the range.
#[test]
fn zlib_level_zero_writes_uncompressed() {
    let (mut scene, state) = loaded_state();
    let dir = scratch("vtu_zlib0");
    let write = |scene: &Scene, sub: &str| write_snapshot(scene, &state, &dir.join(sub));
    let zipped = write(&scene, "level1");
    scene.case.output.vtk_zlib_level = 0;
    let plain = write(&scene, "level0");
    let text = std::fs::read_to_string(&plain).expect("read");
    assert!(!text.contains("compressor="), "uncompressed header");
    assert!(std::fs::metadata(&plain).unwrap().len() > std::fs::metadata(&zipped).unwrap().len());
    let (_, a0) = point_arrays(Vtk::import(&plain).expect("import level 0"));
    let (_, a1) = point_arrays(Vtk::import(&zipped).expect("import level 1"));
    assert_eq!(a0, a1, "same fields and values");
    let e = Case::from_json(SMALL_BOX, &["output.vtk_zlib_level=10".into()])
        .expect_err("level 10")
        .to_string();
    assert!(
        e.contains("output.vtk_zlib_level") && e.contains("0 (uncompressed) to 9"),
        "{e}"
    );
}
