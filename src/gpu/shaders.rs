//! WGSL composition and reflection.
//!
//! Each pass is one file in `shaders/` (named after its CPU twin in `src/cpu/`),
//! composed as: a header of specialisation constants for the scene ([`Variant`]),
//! then the shared files of `shaders/shared/`, then the pass. The constants are
//! plain WGSL `const`s, so a 2-D elastic scene's pipelines contain no 3-D, energy,
//! rotation, correction or confinement code (the compiler folds the branches).
//!
//! The bind group layouts are derived from the composed module with naga: each
//! entry point gets exactly the bindings it uses (so the storage-buffer count per
//! stage is that of the pass, not of the whole solver).

use crate::case::Dimension;
use crate::state::Scene;

/// Workgroup size of the particle passes (a power of two, for the reduction).
pub const WORKGROUP: u32 = 64;
/// Workgroup size and block length of the prefix sum (`shaders/scan.wgsl`, which
/// reads it from the header as `SCAN_BLOCK`).
pub const SCAN_BLOCK: u32 = 256;

/// Guard kinds (the bits of the guard record's third word) of the stops recorded
/// before the step they name changes any state, in the shader header under the
/// same names: a neighbour list overflowed in the step's build
/// (`shaders/neighbours.wgsl`), the device clock's Δt fell below the floor
/// (`shaders/clock.wgsl`), or the step lies beyond the end time
/// (`shaders/neighbours.wgsl` `plan`).
pub const LIST_OVERFLOW: u32 = 8;
pub const STOP_DT: u32 = 16;
pub const STOP_END: u32 = 32;

const PARAMS: &str = include_str!("../../shaders/shared/params.wgsl");
const KERNEL: &str = include_str!("../../shaders/shared/kernel.wgsl");
const TENSOR: &str = include_str!("../../shaders/shared/tensor.wgsl");
const CELLS: &str = include_str!("../../shaders/shared/cells.wgsl");
const LIST: &str = include_str!("../../shaders/shared/neighbour_list.wgsl");
const FORCE: &str = include_str!("../../shaders/shared/force.wgsl");
const PAIR_TERMS: &str = include_str!("../../shaders/shared/pair_terms.wgsl");
/// The artificial-stress half of the stored pair terms (kernel correction and
/// artificial stress): R Bᵀ in its own buffer (`buffers::PAIR_TERMS_ART`).
const PAIR_TERMS_ART: &str = "// R Bᵀ of each particle (src/gpu/shaders.rs).
@group(0) @binding(38) var<storage, read_write> pair_terms_art: array<vec4<f32>>;
fn stored_rt(i: u32) -> Rows {
    let k = 3u * i;
    return Rows(pair_terms_art[k].xyz, pair_terms_art[k + 1u].xyz, pair_terms_art[k + 2u].xyz);
}
fn store_rt(i: u32, r: Rows) {
    let k = 3u * i;
    pair_terms_art[k] = vec4<f32>(r.r0, 0.0);
    pair_terms_art[k + 1u] = vec4<f32>(r.r1, 0.0);
    pair_terms_art[k + 2u] = vec4<f32>(r.r2, 0.0);
}
";
/// No artificial stress: nothing more is stored.
const PAIR_TERMS_ART_STUB: &str = "// No artificial stress (src/gpu/shaders.rs).
fn stored_rt(i: u32) -> Rows {
    return zero_rows();
}
fn store_rt(i: u32, r: Rows) {}
";
/// Without the kernel correction the Sides are formed where they are read
/// (B = I), and nothing is stored.
const PAIR_TERMS_STUB: &str = "// No kernel correction: Sides formed as read (src/gpu/shaders.rs).
fn side_of(i: u32) -> Side {
    return side_now(i, identity_rows());
}
fn store_pair_terms(i: u32, b: Rows) {}
fn store_platen_pair_terms(i: u32, sa: vec4<f32>, sb: vec3<f32>) {}
";
const STRENGTH: &str = include_str!("../../shaders/shared/strength.wgsl");
const DAMAGE: &str = include_str!("../../shaders/shared/damage.wgsl");
const MODULI: &str = include_str!("../../shaders/shared/moduli.wgsl");
/// What the particle passes call when the moduli do not vary (no factor buffer).
const MODULI_STUB: &str = "// Uniform moduli per material (src/gpu/shaders.rs).
fn material_at(i: u32) -> Material {
    return materials[material_of(i)];
}
";
/// What the damage passes call in elastic variants (no damage buffers at all).
const DAMAGE_STUB: &str = "// Elastic scene: no damage state (src/gpu/shaders.rs).
const DAMAGE_MODEL: bool = false;
fn damage_of(i: u32) -> f32 {
    return 0.0;
}
fn strength_update(i: u32, l0: vec3<f32>, l1: vec3<f32>, l2: vec3<f32>, mat: Material,
                   sa: vec4<f32>, sb: vec3<f32>) -> bool {
    return false;
}
";

/// The passes that read or write the damage state (`shaders/shared/damage.wgsl`).
pub const DAMAGE_PASSES: &[&str] = &["update", "diagnostics", "guard"];

/// One pass's source and which shared files it needs.
#[derive(Debug, Clone, Copy)]
pub struct PassSource {
    pub name: &'static str,
    pub source: &'static str,
    /// Prepend the particle bindings, kernel, tensor and cell helpers.
    pub particles: bool,
    /// Prepend the read-only neighbour lists and their walk (gather passes),
    /// with the displacement the pass measures its pairs with.
    pub list: Option<PairsAt>,
    /// Prepend the pair force of momentum and energy and the pair terms
    /// (`shaders/shared/force.wgsl`, `pair_terms.wgsl`): the gathers that read
    /// them and the passes that store them (correction, boundary).
    pub force: bool,
    pub entry_points: &'static [&'static str],
}

/// Which displacement a gather pass measures its pairs with: `pair_disp(j)` of
/// `shaders/shared/neighbour_list.wgsl`'s walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairsAt {
    /// The current displacement `disp` (the passes of the step itself).
    Now,
    /// The step's start `disp_old` (smoothing and Shepard, which the CPU runs on
    /// the positions the step began with).
    StepStart,
}

impl PairsAt {
    /// The WGSL of `pair_disp(j)`, the displacement of particle j for this choice.
    fn wgsl(self) -> String {
        let buffer = match self {
            PairsAt::Now => "disp",
            PairsAt::StepStart => "disp_old",
        };
        format!(
            "// The displacement the pairs are measured with (src/gpu/shaders.rs PairsAt).\n\
             fn pair_disp(j: u32) -> vec3<f32> {{\n    return {buffer}[j].xyz;\n}}\n"
        )
    }
}

/// Every pass of the solver.
pub const PASSES: &[PassSource] = &[
    PassSource {
        name: "neighbours",
        source: include_str!("../../shaders/neighbours.wgsl"),
        particles: true,
        list: None,
        force: false,
        entry_points: &["skin", "plan", "clear_counts", "bin", "scatter", "build"],
    },
    PassSource {
        name: "scan",
        source: include_str!("../../shaders/scan.wgsl"),
        particles: false,
        list: None,
        force: false,
        entry_points: &["scan_blocks", "add_offsets"],
    },
    PassSource {
        name: "correction",
        source: include_str!("../../shaders/correction.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: true,
        entry_points: &["main"],
    },
    PassSource {
        name: "momentum",
        source: include_str!("../../shaders/momentum.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: true,
        entry_points: &["main"],
    },
    PassSource {
        name: "integrate_velocity",
        source: include_str!("../../shaders/integrate_velocity.wgsl"),
        particles: true,
        list: None,
        force: false,
        entry_points: &["main"],
    },
    PassSource {
        name: "energy",
        source: include_str!("../../shaders/energy.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: true,
        entry_points: &["main"],
    },
    PassSource {
        name: "boundary",
        source: include_str!("../../shaders/boundary.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: true,
        entry_points: &["boundary_stress", "boundary_velocity"],
    },
    PassSource {
        name: "velocity_gradient",
        source: include_str!("../../shaders/velocity_gradient.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: false,
        entry_points: &["main"],
    },
    // Constitutive, integrate_state and the guard in one dispatch
    // (`shaders/update.wgsl`, `gpu::dispatch::FUSED`): the three files' particle
    // functions, then the fused entry points.
    PassSource {
        name: "update",
        source: concat!(
            include_str!("../../shaders/constitutive.wgsl"),
            include_str!("../../shaders/integrate_state.wgsl"),
            include_str!("../../shaders/guard.wgsl"),
            include_str!("../../shaders/update.wgsl")
        ),
        particles: true,
        list: None,
        force: false,
        entry_points: &["constitutive", "integrate_state", "state", "state_guarded"],
    },
    PassSource {
        name: "smoothing",
        source: include_str!("../../shaders/smoothing.wgsl"),
        particles: true,
        list: Some(PairsAt::StepStart),
        force: false,
        entry_points: &["main", "apply"],
    },
    PassSource {
        name: "shepard",
        source: include_str!("../../shaders/shepard.wgsl"),
        particles: true,
        list: Some(PairsAt::StepStart),
        force: false,
        entry_points: &["main", "apply"],
    },
    PassSource {
        name: "pair_counts",
        source: include_str!("../../shaders/pair_counts.wgsl"),
        particles: true,
        list: Some(PairsAt::Now),
        force: false,
        entry_points: &["main"],
    },
    PassSource {
        name: "reorder",
        source: include_str!("../../shaders/reorder.wgsl"),
        particles: true,
        list: None,
        force: false,
        entry_points: &["permute1", "permute2", "permute4"],
    },
    PassSource {
        name: "diagnostics",
        source: include_str!("../../shaders/diagnostics.wgsl"),
        particles: true,
        list: None,
        force: false,
        entry_points: &["main"],
    },
    PassSource {
        name: "clock",
        source: include_str!("../../shaders/clock.wgsl"),
        particles: false,
        list: None,
        force: false,
        entry_points: &["main"],
    },
    PassSource {
        name: "guard",
        source: include_str!("../../shaders/guard.wgsl"),
        particles: true,
        list: None,
        force: false,
        entry_points: &["main"],
    },
];

/// Find a pass by name.
pub fn pass(name: &str) -> Option<&'static PassSource> {
    PASSES.iter().find(|p| p.name == name)
}

/// The scene features a pipeline is specialised to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Variant {
    pub dimension: Dimension,
    pub correction: bool,
    pub energy: bool,
    pub rotation: bool,
    pub confined: bool,
    pub lateral_fixed: bool,
    /// Platen particles are a wall boundary (`src/cpu/boundary.rs`).
    pub platens: bool,
    /// Smoothing or Shepard on: keep the step-start displacement.
    pub smooth: bool,
    /// material.model = "utss-damage": the constitutive and diagnostics passes get
    /// strength.wgsl and the damage buffers (`shaders/shared/damage.wgsl`).
    pub damage: bool,
    /// Heterogeneity model I's moduli scatter: the particle passes get
    /// `shaders/shared/moduli.wgsl` and the modulus-factor buffer.
    pub moduli: bool,
    /// Monaghan's artificial stress in the pair force (`numerics.artificial_stress`
    /// > 0; `shaders/shared/force.wgsl`).
    pub artificial_stress: bool,
    /// `output.pressure_region` is central: the diagnostics pass averages the mean
    /// pressure over the particles flagged [`PRESSURE_REGION_BIT`] only.
    pub pressure_central: bool,
}

/// The bit of a particle's `info` word (group in the low 7 bits, material from
/// bit 8) that marks it inside `output.pressure_region`; set on upload only when
/// the region is central (`PressureRegion::contains`, the CPU's rule).
pub const PRESSURE_REGION_BIT: u32 = 0x80;

impl Variant {
    pub fn of(scene: &Scene) -> Variant {
        Variant {
            dimension: scene.dimension,
            correction: scene.correction,
            energy: scene.numerics.energy,
            rotation: scene.numerics.rotation,
            confined: scene.confined,
            lateral_fixed: scene.lateral_fixed,
            platens: scene.platens,
            smooth: scene.numerics.smoothing > 0.0 || scene.numerics.shepard_every > 0,
            damage: scene.damage,
            moduli: scene.moduli_vary,
            artificial_stress: scene.artificial_stress.is_some(),
            pressure_central: scene.case.output.pressure_region
                != crate::case::PressureRegion::Whole,
        }
    }

    /// Every elastic combination (for the naga validation tests; see
    /// [`Variant::all_damage`] for the utss-damage ones).
    pub fn all() -> Vec<Variant> {
        let mut out = Vec::new();
        for dimension in [
            Dimension::PlaneStress,
            Dimension::PlaneStrain,
            Dimension::Three,
        ] {
            for bits in 0u32..128 {
                let b = |k: u32| bits & (1 << k) != 0;
                out.push(Variant {
                    dimension,
                    correction: b(0),
                    energy: b(1),
                    rotation: b(2),
                    confined: b(3),
                    lateral_fixed: b(4),
                    smooth: b(5),
                    platens: b(6),
                    damage: false,
                    moduli: false,
                    // On in half the 2-D variants (no extra bit: the list stays as long).
                    artificial_stress: b(0) != b(5) && dimension != Dimension::Three,
                    // On in half the variants, likewise.
                    pressure_central: b(1) != b(6),
                });
            }
        }
        out
    }

    /// [`Variant::all`] with `damage` on.
    pub fn all_damage() -> Vec<Variant> {
        let mut out = Variant::all();
        for v in &mut out {
            v.damage = true;
        }
        out
    }

    /// The WGSL constants header.
    pub fn header(&self) -> String {
        let dims = self.dimension.dims();
        format!(
            "// Specialisation constants (src/gpu/shaders.rs).\n\
             const DIMS: u32 = {dims}u;\n\
             const LOAD_AXIS: u32 = {axis}u;\n\
             const PLANE_STRESS: bool = {ps};\n\
             const PLANE_STRAIN: bool = {pe};\n\
             const CORRECTION: bool = {c};\n\
             const ENERGY: bool = {e};\n\
             const ROTATION: bool = {r};\n\
             const CONFINED: bool = {conf};\n\
             const LATERAL_FIXED: bool = {lf};\n\
             const SMOOTH: bool = {sm};\n\
             const PLATENS: bool = {pl};\n\
             const ARTIFICIAL_STRESS: bool = {art};\n\
             const PRESSURE_CENTRAL: bool = {pc};\n\
             const WG: u32 = {wg}u;\n\
             const SCAN_BLOCK: u32 = {scan}u;\n\
             const LIST_OVERFLOW: u32 = {overflow}u;\n\
             const STOP_DT: u32 = {stop_dt}u;\n\
             const STOP_END: u32 = {stop_end}u;\n",
            axis = self.dimension.load_axis(),
            ps = self.dimension == Dimension::PlaneStress,
            pe = self.dimension == Dimension::PlaneStrain,
            c = self.correction,
            e = self.energy,
            r = self.rotation,
            conf = self.confined,
            lf = self.lateral_fixed,
            sm = self.smooth,
            pl = self.platens,
            art = self.artificial_stress,
            pc = self.pressure_central,
            wg = WORKGROUP,
            scan = SCAN_BLOCK,
            overflow = LIST_OVERFLOW,
            stop_dt = STOP_DT,
            stop_end = STOP_END,
        )
    }

    /// The full WGSL source of one pass for this variant, each storage buffer
    /// that none of the pass's entry points writes declared read-only
    /// ([`read_only_where_unwritten`]).
    pub fn compose(&self, p: &PassSource) -> String {
        read_only_where_unwritten(&self.compose_declared(p))
    }

    /// The source of one pass for this variant with the access modes as the
    /// shared files declare them.
    fn compose_declared(&self, p: &PassSource) -> String {
        let mut s = self.header();
        if p.particles {
            for part in [PARAMS, KERNEL, TENSOR, CELLS] {
                s.push_str(part);
                s.push('\n');
            }
            s.push_str(if self.moduli { MODULI } else { MODULI_STUB });
            s.push('\n');
        }
        if let Some(at) = p.list {
            s.push_str(LIST);
            s.push('\n');
            s.push_str(&at.wgsl());
            s.push('\n');
        }
        if p.force {
            s.push_str(FORCE);
            s.push('\n');
            if self.correction {
                s.push_str(PAIR_TERMS);
                s.push('\n');
                s.push_str(if self.artificial_stress {
                    PAIR_TERMS_ART
                } else {
                    PAIR_TERMS_ART_STUB
                });
            } else {
                s.push_str(PAIR_TERMS_STUB);
            }
            s.push('\n');
        }
        if DAMAGE_PASSES.contains(&p.name) {
            if self.damage {
                s.push_str(STRENGTH);
                s.push('\n');
                s.push_str(DAMAGE);
            } else {
                s.push_str(DAMAGE_STUB);
            }
            s.push('\n');
        }
        s.push_str(p.source);
        s
    }
}

/// `src` with every `var<storage, read_write>` that no entry point writes
/// declared `read`, so that each pass binds the buffers it only reads as
/// read-only storage (the bind group layouts follow the declarations,
/// [`reflect`]) and a driver need not order it after an earlier pass that reads
/// the same buffer. Atomics keep `read_write` (WGSL requires it). A source
/// that does not validate is returned as it is (its validation reports why).
pub fn read_only_where_unwritten(src: &str) -> String {
    let Ok((module, info)) = validate(src) else {
        return src.to_string();
    };
    let mut out = src.to_string();
    for (h, g) in module.global_variables.iter() {
        let naga::AddressSpace::Storage { access } = g.space else {
            continue;
        };
        let Some(name) = &g.name else { continue };
        if !access.contains(naga::StorageAccess::STORE)
            || written(&module, &info, h)
            || has_atomic(&module, g.ty)
        {
            continue;
        }
        out = out.replace(
            &format!("var<storage, read_write> {name}:"),
            &format!("var<storage, read> {name}:"),
        );
    }
    out
}

/// Whether an entry point or any function of `module` (called or not: an
/// uncalled one must validate too) writes global `h`.
fn written(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    h: naga::Handle<naga::GlobalVariable>,
) -> bool {
    let w = naga::valid::GlobalUse::WRITE;
    (0..module.entry_points.len()).any(|e| info.get_entry_point(e)[h].contains(w))
        || module.functions.iter().any(|(f, _)| info[f][h].contains(w))
}

/// Whether type `ty` holds an atomic (directly, in an array or in a struct).
fn has_atomic(module: &naga::Module, ty: naga::Handle<naga::Type>) -> bool {
    match &module.types[ty].inner {
        naga::TypeInner::Atomic(_) => true,
        naga::TypeInner::Array { base, .. } => has_atomic(module, *base),
        naga::TypeInner::Struct { members, .. } => members.iter().any(|m| has_atomic(module, m.ty)),
        _ => false,
    }
}

/// How an entry point uses one binding.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BindingUse {
    pub group: u32,
    pub binding: u32,
    pub kind: BindingKind,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BindingKind {
    Uniform,
    Storage { read_only: bool },
}

/// Why a composed shader was refused on the host (naga), before any GPU sees it.
#[derive(Debug, thiserror::Error)]
pub enum ShaderError {
    /// The WGSL does not parse; naga's report, with the source lines it points at.
    #[error("WGSL parse error:\n{0}")]
    Parse(String),
    /// The module parses but naga's validator refuses it (types, uniformity, ...).
    #[error("WGSL validation error:\n{0}")]
    Invalid(String),
    /// An entry point the pass list names is not in the module.
    #[error("no entry point '{0}'")]
    NoEntryPoint(String),
}

/// Parse and validate a composed WGSL source with naga.
pub fn validate(source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo), ShaderError> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| ShaderError::Parse(e.emit_to_string(source)))?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .map_err(|e| ShaderError::Invalid(e.emit_to_string(source)))?;
    Ok((module, info))
}

/// The bindings an entry point uses, sorted by (group, binding).
pub fn reflect(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    entry: &str,
) -> Result<Vec<BindingUse>, ShaderError> {
    let idx = module
        .entry_points
        .iter()
        .position(|e| e.name == entry)
        .ok_or_else(|| ShaderError::NoEntryPoint(entry.to_string()))?;
    let fi = info.get_entry_point(idx);
    let mut out = Vec::new();
    for (h, g) in module.global_variables.iter() {
        if fi[h].is_empty() {
            continue;
        }
        let Some(rb) = &g.binding else { continue };
        let kind = match g.space {
            naga::AddressSpace::Uniform => BindingKind::Uniform,
            naga::AddressSpace::Storage { access } => BindingKind::Storage {
                read_only: !access.contains(naga::StorageAccess::STORE),
            },
            _ => continue,
        };
        out.push(BindingUse {
            group: rb.group,
            binding: rb.binding,
            kind,
        });
    }
    out.sort_by_key(|b| (b.group, b.binding));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pass of every variant parses and validates, and every entry point
    /// reflects (no GPU needed).
    #[test]
    fn all_variants_validate() {
        // A sample of the moduli-scatter variants (every 5th, elastic and damage).
        let moduli = Variant::all()
            .into_iter()
            .chain(Variant::all_damage())
            .step_by(5)
            .map(|mut v| {
                v.moduli = true;
                v
            });
        for v in Variant::all()
            .into_iter()
            .chain(Variant::all_damage())
            .chain(moduli)
        {
            for p in PASSES {
                let src = v.compose(p);
                let (m, info) = validate(&src)
                    .unwrap_or_else(|e| panic!("{} ({v:?}) does not validate:\n{e}", p.name));
                for e in p.entry_points {
                    let b = reflect(&m, &info, e).expect("entry point");
                    assert!(!b.is_empty(), "{}::{e} uses no bindings", p.name);
                    // A pass binds read-write only what one of its entry
                    // points writes (or an atomic).
                    for (h, g) in m.global_variables.iter() {
                        if let naga::AddressSpace::Storage { access } = g.space {
                            assert!(
                                !access.contains(naga::StorageAccess::STORE)
                                    || written(&m, &info, h)
                                    || has_atomic(&m, g.ty),
                                "{} ({v:?}): {:?} is read_write but never written",
                                p.name,
                                g.name
                            );
                        }
                    }
                    // The damage buffers (40-43) are bound exactly by the damage
                    // passes of utss-damage variants: elastic scenes pay nothing.
                    // In the update file, integrate_state alone reads neither
                    // the damage state nor a material.
                    let state_only = (p.name, *e) == ("update", "integrate_state");
                    let damage = b.iter().any(|u| (40..44).contains(&u.binding));
                    let want = v.damage && DAMAGE_PASSES.contains(&p.name) && !state_only;
                    assert_eq!(damage, want, "{}::{e} ({v:?}) damage bindings", p.name);
                    // The modulus factors (44) only where the moduli vary, and
                    // there by every pass that reads a material's elastic constants
                    // (with the kernel correction, the correction pass and
                    // boundary_stress too: they store the pair terms' c).
                    let moduli = b.iter().any(|u| u.binding == 44);
                    // The gathers read c from the stored pair terms when the
                    // correction is on.
                    let reads: &[&str] = if v.correction {
                        &["update", "diagnostics"]
                    } else {
                        &["update", "diagnostics", "momentum", "energy"]
                    };
                    let stores = v.correction
                        && [("correction", "main"), ("boundary", "boundary_stress")]
                            .contains(&(p.name, *e));
                    let want = v.moduli && (reads.contains(&p.name) || stores) && !state_only;
                    assert_eq!(moduli, want, "{}::{e} ({v:?}) modulus bindings", p.name);
                    // The pair terms (37, 38) exactly in the kernel-correction
                    // variants, by the passes that store or read them; R Bᵀ only
                    // with the artificial stress.
                    let gathers = ["momentum", "energy"].contains(&p.name);
                    for (binding, on) in [
                        (37, v.correction),
                        (38, v.correction && v.artificial_stress),
                    ] {
                        let bound = b.iter().any(|u| u.binding == binding);
                        assert_eq!(
                            bound,
                            on && (gathers || stores),
                            "{}::{e} ({v:?}) binding {binding}",
                            p.name
                        );
                    }
                }
            }
        }
    }
}
