//! The case format (DESIGN.md "The case format"): serde types with
//! `deny_unknown_fields`, named enums, SI units, defaults, validation and the
//! `--set PATH=VALUE` override.
//!
//! A case is read in three steps: parse the JSON into a `serde_json::Value`,
//! apply the `--set` overrides to that value, then deserialize it into [`Case`]
//! (with `serde_path_to_error`, so a type error names the field's full path) and
//! [`Case::validate`] it (ranges, finiteness, consistency).

mod geometry;
mod heterogeneity;
mod input;
mod loading;
mod material;
mod numerics;
mod output;
mod presets;
mod run;
mod validate;
mod validate_heterogeneity;

pub use geometry::*;
pub use heterogeneity::*;
pub use loading::*;
pub use material::*;
pub use numerics::*;
pub use output::*;
pub use presets::{DamageLaw, MaterialOverrides, MaterialPreset, MaterialProperties, Mineral};
pub use run::*;
pub use validate::CaseError;

use serde::{Deserialize, Serialize};
use std::path::Path;

/// One scene: geometry, material, loading, numerics, run control and output.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Short name, used for the default output folder `out/<name>`.
    pub name: String,
    /// Where the scene and its numbers come from (free text).
    #[serde(default)]
    pub description: String,
    /// Spatial model: `2d-plane-stress`, `2d-plane-strain` or `3d`.
    pub dimension: Dimension,
    /// Out-of-plane thickness of a 2-D model, m (ignored in 3-D).
    #[serde(default = "default_thickness")]
    pub thickness: f64,
    pub geometry: Geometry,
    pub particles: ParticleSpec,
    pub material: MaterialSpec,
    #[serde(default)]
    pub heterogeneity: Heterogeneity,
    pub loading: Loading,
    /// Initial velocity field of the specimen (default: at rest).
    #[serde(default)]
    pub initial: Initial,
    #[serde(default)]
    pub numerics: Numerics,
    pub run: RunSpec,
    #[serde(default)]
    pub output: OutputSpec,
}

fn default_thickness() -> f64 {
    1.0
}

/// The spatial model (MODEL.md 4).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
pub enum Dimension {
    /// 2-D with `σ_zz = 0`.
    #[serde(rename = "2d-plane-stress")]
    PlaneStress,
    /// 2-D with `ε_zz = 0` (`S_zz` carried).
    #[serde(rename = "2d-plane-strain")]
    PlaneStrain,
    /// Full 3-D.
    #[serde(rename = "3d")]
    Three,
}

impl Dimension {
    /// Number of spatial dimensions the particles move in.
    pub fn dims(self) -> usize {
        match self {
            Dimension::Three => 3,
            _ => 2,
        }
    }
    /// The axis of loading: y in 2-D, z in 3-D (DESIGN.md).
    pub fn load_axis(self) -> usize {
        self.dims() - 1
    }
    pub fn label(self) -> &'static str {
        match self {
            Dimension::PlaneStress => "2d-plane-stress",
            Dimension::PlaneStrain => "2d-plane-strain",
            Dimension::Three => "3d",
        }
    }
}

/// The embedded default scene (`cases/default-brazilian-2d.json`): the
/// calibrated heterogeneous N1-2 granite Brazilian disc with the UTSS damage
/// model at dx = 1 mm, which splits in seconds (README, DESIGN.md "Interfaces").
pub const DEFAULT_CASE: &str = include_str!("../../cases/default-brazilian-2d.json");

impl Case {
    /// Read a case file, apply `--set` overrides, deserialize and validate.
    pub fn from_file(path: &Path, sets: &[String]) -> Result<Case, CaseError> {
        let text = std::fs::read_to_string(path).map_err(|e| CaseError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Case::from_json(&text, sets)
    }

    /// Parse case JSON text, apply `--set PATH=VALUE` overrides, deserialize and
    /// validate.
    pub fn from_json(text: &str, sets: &[String]) -> Result<Case, CaseError> {
        let mut value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| CaseError::Json {
                message: format!("{e}{}", input::json_context(text, &e)),
            })?;
        for s in sets {
            input::apply_set(&mut value, s)?;
        }
        validate::check_direction_field(&value)?;
        let case: Case = serde_path_to_error::deserialize(&value).map_err(|e| {
            let message = e.inner().to_string();
            let path = input::locate_field::<Case>(&value, e.path(), &message);
            CaseError::Field {
                field: if path == "." { "(case)".into() } else { path },
                message,
            }
        })?;
        case.validate()?;
        Ok(case)
    }

    /// The resolved material constants (preset, then overrides).
    pub fn material_properties(&self) -> MaterialProperties {
        self.material
            .resolve()
            .with_law(self.material.damage_law(self.particles.spacing))
    }

    /// One resolved material per particle `material` index: the `material` block
    /// alone, or for a Voronoi microstructure one per mineral, in the order of
    /// `heterogeneity.minerals`. A mineral's constants are, by priority: its
    /// entry's overrides, then the mineral preset (density, E, ν from the handbook
    /// K, G, ρ), then the `material` block (preset and overrides) with its σc and
    /// σt multiplied by the mineral's relative strength
    /// ([`Mineral::strength_factor`]: quartz 1.167, feldspar 1, biotite 0.458;
    /// MODEL.md 10.2). The UTSS meridian constants (A, N, B, M, normalised by σc),
    /// b, rt/rc, D1 and D2 are the block's. An entry's own `compressive_strength`
    /// or `tensile_strength` is absolute (no factor): `rocksph calibrate` writes
    /// those.
    pub fn materials(&self) -> Vec<MaterialProperties> {
        match &self.heterogeneity {
            Heterogeneity::Voronoi { minerals, .. } => minerals
                .iter()
                .map(|m| {
                    MaterialProperties::from_constants(&self.mineral_constants(m))
                        .with_law(self.material.damage_law(self.particles.spacing))
                })
                .collect(),
            _ => vec![self.material_properties()],
        }
    }

    /// The merged constants of one mineral entry (see [`Case::materials`]).
    pub fn mineral_constants(&self, m: &MineralSpec) -> MaterialOverrides {
        let block = self
            .material
            .merged()
            .with_strengths_scaled(m.mineral.strength_factor());
        m.overrides.over(&m.mineral.constants().over(&block))
    }

    /// The clamp of a `clamped` box: the x of its face and the free length
    /// beyond it, m.
    pub fn clamp(&self) -> Option<(f64, f64)> {
        match (&self.loading, &self.geometry) {
            (Loading::Clamped { length }, Geometry::Box { size }) => {
                let sx = size.first().copied().unwrap_or(0.0);
                Some((-0.5 * sx + length, sx - length))
            }
            _ => None,
        }
    }

    /// Smoothing length h, m.
    pub fn h(&self) -> f64 {
        self.particles.spacing * self.particles.h_over_dx
    }

    /// Specimen length along the load axis, m (the disc's diameter).
    pub fn specimen_length(&self) -> f64 {
        match &self.geometry {
            Geometry::Box { size } => *size.last().unwrap_or(&0.0),
            Geometry::Disc { diameter } => *diameter,
            Geometry::Cylinder { height, .. } => *height,
            // Free bodies have no specimen length: the extent of the scene along
            // the load axis (the strain column is then only a scale).
            Geometry::Bodies { bodies } => {
                let [lo, hi] = bodies_bounds(bodies);
                hi[1] - lo[1]
            }
        }
    }

    /// Initial cross-section normal to the load axis, m² (2-D: width · thickness).
    pub fn cross_section(&self) -> f64 {
        match &self.geometry {
            Geometry::Box { size } => {
                if self.dimension.dims() == 2 {
                    size.first().copied().unwrap_or(0.0) * self.thickness
                } else {
                    size.first().copied().unwrap_or(0.0) * size.get(1).copied().unwrap_or(0.0)
                }
            }
            Geometry::Disc { diameter } => diameter * self.thickness,
            Geometry::Cylinder { diameter, .. } => std::f64::consts::PI * diameter * diameter / 4.0,
            Geometry::Bodies { bodies } => {
                let [lo, hi] = bodies_bounds(bodies);
                (hi[0] - lo[0]) * self.thickness
            }
        }
    }

    /// Thickness used for 2-D masses and forces (1 in 3-D, where it is unused).
    pub fn thickness_2d(&self) -> f64 {
        if self.dimension.dims() == 2 {
            self.thickness
        } else {
            1.0
        }
    }
}
