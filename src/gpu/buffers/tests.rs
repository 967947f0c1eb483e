//! Tests of the buffer table ([`super::TABLE`]) and the sizes derived from it.

use super::*;

/// Every binding number and name appears once; reordered and downloaded
/// buffers are particle arrays; the widths the reordering has entry points
/// for (1, 2, 4 words).
#[test]
fn the_table_is_consistent() {
    for (k, a) in TABLE.iter().enumerate() {
        for b in &TABLE[k + 1..] {
            assert_ne!(a.binding, b.binding, "{} and {}", a.name, b.name);
            assert_ne!(a.name, b.name);
        }
        assert!(a.binding != REORDER_ORDER && a.binding != REORDER_SRC);
        if a.reorder_words > 0 || a.downloaded {
            assert!(matches!(a.size, Size::Particles(_)), "{}", a.name);
        }
        assert!(matches!(a.reorder_words, 0 | 1 | 2 | 4), "{}", a.name);
    }
    assert_eq!(by_name("lgrad"), Some(&LGRAD));
}

/// The sizes of a small and a large state: the hash table, the count array
/// in whole scan blocks, the scan levels down to one block, and the largest
/// buffer the limits check names.
#[test]
fn sizes_follow_the_particle_count() {
    let s = Sizes::new(10, 2, 65_535);
    assert_eq!(s.table, 1024);
    assert_eq!(s.counts_len, 1280);
    assert_eq!(s.scan_levels, vec![256]);
    assert_eq!(s.bytes(&COUNTS), 4 * 1280);
    assert_eq!(s.bytes(&BMAT), 480);
    assert_eq!(s.bytes(&ENERGY), 48);
    // Four grids (particles, counts, two scan levels), twice: the step's and the rebuild's.
    assert_eq!(s.bytes(&ARGS), 2 * 16 * 4);
    let big = Sizes::new(3_000_000, 1, 65_535);
    assert_eq!(big.table, 1 << 22);
    assert!(big.scan_levels.len() >= 2);
    assert_eq!(*big.scan_levels.last().expect("levels"), 256);
    let l = wgpu::Limits {
        max_storage_buffer_binding_size: 1 << 20,
        ..wgpu::Limits::default()
    };
    let e = check_limits(&l, 100_000)
        .expect_err("too large")
        .to_string();
    assert!(e.contains("'lgrad'"), "{e}");
}
