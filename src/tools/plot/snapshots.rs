//! The snapshots of a run: the `.pvd` series, the `.vtu` files, the lattice
//! spacing.

use super::{RunInfo, SnapshotEntry, SnapshotParticles};
use crate::output::history::HistoryRow;
use anyhow::{anyhow, bail, Context, Result};
use std::path::Path;

/// Step number of `snapshot_<step>.vtu`.
fn step_of_name(name: &str) -> Option<u64> {
    name.strip_prefix("snapshot_")?
        .strip_suffix(".vtu")?
        .parse()
        .ok()
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The value of `attr="..."` in one XML tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

/// Parse the `<DataSet timestep=".." file=".."/>` entries of a `.pvd`.
fn parse_pvd(text: &str) -> Result<Vec<(f64, String)>> {
    let mut out = Vec::new();
    for (k, chunk) in text.split("<DataSet").skip(1).enumerate() {
        let tag = chunk.split('>').next().unwrap_or("");
        let tag = format!(" {}", tag.trim_start());
        let t = attr(&tag, "timestep").ok_or_else(|| anyhow!("entry {} has no timestep", k + 1))?;
        let time: f64 = t
            .trim()
            .parse()
            .map_err(|_| anyhow!("entry {}: timestep '{t}' is not a number", k + 1))?;
        let file = attr(&tag, "file").ok_or_else(|| anyhow!("entry {} has no file", k + 1))?;
        out.push((time, xml_unescape(file)));
    }
    Ok(out)
}

/// The snapshots in `vtk_dir`, sorted by step: from the `.pvd` series when there
/// is one (`<case>.pvd` first), else every `snapshot_<step>.vtu` with its time
/// from the history.
pub fn list_snapshots(
    vtk_dir: &Path,
    case: &str,
    rows: &[HistoryRow],
) -> Result<Vec<SnapshotEntry>> {
    if !vtk_dir.is_dir() {
        bail!(
            "no snapshots: {} does not exist (set output.vtk_every > 0 in the case)",
            vtk_dir.display()
        );
    }
    let mut pvds = Vec::new();
    let mut vtus = Vec::new();
    for e in std::fs::read_dir(vtk_dir).with_context(|| format!("listing {}", vtk_dir.display()))? {
        let e = e.with_context(|| format!("listing {}", vtk_dir.display()))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.ends_with(".pvd") {
            pvds.push(e.path());
        } else if let Some(step) = step_of_name(&name) {
            vtus.push((step, e.path()));
        }
    }
    pvds.sort();
    let preferred = vtk_dir.join(format!("{case}.pvd"));
    let pvd = if pvds.contains(&preferred) {
        Some(preferred)
    } else {
        pvds.first().cloned()
    };
    let mut entries = Vec::new();
    if let Some(pvd) = pvd {
        let text =
            std::fs::read_to_string(&pvd).with_context(|| format!("reading {}", pvd.display()))?;
        let list = parse_pvd(&text).with_context(|| format!("parsing {}", pvd.display()))?;
        for (k, (time, file)) in list.into_iter().enumerate() {
            let path = vtk_dir.join(&file);
            if !path.exists() {
                eprintln!(
                    "warning: {} names {file}, which does not exist; skipped",
                    pvd.display()
                );
                continue;
            }
            let name = Path::new(&file)
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let step = step_of_name(&name).unwrap_or(k as u64);
            entries.push(SnapshotEntry { step, time, path });
        }
    } else {
        for (step, path) in vtus {
            let time = rows
                .iter()
                .min_by_key(|r| r.step.abs_diff(step))
                .map(|r| r.time)
                .unwrap_or(f64::NAN);
            entries.push(SnapshotEntry { step, time, path });
        }
    }
    entries.sort_by_key(|e| e.step);
    entries.dedup_by_key(|e| e.step);
    if entries.is_empty() {
        bail!(
            "no snapshots in {} (no .vtu files; set output.vtk_every > 0 in the case)",
            vtk_dir.display()
        );
    }
    Ok(entries)
}

/// Read the positions, damage, group, material and strength factor of every
/// particle from a `.vtu`.
pub fn read_snapshot(path: &Path) -> Result<SnapshotParticles> {
    use vtkio::model::{Attribute, DataSet};
    let vtk = vtkio::Vtk::import(path).map_err(|e| anyhow!("reading {}: {e}", path.display()))?;
    let piece = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => pieces
            .into_iter()
            .next()
            .ok_or_else(|| anyhow!("{} has no piece", path.display()))?
            .into_loaded_piece_data(Some(path))
            .map_err(|e| anyhow!("reading {}: {e}", path.display()))?,
        _ => bail!(
            "{} is not an unstructured grid (.vtu) of particles",
            path.display()
        ),
    };
    let pts: Vec<f64> = piece
        .points
        .cast_into::<f64>()
        .ok_or_else(|| anyhow!("{}: points are not numbers", path.display()))?;
    if pts.len() % 3 != 0 {
        bail!(
            "{}: {} point coordinates is not a multiple of 3",
            path.display(),
            pts.len()
        );
    }
    let n = pts.len() / 3;
    let x: Vec<[f64; 3]> = pts.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let field = |name: &str| -> Option<Vec<f64>> {
        piece.data.point.iter().find_map(|a| match a {
            Attribute::DataArray(d) if d.name == name => d.data.cast_into::<f64>(),
            _ => None,
        })
    };
    let damage =
        field("damage").ok_or_else(|| anyhow!("{} has no 'damage' point field", path.display()))?;
    if damage.len() != n {
        bail!(
            "{}: {} damage values for {n} particles",
            path.display(),
            damage.len()
        );
    }
    let ids = |name: &str| -> Vec<u32> {
        match field(name) {
            Some(g) if g.len() == n => g.iter().map(|v| *v as u32).collect(),
            _ => vec![0; n],
        }
    };
    let (group, material) = (ids("group"), ids("material"));
    let strength_factor = field("strength_factor").filter(|w| w.len() == n);
    let x0 = match field("displacement") {
        Some(d) if d.len() == 3 * n => Some(
            x.iter()
                .zip(d.chunks_exact(3))
                .map(|(x, u)| [x[0] - u[0], x[1] - u[1], x[2] - u[2]])
                .collect(),
        ),
        _ => None,
    };
    Ok(SnapshotParticles {
        x,
        x0,
        damage,
        group,
        material,
        strength_factor,
    })
}

// ---------------------------------------------------------------------------
// lattice spacing

/// The lattice spacing of a snapshot: from `summary.json`, else the
/// nearest-neighbour distance of the reference positions, else 1 mm.
pub(super) fn lattice_spacing(info: &RunInfo, p: &SnapshotParticles) -> f64 {
    let spacing = info
        .spacing
        .unwrap_or_else(|| nearest_spacing(p.x0.as_ref().unwrap_or(&p.x)));
    if spacing.is_finite() && spacing > 0.0 {
        spacing
    } else {
        1e-3
    }
}

/// The median distance to the nearest other particle over up to 256 particles
/// spread through the list: the lattice spacing when `summary.json` is missing.
fn nearest_spacing(x: &[[f64; 3]]) -> f64 {
    let n = x.len();
    if n < 2 {
        return f64::NAN;
    }
    let stride = n.div_ceil(256).max(1);
    let mut d: Vec<f64> = (0..n)
        .step_by(stride)
        .map(|i| {
            x.iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, y)| {
                    let r = [y[0] - x[i][0], y[1] - x[i][1], y[2] - x[i][2]];
                    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
                })
                .filter(|r| *r > 0.0 && r.is_finite())
                .fold(f64::INFINITY, f64::min)
        })
        .filter(|r| r.is_finite())
        .collect();
    if d.is_empty() {
        return f64::NAN;
    }
    d.sort_by(f64::total_cmp);
    d[d.len() / 2]
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pvd_entries() {
        let text = r#"<?xml version="1.0"?>
<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">
  <Collection>
    <DataSet timestep="0e0" group="" part="0" file="snapshot_00000000.vtu"/>
    <DataSet timestep="4.290163821246617e-5" group="" part="0" file="a&amp;b.vtu"/>
  </Collection>
</VTKFile>"#;
        let e = parse_pvd(text).expect("parses");
        assert_eq!(e.len(), 2);
        assert_eq!(e[0], (0.0, "snapshot_00000000.vtu".to_string()));
        assert_eq!(e[1], (4.290163821246617e-5, "a&b.vtu".to_string()));
        assert!(parse_pvd(r#"<DataSet timestep="x" file="a.vtu"/>"#).is_err());
        assert_eq!(step_of_name("snapshot_00001000.vtu"), Some(1000));
        assert_eq!(step_of_name("other.vtu"), None);
    }
}
