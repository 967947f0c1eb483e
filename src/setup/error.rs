//! Why the particles of a case cannot be built: each variant names the case field
//! to change.

use super::heterogeneity::WeibullError;
use crate::state::Vec3;
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum SetupError {
    /// A Weibull shape or scale that rand_distr refuses, with the field it came
    /// from (`heterogeneity.shape`, `heterogeneity.moduli.shape`,
    /// `heterogeneity.minerals[k].weibull_shape`).
    #[error("{field}: {source}")]
    Weibull { field: String, source: WeibullError },
    /// No mineral draw in `draws` tries put every realised fraction within
    /// `heterogeneity.fraction_tolerance` of its target.
    #[error(
        "heterogeneity.fraction_tolerance: no mineral draw{} in {draws} tries put every \
         fraction within {tolerance} of its target {targets:?}; the closest reached \
         {closest:?} ({grains} grains hold specimen particles): raise \
         heterogeneity.fraction_tolerance or use smaller grains",
        if *in_parent { " of the parent block" } else { "" }
    )]
    MineralDraw {
        /// The draw was the parent block's (`heterogeneity.parent`).
        in_parent: bool,
        draws: usize,
        tolerance: f64,
        targets: Vec<f64>,
        closest: Vec<f64>,
        grains: usize,
    },
    /// `heterogeneity.parent.size` holds no lattice point at the spacing.
    #[error("heterogeneity.parent.size {size:?} m holds no particle at spacing {dx} m")]
    EmptyParent { size: Vec<f64>, dx: f64 },
    /// A specimen particle is not on the parent's lattice.
    #[error(
        "heterogeneity.parent: particle {index} at {x:?} m lies {off:.3e} dx off the \
         parent's particle lattice (the specimen's lattice and the parent's must be one \
         lattice)"
    )]
    OffParentLattice { index: usize, x: Vec3, off: f64 },
    /// A specimen particle lies outside the parent box at the offset in force.
    #[error(
        "heterogeneity.parent.offset: specimen particle {index} at {x:?} m sits at {at:?} m \
         in the parent, outside the parent box {size:?} m (offset in force {offset:?} m); \
         move heterogeneity.parent.offset or enlarge heterogeneity.parent.size"
    )]
    OutsideParent {
        index: usize,
        x: Vec3,
        at: Vec3,
        size: Vec<f64>,
        offset: Vec<f64>,
    },
}

impl SetupError {
    /// The same error, said of the parent block's mineral draw.
    pub fn in_parent(self) -> SetupError {
        match self {
            SetupError::MineralDraw {
                draws,
                tolerance,
                targets,
                closest,
                grains,
                ..
            } => SetupError::MineralDraw {
                in_parent: true,
                draws,
                tolerance,
                targets,
                closest,
                grains,
            },
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::setup::microstructure::{draw_minerals, mineral_weibulls};

    /// One grain cannot realise two fractions of 1/2 within 0.1: the draw gives
    /// up with the field to change, and says so of the parent block when it was
    /// the parent's; a zero Weibull shape names the mineral's field.
    #[test]
    fn errors_name_the_field() {
        let e = draw_minerals(&[1], &[0.5, 0.5], 0.1, 1).expect_err("impossible draw");
        assert!(matches!(
            e,
            SetupError::MineralDraw {
                in_parent: false,
                grains: 1,
                ..
            }
        ));
        let text = e.clone().to_string();
        assert!(
            text.starts_with("heterogeneity.fraction_tolerance: no mineral draw in"),
            "{text}"
        );
        let text = e.in_parent().to_string();
        assert!(
            text.contains("no mineral draw of the parent block in"),
            "{text}"
        );
        let e = mineral_weibulls(&[5.0, 0.0]).expect_err("zero shape");
        assert!(
            e.to_string()
                .starts_with("heterogeneity.minerals[1].weibull_shape: "),
            "{e}"
        );
    }
}
