//! Case validation: every error names the field, the value and the allowed range.

use super::{Case, Dimension, Geometry, LoadDirection, Loading, MaterialModel, PressureRegion};
use thiserror::Error;

/// Largest particle count a case may ask for (guards against unbounded
/// allocation from a spacing given in the wrong unit).
pub const MAX_PARTICLES: f64 = 50.0e6;

/// A problem with a case file, its overrides, or its values.
#[derive(Debug, Error)]
pub enum CaseError {
    #[error("cannot read case file {path}: {message}")]
    Io { path: String, message: String },
    #[error("case is not valid JSON: {message}")]
    Json { message: String },
    #[error("{field}: {message}")]
    Field { field: String, message: String },
    #[error("--set {arg}: {message}")]
    Set { arg: String, message: String },
}

pub(super) fn field(name: &str, message: impl Into<String>) -> CaseError {
    CaseError::Field {
        field: name.to_string(),
        message: message.into(),
    }
}

/// Require `lo < v <= hi` style ranges with a uniform message.
pub(super) fn check_range(
    name: &str,
    v: f64,
    lo: f64,
    hi: f64,
    lo_open: bool,
) -> Result<(), CaseError> {
    let ok_lo = if lo_open { v > lo } else { v >= lo };
    if !v.is_finite() || !ok_lo || v > hi {
        let l = if lo_open { "(" } else { "[" };
        let h = if hi == f64::MAX {
            "+inf)".to_string()
        } else {
            format!("{hi}]")
        };
        return Err(field(
            name,
            format!("value {v} is outside the allowed range {l}{lo}, {h}"),
        ));
    }
    Ok(())
}

pub(super) fn positive(name: &str, v: f64) -> Result<(), CaseError> {
    check_range(name, v, 0.0, f64::MAX, true)
}

/// The error for a `loading.direction` that the loading kind `kind` does not allow.
fn direction_error(kind: &str) -> CaseError {
    field(
        "loading.direction",
        format!(
            "\"tension\" is allowed only with loading.kind = \"platens\", not \"{kind}\" \
             (platens: \"compression\" or \"tension\", the platens bonded to the faces and \
             pulled apart; diametral: \"compression\" only, since a Brazilian disc is split by \
             the tension that pressing along its diameter induces, and its loaded arcs are \
             jaws pressed onto the rim, not bonded to it; clamped and none move no boundary \
             and take no direction)"
        ),
    )
}

/// `loading.direction` on a kind that has no such field (clamped, none): the
/// error that names the field and the kinds that allow it, rather than serde's
/// "unknown field". Run on the case JSON before it is deserialized.
pub fn check_direction_field(root: &serde_json::Value) -> Result<(), CaseError> {
    let Some(loading) = root.get("loading") else {
        return Ok(());
    };
    let Some(direction) = loading.get("direction") else {
        return Ok(());
    };
    // serde reports a bad value of an internally tagged enum's field under
    // "loading" only; name the field.
    if !matches!(direction.as_str(), Some("compression" | "tension")) {
        return Err(field(
            "loading.direction",
            format!("value {direction}; allowed: \"compression\" (default), \"tension\""),
        ));
    }
    let kind = loading.get("kind").and_then(|k| k.as_str()).unwrap_or("");
    if matches!(kind, "clamped" | "none") {
        return Err(direction_error(kind));
    }
    Ok(())
}

impl Case {
    /// Check ranges and consistency; the first problem found is returned.
    pub fn validate(&self) -> Result<(), CaseError> {
        if self.name.trim().is_empty() {
            return Err(field("name", "must not be empty"));
        }
        let dims = self.dimension.dims();
        if dims == 2 {
            positive("thickness", self.thickness)?;
        }
        match &self.geometry {
            Geometry::Box { size } => {
                if size.len() != dims {
                    return Err(field(
                        "geometry.size",
                        format!("a {}-D box takes {dims} sizes, got {}", dims, size.len()),
                    ));
                }
                for (i, s) in size.iter().enumerate() {
                    positive(&format!("geometry.size[{i}]"), *s)?;
                }
            }
            Geometry::Disc { diameter } => {
                if dims != 2 {
                    return Err(field(
                        "geometry.shape",
                        "'disc' is 2-D only; allowed in 3d: box, cylinder",
                    ));
                }
                positive("geometry.diameter", *diameter)?;
            }
            Geometry::Cylinder { diameter, height } => {
                if dims != 3 {
                    return Err(field(
                        "geometry.shape",
                        "'cylinder' is 3-D only; allowed in 2-D: box, disc",
                    ));
                }
                positive("geometry.diameter", *diameter)?;
                positive("geometry.height", *height)?;
            }
            Geometry::Bodies { bodies } => self.validate_bodies(bodies)?,
        }
        let dx = self.particles.spacing;
        positive("particles.spacing", dx)?;
        check_range(
            "particles.h_over_dx",
            self.particles.h_over_dx,
            0.8,
            2.0,
            false,
        )?;
        let smallest = self.smallest_extent();
        if dx * 4.0 > smallest {
            return Err(field(
                "particles.spacing",
                format!(
                    "value {dx} m leaves fewer than 4 particles across the specimen's \
                     smallest extent {smallest} m; allowed: at most {} m (is it in m?)",
                    smallest / 4.0
                ),
            ));
        }
        let estimate = self.volume_estimate() / dx.powi(dims as i32);
        if estimate > MAX_PARTICLES {
            return Err(field(
                "particles.spacing",
                format!(
                    "value {dx} m gives about {estimate:.3e} particles, more than the \
                     limit {MAX_PARTICLES:.0e}; use a larger spacing"
                ),
            ));
        }
        self.validate_material()?;
        if let super::Heterogeneity::Weibull { shape, moduli, .. } = self.heterogeneity {
            check_range("heterogeneity.shape", shape, 0.5, 1000.0, false)?;
            if let Some(m) = moduli {
                // Below m = 2 a few particles would be 10-100x stiffer than the
                // mean and set the time step of the whole scene.
                check_range("heterogeneity.moduli.shape", m.shape, 2.0, 1000.0, false)?;
            }
        }
        if let Some(r) = self.heterogeneity.reference_spacing() {
            positive("heterogeneity.reference_spacing", r)?;
        }
        self.validate_voronoi()?;
        self.validate_loading()?;
        self.validate_initial()?;
        let n = &self.numerics;
        check_range("numerics.cfl", n.cfl, 0.0, 1.0, true)?;
        if n.dt_every == 0 {
            return Err(field("numerics.dt_every", "value 0; allowed: 1 or more"));
        }
        check_range("numerics.av_alpha", n.av_alpha, 0.0, 10.0, false)?;
        check_range("numerics.av_beta", n.av_beta, 0.0, 10.0, false)?;
        check_range("numerics.av_eta", n.av_eta, 0.0, 1.0, true)?;
        check_range("numerics.smoothing", n.smoothing, 0.0, 0.5, false)?;
        check_range(
            "numerics.artificial_stress",
            n.artificial_stress,
            0.0,
            1.0,
            false,
        )?;
        if n.artificial_stress > 0.0 && dims != 2 {
            return Err(field(
                "numerics.artificial_stress",
                format!(
                    "value {} in 3-D; the artificial stress is 2-D only (allowed in 3d: 0)",
                    n.artificial_stress
                ),
            ));
        }
        check_range(
            "numerics.correction_min_eigenvalue",
            n.correction_min_eigenvalue,
            0.0,
            1.0,
            true,
        )?;
        self.validate_run_limits()?;
        let l = &self.run.limits;
        if let Some(v) = l.max_speed {
            check_range("run.limits.max_speed", v, 0.0, 1.0e9, true)?;
        }
        check_range(
            "run.limits.density_ratio[0]",
            l.density_ratio[0],
            0.0,
            1.0,
            true,
        )?;
        check_range(
            "run.limits.density_ratio[1]",
            l.density_ratio[1],
            1.0,
            1.0e6,
            true,
        )?;
        check_range(
            "run.limits.min_dt_fraction",
            l.min_dt_fraction,
            0.0,
            1.0,
            true,
        )?;
        check_range(
            "output.checkpoint_minutes",
            self.output.checkpoint_minutes,
            0.0,
            1.0e6,
            false,
        )?;
        if self.output.history_every == 0 {
            return Err(field("output.history_every", "value 0; allowed: 1 or more"));
        }
        if self.output.vtk_zlib_level > 9 {
            return Err(field(
                "output.vtk_zlib_level",
                format!(
                    "value {}; allowed: 0 (uncompressed) to 9",
                    self.output.vtk_zlib_level
                ),
            ));
        }
        if let Some(fields) = &self.output.vtk_fields {
            let allowed = crate::output::vtk::VTK_FIELDS;
            if let Some(bad) = fields.iter().find(|f| !allowed.contains(&f.as_str())) {
                return Err(field(
                    "output.vtk_fields",
                    format!("unknown field \"{bad}\"; allowed: {}", allowed.join(", ")),
                ));
            }
        }
        if let PressureRegion::Central { fraction } = self.output.pressure_region {
            check_range("output.pressure_region.fraction", fraction, 0.0, 1.0, true)?;
            if matches!(self.geometry, Geometry::Bodies { .. }) {
                return Err(field(
                    "output.pressure_region",
                    "\"central\" needs a specimen centre: allowed geometry box, disc, cylinder \
                     (free bodies: \"whole\")",
                ));
            }
        }
        Ok(())
    }

    fn validate_material(&self) -> Result<(), CaseError> {
        match self.material.regularisation {
            super::Regularisation::None => {}
            super::Regularisation::CrackBand { length } => {
                check_range("material.regularisation.length", length, 0.0, 10.0, true)?
            }
            super::Regularisation::DamageRate { time, .. } => {
                check_range("material.regularisation.time", time, 0.0, 1.0, true)?
            }
        }
        self.validate_constants("material", &self.material.merged())
    }

    /// Check one set of merged constants; errors name `prefix.field`.
    pub(super) fn validate_constants(
        &self,
        prefix: &str,
        c: &super::MaterialOverrides,
    ) -> Result<(), CaseError> {
        let need = |name: &str, v: Option<f64>| -> Result<f64, CaseError> {
            v.ok_or_else(|| {
                field(
                    &format!("{prefix}.{name}"),
                    "missing: give it or a \"preset\" (allowed presets: granite)",
                )
            })
        };
        positive(&format!("{prefix}.density"), need("density", c.density)?)?;
        positive(
            &format!("{prefix}.youngs_modulus"),
            need("youngs_modulus", c.youngs_modulus)?,
        )?;
        let nu = need("poisson_ratio", c.poisson_ratio)?;
        if !nu.is_finite() || nu <= -1.0 || nu >= 0.5 {
            return Err(field(
                &format!("{prefix}.poisson_ratio"),
                format!("value {nu} is outside the allowed range (-1, 0.5)"),
            ));
        }
        for (name, v) in [
            ("tensile_strength", c.tensile_strength),
            ("compressive_strength", c.compressive_strength),
        ] {
            if let Some(v) = v {
                positive(&format!("{prefix}.{name}"), v)?;
            }
        }
        if self.material.model == MaterialModel::UtssDamage {
            // Every constant of the strength model is needed (MODEL.md 5.6).
            let checks: [(&str, Option<f64>, f64, f64, bool); 10] = [
                ("tensile_strength", c.tensile_strength, 0.0, 1e12, true),
                (
                    "compressive_strength",
                    c.compressive_strength,
                    0.0,
                    1e12,
                    true,
                ),
                ("b", c.twin_shear_b, 0.0, 1.0, false),
                ("rtc", c.rtc, 0.5, 1.0, false),
                ("A", c.intact_a, 0.0, 100.0, true),
                ("N", c.intact_n, 0.0, 10.0, true),
                ("B", c.fractured_b, 0.0, 100.0, false),
                ("M", c.fractured_m, 0.0, 10.0, true),
                ("D1", c.damage_d1, 0.0, 1.0, true),
                ("D2", c.damage_d2, 0.0, 10.0, false),
            ];
            for (name, v, lo, hi, open) in checks {
                let v = need(name, v)?;
                check_range(&format!("{prefix}.{name}"), v, lo, hi, open)?;
            }
        }
        Ok(())
    }

    /// A `bodies` geometry: 2-D, at least one body, each with positive sizes,
    /// 2-component centre and velocity (|v| components within ±1e4 m/s), an
    /// annulus with 0 < inner < outer, and no two bounding boxes overlapping (so
    /// that no two particles of different bodies sit closer than the lattice).
    fn validate_bodies(&self, bodies: &[super::Body]) -> Result<(), CaseError> {
        use super::Body;
        if self.dimension.dims() != 2 {
            return Err(field(
                "geometry.shape",
                "'bodies' is 2-D only; allowed in 3d: box, cylinder",
            ));
        }
        if bodies.is_empty() {
            return Err(field("geometry.bodies", "empty; allowed: 1 or more bodies"));
        }
        for (k, b) in bodies.iter().enumerate() {
            let at = |name: &str| format!("geometry.bodies[{k}].{name}");
            let (centre, velocity) = match b {
                Body::Box {
                    size,
                    centre,
                    velocity,
                } => {
                    if size.len() != 2 {
                        return Err(field(
                            &at("size"),
                            format!("a 2-D box takes 2 sizes, got {}", size.len()),
                        ));
                    }
                    for (i, s) in size.iter().enumerate() {
                        positive(&at(&format!("size[{i}]")), *s)?;
                    }
                    (centre, velocity)
                }
                Body::Disc {
                    diameter,
                    centre,
                    velocity,
                } => {
                    positive(&at("diameter"), *diameter)?;
                    (centre, velocity)
                }
                Body::Annulus {
                    inner,
                    outer,
                    centre,
                    velocity,
                } => {
                    positive(&at("outer"), *outer)?;
                    check_range(&at("inner"), *inner, 0.0, *outer, true)?;
                    (centre, velocity)
                }
            };
            for (name, v, limit) in [("centre", centre, 1.0e6), ("velocity", velocity, 1.0e4)] {
                if !v.is_empty() && v.len() != 2 {
                    return Err(field(
                        &at(name),
                        format!("takes 2 components, got {}", v.len()),
                    ));
                }
                for (i, c) in v.iter().enumerate() {
                    check_range(&at(&format!("{name}[{i}]")), *c, -limit, limit, false)?;
                }
            }
            let [lo, hi] = b.bounds();
            for (j, other) in bodies[..k].iter().enumerate() {
                let [olo, ohi] = other.bounds();
                if (0..2).all(|d| lo[d] < ohi[d] && olo[d] < hi[d]) {
                    return Err(field(
                        &at("centre"),
                        format!(
                            "the bounding box of body {k} overlaps that of body {j}; \
                             allowed: bodies whose bounding boxes are disjoint"
                        ),
                    ));
                }
            }
        }
        if !matches!(self.loading, Loading::None) {
            return Err(field(
                "loading.kind",
                "a 'bodies' geometry is a scene of free bodies; allowed: none",
            ));
        }
        Ok(())
    }

    /// `run.end_time`, `run.end_strain`, `run.stop_after_peak_fraction`: their
    /// ranges, at least one of them, and a time cap that can be derived from the
    /// loading where no end time is given ([`Case::time_cap`]).
    fn validate_run_limits(&self) -> Result<(), CaseError> {
        let r = &self.run;
        if let Some(t) = r.end_time {
            positive("run.end_time", t)?;
        }
        if let Some(s) = r.end_strain {
            check_range("run.end_strain", s, 0.0, 1.0, true)?;
        }
        if let Some(f) = r.stop_after_peak_fraction {
            check_range("run.stop_after_peak_fraction", f, 0.0, 1.0, true)?;
        }
        if r.end_time.is_none() && r.end_strain.is_none() && r.stop_after_peak_fraction.is_none() {
            return Err(field(
                "run",
                "no stop criterion: give at least one of run.end_time (s), run.end_strain \
                 (nominal strain) or run.stop_after_peak_fraction (of the peak stress)",
            ));
        }
        if r.end_time.is_none() && self.time_cap().is_none() {
            return Err(field(
                "run.end_time",
                format!(
                    "missing, and it cannot be derived from the loading: {} moves no boundary, \
                     so no time reaches a strain; give run.end_time (s), or load the specimen \
                     (loading.kind \"platens\" or \"diametral\" with loading.v0 > 0)",
                    if self.loading.loads_specimen() {
                        "loading.v0 = 0".to_string()
                    } else {
                        format!("loading.kind = \"{}\"", self.loading.kind())
                    }
                ),
            ));
        }
        Ok(())
    }

    fn validate_loading(&self) -> Result<(), CaseError> {
        match &self.loading {
            Loading::Platens {
                v0,
                ramp_time,
                layers,
                confinement,
                direction,
                ..
            } => {
                check_range("loading.v0", *v0, 0.0, 1.0e4, false)?;
                check_range("loading.ramp_time", *ramp_time, 0.0, 1.0e3, false)?;
                if let Some(l) = layers {
                    check_range("loading.layers", *l as f64, 1.0, 10.0, false)?;
                }
                check_range("loading.confinement", *confinement, 0.0, 1.0e10, false)?;
                if *direction == LoadDirection::Tension
                    && matches!(self.geometry, Geometry::Disc { .. })
                {
                    return Err(field(
                        "loading.direction",
                        "\"tension\" pulls bonded platens off a box or cylinder's flat faces; \
                         a disc has none (allowed geometry: box, cylinder)",
                    ));
                }
                if *confinement > 0.0 && matches!(self.geometry, Geometry::Disc { .. }) {
                    return Err(field(
                        "loading.confinement",
                        "confinement applies to box and cylinder specimens, not discs",
                    ));
                }
            }
            Loading::Diametral {
                v0,
                ramp_time,
                arc_degrees,
                layers,
                direction,
            } => {
                if *direction != LoadDirection::Compression {
                    return Err(direction_error(self.loading.kind()));
                }
                if !matches!(self.geometry, Geometry::Disc { .. }) {
                    return Err(field(
                        "loading.kind",
                        "'diametral' loads a disc; for box and cylinder use 'platens'",
                    ));
                }
                check_range("loading.v0", *v0, 0.0, 1.0e4, false)?;
                check_range("loading.ramp_time", *ramp_time, 0.0, 1.0e3, false)?;
                check_range("loading.arc_degrees", *arc_degrees, 0.0, 90.0, true)?;
                check_range("loading.layers", *layers as f64, 1.0, 10.0, false)?;
            }
            Loading::Clamped { length } => {
                let Geometry::Box { size } = &self.geometry else {
                    return Err(field(
                        "loading.kind",
                        "'clamped' holds one end of a box; allowed geometry: box",
                    ));
                };
                let sx = size.first().copied().unwrap_or(0.0);
                check_range("loading.length", *length, 0.0, 0.5 * sx, true)?;
            }
            Loading::None => {}
        }
        Ok(())
    }

    fn validate_initial(&self) -> Result<(), CaseError> {
        let dims = self.dimension.dims();
        if let Some(super::InitialMode::Cantilever { kl, tip_speed }) = &self.initial.mode {
            if self.clamp().is_none() {
                return Err(field(
                    "initial.mode",
                    "'cantilever' needs a clamped box: loading.kind = \"clamped\"",
                ));
            }
            check_range("initial.mode.kl", *kl, 0.0, 20.0, true)?;
            check_range("initial.mode.tip_speed", *tip_speed, -1.0e4, 1.0e4, false)?;
        }
        if let Some(v) = &self.initial.velocity {
            if v.len() != dims {
                return Err(field(
                    "initial.velocity",
                    format!("takes {dims} components, got {}", v.len()),
                ));
            }
            for (i, c) in v.iter().enumerate() {
                check_range(&format!("initial.velocity[{i}]"), *c, -1.0e4, 1.0e4, false)?;
            }
        }
        if let Some(g) = &self.initial.velocity_gradient {
            if g.len() != dims || g.iter().any(|r| r.len() != dims) {
                return Err(field(
                    "initial.velocity_gradient",
                    format!("must be a {dims}x{dims} matrix"),
                ));
            }
            for (a, row) in g.iter().enumerate() {
                for (b, c) in row.iter().enumerate() {
                    check_range(
                        &format!("initial.velocity_gradient[{a}][{b}]"),
                        *c,
                        -1.0e9,
                        1.0e9,
                        false,
                    )?;
                }
            }
        }
        Ok(())
    }

    /// Smallest extent of the specimen, m.
    fn smallest_extent(&self) -> f64 {
        match &self.geometry {
            Geometry::Box { size } => size.iter().cloned().fold(f64::INFINITY, f64::min),
            Geometry::Disc { diameter } => *diameter,
            Geometry::Cylinder { diameter, height } => diameter.min(*height),
            Geometry::Bodies { bodies } => bodies
                .iter()
                .map(super::Body::smallest_extent)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// Bounding-box edge of the specimen along each axis (the load axis last).
    pub(super) fn extents(&self) -> Vec<f64> {
        match &self.geometry {
            Geometry::Box { size } => size.clone(),
            Geometry::Disc { diameter } => vec![*diameter; 2],
            Geometry::Cylinder { diameter, height } => vec![*diameter, *diameter, *height],
            Geometry::Bodies { bodies } => {
                let [lo, hi] = super::bodies_bounds(bodies);
                vec![hi[0] - lo[0], hi[1] - lo[1]]
            }
        }
    }

    /// Area (2-D) or volume (3-D) of the specimen.
    fn volume_estimate(&self) -> f64 {
        match (&self.geometry, self.dimension) {
            (Geometry::Box { size }, _) => size.iter().product(),
            (Geometry::Disc { diameter }, _) => std::f64::consts::PI * diameter * diameter / 4.0,
            (Geometry::Cylinder { diameter, height }, Dimension::Three) => {
                std::f64::consts::PI * diameter * diameter / 4.0 * height
            }
            (Geometry::Cylinder { diameter, height }, _) => diameter * height,
            (Geometry::Bodies { bodies }, _) => bodies.iter().map(super::Body::area).sum(),
        }
    }
}
