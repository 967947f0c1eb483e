//! VTK snapshots: one XML `.vtu` per snapshot (written with vtkio; a point cloud
//! with one `VTK_VERTEX` cell per particle) and a `.pvd` series file that
//! ParaView opens as one time series.
//!
//! Encoding: VTK XML UnstructuredGrid, every array binary (base64) and
//! compressed with zlib at `output.vtk_zlib_level` (default 1; 0 writes the
//! arrays uncompressed) (`compressor="vtkZLibDataCompressor"`, header UInt64),
//! which ParaView and vtkio read. Real-valued arrays (points and fields) are
//! Float32 or Float64 as `output.vtk_precision` says (default: f32 on the GPU,
//! f64 on the CPU reference); `output.vtk_fields` picks the fields.
//!
//! Point fields (real unless marked), in SI units:
//!
//! | name              | components | meaning                                            |
//! |-------------------|-----------:|----------------------------------------------------|
//! | `velocity`        | 3          | v, m/s                                             |
//! | `displacement`    | 3          | x − x0, m                                          |
//! | `stress`          | 9          | σ = σm I + S, Pa, row-major 3x3 (tension positive) |
//! | `pressure`        | 1          | −σm, Pa (compression positive)                     |
//! | `von_mises`       | 1          | σeff = √(3 J2), Pa                                 |
//! | `density`         | 1          | ρ, kg/m³                                           |
//! | `damage`          | 1          | D ∈ [0, 1]                                         |
//! | `plastic_strain`  | 1          | effective plastic strain                           |
//! | `strength_factor` | 1          | heterogeneity factor w_i                           |
//! | `material`        | 1 (UInt32) | mineral / material id (index into the scene's list)|
//! | `group`           | 1 (UInt32) | 0 specimen, 1 top boundary, 2 bottom boundary      |
//! | `modulus_factor`  | 1          | K, G factor f_i (only where the moduli vary)       |
//!
//! Every file is written atomically (temporary name, then rename), so a viewer or
//! a killed run never sees half a snapshot.

use crate::case::VtkPrecision;
use crate::state::{ParticleState, Scene, Sym6};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataArray, DataSet, IOBuffer,
    UnstructuredGridPiece, Version, VertexNumbers, Vtk,
};
use vtkio::xml::Compressor;

/// Names of the point fields every snapshot carries by default, in file order
/// (tests and readers may rely on this list).
pub const POINT_FIELDS: [&str; 11] = [
    "velocity",
    "displacement",
    "stress",
    "pressure",
    "von_mises",
    "density",
    "damage",
    "plastic_strain",
    "strength_factor",
    "material",
    "group",
];

/// Every field `output.vtk_fields` may name: [`POINT_FIELDS`] and
/// `modulus_factor` (written only where the moduli vary).
pub const VTK_FIELDS: [&str; 12] = {
    let mut all = [""; 12];
    let mut i = 0;
    while i < POINT_FIELDS.len() {
        all[i] = POINT_FIELDS[i];
        i += 1;
    }
    all[11] = "modulus_factor";
    all
};

/// Components of field `name` ([`VTK_FIELDS`]).
fn components(name: &str) -> u64 {
    match name {
        "velocity" | "displacement" => 3,
        "stress" => 9,
        _ => 1,
    }
}

/// The fields a snapshot of `scene` carries, in file order.
fn chosen_fields(scene: &Scene, moduli_vary: bool) -> Vec<&'static str> {
    let out = &scene.case.output;
    VTK_FIELDS
        .iter()
        .copied()
        .filter(|f| *f != "modulus_factor" || moduli_vary)
        .filter(|f| {
            out.vtk_fields
                .as_ref()
                .is_none_or(|want| want.iter().any(|w| w == f))
        })
        .collect()
}

/// Bytes of one snapshot of `particles` particles before compression (the
/// binary arrays base64-encoded, as in the file; the XML around them is a few
/// kB more): points, the chosen fields at `precision`, and the vertex cells
/// (UInt64 connectivity and offsets, UInt8 types). zlib makes the file smaller
/// still, by how much depends on the state (BENCHMARKS.md).
pub fn snapshot_bytes_uncompressed(scene: &Scene, particles: u64, precision: VtkPrecision) -> u64 {
    let real = match precision {
        VtkPrecision::F32 => 4,
        VtkPrecision::F64 => 8,
    };
    let per_particle: u64 = 3 * real
        + chosen_fields(scene, scene.moduli_vary)
            .iter()
            .map(|f| match *f {
                "material" | "group" => 4,
                f => components(f) * real,
            })
            .sum::<u64>()
        + 8
        + 8
        + 1;
    (per_particle * particles).div_ceil(3) * 4
}

/// A series of snapshots in one folder.
pub struct VtkSeries {
    dir: PathBuf,
    entries: Vec<(f64, String)>,
}

/// Von Mises equivalent stress `√(3 J2)` of a full stress tensor
/// (`J2 = ½ s:s`, `s` its deviator).
pub fn von_mises(s: &Sym6) -> f64 {
    let m = (s[0] + s[1] + s[2]) / 3.0;
    let (a, b, c) = (s[0] - m, s[1] - m, s[2] - m);
    let j2 = 0.5 * (a * a + b * b + c * c) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5];
    (3.0 * j2).max(0.0).sqrt()
}

/// The full 3x3 tensor of a symmetric `[xx, yy, zz, xy, yz, zx]`, row-major.
fn full_tensor(s: &Sym6) -> [f64; 9] {
    [s[0], s[3], s[5], s[3], s[1], s[4], s[5], s[4], s[2]]
}

/// The real-valued array of `data` at `precision`.
fn real(data: Vec<f64>, precision: VtkPrecision) -> IOBuffer {
    match precision {
        VtkPrecision::F64 => data.into(),
        VtkPrecision::F32 => data
            .into_iter()
            .map(|x| x as f32)
            .collect::<Vec<f32>>()
            .into(),
    }
}

/// The values of field `name` of `state`, as f64 (the ids as u32).
fn field_values(state: &ParticleState, name: &str, precision: VtkPrecision) -> IOBuffer {
    let flat3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    let n = state.len();
    let data: Vec<f64> = match name {
        "velocity" => flat3(&state.v),
        "displacement" => state
            .x
            .iter()
            .zip(&state.x0)
            .flat_map(|(x, x0)| [x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]])
            .collect(),
        "stress" => (0..n).flat_map(|i| full_tensor(&state.stress(i))).collect(),
        "pressure" => state.mean_stress.iter().map(|m| -m).collect(),
        "von_mises" => (0..n).map(|i| von_mises(&state.stress(i))).collect(),
        "density" => state.rho.clone(),
        "damage" => state.damage.clone(),
        "plastic_strain" => state.plastic_strain.clone(),
        "strength_factor" => state.strength_factor.clone(),
        "modulus_factor" => state.modulus_factor.clone(),
        "material" => return state.material.clone().into(),
        "group" => {
            return state
                .group
                .iter()
                .map(|g| *g as u32)
                .collect::<Vec<u32>>()
                .into()
        }
        _ => unreachable!("field names are validated against VTK_FIELDS"),
    };
    real(data, precision)
}

/// Build the vtkio model of one snapshot: positions and the `fields` at
/// `precision`.
fn snapshot_model(
    state: &ParticleState,
    title: String,
    fields: &[&str],
    precision: VtkPrecision,
) -> Vtk {
    let n = state.len();
    let points = real(state.x.iter().flatten().copied().collect(), precision);
    let point = fields
        .iter()
        .map(|name| {
            let data = field_values(state, name, precision);
            let array = match components(name) {
                3 => DataArray::vectors(*name),
                9 => DataArray::tensors(*name),
                _ => DataArray::scalars(*name, 1),
            };
            Attribute::DataArray(array.with_data(data))
        })
        .collect();
    Vtk {
        version: Version::new_xml(1, 0),
        title,
        byte_order: ByteOrder::LittleEndian,
        file_path: None,
        data: DataSet::inline(UnstructuredGridPiece {
            points,
            cells: Cells {
                cell_verts: VertexNumbers::XML {
                    connectivity: (0..n as u64).collect(),
                    offsets: (1..=n as u64).collect(),
                },
                types: vec![CellType::Vertex; n],
            },
            data: Attributes {
                point,
                cell: Vec::new(),
            },
        }),
    }
}

/// Keep a name safe for a file name: letters, digits, `-`, `_` and `.`.
fn file_stem(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect();
    if s.is_empty() {
        "series".into()
    } else {
        s
    }
}

/// Escape the five XML special characters in an attribute value.
fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

impl VtkSeries {
    /// Create (or reuse) the folder `dir`.
    pub fn new(dir: &Path) -> std::io::Result<VtkSeries> {
        std::fs::create_dir_all(dir)?;
        Ok(VtkSeries {
            dir: dir.to_path_buf(),
            entries: Vec::new(),
        })
    }

    /// The snapshots written so far: (time in s, file name relative to the folder).
    /// A series that continues after a restart with the snapshots already written.
    pub fn resume(dir: &Path, entries: Vec<(f64, String)>) -> std::io::Result<VtkSeries> {
        let mut s = VtkSeries::new(dir)?;
        s.entries = entries;
        Ok(s)
    }

    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Write snapshot `step` at `time` (s) as `snapshot_<step>.vtu`; returns the
    /// file's path. A second snapshot of the same step replaces the first.
    pub fn write(
        &mut self,
        scene: &Scene,
        state: &ParticleState,
        step: u64,
        time: f64,
    ) -> std::io::Result<PathBuf> {
        let name = format!("snapshot_{step:08}.vtu");
        let path = self.dir.join(&name);
        let title = format!("{} step {step} t = {time:.9e} s", scene.case.name);
        let precision = scene.case.output.vtk_precision.unwrap_or(VtkPrecision::F64);
        // Only scenes whose moduli vary carry their factors (all 1 otherwise).
        let moduli_vary = state.modulus_factor.iter().any(|f| *f != 1.0);
        let fields = chosen_fields(scene, moduli_vary);
        let xml = snapshot_model(state, title, &fields, precision)
            .try_into_xml_format(Compressor::ZLib, scene.case.output.vtk_zlib_level)
            .map_err(|e| std::io::Error::other(format!("writing {}: {e}", path.display())))?;
        super::write_atomic_with(&path, |w| {
            xml.write(w)
                .map_err(|e| std::io::Error::other(format!("encoding the snapshot: {e}")))
        })?;
        self.entries.retain(|(_, n)| *n != name);
        self.entries.push((time, name));
        Ok(path)
    }

    /// Write the `.pvd` series file `<series_name>.pvd` naming every snapshot so
    /// far (ParaView opens it as one time series); returns its path.
    pub fn finish(&self, series_name: &str) -> std::io::Result<PathBuf> {
        let path = self.dir.join(format!("{}.pvd", file_stem(series_name)));
        let mut xml = String::new();
        xml.push_str("<?xml version=\"1.0\"?>\n");
        xml.push_str(
            "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        let mut entries = self.entries.clone();
        entries.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (time, file) in &entries {
            // `{:e}` round-trips the f64 exactly.
            let _ = writeln!(
                xml,
                "    <DataSet timestep=\"{time:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                xml_escape(file)
            );
        }
        xml.push_str("  </Collection>\n</VTKFile>\n");
        super::write_atomic(&path, xml.as_bytes())?;
        Ok(path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Von Mises of uniaxial stress σ is |σ|; of pure shear τ it is √3 τ
    /// (textbook identities).
    #[test]
    fn von_mises_identities() {
        assert!((von_mises(&[-5.0, 0.0, 0.0, 0.0, 0.0, 0.0]) - 5.0).abs() < 1e-12);
        assert!((von_mises(&[0.0, 0.0, 0.0, 2.0, 0.0, 0.0]) - 2.0 * 3f64.sqrt()).abs() < 1e-12);
        assert!(von_mises(&[7.0, 7.0, 7.0, 0.0, 0.0, 0.0]).abs() < 1e-12);
    }

    /// The 9-component tensor is symmetric and puts each component where VTK's
    /// row-major layout expects it.
    #[test]
    fn tensor_layout() {
        let t = full_tensor(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(t, [1.0, 4.0, 6.0, 4.0, 2.0, 5.0, 6.0, 5.0, 3.0]);
    }

    #[test]
    fn file_stems_are_safe() {
        assert_eq!(file_stem("ucs-2d"), "ucs-2d");
        assert_eq!(file_stem("a/b c"), "a_b_c");
        assert_eq!(file_stem(""), "series");
    }
}
