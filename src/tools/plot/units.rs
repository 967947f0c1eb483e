//! Readable SI prefixes for the pictures' labels. A case is in SI units; the
//! plots show lengths in mm and times in µs for a rock specimen (50 mm, 60 µs),
//! but in m and s for a scene of metres and seconds (Monaghan's rubber rings,
//! radius 4, t = 200), picked from the magnitude rather than fixed.

/// The largest of the prefixes G, M, k, (none), m, µ, n at which `max_abs` of
/// `unit` reads 1 or more: (factor to multiply SI values by, label), e.g.
/// (1e3, "mm") for 0.05 m and (1e6, "µs") for 6e-5 s. A zero or non-finite
/// `max_abs` keeps the plain unit.
pub fn readable(max_abs: f64, unit: &str) -> (f64, String) {
    const PREFIXES: [(&str, f64); 7] = [
        ("G", 1e-9),
        ("M", 1e-6),
        ("k", 1e-3),
        ("", 1.0),
        ("m", 1e3),
        ("µ", 1e6),
        ("n", 1e9),
    ];
    if !(max_abs.is_finite() && max_abs > 0.0) {
        return (1.0, unit.to_string());
    }
    let (p, f) = PREFIXES
        .iter()
        .find(|(_, f)| max_abs * f >= 1.0 - 1e-12)
        .unwrap_or(&PREFIXES[PREFIXES.len() - 1]);
    (*f, format!("{p}{unit}"))
}

#[cfg(test)]
mod tests {
    use super::readable;

    /// The specimen scales keep their usual units; metre-sized scenes read in
    /// m and s; the edges go to the next prefix exactly at 1.
    #[test]
    fn prefixes_follow_the_magnitude() {
        assert_eq!(readable(0.05, "m"), (1e3, "mm".to_string()));
        assert_eq!(readable(6.0e-5, "s"), (1e6, "µs".to_string()));
        assert_eq!(readable(4.0, "m"), (1.0, "m".to_string()));
        assert_eq!(readable(200.0, "s"), (1.0, "s".to_string()));
        assert_eq!(readable(1.6e-3, "s"), (1e3, "ms".to_string()));
        assert_eq!(readable(1.0e-3, "m"), (1e3, "mm".to_string()));
        assert_eq!(readable(2.4e3, "m"), (1e-3, "km".to_string()));
        assert_eq!(readable(1e-12, "m"), (1e9, "nm".to_string()));
        assert_eq!(readable(0.0, "s"), (1.0, "s".to_string()));
        assert_eq!(readable(f64::NAN, "s"), (1.0, "s".to_string()));
    }
}
