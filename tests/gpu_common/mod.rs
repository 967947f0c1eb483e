//! Helpers shared by the GPU tests: one adapter per test binary, the loud skip
//! when there is none (a failure when ROCKSPH_REQUIRE_GPU=1, as CI sets), test
//! scenes and a perturbed state so the passes compute non-trivial values.
#![allow(dead_code)]

pub mod runs;

use rocksph::case::Case;
use rocksph::gpu::GpuContext;
use rocksph::state::ParticleState;
use std::sync::OnceLock;

/// The shared GPU context, or `None` (after a loud message) when no adapter
/// exists and ROCKSPH_REQUIRE_GPU is not 1.
pub fn gpu() -> Option<GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    CTX.get_or_init(|| {
        // Before the instance exists: silence lavapipe's device-select layer and
        // keep its shader cache inside target/.
        std::env::set_var("NODEVICE_SELECT", "1");
        std::env::set_var(
            "MESA_SHADER_CACHE_DIR",
            concat!(env!("CARGO_MANIFEST_DIR"), "/target/mesa_shader_cache"),
        );
        let required = std::env::var("ROCKSPH_REQUIRE_GPU").is_ok_and(|v| v == "1");
        match GpuContext::new() {
            Ok(Some(c)) => {
                eprintln!("GPU tests on {:?}", c.backend_info());
                Some(c)
            }
            Ok(None) => {
                assert!(!required, "ROCKSPH_REQUIRE_GPU=1 but no GPU adapter was found");
                eprintln!("\n*** SKIPPED: no GPU adapter (set ROCKSPH_REQUIRE_GPU=1 to fail instead) ***\n");
                None
            }
            Err(e) => {
                assert!(!required, "ROCKSPH_REQUIRE_GPU=1 but the GPU failed: {e}");
                eprintln!("\n*** SKIPPED: no usable GPU adapter ({e}) ***\n");
                None
            }
        }
    })
    .clone()
}

pub fn case(json: &str, sets: &[&str]) -> Case {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Case::from_json(json, &sets).unwrap_or_else(|e| panic!("invalid test case: {e}"))
}

/// 2-D plane-stress granite block compressed by platens: 23 x 47 particles plus
/// 2 x 2 x 23 platen particles = 1173 (not a multiple of the workgroup size 64).
pub const BLOCK_2D: &str = r#"{
  "name": "gpu-block-2d",
  "dimension": "2d-plane-stress",
  "geometry": { "shape": "box", "size": [0.0092, 0.0188] },
  "particles": { "spacing": 4.0e-4, "h_over_dx": 1.0 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.094, "ramp_time": 1.0e-5, "lateral": "free" },
  "run": { "end_time": 1.0 },
  "output": { "history_every": 20, "vtk_every": 0 }
}"#;

/// 2-D plane-stress Brazilian disc, D = 20 mm, dx = 0.5 mm, loaded over 10° arcs.
pub const DISC_2D: &str = r#"{
  "name": "gpu-disc-2d",
  "dimension": "2d-plane-stress",
  "geometry": { "shape": "disc", "diameter": 0.02 },
  "particles": { "spacing": 5.0e-4, "h_over_dx": 1.0 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "diametral", "v0": 0.1, "ramp_time": 1.0e-5, "arc_degrees": 10.0, "layers": 2 },
  "run": { "end_time": 1.0 },
  "output": { "history_every": 20, "vtk_every": 0 }
}"#;

/// 3-D granite prism between platens, 9 x 9 x 13 particles plus platens.
pub const BLOCK_3D: &str = r#"{
  "name": "gpu-block-3d",
  "dimension": "3d",
  "geometry": { "shape": "box", "size": [0.0045, 0.0045, 0.0065] },
  "particles": { "spacing": 5.0e-4, "h_over_dx": 1.2 },
  "material": { "preset": "granite", "model": "elastic" },
  "loading": { "kind": "platens", "v0": 0.1, "ramp_time": 1.0e-5, "lateral": "fixed" },
  "run": { "end_time": 1.0 },
  "output": { "history_every": 20, "vtk_every": 0 }
}"#;

/// Deterministic pseudo-random numbers in [-1, 1) (a 64-bit LCG; no dependency).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

/// Perturb a state so that every pass has something to compute: positions moved
/// by up to 5 % of dx, a smooth velocity field plus noise, stresses of a few MPa,
/// density within ±0.1 %, energy. 2-D states keep z = 0.
pub fn perturb(s: &mut ParticleState, dims: usize, dx: f64, seed: u64) {
    let mut r = Lcg(seed);
    for i in 0..s.len() {
        let x0 = s.x0[i];
        for k in 0..dims {
            s.x[i][k] = x0[k] + 0.05 * dx * r.next();
            s.v[i][k] = 0.3 * x0[(k + 1) % dims] * 100.0 + 0.02 * r.next();
        }
        s.rho[i] *= 1.0 + 1e-3 * r.next();
        s.mean_stress[i] = 2e6 * r.next() + 1e8 * x0[0];
        for k in 0..6 {
            let active = dims == 3 || k < 4;
            s.dev_stress[i][k] = if active { 1e6 * r.next() } else { 0.0 };
        }
        if dims == 2 {
            // S is a deviator: zz = -(xx + yy).
            s.dev_stress[i][2] = -(s.dev_stress[i][0] + s.dev_stress[i][1]);
        } else {
            s.dev_stress[i][2] = -(s.dev_stress[i][0] + s.dev_stress[i][1]);
        }
        s.energy[i] = 10.0 * (1.0 + r.next());
    }
}

/// max_i |a_i − b_i| / max_i |b_i| over flattened values.
pub fn rel_max(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if scale > 0.0 {
        err / scale
    } else {
        err
    }
}

/// Print each field's max and RMS relative difference of a CPU/GPU comparison
/// (`label` first) and assert every max below `tol`.
pub fn assert_fields_within(r: &rocksph::tools::compare::Comparison, label: &str, tol: f64) {
    for d in &r.fields {
        eprintln!(
            "  {label}{:<16} max rel {:.2e} rms rel {:.2e}",
            d.name, d.max_rel, d.rms_rel
        );
        assert!(d.max_rel < tol, "{}: {:.3e}", d.name, d.max_rel);
    }
}

/// Each host twin in `layouts` has the size, the member names and order and the
/// offsets of the WGSL struct of the same name in `module` (naga's layouter),
/// exactly: a single byte off would feed shaders shifted constants.
pub fn assert_host_layouts(module: &naga::Module, layouts: &[rocksph::gpu::layout::HostLayout]) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    for (name, size, fields) in layouts {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(*name))
            .unwrap_or_else(|| panic!("WGSL struct {name} not found"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct");
        };
        assert_eq!(layouter[handle].size, *span);
        assert_eq!(
            *span as usize, *size,
            "{name}: WGSL size {span} vs Rust {size}"
        );
        assert_eq!(members.len(), fields.len(), "{name}: member count");
        for (m, (fname, off)) in members.iter().zip(fields) {
            assert_eq!(m.name.as_deref(), Some(*fname), "{name}: member order");
            assert_eq!(
                m.offset as usize, *off,
                "{name}.{fname}: WGSL offset {} vs Rust {off}",
                m.offset
            );
        }
        eprintln!("{name}: {size} bytes, {} members agree", fields.len());
    }
}
