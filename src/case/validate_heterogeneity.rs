//! Validation of the Voronoi microstructure and the parent block
//! (`heterogeneity.minerals`, `heterogeneity.parent`).

use super::validate::{check_range, field, positive, MAX_PARTICLES};
use super::{Case, CaseError};

impl Case {
    /// Voronoi microstructure (MODEL.md 10.2): positive sizes, δ < a/2, a known
    /// mineral at most once each, fractions in (0, 1] summing to 1 within 1e-6,
    /// every mineral's merged constants valid.
    pub(super) fn validate_voronoi(&self) -> Result<(), CaseError> {
        let super::Heterogeneity::Voronoi {
            grain_size,
            jitter,
            fraction_tolerance,
            minerals,
            ..
        } = &self.heterogeneity
        else {
            return Ok(());
        };
        let a = *grain_size;
        positive("heterogeneity.grain_size", a)?;
        let dx = self.particles.spacing;
        if a < dx {
            return Err(field(
                "heterogeneity.grain_size",
                format!(
                    "value {a} m is smaller than the particle spacing {dx} m; allowed:                      at least the spacing (is it in m?)"
                ),
            ));
        }
        check_range("heterogeneity.jitter", *jitter, 0.0, 0.5 * a, false)?;
        if *jitter >= 0.5 * a {
            return Err(field(
                "heterogeneity.jitter",
                format!(
                    "value {jitter} m must be below grain_size / 2 = {} m",
                    0.5 * a
                ),
            ));
        }
        check_range(
            "heterogeneity.fraction_tolerance",
            *fraction_tolerance,
            0.0,
            1.0,
            true,
        )?;
        if minerals.is_empty() {
            return Err(field(
                "heterogeneity.minerals",
                "empty; give at least one {\"mineral\", \"fraction\", \"weibull_shape\"}",
            ));
        }
        if minerals.len() > 255 {
            return Err(field(
                "heterogeneity.minerals",
                format!("{} minerals; allowed: at most 255", minerals.len()),
            ));
        }
        let mut sum = 0.0;
        for (k, m) in minerals.iter().enumerate() {
            let p = format!("heterogeneity.minerals[{k}]");
            if minerals[..k].iter().any(|o| o.mineral == m.mineral) {
                return Err(field(
                    &format!("{p}.mineral"),
                    format!(
                        "'{}' is listed twice; give each mineral once (add the fractions)",
                        m.mineral.name()
                    ),
                ));
            }
            check_range(&format!("{p}.fraction"), m.fraction, 0.0, 1.0, true)?;
            check_range(
                &format!("{p}.weibull_shape"),
                m.weibull_shape,
                0.5,
                1000.0,
                false,
            )?;
            sum += m.fraction;
            self.validate_constants(&p, &self.mineral_constants(m))?;
        }
        if (sum - 1.0).abs() > 1e-6 {
            return Err(field(
                "heterogeneity.minerals",
                format!("the fractions sum to {sum}; allowed: 1 within 1e-6"),
            ));
        }
        self.validate_parent()
    }

    /// The parent block of a cut specimen: one positive size per dimension, at
    /// most [`MAX_PARTICLES`] lattice points, an offset of one value per
    /// dimension (or none), and the specimen's bounding box inside the parent
    /// (within the dx/2 the offset may be rounded by; setup checks the particles
    /// exactly).
    pub(super) fn validate_parent(&self) -> Result<(), CaseError> {
        let super::Heterogeneity::Voronoi {
            parent: Some(parent),
            ..
        } = &self.heterogeneity
        else {
            return Ok(());
        };
        let dims = self.dimension.dims();
        let dx = self.particles.spacing;
        if parent.size.len() != dims {
            return Err(field(
                "heterogeneity.parent.size",
                format!(
                    "a {dims}-D parent takes {dims} sizes, got {}",
                    parent.size.len()
                ),
            ));
        }
        for (i, s) in parent.size.iter().enumerate() {
            check_range(
                &format!("heterogeneity.parent.size[{i}]"),
                *s,
                dx,
                f64::MAX,
                false,
            )?;
        }
        let count: f64 = parent.size.iter().map(|s| (s / dx).floor()).product();
        if count > MAX_PARTICLES {
            return Err(field(
                "heterogeneity.parent.size",
                format!(
                    "{:?} m at spacing {dx} m holds {count:.3e} lattice points, more than \
                     the limit {MAX_PARTICLES:.0e}",
                    parent.size
                ),
            ));
        }
        if !parent.offset.is_empty() && parent.offset.len() != dims {
            return Err(field(
                "heterogeneity.parent.offset",
                format!(
                    "a {dims}-D offset takes {dims} values (or none: the centre), got {}",
                    parent.offset.len()
                ),
            ));
        }
        let extent = self.extents();
        for (d, (size, ext)) in parent.size.iter().zip(&extent).enumerate() {
            if *size < *ext {
                return Err(field(
                    &format!("heterogeneity.parent.size[{d}]"),
                    format!(
                        "value {size} m is smaller than the specimen's extent {ext} m \
                         along that axis; allowed: at least {ext} m"
                    ),
                ));
            }
            let o = parent.offset.get(d).copied().unwrap_or(0.0);
            let name = format!("heterogeneity.parent.offset[{d}]");
            let room = 0.5 * (size - ext);
            check_range(&name, o, -room - 0.5 * dx, room + 0.5 * dx, false).map_err(|_| {
                field(
                    &name,
                    format!(
                        "value {o} m puts the specimen (extent {ext} m) outside the parent \
                         (size {size} m); allowed: |offset| <= {room} m"
                    ),
                )
            })?;
        }
        Ok(())
    }
}
