//! Rust and WGSL struct layouts agree (no GPU needed): naga's layouter gives each
//! WGSL struct's size and member offsets; they must equal `size_of`/`offset_of` of
//! the `#[repr(C)]` host twins in src/gpu/layout.rs, member by member and by name.
//! Exact equality: a single byte off would feed shaders shifted constants.

mod gpu_common;

use gpu_common::assert_host_layouts;
use rocksph::case::Dimension;
use rocksph::gpu::layout::{clock_layout, host_layouts};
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
    assert_host_layouts(&module, &host_layouts());
    let src = v.compose(pass("clock").expect("clock pass"));
    let (module, _) = validate(&src).expect("valid WGSL");
    assert_host_layouts(&module, &[clock_layout()]);
}
