//! Rust and WGSL struct layouts agree (no GPU needed): naga's layouter gives each
//! WGSL struct's size and member offsets; they must equal `size_of`/`offset_of` of
//! the `#[repr(C)]` host twins in src/gpu/layout.rs, member by member and by name.
//! Exact equality: a single byte off would feed shaders shifted constants.

use rocksph::case::Dimension;
use rocksph::gpu::layout::host_layouts;
use rocksph::gpu::shaders::{pass, validate, Variant};

#[test]
fn host_structs_match_wgsl_layout() {
    let v = Variant {
        dimension: Dimension::Three,
        correction: true,
        energy: true,
        rotation: true,
        confined: true,
        lateral_fixed: false,
        platens: true,
        smooth: true,
        damage: false,
        moduli: false,
        artificial_stress: false,
        pressure_central: false,
    };
    let src = v.compose(pass("momentum").expect("momentum pass"));
    let (module, _) = validate(&src).expect("valid WGSL");
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layout");
    for (name, size, fields) in host_layouts() {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("WGSL struct {name} not found"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else {
            panic!("{name} is not a struct");
        };
        assert_eq!(layouter[handle].size, *span);
        assert_eq!(
            *span as usize, size,
            "{name}: WGSL size {span} vs Rust {size}"
        );
        assert_eq!(members.len(), fields.len(), "{name}: member count");
        for (m, (fname, off)) in members.iter().zip(&fields) {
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
